#include "solver/scene/pile_file.hpp"

#include "solver/io/export_formats.hpp"
#include "solver/io/hdf5_io.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fmt/format.h>
#include <fstream>
#include <unordered_map>
#include <xxhash.h>

namespace rubble {
namespace {

namespace fs = std::filesystem;

[[noreturn]] void refuse(const fs::path& path, const std::string& why) {
  throw PileFileError(fmt::format("{}: {}", path.string(), why));
}

bool is_hdf5(const fs::path& path) {
  static constexpr char kSignature[8] = {'\x89', 'H', 'D', 'F', '\r', '\n', '\x1a', '\n'};
  std::ifstream in(path, std::ios::binary);
  char head[8] = {};
  in.read(head, sizeof head);
  return in.gcount() == sizeof head && std::memcmp(head, kSignature, sizeof head) == 0;
}

// The particles of the file as stored (a final.h5: its largest remnant only).
Particles file_read(const fs::path& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) refuse(path, "no such file");
  if (fs::is_directory(path, ec)) refuse(path, "is a directory, not a pile file");
  if (!std::ifstream(path, std::ios::binary))
    refuse(path, fmt::format("cannot read: {}", std::strerror(errno)));
  if (is_hdf5(path)) {
    std::vector<std::uint8_t> in_lr;
    Particles all;
    try {
      all = particles_read_h5(path, nullptr, &in_lr);
    } catch (const std::exception& e) {
      refuse(path, fmt::format("not a particle file of this project's HDF5 layout ({})", e.what()));
    }
    if (in_lr.empty()) return all;
    Particles lr; // a run's final state: the largest remnant is the body
    lr.resize(static_cast<std::size_t>(std::count(in_lr.begin(), in_lr.end(), std::uint8_t{1})));
    std::size_t k = 0;
    for (std::size_t i = 0; i < all.size(); ++i) {
      if (in_lr[i] != 1) continue;
      lr.pos.set(k, all.pos.get(i));
      lr.mass[k] = all.mass[i];
      lr.radius[k] = all.radius[i];
      ++k;
    }
    if (lr.size() == 0) refuse(path, "its largest remnant (/in_LR) holds no particles");
    return lr;
  }
  try {
    return lammps_data_read(path).particles;
  } catch (const std::exception& e) {
    refuse(path, fmt::format("neither an HDF5 particle file of this project's layout nor a LAMMPS data file "
                             "(atom_style sphere: Atoms id type diameter density x y z): {}",
                             e.what()));
  }
}

// Finite positions, positive finite radii and masses, no two grains overlapping by more than
// kPileFileOverlapMax of the smaller one (a cell grid of twice the largest radius: O(N)).
void particles_check(const fs::path& path, const Particles& p) {
  if (p.size() == 0) refuse(path, "holds no particles");
  for (std::size_t i = 0; i < p.size(); ++i) {
    const Vec3 x = p.pos.get(i);
    if (!x.allFinite())
      refuse(path, fmt::format("particle {} (0-based) has a position that is not finite", i));
    if (!(std::isfinite(p.radius[i]) && p.radius[i] > 0))
      refuse(path,
             fmt::format("particle {} (0-based) has radius {}: must be finite and > 0", i, p.radius[i]));
    if (!(std::isfinite(p.mass[i]) && p.mass[i] > 0))
      refuse(path, fmt::format("particle {} (0-based) has mass {}: must be finite and > 0", i, p.mass[i]));
  }
  const double cell = 2.0 * *std::max_element(p.radius.begin(), p.radius.end());
  const auto cell_of = [&](double v) { return static_cast<std::int64_t>(std::floor(v / cell)); };
  const auto key = [](std::int64_t a, std::int64_t b, std::int64_t c) {
    return static_cast<std::uint64_t>(a * 73856093) ^ static_cast<std::uint64_t>(b * 19349663) ^
           static_cast<std::uint64_t>(c * 83492791);
  };
  std::unordered_map<std::uint64_t, std::vector<std::size_t>> grid;
  for (std::size_t i = 0; i < p.size(); ++i)
    grid[key(cell_of(p.pos.x[i]), cell_of(p.pos.y[i]), cell_of(p.pos.z[i]))].push_back(i);
  for (std::size_t i = 0; i < p.size(); ++i) {
    const std::int64_t cx = cell_of(p.pos.x[i]), cy = cell_of(p.pos.y[i]), cz = cell_of(p.pos.z[i]);
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz) {
          const auto it = grid.find(key(cx + dx, cy + dy, cz + dz));
          if (it == grid.end()) continue;
          for (const std::size_t j : it->second) {
            if (j <= i) continue; // each pair once (a hash collision only adds pairs to test)
            const double overlap = p.radius[i] + p.radius[j] - (p.pos.get(j) - p.pos.get(i)).norm();
            if (overlap > kPileFileOverlapMax * std::min(p.radius[i], p.radius[j]))
              refuse(path,
                     fmt::format("particles {} and {} (0-based) overlap by {:.3g} of the smaller radius "
                                 "(more than {} is not a pile: duplicated or misplaced grains)",
                                 i, j, overlap / std::min(p.radius[i], p.radius[j]), kPileFileOverlapMax));
          }
        }
  }
}

void put(std::string& s, double v) {
  char b[sizeof v];
  std::memcpy(b, &v, sizeof v);
  s.append(b, sizeof b);
}

} // namespace

Particles pile_file_particles(const fs::path& path) {
  Particles p = file_read(path);
  particles_check(path, p);
  const double m = p.total_mass();
  Vec3 com = Vec3::Zero();
  for (std::size_t i = 0; i < p.size(); ++i) com += p.mass[i] * p.pos.get(i);
  com /= m;
  if (com.norm() > 1e-10 * pile_measure(p).bulk_radius)
    for (std::size_t i = 0; i < p.size(); ++i) p.pos.set(i, p.pos.get(i) - com);
  p.vel.fill(0.0);
  p.spin.fill(0.0);
  for (std::size_t i = 0; i < p.size(); ++i) {
    p.body[i] = static_cast<std::int32_t>(Body::Target);
    p.origin[i] = static_cast<std::int32_t>(i);
  }
  return p;
}

std::string pile_particles_xxh3(const Particles& p) {
  std::string bytes = fmt::format("rubble pile particles v1 n={}\n", p.size());
  bytes.reserve(bytes.size() + 5 * sizeof(double) * p.size());
  for (const auto* a : {&p.pos.x, &p.pos.y, &p.pos.z, &p.radius, &p.mass})
    for (const double v : *a) put(bytes, v);
  return fmt::format("{:016x}", static_cast<unsigned long long>(XXH3_64bits(bytes.data(), bytes.size())));
}

PileFileBody pile_file_inspect(const fs::path& path) {
  std::error_code ec;
  const fs::path abs = fs::absolute(path, ec).lexically_normal();
  const Particles p = pile_file_particles(ec ? path : abs);
  const PileMeasure m = pile_measure(p);
  PileFileBody b;
  b.path = (ec ? path : abs).string();
  b.xxh3 = pile_particles_xxh3(p);
  b.n = static_cast<int>(p.size());
  b.bulk_radius_m = m.bulk_radius;
  b.bulk_density_kgm3 = m.bulk_density;
  b.packing_fraction = m.packing_fraction;
  return b;
}

Pile pile_file_load(const PileFileBody& body) {
  Pile pile;
  pile.particles = pile_file_particles(body.path);
  const std::string now = pile_particles_xxh3(pile.particles);
  if (now != body.xxh3)
    refuse(body.path, fmt::format("its particles changed since the scene was made (xxh3 {} then, {} now): "
                                  "parse the scene again to run the file as it is",
                                  body.xxh3, now));
  pile.measure = pile_measure(pile.particles);
  pile.key = now;
  pile.from_file = true;
  pile.cache_file = body.path;
  return pile;
}

} // namespace rubble
