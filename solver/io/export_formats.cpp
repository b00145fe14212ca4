#include "solver/io/export_formats.hpp"

#include "solver/core/physics.hpp"
#include "solver/core/version.hpp"
#include "solver/io/atomic_file.hpp"
#include "solver/io/hdf5_io.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <fmt/format.h>
#include <fmt/ranges.h>
#include <fstream>
#include <numbers>
#include <sstream>
#include <stdexcept>

namespace rubble {
namespace fs = std::filesystem;

namespace {

const std::vector<std::pair<std::string, ExportFormat>>& format_table() {
  static const std::vector<std::pair<std::string, ExportFormat>> t{{"lammps-data", ExportFormat::LammpsData},
                                                                   {"lammps-dump", ExportFormat::LammpsDump},
                                                                   {"ss", ExportFormat::Ss},
                                                                   {"rebound", ExportFormat::Rebound}};
  return t;
}

// LAMMPS needs a box: the particles' bounding box, padded by two radii (a radius-sized margin keeps every
// sphere inside, the second leaves room for read_data's round-off).
std::array<double, 6> bounding_box(const Particles& p) {
  std::array<double, 6> b{1e300, -1e300, 1e300, -1e300, 1e300, -1e300};
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double pad = 2.0 * p.radius[i];
    const double x[3] = {p.pos.x[i], p.pos.y[i], p.pos.z[i]};
    for (int c = 0; c < 3; ++c) {
      b[2 * c] = std::min(b[2 * c], x[c] - pad);
      b[2 * c + 1] = std::max(b[2 * c + 1], x[c] + pad);
    }
  }
  return b;
}

std::string lammps_data_text(const ExportFrame& f) {
  const Particles& p = f.particles;
  const auto b = bounding_box(p);
  std::string s = fmt::format("rubble state at t = {:.17g} s (step {}): atom_style sphere, units si, type 1 "
                              "target, type 2 projectile\n\n{} atoms\n2 atom types\n\n",
                              f.time_s, f.step, p.size());
  s += fmt::format("{:.17g} {:.17g} xlo xhi\n{:.17g} {:.17g} ylo yhi\n{:.17g} {:.17g} zlo zhi\n\n", b[0],
                   b[1], b[2], b[3], b[4], b[5]);
  s += "Atoms # sphere\n\n";
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double r = p.radius[i];
    const double density = p.mass[i] / (4.0 / 3.0 * std::numbers::pi * r * r * r);
    s += fmt::format("{} {} {:.17g} {:.17g} {:.17g} {:.17g} {:.17g}\n", i + 1, p.body[i] + 1, 2.0 * r,
                     density, p.pos.x[i], p.pos.y[i], p.pos.z[i]);
  }
  s += "\nVelocities\n\n";
  for (std::size_t i = 0; i < p.size(); ++i)
    s += fmt::format("{} {:.17g} {:.17g} {:.17g} {:.17g} {:.17g} {:.17g}\n", i + 1, p.vel.x[i], p.vel.y[i],
                     p.vel.z[i], p.spin.x[i], p.spin.y[i], p.spin.z[i]);
  return s;
}

std::string lammps_dump_text(const ExportFrame& f) {
  const Particles& p = f.particles;
  const auto b = bounding_box(p);
  std::string s = fmt::format("ITEM: TIMESTEP\n{}\nITEM: NUMBER OF ATOMS\n{}\nITEM: BOX BOUNDS ff ff ff\n"
                              "{:.17g} {:.17g}\n{:.17g} {:.17g}\n{:.17g} {:.17g}\n",
                              f.step, p.size(), b[0], b[1], b[2], b[3], b[4], b[5]);
  const bool lr = f.in_lr.size() == p.size();
  s += std::string("ITEM: ATOMS id type mass radius x y z vx vy vz omegax omegay omegaz") +
       (lr ? " in_lr" : "") + "\n";
  for (std::size_t i = 0; i < p.size(); ++i) {
    s += fmt::format("{} {} {:.17g} {:.17g} {:.17g} {:.17g} {:.17g} {:.17g} {:.17g} {:.17g} {:.17g} {:.17g} "
                     "{:.17g}",
                     i + 1, p.body[i] + 1, p.mass[i], p.radius[i], p.pos.x[i], p.pos.y[i], p.pos.z[i],
                     p.vel.x[i], p.vel.y[i], p.vel.z[i], p.spin.x[i], p.spin.y[i], p.spin.z[i]);
    s += lr ? fmt::format(" {}\n", int(f.in_lr[i])) : "\n";
  }
  return s;
}

// XDR: big-endian IEEE doubles and 32-bit ints.
void put_be64(std::string& s, double v) {
  auto u = std::bit_cast<std::uint64_t>(v);
  for (int k = 7; k >= 0; --k) s.push_back(static_cast<char>((u >> (8 * k)) & 0xff));
}
void put_be32(std::string& s, std::int32_t v) {
  const auto u = static_cast<std::uint32_t>(v);
  for (int k = 3; k >= 0; --k) s.push_back(static_cast<char>((u >> (8 * k)) & 0xff));
}
double get_be64(const std::string& s, std::size_t at) {
  std::uint64_t u = 0;
  for (int k = 0; k < 8; ++k) u = (u << 8) | static_cast<unsigned char>(s[at + k]);
  return std::bit_cast<double>(u);
}
std::int32_t get_be32(const std::string& s, std::size_t at) {
  std::uint32_t u = 0;
  for (int k = 0; k < 4; ++k) u = (u << 8) | static_cast<unsigned char>(s[at + k]);
  return static_cast<std::int32_t>(u);
}

constexpr std::size_t kSsHead = 16, kSsRecord = 96; // double time, int n_data, int pad; 11 doubles, 2 ints

// Records: mass, radius, position, velocity, spin, color (the body: 0 target, 1 projectile), org_idx (the
// particle's index in this state).
std::string ss_bytes(const ExportFrame& f) {
  const Particles& p = f.particles;
  const SsUnits u = ss_units();
  const double v_unit = u.length_m / u.time_s;
  std::string s;
  s.reserve(kSsHead + kSsRecord * p.size());
  put_be64(s, f.time_s / u.time_s);
  put_be32(s, static_cast<std::int32_t>(p.size()));
  put_be32(s, 0);
  for (std::size_t i = 0; i < p.size(); ++i) {
    put_be64(s, p.mass[i] / u.mass_kg);
    put_be64(s, p.radius[i] / u.length_m);
    for (const Vec3Array* a : {&p.pos, &p.vel, &p.spin}) {
      const double scale = a == &p.pos ? u.length_m : a == &p.vel ? v_unit : 1.0 / u.time_s;
      put_be64(s, a->x[i] / scale);
      put_be64(s, a->y[i] / scale);
      put_be64(s, a->z[i] / scale);
    }
    put_be32(s, p.body[i]);
    put_be32(s, static_cast<std::int32_t>(i));
  }
  return s;
}

// REBOUND's binary file as REBOUND 4.4 writes it (docs/export.md): native byte order there, little-endian
// here (the order of every machine REBOUND runs on).
void put_le(std::string& s, std::uint64_t u, int bytes) {
  for (int k = 0; k < bytes; ++k) s.push_back(static_cast<char>((u >> (8 * k)) & 0xff));
}
void put_le_double(std::string& s, double v) {
  put_le(s, std::bit_cast<std::uint64_t>(v), 8);
}

// struct reb_binary_field: uint32 type, 4 bytes of padding (zero, as REBOUND memsets it), uint64 size.
void rebound_field(std::string& s, std::uint32_t type, std::uint64_t size) {
  put_le(s, type, 4);
  put_le(s, 0, 4);
  put_le(s, size, 8);
}

// Field types of REBOUND's reb_binary_field_descriptor_list (the same numbers from 3.18 to 4.4); the header's
// type is its first four characters, "REBO", read as a little-endian uint32.
constexpr std::uint32_t kRebT = 0, kRebG = 1, kRebN = 4, kRebParticles = 85, kRebSaVersion = 125,
                        kRebEnd = 9999;
constexpr std::size_t kRebHeader = 64, kRebParticle = 128;
constexpr const char* kRebVersion = "4.4.8"; // the release whose layout this follows

// Header, t, G, N, the Simulationarchive version (a 4.x reader refuses a file without it as too old), the
// particles as struct reb_particle (128 bytes on 64-bit and, padded, on 32-bit machines), the end field and
// one Simulationarchive blob with no neighbours: a one-snapshot archive. Everything else keeps REBOUND's
// defaults (integrator IAS15, no softening, dt 0.001).
std::string rebound_bytes(const ExportFrame& f) {
  const Particles& p = f.particles;
  std::string s;
  s.reserve(kRebHeader + 256 + kRebParticle * p.size());
  // "REBOUND Binary File. Version: 4.4.8", NUL, then where REBOUND puts its git hash, the writer; zeros.
  std::string header = std::string("REBOUND Binary File. Version: ") + kRebVersion;
  header.push_back('\0');
  header += std::string("rubble ") + release_version();
  header.resize(kRebHeader - 1, '\0');
  header.push_back('\0');
  s += header;
  rebound_field(s, kRebT, 8);
  put_le_double(s, f.time_s);
  rebound_field(s, kRebG, 8);
  put_le_double(s, physics::G);
  rebound_field(s, kRebN, 4); // unsigned int in 4.4
  put_le(s, p.size(), 4);
  rebound_field(s, kRebSaVersion, 4);
  put_le(s, 3, 4);
  if (p.size() > 0) { // REBOUND writes no particles field for N = 0
    rebound_field(s, kRebParticles, kRebParticle * p.size());
    for (std::size_t i = 0; i < p.size(); ++i) {
      for (const double v : {p.pos.x[i], p.pos.y[i], p.pos.z[i], p.vel.x[i], p.vel.y[i], p.vel.z[i]})
        put_le_double(s, v);
      for (int k = 0; k < 3; ++k) put_le_double(s, 0.0); // ax, ay, az: REBOUND computes them
      put_le_double(s, p.mass[i]);
      put_le_double(s, p.radius[i]);
      put_le_double(s, 0.0); // last_collision
      put_le(s, 0, 8);       // c (tree cell pointer; REBOUND resets it)
      put_le(s, 0, 4);       // hash: none
      put_le(s, 0, 4);       // padding
      put_le(s, 0, 8);       // ap (REBOUNDx pointer)
      put_le(s, 0, 8);       // sim (REBOUND sets it on reading)
    }
  }
  rebound_field(s, kRebEnd, 0);
  put_le(s, 0, 4); // blob: index 0, offset_prev 0, offset_next 0 (the last snapshot)
  put_le(s, 0, 4);
  put_le(s, 0, 4);
  return s;
}

std::string file_read(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path.string() + ": cannot read");
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

[[noreturn]] void bad(const fs::path& path, const std::string& why) {
  throw std::runtime_error(fmt::format("{}: {}", path.string(), why));
}

} // namespace

ExportFormat export_format_parse(const std::string& name) {
  for (const auto& [n, f] : format_table())
    if (n == name) return f;
  throw std::invalid_argument(
      fmt::format("unknown export format '{}' (known: {})", name, fmt::join(export_format_names(), ", ")));
}

const std::vector<std::string>& export_format_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> v;
    for (const auto& e : format_table()) v.push_back(e.first);
    return v;
  }();
  return names;
}

SsUnits ss_units() {
  constexpr double au_m = 1.495978707e11;     // IAU 2012
  constexpr double gm_sun = 1.32712440018e20; // m^3 s^-2 (IAU 2015 nominal)
  const double m_sun = gm_sun / physics::G;
  return {au_m, m_sun, std::sqrt(au_m * au_m * au_m / gm_sun)};
}

ExportFrame export_frame_read(const fs::path& case_dir, std::optional<std::size_t> frame) {
  const fs::path final_h5 = case_dir / "final.h5";
  if (!fs::exists(final_h5))
    throw std::runtime_error(final_h5.string() + ": no such file (export reads a finished run's folder)");
  ExportFrame f;
  H5Attributes attrs;
  f.particles = particles_read_h5(final_h5, &attrs, &f.in_lr);
  if (const auto it = attrs.find("time_s"); it != attrs.end())
    if (const auto* t = std::get_if<double>(&it->second)) f.time_s = *t;
  if (const auto it = attrs.find("step"); it != attrs.end())
    if (const auto* s = std::get_if<std::int64_t>(&it->second)) f.step = *s;
  if (!frame) return f;
  const fs::path snaps = case_dir / "snapshots.h5";
  if (!fs::exists(snaps))
    throw std::runtime_error(snaps.string() + ": no such file (--frame needs snapshots)");
  const std::size_t count = snapshots_count_h5(snaps);
  if (*frame < 1 || *frame > count) // an option value out of range: the CLI says so as bad input (exit 2)
    throw std::out_of_range(
        fmt::format("{}: --frame {}: the series has frames 1 to {}", snaps.string(), *frame, count));
  Snapshot s = snapshot_read_h5(snaps, *frame);
  if (s.pos.size() != f.particles.size())
    throw std::runtime_error(fmt::format("{}: frame {} has {} particles, final.h5 {}", snaps.string(), *frame,
                                         s.pos.size(), f.particles.size()));
  f.particles.pos = std::move(s.pos);
  f.particles.vel = std::move(s.vel);
  f.particles.spin = std::move(s.spin);
  f.in_lr.clear(); // the remnant is known only at the end
  f.time_s = s.time_s;
  f.step = s.step;
  return f;
}

void export_write(const ExportFrame& frame, ExportFormat format, const fs::path& out) {
  switch (format) {
  case ExportFormat::LammpsData:
    file_write_atomic(out, lammps_data_text(frame));
    return;
  case ExportFormat::LammpsDump:
    file_write_atomic(out, lammps_dump_text(frame));
    return;
  case ExportFormat::Ss:
    file_write_atomic(out, ss_bytes(frame));
    return;
  case ExportFormat::Rebound:
    file_write_atomic(out, rebound_bytes(frame));
    return;
  }
}

ExportFrame lammps_data_read(const fs::path& path) {
  std::istringstream in(file_read(path));
  std::string line;
  std::getline(in, line); // title
  std::size_t n = 0;
  ExportFrame f;
  Particles& p = f.particles;
  enum class Section { Header, Atoms, Velocities, Other } section = Section::Header;
  std::size_t seen_atoms = 0, seen_vel = 0;
  std::vector<std::uint8_t> seen_id; // an id given twice would leave another particle unset
  while (std::getline(in, line)) {
    if (const auto hash = line.find('#'); hash != std::string::npos && section != Section::Header)
      line = line.substr(0, hash);
    std::istringstream ls(line);
    std::string first;
    if (!(ls >> first)) continue;
    if (section == Section::Header && line.find(" atoms") != std::string::npos) {
      n = std::stoull(first);
      p.resize(n);
      seen_id.assign(n, 0);
      continue;
    }
    if (first == "Atoms") {
      if (line.find("sphere") == std::string::npos) bad(path, "Atoms section is not atom_style sphere");
      section = Section::Atoms;
      continue;
    }
    if (first == "Velocities") {
      section = Section::Velocities;
      continue;
    }
    if (std::isalpha(static_cast<unsigned char>(first[0]))) {
      section = Section::Other;
      continue;
    }
    if (section == Section::Atoms) {
      std::size_t id = std::stoull(first);
      int type = 0;
      double d = 0, rho = 0, x = 0, y = 0, z = 0;
      if (!(ls >> type >> d >> rho >> x >> y >> z) || id < 1 || id > n)
        bad(path, fmt::format("bad Atoms line '{}' (id type diameter density x y z, ids 1 to {})", line, n));
      const std::size_t i = id - 1;
      if (seen_id[i]++) bad(path, fmt::format("atom id {} given twice in Atoms", id));
      p.radius[i] = 0.5 * d;
      p.mass[i] = rho * 4.0 / 3.0 * std::numbers::pi * p.radius[i] * p.radius[i] * p.radius[i];
      p.body[i] = type - 1;
      p.pos.set(i, {x, y, z});
      ++seen_atoms;
    } else if (section == Section::Velocities) {
      std::size_t id = std::stoull(first);
      double v[6];
      if (!(ls >> v[0] >> v[1] >> v[2] >> v[3] >> v[4] >> v[5]) || id < 1 || id > n)
        bad(path, fmt::format("bad Velocities line '{}'", line));
      p.vel.set(id - 1, {v[0], v[1], v[2]});
      p.spin.set(id - 1, {v[3], v[4], v[5]});
      ++seen_vel;
    }
  }
  if (n == 0 || seen_atoms != n) bad(path, fmt::format("{} atoms declared, {} in Atoms", n, seen_atoms));
  if (seen_vel != 0 && seen_vel != n) bad(path, fmt::format("{} atoms, {} in Velocities", n, seen_vel));
  for (std::size_t i = 0; i < n; ++i) p.origin[i] = static_cast<std::int32_t>(i);
  return f;
}

ExportFrame lammps_dump_read(const fs::path& path) {
  std::istringstream in(file_read(path));
  std::string line;
  ExportFrame f;
  std::size_t n = 0;
  while (std::getline(in, line)) {
    if (line == "ITEM: TIMESTEP") {
      in >> f.step;
    } else if (line == "ITEM: NUMBER OF ATOMS") {
      in >> n;
      f.particles.resize(n);
    } else if (line.rfind("ITEM: ATOMS", 0) == 0) {
      std::istringstream cols(line.substr(11));
      std::vector<std::string> names;
      for (std::string c; cols >> c;) names.push_back(c);
      const bool lr = !names.empty() && names.back() == "in_lr";
      if (lr) f.in_lr.assign(n, 0);
      Particles& p = f.particles;
      for (std::size_t k = 0; k < n; ++k) {
        std::size_t id = 0;
        int type = 0, in_lr = 0;
        double m, r, x[3], v[3], w[3];
        if (!(in >> id >> type >> m >> r >> x[0] >> x[1] >> x[2] >> v[0] >> v[1] >> v[2] >> w[0] >> w[1] >>
              w[2]) ||
            (lr && !(in >> in_lr)) || id < 1 || id > n)
          bad(path, fmt::format("bad atom line {} of {}", k + 1, n));
        const std::size_t i = id - 1;
        p.body[i] = type - 1, p.mass[i] = m, p.radius[i] = r, p.origin[i] = static_cast<std::int32_t>(i);
        p.pos.set(i, {x[0], x[1], x[2]});
        p.vel.set(i, {v[0], v[1], v[2]});
        p.spin.set(i, {w[0], w[1], w[2]});
        if (lr) f.in_lr[i] = static_cast<std::uint8_t>(in_lr);
      }
      return f;
    }
  }
  bad(path, "no ITEM: ATOMS section");
}

ExportFrame ss_read(const fs::path& path) {
  const std::string s = file_read(path);
  if (s.size() < kSsHead) bad(path, "shorter than the 16-byte ss header");
  const std::int32_t n = get_be32(s, 8);
  if (n < 0 || s.size() != kSsHead + kSsRecord * static_cast<std::size_t>(n))
    bad(path, fmt::format("header says {} particles: {} bytes expected, the file has {}", n,
                          kSsHead + kSsRecord * static_cast<std::size_t>(std::max(n, 0)), s.size()));
  const SsUnits u = ss_units();
  const double v_unit = u.length_m / u.time_s;
  ExportFrame f;
  f.time_s = get_be64(s, 0) * u.time_s;
  Particles& p = f.particles;
  p.resize(static_cast<std::size_t>(n));
  for (std::size_t i = 0; i < p.size(); ++i) {
    std::size_t at = kSsHead + kSsRecord * i;
    const auto next = [&] {
      const double v = get_be64(s, at);
      at += 8;
      return v;
    };
    p.mass[i] = next() * u.mass_kg;
    p.radius[i] = next() * u.length_m;
    for (Vec3Array* a : {&p.pos, &p.vel, &p.spin}) {
      const double scale = a == &p.pos ? u.length_m : a == &p.vel ? v_unit : 1.0 / u.time_s;
      const double x = next(), y = next(), z = next();
      a->set(i, Vec3{x, y, z} * scale);
    }
    p.body[i] = get_be32(s, at);
    p.origin[i] = get_be32(s, at + 4);
  }
  return f;
}

} // namespace rubble
