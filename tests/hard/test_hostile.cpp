// Hostile input and resource limits for `rubble solve` (issue 11; docs/stability.md "Hostile input"): every
// refusal is exit 2 with a bounded message naming the key, before anything large is allocated; checkpoints
// resume bit-identically; a failed run keeps what it wrote.
#include "hard_cli.hpp"
#include "solver/core/simd_target.hpp"
#include "solver/core/version.hpp"

#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstring>
#include <fcntl.h>
#include <gtest/gtest.h>

namespace hard {
namespace {

using rubble::H5Attributes;
using rubble::Particles;
using rubble::particles_read_h5;
using rubble::snapshots_count_h5;
using rubble::Vec3Array;

// The tiny scene of the sweep tests, as --set overrides.
std::vector<std::string> tiny(std::vector<std::string> more = {}) {
  std::vector<std::string> s = {"N_t=50", "N_p=5", "t_end_tdyn=0.3"};
  s.insert(s.end(), more.begin(), more.end());
  return s;
}

void expect_bad_input(const SolveRun& r, const std::string& needle) {
  EXPECT_EQ(r.rc, 2) << r.log;
  EXPECT_NE(r.log.find(needle), std::string::npos) << r.log;
  EXPECT_LT(r.log.size(), 2000u) << r.log;
}

TEST(Hostile, ResourceLimitsRefuseBeforeAnythingIsBuilt) {
  const auto dir = sandbox_make("limits");
  const auto t0 = std::chrono::steady_clock::now();
  expect_bad_input(solve_cli(dir, tiny({"N_t=1000000000"})), "key 'N_t'");
  expect_bad_input(solve_cli(dir, tiny({"dt_s=1e-300"})), "key 'dt_s'");
  expect_bad_input(solve_cli(dir, tiny({"t_end_tdyn=1e300"})), "key 't_end_tdyn'");
  expect_bad_input(solve_cli(dir, tiny({"k_n=1e300"})), "key 'k_n'");
  // Refused in well under a second each: nothing was allocated or built first.
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 10.0);
  // The overrides are honoured both ways: 100 steps, or 1 kB for 55 particles, refuse the tiny scene, naming
  // the option that sets the limit.
  const fs::path scene = dir / "scene.yaml";
  for (const std::string limit : {"--max-steps 100", "--max-memory-gb 1e-6"}) {
    const auto r = rubble_cli("solve " + quote(scene.string()) + " --set N_t=50 --set N_p=5 " + limit +
                                  " --out " + quote((dir / "o").string()),
                              dir / "max.log");
    EXPECT_EQ(r.rc, 2) << r.log;
    EXPECT_NE(r.log.find(limit.substr(0, limit.find(' '))), std::string::npos) << r.log;
  }
}

TEST(Hostile, ExtremeFiniteValuesAreBadInputNotUnstableRuns) {
  const auto dir = sandbox_make("extreme");
  expect_bad_input(solve_cli(dir, tiny({"v_imp_mps=1e308"})), "key 'v_imp_mps'");
  expect_bad_input(solve_cli(dir, tiny({"R_t_m=1e-300"})), "key 'R_t_m'");
  expect_bad_input(solve_cli(dir, tiny({"R_t_m=1e300"})), "key 'R_t_m'");
  expect_bad_input(solve_cli(dir, tiny({"v_imp_mps=1e5"})), "raise v_max_mps");
}

TEST(Hostile, ARunThatEndsBeforeTheBodiesTouchIsRefused) {
  // The case: at 1 m/s from 50 R_t the bodies first touch at t ~ 1e5 s, long after t_end (0.3 t_dyn
  // = 821 s). The set-up knows the contact time: exit 2 naming both times, nothing written.
  const auto dir = sandbox_make("precontact");
  auto r = solve_cli(dir, tiny({"v_imp_mps=1", "start_distance_Rt=50"}));
  expect_bad_input(r, "key 't_end_tdyn'");
  EXPECT_NE(r.log.find("first touch at t ="), std::string::npos) << r.log;
  EXPECT_NE(r.log.find("expect_contact: false"), std::string::npos) << r.log;
  EXPECT_FALSE(fs::exists(r.out / "result.json"));
  // An end just after contact but inside the margin is refused too; the target alone is allowed on request.
  expect_bad_input(solve_cli(dir, tiny({"t_end_tdyn=0.11"})), "key 't_end_tdyn'");
  r = solve_cli(dir, tiny({"v_imp_mps=1", "start_distance_Rt=50", "expect_contact=false"}));
  EXPECT_EQ(r.rc, 0) << r.log;
}

TEST(Hostile, StartDistanceIsCheckedAgainstTheRealPileExtents) {
  const auto dir = sandbox_make("start");
  // 1.5 R_t passes the bulk-radius check (contact at 1.46 R_t), but the outer grains reach further.
  const auto r = solve_cli(dir, tiny({"start_distance_Rt=1.5"}));
  expect_bad_input(r, "key 'start_distance_Rt'");
  EXPECT_EQ(r.log.find("v_max_mps"), std::string::npos) << r.log;
}

TEST(Hostile, MessagesAreBoundedAndPrecise) {
  const auto dir = sandbox_make("messages");
  expect_bad_input(solve_cli(dir, tiny({"v_imp_mps=" + std::string(100000, '7') + "x"})), "bytes)");
  expect_bad_input(solve_cli(dir, tiny({std::string(100000, 'q') + "=1"})), "unknown key");
  expect_bad_input(solve_cli(dir, tiny({"N_t=99999999999999999999"})), "integer out of range");
  expect_bad_input(solve_cli(dir, tiny({"v_imp_mps=1e-400"})), "out of range");
  file_write(dir / "two.yaml", "N_t: 50\n---\nN_t: 60\n");
  const auto r =
      rubble_cli("solve " + quote((dir / "two.yaml").string()) + " --out " + quote((dir / "o").string()),
                 dir / "two.log");
  EXPECT_EQ(r.rc, 2) << r.log;
  EXPECT_NE(r.log.find("two.yaml:3: a second YAML document"), std::string::npos) << r.log;
}

TEST(Hostile, CommandLineErrorsExitTwoWithShortMessages) {
  const auto dir = sandbox_make("cli");
  file_write(dir / "scene.yaml", "N_t: 50\n");
  const std::string scene = quote((dir / "scene.yaml").string()),
                    out = " --out " + quote((dir / "o").string());
  for (const std::string& args :
       {"solve " + scene + " --threads -3" + out, "solve " + scene + " --threads x" + out,
        "solve " + quote((dir / "missing.yaml").string()) + out, "solve " + quote(dir.string()) + out,
        std::string("frob"), "run " + scene + " --jobs 0", "run " + scene + " --threads-per-job -3",
        "solve " + scene + " --max-memory-gb nan" + out, "solve " + scene + " --out ''",
        "solve " + scene + " --checkpoint-every 1.5steps" + out, "run " + scene + " --max-memory-gb inf"}) {
    const auto r = rubble_cli(args, dir / "cli.log");
    EXPECT_EQ(r.rc, 2) << args << "\n" << r.log;
    EXPECT_EQ(r.log.rfind("error: ", 0), 0u) << args << "\n" << r.log;
    EXPECT_LT(r.log.size(), 400u) << args << "\n" << r.log; // no 300-digit ranges
  }
  // An unknown command is named (CLI11 alone said "A subcommand is required"), with the real ones.
  const auto frob = rubble_cli("frob --help", dir / "frob.log");
  EXPECT_EQ(frob.rc, 2) << frob.log;
  EXPECT_EQ(frob.log.rfind("error: unknown command 'frob' (commands: solve, ", 0), 0u) << frob.log;
  EXPECT_EQ(std::count(frob.log.begin(), frob.log.end(), '\n'), 1) << frob.log;
  // rubble 0.x.y (<git describe>, physics version N, SIMD target T), also as -V; the release is the one
  // CITATION.cff and the Python package give.
  for (const char* flag : {"--version", "-V"}) {
    const auto v = rubble_cli(flag, dir / "v.log");
    EXPECT_EQ(v.rc, 0) << flag << v.log;
    EXPECT_EQ(v.log.rfind(std::string("rubble ") + rubble::release_version() + " (", 0), 0u) << v.log;
    EXPECT_NE(v.log.find("physics version"), std::string::npos) << v.log;
    EXPECT_NE(v.log.find("SIMD target "), std::string::npos) << v.log;
  }
  const std::string citation = hard::file_read(fs::path(RUBBLE_SOURCE_DIR) / "CITATION.cff");
  const std::string pyproject = hard::file_read(fs::path(RUBBLE_SOURCE_DIR) / "python" / "pyproject.toml");
  EXPECT_NE(citation.find(std::string("\nversion: ") + rubble::release_version() + "\n"), std::string::npos);
  EXPECT_NE(pyproject.find(std::string("version = \"") + rubble::release_version() + "\""),
            std::string::npos);
}

Particles final_state(const fs::path& out) {
  return particles_read_h5(out / "final.h5");
}

bool same_bytes(const Vec3Array& a, const Vec3Array& b) {
  const auto eq = [](const std::vector<double>& x, const std::vector<double>& y) {
    return x.size() == y.size() && std::memcmp(x.data(), y.data(), x.size() * sizeof(double)) == 0;
  };
  return eq(a.x, b.x) && eq(a.y, b.y) && eq(a.z, b.z);
}

TEST(Hostile, CheckpointedRunResumesBitIdentically) {
  const auto dir = sandbox_make("checkpoint");
  // With an outcome history: its records before the kill come back from the checkpoint.
  const auto sets = tiny({"seed=3", "outcome_every_tdyn=0.02"});
  const SolveRun whole = solve_cli(dir, sets, 1, "", "whole");
  ASSERT_EQ(whole.rc, 0) << whole.log;
  const std::int64_t steps = whole.result["numerics"]["steps"];
  ASSERT_GT(steps, 600);

  // Checkpoint every 200 steps and stop after the second one: a kill at a known place.
  const fs::path scene = dir / "scene.yaml";
  std::string args = "solve " + quote(scene.string());
  for (const auto& s : sets) args += " --set " + quote(s);
  args += " --set " + quote("pile_cache=" + pile_cache_dir().string()) + " --threads 1 --out " +
          quote((dir / "parts").string()) + " --checkpoint-every 200steps";
  const auto stopped = rubble_cli(args + " --halt-after-checkpoints 2", dir / "parts1.log");
  ASSERT_EQ(stopped.rc, 75) << stopped.log;
  EXPECT_TRUE(fs::exists(dir / "parts" / "checkpoint.bin"));
  EXPECT_FALSE(fs::exists(dir / "parts" / "result.json"));
  const auto resumed = rubble_cli(args + " --resume", dir / "parts2.log");
  ASSERT_EQ(resumed.rc, 0) << resumed.log;
  EXPECT_NE(resumed.log.find("resumed from"), std::string::npos) << resumed.log;
  EXPECT_FALSE(fs::exists(dir / "parts" / "checkpoint.bin")); // done: nothing left to resume

  const auto r2 = nlohmann::json::parse(file_read(dir / "parts" / "result.json"));
  EXPECT_EQ(r2["timing"]["resumed_from_step"].get<std::int64_t>(), 400);
  EXPECT_EQ(r2["numerics"], whole.result["numerics"]);
  EXPECT_EQ(r2["outcome"], whole.result["outcome"]);
  EXPECT_GE(r2["outcome"]["history"]["t_s"].size(), 5u);
  EXPECT_EQ(r2["diagnostics"], whole.result["diagnostics"]);
  const Particles a = final_state(whole.out), b = final_state(dir / "parts");
  EXPECT_TRUE(same_bytes(a.pos, b.pos));
  EXPECT_TRUE(same_bytes(a.vel, b.vel));
  EXPECT_TRUE(same_bytes(a.spin, b.spin));

  // A checkpoint of another scene is not resumed from.
  const auto other = rubble_cli(args + " --halt-after-checkpoints 1", dir / "parts3.log");
  ASSERT_EQ(other.rc, 75) << other.log;
  const auto mismatch = rubble_cli(args + " --set seed=4 --resume", dir / "parts4.log");
  EXPECT_EQ(mismatch.rc, 0) << mismatch.log;
  EXPECT_NE(mismatch.log.find("is of another scene"), std::string::npos) << mismatch.log;

  // A checkpoint written on another SIMD target holds another target's pile (issue 26, N3-B2: resumed, it
  // gave that pile's outcome under this target's name): not resumed from, said so.
  const auto targets = rubble::simd::targets_available();
  if (targets.size() >= 2) {
    const std::string other_target = targets[1]; // [0] is the CPU's best: the one these runs use
    const auto theirs =
        rubble_cli(args + " --halt-after-checkpoints 1", dir / "parts5.log", "RUBBLE_SIMD=" + other_target);
    ASSERT_EQ(theirs.rc, 75) << theirs.log;
    const auto ours = rubble_cli(args + " --resume", dir / "parts6.log");
    EXPECT_EQ(ours.rc, 0) << ours.log;
    EXPECT_NE(ours.log.find("was written on SIMD target " + other_target), std::string::npos) << ours.log;
    EXPECT_EQ(ours.log.find("resumed from"), std::string::npos) << ours.log;
    const auto r3 = nlohmann::json::parse(file_read(dir / "parts" / "result.json"));
    EXPECT_EQ(r3["outcome"], whole.result["outcome"]); // this target's own run, from step 0
  }
}

TEST(Hostile, SigtermDuringTheRunSavesACheckpoint) {
  // SIGTERM, SIGHUP (the terminal or ssh session went away), SIGUSR1 (a batch system's warning before its
  // time limit), SIGXCPU (a CPU-time limit), SIGALRM and SIGPIPE: all but the first used to end the run
  // without a checkpoint.
  for (const int sig : {SIGTERM, SIGHUP, SIGUSR1, SIGPIPE, SIGXCPU, SIGALRM}) {
    const auto dir = sandbox_make("sigterm" + std::to_string(sig));
    file_write(dir / "scene.yaml",
               "N_t: 50\nN_p: 5\nt_end_tdyn: 50\npile_cache: " + pile_cache_dir().string() + "\n");
    // A temporary file a SIGKILLed session left behind: the next session removes it.
    fs::create_directories(dir / "out");
    file_write(dir / "out" / ".snapshots.h5.tmp.Ab12Cd", "left by a killed run");
    const auto log = dir / "run.log";
    const pid_t pid = fork();
    if (pid == 0) {
      const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      dup2(fd, 1);
      dup2(fd, 2);
      execl(RUBBLE_BINARY, RUBBLE_BINARY, "solve", (dir / "scene.yaml").c_str(), "--threads", "1", "--out",
            (dir / "out").c_str(), "--max-steps", "1e9", static_cast<char*>(nullptr));
      _exit(127);
    }
    // Wait until the step loop runs (the scene line is printed just before it).
    for (int i = 0; i < 400 && file_read(log).find("scene: N=") == std::string::npos; ++i) usleep(25000);
    usleep(200000);
    EXPECT_FALSE(fs::exists(dir / "out" / ".snapshots.h5.tmp.Ab12Cd"));
    kill(pid, sig);
    int status = 0;
    waitpid(pid, &status, 0);
    ASSERT_TRUE(WIFEXITED(status)) << sig << file_read(log);
    EXPECT_EQ(WEXITSTATUS(status), 128 + sig) << file_read(log);
    EXPECT_TRUE(fs::exists(dir / "out" / "checkpoint.bin")) << file_read(log);
    EXPECT_NE(file_read(log).find("--resume"), std::string::npos) << file_read(log);
    EXPECT_GE(snapshots_count_h5(dir / "out" / "snapshots.h5"), 1u); // kept, not deleted with its temporary
  }
}

TEST(Hostile, StoppedRunKeepsItsSnapshots) {
  const auto dir = sandbox_make("stopped");
  const fs::path scene = dir / "scene.yaml";
  file_write(scene, "N_t: 50\nN_p: 5\nt_end_tdyn: 0.3\nsnapshot_every: 50\npile_cache: " +
                        pile_cache_dir().string() + "\n");
  const auto r =
      rubble_cli("solve " + quote(scene.string()) + " --threads 1 --out " + quote((dir / "o").string()) +
                     " --checkpoint-every 200steps --halt-after-checkpoints 1",
                 dir / "o.log");
  ASSERT_EQ(r.rc, 75) << r.log;
  ASSERT_TRUE(fs::exists(dir / "o" / "snapshots.h5")) << r.log;  // was deleted with its temporary file
  EXPECT_EQ(snapshots_count_h5(dir / "o" / "snapshots.h5"), 5u); // steps 0, 50, 100, 150, 200
  EXPECT_TRUE(fs::exists(dir / "o" / "checkpoint.bin"));
}

// A valid scene whose run goes bad (the test hook RUBBLE_TEST_NAN_AT_STEP puts a NaN into a velocity at the
// first block end from step 25: the finite check catches it in the next block). Gravity blocks of 10 steps:
// frames are written at block ends, so the run writes some before it fails.
SolveRun unstable_run(const fs::path& dir) {
  return solve_cli(dir, tiny({"snapshot_every=10", "gravity_every=10"}), 1, "RUBBLE_TEST_NAN_AT_STEP=25");
}

TEST(Hostile, AnUnresolvedTangentialSpringIsRefusedAtSetUp) {
  // kt_over_kn = 1 at 5 steps per contact: the normal spring is resolved, the tangential one (half-period
  // tau sqrt((2/7) / 1) = 0.53 tau, 2.7 steps) is not, and the run used to explode, telling the user to raise
  // v_max_mps. Now refused before the first step, naming the tangential spring and what resolves it.
  const auto dir = sandbox_make("kt");
  const SolveRun r = solve_cli(dir, tiny({"kt_over_kn=1", "mu_s=1e9", "steps_per_contact=5"}));
  EXPECT_EQ(r.rc, 2) << r.log;
  EXPECT_NE(r.log.find("the tangential spring (kt_over_kn = 1"), std::string::npos) << r.log;
  EXPECT_NE(r.log.find("raise steps_per_contact to >= 9.35"), std::string::npos) << r.log;
  EXPECT_EQ(r.log.find("v_max_mps"), std::string::npos) << r.log;
  // At the steps it names the same spring runs (5 steps per tangential half-period).
  const SolveRun ok =
      solve_cli(dir, tiny({"kt_over_kn=1", "mu_s=1e9", "steps_per_contact=9.4"}), 1, "", "ok");
  EXPECT_EQ(ok.rc, 0) << ok.log;
}

TEST(Hostile, AReusedOutputFolderHoldsOnlyTheNewRunsFiles) {
  // A run with frames, then another scene into the same folder without frames: the first run's series must
  // go (rubble show drew it as the second run's, and its mass-loss map from the other run's positions).
  const auto dir = sandbox_make("reuse");
  ASSERT_EQ(solve_cli(dir, tiny({"P_spin_h=3", "v_imp_mps=5", "snapshot_frames=8"})).rc, 0);
  ASSERT_TRUE(fs::exists(dir / "out" / "snapshots.h5"));
  const SolveRun again = solve_cli(dir, tiny({"seed=2", "snapshot_frames=0"}));
  ASSERT_EQ(again.rc, 0) << again.log;
  EXPECT_FALSE(fs::exists(again.out / "snapshots.h5"));
  EXPECT_FALSE(fs::exists(again.out / "snapshots.xdmf"));
  EXPECT_EQ(again.result["scene"]["seed"], 2);
  // An unstable run into a folder with a finished result: no old result.json or final.h5 beside failed.h5.
  const SolveRun failed =
      solve_cli(dir, tiny({"snapshot_every=10", "gravity_every=10"}), 1, "RUBBLE_TEST_NAN_AT_STEP=25");
  ASSERT_EQ(failed.rc, 3) << failed.log;
  EXPECT_TRUE(fs::exists(failed.out / "failed.h5"));
  EXPECT_FALSE(fs::exists(failed.out / "result.json"));
  EXPECT_FALSE(fs::exists(failed.out / "final.h5"));
}

TEST(Hostile, RunsThatNeverCollideAreSaidSoAndNotFitted) {
  // With expect_contact: false a run may end before first contact: at 1.5 and 2 m/s the tiny scene's bodies
  // meet after t_end. Their "outcome" is the target alone (M_LR/M_tot 0.909) and was fitted into a Q*.
  const auto dir = sandbox_make("nocollision");
  file_write(dir / "nc.yaml", "name: nc\ndefaults: {N_t: 50, N_p: 5, t_end_tdyn: 0.3, snapshot_frames: 0, "
                              "expect_contact: false, pile_cache: " +
                                  pile_cache_dir().string() +
                                  "}\ngrid:\n  - {b: 0, v_imp_mps: [1.5, 2, 9, 12]}\n");
  const std::string db = (dir / "nc.sqlite").string();
  const CliRun run =
      rubble_cli("run " + quote((dir / "nc.yaml").string()) + " --db " + quote(db), dir / "run.log");
  ASSERT_EQ(run.rc, 0) << run.log;
  const CliRun q =
      rubble_cli("query --db " + quote(db) +
                     " \"SELECT COUNT(*) FROM results WHERE warnings_json LIKE '%no collision: the "
                     "bodies never touched%'\"",
                 dir / "q.log");
  EXPECT_NE(q.log.find("\n2"), std::string::npos) << q.log;
  const CliRun an = rubble_cli(
      "analyze --db " + quote(db) + " --campaign nc --out " + quote((dir / "an").string()), dir / "an.log");
  EXPECT_NE(an.log.find("note: 2 run(s) left out: they ended before the bodies touched"), std::string::npos)
      << an.log;
  const auto summary = nlohmann::json::parse(file_read(dir / "an" / "summary.json"));
  EXPECT_EQ(summary["groups"].at(0)["n"], 2) << summary.dump();
}

TEST(Hostile, FailedRunKeepsItsSnapshotsAndLastState) {
  const auto dir = sandbox_make("failed");
  const SolveRun r = unstable_run(dir);
  ASSERT_EQ(r.rc, 3) << r.log;
  EXPECT_NE(r.log.find("error: unstable run: "), std::string::npos) << r.log;
  EXPECT_FALSE(fs::exists(r.out / "result.json"));
  EXPECT_FALSE(fs::exists(r.out / "final.h5"));
  // The last state, at the step the error names, and the frames written before it.
  H5Attributes attrs;
  const Particles last = particles_read_h5(r.out / "failed.h5", &attrs);
  EXPECT_EQ(last.size(), 55u);
  const auto step = std::get<std::int64_t>(attrs.at("step"));
  EXPECT_NE(r.log.find(fmt::format("at step {} ", step)), std::string::npos) << r.log;
  const std::size_t frames = snapshots_count_h5(r.out / "snapshots.h5");
  ASSERT_GE(frames, 2u); // steps 0 and 10 at least
  // One frame per 10-step block up to the failing step: the bad velocity came in at the block end of step 30,
  // after that block's frame, so the frames are steps 0-30 and the failure is named at step 30.
  const auto last_frame = rubble::snapshot_read_h5(r.out / "snapshots.h5", frames).step;
  EXPECT_EQ(frames, static_cast<std::size_t>(last_frame / 10 + 1)) << "one frame per 10 steps";
  EXPECT_LE(last_frame, step);
  EXPECT_GE(step, 25);
}

TEST(Hostile, CheckpointThatIsADirectoryIsNamed) {
  // DIR/checkpoint.bin a directory: refused before the run, naming it (exit 1). It used to be taken for a
  // checkpoint that is not there (with --resume, a warning), then the finished run failed at its very end,
  // "cannot remove: Directory not empty", after writing a complete result.
  const auto dir = sandbox_make("checkpoint_dir");
  fs::create_directories(dir / "out" / "checkpoint.bin");
  file_write(dir / "out" / "checkpoint.bin" / "keep", "mine\n");
  const fs::path scene = dir / "scene.yaml";
  file_write(scene, "# every key from --set\n");
  std::string args = "solve " + quote(scene.string());
  for (const auto& s : tiny({"pile_cache=" + pile_cache_dir().string()})) args += " --set " + quote(s);
  for (const char* resume : {"", " --resume"}) {
    const auto r =
        rubble_cli(args + " --threads 1" + resume + " --out " + quote((dir / "out").string()), dir / "r.log");
    EXPECT_EQ(r.rc, 1) << r.log;
    EXPECT_NE(r.log.find((dir / "out" / "checkpoint.bin").string() + ": is a directory, not a checkpoint"),
              std::string::npos)
        << r.log;
    EXPECT_EQ(r.log.find("filesystem error"), std::string::npos) << r.log;
    EXPECT_FALSE(fs::exists(dir / "out" / "result.json"));
    EXPECT_TRUE(fs::exists(dir / "out" / "checkpoint.bin" / "keep"));
  }
}

TEST(Hostile, OutputFoldersUnderAFileAreNamed) {
  // --out below a regular file: one line naming the option, the path and the file in the way (it used to be
  // "filesystem error: cannot create directories: Not a directory"), for solve as for analyze.
  const auto dir = sandbox_make("out_under_file");
  file_write(dir / "afile", "x\n");
  file_write(dir / "scene.yaml", "# every key from --set\n");
  std::string args = "solve " + quote((dir / "scene.yaml").string());
  for (const auto& s : tiny({"pile_cache=" + pile_cache_dir().string()})) args += " --set " + quote(s);
  const auto r = rubble_cli(args + " --out " + quote((dir / "afile" / "sub").string()), dir / "r.log");
  EXPECT_EQ(r.rc, 1) << r.log;
  EXPECT_NE(r.log.find("--out " + (dir / "afile" / "sub").string() + ": " + (dir / "afile").string() +
                       " is a file, not a folder"),
            std::string::npos)
      << r.log;
  const auto a = rubble_cli("analyze --db " + quote((dir / "none.sqlite").string()) + " --out " +
                                quote((dir / "afile").string()),
                            dir / "a.log");
  EXPECT_EQ(a.rc, 1) << a.log;
  EXPECT_NE(a.log.find("--out " + (dir / "afile").string() + ": " + (dir / "afile").string() +
                       " is a file, not a folder"),
            std::string::npos)
      << a.log;
  // A symlink loop on the way (N3-W9: a raw "filesystem error ... Too many levels of symbolic links").
  fs::create_symlink(dir / "loopA", dir / "loopB");
  fs::create_symlink(dir / "loopB", dir / "loopA");
  const auto l = rubble_cli(args + " --out " + quote((dir / "loopA").string()), dir / "l.log");
  EXPECT_EQ(l.rc, 1) << l.log;
  EXPECT_NE(l.log.find("--out " + (dir / "loopA").string() + ": " + (dir / "loopA").string() +
                       " is a symbolic link to nowhere"),
            std::string::npos)
      << l.log;
}

TEST(Hostile, ThePreContactAdviceIsAccepted) {
  // "Set t_end_tdyn >= X" was rounded to nearest: 0.20317 printed 0.203, which the same check refuses. The
  // printed bound, taken as given, now runs.
  const auto dir = sandbox_make("advice");
  const auto r = solve_cli(dir, tiny({"t_end_tdyn=0.01", "snapshot_frames=0"}));
  expect_bad_input(r, "Set t_end_tdyn >= ");
  const auto at = r.log.find("Set t_end_tdyn >= ") + std::string("Set t_end_tdyn >= ").size();
  const std::string advised = r.log.substr(at, r.log.find(',', at) - at);
  const auto ok = solve_cli(dir, tiny({"t_end_tdyn=" + advised, "snapshot_frames=0"}), 1, "", "ok");
  EXPECT_EQ(ok.rc, 0) << advised << "\n" << ok.log;
}

TEST(Hostile, ExportFrameBeyondTheSeriesIsBadInput) {
  // --frame 99 of an 8-frame series is an option out of range (exit 2), not an I/O error (it was exit 1).
  const auto dir = sandbox_make("export_frame");
  const auto r = solve_cli(dir, tiny({"snapshot_frames=4"}));
  ASSERT_EQ(r.rc, 0) << r.log;
  const auto e = rubble_cli("export " + quote(r.out.string()) + " --format ss --frame 99 --out " +
                                quote((dir / "x.ss").string()),
                            dir / "e.log");
  EXPECT_EQ(e.rc, 2) << e.log;
  EXPECT_NE(e.log.find("--frame 99: the series has frames 1 to"), std::string::npos) << e.log;
  EXPECT_FALSE(fs::exists(dir / "x.ss"));
  // -1 is quoted as given (it was read as 18446744073709551615), and so is a number past 64 bits (N3-W9).
  for (const std::string frame : {"-1", "0", "99999999999999999999", "2x", ""}) {
    const auto bad = rubble_cli("export " + quote(r.out.string()) + " --format ss --out " +
                                    quote((dir / "x.ss").string()) + " --frame " + quote(frame),
                                dir / "e2.log"); // an empty --frame is given, not "no frame" (N4-W6)
    EXPECT_EQ(bad.rc, 2) << bad.log;
    EXPECT_NE(bad.log.find("--frame " + frame + ": must be a frame number, 1 or more"), std::string::npos)
        << bad.log;
  }
}

TEST(Hostile, ExportThroughASymlinkWritesItsFile) {
  // --out a symbolic link: the file it points to is written and the link stays (N4-W7: the atomic write put
  // a file in the link's place); a loop is refused (exit 2) instead of being replaced by a file.
  const auto dir = sandbox_make("export_link");
  const auto r = solve_cli(dir, tiny({"snapshot_frames=0"}));
  ASSERT_EQ(r.rc, 0) << r.log;
  const auto export_to = [&](const std::string& name) {
    return rubble_cli("export " + quote(r.out.string()) + " --format ss --out " +
                          quote((dir / name).string()),
                      dir / (name + ".log"));
  };
  std::ofstream(dir / "target.ss") << "x";
  fs::create_symlink("target.ss", dir / "link.ss");
  const auto e = export_to("link.ss");
  EXPECT_EQ(e.rc, 0) << e.log;
  EXPECT_TRUE(fs::is_symlink(dir / "link.ss"));
  EXPECT_GT(fs::file_size(dir / "target.ss"), 1u);
  fs::create_symlink(dir / "loopB", dir / "loopA");
  fs::create_symlink(dir / "loopA", dir / "loopB");
  const auto l = export_to("loopA");
  EXPECT_EQ(l.rc, 2) << l.log;
  EXPECT_NE(l.log.find("a symbolic link that does not resolve"), std::string::npos) << l.log;
  EXPECT_TRUE(fs::is_symlink(dir / "loopA"));
  // A link to nowhere is refused too, naming where it points (it is no loop).
  fs::create_symlink("missing.ss", dir / "dangling.ss");
  const auto d = export_to("dangling.ss");
  EXPECT_EQ(d.rc, 2) << d.log;
  EXPECT_NE(d.log.find("it points to missing.ss, which does not exist"), std::string::npos) << d.log;
  EXPECT_TRUE(fs::is_symlink(dir / "dangling.ss"));
}

TEST(Hostile, AnEmptyAttachedValueIsEmpty) {
  // `--db=` is an empty --db (refused), not `--db` taking the next argument (N5-W2: `--db= --dry-run` ran
  // the campaign into a database named --dry-run, `--out= --quiet` solved into ./--quiet).
  const auto dir = sandbox_make("empty_value");
  const auto r = solve_cli(dir, tiny({"snapshot_frames=0"}));
  ASSERT_EQ(r.rc, 0) << r.log;
  const auto db = rubble_cli("status --db= --campaign x", dir / "db.log");
  EXPECT_EQ(db.rc, 2) << db.log;
  EXPECT_NE(db.log.find("--db: must not be empty"), std::string::npos) << db.log;
  const auto out =
      rubble_cli("export " + quote(r.out.string()) + " --format ss --out= --frame 1", dir / "o.log");
  EXPECT_EQ(out.rc, 2) << out.log;
  EXPECT_NE(out.log.find("--out: must not be empty"), std::string::npos) << out.log;
  EXPECT_FALSE(fs::exists("--frame"));
}

TEST(Hostile, ResumedRunContinuesTheSnapshotSeries) {
  const auto dir = sandbox_make("series");
  const auto sets = tiny({"seed=3", "snapshot_every=5000"});
  const SolveRun whole = solve_cli(dir, sets, 1, "", "whole");
  ASSERT_EQ(whole.rc, 0) << whole.log;
  std::string args = "solve " + quote((dir / "scene.yaml").string());
  for (const auto& s : sets) args += " --set " + quote(s);
  args += " --set " + quote("pile_cache=" + pile_cache_dir().string()) + " --threads 1 --out " +
          quote((dir / "parts").string()) + " --checkpoint-every 12000steps";
  // Two stops (after the checkpoints at steps 12000 and 24000), so the series is carried over twice.
  ASSERT_EQ(rubble_cli(args + " --halt-after-checkpoints 1", dir / "p1.log").rc, 75);
  ASSERT_EQ(rubble_cli(args + " --resume --halt-after-checkpoints 2", dir / "p2.log").rc, 75);
  const auto resumed = rubble_cli(args + " --resume", dir / "p3.log");
  ASSERT_EQ(resumed.rc, 0) << resumed.log;
  // One series, frame for frame the uninterrupted run's (steps in order, no frame twice, same bytes).
  const fs::path a = whole.out / "snapshots.h5", b = dir / "parts" / "snapshots.h5";
  const std::size_t n = snapshots_count_h5(a);
  ASSERT_GE(n, 8u); // ~48500 steps at one frame per 5000
  ASSERT_EQ(snapshots_count_h5(b), n);
  for (std::size_t i = 1; i <= n; ++i) {
    const auto fa = rubble::snapshot_read_h5(a, i), fb = rubble::snapshot_read_h5(b, i);
    EXPECT_EQ(fa.step, fb.step) << "frame " << i;
    EXPECT_TRUE(same_bytes(fa.pos, fb.pos) && same_bytes(fa.vel, fb.vel)) << "frame " << i;
  }
  for (const auto& e : fs::directory_iterator(dir / "parts"))
    EXPECT_EQ(e.path().filename().string().rfind("snapshots.to-step", 0), std::string::npos) << e.path();
}

TEST(Hostile, BoundOrbitIsBadInput) {
  const auto dir = sandbox_make("bound");
  expect_bad_input(solve_cli(dir, tiny({"v_imp_mps=0.3"})), "key 'v_imp_mps'");
}

TEST(Hostile, PileCacheWithoutAHomeIsPrivate) {
  // No RUBBLE_PILE_CACHE, XDG_CACHE_HOME or HOME: the piles go to TMPDIR/rubble-piles-<uid>, made 0700. One
  // left open to others (another user could plant a pile there) is refused, naming it and what to set.
  const auto dir = sandbox_make("nohome");
  file_write(dir / "scene.yaml", "N_t: 50\nN_p: 5\nt_end_tdyn: 0.01\nexpect_contact: false\n");
  const std::string env = "env -u RUBBLE_PILE_CACHE -u XDG_CACHE_HOME -u HOME TMPDIR=" + quote(dir.string());
  const fs::path cache = dir / ("rubble-piles-" + std::to_string(geteuid()));
  const std::string args = "build-pile " + quote((dir / "scene.yaml").string()) + " --threads 1";
  const auto ok = rubble_cli(args, dir / "ok.log", env);
  ASSERT_EQ(ok.rc, 0) << ok.log;
  EXPECT_EQ(fs::status(cache).permissions() & fs::perms::all, fs::perms::owner_all);
  EXPECT_FALSE(fs::is_empty(cache));
  fs::permissions(cache, fs::perms::all); // 0777: anyone could write
  const auto open = rubble_cli(args, dir / "open.log", env);
  EXPECT_EQ(open.rc, 1) << open.log;
  EXPECT_NE(open.log.find(cache.string() + ": the fallback pile cache is not a private folder"),
            std::string::npos)
      << open.log;
  EXPECT_NE(open.log.find("set RUBBLE_PILE_CACHE"), std::string::npos) << open.log;
  // TMPDIR naming no folder: the variable and the path named, and what to set (it was "filesystem error:
  // temp_directory_path: No such file or directory").
  const std::string missing = (dir / "nonexistent").string();
  const auto gone = rubble_cli(args, dir / "gone.log",
                               "env -u RUBBLE_PILE_CACHE -u XDG_CACHE_HOME -u HOME TMPDIR=" + quote(missing));
  EXPECT_EQ(gone.rc, 1) << gone.log;
  EXPECT_NE(gone.log.find("TMPDIR=" + missing + ": "), std::string::npos) << gone.log;
  EXPECT_NE(gone.log.find("set RUBBLE_PILE_CACHE"), std::string::npos) << gone.log;
  EXPECT_EQ(gone.log.find("filesystem error"), std::string::npos) << gone.log;
}

} // namespace
} // namespace hard
