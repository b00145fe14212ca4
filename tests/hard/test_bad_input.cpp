// Bad input through the real binary (issue 6): every refusal has exit 2 (bad scene) or 1 (I/O) and a
// message that names the problem; nothing is half-written. The parser's own unit tests
// (tests/solver/test_scene_config.cpp) check every key's range; here the CLI path end to end.
#include "hard_cli.hpp"

#include <chrono>
#include <fcntl.h>
#include <gtest/gtest.h>
#include <sqlite3.h>
#include <sys/file.h>
#include <thread>

using hard::SolveRun;
namespace fs = std::filesystem;

namespace {

// A short, cheap run: 0.02 t_dyn of a 60-particle scene.
const std::vector<std::string> kTiny = {"N_t=60", "N_p=6", "t_end_tdyn=0.02", "expect_contact=false"};

std::vector<std::string> tiny(std::vector<std::string> sets) {
  sets.insert(sets.begin(), kTiny.begin(), kTiny.end());
  return sets;
}

// Runs a scene whose file text is `yaml`; expects exit `rc` and `message` in the output.
void scene_expect_refused(const std::string& name, const std::string& yaml, const std::string& message,
                          const std::vector<std::string>& sets = {}, int rc = 2) {
  const auto dir = hard::sandbox_make(name);
  hard::file_write(dir / "scene.yaml", yaml);
  const SolveRun r = hard::solve_cli(dir, sets);
  EXPECT_EQ(r.rc, rc) << name << ": " << r.log;
  EXPECT_NE(r.log.find(message), std::string::npos) << name << ": expected '" << message << "' in\n" << r.log;
  EXPECT_FALSE(fs::exists(r.out / "result.json")) << name;
  EXPECT_FALSE(fs::exists(r.out / "final.h5")) << name;
}

} // namespace

TEST(BadInput, MalformedYaml) {
  scene_expect_refused("yaml", "b: 0\nN_t: [1, 2\n", // the parser notices at the end of the text, line 3
                       "scene.yaml:3: YAML syntax error: end of sequence flow not found");
}

TEST(BadInput, UnknownKeyWithSuggestion) {
  scene_expect_refused("unknown", "N_t: 60\nv_imp: 3\n",
                       "scene.yaml:2: unknown key 'v_imp' (did you mean 'v_imp_mps'?)");
}

TEST(BadInput, WrongTypes) {
  scene_expect_refused("type_str", "v_imp_mps: fast\n", "key 'v_imp_mps': expected a number, got 'fast'");
  scene_expect_refused("type_int", "N_t: 2.5\n", "key 'N_t': expected an integer, got '2.5'");
  scene_expect_refused("type_quoted", "b: \"0.5\"\n", "key 'b'");
}

TEST(BadInput, ZeroOrNegativeSizesAndSpeeds) {
  struct Bad {
    const char* set;
    const char* message;
  };
  const Bad cases[] = {
      {"N_t=0", "--set N_t=0: key 'N_t': must be >= 1, got 0"},
      {"N_t=-5", "--set N_t=-5: key 'N_t': must be >= 1, got -5"},
      {"N_p=0", "key 'N_p': must be >= 1 or -1"},
      {"R_t_m=0", "key 'R_t_m': must be > 0, got 0"},
      {"R_t_m=-1000", "key 'R_t_m': must be > 0, got -1000"},
      {"density_kgm3=0", "key 'density_kgm3': must be > 0, got 0"},
      {"density_kgm3=-2000", "key 'density_kgm3': must be > 0, got -2000"},
      {"v_imp_mps=0", "key 'v_imp_mps': must be > 0, got 0"},
      {"v_imp_mps=-3", "key 'v_imp_mps': must be > 0, got -3"},
  };
  for (const Bad& c : cases) scene_expect_refused("size", "", c.message, tiny({c.set}));
}

TEST(BadInput, ImpactParameterAndAngleRanges) {
  scene_expect_refused("b_hi", "", "key 'b': must be in [-1, 1], got 1.5", tiny({"b=1.5"}));
  scene_expect_refused("b_lo", "", "key 'b': must be in [-1, 1], got -1.01", tiny({"b=-1.01"}));
  scene_expect_refused("d_hi", "", "key 'delta_deg': must be in [0, 180], got 181", tiny({"delta_deg=181"}));
  scene_expect_refused("d_lo", "", "key 'delta_deg': must be in [0, 180], got -1", tiny({"delta_deg=-1"}));
}

TEST(BadInput, SpinBelowBreakUpIsAllowedWithAWarning) {
  const auto dir = hard::sandbox_make("breakup");
  const SolveRun r = hard::solve_cli(dir, tiny({"P_spin_h=2.0"}));
  ASSERT_EQ(r.rc, 0) << r.log;
  const auto& w = r.result["diagnostics"]["warnings"];
  const bool found = std::any_of(w.begin(), w.end(), [](const auto& s) {
    return s.template get<std::string>().find("below the break-up period") != std::string::npos;
  });
  EXPECT_TRUE(found) << w.dump();
  EXPECT_NE(r.log.find("warning: "), std::string::npos) << r.log;
}

TEST(BadInput, UnwritableOutputDirectory) {
  // Running as root, permission bits do not stop writes; a directory below a regular file cannot exist.
  const auto dir = hard::sandbox_make("noout");
  hard::file_write(dir / "afile", "x");
  hard::file_write(dir / "scene.yaml", "");
  const auto out = dir / "afile" / "out";
  const auto c = hard::rubble_cli(
      "solve " + hard::quote((dir / "scene.yaml").string()) +
          " --set N_t=60 --set N_p=6 --set t_end_tdyn=0.02 --set expect_contact=false --set pile_cache=" +
          hard::quote(hard::pile_cache_dir().string()) + " --threads 1 --out " + hard::quote(out.string()),
      dir / "log");
  EXPECT_EQ(c.rc, 1) << c.log;
  EXPECT_NE(c.log.find("error: "), std::string::npos) << c.log;
  EXPECT_NE(c.log.find((dir / "afile").string()), std::string::npos) << "the message names the path\n"
                                                                     << c.log;
  EXPECT_EQ(hard::file_read(dir / "afile"), "x");
}

TEST(BadInput, UnwritableOutputDirectoryIsReportedBeforeTheRun) {
  // A 3 t_dyn run with an impossible --out must stop before building piles or simulating: no "piles:" line.
  const auto dir = hard::sandbox_make("noout-early");
  hard::file_write(dir / "afile", "x");
  hard::file_write(dir / "scene.yaml", "");
  const auto c = hard::rubble_cli("solve " + hard::quote((dir / "scene.yaml").string()) +
                                      " --set N_t=60 --set N_p=6 --set t_end_tdyn=3 --set pile_cache=" +
                                      hard::quote(hard::pile_cache_dir().string()) + " --threads 1 --out " +
                                      hard::quote((dir / "afile" / "out").string()),
                                  dir / "log");
  EXPECT_EQ(c.rc, 1) << c.log;
  EXPECT_EQ(c.log.find("piles:"), std::string::npos) << c.log;
}

TEST(BadInput, UnwritablePileCache) {
  const auto dir = hard::sandbox_make("nocache");
  hard::file_write(dir / "afile", "x");
  const SolveRun r = hard::solve_cli(dir, {"N_t=37", "N_p=4", "t_end_tdyn=0.02", "expect_contact=false",
                                           "pile_cache=" + (dir / "afile" / "c").string()});
  EXPECT_EQ(r.rc, 1) << r.log;
  EXPECT_NE(r.log.find("cannot write the pile cache"), std::string::npos) << r.log;
  EXPECT_NE(r.log.find("RUBBLE_PILE_CACHE"), std::string::npos) << "the message says how to fix it\n"
                                                                << r.log;
  EXPECT_FALSE(fs::exists(r.out / "result.json"));
}

TEST(BadInput, CorruptedPileCacheIsRebuiltAndGivesTheSameResult) {
  const auto dir = hard::sandbox_make("corrupt");
  const auto cache = dir / "cache";
  const auto sets = tiny({"pile_cache=" + cache.string(), "N_t=41", "N_p=5"});
  const SolveRun first = hard::solve_cli(dir, sets, 1, "", "out1");
  ASSERT_EQ(first.rc, 0) << first.log;
  int truncated = 0;
  for (const auto& e : fs::directory_iterator(cache))
    if (e.path().extension() == ".h5") {
      fs::resize_file(e.path(), fs::file_size(e.path()) / 2);
      ++truncated;
    }
  ASSERT_EQ(truncated, 2); // target and projectile
  const SolveRun second = hard::solve_cli(dir, sets, 1, "", "out2");
  ASSERT_EQ(second.rc, 0) << second.log;
  EXPECT_NE(second.log.find("is unusable"), std::string::npos) << second.log;
  EXPECT_NE(second.log.find("rebuilding it"), std::string::npos) << second.log;
  // The rebuilt piles are the same (the builder is deterministic from the seed), so is the run.
  EXPECT_EQ(first.result["outcome"], second.result["outcome"]);
  EXPECT_EQ(first.result["diagnostics"]["energy_ledger_J"], second.result["diagnostics"]["energy_ledger_J"]);
  const auto a = rubble::particles_read_h5(first.out / "final.h5");
  const auto b = rubble::particles_read_h5(second.out / "final.h5");
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) ASSERT_EQ(a.pos.get(i), b.pos.get(i)) << i;
  // And the cache is whole again: a third run reads it without a warning.
  const SolveRun third = hard::solve_cli(dir, sets, 1, "", "out3");
  ASSERT_EQ(third.rc, 0);
  EXPECT_EQ(third.log.find("unusable"), std::string::npos) << third.log;
}

TEST(BadInput, DiskFullDuringWriteLeavesNoHalfResult) {
  // RLIMIT_FSIZE stands in for a full disk: with SIGXFSZ ignored, a write past the limit fails with EFBIG
  // as it would with ENOSPC. `ulimit -f 8` is 4 KiB (512-byte blocks); final.h5 of 66 particles is larger,
  // so its write fails and the atomic writer must leave nothing behind. The piles are cached first (an
  // uncached pile would fail its own write instead).
  const auto dir = hard::sandbox_make("diskfull");
  ASSERT_EQ(hard::solve_cli(dir, tiny({}), 1, "", "warm").rc, 0);
  const SolveRun r = hard::solve_cli(dir, tiny({}), 1, "trap '' XFSZ; ulimit -f 8;");
  EXPECT_NE(r.rc, 0) << r.log;
  EXPECT_NE(r.log.find("error: "), std::string::npos) << r.log;
  EXPECT_FALSE(fs::exists(r.out / "result.json"));
  EXPECT_FALSE(fs::exists(r.out / "final.h5"));
  if (fs::exists(r.out))
    for (const auto& e : fs::directory_iterator(r.out)) ADD_FAILURE() << "left behind: " << e.path();
}

TEST(BadInput, DiskFullDuringTheRunStopsItAtOnce) {
  // The snapshot series fills the disk mid-run (1000 frames, ~5 KiB each, under a 100 KiB file size limit;
  // final.h5 alone would fit): the frame that hits the limit stops the run with exit 1 and one message that
  // says so, instead of every later frame failing too and a crash in HDF5's clean-up at exit (issue 26); and
  // nothing half-written is left (the series' temporary file goes with it).
  const auto dir = hard::sandbox_make("diskfull_run");
  ASSERT_EQ(hard::solve_cli(dir, tiny({}), 1, "", "warm").rc, 0);
  const SolveRun r = hard::solve_cli(dir, tiny({"snapshot_frames=1000"}), 1, "trap '' XFSZ; ulimit -f 200;");
  EXPECT_EQ(r.rc, 1) << r.log; // an I/O error (docs/result.md)
  EXPECT_NE(r.log.find("file size limit"), std::string::npos) << r.log;
  std::size_t errors = 0;
  for (std::size_t at = r.log.find("error:"); at != std::string::npos; at = r.log.find("error:", at + 1))
    ++errors;
  EXPECT_EQ(errors, 1u) << r.log;
  EXPECT_EQ(r.log.find("done:"), std::string::npos) << r.log; // stopped, not run to its end
  if (fs::exists(r.out))
    for (const auto& e : fs::directory_iterator(r.out)) ADD_FAILURE() << "left behind: " << e.path();
}

// ---- Results database (rubble run / rubble results) ----
// Already covered by the sweep's own tests and not repeated here (docs/stability.md): kill -9 and resume,
// SIGINT, a campaign edited between runs (Runner.DryRunListsCasesAndEndsWithTheCount: new case added, old
// results kept), a bad result file changing nothing (Store.ABadResultFileChangesNothing), read-only queries
// during a run (Runner.QueryWorksDuringARunAndRefusesWrites).

namespace {

const std::string kFakeSolve = std::string(RUBBLE_SOURCE_DIR) + "/tests/sweep/fake_solve.sh";

fs::path campaign_write(const fs::path& dir) {
  hard::file_write(dir / "c.yaml", "name: dbtest\ndefaults: {N_t: 50, N_p: 5}\n"
                                   "grid:\n  - {b: 0, P_spin_h: inf, v_imp_mps: [5, 6]}\n");
  return dir / "c.yaml";
}

hard::CliRun run_cli(const fs::path& dir, const fs::path& db, const std::string& name) {
  return hard::rubble_cli("run " + hard::quote(campaign_write(dir).string()) + " --db " +
                              hard::quote(db.string()) + " -j 2 --solver-cmd " + hard::quote(kFakeSolve),
                          dir / (name + ".log"), "FAKE_SLEEP=0");
}

} // namespace

TEST(BadInput, CorruptedDatabaseIsRefusedAndLeftAsIs) {
  const auto dir = hard::sandbox_make("dbcorrupt");
  const auto db = dir / "r.sqlite";
  ASSERT_EQ(run_cli(dir, db, "first").rc, 0);
  // Overwrite the header and the first pages: the file is no longer an SQLite database.
  std::string bytes = hard::file_read(db);
  ASSERT_GT(bytes.size(), 4096u);
  for (std::size_t i = 0; i < 4096; ++i) bytes[i] = static_cast<char>(0xA5 ^ (i * 31));
  hard::file_write(db, bytes);
  for (const std::string cmd : {"run", "results", "status"}) {
    const auto c = cmd == "run" ? run_cli(dir, db, "again")
                                : hard::rubble_cli(cmd + " --db " + hard::quote(db.string()), dir / "q.log");
    EXPECT_NE(c.rc, 0) << cmd << ": " << c.log;
    EXPECT_NE(c.log.find("error: "), std::string::npos) << cmd << ": " << c.log;
    EXPECT_NE(c.log.find(db.string()), std::string::npos) << cmd << ": the message names the file\n" << c.log;
    EXPECT_NE(c.log.find("not a database"), std::string::npos) << cmd << ": the message says why\n" << c.log;
    EXPECT_EQ(hard::file_read(db), bytes) << cmd << " wrote to a corrupted database";
  }
}

TEST(BadInput, DatabaseInUseByAnotherRunIsRefused) {
  const auto dir = hard::sandbox_make("dblocked");
  const auto db = dir / "r.sqlite";
  ASSERT_EQ(run_cli(dir, db, "first").rc, 0);
  const std::string before = hard::file_read(db);
  // The runner's own lock (sweep/runner.cpp): an flock on the database file held by a live `rubble run`.
  const int fd = ::open(db.c_str(), O_RDWR);
  ASSERT_GE(fd, 0);
  ASSERT_EQ(flock(fd, LOCK_EX | LOCK_NB), 0);
  const auto c = run_cli(dir, db, "second");
  ::close(fd);
  EXPECT_NE(c.rc, 0) << c.log;
  EXPECT_NE(c.log.find("another `rubble run` is using this database"), std::string::npos) << c.log;
  EXPECT_EQ(hard::file_read(db), before) << "a refused run changed the database";
}

TEST(BadInput, DatabaseLockedBrieflyByAWriterIsWaitedFor) {
  // An SQLite write lock held by another process (here: this one) for 2 s: the store's busy timeout (30 s)
  // waits for it instead of failing, then the run completes.
  const auto dir = hard::sandbox_make("dbbusy");
  const auto db = dir / "r.sqlite";
  ASSERT_EQ(run_cli(dir, db, "first").rc, 0);
  sqlite3* h = nullptr;
  ASSERT_EQ(sqlite3_open(db.c_str(), &h), SQLITE_OK);
  ASSERT_EQ(sqlite3_exec(h, "BEGIN EXCLUSIVE", nullptr, nullptr, nullptr), SQLITE_OK);
  std::thread release([h] {
    std::this_thread::sleep_for(std::chrono::seconds(2));
    sqlite3_exec(h, "COMMIT", nullptr, nullptr, nullptr);
  });
  const auto t0 = std::chrono::steady_clock::now();
  hard::file_write(dir / "c2.yaml", "name: dbtest\ndefaults: {N_t: 50, N_p: 5}\n"
                                    "grid:\n  - {b: 0, P_spin_h: inf, v_imp_mps: [5, 6, 7]}\n");
  const auto c = hard::rubble_cli("run " + hard::quote((dir / "c2.yaml").string()) + " --db " +
                                      hard::quote(db.string()) + " --solver-cmd " + hard::quote(kFakeSolve),
                                  dir / "busy.log", "FAKE_SLEEP=0");
  const double waited = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  release.join();
  sqlite3_close(h);
  EXPECT_EQ(c.rc, 0) << c.log;
  EXPECT_GE(waited, 1.5) << "the run should have waited for the lock";
  EXPECT_NE(c.log.find("3 cases"), std::string::npos) << c.log;
}
