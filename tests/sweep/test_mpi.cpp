// `--backend mpi` under mpirun -np 3 (rank 0 coordinates, two workers) gives the same results as the local
// backend on the same tiny campaign, with the real solver.
#include "sweep/store.hpp"

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

namespace fs = std::filesystem;
using rubble::sweep::Store;

namespace {

int shell(const std::string& cmd, const fs::path& log) {
  const int rc = std::system((cmd + " > '" + log.string() + "' 2>&1").c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  return {std::istreambuf_iterator<char>(in), {}};
}

} // namespace

TEST(Mpi, ThreeRanksGiveTheLocalResults) {
  if (std::system("command -v mpirun > /dev/null 2>&1") != 0) GTEST_SKIP() << "mpirun not installed";
  const auto dir = fs::temp_directory_path() / ("rubble_test_mpi_" + std::to_string(getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const auto yaml = dir / "tiny.yaml";
  std::ofstream(yaml) << "name: tiny-mpi\ndefaults: {N_t: 50, N_p: 5, t_end_tdyn: 0.3}\n"
                         "grid:\n  - {b: 0, P_spin_h: [inf, 6], v_imp_mps: [8, 10]}\n";
  const std::string bin = RUBBLE_BINARY;
  ASSERT_EQ(
      shell("'" + bin + "' run '" + yaml.string() + "' --db '" + (dir / "local.sqlite").string() + "' -j 2",
            dir / "local.log"),
      0)
      << slurp(dir / "local.log");
  ASSERT_EQ(shell("mpirun --allow-run-as-root --oversubscribe -np 3 '" + bin + "' run '" + yaml.string() +
                      "' --backend mpi --heartbeat 2 --db '" + (dir / "mpi.sqlite").string() + "'",
                  dir / "mpi.log"),
            0)
      << slurp(dir / "mpi.log");
  const auto local = Store::open(dir / "local.sqlite", true).outcomes();
  const auto mpi = Store::open(dir / "mpi.sqlite", true).outcomes();
  ASSERT_EQ(local.size(), 4u);
  ASSERT_EQ(mpi.size(), 4u);
  for (std::size_t i = 0; i < local.size(); ++i) {
    EXPECT_EQ(mpi[i].case_id, local[i].case_id);
    // Same binary, same scene, same seed, one thread each: the solver is deterministic, so bit-equal.
    EXPECT_EQ(mpi[i].M_LR_over_M_tot, local[i].M_LR_over_M_tot);
    EXPECT_EQ(mpi[i].bodies.M_t_kg, local[i].bodies.M_t_kg);
    EXPECT_EQ(mpi[i].lon_mass_in_LR_kg, local[i].lon_mass_in_LR_kg);
  }
  // Both workers took part (ranks 1 and 2 recorded in the attempts).
  const auto ranks = Store::open(dir / "mpi.sqlite", true)
                         .query("SELECT COUNT(DISTINCT rank) FROM attempts WHERE status = 'ok'");
  EXPECT_EQ(*ranks.rows[0][0], "2");
}

// A search block (docs/sweep.md) proposes from the database, so MPI ranks search as the local pool does.
TEST(Mpi, SearchProposesTheLocalSpeeds) {
  if (std::system("command -v mpirun > /dev/null 2>&1") != 0) GTEST_SKIP() << "mpirun not installed";
  const auto dir = fs::temp_directory_path() / ("rubble_test_mpi_search_" + std::to_string(getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const auto yaml = dir / "s.yaml";
  std::ofstream(yaml) << "name: s\ndefaults: {N_t: 50, N_p: 5, replicas: 2}\ngrid:\n"
                         "  - {b: 0, P_spin_h: [inf, 3], search: {v_imp_mps: [4, 16], rel_tol: 0.02, "
                         "max_runs: 16}}\n";
  const std::string bin = RUBBLE_BINARY, solver = std::string(" --solver-cmd '") + FAKE_SEARCH_SOLVE + "'";
  ASSERT_EQ(shell("'" + bin + "' run '" + yaml.string() + "' --db '" + (dir / "local.sqlite").string() +
                      "' -j 2" + solver,
                  dir / "local.log"),
            0)
      << slurp(dir / "local.log");
  ASSERT_EQ(shell("mpirun --allow-run-as-root --oversubscribe -np 3 '" + bin + "' run '" + yaml.string() +
                      "' --backend mpi --heartbeat 2 --db '" + (dir / "mpi.sqlite").string() + "'" + solver,
                  dir / "mpi.log"),
            0)
      << slurp(dir / "mpi.log");
  const std::string ids =
      "SELECT group_concat(case_id, ' ') FROM (SELECT case_id FROM cases ORDER BY case_id)";
  const auto local = Store::open(dir / "local.sqlite", true).query(ids).rows.at(0).at(0);
  EXPECT_GT(local.value_or("").size(), 12u * 17u); // more than the first round's 12 ids
  EXPECT_EQ(Store::open(dir / "mpi.sqlite", true).query(ids).rows.at(0).at(0), local);
}
