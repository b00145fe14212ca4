// The runner end to end, through the `rubble` binary: kill -9 and resume, failures, retries, timeouts,
// queries during a run, SIGINT, the real solver on a tiny campaign, and MPI vs local.
#include "sweep/store.hpp"
#include "tests/sweep/sweep_cli.hpp"

#include <chrono>
#include <csignal>
#include <cstdlib>
#include <fcntl.h>
#include <filesystem>
#include <fstream>
#include <gtest/gtest.h>
#include <map>
#include <nlohmann/json.hpp>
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

// Starts `rubble ARGS` in the background (own process), output to a file; returns its pid.
pid_t rubble_spawn(const std::vector<std::string>& args, const fs::path& log,
                   const std::vector<std::string>& env = {}) {
  const pid_t pid = fork();
  if (pid == 0) {
    for (const auto& e : env) putenv(const_cast<char*>(e.c_str()));
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    dup2(fd, 1);
    dup2(fd, 2);
    std::vector<char*> argv{const_cast<char*>(RUBBLE_BINARY)};
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    execv(RUBBLE_BINARY, argv.data());
    _exit(127);
  }
  return pid;
}

std::string fake() {
  return std::string("--solver-cmd ") + quote(FAKE_SOLVE);
}

std::string campaign_yaml(const std::string& name, const std::string& speeds) {
  return "name: " + name + "\ndefaults: {N_t: 50, N_p: 5}\ngrid:\n  - {b: 0, P_spin_h: inf, v_imp_mps: [" +
         speeds + "]}\n";
}

} // namespace

TEST(Runner, DryRunListsCasesAndEndsWithTheCount) {
  Sandbox box("dry");
  const auto yaml = box.write("c.yaml", campaign_yaml("dry", "5, 6, 7"));
  std::string out;
  ASSERT_EQ(
      rubble_cli("run " + quote(yaml.string()) + " --db " + quote(box.db().string()) + " --dry-run", &out), 0)
      << out;
  EXPECT_NE(out.find("3 cases (0 done, 3 pending)\n"), std::string::npos) << out;
  ASSERT_EQ(
      rubble_cli("run " + quote(yaml.string()) + " --db " + quote(box.db().string()) + " -j 2 " + fake(),
                 &out),
      0)
      << out;
  box.write("c.yaml", campaign_yaml("dry", "5, 6, 7, 8"));
  ASSERT_EQ(
      rubble_cli("run " + quote(yaml.string()) + " --db " + quote(box.db().string()) + " --dry-run", &out), 0)
      << out;
  // Editing the YAML adds the new case and keeps the old results; the count, then the estimate of what is
  // left, from the speed this database measured.
  EXPECT_NE(out.find("\n4 cases (3 done, 1 pending)\nestimated: "), std::string::npos) << out;
  EXPECT_NE(out.find("core-hours, wall ~"), std::string::npos) << out;
  EXPECT_NE(out.find("finished run(s) in this database"), std::string::npos) << out;
}

TEST(Runner, SetRunsAVariantCampaignAndLeavesTheFilesCampaignAlone) {
  Sandbox box("set");
  const auto yaml = box.write("c.yaml", campaign_yaml("v", "5, 6"));
  const std::string run = "run " + quote(yaml.string()) + " --db " + quote(box.db().string()) + " " + fake();
  std::string out;
  ASSERT_EQ(rubble_cli(run, &out), 0) << out;
  ASSERT_EQ(rubble_cli(run + " --set N_t=60 --set mu_s=0.2", &out), 0) << out;
  EXPECT_NE(out.find("campaign 'v@N_t=60,mu_s=0.2'"), std::string::npos) << out;
  // Two new cases under the variant's name; the file's campaign keeps its two (nothing superseded).
  ASSERT_EQ(rubble_cli("results --db " + quote(box.db().string()) +
                           " --campaign 'v@N_t=60,mu_s=0.2' "
                           "--format csv --columns v_imp_mps",
                       &out),
            0)
      << out;
  EXPECT_EQ(out, "v_imp_mps\n5.0\n6.0\n");
  const auto s = rubble::sweep::Store::open(box.db(), true);
  EXPECT_EQ(count(s, "SELECT COUNT(*) FROM campaign_cases cc JOIN campaigns g USING (campaign_id) WHERE "
                     "g.name = 'v' AND cc.superseded_unix IS NULL"),
            2);
  EXPECT_EQ(count(s, "SELECT COUNT(*) FROM results"), 4);
  EXPECT_EQ(count(s, "SELECT COUNT(*) FROM cases WHERE json_extract(scene_json, '$.mu_s') = 0.2 AND "
                     "json_extract(scene_json, '$.N_t') = 60"),
            2);
}

TEST(Runner, RerunCaseAndRerunFailedSolveAgain) {
  Sandbox box("rerun");
  const auto yaml = box.write("c.yaml", campaign_yaml("rerun", "5, 6, 13"));
  std::string out;
  const std::string run = "run " + quote(yaml.string()) + " --db " + quote(box.db().string()) + " -j 2 " +
                          fake() + " --retries 0";
  ASSERT_EQ(rubble_cli(run, &out, "FAKE_SLEEP=0.1"), 1) << out; // 13 fails
  auto attempts = [&](double v) {
    return count(
        Store::open(box.db(), true),
        "SELECT COUNT(*) FROM attempts a JOIN cases c ON c.case_id = a.case_id WHERE c.v_imp_mps = " +
            std::to_string(v));
  };
  const auto id5 = Store::open(box.db(), true)
                       .query("SELECT case_id FROM cases WHERE v_imp_mps = 5")
                       .rows.at(0)
                       .at(0)
                       .value();
  // Done cases are not run again without --rerun ...
  ASSERT_EQ(rubble_cli(run + " --rerun " + id5, &out, "FAKE_SLEEP=0.1"), 1) << out;
  EXPECT_NE(out.find("rerun " + id5 + ": reset to pending"), std::string::npos) << out;
  EXPECT_EQ(attempts(5), 2);
  EXPECT_EQ(attempts(6), 1);  // not asked for
  EXPECT_EQ(attempts(13), 2); // failed cases are retried by any run
  ASSERT_EQ(rubble_cli(run + " --rerun-failed", &out, "FAKE_SLEEP=0.1"), 1) << out;
  EXPECT_EQ(attempts(13), 3);
  EXPECT_EQ(attempts(5), 2);
  auto s = Store::open(box.db(), true);
  EXPECT_EQ(count(s, "SELECT COUNT(*) FROM results"), 2);
  // The view for pandas: campaign name, results, the scene keys as columns.
  const auto v = s.query("SELECT campaign, v_imp_mps, scene_N_t, scene_v_imp_mps FROM campaign_results ORDER "
                         "BY v_imp_mps");
  ASSERT_EQ(v.rows.size(), 2u);
  EXPECT_EQ(*v.rows[0][0], "rerun");
  EXPECT_EQ(*v.rows[0][2], "50");
  EXPECT_EQ(std::stod(*v.rows[1][3]), 6.0);
  // An id that is not in the campaign is bad input (exit 2), naming it and a listing command that works.
  EXPECT_EQ(rubble_cli(run + " --rerun 0123456789abcdef", &out), 2) << out;
  EXPECT_NE(out.find("0123456789abcdef: not a case of campaign 'rerun' (`rubble run " + yaml.string() +
                     " --dry-run` lists them)"),
            std::string::npos)
      << out;
  std::string listing;
  EXPECT_EQ(rubble_cli("run " + quote(yaml.string()) + " --db " + quote(box.db().string()) + " --dry-run",
                       &listing),
            0)
      << listing;
  // --dry-run with --rerun lists what would be solved again and resets nothing.
  ASSERT_EQ(rubble_cli("run " + quote(yaml.string()) + " --db " + quote(box.db().string()) +
                           " --dry-run --rerun " + id5,
                       &out),
            0)
      << out;
  EXPECT_NE(out.find(id5 + "  rerun  "), std::string::npos) << out;
  EXPECT_NE(out.find("3 cases (1 done, 2 pending)"), std::string::npos) << out;
  EXPECT_EQ(count(Store::open(box.db(), true), "SELECT COUNT(*) FROM results"), 2);
}

// Results of another SIMD target are another set of piles under the same case ids (issue 26, B3): a run on
// this machine refuses to count them as done, saying how to go on, and --rerun-other-target solves them
// again.
TEST(Runner, DoneCasesOfAnotherSimdTargetAreRefusedOrRerun) {
  Sandbox box("target");
  const auto yaml = box.write("c.yaml", campaign_yaml("target", "5, 6"));
  std::string out;
  const std::string run = "run " + quote(yaml.string()) + " --db " + quote(box.db().string()) + " -j 2 " +
                          fake() + " --retries 0";
  // A worker whose result ran on another target than the runner's (an MPI node on another CPU): a failed
  // attempt saying why, not a done case the next run would refuse (N3-W10).
  const auto worker = box.write("w.yaml", campaign_yaml("worker", "5"));
  EXPECT_EQ(rubble_cli("run " + quote(worker.string()) + " --db " + quote((box.dir / "w.sqlite").string()) +
                           " " + fake() + " --retries 0",
                       &out, "FAKE_SLEEP=0.1 FAKE_SIMD_TARGET=NOSUCH9"),
            1)
      << out;
  EXPECT_NE(out.find("it ran on SIMD target NOSUCH9, this runner's is"), std::string::npos) << out;
  // Results of another target the runner ran on itself (RUBBLE_SIMD forces one; SCALAR is on every CPU).
  ASSERT_EQ(rubble_cli(run, &out, "FAKE_SLEEP=0.1 RUBBLE_SIMD=SCALAR FAKE_SIMD_TARGET=SCALAR"), 0) << out;
  const auto completions = [&] {
    int n = 0;
    for (const auto& e : fs::recursive_directory_iterator(box.dir / "r.cases"))
      if (e.path().filename() == "completions") {
        std::ifstream in(e.path());
        n += static_cast<int>(std::count(std::istreambuf_iterator<char>(in), {}, '\n'));
      }
    return n;
  };
  ASSERT_EQ(completions(), 2);
  EXPECT_EQ(rubble_cli(run, &out, "FAKE_SLEEP=0.1"), 2) << out;
  EXPECT_NE(out.find("2 done case(s) of campaign 'target' ran on SIMD target SCALAR"), std::string::npos)
      << out;
  EXPECT_NE(out.find("Run with RUBBLE_SIMD=SCALAR to go on with their target, or add --rerun-other-target"),
            std::string::npos)
      << out;
  EXPECT_EQ(completions(), 2); // nothing ran, nothing was reset
  EXPECT_EQ(count(Store::open(box.db(), true), "SELECT COUNT(*) FROM results"), 2);
  ASSERT_EQ(
      rubble_cli("run " + quote(yaml.string()) + " --db " + quote(box.db().string()) + " --dry-run", &out), 0)
      << out;
  EXPECT_NE(out.find("note: 2 done case(s) ran on SIMD target SCALAR"), std::string::npos) << out;
  ASSERT_EQ(rubble_cli(run + " --rerun-other-target", &out, "FAKE_SLEEP=0.1"), 0) << out;
  EXPECT_EQ(completions(), 4);
  // Solved here now: the next run has nothing to refuse or to do.
  ASSERT_EQ(rubble_cli(run, &out, "FAKE_SLEEP=0.1"), 0) << out;
  EXPECT_NE(out.find("2 cases, 2 done, 0 to run"), std::string::npos) << out;
  EXPECT_EQ(completions(), 4);
}

TEST(Runner, LabelsNameTheKeysThatTellCasesApart) {
  // issue 26, NW3: two cases that differ in a size distribution (or a material, or the replica) never print
  // alike; keys at their default (or their preset's) are left out.
  Sandbox box("labels");
  const auto yaml =
      box.write("c.yaml", "name: labels\ndefaults: {N_t: 50, N_p: 5, preset: fast}\ngrid:\n"
                          "  - {b: 0, v_imp_mps: 5, replicas: 2, size_dist: [equal, {kind: uniform, "
                          "r_max_over_r_min: 2}]}\n  - {b: 0, v_imp_mps: 5, mu_s: 0.2}\n");
  std::string out;
  ASSERT_EQ(
      rubble_cli("run " + quote(yaml.string()) + " --db " + quote(box.db().string()) + " --dry-run", &out), 0)
      << out;
  const std::string base = "b=0 delta_deg=90 P_spin_h=inf v_imp_mps=5 N_t=50";
  for (const std::string& label :
       {base + "  cost", base + " replica=1  cost",
        base + " size_dist={kind: uniform, r_max_over_r_min: 2}  cost",
        base + " size_dist={kind: uniform, r_max_over_r_min: 2} replica=1  cost", base + " mu_s=0.2  cost"})
    EXPECT_NE(out.find(label), std::string::npos) << label << "\n" << out;
  EXPECT_EQ(out.find("theta="), std::string::npos) << out; // the preset's own values are not news
  // The base seed when not the default, and values to the digits that tell them apart (N3-W4).
  const auto seeds =
      box.write("s.yaml", "name: seeds\ndefaults: {N_t: 50, N_p: 5}\ngrid:\n  - {b: 0, v_imp_mps: 5, "
                          "seed: [1, 2], R_t_m: [1000, 1000.0000001]}\n");
  ASSERT_EQ(
      rubble_cli("run " + quote(seeds.string()) + " --db " + quote(box.db().string()) + " --dry-run", &out),
      0)
      << out;
  for (const std::string& label :
       {base + "  cost", base + " seed=2  cost", base + " R_t_m=1000.0000001  cost",
        base + " R_t_m=1000.0000001 seed=2  cost"})
    EXPECT_NE(out.find(label), std::string::npos) << label << "\n" << out;
}

TEST(Runner, KillNineAndResumeLosesAndRepeatsNothing) {
  Sandbox box("kill");
  const auto yaml = box.write("c.yaml", campaign_yaml("kill", "5, 6, 7, 8, 9, 10, 11, 12"));
  const pid_t pid =
      rubble_spawn({"run", yaml.string(), "--db", box.db().string(), "-j", "2", "--solver-cmd", FAKE_SOLVE},
                   box.dir / "run1.log", {"FAKE_SLEEP=1"});
  // Kill once some, but not all, cases are recorded (8 cases x 1 s on 2 jobs take >= 4 s).
  int done = 0;
  for (int i = 0; i < 200 && done < 3; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    if (fs::exists(box.db())) try {
        done = count(Store::open(box.db(), true), "SELECT COUNT(*) FROM cases WHERE state = 'done'");
      } catch (...) {
      }
  }
  kill(pid, SIGKILL);
  waitpid(pid, nullptr, 0);
  ASSERT_GE(done, 3);
  {
    auto s = Store::open(box.db(), true);
    ASSERT_LT(count(s, "SELECT COUNT(*) FROM cases WHERE state = 'done'"), 8)
        << "killed too late to test resume";
  }
  std::string out;
  ASSERT_EQ(
      rubble_cli("run " + quote(yaml.string()) + " --db " + quote(box.db().string()) + " -j 2 " + fake(),
                 &out, "FAKE_SLEEP=1"),
      0)
      << out;
  auto s = Store::open(box.db(), true);
  EXPECT_EQ(count(s, "SELECT COUNT(*) FROM cases WHERE state = 'done'"), 8);
  EXPECT_EQ(count(s, "SELECT COUNT(*) FROM results"), 8);
  // Exactly one successful attempt per case: nothing finished was run again.
  EXPECT_EQ(count(s, "SELECT COUNT(*) FROM (SELECT case_id FROM attempts WHERE status IN ('ok', 'recovered') "
                     "GROUP BY case_id HAVING COUNT(*) = 1)"),
            8);
  // And the solver itself completed no case twice (its own log of completions). The fake solver appends its
  // line just after renaming result.json into place, so a kill between the two leaves a finished case with
  // no line: the resumed runner recovers that result instead of running the case again.
  const int recovered = count(s, "SELECT COUNT(*) FROM attempts WHERE status = 'recovered'");
  int completed = 0;
  for (const auto& e : fs::directory_iterator(box.dir / "r.cases")) {
    std::ifstream in(e.path() / "completions");
    int lines = 0;
    for (std::string l; std::getline(in, l);) ++lines;
    EXPECT_LE(lines, 1) << e.path();
    completed += lines;
  }
  EXPECT_GE(completed, 8 - recovered);
}

TEST(Runner, FailureIsRecordedWithReasonAndOthersFinish) {
  Sandbox box("fail");
  const auto yaml = box.write("c.yaml", campaign_yaml("fail", "5, 13, 14, 6"));
  std::string out;
  // 13 always fails (unstable, exit 3), 14 fails once then succeeds on retry.
  const int rc = rubble_cli("run " + quote(yaml.string()) + " --db " + quote(box.db().string()) +
                                " -j 2 --retries 1 --backoff 0.1 " + fake(),
                            &out, "FAKE_SLEEP=0.2");
  EXPECT_EQ(rc, 1) << out; // some failed
  auto s = Store::open(box.db(), true);
  EXPECT_EQ(count(s, "SELECT COUNT(*) FROM cases WHERE state = 'done'"), 3);
  const auto failed =
      s.query("SELECT c.v_imp_mps, c.attempts, a.exit_code, a.error, a.log_tail FROM cases c JOIN "
              "attempts a ON a.case_id = c.case_id WHERE c.state = 'failed' ORDER BY a.attempt_id");
  // An unstable run (exit 3) is deterministic: one attempt, no retry (issue 11).
  ASSERT_EQ(failed.rows.size(), 1u);
  EXPECT_EQ(std::stod(*failed.rows[0][0]), 13);
  EXPECT_EQ(*failed.rows[0][1], "1");
  EXPECT_EQ(*failed.rows[0][2], "3");
  EXPECT_NE(failed.rows[0][3]->find("numerically unstable"), std::string::npos) << *failed.rows[0][3];
  EXPECT_NE(failed.rows[0][3]->find("step 42"), std::string::npos) << *failed.rows[0][3];
  EXPECT_NE(failed.rows[0][4]->find("fake solve"), std::string::npos);
  // The transient one: a failed attempt, then an ok one.
  const auto transient =
      s.query("SELECT a.status FROM attempts a JOIN cases c ON c.case_id = a.case_id WHERE "
              "c.v_imp_mps = 14 ORDER BY a.attempt_id");
  ASSERT_EQ(transient.rows.size(), 2u);
  EXPECT_EQ(*transient.rows[0][0], "failed");
  EXPECT_EQ(*transient.rows[1][0], "ok");
  ASSERT_EQ(rubble_cli("status --db " + quote(box.db().string()), &out), 0) << out;
  EXPECT_NE(out.find("1 failed"), std::string::npos) << out;
  EXPECT_NE(out.find("step 42"), std::string::npos) << out;
}

TEST(Runner, TimeoutKillsTheCaseAndIsRecorded) {
  Sandbox box("timeout");
  const auto yaml = box.write("c.yaml", campaign_yaml("timeout", "15, 5"));
  std::string out;
  const auto t0 = std::chrono::steady_clock::now();
  const int rc = rubble_cli("run " + quote(yaml.string()) + " --db " + quote(box.db().string()) +
                                " -j 2 --timeout 1 " + fake(),
                            &out, "FAKE_SLEEP=0.2");
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(rc, 1) << out;
  EXPECT_LT(elapsed, 20.0); // 1 s timeout + 3 s TERM grace; the hung case would sleep 1000 s
  auto s = Store::open(box.db(), true);
  const auto t =
      s.query("SELECT a.status, a.error FROM attempts a JOIN cases c ON c.case_id = a.case_id WHERE "
              "c.v_imp_mps = 15");
  ASSERT_EQ(t.rows.size(), 1u); // a timeout without a checkpoint is not retried
  EXPECT_EQ(*t.rows[0][0], "timeout");
  EXPECT_NE(t.rows[0][1]->find("timeout after 1"), std::string::npos);
  EXPECT_EQ(count(s, "SELECT COUNT(*) FROM cases WHERE state = 'done'"), 1);
}

TEST(Runner, QueryWorksDuringARunAndRefusesWrites) {
  Sandbox box("query");
  const auto yaml = box.write("c.yaml", campaign_yaml("query", "5, 6, 7, 8"));
  const pid_t pid =
      rubble_spawn({"run", yaml.string(), "--db", box.db().string(), "-j", "1", "--solver-cmd", FAKE_SOLVE},
                   box.dir / "run.log", {"FAKE_SLEEP=0.5"});
  std::string out;
  bool seen_running = false;
  for (int i = 0; i < 100 && !seen_running; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    if (rubble_cli("query --db " + quote(box.db().string()) +
                       " --csv \"SELECT COUNT(*) AS n FROM cases WHERE state = "
                       "'running'\"",
                   &out) == 0)
      seen_running = out == "n\n1\n";
  }
  EXPECT_TRUE(seen_running) << out;
  EXPECT_NE(rubble_cli("query --db " + quote(box.db().string()) + " \"DELETE FROM cases\"", &out), 0);
  EXPECT_NE(out.find("readonly"), std::string::npos) << out;
  int status = 0;
  waitpid(pid, &status, 0);
  EXPECT_EQ(WEXITSTATUS(status), 0);
  ASSERT_EQ(rubble_cli("results --db " + quote(box.db().string()) + " --format csv", &out), 0);
  EXPECT_EQ(out.rfind("b,delta_deg,P_spin_h,v_imp_mps,M_LR_over_M_tot", 0), 0u) << out;
  EXPECT_NE(out.find("\n0.0,90.0,inf,5.0,0.95"), std::string::npos) << out;
}

TEST(Runner, SigintStopsCleanlyAndResumes) {
  Sandbox box("sigint");
  const auto yaml = box.write("c.yaml", campaign_yaml("sigint", "5, 6, 7, 8"));
  const pid_t pid =
      rubble_spawn({"run", yaml.string(), "--db", box.db().string(), "-j", "2", "--solver-cmd", FAKE_SOLVE},
                   box.dir / "run.log", {"FAKE_SLEEP=30"});
  int running = 0;
  for (int i = 0; i < 100 && running < 2; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    if (fs::exists(box.db())) try {
        running = count(Store::open(box.db(), true), "SELECT COUNT(*) FROM cases WHERE state = 'running'");
      } catch (...) {
      }
  }
  ASSERT_EQ(running, 2);
  kill(pid, SIGINT);
  int status = 0;
  waitpid(pid, &status, 0);
  EXPECT_EQ(WEXITSTATUS(status), 130);
  auto s = Store::open(box.db(), true);
  EXPECT_EQ(count(s, "SELECT COUNT(*) FROM cases WHERE state = 'pending'"), 4);
  EXPECT_EQ(count(s, "SELECT COUNT(*) FROM attempts WHERE status = 'interrupted'"), 2);
  EXPECT_EQ(count(s, "SELECT SUM(attempts) FROM cases"), 0); // interrupts do not use up retries
}

TEST(Runner, RealSolverTinyCampaign) {
  Sandbox box("real");
  const auto yaml = box.write("c.yaml", "name: tiny\ndefaults: {N_t: 50, N_p: 5, t_end_tdyn: 0.3}\n"
                                        "grid:\n  - {b: 0, P_spin_h: [inf, 6], v_imp_mps: 9}\n");
  std::string out;
  ASSERT_EQ(rubble_cli("run " + quote(yaml.string()) + " --db " + quote(box.db().string()) + " -j 2", &out),
            0)
      << out;
  auto s = Store::open(box.db(), true);
  const auto rows = s.outcomes("tiny");
  ASSERT_EQ(rows.size(), 2u);
  for (const auto& r : rows) {
    EXPECT_GT(r.M_LR_over_M_tot, 0.0);
    EXPECT_LE(r.M_LR_over_M_tot, 1.0);
    EXPECT_EQ(r.lon_mass_kg.size(), 12u);
    // M_t = 4/3 pi R^3 rho for R_t 1000 m, 2000 kg/m^3 = 8.38e12 kg; the built pile's mass is that (N m).
    EXPECT_NEAR(r.bodies.M_t_kg, 8.3776e12, 1e-3 * 8.3776e12);
  }
  EXPECT_EQ(
      count(s, "SELECT COUNT(*) FROM attempts WHERE status = 'ok' AND peak_rss_kb > 0 AND cpu_user_s > 0"),
      2);
  // A re-run does nothing.
  ASSERT_EQ(
      rubble_cli("run " + quote(yaml.string()) + " --db " + quote(box.db().string()) + " --dry-run", &out),
      0);
  EXPECT_NE(out.find("2 cases (2 done, 0 pending)"), std::string::npos) << out;
}

// ---- Adaptive search (docs/sweep.md, `search:`) with a law-shaped fake solver ----

TEST(Runner, SearchFindsEachGroupsThresholdResumesAndDryRunAgrees) {
  Sandbox box("search");
  const auto yaml = box.write(
      "s.yaml", "name: s\ndefaults: {N_t: 50, N_p: 5, replicas: 2}\ngrid:\n"
                "  - {b: 0, P_spin_h: [inf, 3], search: {target: 0.5, v_imp_mps: [4, 16], rel_tol: 0.02, "
                "max_runs: 24}}\n");
  const std::string db = quote(box.db().string());
  std::string out;
  ASSERT_EQ(rubble_cli("run " + quote(yaml.string()) + " --db " + db + " --dry-run", &out), 0) << out;
  // Before anything ran: the range's ends and middle, every replica, for both groups.
  EXPECT_NE(out.find("12 cases (0 done, 12 pending)\n"), std::string::npos) << out;
  const std::string solver = " --solver-cmd " + quote(FAKE_SEARCH_SOLVE);
  ASSERT_EQ(rubble_cli("run " + quote(yaml.string()) + " --db " + db + " -j 2" + solver, &out), 0) << out;
  auto s = Store::open(box.db(), true);
  const int n = count(s, "SELECT COUNT(*) FROM cases WHERE state = 'done'");
  EXPECT_GT(n, 12);
  EXPECT_LE(n, 48); // two groups' budgets
  EXPECT_EQ(count(s, "SELECT COUNT(*) FROM cases WHERE state != 'done'"), 0);
  EXPECT_EQ(count(s, "SELECT COUNT(DISTINCT replica) FROM cases"), 2);
  ASSERT_EQ(rubble_cli("status --db " + db, &out), 0) << out;
  // The fake's thresholds: v* = 8 (no spin) and 7 m/s (P = 3 h), each replica offset by <= 0.02.
  const auto v_of = [&](const std::string& label) {
    const auto at = out.find("search " + label);
    EXPECT_NE(at, std::string::npos) << out;
    const auto v = out.find("v* ", at);
    return std::stod(out.substr(v + 3));
  };
  // 0.02 in M_LR/M_tot near the crossing, where dM/dv = -v/v*^2 ~ -1/8 per m/s, is up to 0.16 m/s.
  EXPECT_NEAR(v_of("b=0 delta=90 P=inf"), 8.0, 0.2) << out;
  EXPECT_NEAR(v_of("b=0 delta=90 P=3h"), 7.0, 0.2) << out;
  // Nothing left to do: a second run and the dry run agree with the database.
  ASSERT_EQ(rubble_cli("run " + quote(yaml.string()) + " --db " + db + " -j 2" + solver, &out), 0) << out;
  EXPECT_EQ(count(Store::open(box.db(), true), "SELECT COUNT(*) FROM cases"), n);
  ASSERT_EQ(rubble_cli("run " + quote(yaml.string()) + " --db " + db + " --dry-run", &out), 0) << out;
  EXPECT_NE(out.find(std::to_string(n) + " cases (" + std::to_string(n) + " done, 0 pending)\n"),
            std::string::npos)
      << out;
}

TEST(Runner, SearchCasesOfAnotherSimdTargetAreRefusedOrRerun) {
  // issue 26, N3-B1: a search's stored cases (and another campaign's search reaching the same case ids) done
  // on another SIMD target are refused like grid cases, listed `other` by --dry-run, and solved again with
  // --rerun-other-target.
  Sandbox box("searchtarget");
  const std::string block =
      "defaults: {N_t: 50, N_p: 5}\ngrid:\n  - {b: 0, P_spin_h: 3, search: {target: 0.5, "
      "v_imp_mps: [4, 16], max_runs: 6}}\n";
  const auto a = box.write("a.yaml", "name: sA\n" + block), b = box.write("b.yaml", "name: sB\n" + block);
  const std::string db = " --db " + quote(box.db().string()),
                    solver = " --solver-cmd " + quote(FAKE_SEARCH_SOLVE);
  std::string out;
  ASSERT_EQ(rubble_cli("run " + quote(a.string()) + db + solver, &out,
                       "RUBBLE_SIMD=SCALAR FAKE_SIMD_TARGET=SCALAR"),
            0)
      << out;
  const int n = count(Store::open(box.db(), true), "SELECT COUNT(*) FROM cases WHERE state = 'done'");
  ASSERT_GE(n, 3);
  for (const auto& yaml : {a, b}) {
    EXPECT_EQ(rubble_cli("run " + quote(yaml.string()) + db + solver, &out), 2) << out;
    EXPECT_NE(out.find("ran on SIMD target SCALAR"), std::string::npos) << out;
  }
  ASSERT_EQ(rubble_cli("run " + quote(b.string()) + db + " --dry-run", &out), 0) << out;
  EXPECT_NE(out.find("  other    "), std::string::npos) << out;
  EXPECT_NE(out.find("ran on SIMD target SCALAR, this run uses"), std::string::npos) << out;
  ASSERT_EQ(rubble_cli("run " + quote(b.string()) + db + solver + " --rerun-other-target", &out), 0) << out;
  auto s = Store::open(box.db(), true);
  EXPECT_EQ(count(s,
                  "SELECT COUNT(*) FROM results WHERE json_extract(result_json, '$.numerics.simd_target') = "
                  "'SCALAR'"),
            0);
  EXPECT_EQ(count(s, "SELECT COUNT(*) FROM cases WHERE state != 'done'"), 0);
  ASSERT_EQ(rubble_cli("run " + quote(a.string()) + db + solver, &out), 0) << out; // this target's now
  // A search case can be solved again by its id, as --dry-run lists it (N4-W8).
  const auto id =
      Store::open(box.db(), true).query("SELECT case_id FROM cases LIMIT 1").rows.at(0).at(0).value();
  ASSERT_EQ(rubble_cli("run " + quote(a.string()) + db + " --dry-run --rerun " + id, &out), 0) << out;
  EXPECT_NE(out.find(id + "  rerun  "), std::string::npos) << out; // and the dry run says so (N6-W1)
  ASSERT_EQ(rubble_cli("run " + quote(a.string()) + db + solver + " --rerun " + id, &out), 0) << out;
  EXPECT_NE(out.find("rerun " + id + ": reset to pending"), std::string::npos) << out;
}

TEST(Runner, AnalyzeOfALadderOverNtAnalysesEachRungAndExtrapolates) {
  // Cases that differ in N_t are analysed per N_t (never pooled) and put on the resolution ladder (issue 10).
  // The fake solver ignores N_t, so both rungs are the same data: the extrapolation in N^(-1/3) must be flat
  // (slope 0) with the limit equal to the rungs' common Q*_RD.
  Sandbox box("ladder");
  const auto yaml =
      box.write("l.yaml", "name: l\ndefaults: {N_p: 5, replicas: 2}\ngrid:\n"
                          "  - {b: 0, P_spin_h: [inf, 3], N_t: [50, 60], v_imp_mps: [6, 8, 10]}\n");
  const std::string db = quote(box.db().string());
  std::string out;
  ASSERT_EQ(rubble_cli("run " + quote(yaml.string()) + " --db " + db + " -j 2 --solver-cmd " +
                           quote(FAKE_SEARCH_SOLVE),
                       &out),
            0)
      << out;
  const auto dir = box.dir / "a";
  ASSERT_EQ(rubble_cli("analyze --db " + db + " --campaign l --out " + quote(dir.string()), &out), 0) << out;
  EXPECT_NE(out.find("differ in N_t (50, 60)"), std::string::npos) << out;
  for (const char* sub : {"N_t-50", "N_t-60"}) {
    EXPECT_TRUE(fs::exists(dir / sub / "summary.json")) << sub;
    EXPECT_TRUE(fs::exists(dir / sub / "spin_ratio.png")) << sub;
  }
  EXPECT_GT(fs::file_size(dir / "ladder.png"), 5000u);
  std::ifstream in(dir / "summary.json");
  const auto j = nlohmann::json::parse(in);
  ASSERT_EQ(j["settings"].size(), 2u);
  EXPECT_EQ(j["settings"][0]["keys"]["N_t"], 50);
  EXPECT_EQ(j["settings"][0]["n_runs"], 12);
  ASSERT_EQ(j["groups"].size(), 4u); // 2 spins x 2 rungs, each tagged with its setting
  EXPECT_EQ(j["groups"][3]["setting"]["N_t"], 60);
  EXPECT_FALSE(j["groups"][3]["qstar_law"]["ci95"].is_null());
  const auto& L = j["ladder"];
  EXPECT_EQ(L["rungs_N_t"], nlohmann::json::array({50, 60}));
  ASSERT_EQ(L["qstar"].size(), 4u); // law and line, each spin
  ASSERT_EQ(L["K"].size(), 2u);
  for (const auto& s : L["qstar"]) {
    const double q = s["points"][0]["value"];
    // The same outcomes in another case order: equal to rounding. Two identical rungs: limit = Q* (1e-9
    // relative: a weighted least-squares solve in x ~ 0.26 whose rounding the lever arm to x = 0 amplifies).
    EXPECT_NEAR(s["points"][1]["value"].get<double>(), q, 1e-12 * q);
    EXPECT_NEAR(s["extrapolation"]["value"].get<double>(), q, 1e-9 * q);
    EXPECT_NEAR(s["extrapolation"]["slope"].get<double>(), 0, 1e-9 * q);
    EXPECT_EQ(s["converged_from_N_t"], 50);
  }
}

TEST(Runner, SearchKilledAndResumedProposesWhatAnUninterruptedRunWould) {
  const std::string text = "name: k\ndefaults: {N_t: 50, N_p: 5}\ngrid:\n"
                           "  - {b: 0, search: {v_imp_mps: [4, 16], rel_tol: 0.02, max_runs: 10}}\n";
  Sandbox ref("search_ref"), cut("search_cut");
  const auto solver = std::string(FAKE_SEARCH_SOLVE);
  std::string out;
  ASSERT_EQ(rubble_cli("run " + quote(ref.write("k.yaml", text).string()) + " --db " +
                           quote(ref.db().string()) + " --solver-cmd " + quote(solver),
                       &out),
            0)
      << out;
  // The interrupted run: a solver that sleeps, killed after the first cases are recorded.
  const auto slow = cut.write("slow.sh", "#!/bin/sh\nsleep 0.3\nexec " + quote(solver) + " \"$@\"\n");
  fs::permissions(slow, fs::perms::owner_all);
  const auto yaml = cut.write("k.yaml", text);
  const pid_t pid = rubble_spawn(
      {"run", yaml.string(), "--db", cut.db().string(), "--solver-cmd", slow.string()}, cut.dir / "run1.log");
  int done = 0;
  for (int i = 0; i < 400 && done < 4; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(25));
    if (fs::exists(cut.db())) try {
        done = count(Store::open(cut.db(), true), "SELECT COUNT(*) FROM cases WHERE state = 'done'");
      } catch (...) {
      }
  }
  kill(pid, SIGKILL);
  waitpid(pid, nullptr, 0);
  ASSERT_GE(done, 4);
  ASSERT_EQ(rubble_cli("run " + quote(yaml.string()) + " --db " + quote(cut.db().string()) +
                           " --solver-cmd " + quote(solver),
                       &out),
            0)
      << out;
  // Same speeds in both databases: the proposals depend only on the finished results.
  const std::string speeds = "SELECT group_concat(v, ' ') FROM (SELECT v_imp_mps AS v FROM cases ORDER BY v)";
  EXPECT_EQ(Store::open(cut.db(), true).query(speeds).rows.at(0).at(0),
            Store::open(ref.db(), true).query(speeds).rows.at(0).at(0));
}
