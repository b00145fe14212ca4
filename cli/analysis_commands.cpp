// `rubble analyze` and `rubble import`: option parsing only; the work is in analysis/commands.cpp.
#include "analysis/commands.hpp"
#include "cli/commands.hpp"

#include <functional>
#include <iostream>
#include <memory>

namespace rubble::cli {
void register_analysis_commands(CLI::App& app) {
  auto a = std::make_shared<analysis::AnalyzeOptions>();
  auto* analyze =
      app.add_subcommand("analyze", "Fit Q*_RD per group, K and c*, oblique (alpha, A); write the "
                                    "summary (json, md) and the figures");
  analyze->add_option("--db", a->db, "Results database")->capture_default_str()->check(non_empty);
  analyze->add_option("--campaign", a->campaign, "Only this campaign (default: every finished case)");
  analyze->add_option("--out", a->out, "Output directory (created)")->required()->check(non_empty);
  analyze->add_flag("--accuracy", a->accuracy,
                    "The accuracy study instead: each case against the reference (the campaign's defaults) "
                    "of its scene; writes accuracy.csv, accuracy.md, accuracy.png (docs/accuracy.md)");
  analyze->callback([a] {
    command_run([a] {
      out_dir_check("--out", a->out);
      return analysis::analyze_command_run(*a, std::cout, std::cerr);
    });
  });

  auto c = std::make_shared<analysis::CompareOptions>();
  auto* compare = app.add_subcommand(
      "compare",
      "Paired comparison of two campaigns (or two settings of one): per-point dM_LR/M_tot, dQ*_RD "
      "per group, dK and dc* with a paired bootstrap; writes compare.json, compare.md, compare.png");
  compare->add_option("--db", c->db, "Results database (of A, and of B unless --db-b)")
      ->capture_default_str()
      ->check(non_empty);
  compare->add_option("--db-b", c->db_b, "Results database of B, when not --db")->check(non_empty);
  compare
      ->add_option("--campaign", c->campaigns,
                   "Campaign A, then campaign B (one campaign: --a and --b choose "
                   "two of its settings)")
      ->required()
      ->expected(1, 2);
  compare->add_option("--a", c->select_a, "KEY=VALUE: side A's cases have this scene value (repeatable)");
  compare->add_option("--b", c->select_b, "KEY=VALUE: side B's cases have this scene value (repeatable)");
  compare->add_option("--out", c->out, "Output directory (created)")->required()->check(non_empty);
  compare->add_option("--resamples", c->resamples, "Bootstrap resamples")
      ->capture_default_str()
      ->check(CLI::Range(100, 1000000));
  compare->callback([c] {
    command_run([c] {
      out_dir_check("--out", c->out);
      return analysis::compare_command_run(*c, std::cout, std::cerr);
    });
  });

  auto i = std::make_shared<analysis::ImportOptions>();
  auto* import = app.add_subcommand("import", "Load an outcome table (b,delta_deg,P_spin_h,v_imp_mps,"
                                              "M_LR_over_M_tot) into the results database as done cases");
  import->add_option("csv", i->csv, "The table (CSV with header; P_spin_h inf = no spin)")
      ->required()
      ->check(CLI::ExistingFile);
  import->add_option("--db", i->db, "Results database (created if absent)")->required()->check(non_empty);
  import->add_option("--campaign", i->campaign, "Campaign the rows join (created if absent)")
      ->required()
      ->check(non_empty);
  import->add_option("--M-t", i->M_t, "Target mass, kg (default: 4/3 pi R_t^3 2000 kg/m^3 for R_t = 1000 m)")
      ->check(positive_finite);
  import->add_option("--R-t", i->R_t, "Target radius, m (default 1000)")->check(positive_finite);
  import->add_option("--M-p", i->M_p, "Projectile mass, kg (default 0.1 M_t)")->check(positive_finite);
  import->add_option("--R-p", i->R_p, "Projectile radius, m (default: the target's density)")
      ->check(positive_finite);
  import->add_flag("--skip-malformed", i->skip_malformed,
                   "Import the well-formed rows even if some are malformed "
                   "(exit code 2 all the same)");
  import->callback(
      [i] { command_run([i] { return analysis::import_command_run(*i, std::cout, std::cerr);
});
} // namespace rubble::cli
);
}

} // namespace rubble::cli
