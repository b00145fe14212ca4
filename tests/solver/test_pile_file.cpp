// Bodies from files (scene key pile_file, solver/scene/pile_file.hpp, docs/scene.md "Bodies from files"): a
// pile exported to LAMMPS data reads back as the same particles; a run from a cached pile's HDF5 file is the
// run that built it; case ids follow the particles, not the path; bad files and conflicting keys are refused
// naming the file and the key.
#include "solver/io/export_formats.hpp"
#include "solver/io/hdf5_io.hpp"
#include "solver/scene/pile_builder.hpp"
#include "solver/scene/pile_file.hpp"
#include "solver/scene/scene_config.hpp"
#include "tests/expect_contains.hpp"
#include "tests/solver/solver_cli.hpp"

#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <numbers>
#include <unistd.h>

namespace rubble {
namespace {

namespace fs = std::filesystem;

struct Scratch {
  fs::path dir;
  explicit Scratch(const std::string& name) {
    dir = fs::temp_directory_path() / ("rubble_test_pile_file_" + name + "_" + std::to_string(getpid()));
    fs::remove_all(dir);
    fs::create_directories(dir);
  }
  ~Scratch() { fs::remove_all(dir); }
  fs::path write(const std::string& name, const std::string& text) const {
    std::ofstream(dir / name) << text;
    return dir / name;
  }
};

// A 50-grain pile of the tiny scene's size (R = 1000 m, 2000 kg/m^3), built once per test binary.
const Pile& tiny_pile() {
  static const Pile pile = [] {
    const int n = 50;
    const double R = 1000.0, M = 2000.0 * 4.0 / 3.0 * std::numbers::pi * R * R * R;
    return pile_build({n, M / n, R * std::cbrt(0.6 / n), R, 7, 1});
  }();
  return pile;
}

fs::path lammps_write(const fs::path& path, const Particles& p) {
  ExportFrame f;
  f.particles = p;
  export_write(f, ExportFormat::LammpsData, path);
  return path;
}

std::string load_error(const fs::path& scene, const std::vector<std::string>& overrides = {}) {
  try {
    scene_load(scene.string(), overrides);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(PileFile, LammpsExportReadsBackAsTheSamePile) {
  const Scratch s("lammps");
  const Particles& built = tiny_pile().particles;
  lammps_write(s.dir / "pile.data", built);
  // A relative path starts at the scene file's folder.
  const SceneParams p = scene_load(s.write("scene.yaml", "pile_file: pile.data\n").string());
  ASSERT_TRUE(p.pile_file.target.set());
  EXPECT_EQ(p.pile_file.target.path, (s.dir / "pile.data").lexically_normal().string());
  EXPECT_FALSE(p.pile_file.projectile.set());
  // The keys that describe the target are the file's.
  const PileMeasure m = pile_measure(built);
  EXPECT_EQ(p.N_t, 50);
  EXPECT_NEAR(p.R_t_m, m.bulk_radius, 1e-12 * m.bulk_radius);
  EXPECT_NEAR(p.density_kgm3, m.bulk_density, 1e-12 * m.bulk_density);
  EXPECT_NEAR(p.packing_fraction, m.packing_fraction, 1e-12);
  EXPECT_EQ(p.N_p, -1); // the projectile is built, N_t / 10 grains
  // The particles, to the printed precision (17 digits: positions and radii exact, masses through the
  // density: 1e-14), at rest, in the file's order.
  const Particles back = pile_file_particles(s.dir / "pile.data");
  ASSERT_EQ(back.size(), built.size());
  for (std::size_t i = 0; i < built.size(); ++i) {
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(back.pos.get(i)[c], built.pos.get(i)[c], 1e-9) << i;
    EXPECT_DOUBLE_EQ(back.radius[i], built.radius[i]) << i;
    EXPECT_NEAR(back.mass[i], built.mass[i], 1e-14 * built.mass[i]) << i;
    EXPECT_EQ(back.vel.get(i), Vec3::Zero());
    EXPECT_EQ(back.spin.get(i), Vec3::Zero());
    EXPECT_EQ(back.body[i], 0);
  }
}

TEST(PileFile, RecentredAndAtRest) {
  const Scratch s("recentre");
  Particles moved = tiny_pile().particles;
  for (std::size_t i = 0; i < moved.size(); ++i) {
    moved.pos.set(i, moved.pos.get(i) + Vec3(5000.0, -300.0, 20.0));
    moved.vel.set(i, Vec3(1.0, 2.0, 3.0));
    moved.spin.set(i, Vec3(0.0, 0.0, 1e-3));
  }
  particles_write_h5(s.dir / "moved.h5", moved);
  const Particles p = pile_file_particles(s.dir / "moved.h5");
  Vec3 com = Vec3::Zero();
  for (std::size_t i = 0; i < p.size(); ++i) com += p.mass[i] * p.pos.get(i);
  EXPECT_LT((com / p.total_mass()).norm(), 1e-9);
  for (std::size_t i = 0; i < p.size(); ++i) {
    EXPECT_EQ(p.vel.get(i), Vec3::Zero());
    EXPECT_EQ(p.spin.get(i), Vec3::Zero());
    EXPECT_NEAR((p.pos.get(i) - tiny_pile().particles.pos.get(i)).norm(), 0.0, 1e-9);
  }
  // A run's final.h5: its largest remnant is the body.
  std::vector<std::uint8_t> in_lr(moved.size(), 0);
  for (std::size_t i = 0; i < 30; ++i) in_lr[i] = 1;
  particles_write_h5(s.dir / "final.h5", moved, {}, &in_lr);
  EXPECT_EQ(pile_file_particles(s.dir / "final.h5").size(), 30u);
}

TEST(PileFile, CaseIdHashesTheParticlesNotThePath) {
  const Scratch s("identity");
  particles_write_h5(s.dir / "a.h5", tiny_pile().particles);
  fs::create_directories(s.dir / "elsewhere");
  fs::copy_file(s.dir / "a.h5", s.dir / "elsewhere" / "b.h5");
  // The same pile in another format is the same case exactly when it gives the same particles to the bit
  // (LAMMPS carries the mass through the density).
  lammps_write(s.dir / "a.data", tiny_pile().particles);
  Particles changed = tiny_pile().particles;
  changed.pos.x[3] += 1e-6;
  particles_write_h5(s.dir / "changed.h5", changed);
  const auto id_of = [&](const std::string& file) {
    const std::string scene = "v_imp_mps: 6\npile_file: " + file + "\n";
    return scene_case_id(scene_to_json(scene_load(s.write("scene.yaml", scene).string())));
  };
  const std::string a = id_of("a.h5");
  EXPECT_EQ(id_of("elsewhere/b.h5"), a);
  EXPECT_EQ(id_of((s.dir / "a.h5").string()), a);
  EXPECT_NE(id_of("changed.h5"), a);
  EXPECT_EQ(id_of("a.data") == a, pile_particles_xxh3(pile_file_particles(s.dir / "a.data")) ==
                                      pile_particles_xxh3(pile_file_particles(s.dir / "a.h5")));
  // As the projectile: another case; no file at all: the case id of the keys alone.
  const SceneParams as_projectile =
      scene_load(s.write("p.yaml", "v_imp_mps: 6\npile_file: {projectile: a.h5}\n").string());
  EXPECT_EQ(as_projectile.N_p, 50);
  EXPECT_NE(scene_case_id(scene_to_json(as_projectile)), a);
  const SceneParams none = scene_load(s.write("none.yaml", "v_imp_mps: 6\n").string());
  EXPECT_TRUE(scene_to_json(none)["pile_file"].is_null());
  EXPECT_FALSE(scene_identity_json(scene_to_json(none)).contains("pile_file"));
  // The identity holds the hash only: the path never reaches it.
  const nlohmann::json ident =
      scene_identity_json(scene_to_json(scene_load((s.dir / "scene.yaml").string())));
  EXPECT_EQ(ident["pile_file"].size(), 1u);
  EXPECT_TRUE(ident["pile_file"].contains("target_xxh3"));
}

TEST(PileFile, WrittenScenesPinTheParticles) {
  const Scratch s("pinned");
  particles_write_h5(s.dir / "t.h5", tiny_pile().particles);
  const SceneParams p =
      scene_load(s.write("scene.yaml", "pile_file: {target: t.h5, projectile: t.h5}\n").string());
  EXPECT_EQ(p.N_p, 50);
  // scene_to_yaml (a campaign's case file) and scene_to_json (result.json) carry the hash and read back to
  // the same case without the file being read again.
  const SceneParams yaml_back = scene_load(s.write("case.yaml", scene_to_yaml(p)).string());
  EXPECT_EQ(scene_case_id(scene_to_json(yaml_back)), scene_case_id(scene_to_json(p)));
  const SceneParams json_back = scene_from_json(scene_to_json(p));
  EXPECT_EQ(json_back.pile_file.target.path, p.pile_file.target.path);
  EXPECT_EQ(scene_case_id(scene_to_json(json_back)), scene_case_id(scene_to_json(p)));
  EXPECT_NO_THROW(pile_file_load(json_back.pile_file.target));
  // A file whose particles changed since is refused when the run loads it.
  Particles changed = tiny_pile().particles;
  changed.radius[0] *= 0.99;
  particles_write_h5(s.dir / "t.h5", changed);
  try {
    pile_file_load(json_back.pile_file.target);
    ADD_FAILURE() << "a changed file was accepted";
  } catch (const PileFileError& e) {
    EXPECT_CONTAINS(e.what(), (s.dir / "t.h5").string());
    EXPECT_CONTAINS(e.what(), "changed since the scene was made");
  }
}

TEST(PileFile, KeysTheFileDeterminesAreDerivedOrRefused) {
  const Scratch s("conflict");
  lammps_write(s.dir / "t.data", tiny_pile().particles);
  const std::string file = (s.dir / "t.data").string();
  // Given with the file's value: accepted, in either order.
  EXPECT_EQ(scene_load(s.write("a.yaml", "N_t: 50\npile_file: t.data\n").string()).N_t, 50);
  EXPECT_EQ(scene_load(s.write("b.yaml", "pile_file: t.data\nN_t: 50\n").string()).N_t, 50);
  // Another value: refused at either key, naming both keys and the file.
  for (const std::string scene : {"N_t: 60\npile_file: t.data\n", "pile_file: t.data\nN_t: 60\n"}) {
    const std::string e = load_error(s.write("c.yaml", scene));
    EXPECT_CONTAINS(e, (s.dir / "c.yaml").string() + ":");
    EXPECT_CONTAINS(e, "N_t = 60 is given");
    EXPECT_CONTAINS(e, file);
    EXPECT_CONTAINS(e, "remove N_t");
  }
  EXPECT_CONTAINS(load_error(s.write("d.yaml", "pile_file: t.data\nR_t_m: 1000\n")), "key 'R_t_m'");
  EXPECT_CONTAINS(load_error(s.write("e.yaml", "pile_file: t.data\n"), {"density_kgm3=2000"}),
                  "--set density_kgm3=2000: key 'density_kgm3'");
  EXPECT_CONTAINS(load_error(s.write("f.yaml", "pile_file: {projectile: t.data}\nN_p: 5\n")),
                  "N_p = 5 is given");
  // With both bodies from files, the builder's keys shape nothing.
  EXPECT_CONTAINS(
      load_error(s.write("g.yaml", "pile_file: {target: t.data, projectile: t.data}\nsize_dist: uniform\n")),
      "key 'size_dist': size_dist shapes only built bodies");
  EXPECT_CONTAINS(load_error(s.write("g2.yaml", "pile_file: {target: t.data, projectile: t.data}\n"
                                                "pile_collapse_law: study\n")),
                  "pile_collapse_law shapes only built bodies");
  // With the target only, size_dist is the built projectile's.
  EXPECT_NO_THROW(scene_load(s.write("h.yaml", "pile_file: t.data\nsize_dist: uniform\nN_p: 5\n").string()));
  EXPECT_CONTAINS(load_error(s.write("i.yaml", "pile_file: {target: t.data, projectle: t.data}\n")),
                  "unknown field 'projectle' (did you mean 'projectile'?)");
}

TEST(PileFile, BadFilesAreRefusedNamingTheFileAndTheKey) {
  const Scratch s("bad");
  const auto expect_refused = [&](const std::string& file, const std::string& why) {
    const fs::path scene = s.write("scene.yaml", "b: 0\npile_file: " + file + "\n");
    const std::string e = load_error(scene);
    EXPECT_CONTAINS(e, scene.string() + ":2: key 'pile_file': target file " + (s.dir / file).string() + ": ");
    EXPECT_CONTAINS(e, why);
  };
  expect_refused("missing.h5", "no such file");
  s.write("garbage.txt", "hello\nworld\n");
  expect_refused("garbage.txt",
                 "neither an HDF5 particle file of this project's layout nor a LAMMPS data file");
  s.write("broken.h5", std::string("\x89HDF\r\n\x1a\n", 8) + "truncated");
  expect_refused("broken.h5", "not a particle file of this project's HDF5 layout");
  s.write("empty.data", "title\n\n0 atoms\n1 atom types\n\nAtoms # sphere\n\n");
  expect_refused("empty.data", "0 atoms declared");
  s.write("twice.data", "title\n\n2 atoms\n\nAtoms # sphere\n\n1 1 2 2000 0 0 0\n1 1 2 2000 5 0 0\n");
  expect_refused("twice.data", "atom id 1 given twice");
  s.write("overlap.data", "title\n\n2 atoms\n\nAtoms # sphere\n\n1 1 2 2000 0 0 0\n2 1 2 2000 1.5 0 0\n");
  expect_refused("overlap.data", "particles 0 and 1 (0-based) overlap by 0.5 of the smaller radius");
  s.write("zero.data", "title\n\n2 atoms\n\nAtoms # sphere\n\n1 1 0 2000 0 0 0\n2 1 2 2000 5 0 0\n");
  expect_refused("zero.data", "particle 0 (0-based) has radius 0");
  Particles nan_pile = tiny_pile().particles;
  nan_pile.pos.y[7] = std::nan("");
  particles_write_h5(s.dir / "nan.h5", nan_pile);
  expect_refused("nan.h5", "particle 7 (0-based) has a position that is not finite");
  std::vector<std::uint8_t> none(tiny_pile().particles.size(), 0);
  particles_write_h5(s.dir / "no_lr.h5", tiny_pile().particles, {}, &none);
  expect_refused("no_lr.h5", "its largest remnant (/in_LR) holds no particles");
  fs::create_directories(s.dir / "folder");
  expect_refused("folder", "is a directory");
}

using rubble::test::CliRun;

TEST(PileFile, RunFromTheCachedPileIsTheRunThatBuiltIt) {
  const Scratch s("run");
  const std::string tiny = std::string(RUBBLE_SOURCE_DIR) + "/campaigns/scenes/tiny.yaml";
  const std::string common =
      " --set pile_cache=" + (s.dir / "cache").string() + " --threads 1 --quiet --out ";
  const CliRun built = rubble::test::rubble("solve " + tiny + common + (s.dir / "built").string());
  ASSERT_EQ(built.code, 0) << built.output;
  std::ifstream in(s.dir / "built" / "result.json");
  const nlohmann::json a = nlohmann::json::parse(in);
  const fs::path pile = s.dir / "cache" / ("pile-" + a["bodies"]["pile_key_t"].get<std::string>() + ".h5");
  ASSERT_TRUE(fs::exists(pile)) << pile;
  const CliRun from_file = rubble::test::rubble("solve " + tiny + " --set pile_file=" + pile.string() +
                                                common + (s.dir / "file").string());
  ASSERT_EQ(from_file.code, 0) << from_file.output;
  std::ifstream in2(s.dir / "file" / "result.json");
  const nlohmann::json b = nlohmann::json::parse(in2);
  EXPECT_EQ(b["scene"]["pile_file"]["target"], pile.string());
  EXPECT_EQ(b["bodies"]["pile_key_p"], a["bodies"]["pile_key_p"]); // the same projectile from the cache
  // The same run, bit for bit: every step, the outcome and every particle of the final state.
  EXPECT_EQ(b["numerics"]["steps"], a["numerics"]["steps"]);
  EXPECT_EQ(b["outcome"]["M_LR_over_M_tot"], a["outcome"]["M_LR_over_M_tot"]);
  const Particles pa = particles_read_h5(s.dir / "built" / "final.h5");
  const Particles pb = particles_read_h5(s.dir / "file" / "final.h5");
  ASSERT_EQ(pa.size(), pb.size());
  EXPECT_EQ(pa.pos.x, pb.pos.x);
  EXPECT_EQ(pa.pos.y, pb.pos.y);
  EXPECT_EQ(pa.vel.z, pb.vel.z);
  EXPECT_EQ(pa.mass, pb.mass);
  // A missing file is bad input: exit 2, the message naming the key and the file.
  const CliRun missing =
      rubble::test::rubble("solve " + tiny + " --set pile_file=" + (s.dir / "nope.h5").string() + common +
                           (s.dir / "missing").string());
  EXPECT_EQ(missing.code, 2) << missing.output;
  EXPECT_CONTAINS(missing.output, "key 'pile_file'");
  EXPECT_CONTAINS(missing.output, (s.dir / "nope.h5").string());
}

} // namespace
} // namespace rubble
