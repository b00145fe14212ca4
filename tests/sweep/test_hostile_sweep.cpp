// Hostile input for the sweep and the results database (issue 11; docs/stability.md "Hostile input"):
// edited campaigns, foreign result files, the runner's lock, read-only queries, imports, grid sizes.
#include "solver/io/hdf5_io.hpp"
#include "sweep/sqlite_db.hpp"
#include "sweep/store.hpp"
#include "tests/sweep/sweep_cli.hpp"

#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <fcntl.h>
#include <filesystem>
#include <fmt/format.h>
#include <fstream>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <sqlite3.h>
#include <sstream>
#include <sys/resource.h>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>

namespace fs = std::filesystem;
using rubble::sweep::Store;

namespace {

using rubble::test::count;
using rubble::test::quote;
using rubble::test::rubble_cli;
using rubble::test::Sandbox;

std::string fake() {
  return std::string(" --solver-cmd ") + quote(FAKE_SOLVE) + " --backoff 0.1";
}

std::string campaign_yaml(const std::string& name, const std::string& speeds, const std::string& more = "") {
  return "name: " + name + "\ndefaults: {N_t: 50, N_p: 5}\ngrid:\n  - {b: 0, P_spin_h: inf, v_imp_mps: [" +
         speeds + "]" + more + "}\n";
}

std::string run(const Sandbox& box, const fs::path& yaml, const std::string& extra = "", int* rc = nullptr) {
  std::string out;
  const int code =
      rubble_cli("run " + quote(yaml.string()) + " --db " + quote(box.db().string()) + fake() + " " + extra,
                 &out, "FAKE_SLEEP=0");
  if (rc) *rc = code;
  return out;
}

// Writes c.yaml (campaign_yaml's) and runs it with the fake solver; the exit code.
int campaign_run(const Sandbox& box, const std::string& name, const std::string& speeds,
                 const std::string& more = "") {
  int rc = -1;
  run(box, box.write("c.yaml", campaign_yaml(name, speeds, more)), "", &rc);
  return rc;
}

} // namespace

TEST(HostileSweep, EditedCampaignIsItsCurrentFile) {
  Sandbox box("edit");
  const auto yaml = box.write("c.yaml", campaign_yaml("edit", "5, 6, 7"));
  int rc = -1;
  run(box, yaml, "", &rc);
  ASSERT_EQ(rc, 0);
  box.write("c.yaml", campaign_yaml("edit", "5, 8", ", eps_n: 0.5"));
  const auto out = run(box, yaml, "", &rc);
  ASSERT_EQ(rc, 0) << out;
  // Said, not silent: 3 cases of the previous file (all done) are no longer in the campaign.
  EXPECT_NE(out.find("campaign 'edit': 3 case(s) of its previous file (3 done) are not in this one"),
            std::string::npos)
      << out;
  std::string csv;
  ASSERT_EQ(rubble_cli("results --db " + quote(box.db().string()) + " --campaign edit --format csv", &csv),
            0);
  // The two cases of the current file, not five: the old ones are kept (their results too) but superseded.
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 3) << csv;
  auto s = Store::open(box.db(), true);
  EXPECT_EQ(count(s, "SELECT COUNT(*) FROM campaign_cases WHERE superseded_unix IS NOT NULL"), 3);
  EXPECT_EQ(count(s, "SELECT COUNT(*) FROM results"), 5);
  std::string status;
  rubble_cli("status --db " + quote(box.db().string()) + " --campaign edit", &status);
  EXPECT_NE(status.find("2 cases: 2 done"), std::string::npos) << status;
}

TEST(HostileSweep, AnalyzeNeverPoolsDifferentPhysicsAndResultsShowTheKey) {
  Sandbox box("pool");
  const auto yaml = box.write("c.yaml", "name: pool\ndefaults: {N_t: 50, N_p: 5}\ngrid:\n"
                                        "  - {b: 0, P_spin_h: inf, v_imp_mps: [5, 6, 7], eps_n: 0.5}\n"
                                        "  - {b: 0, P_spin_h: inf, v_imp_mps: [5, 6, 7], eps_n: 0.8}\n");
  int rc = -1;
  run(box, yaml, "", &rc);
  ASSERT_EQ(rc, 0);
  std::string out;
  EXPECT_EQ(rubble_cli("analyze --db " + quote(box.db().string()) + " --campaign pool --out " +
                           quote((box.dir / "a").string()),
                       &out),
            0)
      << out;
  // Each setting on its own (issue 10: was a refusal), none of them pooled; no ladder (N_t is the same).
  EXPECT_NE(out.find("differ in eps_n (0.5, 0.8)"), std::string::npos) << out;
  EXPECT_TRUE(fs::exists(box.dir / "a" / "eps_n-0.5" / "summary.json")) << out;
  EXPECT_TRUE(fs::exists(box.dir / "a" / "eps_n-0.8" / "summary.json")) << out;
  EXPECT_FALSE(fs::exists(box.dir / "a" / "ladder.csv")) << out;
  ASSERT_EQ(rubble_cli("results --db " + quote(box.db().string()) + " --format csv", &out), 0);
  EXPECT_NE(out.substr(0, out.find('\n')).find(",eps_n"), std::string::npos) << out;
}

TEST(HostileSweep, AnalyzePoolsTheReplicasOfOneSetting) {
  // Replicas are other targets of the same physics (issue 10): the pooling check must not count `replica`
  // as a physics key (it did, and the README's main job stopped at analyze).
  Sandbox box("replicas");
  const auto yaml = box.write("c.yaml", "name: reps\ndefaults: {N_t: 50, N_p: 5, replicas: 2}\ngrid:\n"
                                        "  - {b: 0, P_spin_h: inf, v_imp_mps: [5, 6, 7]}\n");
  int rc = -1;
  run(box, yaml, "", &rc);
  ASSERT_EQ(rc, 0);
  std::string out;
  rubble_cli("analyze --db " + quote(box.db().string()) + " --campaign reps --out " +
                 quote((box.dir / "a").string()),
             &out);
  EXPECT_EQ(out.find("differ in"), std::string::npos) << out;
}

TEST(HostileSweep, ForeignResultFilesAreNotRecorded) {
  Sandbox box("foreign");
  // v 16: the fake solver writes the result of another scene (seed 999): refused, not done.
  const auto yaml = box.write("c.yaml", campaign_yaml("foreign", "5, 16"));
  int rc = -1;
  const auto out = run(box, yaml, "--retries 0", &rc);
  EXPECT_EQ(rc, 1) << out;
  auto s = Store::open(box.db(), true);
  EXPECT_EQ(count(s, "SELECT COUNT(*) FROM cases WHERE state = 'done'"), 1);
  EXPECT_EQ(count(s, "SELECT COUNT(*) FROM attempts WHERE error LIKE '%of another scene%'"), 1);
  // A result.json copied into a pending case's directory is not "recovered": the case runs.
  const auto yaml2 = box.write("d.yaml", campaign_yaml("copied", "9"));
  std::string dry;
  rubble_cli("run " + quote(yaml2.string()) + " --db " + quote(box.db().string()) + " --dry-run", &dry);
  const std::string id = dry.substr(0, 16),
                    done_id =
                        s.query("SELECT case_id FROM cases WHERE state = 'done'").rows.at(0).at(0).value();
  const fs::path dir = box.dir / "r.cases" / id;
  fs::create_directories(dir);
  fs::copy_file(box.dir / "r.cases" / done_id / "result.json", dir / "result.json");
  run(box, yaml2, "", &rc);
  EXPECT_EQ(rc, 0);
  auto s2 = Store::open(box.db(), true);
  EXPECT_EQ(count(s2, "SELECT COUNT(*) FROM attempts WHERE status = 'recovered'"), 0);
  EXPECT_TRUE(fs::exists(dir / "completions")); // it really ran
  EXPECT_TRUE(fs::exists(dir / "result.json.rejected"));
}

TEST(HostileSweep, LockIsOnTheDatabaseItself) {
  Sandbox box("lock");
  const auto yaml = box.write("c.yaml", campaign_yaml("lock", "5"));
  fs::create_symlink(box.db(), box.dir / "link.sqlite");
  // Two runners at once on a new database: the loser gets the lock message, never a schema error.
  const std::string cmd = "run " + quote(yaml.string()) + " --db ";
  std::string out1, out2;
  std::thread first([&] { rubble_cli(cmd + quote(box.db().string()) + fake(), &out1, "FAKE_SLEEP=2"); });
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  std::string out_link;
  const int rc_link =
      rubble_cli(cmd + quote((box.dir / "link.sqlite").string()) + fake(), &out_link, "FAKE_SLEEP=0");
  first.join();
  EXPECT_NE(rc_link, 0) << out_link;
  EXPECT_NE(out_link.find("another `rubble run` is using this database"), std::string::npos) << out_link;
  EXPECT_FALSE(fs::exists(box.dir / "r.sqlite.lock"));
  auto s = Store::open(box.db(), true);
  EXPECT_EQ(count(s, "SELECT COUNT(*) FROM attempts WHERE status = 'lost'"), 0);
  EXPECT_EQ(count(s, "SELECT COUNT(*) FROM attempts"), 1);
}

TEST(HostileSweep, QueryRunsOneReadOnlyStatementAndStreamsCsv) {
  Sandbox box("query");
  ASSERT_EQ(campaign_run(box, "query", "5, 6"), 0);
  const std::string db = " --db " + quote(box.db().string()) + " ";
  std::string out;
  const auto copy = box.dir / "copy.sqlite";
  EXPECT_EQ(rubble_cli("query" + db + "\"VACUUM INTO '" + copy.string() + "'\"", &out), 2) << out;
  EXPECT_FALSE(fs::exists(copy));
  EXPECT_NE(rubble_cli("query" + db + "\"SELECT 1; DELETE FROM cases\"", &out), 0) << out;
  EXPECT_NE(out.find("exactly one SQL statement"), std::string::npos) << out;
  EXPECT_NE(rubble_cli("query" + db + "\"ATTACH '" + (box.dir / "x.sqlite").string() + "' AS x\"", &out), 0);
  EXPECT_FALSE(fs::exists(box.dir / "x.sqlite"));
  EXPECT_EQ(count(Store::open(box.db(), true), "SELECT COUNT(*) FROM cases"), 2);
  ASSERT_EQ(
      rubble_cli("query" + db + "--csv \"SELECT v_imp_mps FROM cases ORDER BY 1; -- the speeds\"", &out), 0)
      << out;
  EXPECT_EQ(out, "v_imp_mps\n5.0\n6.0\n");
}

TEST(HostileSweep, ReportCommandsAnswerPrecisely) {
  Sandbox box("report");
  ASSERT_EQ(campaign_run(box, "report", "5"), 0);
  const std::string db = " --db " + quote(box.db().string());
  std::string out;
  EXPECT_EQ(rubble_cli("results" + db + " --campaign nope", &out), 2) << out;
  EXPECT_NE(out.find("no campaign 'nope'"), std::string::npos) << out;
  EXPECT_EQ(rubble_cli("status" + db + " --campaign nope", &out), 2) << out;
  ASSERT_EQ(rubble_cli("results" + db + " --format json", &out), 0) << out;
  EXPECT_NE(out.find("\"N_t\": 50,"), std::string::npos) << out; // an integer, not 50.0
  EXPECT_NE(rubble_cli("status --db " + quote(box.dir.string()), &out), 0);
  EXPECT_NE(out.find("is a directory"), std::string::npos) << out;
  // A database in a directory nobody may write to (an archived copy) can still be read.
  if (geteuid() == 0 && fs::exists("/usr/bin/setpriv")) {
    fs::permissions(box.dir, fs::perms::owner_all | fs::perms::group_read | fs::perms::group_exec |
                                 fs::perms::others_read | fs::perms::others_exec);
    fs::permissions(box.db(), fs::perms::owner_read | fs::perms::owner_write | fs::perms::group_read |
                                  fs::perms::others_read);
    // As archived: no -wal / -shm beside it (the runner is done; our own reads above made them).
    fs::remove(box.db().string() + "-shm");
    fs::remove(box.db().string() + "-wal");
    EXPECT_EQ(rubble_cli("results" + db, &out, "setpriv --reuid=65534 --regid=65534 --clear-groups"), 0)
        << out;
    EXPECT_NE(out.find("(1 row)"), std::string::npos) << out;
  }
}

TEST(HostileSweep, GridIsCountedBeforeItIsExpanded) {
  Sandbox box("grid");
  // Five lists of 100 values through one anchor: 1e10 cases from a 1 KB file.
  std::string values;
  for (int i = 1; i <= 100; ++i) values += (i > 1 ? ", " : "") + std::to_string(i);
  const auto yaml = box.write("c.yaml", "name: big\ngrid:\n  - {v_imp_mps: &v [" + values +
                                            "], v_max_mps: *v, seed: *v, N_t: *v, eps_n: [0.5]}\n");
  std::string out;
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_EQ(
      rubble_cli("run " + quote(yaml.string()) + " --db " + quote(box.db().string()) + " --dry-run", &out), 2)
      << out;
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 5.0);
  EXPECT_NE(out.find("expands to at least 1e+08 cases"), std::string::npos) << out;
  EXPECT_NE(out.find("--max-cases"), std::string::npos) << out;
}

TEST(HostileSweep, ADryRunOfALargeGridStaysSmall) {
  // issue 26, W17: each case held its scene as JSON (~5 KB): 1e5 cases took 590 MB and a bad_alloc abort
  // under ulimit -v. The scene is now made when asked (~0.75 KB per case measured: 91 MB for 1e5). 2e4 cases
  // here: ~30 MB with the fix, over 120 MB without; the bound 70 MB sits between.
  Sandbox box("large");
  std::string v;
  for (int i = 0; i < 200; ++i) v += fmt::format("{}{:.2f}", i ? ", " : "", 5 + 0.1 * i);
  const auto yaml =
      box.write("c.yaml", "name: large\ndefaults: {N_t: 50, N_p: 5}\ngrid:\n  - {b: [0, 0.1, 0.2, 0.3, "
                          "0.4, 0.5, 0.6, 0.7, 0.8, 0.9], P_spin_h: [3, 4, 5, 6, 7, 8, 9, 10, 11, "
                          "12], v_imp_mps: [" +
                              v + "]}\n");
  std::string out;
  ASSERT_EQ(
      rubble_cli("run " + quote(yaml.string()) + " --db " + quote(box.db().string()) + " --dry-run", &out), 0)
      << out.substr(0, 2000);
  EXPECT_NE(out.find("20000 cases (0 done, 20000 pending)"), std::string::npos)
      << out.substr(out.size() - 2000);
  rusage usage{};
  getrusage(RUSAGE_CHILDREN, &usage);
  EXPECT_LT(usage.ru_maxrss, 70 * 1024) << "max RSS of the dry run, KiB";
}

TEST(HostileSweep, ReimportReplacesTheCampaignsRows) {
  Sandbox box("import");
  const std::string header = "b,delta_deg,P_spin_h,v_imp_mps,M_LR_over_M_tot\n";
  fs::create_directories(box.dir / "a");
  fs::create_directories(box.dir / "b");
  const auto a =
      box.write("a/table.csv", "\xEF\xBB\xBF" + header + "0,90,inf,5,0.9\n0,90,inf,6,0.8\n0,90,inf,7,0.7\n");
  const auto b = box.write("b/table.csv", header + "0,90,inf,5,0.5\n");
  const std::string db = " --db " + quote(box.db().string());
  std::string out;
  ASSERT_EQ(rubble_cli("import " + quote(a.string()) + db + " --campaign A", &out), 0) << out; // BOM accepted
  ASSERT_EQ(rubble_cli("import " + quote(b.string()) + db + " --campaign B", &out), 0) << out;
  box.write("a/table.csv", header + "0,90,inf,5,0.9\n");
  ASSERT_EQ(rubble_cli("import " + quote(a.string()) + db + " --campaign A", &out), 0) << out;
  auto s = Store::open(box.db(), true);
  EXPECT_EQ(s.outcomes("A").size(), 1u); // the shorter file left no stale rows
  ASSERT_EQ(s.outcomes("B").size(), 1u); // same base name, other campaign: untouched
  EXPECT_DOUBLE_EQ(s.outcomes("B")[0].M_LR_over_M_tot, 0.5);
  EXPECT_EQ(count(s, "SELECT COUNT(*) FROM results"), 2);
  const auto tiny = box.write("tiny.csv", header + "0,90,inf,1e-400,0.9\n");
  EXPECT_EQ(rubble_cli("import " + quote(tiny.string()) + db + " --campaign C", &out), 2);
  EXPECT_NE(out.find("out of the range of double precision"), std::string::npos) << out;
  // A header-only file does not wipe the campaign's rows ("imported 0 row(s)" used to): bad input, unchanged.
  box.write("a/table.csv", header);
  EXPECT_EQ(rubble_cli("import " + quote(a.string()) + db + " --campaign A", &out), 2) << out;
  EXPECT_NE(out.find("no rows (a header only): nothing imported, campaign 'A' unchanged"), std::string::npos)
      << out;
  EXPECT_EQ(Store::open(box.db(), true).outcomes("A").size(), 1u);
  // A campaign that `rubble run` fills is not mixed with imported rows.
  const auto yaml = box.write("c.yaml", campaign_yaml("ran", "5"));
  ASSERT_EQ(rubble_cli("run " + quote(yaml.string()) + db + fake(), &out, "FAKE_SLEEP=0"), 0) << out;
  EXPECT_EQ(rubble_cli("import " + quote(b.string()) + db + " --campaign ran", &out), 2) << out;
  EXPECT_NE(out.find("--campaign ran: the campaign holds 1 case(s) that `rubble run` made"),
            std::string::npos)
      << out;
}

TEST(HostileSweep, RunCreatesTheDatabaseDirectory) {
  Sandbox box("mkdir");
  const auto yaml = box.write("c.yaml", campaign_yaml("mkdir", "5"));
  const fs::path db = box.dir / "runs" / "new" / "r.sqlite"; // neither folder exists
  std::string out;
  ASSERT_EQ(rubble_cli("run " + quote(yaml.string()) + " --db " + quote(db.string()) + fake(), &out,
                       "FAKE_SLEEP=0"),
            0)
      << out;
  EXPECT_EQ(count(Store::open(db, true), "SELECT COUNT(*) FROM cases WHERE state = 'done'"), 1);
  // Where it cannot be made, the error names the folder.
  box.write("file", "");
  EXPECT_EQ(rubble_cli("run " + quote(yaml.string()) + " --db " +
                           quote((box.dir / "file/x/r.sqlite").string()) + fake(),
                       &out),
            1);
  EXPECT_NE(out.find("cannot create the database's directory " + (box.dir / "file/x").string()),
            std::string::npos)
      << out;
}

TEST(HostileSweep, RerunWaitsForTheRunnerHoldingTheDatabase) {
  Sandbox box("rerun_lock");
  const auto a = box.write("a.yaml", campaign_yaml("a", "5"));
  std::string first;
  ASSERT_EQ(rubble_cli("run " + quote(a.string()) + " --db " + quote(box.db().string()) + fake(), &first,
                       "FAKE_SLEEP=0"),
            0)
      << first;
  auto s = Store::open(box.db(), true);
  const std::string id = s.query("SELECT case_id FROM cases").rows.at(0).at(0).value();
  // Another campaign's runner holds the database for a few seconds.
  const auto b = box.write("b.yaml", campaign_yaml("b", "6"));
  const std::string runner = quote(RUBBLE_BINARY) + " run " + quote(b.string()) + " --db " +
                             quote(box.db().string()) + fake() + " > " + quote((box.dir / "b.log").string()) +
                             " 2>&1";
  std::thread other([&] { std::system(("FAKE_SLEEP=3 " + runner).c_str()); });
  for (int i = 0; i < 100 && count(s, "SELECT COUNT(*) FROM cases WHERE state = 'running'") == 0; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  std::string out;
  const int rc_rerun =
      rubble_cli("run " + quote(a.string()) + " --db " + quote(box.db().string()) + fake() + " --rerun " + id,
                 &out, "FAKE_SLEEP=0");
  other.join();
  EXPECT_NE(rc_rerun, 0) << out;
  EXPECT_NE(out.find("another `rubble run` is using this database"), std::string::npos) << out;
  // The done case was not reset under the running campaign (the old lock was a file nobody else took).
  EXPECT_EQ(count(s, "SELECT COUNT(*) FROM cases WHERE case_id = '" + id + "' AND state = 'done'"), 1);
  EXPECT_FALSE(fs::exists(box.dir / "r.sqlite.lock"));
}

namespace {

// Runs the campaign with the real solver (the default --solver-cmd) and the given options.
bool same_bytes(const rubble::Vec3Array& a, const rubble::Vec3Array& b) {
  const auto eq = [](const std::vector<double>& x, const std::vector<double>& y) {
    return x.size() == y.size() && std::memcmp(x.data(), y.data(), x.size() * sizeof(double)) == 0;
  };
  return eq(a.x, b.x) && eq(a.y, b.y) && eq(a.z, b.z);
}

nlohmann::json json_read(const fs::path& p) {
  std::ifstream in(p);
  return nlohmann::json::parse(in);
}

} // namespace

TEST(HostileSweep, UnstableCaseIsNotRetriedAndKeepsWhatItWrote) {
  Sandbox box("unstable");
  // A valid scene whose run goes bad at step ~25 (a NaN put into a velocity by the test hook
  // RUBBLE_TEST_NAN_AT_STEP, which reaches the campaign's solves): exit 3 (the scene that used to explode by
  // itself, an unresolved tangential spring, is now refused at set-up: tests/hard/test_hostile.cpp).
  const auto yaml = box.write("c.yaml", "name: unstable\ndefaults: {N_t: 50, N_p: 5, t_end_tdyn: 0.3, "
                                        "snapshot_every: 10, gravity_every: 10, pile_cache: " +
                                            (box.dir / "piles").string() + "}\ngrid:\n  - {v_imp_mps: 9}\n");
  std::string out;
  EXPECT_EQ(rubble_cli("run " + quote(yaml.string()) + " --db " + quote(box.db().string()) +
                           " -t 1 --retries 2 --backoff 0.05",
                       &out, "RUBBLE_TEST_NAN_AT_STEP=25"),
            1)
      << out;
  auto s = Store::open(box.db(), true);
  const auto a = s.query("SELECT a.exit_code, a.error, c.state, c.case_id FROM attempts a JOIN cases c ON "
                         "c.case_id = a.case_id");
  ASSERT_EQ(a.rows.size(), 1u) << out; // deterministic: one attempt, not three
  EXPECT_EQ(*a.rows[0][0], "3");
  EXPECT_NE(a.rows[0][1]->find("unstable run"), std::string::npos) << *a.rows[0][1];
  EXPECT_EQ(*a.rows[0][2], "failed");
  const fs::path dir = box.dir / "r.cases" / *a.rows[0][3];
  EXPECT_FALSE(fs::exists(dir / "result.json"));
  EXPECT_EQ(rubble::particles_read_h5(dir / "failed.h5").size(), 55u); // the last state
  EXPECT_GE(rubble::snapshots_count_h5(dir / "snapshots.h5"), 2u);     // steps 0 and 10 at least
}

TEST(HostileSweep, TimedOutCaseResumesFromItsCheckpointBitIdentically) {
  Sandbox box("timeout_resume");
  const std::string keys =
      "N_t: 50, N_p: 5, t_end_tdyn: 5, seed: 3, v_imp_mps: 9, pile_cache: " + (box.dir / "piles").string();
  // The uninterrupted run first (it also builds the piles, so no attempt is killed while building them).
  const auto scene = box.write("scene.yaml", "{" + keys + "}\n");
  std::string out;
  const auto t0 = std::chrono::steady_clock::now();
  ASSERT_EQ(rubble_cli("solve " + quote(scene.string()) + " --threads 1 --out " +
                           quote((box.dir / "whole").string()),
                       &out),
            0)
      << out;
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  // A time limit of 25% of the whole run (measured now, under this machine's load: it may fall by the next
  // run, so well below half): about five attempts, each killed (SIGTERM: checkpoint, exit 143) and retried
  // from its checkpoint, the last one finishing.
  const double timeout = std::max(0.5, 0.25 * wall);
  // With periodic checkpoints, and without any (`--checkpoint-every ''`): the stop on the timeout's SIGTERM
  // saves one either way, and the retry must resume from it (it used to start again from step 0).
  for (const std::string every : {"2000steps", "''"}) {
    SCOPED_TRACE("--checkpoint-every " + every);
    const fs::path db = box.dir / (every == "''" ? "never.sqlite" : "r.sqlite");
    const auto yaml = box.write("c.yaml", "name: limit\ndefaults: {" + keys + "}\ngrid:\n  - {b: 0}\n");
    ASSERT_EQ(rubble_cli("run " + quote(yaml.string()) + " --db " + quote(db.string()) +
                             " --retries 12 --backoff 0.01 --checkpoint-every " + every + " --timeout " +
                             std::to_string(timeout),
                         &out),
              0)
        << out;
    auto s = Store::open(db, true);
    const auto a = s.query("SELECT a.status, c.case_id FROM attempts a JOIN cases c ON c.case_id = a.case_id "
                           "ORDER BY a.attempt_id");
    ASSERT_GE(a.rows.size(), 2u) << out;
    EXPECT_EQ(*a.rows.front()[0], "timeout") << out;
    EXPECT_EQ(*a.rows.back()[0], "ok") << out;
    const fs::path dir = db.parent_path() / (db.stem().string() + ".cases") / *a.rows[0][1];
    const auto whole = json_read(box.dir / "whole" / "result.json"), parts = json_read(dir / "result.json");
    EXPECT_GT(parts["timing"]["resumed_from_step"].get<std::int64_t>(), 0);
    EXPECT_EQ(parts["scene"], whole["scene"]);
    EXPECT_EQ(parts["numerics"], whole["numerics"]);
    EXPECT_EQ(parts["outcome"], whole["outcome"]);
    EXPECT_EQ(parts["diagnostics"], whole["diagnostics"]);
    const auto fa = rubble::particles_read_h5(box.dir / "whole" / "final.h5"),
               fb = rubble::particles_read_h5(dir / "final.h5");
    EXPECT_TRUE(same_bytes(fa.pos, fb.pos) && same_bytes(fa.vel, fb.vel) && same_bytes(fa.spin, fb.spin));
    EXPECT_FALSE(fs::exists(dir / "checkpoint.bin")); // done: nothing left to resume
  }
}

TEST(HostileSweep, TwoRunnersStartingTogetherOnANewDatabase) {
  // Both open a database that does not exist yet, within the same few milliseconds: the loser must meet the
  // lock (taken before the schema is touched), never a half-made schema ("table campaigns already exists").
  for (int round = 0; round < 3; ++round) {
    Sandbox box("race" + std::to_string(round));
    const auto yaml = box.write("c.yaml", campaign_yaml("race", "5"));
    const std::string cmd =
        quote(RUBBLE_BINARY) + " run " + quote(yaml.string()) + " --db " + quote(box.db().string()) + fake();
    std::string logs[2];
    int rcs[2] = {-1, -1};
    std::thread runners[2];
    for (int k = 0; k < 2; ++k)
      runners[k] = std::thread([&, k] {
        const auto log = box.dir / ("run" + std::to_string(k) + ".log");
        const int st = std::system(("FAKE_SLEEP=1 " + cmd + " > " + quote(log.string()) + " 2>&1").c_str());
        rcs[k] = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
        std::ifstream in(log);
        logs[k].assign(std::istreambuf_iterator<char>(in), {});
      });
    for (auto& t : runners) t.join();
    const int winner = rcs[0] == 0 ? 0 : 1, loser = 1 - winner;
    EXPECT_EQ(rcs[winner], 0) << logs[0] << logs[1];
    EXPECT_NE(rcs[loser], 0) << logs[loser];
    EXPECT_NE(logs[loser].find("another `rubble run` is using this database"), std::string::npos)
        << logs[loser];
    EXPECT_EQ(logs[loser].find("already exists"), std::string::npos) << logs[loser];
    EXPECT_EQ(count(Store::open(box.db(), true), "SELECT COUNT(*) FROM attempts"), 1);
  }
}

TEST(HostileSweep, AFullDiskStopsTheRunAndLosesNothing) {
  // A case whose output does not fit (exit 1 with the disk-full advice; the fake solver's 17 m/s)
  // is not the case's fault: it goes back to pending, not failed, is not retried, and no further case
  // starts (each would fail the same way); what finished before is kept, and the next run continues.
  Sandbox box("full");
  const auto yaml = box.write("c.yaml", campaign_yaml("full", "17, 5, 6"));
  int rc = -1;
  const auto out = run(box, yaml, "--jobs 1", &rc);
  EXPECT_EQ(rc, 1) << out; // an I/O error (docs/result.md)
  EXPECT_NE(out.find("no further case starts"), std::string::npos) << out;
  EXPECT_NE(out.find("still pending: free space"), std::string::npos) << out;
  EXPECT_EQ(out.find("retry"), std::string::npos) << out;
  auto s = Store::open(box.db(), true);
  EXPECT_EQ(count(s, "SELECT COUNT(*) FROM cases WHERE state = 'failed'"), 0);
  EXPECT_EQ(count(s, "SELECT COUNT(*) FROM cases WHERE state = 'pending'") +
                count(s, "SELECT COUNT(*) FROM cases WHERE state = 'done'"),
            3);
  EXPECT_EQ(count(s, "SELECT COUNT(*) FROM attempts WHERE error LIKE '%disk full%'"), 1);
}

TEST(HostileSweep, ASolverStoppedBySignalIsSaidSoAndResumed) {
  // A solve stopped by a signal from outside the runner (an operator's kill, SIGHUP) exits 128 + signal after
  // its stop checkpoint: the attempt says which signal (it used to read "exit 143"), and the retry is passed
  // --resume even without --checkpoint-every.
  Sandbox box("sig143");
  std::string out;
  int rc = -1;
  out = run(box, box.write("c.yaml", campaign_yaml("sig", "18")), "--checkpoint-every ''", &rc);
  ASSERT_EQ(rc, 0) << out;
  const auto s = Store::open(box.db(), true);
  const auto a = s.query("SELECT status, error FROM attempts ORDER BY attempt_id");
  ASSERT_EQ(a.rows.size(), 2u) << out;
  EXPECT_EQ(*a.rows[0][0], "failed");
  EXPECT_NE(
      a.rows[0][1]->find("exit 143 (the solver stopped on signal 15 (Terminated) and saved a checkpoint)"),
      std::string::npos)
      << *a.rows[0][1];
  EXPECT_EQ(*a.rows[1][0], "ok");
  const auto ids = s.query("SELECT case_id FROM cases");
  std::ifstream log(box.dir / "r.cases" / *ids.rows.at(0).at(0) / "solve.log");
  const std::string text{std::istreambuf_iterator<char>(log), {}};
  EXPECT_NE(text.find("--resume"), std::string::npos) << text; // the fake echoes its arguments
}

TEST(HostileSweep, ADatabaseThatIsNotRubblesIsLeftAlone) {
  Sandbox box("foreign");
  const auto yaml = box.write("c.yaml", campaign_yaml("foreign", "5"));
  std::string out;
  // Another program's SQLite file: refused, and no table of ours added to it.
  const auto other = box.dir / "notes.sqlite";
  const auto sql = [&](const char* statement) { // the C API: the sqlite3 program need not be installed
    sqlite3* db = nullptr;
    EXPECT_EQ(sqlite3_open(other.c_str(), &db), SQLITE_OK);
    std::string names;
    sqlite3_exec(
        db, statement,
        [](void* acc, int, char** v, char**) {
          *static_cast<std::string*>(acc) += std::string(v[0] ? v[0] : "") + ";";
          return 0;
        },
        &names, nullptr);
    sqlite3_close(db);
    return names;
  };
  sql("CREATE TABLE notes(t TEXT)");
  EXPECT_EQ(rubble_cli("run " + quote(yaml.string()) + " --db " + quote(other.string()) + fake(), &out), 1);
  EXPECT_NE(out.find("notes.sqlite: an SQLite database of another program (tables: notes)"),
            std::string::npos)
      << out;
  EXPECT_EQ(sql("SELECT name FROM sqlite_master"), "notes;");
  // Not a file at all: /dev/null gets no -journal beside it.
  EXPECT_EQ(rubble_cli("run " + quote(yaml.string()) + " --db /dev/null" + fake(), &out), 1);
  EXPECT_NE(out.find("/dev/null: not a regular file"), std::string::npos) << out;
  EXPECT_FALSE(fs::exists("/dev/null-journal"));
  // An empty file (a copy of a live database made without its -wal looks the same): said for what it is.
  const auto empty = box.write("empty.sqlite", "");
  EXPECT_EQ(rubble_cli("status --db " + quote(empty.string()), &out), 1);
  EXPECT_NE(out.find("holds no rubble tables"), std::string::npos) << out;
  EXPECT_NE(out.find("copy DB and DB-wal together"), std::string::npos) << out;
}

TEST(HostileSweep, CostModelThatIsADirectoryIsNamed) {
  // RUBBLE_COST_MODEL pointing at a directory: the estimate needs the model (no run in the database yet), so
  // the error names the path and what to do, instead of a stream error from deep inside (exit 1:
  // environment).
  Sandbox box("costdir");
  const auto yaml = box.write("c.yaml", campaign_yaml("costdir", "5"));
  fs::create_directories(box.dir / "model.d");
  std::string out;
  const int rc =
      rubble_cli("run " + quote(yaml.string()) + " --db " + quote(box.db().string()) + " --dry-run", &out,
                 "RUBBLE_COST_MODEL=" + quote((box.dir / "model.d").string()));
  EXPECT_EQ(rc, 1) << out;
  EXPECT_NE(out.find((box.dir / "model.d").string() + " is a directory, not a file"), std::string::npos)
      << out;
  EXPECT_EQ(out.find("underflow"), std::string::npos) << out;
}

TEST(HostileSweep, DamagedDatabaseIsNamedNotCalledBadSql) {
  // A database whose pages were overwritten (a disk fault, a copy cut short): `rubble query` names the file
  // and exits 1 as other I/O faults do, instead of "SQL error" and the bad-input code 2.
  Sandbox box("damaged");
  ASSERT_EQ(campaign_run(box, "damaged", "5, 6"), 0);
  // The last connection's close folded the WAL into the main file, so the damage below is all of it.
  {
    std::fstream f(box.db(), std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(2000); // the end of page 1 (4096 bytes), where the schema table's cells are
    const std::string junk(2096, '\xa5');
    f.write(junk.data(), static_cast<std::streamsize>(junk.size()));
  }
  std::string out;
  const int rc = rubble_cli(
      "query --db " + quote(box.db().string()) + " " + quote("SELECT COUNT(*) FROM results"), &out);
  EXPECT_EQ(rc, 1) << out;
  EXPECT_NE(out.find(box.db().string()), std::string::npos) << out;
  EXPECT_NE(out.find("damaged"), std::string::npos) << out;
}

TEST(HostileSweep, ResultsTableIsReadable) {
  // The aligned table rounds reals to 4 significant digits (CSV keeps them all), carries the replica and the
  // campaigns of each case, and --columns picks and orders columns (an unknown one is bad input naming the
  // valid ones).
  Sandbox box("readable");
  ASSERT_EQ(campaign_run(box, "readable", "5, 6", ", replicas: 2"), 0);
  const std::string db = " --db " + quote(box.db().string()) + " --campaign readable";
  std::string out;
  ASSERT_EQ(rubble_cli("results" + db + " --columns v_imp_mps,replica,campaigns,M_LR_over_M_tot", &out), 0);
  std::istringstream lines(out);
  std::string header, first;
  std::getline(lines, header);
  std::getline(lines, first);
  EXPECT_EQ(header.rfind("v_imp_mps  replica  campaigns  M_LR_over_M_tot", 0), 0u) << out;
  EXPECT_NE(first.find("readable"), std::string::npos) << out;
  EXPECT_NE(out.find("(4 rows)"), std::string::npos) << out;
  // 4 significant digits at most in the table's reals; the CSV has the stored value.
  std::string csv;
  ASSERT_EQ(rubble_cli("results" + db + " --format csv --columns M_LR_over_M_tot", &csv), 0);
  const std::string value =
      csv.substr(csv.find('\n') + 1, csv.find('\n', csv.find('\n') + 1) - csv.find('\n') - 1);
  EXPECT_NE(out.find(fmt::format("{:.4g}", std::stod(value))), std::string::npos) << out << csv;
  EXPECT_EQ(rubble_cli("results" + db + " --columns v_imp_mps,nope", &out), 2);
  EXPECT_NE(out.find("--columns: no column 'nope' (valid: b, delta_deg"), std::string::npos) << out;
}

TEST(HostileSweep, QueryDescribesTablesAndRefusesAnEmptyStatement) {
  // Describing PRAGMAs are reads (table_info and its kin); setting ones stay refused; no statement at all is
  // bad input (exit 2), as a bad one is.
  Sandbox box("pragma");
  ASSERT_EQ(campaign_run(box, "pragma", "5"), 0);
  const std::string q = "query --db " + quote(box.db().string()) + " ";
  std::string out;
  EXPECT_EQ(rubble_cli(q + quote("PRAGMA table_info(results)"), &out), 0) << out;
  EXPECT_NE(out.find("M_LR_over_M_tot"), std::string::npos) << out;
  EXPECT_NE(rubble_cli(q + quote("PRAGMA journal_mode = DELETE"), &out), 0) << out;
  EXPECT_NE(out.find("refused: PRAGMA journal_mode = ... (a PRAGMA with a value changes"), std::string::npos)
      << out;
  EXPECT_EQ(rubble_cli(q + quote(""), &out), 2) << out;
  EXPECT_NE(out.find("no SQL statement given"), std::string::npos) << out;
  EXPECT_EQ(rubble_cli(q + quote("-- only a comment"), &out), 2) << out;
}

TEST(HostileSweep, SqliteFailuresNameTheFileAndWhatToDo) {
  // Every SQLite failure outside `rubble query` used to be a bare "SQL error: database disk image is
  // malformed" (or "... is full", "... is locked", "disk I/O error"): no file, no advice. Now each names the
  // database and says what it means and what to do.
  Sandbox box("sqlfail");
  ASSERT_EQ(campaign_run(box, "sqlfail", "5, 6, 7, 8"), 0);
  const fs::path copy = box.dir / "copy.sqlite";
  fs::copy_file(box.db(), copy);
  // Damaged pages past the first (the schema reads, the tables do not).
  {
    std::fstream f(box.db(), std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(4096 * 3);
    const std::string junk(4096 * 6, '\xa5');
    f.write(junk.data(), static_cast<std::streamsize>(junk.size()));
  }
  const std::string db = " --db " + quote(box.db().string());
  for (const std::string& cmd : std::vector<std::string>{
           "results" + db, "status" + db, "run " + quote((box.dir / "c.yaml").string()) + db + fake()}) {
    std::string out;
    EXPECT_EQ(rubble_cli(cmd, &out, "FAKE_SLEEP=0"), 1) << cmd << "\n" << out;
    EXPECT_NE(out.find(box.db().string()), std::string::npos) << cmd << "\n" << out;
    EXPECT_NE(out.find("is damaged"), std::string::npos) << cmd << "\n" << out;
    EXPECT_NE(out.find("restore it from a copy"), std::string::npos) << cmd << "\n" << out;
  }
  // A write lock held by another program (busy timeout 0 here; the store waits 30 s, then says the same).
  sqlite3* holder = nullptr;
  sqlite3* writer = nullptr;
  ASSERT_EQ(sqlite3_open(copy.c_str(), &holder), SQLITE_OK);
  ASSERT_EQ(sqlite3_open(copy.c_str(), &writer), SQLITE_OK);
  ASSERT_EQ(sqlite3_exec(holder, "BEGIN EXCLUSIVE", nullptr, nullptr, nullptr), SQLITE_OK);
  EXPECT_NE(sqlite3_exec(writer, "BEGIN IMMEDIATE", nullptr, nullptr, nullptr), SQLITE_OK);
  std::string why = rubble::sweep::sqlite_failure(writer);
  EXPECT_NE(
      why.find(fs::canonical(copy).string() + ": database is locked: another program holds a write lock"),
      std::string::npos)
      << why;
  sqlite3_exec(holder, "ROLLBACK", nullptr, nullptr, nullptr);
  // Full: no page may be added (max_page_count stands in for the disk).
  ASSERT_EQ(sqlite3_exec(writer, "PRAGMA max_page_count = 1; CREATE TABLE big(x)", nullptr, nullptr,
                         nullptr) == SQLITE_OK,
            false);
  why = rubble::sweep::sqlite_failure(writer);
  EXPECT_NE(why.find(fs::canonical(copy).string() + ": database or disk is full"), std::string::npos) << why;
  EXPECT_NE(why.find("free space there, then run again"), std::string::npos) << why;
  sqlite3_close(holder);
  sqlite3_close(writer);
}

TEST(HostileSweep, ADatabaseThatFillsUpMidRunNamesItAndLosesNothing) {
  // The database's disk fills while the runner records (a file size limit stands in for it: SQLite's writes
  // then fail as I/O errors): the error names the file and the limit; `status` does not call the stopped
  // runner alive; the next run finishes every case, recording what the stopped one could not.
  Sandbox box("dbfull");
  std::string speeds;
  for (int i = 0; i < 40; ++i) speeds += fmt::format("{}{}", i ? ", " : "", 20 + i);
  const auto yaml = box.write("c.yaml", campaign_yaml("dbfull", speeds));
  std::string out;
  const int rc = rubble_cli("run " + quote(yaml.string()) + " --db " + quote(box.db().string()) + fake(),
                            &out, "trap '' XFSZ; ulimit -f 256; FAKE_SLEEP=0");
  ASSERT_EQ(rc, 1) << out;
  EXPECT_NE(out.find(box.db().string()), std::string::npos) << out;
  EXPECT_NE(out.find("file size limit"), std::string::npos) << out;
  EXPECT_EQ(out.find("error: SQL error"), std::string::npos) << out;
  std::string status;
  ASSERT_EQ(rubble_cli("status --db " + quote(box.db().string()), &status), 0) << status;
  if (status.find(" running") != std::string::npos) {
    EXPECT_NE(status.find("its runner is gone"), std::string::npos) << status;
  }
  ASSERT_EQ(rubble_cli("run " + quote(yaml.string()) + " --db " + quote(box.db().string()) + fake(), &out,
                       "FAKE_SLEEP=0"),
            0)
      << out;
  auto s = Store::open(box.db(), true);
  EXPECT_EQ(count(s, "SELECT COUNT(*) FROM cases WHERE state = 'done'"), 40);
}

TEST(HostileSweep, QueryRefusalsSayWhatAndWhyWithExitTwo) {
  // The authorizer's refusals used to read a bare "SQL error: not authorized", exit 2 for ATTACH and PRAGMAs
  // but 1 for load_extension. Each now says what was refused and why, with the bad-input code.
  Sandbox box("refused");
  ASSERT_EQ(campaign_run(box, "refused", "5"), 0);
  const std::string q = "query --db " + quote(box.db().string()) + " ";
  const std::pair<std::string, std::string> tries[] = {
      {"SELECT load_extension('/tmp/x')", "refused: load_extension()"},
      {"ATTACH '" + (box.dir / "other.sqlite").string() + "' AS o", "refused: ATTACH/DETACH"},
      {"PRAGMA journal_mode = DELETE", "refused: PRAGMA journal_mode = ..."},
  };
  for (const auto& [sql, said] : tries) {
    std::string out, shell; // the statement in single quotes for the shell, its own quotes escaped
    for (const char ch : sql) shell += ch == '\'' ? std::string("'\\''") : std::string(1, ch);
    EXPECT_EQ(rubble_cli(q + quote(shell), &out), 2) << sql << "\n" << out;
    EXPECT_NE(out.find(said), std::string::npos) << sql << "\n" << out;
  }
  EXPECT_FALSE(fs::exists(box.dir / "other.sqlite"));
}

TEST(HostileSweep, ReplicaFromSetBesideReplicasIsRefused) {
  // `replica` given by --set or by the file's `set:` beside `replicas: 2` used to mix replicas silently (the
  // campaign got replicas 3 and 1); it is refused as the key in a block or in `defaults` is.
  Sandbox box("setreplica");
  const auto yaml = box.write("c.yaml", campaign_yaml("setreplica", "9", ", replicas: 2"));
  std::string out;
  EXPECT_EQ(rubble_cli("run " + quote(yaml.string()) + " --db " + quote(box.db().string()) +
                           " --dry-run --set replica=3",
                       &out),
            2)
      << out;
  EXPECT_NE(out.find("--set replica=3: key 'replica' beside 'replicas: 2'"), std::string::npos) << out;
  const auto in_file =
      box.write("s.yaml", campaign_yaml("setreplica", "9", ", replicas: 2") + "set: [replica=3]\n");
  EXPECT_EQ(
      rubble_cli("run " + quote(in_file.string()) + " --db " + quote(box.db().string()) + " --dry-run", &out),
      2)
      << out;
  EXPECT_NE(out.find("key 'set' item 'replica=3': key 'replica' beside 'replicas: 2'"), std::string::npos)
      << out;
  EXPECT_FALSE(fs::exists(box.db()));
}

TEST(HostileSweep, RunOptionsAreCheckedBeforeAnyCaseStarts) {
  // A bad --checkpoint-every used to start every case, each failing with exit 2 (the run exit 1, all cases
  // failed); it is refused up front with the solver's own message.
  Sandbox box("runopts");
  const auto yaml = box.write("c.yaml", campaign_yaml("runopts", "5, 6"));
  for (const char* every : {"1.5steps", "0steps", "-5m", "1e400s", "10parsecs"}) {
    std::string out;
    EXPECT_EQ(rubble_cli("run " + quote(yaml.string()) + " --db " + quote(box.db().string()) + fake() +
                             " --checkpoint-every " + every,
                         &out, "FAKE_SLEEP=0"),
              2)
        << every << "\n"
        << out;
    EXPECT_NE(out.find(std::string("--checkpoint-every ") + every + ": expected <n>steps"), std::string::npos)
        << out;
    EXPECT_EQ(out.find("FAILED"), std::string::npos) << out;
  }
  EXPECT_FALSE(fs::exists(box.dir / "r.cases"));
}

TEST(HostileSweep, ImportOptionsAreCheckedAndNamed) {
  // `--M-t nan` used to be taken as "not given" (the study's default, silently); -1, inf, 0 exited 1 without
  // the option; an empty --campaign was accepted.
  Sandbox box("importopts");
  const auto csv =
      box.write("t.csv", "b,delta_deg,P_spin_h,v_imp_mps,M_LR_over_M_tot\n0,90,inf,5,0.8\n0,90,inf,7,0.5\n");
  const std::string base = "import " + quote(csv.string()) + " --db " + quote(box.db().string());
  for (const auto& [opt, value] : std::vector<std::pair<std::string, std::string>>{
           {"--M-t", "nan"}, {"--R-t", "nan"}, {"--M-t", "-1"}, {"--M-p", "inf"}, {"--R-p", "0"}}) {
    std::string out;
    EXPECT_EQ(rubble_cli(base + " --campaign b " + opt + " " + value, &out), 2) << opt << " " << value << out;
    EXPECT_NE(out.find(opt + ": must be a positive finite number, got " + value), std::string::npos) << out;
  }
  std::string out;
  EXPECT_EQ(rubble_cli(base + " --campaign b --M-t 1e400", &out), 2) << out;
  EXPECT_NE(out.find("--M-t: out of the range of double precision"), std::string::npos) << out;
  EXPECT_EQ(rubble_cli(base + " --campaign ''", &out), 2) << out;
  EXPECT_NE(out.find("--campaign: must not be empty"), std::string::npos) << out;
  EXPECT_FALSE(fs::exists(box.db()));
  // issue 26, NW4: a column naming a physics scene key would be dropped and its rows stored as the
  // default's: refused (exit 2, nothing written). An axis (replica) or an unknown column is ignored, and
  // said.
  const auto sd = box.write(
      "sd.csv", "b,delta_deg,P_spin_h,v_imp_mps,M_LR_over_M_tot,size_dist\n0,90,inf,5,0.8,uniform\n");
  EXPECT_EQ(
      rubble_cli("import " + quote(sd.string()) + " --db " + quote(box.db().string()) + " --campaign sd",
                 &out),
      2)
      << out;
  EXPECT_NE(out.find("sd.csv:1: column 'size_dist' is a scene key"), std::string::npos) << out;
  EXPECT_FALSE(fs::exists(box.db()));
  const auto cap = box.write( // a spreadsheet's capitalisation (N3-W8)
      "cap.csv", "b,delta_deg,P_spin_h,v_imp_mps,M_LR_over_M_tot,Size_Dist\n0,90,inf,5,0.8,uniform\n");
  EXPECT_EQ(
      rubble_cli("import " + quote(cap.string()) + " --db " + quote(box.db().string()) + " --campaign sd",
                 &out),
      2)
      << out;
  EXPECT_NE(out.find("column 'Size_Dist' is the scene key 'size_dist'"), std::string::npos) << out;
  const auto rep = box.write(
      "rep.csv", "b,delta_deg,P_spin_h,v_imp_mps,M_LR_over_M_tot,replica,note\n0,90,inf,5,0.8,1,x\n");
  EXPECT_EQ(
      rubble_cli("import " + quote(rep.string()) + " --db " + quote(box.db().string()) + " --campaign rep",
                 &out),
      0)
      << out;
  EXPECT_NE(out.find("column 'replica' ignored"), std::string::npos) << out;
}

TEST(HostileSweep, ACostModelPathHoldingAnotherFileIsLeftAlone) {
  // RUBBLE_COST_MODEL naming someone's notes (or a JSON array) used to be overwritten by the next estimate,
  // without a word, even by a dry run. The file is left alone and said so.
  Sandbox box("costfile");
  ASSERT_EQ(campaign_run(box, "costfile", "5, 6"), 0);
  const auto yaml = box.write("c.yaml", campaign_yaml("costfile", "5, 6, 7"));
  for (const std::string& text : std::vector<std::string>{"my precious notes\nline 2\n", "[1,2,3]\n"}) {
    const auto notes = box.write("notes.txt", text);
    std::string out;
    EXPECT_EQ(rubble_cli("run " + quote(yaml.string()) + " --db " + quote(box.db().string()) + " --dry-run",
                         &out, "RUBBLE_COST_MODEL=" + quote(notes.string())),
              0)
        << out;
    EXPECT_NE(out.find(notes.string() + " is not a cost model file"), std::string::npos) << out;
    std::ifstream in(notes);
    EXPECT_EQ(std::string(std::istreambuf_iterator<char>(in), {}), text);
  }
}

TEST(HostileSweep, ACaseFolderThatIsAFileIsNamed) {
  // <db stem>.cases a regular file: `rubble run` said "filesystem error: cannot create directories: Not a
  // directory" at the first case; now it names the file before any case starts.
  Sandbox box("casesfile");
  box.write("r.cases", "not a folder\n");
  std::string out;
  const auto yaml = box.write("c.yaml", campaign_yaml("casesfile", "5"));
  EXPECT_EQ(rubble_cli("run " + quote(yaml.string()) + " --db " + quote(box.db().string()) + fake(), &out,
                       "FAKE_SLEEP=0"),
            1)
      << out;
  EXPECT_NE(out.find((box.dir / "r.cases").string() + " is a file, not a folder"), std::string::npos) << out;
  EXPECT_EQ(out.find("filesystem error"), std::string::npos) << out;
}

TEST(HostileSweep, ReportChecksTheCampaignToCompareWithFirst) {
  // `report --compare-with nosuch` ran the whole analysis into --out, then exited 2.
  Sandbox box("reportcmp");
  ASSERT_EQ(campaign_run(box, "reportcmp", "5, 6, 7"), 0);
  std::string out;
  EXPECT_EQ(rubble_cli("report --db " + quote(box.db().string()) +
                           " --campaign reportcmp --compare-with nosuch "
                           "--out " +
                           quote((box.dir / "rep").string()),
                       &out),
            2)
      << out;
  EXPECT_NE(out.find("--compare-with nosuch: no campaign 'nosuch'"), std::string::npos) << out;
  EXPECT_FALSE(fs::exists(box.dir / "rep"));
}

TEST(HostileSweep, ACampaignFileIsNotRunUnderAnImportedCampaignsName) {
  // Running a file named like an imported campaign used to supersede the imported rows (gone from results and
  // analyze) and then refuse their re-import; it is refused, as importing into a run campaign is.
  Sandbox box("runimported");
  const auto csv =
      box.write("t.csv", "b,delta_deg,P_spin_h,v_imp_mps,M_LR_over_M_tot\n0,90,inf,5,0.8\n0,90,inf,7,0.5\n");
  std::string out;
  ASSERT_EQ(
      rubble_cli("import " + quote(csv.string()) + " --db " + quote(box.db().string()) + " --campaign one",
                 &out),
      0)
      << out;
  const auto yaml = box.write("c.yaml", campaign_yaml("one", "8, 9"));
  for (const char* dry : {" --dry-run", ""}) {
    int rc = -1;
    out = run(box, yaml, dry, &rc);
    EXPECT_EQ(rc, 2) << out;
    EXPECT_NE(out.find("campaign 'one' in " + box.db().string() +
                       " holds 2 row(s) that `rubble import` made; give the campaign file another name"),
              std::string::npos)
        << out;
  }
  auto s = Store::open(box.db(), true);
  EXPECT_EQ(s.outcomes("one").size(), 2u); // the imported rows are still the campaign's
}

TEST(HostileSweep, AStoredSceneEditedInTheDatabaseIsRefused) {
  // issue 26, NW7: a case whose scene_json no longer hashes to its id is not analysed as what it now says.
  Sandbox box("edited");
  ASSERT_EQ(campaign_run(box, "edited", "5, 6, 7"), 0);
  std::string out;
  ASSERT_EQ(
      rubble_cli("analyze --db " + quote(box.db().string()) + " --out " + quote((box.dir / "a").string()),
                 &out),
      0)
      << out;
  {
    sqlite3* db = nullptr;
    ASSERT_EQ(sqlite3_open(box.db().c_str(), &db), SQLITE_OK);
    ASSERT_EQ(sqlite3_exec(
                  db, "UPDATE cases SET scene_json = json_set(scene_json, '$.mu_s', 0.9) WHERE v_imp_mps = 6",
                  nullptr, nullptr, nullptr),
              SQLITE_OK);
    sqlite3_close(db);
  }
  const int rc = rubble_cli(
      "analyze --db " + quote(box.db().string()) + " --out " + quote((box.dir / "b").string()), &out);
  EXPECT_EQ(rc, 1) << out;
  EXPECT_NE(out.find("its stored scene does not hash to its id (edited"), std::string::npos) << out;
  EXPECT_NE(out.find(box.db().string()), std::string::npos) << out;
  // A results column edited apart from its scene (N3-W7: v_imp_mps 7 -> 6.5 was fitted at 6.5 m/s).
  {
    sqlite3* db = nullptr;
    ASSERT_EQ(sqlite3_open(box.db().c_str(), &db), SQLITE_OK);
    ASSERT_EQ(
        sqlite3_exec(db,
                     "UPDATE cases SET scene_json = json_set(scene_json, '$.mu_s', 0.5) WHERE v_imp_mps = "
                     "6; UPDATE results SET v_imp_mps = 6.5 WHERE v_imp_mps = 7",
                     nullptr, nullptr, nullptr),
        SQLITE_OK);
    sqlite3_close(db);
  }
  EXPECT_EQ(
      rubble_cli("analyze --db " + quote(box.db().string()) + " --out " + quote((box.dir / "c").string()),
                 &out),
      1)
      << out;
  EXPECT_NE(out.find("its results row says v_imp_mps = 6.5"), std::string::npos) << out;
}
