#include "solver/scene/pile_builder.hpp"

#include "solver/contact/material.hpp"
#include "solver/core/physics.hpp"
#include "solver/core/simd_target.hpp"
#include "solver/gravity/gravity.hpp"
#include "solver/integrate/simulation.hpp"
#include "solver/io/hdf5_io.hpp"

#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fmt/format.h>
#include <iostream>
#include <nlohmann/json.hpp>
#include <numbers>
#include <omp.h>
#include <random>
#include <sys/stat.h>
#include <unistd.h>
#include <unordered_map>
#include <xxhash.h>

namespace rubble {
namespace {

constexpr double kCloudPacking = 0.25; // packing fraction of the initial cloud
constexpr double kPackGuess = 0.6;     // packing fraction of the collapsed pile (METHOD 1)
constexpr double kCollapseEps = 0.2;   // highly inelastic collapse (METHOD 1: 0.1-0.2)
constexpr double kRestSpeed = 2e-3;    // at rest: RMS speed below this fraction of the escape speed

// Random non-overlapping positions inside a sphere (random sequential addition on a hashed grid) for
// particles of the given radii; r_mean_volume is the radius of the mean-volume particle (all of them for
// equal spheres).
Vec3Array cloud_place(const std::vector<double>& radius, double r_mean_volume, std::uint64_t seed) {
  const int n = static_cast<int>(radius.size());
  // Centres fill a sphere of radius `reach` at packing kCloudPacking, well below random sequential addition's
  // jamming limit (~0.38); if placement still stalls (tiny n), the cloud grows by 5%.
  double reach = r_mean_volume * std::cbrt(n / kCloudPacking);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  const double r_max = *std::max_element(radius.begin(), radius.end());
  const double cell = 2.0 * r_max;
  auto key = [cell](const Vec3& x) {
    auto c = [cell](double v) {
      return static_cast<std::uint64_t>(static_cast<std::int64_t>(std::floor(v / cell)) + (1 << 20));
    };
    return (c(x.x()) << 42) | (c(x.y()) << 21) | c(x.z());
  };
  std::unordered_map<std::uint64_t, std::vector<int>> grid;
  Vec3Array pos;
  int misses = 0;
  while (static_cast<int>(pos.size()) < n) {
    if (++misses > 100000) {
      reach *= 1.05;
      misses = 0;
    }
    const Vec3 x(uni(rng) * reach, uni(rng) * reach, uni(rng) * reach);
    if (x.squaredNorm() > reach * reach) continue;
    const double ri = radius[pos.size()];
    bool free = true;
    const auto cx = static_cast<std::int64_t>(std::floor(x.x() / cell)),
               cy = static_cast<std::int64_t>(std::floor(x.y() / cell)),
               cz = static_cast<std::int64_t>(std::floor(x.z() / cell));
    for (int dx = -1; dx <= 1 && free; ++dx)
      for (int dy = -1; dy <= 1 && free; ++dy)
        for (int dz = -1; dz <= 1 && free; ++dz) {
          auto it =
              grid.find(key(Vec3((cx + dx + 0.5) * cell, (cy + dy + 0.5) * cell, (cz + dz + 0.5) * cell)));
          if (it == grid.end()) continue;
          for (int j : it->second)
            if ((pos.get(j) - x).squaredNorm() < (ri + radius[j]) * (ri + radius[j])) {
              free = false;
              break;
            }
        }
    if (!free) continue;
    misses = 0;
    grid[key(x)].push_back(static_cast<int>(pos.size()));
    pos.push_back(x);
  }
  return pos;
}

void centre_and_stop(Particles& p) {
  const double m = p.total_mass();
  Vec3 com = Vec3::Zero();
  for (std::size_t i = 0; i < p.size(); ++i) com += p.mass[i] * p.pos.get(i);
  com /= m;
  for (std::size_t i = 0; i < p.size(); ++i) p.pos.set(i, p.pos.get(i) - com);
  p.vel.fill(0.0);
  p.spin.fill(0.0);
}

// The stiffness from the heaviest particle at the smallest overlap, the step from the lightest pair (equal
// spheres: the one particle's): as the run's step_choose does.
SimulationConfig build_config(const Particles& p, double v_max, double x_max_frac, double steps_per_contact,
                              int gravity_every, double mu_s, const ContactLaw& law) {
  const GrainExtremes g = grain_extremes(p);
  SimulationConfig c;
  const double k_n = stiffness_from_speed(g.m_max, v_max, x_max_frac * g.r_min);
  c.material = material_make({.k_n = k_n,
                              .eps_n = kCollapseEps,
                              .eps_t = kCollapseEps,
                              .mu_s = mu_s,
                              .m = g.m_min,
                              .r = g.r_min,
                              .law = law});
  c.dt = contact_duration(k_n, 0.5 * g.m_min) / steps_per_contact;
  c.gravity.method = p.size() < 2000 ? gravity::Method::Direct : gravity::Method::Tree;
  c.gravity.theta = 0.7;
  c.gravity_every = gravity_every;
  return c;
}

double rms_speed(const Particles& p) {
  double s = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) s += p.vel.get(i).squaredNorm();
  return std::sqrt(s / static_cast<double>(p.size()));
}

} // namespace

PileMeasure pile_measure(const Particles& p) {
  PileMeasure out;
  const double m = p.total_mass();
  Vec3 com = Vec3::Zero();
  for (std::size_t i = 0; i < p.size(); ++i) com += p.mass[i] * p.pos.get(i);
  com /= m;
  // A uniform sphere of radius R has <|x|^2> = 3/5 R^2 per unit mass; each particle adds its own 3/5 r^2.
  double second_moment = 0.0, volume = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    second_moment += p.mass[i] * ((p.pos.get(i) - com).squaredNorm() + 0.6 * p.radius[i] * p.radius[i]);
    volume += 4.0 / 3.0 * std::numbers::pi * std::pow(p.radius[i], 3);
  }
  out.bulk_radius = std::sqrt(5.0 / 3.0 * second_moment / m);
  const double bulk_volume = 4.0 / 3.0 * std::numbers::pi * std::pow(out.bulk_radius, 3);
  out.bulk_density = m / bulk_volume;
  out.packing_fraction = volume / bulk_volume;
  out.rms_speed = rms_speed(p);
  out.escape_speed = std::sqrt(2.0 * physics::G * m / out.bulk_radius);
  return out;
}

namespace {

// What a pile key hashes, as JSON text (kept in the cached file, which is checked against it).
std::string pile_key_text(const PileRequest& q) {
  nlohmann::json j = {{"n", q.n},
                      {"particle_mass", fmt::format("{:.17g}", q.particle_mass)},
                      {"particle_radius", fmt::format("{:.17g}", q.particle_radius)},
                      {"bulk_radius", fmt::format("{:.17g}", q.bulk_radius)},
                      {"seed", q.seed},
                      {"builder_version", kBuilderVersion},
                      {"collapse", {kCloudPacking, kCollapseEps, q.collapse_friction, kRestSpeed}}};
  if (!q.collapse_law.is_coulomb())
    j["law"] = {q.collapse_law.slip_reset_b, q.collapse_law.normal_clamp, q.collapse_law.spring_rotation};
  if (!q.size_dist.equal()) j["size_dist"] = size_dist_json(q.size_dist);
  // The SIMD target the builder's kernels run on: targets sum in different orders (and AVX2/AVX-512 fuse
  // multiply-adds), so a pile built on another CPU is another pile. Keyed, a cache never serves one
  // machine's pile to another under the same name (the same case id then means the same pile on one target).
  j["simd"] = simd::target_name();
  return j.dump();
}

std::string key_of_text(const std::string& text) {
  return fmt::format("{:016x}", XXH64(text.data(), text.size(), 0));
}

// A cached file is the pile asked for only if its attributes say what the key says: a file renamed, or its
// key attribute rewritten, or one built on another SIMD target is not (a checksum covers the datasets only).
void cached_pile_check(const H5Attributes& attrs, const PileRequest& q, const std::string& key) {
  const auto text = [&](const char* name) {
    const auto it = attrs.find(name);
    return it != attrs.end() && std::holds_alternative<std::string>(it->second)
               ? std::get<std::string>(it->second)
               : std::string();
  };
  const auto integer = [&](const char* name) {
    const auto it = attrs.find(name);
    return it != attrs.end() && std::holds_alternative<std::int64_t>(it->second)
               ? std::get<std::int64_t>(it->second)
               : std::int64_t{-1};
  };
  if (text("key") != key) throw std::runtime_error("its key attribute does not match its name");
  if (text("simd_target") != simd::target_name())
    throw std::runtime_error(fmt::format("it was built on SIMD target {}, this machine runs {}",
                                         text("simd_target"), simd::target_name()));
  if (integer("n") != q.n || integer("seed") != static_cast<std::int64_t>(q.seed) ||
      integer("builder_version") != kBuilderVersion)
    throw std::runtime_error("its particle count, seed or builder version is not the key's");
  if (const auto inputs = text("key_inputs");
      !inputs.empty() && (inputs != pile_key_text(q) || key_of_text(inputs) != key))
    throw std::runtime_error("its recorded key inputs are not this pile's");
}

} // namespace

std::string pile_key(const PileRequest& q) {
  return key_of_text(pile_key_text(q));
}

Pile pile_build(const PileRequest& q) {
  if (q.n < 1 || !(q.particle_mass > 0) || !(q.particle_radius > 0))
    throw std::invalid_argument("pile_build: need n >= 1 and a positive particle mass and radius");
  const auto t0 = std::chrono::steady_clock::now();
  if (q.threads > 0) omp_set_num_threads(q.threads);
  Pile pile;
  pile.key = pile_key(q);
  Particles p;
  p.resize(static_cast<std::size_t>(q.n));
  // Radii x_i r / cbrt(<x^3>) and masses x_i^3 m / <x^3>: the same total volume and mass as n particles of
  // radius r and mass m, one grain density. Equal spheres: exactly r and m.
  const std::vector<double> x = size_factors_draw(q.size_dist, q.n, q.seed);
  const double x3_mean = q.size_dist.equal() ? 1.0 : size_factors_mean_cube(x);
  for (int i = 0; i < q.n; ++i) {
    const double xi = x[static_cast<std::size_t>(i)];
    p.mass[i] = q.size_dist.equal() ? q.particle_mass : q.particle_mass * xi * xi * xi / x3_mean;
    p.radius[i] = q.size_dist.equal() ? q.particle_radius : q.particle_radius * xi / std::cbrt(x3_mean);
    p.origin[i] = i;
  }
  p.pos = cloud_place(p.radius, q.particle_radius, q.seed);

  if (q.n > 1) {
    // Stage 1: collapse with soft, very inelastic springs sized for the infall speed.
    const double m_tot = p.total_mass();
    const double r_final = q.particle_radius * std::cbrt(q.n / kPackGuess);
    const double v_infall = std::sqrt(2.0 * physics::G * m_tot / r_final);
    const double rho_cloud =
        m_tot / (4.0 / 3.0 * std::numbers::pi * std::pow(q.particle_radius, 3) * q.n / kCloudPacking);
    const double t_ff = std::sqrt(3.0 * std::numbers::pi / (32.0 * physics::G * rho_cloud));
    {
      Simulation sim(p, build_config(p, 1.5 * v_infall, 0.02, 20.0, 20, q.collapse_friction, q.collapse_law));
      while (sim.time() < 8.0 * t_ff) {
        for (int k = 0; k < 40; ++k) sim.block_advance();
        if (sim.time() > t_ff && rms_speed(sim.particles()) < kRestSpeed * v_infall) break;
      }
      pile.build_steps += sim.step();
      p = sim.particles();
    }
    centre_and_stop(p);
    // Rescale to the requested bulk radius: the particle radius follows from the pack the collapse made.
    if (q.bulk_radius > 0.0) {
      const double lambda = q.bulk_radius / pile_measure(p).bulk_radius;
      for (std::size_t i = 0; i < p.size(); ++i) {
        p.pos.set(i, lambda * p.pos.get(i));
        p.radius[i] *= lambda;
      }
    }
    // Stage 2: settle at the study's stiffness (v_max 10 m/s, 1% overlap), so that a run with the default
    // material starts in equilibrium; 150 contact durations damp the switch from the soft springs.
    {
      Simulation sim(p, build_config(p, 10.0, 0.01, 30.0, 10, q.collapse_friction, q.collapse_law));
      const double tau = contact_duration(sim.config().material.k_n, 0.5 * grain_extremes(p).m_min);
      while (sim.time() < 150.0 * tau) sim.block_advance();
      pile.build_steps += sim.step();
      p = sim.particles();
    }
  }
  centre_and_stop(p);
  pile.particles = std::move(p);
  pile.measure = pile_measure(pile.particles);
  pile.build_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return pile;
}

namespace {
// $TMPDIR (or /tmp), for the fallback cache: std::filesystem::temp_directory_path's error names neither the
// variable nor the path, nor what to do.
std::filesystem::path temp_dir_for_cache() {
  std::error_code ec;
  auto dir = std::filesystem::temp_directory_path(ec);
  if (ec) {
    const char* tmpdir = std::getenv("TMPDIR");
    throw std::runtime_error(fmt::format("TMPDIR={}: {} (the pile cache falls back to it when "
                                         "RUBBLE_PILE_CACHE, XDG_CACHE_HOME and HOME are unset): set "
                                         "RUBBLE_PILE_CACHE to a folder of your own, or TMPDIR to a folder",
                                         tmpdir ? tmpdir : "", ec.message()));
  }
  return dir;
}
} // namespace

std::filesystem::path pile_cache_default() {
  if (const char* env = std::getenv("RUBBLE_PILE_CACHE"); env && *env) return env;
  if (const char* xdg = std::getenv("XDG_CACHE_HOME"); xdg && *xdg)
    return std::filesystem::path(xdg) / "rubble" / "piles";
  if (const char* home = std::getenv("HOME"); home && *home)
    return std::filesystem::path(home) / ".cache" / "rubble" / "piles";
  // No home: a folder of this user's own under /tmp, never a shared one (another user could plant a pile
  // whose checksum matches: a checksum is not an authentication).
  const auto dir = temp_dir_for_cache() / fmt::format("rubble-piles-{}", geteuid());
  if (::mkdir(dir.c_str(), 0700) != 0 && errno != EEXIST)
    throw std::runtime_error(
        fmt::format("{}: cannot create the pile cache: {}", dir.string(), std::strerror(errno)));
  struct stat st {};
  if (::lstat(dir.c_str(), &st) != 0 || !S_ISDIR(st.st_mode) || st.st_uid != geteuid() || (st.st_mode & 077))
    throw std::runtime_error(fmt::format(
        "{}: the fallback pile cache is not a private folder of this user (a symlink, another owner, "
        "or open to others): set RUBBLE_PILE_CACHE to a folder of your own",
        dir.string()));
  return dir;
}

Pile pile_obtain(const PileRequest& q, const std::filesystem::path& cache_dir) {
  const std::string key = pile_key(q);
  const auto file = cache_dir / fmt::format("pile-{}.h5", key);
  std::error_code ec;
  if (std::filesystem::exists(file, ec)) {
    try {
      H5Attributes attrs;
      Pile pile;
      pile.particles = particles_read_h5(file, &attrs);
      cached_pile_check(attrs, q, key);
      if (static_cast<int>(pile.particles.size()) != q.n)
        throw std::runtime_error(fmt::format("it holds {} particles, not {}", pile.particles.size(), q.n));
      pile.key = key;
      pile.measure = pile_measure(pile.particles);
      pile.from_cache = true;
      pile.cache_file = file;
      pile.build_steps = std::get<std::int64_t>(attrs.at("build_steps"));
      return pile;
    } catch (const std::exception& e) {
      std::cerr << fmt::format("warning: cached pile {} is unusable ({}); rebuilding it\n", file.string(),
                               e.what());
    }
  }
  Pile pile = pile_build(q);
  pile.cache_file = file;
  try {
    std::filesystem::create_directories(cache_dir);
    H5Attributes attrs{{"key", key},
                       {"key_inputs", pile_key_text(q)},
                       {"builder_version", static_cast<std::int64_t>(kBuilderVersion)},
                       {"seed", static_cast<std::int64_t>(q.seed)},
                       {"n", static_cast<std::int64_t>(q.n)},
                       {"simd_target", simd::target_name()},
                       {"build_steps", pile.build_steps},
                       {"bulk_radius_m", pile.measure.bulk_radius},
                       {"packing_fraction", pile.measure.packing_fraction}};
    particles_write_h5(file, pile.particles, attrs);
  } catch (const std::exception& e) {
    throw std::runtime_error(
        fmt::format("cannot write the pile cache {} ({}): set pile_cache or RUBBLE_PILE_CACHE to a writable "
                    "directory",
                    file.string(), e.what()));
  }
  return pile;
}

} // namespace rubble
