// `rubble solve`, `rubble build-pile` and `rubble export`.
#include "cli/commands.hpp"
#include "solver/integrate/progress.hpp"
#include "solver/integrate/simulation.hpp"
#include "solver/io/export_formats.hpp"
#include "solver/scene/pile_builder.hpp"
#include "solver/scene/scene_config.hpp"
#include "solver/scene/scene_values.hpp"
#include "solver/solve.hpp"

#include <cmath>
#include <fmt/format.h>
#include <iostream>
#include <limits>
#include <numbers>

namespace rubble::cli {

namespace {

// The file export writes: --out itself, or the file a symbolic link there points to (the write replaces its
// file atomically, which would otherwise put a file in place of the link). A link that resolves nowhere (a
// loop, or a target that does not exist) is refused.
std::filesystem::path export_out_resolved(const std::filesystem::path& out) {
  std::error_code ec;
  if (!std::filesystem::is_symlink(std::filesystem::symlink_status(out, ec))) return out;
  const auto target = std::filesystem::weakly_canonical(out, ec);
  if (ec || std::filesystem::is_symlink(std::filesystem::symlink_status(target, ec))) {
    // weakly_canonical leaves a link to nowhere as it is (it is no loop): name where it points.
    std::error_code read_ec;
    const std::string why = ec ? ec.message()
                               : fmt::format("it points to {}, which does not exist",
                                             std::filesystem::read_symlink(out, read_ec).string());
    throw ConfigError(fmt::format("--out {}: a symbolic link that does not resolve ({}): give another --out",
                                  out.string(), why));
  }
  return target;
}

struct SolveArgs {
  std::string scene;
  std::vector<std::string> overrides;
  int threads = 0;
  std::string out;
  bool quiet = false;
  std::string checkpoint_every;
  bool resume = false;
  int halt_after_checkpoints = 0;
  double max_steps = ResourceLimits{}.max_steps;
  double max_memory_gb = 0;
};

ResourceLimits limits_from(double max_steps, double max_memory_gb) {
  ResourceLimits l;
  l.max_steps = max_steps;
  l.max_memory_bytes = max_memory_gb * 1e9;
  return l;
}

struct PileArgs {
  std::string scene;
  std::vector<std::string> overrides;
  int threads = 0;
  double max_memory_gb = 0;
};

constexpr int kMaxThreads = 4096;

} // namespace

// "--checkpoint-every": "<n>steps", or a wall interval "<x>s", "<x>m", "<x>h".
void checkpoint_interval_parse(const std::string& text, SolveOptions& opt) {
  std::size_t used = 0;
  double x = 0;
  try {
    x = std::stod(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  const std::string unit = text.substr(used);
  const double scale = unit == "s" ? 1 : unit == "m" ? 60 : unit == "h" ? 3600 : 0;
  if (used == 0 || !(x > 0) || !std::isfinite(x) || (unit != "steps" && scale == 0) ||
      (unit == "steps" && x != std::floor(x)))
    throw ConfigError(fmt::format(
        "--checkpoint-every {}: expected <n>steps (a whole number) or a wall interval <x>s, <x>m, <x>h "
        "(e.g. 5000steps, 30m)",
        text.substr(0, 64)));
  if (unit == "steps")
    opt.checkpoint_every_steps = static_cast<std::int64_t>(x);
  else
    opt.checkpoint_every_s = x * scale;
}

void register_solver_commands(CLI::App& app) {
  auto solve_args = std::make_shared<SolveArgs>();
  CLI::App* solve =
      app.add_subcommand("solve", "Run one collision scene; writes DIR/result.json and DIR/final.h5");
  solve->add_option("scene", solve_args->scene, "Scene YAML file (docs/scene.md)")
      ->required()
      ->check(CLI::ExistingFile);
  solve->add_option("--set", solve_args->overrides, "Override a scene key: key=value (repeatable)");
  solve->add_option("--threads", solve_args->threads, "OpenMP threads (default 0: all cores)")
      ->check(CLI::Range(0, kMaxThreads));
  solve->add_option("--out", solve_args->out, "Output directory")->required()->check(non_empty);
  solve->add_flag("--quiet", solve_args->quiet, "No log lines or progress on stderr");
  solve->add_option("--checkpoint-every", solve_args->checkpoint_every,
                    "Write DIR/checkpoint.bin every <n>steps or every <x>s/m/h of wall time");
  solve->add_flag("--resume", solve_args->resume,
                  "Continue from DIR/checkpoint.bin if it holds this scene (else start from step 0)");
  solve->add_option("--max-steps", solve_args->max_steps, "Refuse scenes needing more steps")
      ->capture_default_str()
      ->check(finite_number & CLI::Range(1.0, 1e15));
  solve
      ->add_option("--max-memory-gb", solve_args->max_memory_gb,
                   "Refuse scenes estimated to need more memory (default: half of this machine's)")
      ->check(finite_number & CLI::Range(0.0, 1e9));
  solve
      ->add_option("--halt-after-checkpoints", solve_args->halt_after_checkpoints,
                   "TEST ONLY: stop (exit 75) after this many checkpoints")
      ->group("");
  solve->callback([solve_args] {
    command_run([&] {
      const SceneParams params = scene_load(solve_args->scene, solve_args->overrides);
      SolveOptions opt;
      opt.out_dir = solve_args->out;
      opt.threads = solve_args->threads;
      opt.log = !solve_args->quiet;
      opt.progress = !solve_args->quiet && stderr_is_terminal();
      opt.limits = limits_from(solve_args->max_steps, solve_args->max_memory_gb);
      if (!solve_args->checkpoint_every.empty()) checkpoint_interval_parse(solve_args->checkpoint_every, opt);
      opt.resume = solve_args->resume;
      opt.halt_after_checkpoints = solve_args->halt_after_checkpoints;
      solve_out_dir_check(opt.out_dir);
      solve_stop_signals_install();
      const auto result = solve_run(params, opt);
      std::cout << fmt::format("M_LR_over_M_tot = {:.6f}\n",
                               result["outcome"]["M_LR_over_M_tot"].get<double>());
    });
  });

  auto pile_args = std::make_shared<PileArgs>();
  CLI::App* pile =
      app.add_subcommand("build-pile", "Build (or find cached) the target and projectile piles of a scene");
  pile->add_option("scene", pile_args->scene, "Scene YAML file")->required()->check(CLI::ExistingFile);
  pile->add_option("--set", pile_args->overrides, "Override a scene key: key=value (repeatable)");
  pile->add_option("--threads", pile_args->threads, "OpenMP threads")->check(CLI::Range(0, kMaxThreads));
  pile->add_option("--max-memory-gb", pile_args->max_memory_gb,
                   "Refuse piles estimated to need more memory (default: half of this machine's)")
      ->check(finite_number & CLI::Range(0.0, 1e9));
  pile->callback([pile_args] {
    command_run([&] {
      const SceneParams params = scene_load(pile_args->scene, pile_args->overrides);
      // Steps do not matter for a pile; its memory does (N_t: 1e9 must not reach the builder).
      scene_limits_check(params,
                         limits_from(std::numeric_limits<double>::infinity(), pile_args->max_memory_gb));
      const ScenePiles piles = scene_piles_obtain(params, pile_args->threads);
      const Pile& t = piles.target;
      const Pile& p = piles.projectile;
      for (const auto* pl : {&t, &p}) {
        std::cout << fmt::format(
            "{}: N = {}, bulk radius {:.2f} m, bulk density {:.1f} kg/m^3, packing fraction "
            "{:.4f}, particle radius {:.3f} m, {} ({} build steps)\n  {}\n",
            pl == &t ? "target" : "projectile", pl->particles.size(), pl->measure.bulk_radius,
            pl->measure.bulk_density, pl->measure.packing_fraction, pl->particles.radius[0],
            pl->from_file    ? std::string("from the scene's pile_file")
            : pl->from_cache ? "cached"
                             : fmt::format("built in {:.1f} s", pl->build_seconds),
            pl->build_steps, pl->cache_file.string());
      }
    });
  });

  struct ExportArgs {
    std::string case_dir, format, out;
    std::size_t frame = 0;
    std::string frame_text;
  };
  auto export_args = std::make_shared<ExportArgs>();
  CLI::App* exp = app.add_subcommand("export", "Write a run's final state (or a snapshot frame) as a LAMMPS "
                                               "data or dump file, pkdgrav ss or a REBOUND binary file");
  exp->add_option("case_dir", export_args->case_dir, "A solve's output folder (final.h5, snapshots.h5)")
      ->required()
      ->check(CLI::ExistingDirectory);
  exp->add_option("--format", export_args->format,
                  "lammps-data | lammps-dump | ss | rebound (docs/export.md)")
      ->required()
      ->check(CLI::IsMember(export_format_names()));
  // Read as text: an unsigned option takes -1 as 18446744073709551615 and quotes that back.
  auto* frame_option = exp->add_option("--frame", export_args->frame_text,
                                       "Snapshot frame (1-based) instead of the final state");
  exp->add_option("--out", export_args->out, "Output file")->required()->check(non_empty);
  exp->callback([export_args, frame_option] {
    command_run([&] {
      if (frame_option->count() > 0) { // given, even empty (--frame '' is not "no frame")
        const std::string& t = export_args->frame_text;
        std::size_t used = 0;
        long long n = 0;
        try {
          n = std::stoll(t, &used);
        } catch (const std::exception&) {
          used = 0;
        }
        if (used != t.size() || n < 1)
          throw ConfigError(
              fmt::format("--frame {}: must be a frame number, 1 or more", scene_value::excerpt(t)));
        export_args->frame = static_cast<std::size_t>(n);
      }
      const auto frame = [&] {
        try {
          return export_frame_read(export_args->case_dir, export_args->frame
                                                              ? std::optional<std::size_t>(export_args->frame)
                                                              : std::nullopt);
        } catch (const std::out_of_range& e) {
          throw ConfigError(e.what()); // --frame beyond the series: bad input, exit 2
        }
      }();
      export_write(frame, export_format_parse(export_args->format), export_out_resolved(export_args->out));
      std::cout << fmt::format("{}: {} particles at t = {:.6g} s (step {}) as {}\n", export_args->out,
                               frame.particles.size(), frame.time_s, frame.step, export_args->format);
    });
  });
}

} // namespace rubble::cli
