// Our side of the LAMMPS comparison (benchmarks/lammps_compare.sh): a packed configuration run for a fixed
// number of contact-only steps (no gravity) with Simulation, timed over the step loop alone (set-up and the
// first neighbour build excluded, as LAMMPS's "Loop time" excludes them).
//
// --write-lammps PREFIX writes PREFIX.data (read_data, atom_style sphere, same positions, velocities, radii,
// masses) and PREFIX.vars (the matching gran/hooke/history coefficients, dt and skin) before running;
// the step count is given to LAMMPS as -var steps.
// Coefficient mapping (our force on j, n from i to j, u_c the approach speed):
//   ours   F_n = max(0, k_n s + C_n u_c),          F_t = -k_t S - C_t u_t,             |F_t| <= mu_s F_n
//   LAMMPS F_n = kn s - m_eff gamma_n v_n (clamped at 0 by limit_damping), F_t = -(kt S + m_eff gamma_t v_t)
//   so kn = k_n, kt = k_t, gamma_n = C_n / m_eff, gamma_t = C_t / m_eff, xmu = mu_s, with m_eff = m/2 (equal
//   particles, our mu_ref) and v_n = -u_c.
#include "benchmarks/bench_pack.hpp"
#include "solver/integrate/simulation.hpp"
#include "solver/io/hdf5_io.hpp"

#include <CLI/CLI.hpp>
#include <chrono>
#include <ctime>
#include <fmt/format.h>
#include <fstream>
#include <iostream>
#include <numbers>

namespace {

using rubble::bench::Pack;

// CPU time of the whole process (all threads): on a loaded machine the wall time also counts the time other
// jobs held the core, the CPU time does not (LAMMPS reports the same as "% CPU use" of its loop time).
double cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

// The LAMMPS side-by-side runs gran/hooke/history, Cundall-Strack sliding friction: the Coulomb law here too.
const rubble::ContactLaw kLammpsLaw = rubble::ContactLaw::coulomb();

// A cached pile (HDF5 from pile_obtain) with the study's material for its particles, at rest.
Pack pack_from_pile(const std::string& path, double mu_s) {
  Pack pack;
  pack.particles = rubble::particles_read_h5(path);
  const double m = pack.particles.mass[0], r = pack.particles.radius[0];
  pack.material = rubble::bench::pack_material(m, r, mu_s, kLammpsLaw);
  pack.dt = rubble::contact_duration(pack.material.k_n, 0.5 * m) / 30.0;
  return pack;
}

// Turns the outer layer of the ball (particles within one diameter of the outermost centre) into a
// confining shell: at rest, mass x 1e12 (so forces cannot move them: < 1e-20 m over a run), inertia alike.
// Both codes integrate every particle as before; the shell holds the pack at its volume, so the contacts
// stay closed through the run instead of the pack dispersing. Returns the number of shell particles.
std::size_t pack_confine(Pack& pack) {
  rubble::Particles& p = pack.particles;
  const std::size_t n = p.size();
  rubble::Vec3 c = rubble::Vec3::Zero();
  for (std::size_t i = 0; i < n; ++i) c += p.pos.get(i);
  c /= static_cast<double>(n);
  double r_max = 0.0, d = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    r_max = std::max(r_max, (p.pos.get(i) - c).norm());
    d = std::max(d, 2.0 * p.radius[i]);
  }
  std::size_t shell = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if ((p.pos.get(i) - c).norm() <= r_max - d) continue;
    p.mass[i] *= 1e12;
    p.vel.set(i, rubble::Vec3::Zero());
    p.spin.set(i, rubble::Vec3::Zero());
    ++shell;
  }
  return shell;
}

void lammps_write(const std::string& prefix, const Pack& pack, double skin) {
  const rubble::Particles& p = pack.particles;
  const std::size_t n = p.size();
  double lo[3] = {1e300, 1e300, 1e300}, hi[3] = {-1e300, -1e300, -1e300};
  for (std::size_t i = 0; i < n; ++i) {
    const rubble::Vec3 x = p.pos.get(i);
    for (int c = 0; c < 3; ++c) {
      lo[c] = std::min(lo[c], x[c] - 2.0 * p.radius[i]);
      hi[c] = std::max(hi[c], x[c] + 2.0 * p.radius[i]);
    }
  }
  std::ofstream data(prefix + ".data");
  data << fmt::format("rubble packed configuration, N = {}\n\n{} atoms\n1 atom types\n\n", n, n);
  data << fmt::format("{:.17g} {:.17g} xlo xhi\n{:.17g} {:.17g} ylo yhi\n{:.17g} {:.17g} zlo zhi\n\n", lo[0],
                      hi[0], lo[1], hi[1], lo[2], hi[2]);
  data << "Atoms # sphere\n\n";
  for (std::size_t i = 0; i < n; ++i) {
    const double r = p.radius[i];
    const double density = p.mass[i] / (4.0 / 3.0 * std::numbers::pi * r * r * r);
    data << fmt::format("{} 1 {:.17g} {:.17g} {:.17g} {:.17g} {:.17g}\n", i + 1, 2.0 * r, density, p.pos.x[i],
                        p.pos.y[i], p.pos.z[i]);
  }
  data << "\nVelocities\n\n";
  for (std::size_t i = 0; i < n; ++i)
    data << fmt::format("{} {:.17g} {:.17g} {:.17g} {:.17g} {:.17g} {:.17g}\n", i + 1, p.vel.x[i], p.vel.y[i],
                        p.vel.z[i], p.spin.x[i], p.spin.y[i], p.spin.z[i]);
  if (!data) throw std::runtime_error("cannot write " + prefix + ".data");

  const rubble::ContactMaterial& mat = pack.material;
  std::ofstream vars(prefix + ".vars");
  vars << fmt::format("variable kn equal {:.17g}\nvariable kt equal {:.17g}\n", mat.k_n, mat.k_t);
  vars << fmt::format("variable gamma_n equal {:.17g}\nvariable gamma_t equal {:.17g}\n",
                      mat.C_n / mat.mu_ref, mat.C_t / mat.mu_ref);
  vars << fmt::format("variable xmu equal {:.17g}\nvariable dt equal {:.17g}\n", mat.mu_s, pack.dt);
  vars << fmt::format("variable skin equal {:.17g}\n", skin);
  if (!vars) throw std::runtime_error("cannot write " + prefix + ".vars");
}

} // namespace

int main(int argc, char** argv) {
  CLI::App app{"Contacts-only run of a packed configuration (our side of benchmarks/lammps_compare.sh)"};
  int n = 1100, steps = 1000, threads = 1;
  double mu_s = 0.5;
  std::string order = "lattice", pile, lammps_prefix;
  app.add_option("--n", n, "Particles of the jittered FCC ball (bench_pack.hpp)")->check(CLI::PositiveNumber);
  app.add_option("--steps", steps, "Contact steps to run")->check(CLI::PositiveNumber);
  app.add_option("--threads", threads, "OpenMP threads")->check(CLI::PositiveNumber);
  app.add_option("--mu-s", mu_s, "Sliding friction (0: normal-only contacts)");
  app.add_option("--order", order, "Memory order of the lattice: lattice or random")
      ->check(CLI::IsMember({"lattice", "random"}));
  app.add_option("--pile", pile, "Use this pile HDF5 file (from the pile cache) instead of the lattice")
      ->check(CLI::ExistingFile);
  app.add_option("--write-lammps", lammps_prefix, "Write PREFIX.data and PREFIX.vars for LAMMPS");
  bool frozen = false, confine = false;
  app.add_flag("--confine", confine,
               "Hold the pack with a shell of immovable particles (its outer layer, one diameter thick, "
               "mass x 1e12, at rest), so the contacts stay closed; both codes get the same pack");
  app.add_flag("--static", frozen,
               "Positions and velocities frozen: contact forces (and history) evaluated every step on the "
               "packed configuration, no integration (LAMMPS: the same input without fix nve/sphere)");
  CLI11_PARSE(app, argc, argv);

  try {
    omp_set_num_threads(threads);
    Pack pack = pile.empty() ? rubble::bench::pack_make(static_cast<std::size_t>(n),
                                                        order == "random" ? rubble::bench::PackOrder::Random
                                                                          : rubble::bench::PackOrder::Lattice,
                                                        1, mu_s, kLammpsLaw)
                             : pack_from_pile(pile, mu_s);
    const std::size_t shell = confine ? pack_confine(pack) : 0;
    rubble::SimulationConfig cfg;
    cfg.material = pack.material;
    cfg.dt = pack.dt;
    cfg.gravity_on = false;
    cfg.gravity_every = 1;
    cfg.skin = 0.2 * pack.particles.radius[0];
    if (!lammps_prefix.empty()) lammps_write(lammps_prefix, pack, cfg.skin);

    const std::size_t count = pack.particles.size();
    const double contacts_start = rubble::bench::pack_contacts_per_particle(pack.particles);
    if (frozen) {
      // The contact kernel alone, as Simulation calls it, on the frozen packed configuration.
      const rubble::ContactEffects effects = rubble::contact_effects_for(pack.material, pack.particles.mass);
      const rubble::ContactKernel kernel = rubble::contacts_kernel_select(effects);
      rubble::NeighbourList nl;
      nl.skin = cfg.skin;
      nl.keep_tangential = effects.tangential;
      rubble::neighbours_build(nl, pack.particles);
      rubble::ContactWorkspace ws;
      rubble::Vec3Array force, torque;
      const auto t0 = std::chrono::steady_clock::now();
      const double cpu0 = cpu_seconds();
      for (int s = 0; s < steps; ++s)
        kernel(pack.particles, pack.particles.vel, pack.particles.spin, nl, pack.material, pack.dt, ws, force,
               torque);
      const double cpu = cpu_seconds() - cpu0;
      const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      std::cout << fmt::format("N {}\nsteps {}\nthreads {}\ndt_s {:.6g}\nmode static\n", count, steps,
                               threads, cfg.dt);
      std::cout << fmt::format("contacts_per_particle_start {:.4f}\ncontacts_per_particle_end {:.4f}\n",
                               contacts_start, contacts_start);
      double kinetic = 0.0; // unchanged: velocities are frozen
      for (std::size_t i = 0; i < count; ++i)
        kinetic += 0.5 * pack.particles.mass[i] * pack.particles.vel.get(i).squaredNorm();
      std::cout << fmt::format("neighbour_builds 1\nkinetic_end_J {:.6e}\n", kinetic);
      std::cout << fmt::format("loop_cpu_s {:.6f}\nloop_wall_s {:.6f}\n", cpu, wall);
      return 0;
    }
    rubble::Simulation sim(std::move(pack.particles), cfg);
    const auto t0 = std::chrono::steady_clock::now();
    const double cpu0 = cpu_seconds();
    for (int s = 0; s < steps; ++s) sim.block_advance();
    const double cpu = cpu_seconds() - cpu0;
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

    const rubble::PhaseTimes& t = sim.times();
    std::cout << fmt::format("N {}\nsteps {}\nthreads {}\ndt_s {:.6g}\nshell {}\n", count, steps, threads,
                             cfg.dt, shell);
    std::cout << fmt::format("contacts_per_particle_start {:.4f}\ncontacts_per_particle_end {:.4f}\n",
                             contacts_start, rubble::bench::pack_contacts_per_particle(sim.particles()));
    std::cout << fmt::format("neighbour_builds {}\nmax_overlap_frac {:.4g}\n", sim.neighbour_builds(),
                             sim.max_overlap());
    std::cout << fmt::format("phase_s neighbours {:.4f} contacts {:.4f} integrate {:.4f}\n", t.neighbours,
                             t.contacts, t.integrate);
    // Translational kinetic energy at the end: LAMMPS's thermo "ke" of the same run, a check that both codes
    // integrate the same law (they differ only in O(dt) details of the velocity used by the dashpots).
    std::cout << fmt::format("kinetic_end_J {:.6e}\n", sim.ledger().kinetic);
    std::cout << fmt::format("loop_cpu_s {:.6f}\n", cpu);
    std::cout << fmt::format("loop_wall_s {:.6f}\n", wall);
    std::cout << fmt::format("particle_steps_per_s {:.4g}\n", static_cast<double>(count) * steps / wall);
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
