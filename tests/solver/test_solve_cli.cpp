// `rubble solve` end to end on the tiny scene: files, fields, reproducibility, refusals with exit codes.
#include "solver/io/hdf5_io.hpp"
#include "solver/outcome/outcome.hpp"
#include "tests/expect_contains.hpp"
#include "tests/solver/solver_cli.hpp"

#include <algorithm>
#include <array>
#include <cstdio>
#include <filesystem>
#include <fmt/format.h>
#include <fstream>
#include <gtest/gtest.h>
#include <hdf5.h>
#include <nlohmann/json.hpp>
#include <string>

namespace fs = std::filesystem;

namespace {

using rubble::test::CliRun;
using rubble::test::rubble;

const std::string kTiny = std::string(RUBBLE_SOURCE_DIR) + "/campaigns/scenes/tiny.yaml";

fs::path scratch(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("rubble-solve-cli-" + name);
  fs::remove_all(dir);
  return dir;
}

std::string cache_opt() {
  return " --set pile_cache=" + (fs::temp_directory_path() / "rubble-solve-cli-piles").string();
}

nlohmann::json result_of(const fs::path& dir) {
  std::ifstream in(dir / "result.json");
  return nlohmann::json::parse(in);
}

TEST(SolveCli, WritesResultAndFinalState) {
  const fs::path out = scratch("a");
  const CliRun r = rubble("solve " + kTiny + cache_opt() + " --threads 1 --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.output;
  const auto j = result_of(out);
  for (const char* key : {"rubble_version", "physics_version", "scene", "seed", "effects", "bodies",
                          "numerics", "outcome", "diagnostics", "timing"})
    EXPECT_TRUE(j.contains(key)) << key;
  const double f = j["outcome"]["M_LR_over_M_tot"];
  EXPECT_GE(f, 0.0);
  EXPECT_LE(f, 1.0);
  EXPECT_EQ(j["effects"],
            nlohmann::json({"normal", "tangential", "normal_clamp:false", "slip_reset_b:0", "spring_rotation",
                            "gravity:direct", "gravity_every:50", "retire_debris"}));
  EXPECT_GT(j["timing"]["particle_steps_per_s"].get<double>(), 0.0);
  // The final state holds every particle, the exact total mass (bit-for-bit sum of the same doubles is not
  // guaranteed across orders, so 1e-12 relative), and an LR flag count matching n_LR.
  std::vector<std::uint8_t> in_lr;
  const rubble::Particles p = rubble::particles_read_h5(out / "final.h5", nullptr, &in_lr);
  EXPECT_EQ(p.size(), 55u);
  const double m_tot = j["outcome"]["M_tot_kg"];
  EXPECT_NEAR(p.total_mass(), m_tot, 1e-12 * m_tot);
  int n_lr = 0;
  for (auto flag : in_lr) n_lr += flag;
  EXPECT_EQ(n_lr, j["outcome"]["n_LR"].get<int>());
  // No temporary files left behind.
  for (const auto& e : fs::directory_iterator(out))
    EXPECT_EQ(e.path().filename().string().rfind('.', 0), std::string::npos);
}

TEST(SolveCli, RetiredDebrisIsRecorded) {
  // A shattering impact (40 m/s on the tiny pile) throws debris far past 2 R_t within the run's 0.3 t_dyn.
  const fs::path out = scratch("retire");
  const CliRun r = rubble(
      "solve " + kTiny + cache_opt() +
      " --set v_imp_mps=40 --set v_max_mps=40 --set retire_beyond_Rt=2 --threads 1 --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.output;
  const auto j = result_of(out);
  const auto& ret = j["numerics"]["retirement"];
  EXPECT_EQ(ret["beyond_Rt"], 2.0);
  const int retired = ret["retired"];
  EXPECT_GT(retired, 0);
  EXPECT_LT(retired, 55);
  int sum = 0;
  for (const auto& c : ret["event_count"]) sum += c.get<int>();
  EXPECT_EQ(sum, retired);
  EXPECT_EQ(ret["event_time_s"].size(), ret["event_count"].size());
  EXPECT_NE(std::find(j["effects"].begin(), j["effects"].end(), "retire_debris"), j["effects"].end());
  EXPECT_NE(j["diagnostics"]["energy_ledger_J"]["end"]["retirement"].get<double>(), 0.0);
  // The ledger, with the retirement term, still closes within the hard cases' bound (kEnergyTol = 5e-3 in
  // tests/hard/test_hard_cases.cpp; this run measured 4e-4).
  EXPECT_LT(j["diagnostics"]["energy_drift_rel"].get<double>(), 5e-3);
}

TEST(SolveCli, SpinRelaxationIsRecorded) {
  // P = 3 h is beyond the tiny pile's spin limit (docs/measurements.md 4c): it relaxes in two rounds, does
  // not settle, and the run says so.
  const fs::path out = scratch("spin-relax");
  const CliRun r =
      rubble("solve " + kTiny + cache_opt() +
             " --set P_spin_h=3 --set spin_relax_tdyn=0.2 --set spin_relax_round_tdyn=0.1 --threads 1 "
             "--out " +
             out.string());
  ASSERT_EQ(r.code, 0) << r.output;
  const auto j = result_of(out);
  const auto& relax = j["numerics"]["spin_relax"];
  ASSERT_TRUE(relax.is_object()) << relax;
  EXPECT_EQ(relax["rounds"].size(), 2u);
  EXPECT_GT(relax["steps"].get<int>(), 0);
  EXPECT_NEAR(relax["start"]["period_h"].get<double>(), 3.0, 1e-9);
  EXPECT_NE(std::find(j["effects"].begin(), j["effects"].end(), "spin_relax"), j["effects"].end());
  EXPECT_GT(j["timing"]["phases_s"]["spin_relax"].get<double>(), 0.0);
  if (!relax["settled"].get<bool>()) {
    EXPECT_CONTAINS(j["diagnostics"]["warnings"].dump(), "did not settle");
  }
  // A rigid spin-up records no relaxation.
  const fs::path rigid = scratch("spin-rigid");
  ASSERT_EQ(
      rubble("solve " + kTiny + cache_opt() + " --set P_spin_h=3 --threads 1 --quiet --out " + rigid.string())
          .code,
      0);
  EXPECT_EQ(result_of(rigid)["numerics"]["spin_relax"], nlohmann::json({{"t_tdyn", 0.0}}));
}

TEST(SolveCli, SameInputSameOutcome) {
  const fs::path a = scratch("b1"), b = scratch("b2");
  ASSERT_EQ(rubble("solve " + kTiny + cache_opt() + " --threads 1 --quiet --out " + a.string()).code, 0);
  ASSERT_EQ(rubble("solve " + kTiny + cache_opt() + " --threads 1 --quiet --out " + b.string()).code, 0);
  EXPECT_EQ(result_of(a)["outcome"], result_of(b)["outcome"]); // bit-identical (JSON prints 17 digits)
  EXPECT_EQ(result_of(a)["diagnostics"]["energy_ledger_J"], result_of(b)["diagnostics"]["energy_ledger_J"]);
}

TEST(SolveCli, OutcomeHistoryIsRecordedAndChangesNothing) {
  // tiny.yaml runs 0.3 t_dyn and first contact comes at ~0.1 t_dyn: records every 0.05 t_dyn from contact
  // give 3-4 points, then the final outcome as the last one.
  const fs::path plain = scratch("hist0"), hist = scratch("hist1");
  ASSERT_EQ(rubble("solve " + kTiny + cache_opt() + " --threads 1 --quiet --out " + plain.string()).code, 0);
  const CliRun r = rubble("solve " + kTiny + cache_opt() +
                          " --set outcome_every_tdyn=0.05 --threads 1 --quiet --out " + hist.string());
  ASSERT_EQ(r.code, 0) << r.output;
  const auto a = result_of(plain), b = result_of(hist);
  EXPECT_FALSE(a["outcome"].contains("history"));
  const auto& h = b["outcome"]["history"];
  ASSERT_TRUE(h.is_object()) << b["outcome"];
  const std::size_t n = h["t_s"].size();
  EXPECT_GE(n, 3u);
  EXPECT_EQ(h["t_tdyn"].size(), n);
  EXPECT_EQ(h["M_LR_over_M_tot"].size(), n);
  const double t_contact = b["numerics"]["t_contact_s"];
  double previous = t_contact;
  for (std::size_t k = 0; k < n; ++k) {
    EXPECT_GT(h["t_s"][k].get<double>(), previous) << k; // after contact, increasing
    previous = h["t_s"][k].get<double>();
    EXPECT_GE(h["M_LR_over_M_tot"][k].get<double>(), 0.0);
    EXPECT_LE(h["M_LR_over_M_tot"][k].get<double>(), 1.0);
  }
  EXPECT_EQ(h["t_s"][n - 1], b["numerics"]["t_sim_s"]);
  EXPECT_EQ(h["M_LR_over_M_tot"][n - 1], b["outcome"]["M_LR_over_M_tot"]);
  // Recording reads the state only: the outcome is bit-identical to the run without it.
  nlohmann::json outcome = b["outcome"];
  outcome.erase("history");
  EXPECT_EQ(outcome, a["outcome"]);
  EXPECT_EQ(b["diagnostics"]["energy_ledger_J"], a["diagnostics"]["energy_ledger_J"]);
}

TEST(SolveCli, BadKeyNamesFileLineAndKey) {
  const fs::path dir = scratch("c");
  fs::create_directories(dir);
  std::ofstream(dir / "bad.yaml") << "N_t: 50\nv_imp: 9\n";
  const CliRun r = rubble("solve " + (dir / "bad.yaml").string() + " --out " + (dir / "out").string());
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find("bad.yaml:2"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("'v_imp'"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir / "out" / "result.json"));
}

TEST(SolveCli, TimeStepAboveTauOverFiveRefused) {
  const fs::path out = scratch("d");
  const CliRun r = rubble("solve " + kTiny + cache_opt() + " --set dt_s=1.0 --out " + out.string());
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("tau/5"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(out / "result.json"));
}

TEST(SolveCli, UnwritableOutputIsAClearError) {
  const fs::path dir = scratch("e");
  fs::create_directories(dir);
  std::ofstream(dir / "file") << "x";
  const CliRun r =
      rubble("solve " + kTiny + cache_opt() + " --set t_end_tdyn=0.01 --set expect_contact=false --out " +
             (dir / "file" / "out").string());
  EXPECT_EQ(r.code, 1) << r.output;
  EXPECT_NE(r.output.find("error:"), std::string::npos) << r.output;
}

} // namespace

namespace {

TEST(SolveCli, SnapshotsEveryKSteps) {
  const fs::path out = scratch("f");
  const CliRun r = rubble("solve " + kTiny + cache_opt() +
                          " --set t_end_tdyn=0.01 --set expect_contact=false --set snapshot_every=100 "
                          "--threads 1 --quiet --out " +
                          out.string());
  ASSERT_EQ(r.code, 0) << r.output;
  const auto steps = result_of(out)["numerics"]["steps"].get<std::int64_t>();
  // One frame at t = 0, then one per 100 steps (blocks of gravity_every = 10 steps divide 100 evenly).
  EXPECT_EQ(rubble::snapshots_count_h5(out / "snapshots.h5"), static_cast<std::size_t>(1 + steps / 100));
  const rubble::Snapshot last = rubble::snapshot_read_h5(out / "snapshots.h5", 1 + steps / 100);
  EXPECT_EQ(last.step, steps / 100 * 100);
}

// Each frame carries every particle's fragment at its time, found as final.h5's are: a frame at the run's
// last step has final.h5's ids exactly; a frame mid-run has those the outcome computes from that frame's
// state (the constants from final.h5). Ids are integers: equality, no tolerance.
TEST(SolveCli, SnapshotFramesCarryFragmentIds) {
  const fs::path first = scratch("frag-a");
  ASSERT_EQ(rubble("solve " + kTiny + cache_opt() + " --threads 1 --quiet --out " + first.string()).code, 0);
  const auto steps = result_of(first)["numerics"]["steps"].get<std::int64_t>();
  // The same run (bit-identical: same inputs, one thread) with a frame at step 0 and one at its last step.
  const fs::path out = scratch("frag-b");
  ASSERT_EQ(rubble("solve " + kTiny + cache_opt() + " --set snapshot_every=" + std::to_string(steps) +
                   " --threads 1 --quiet --out " + out.string())
                .code,
            0);
  std::vector<std::int32_t> fragment;
  const rubble::Particles final_p = rubble::particles_read_h5(out / "final.h5", nullptr, nullptr, &fragment);
  const std::size_t n = rubble::snapshots_count_h5(out / "snapshots.h5");
  ASSERT_EQ(n, 2u);
  const rubble::Snapshot end = rubble::snapshot_read_h5(out / "snapshots.h5", n);
  ASSERT_EQ(end.step, steps);
  EXPECT_EQ(end.fragment, fragment);
  EXPECT_GT(*std::max_element(fragment.begin(), fragment.end()), 0); // more than one body: a real test

  // Mid-run: the first run's frame half way, against the outcome of that frame's state.
  const std::size_t count = rubble::snapshots_count_h5(first / "snapshots.h5");
  const rubble::Snapshot mid = rubble::snapshot_read_h5(first / "snapshots.h5", count / 2);
  rubble::Particles p = rubble::particles_read_h5(first / "final.h5");
  p.pos = mid.pos;
  p.vel = mid.vel;
  p.spin = mid.spin;
  rubble::TargetOrigins origins; // provenance only: fragments do not depend on it
  const int max_origin = *std::max_element(p.origin.begin(), p.origin.end());
  origins.longitude_deg.assign(static_cast<std::size_t>(max_origin) + 1, 0.0);
  origins.latitude_deg.assign(static_cast<std::size_t>(max_origin) + 1, 0.0);
  ASSERT_EQ(mid.fragment.size(), p.size());
  EXPECT_EQ(mid.fragment, rubble::outcome_compute(p, origins).fragment);
  EXPECT_GE(result_of(first)["timing"]["snapshot_fragments_s"].get<double>(), 0.0);
}

// The datasets the XDMF sidecar's attribute `name` points to ("FILE:/DATASET" of each grid), in order.
std::vector<std::string> xdmf_datasets(const fs::path& xdmf, const std::string& name) {
  std::ifstream in(xdmf);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::vector<std::string> out;
  const std::string open = "<Attribute Name=\"" + name + "\"";
  for (std::size_t at = text.find(open); at != std::string::npos; at = text.find(open, at + 1)) {
    const std::size_t item = text.find("Format=\"HDF\">", at);
    const std::size_t begin = text.find('>', item) + 1, end = text.find("</DataItem>", begin);
    out.push_back(text.substr(begin, end - begin));
  }
  return out;
}

// A dataset reference "FILE:/PATH" names an int32 dataset of n rows in FILE beside the sidecar.
void expect_dataset(const fs::path& dir, const std::string& ref, hsize_t n) {
  const std::size_t colon = ref.find(":/");
  ASSERT_NE(colon, std::string::npos) << ref;
  const hid_t f = H5Fopen((dir / ref.substr(0, colon)).c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(f, 0) << ref;
  const std::string path = ref.substr(colon + 1);
  const hid_t d = H5Dopen2(f, path.c_str(), H5P_DEFAULT);
  EXPECT_GE(d, 0) << ref;
  if (d >= 0) {
    const hid_t space = H5Dget_space(d), type = H5Dget_type(d);
    hsize_t dims[2] = {0, 0};
    EXPECT_EQ(H5Sget_simple_extent_dims(space, dims, nullptr), 1) << ref;
    EXPECT_EQ(dims[0], n) << ref;
    EXPECT_EQ(H5Tget_class(type), H5T_INTEGER) << ref;
    EXPECT_EQ(H5Tget_size(type), 4u) << ref; // the sidecar says Int, Precision 4
    H5Tclose(type);
    H5Sclose(space);
    H5Dclose(d);
  }
  H5Fclose(f);
}

TEST(SolveCli, XdmfSidecarsListTheFragmentId) {
  const fs::path out = scratch("xdmf");
  ASSERT_EQ(rubble("solve " + kTiny + cache_opt() + " --threads 1 --quiet --out " + out.string()).code, 0);
  const std::vector<std::string> final_refs = xdmf_datasets(out / "final.xdmf", "fragment");
  ASSERT_EQ(final_refs.size(), 1u);
  EXPECT_EQ(final_refs[0], "final.h5:/fragment");
  expect_dataset(out, final_refs[0], 55);
  // One per frame, each the frame's own.
  const std::vector<std::string> frame_refs = xdmf_datasets(out / "snapshots.xdmf", "fragment");
  const std::size_t frames = rubble::snapshots_count_h5(out / "snapshots.h5");
  ASSERT_EQ(frame_refs.size(), frames);
  ASSERT_GE(frames, 2u);
  for (std::size_t k = 0; k < frames; ++k) {
    EXPECT_EQ(frame_refs[k], "snapshots.h5:/" + fmt::format("snapshot_{:06d}", k + 1) + "/fragment");
    expect_dataset(out, frame_refs[k], 55);
  }
}

} // namespace
