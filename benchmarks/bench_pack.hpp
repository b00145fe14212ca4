// Packed configurations for the kernel benchmarks and the LAMMPS side-by-side: N equal spheres on a jittered
// face-centred cubic lattice cut to a ball, nearest neighbours overlapping by ~1e-4 r, so every particle
// touches several others as in a settled rubble pile (stored spring energy worth ~0.3 m/s, below the
// 1.3 m/s escape speed, so with gravity on the ball stays bound), built in milliseconds instead of a
// gravitational collapse (minutes). Particle mass and radius are the reference scene's: N = 1.1 N_t particles
// of a 1000 m, 2000 kg/m^3 target with packing fraction 0.6, so N = 1100 and 11000 match N_t = 1000 and
// 10000. Material: the study's (k_n = m (v_max / x_max)^2, v_max = 10 m/s, x_max = 0.01 r, eps_n = 0.8, eps_t
// = 1, mu_s = 0.5, k_t = 2/7 k_n, the study's contact law unless told), dt = tau / 30. Without gravity (the
// LAMMPS comparison) nothing holds the ball: it relaxes within ~100 steps (the pressure wave crosses it) and
// then expands slowly, so contacts open while the pairs stay in the Verlet list.
#pragma once

#include "solver/contact/material.hpp"
#include "solver/contact/neighbours.hpp"
#include "solver/core/morton.hpp"
#include "solver/core/particles.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <numeric>
#include <omp.h>
#include <random>
#include <vector>

namespace rubble::bench {

enum class PackOrder { Lattice, Random, Morton };

struct Pack {
  Particles particles;
  ContactMaterial material;
  double dt = 0.0;
};

// Contact material of the study for particles of mass m and radius r; mu_s = 0 gives normal-only contacts.
inline ContactMaterial pack_material(double m, double r, double mu_s, const ContactLaw& law = {}) {
  const double k_n = stiffness_from_speed(m, 10.0, 0.01 * r);
  return material_make({.k_n = k_n, .mu_s = mu_s, .m = m, .r = r, .law = law});
}

// order = Lattice keeps the particles in lattice (x-major) order, neighbours close in memory; Random
// shuffles them, as a pile from the collapse builder comes (its particles start at random places); Morton
// sorts them along a Z-order curve over cells of half the cube edge (what a re-sort at neighbour-list
// rebuilds would give).
// law: the contact law (the study's by default); spin_sd > 0 gives every particle a random spin (rad/s per
// component), so the spring's turn with the pair (ContactLaw::spring_rotation) is exercised.
inline Pack pack_make(std::size_t n, PackOrder order = PackOrder::Lattice, std::uint64_t seed = 1,
                      double mu_s = 0.5, const ContactLaw& law = {}, double spin_sd = 0.0) {
  const double R_t = 1000.0, rho = 2000.0;
  const double m = rho * 4.0 / 3.0 * std::numbers::pi * R_t * R_t * R_t * 1.1 / static_cast<double>(n);
  const double r = R_t * std::cbrt(0.6 * 1.1 / static_cast<double>(n));
  const double d = 2.0 * r * (1.0 - 1e-4);  // nearest-neighbour distance: a small overlap
  const double a = d * std::numbers::sqrt2; // FCC cube edge
  const double jitter = 2e-4 * r;           // per component: about 3/4 of the lattice contacts stay closed

  // Enough cubes to hold n points in a ball (FCC: 4 points per cube, packing 0.74), with margin.
  const int half = static_cast<int>(std::ceil(std::cbrt(static_cast<double>(n) / 4.0) * 0.75)) + 2;
  const double basis[4][3] = {{0, 0, 0}, {0.5, 0.5, 0}, {0.5, 0, 0.5}, {0, 0.5, 0.5}};
  std::vector<Vec3> sites;
  for (int i = -half; i <= half; ++i)
    for (int j = -half; j <= half; ++j)
      for (int k = -half; k <= half; ++k)
        for (const auto& b : basis) sites.emplace_back(a * (i + b[0]), a * (j + b[1]), a * (k + b[2]));

  // The n sites closest to the centre (ties broken by site index), kept in lattice order.
  std::vector<std::size_t> idx(sites.size());
  std::iota(idx.begin(), idx.end(), 0);
  std::nth_element(idx.begin(), idx.begin() + static_cast<std::ptrdiff_t>(n), idx.end(),
                   [&](std::size_t u, std::size_t v) {
                     const double du = sites[u].squaredNorm(), dv = sites[v].squaredNorm();
                     return du < dv || (du == dv && u < v);
                   });
  idx.resize(n);
  std::sort(idx.begin(), idx.end());
  std::mt19937_64 rng(seed);
  if (order == PackOrder::Random) std::shuffle(idx.begin(), idx.end(), rng);
  if (order == PackOrder::Morton) {
    // Sites lie on a grid of a / 2: interleave the bits of their grid coordinates (offset to >= 0).
    auto key = [&](std::size_t s) {
      std::uint64_t k = 0;
      for (int c = 0; c < 3; ++c)
        k |= morton_spread(static_cast<std::uint64_t>(std::lround(sites[s][c] / (0.5 * a)) + 2 * half + 2))
             << c;
      return k;
    };
    std::sort(idx.begin(), idx.end(), [&](std::size_t u, std::size_t v) {
      const std::uint64_t ku = key(u), kv = key(v);
      return ku < kv || (ku == kv && u < v);
    });
  }

  std::uniform_real_distribution<double> u(-jitter, jitter);
  std::normal_distribution<double> g(0.0, 0.01); // m/s: slow random motion, so dashpots and friction work
  Pack pack;
  Particles& p = pack.particles;
  p.resize(n);
  for (std::size_t s = 0; s < n; ++s) {
    const Vec3 x = sites[idx[s]] + Vec3(u(rng), u(rng), u(rng));
    p.pos.set(s, x);
    p.vel.set(s, Vec3(g(rng), g(rng), g(rng)));
    p.mass[s] = m;
    p.radius[s] = r;
    p.origin[s] = static_cast<std::int32_t>(s);
  }
  if (spin_sd > 0.0) {
    std::normal_distribution<double> w(0.0, spin_sd);
    for (std::size_t s = 0; s < n; ++s) p.spin.set(s, Vec3(w(rng), w(rng), w(rng)));
  }
  pack.material = pack_material(m, r, mu_s, law);
  pack.dt = contact_duration(pack.material.k_n, 0.5 * m) / 30.0;
  return pack;
}

// Particles in contact (centre distance below the sum of radii) per particle, counted with a fresh pair
// list: 2 x contacts / N, the same quantity as LAMMPS's compute contact/atom averaged.
inline double pack_contacts_per_particle(const Particles& p) {
  NeighbourList nl;
  neighbours_build(nl, p);
  std::size_t contacts = 0;
  for (std::size_t i = 0; i < p.size(); ++i)
    for (std::int32_t k = nl.row_start[i]; k < nl.row_start[i + 1]; ++k) {
      const std::int32_t j = nl.partner[k];
      const double rs = p.radius[i] + p.radius[j];
      if ((p.pos.get(j) - p.pos.get(i)).squaredNorm() < rs * rs) ++contacts;
    }
  return 2.0 * static_cast<double>(contacts) / static_cast<double>(p.size());
}

// Sets the OpenMP thread count for one benchmark and restores it afterwards.
struct PackThreads {
  int saved = omp_get_max_threads();
  explicit PackThreads(int n) { omp_set_num_threads(n); }
  ~PackThreads() { omp_set_num_threads(saved); }
};

} // namespace rubble::bench
