// `rubble solve` and `rubble build-pile`.
#include "cli/commands.hpp"
#include "solver/pile_builder.hpp"
#include "solver/progress.hpp"
#include "solver/scene_config.hpp"
#include "solver/simulation.hpp"
#include "solver/solve.hpp"

#include <cmath>
#include <fmt/format.h>
#include <iostream>
#include <numbers>

namespace rubble::cli {
namespace {

// Exit codes (docs/result.md): 1 internal or I/O error, 2 bad input, 3 numerically unstable run.
template <class F>
void run_guarded(F&& body) {
  try {
    body();
  } catch (const ConfigError& e) {
    std::cerr << "error: " << e.what() << "\n";
    set_exit_code(2);
  } catch (const SolverError& e) {
    std::cerr << "error: unstable run: " << e.what() << "\n";
    set_exit_code(3);
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    set_exit_code(1);
  }
}

struct SolveArgs {
  std::string scene;
  std::vector<std::string> overrides;
  int threads = 0;
  std::string out;
  bool quiet = false;
};

struct PileArgs {
  std::string scene;
  std::vector<std::string> overrides;
  int threads = 0;
};

} // namespace

void register_solver_commands(CLI::App& app) {
  auto solve_args = std::make_shared<SolveArgs>();
  CLI::App* solve =
      app.add_subcommand("solve", "Run one collision scene; writes DIR/result.json and DIR/final.h5");
  solve->add_option("scene", solve_args->scene, "Scene YAML file (docs/scene.md)")
      ->required()
      ->check(CLI::ExistingFile);
  solve->add_option("--set", solve_args->overrides, "Override a scene key: key=value (repeatable)");
  solve->add_option("--threads", solve_args->threads, "OpenMP threads (default: all cores)")
      ->check(CLI::NonNegativeNumber);
  solve->add_option("--out", solve_args->out, "Output directory")->required();
  solve->add_flag("--quiet", solve_args->quiet, "No log lines or progress on stderr");
  solve->callback([solve_args] {
    run_guarded([&] {
      const SceneParams params = scene_load(solve_args->scene, solve_args->overrides);
      SolveOptions opt;
      opt.out_dir = solve_args->out;
      opt.threads = solve_args->threads;
      opt.log = !solve_args->quiet;
      opt.progress = !solve_args->quiet && stderr_is_terminal();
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
  pile->add_option("--threads", pile_args->threads, "OpenMP threads")->check(CLI::NonNegativeNumber);
  pile->callback([pile_args] {
    run_guarded([&] {
      const ScenePiles piles =
          scene_piles_obtain(scene_load(pile_args->scene, pile_args->overrides), pile_args->threads);
      const Pile& t = piles.target;
      const Pile& p = piles.projectile;
      for (const auto* pl : {&t, &p}) {
        std::cout << fmt::format(
            "{}: N = {}, bulk radius {:.2f} m, bulk density {:.1f} kg/m^3, packing fraction "
            "{:.4f}, particle radius {:.3f} m, {} ({} build steps)\n  {}\n",
            pl == &t ? "target" : "projectile", pl->particles.size(), pl->measure.bulk_radius,
            pl->measure.bulk_density, pl->measure.packing_fraction, pl->particles.radius[0],
            pl->from_cache ? "cached" : fmt::format("built in {:.1f} s", pl->build_seconds), pl->build_steps,
            pl->cache_file.string());
      }
    });
  });
}

} // namespace rubble::cli
