#include "solver/integrate/far_debris.hpp"

#include "solver/outcome/outcome_clumps.hpp"

#include <cmath>
#include <utility>

namespace rubble {
namespace {

// Mass, centre of mass and mean velocity of a set of particles, in index order (deterministic).
// Built by add() for each member, then finish().
struct Frame {
  double mass = 0.0;
  Vec3 centre = Vec3::Zero(), velocity = Vec3::Zero();

  void add(const Particles& p, const Vec3Array& vel, std::size_t i) {
    mass += p.mass[i];
    centre += p.mass[i] * p.pos.get(i);
    velocity += p.mass[i] * vel.get(i);
  }
  void finish() {
    if (mass <= 0.0) return;
    centre /= mass;
    velocity /= mass;
  }
};

template <class InSet>
Frame frame_of(const Particles& p, const Vec3Array& vel, InSet in_set) {
  Frame f;
  for (std::size_t i = 0; i < p.size(); ++i)
    if (in_set(i)) f.add(p, vel, i);
  f.finish();
  return f;
}

// Far, receding and unbound from `mass` sitting at the frame's centre, moving with it.
bool escaped(const Frame& f, double mass, const Vec3& x, const Vec3& v, double distance) {
  const Vec3 d = x - f.centre;
  const double d2 = d.squaredNorm();
  if (!(d2 > distance * distance)) return false;
  const Vec3 u = v - f.velocity;
  return d.dot(u) > 0.0 && 0.5 * u.squaredNorm() > gravity::G * mass / std::sqrt(d2);
}

// The frames of the clumps of touching active particles (outcome_clumps.hpp, from the neighbour list's
// pairs) of two or more grains that hold at least kRemnantFraction of the active mass: the remnants a grain
// could still belong to.
constexpr double kRemnantFraction = 0.01;

std::vector<Frame> remnant_frames(const Particles& p, const Vec3Array& vel, const NeighbourList& nl,
                                  const std::vector<std::uint8_t>& retired, double active_mass) {
  std::vector<ParticlePair> touching;
  for (std::size_t i = 0; i + 1 < nl.row_start.size(); ++i)
    for (std::int32_t k = nl.row_start[i]; k < nl.row_start[i + 1]; ++k) {
      const std::int32_t j = nl.partner[k];
      const double reach = p.radius[i] + p.radius[j];
      if ((p.pos.get(i) - p.pos.get(j)).squaredNorm() < reach * reach)
        touching.push_back({static_cast<std::int32_t>(i), j});
    }
  std::vector<std::uint8_t> active(p.size());
  for (std::size_t i = 0; i < p.size(); ++i) active[i] = !retired[i];
  const Clumps clumps = clumps_label(touching, p.mass, active);
  // A remnant is a clump of two or more grains (a single grain is no one's remnant, least of all its own).
  std::vector<int> grains(clumps.count(), 0);
  for (int c : clumps.label)
    if (c >= 0) ++grains[c];
  std::vector<int> frame_of_clump(clumps.count(), -1);
  std::vector<Frame> frames;
  for (int c = 0; c < clumps.count(); ++c)
    if (grains[c] >= 2 && clumps.mass[c] >= kRemnantFraction * active_mass) {
      frame_of_clump[c] = static_cast<int>(frames.size());
      frames.emplace_back();
    }
  for (std::size_t i = 0; i < p.size(); ++i) {
    const int c = clumps.label[i];
    if (c >= 0 && frame_of_clump[c] >= 0) frames[frame_of_clump[c]].add(p, vel, i);
  }
  for (Frame& f : frames) f.finish();
  return frames;
}

} // namespace

std::size_t FarDebris::retire(const Particles& p, const Vec3Array& vel, const Vec3Array& force,
                              const NeighbourList& nl, std::int64_t step, double time) {
  if (!enabled()) return 0;
  const Frame all = frame_of(p, vel, [&](std::size_t i) { return !retired_[i]; });
  std::vector<std::size_t> newly;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (retired_[i] || force.x[i] != 0.0 || force.y[i] != 0.0 || force.z[i] != 0.0) continue;
    // Unbound from the rest of the active mass (the particle's own mass left out of it).
    if (escaped(all, all.mass - p.mass[i], p.pos.get(i), vel.get(i), distance_)) newly.push_back(i);
  }
  if (newly.empty()) return 0;
  // The remnants' frames cost a pass over the pairs: only when the first frame found candidates.
  const std::vector<Frame> remnants = remnant_frames(p, vel, nl, retired_, all.mass);
  std::erase_if(newly, [&](std::size_t i) {
    // No distance test here: a remnant's core may sit anywhere in the pile, nearer the grain than X_a.
    for (const Frame& f : remnants)
      if (!escaped(f, all.mass - p.mass[i], p.pos.get(i), vel.get(i), 0.0)) return true;
    return false;
  });
  // Never retire everything: the monopole needs an active mass to sit on.
  if (newly.empty() || newly.size() + retired_total_ >= p.size()) return 0;
  for (std::size_t i : newly) retired_[i] = 1;
  retired_total_ += newly.size();
  active_.clear();
  events_.push_back({step, time, static_cast<std::int32_t>(newly.size())});
  return newly.size();
}

void FarDebris::restore(std::vector<std::uint8_t> retired, std::vector<RetireEvent> events) {
  retired_ = std::move(retired);
  events_ = std::move(events);
  retired_total_ = 0;
  for (std::uint8_t r : retired_) retired_total_ += r != 0;
  active_.clear();
}

double FarDebris::gravity(const Particles& p, const gravity::Options& opt, gravity::Tree& tree,
                          Vec3Array& acc) {
  const std::size_t n = p.size();
  if (active_.empty()) { // the active set changed: new compact index and masses
    mass_active_.clear();
    for (std::size_t i = 0; i < n; ++i)
      if (!retired_[i]) {
        active_.push_back(static_cast<std::int32_t>(i));
        mass_active_.push_back(p.mass[i]);
      }
    pos_active_.resize(active_.size());
  }
  const std::size_t na = active_.size();
  for (std::size_t k = 0; k < na; ++k) {
    const std::size_t i = active_[k];
    pos_active_.x[k] = p.pos.x[i];
    pos_active_.y[k] = p.pos.y[i];
    pos_active_.z[k] = p.pos.z[i];
  }
  double potential = 0.0;
  if (opt.method == gravity::Method::Tree) {
    tree.build(pos_active_, mass_active_, opt);
    potential = tree.walk(acc_active_);
  } else {
    potential = gravity::direct_compute(pos_active_, mass_active_, opt.softening, acc_active_);
  }

  // Retired against active, the pair sum expanded to second order in the active grains' offsets y from
  // their centre of mass X (the dipole term vanishes there): with phi(r) = -G / |r| and S = sum m y y^T,
  //   U_i = m_i [M phi(r_i) + S : grad grad phi(r_i) / 2],   r_i = x_i - X.
  // Each force is minus the gradient of that one potential, X and S moving with the active grains, so
  // momentum, angular momentum and energy stay conserved: the retired grain feels the monopole and the active
  // mass's quadrupole; the active grains feel the reaction as a uniform acceleration plus the retired cloud's
  // tidal field -T y, T = sum_i m_i grad grad phi(r_i).
  double M = 0.0;
  Vec3 X = Vec3::Zero();
  for (std::size_t k = 0; k < na; ++k) {
    M += mass_active_[k];
    X += mass_active_[k] * pos_active_.get(k);
  }
  X /= M;
  Eigen::Matrix3d S = Eigen::Matrix3d::Zero();
  for (std::size_t k = 0; k < na; ++k) {
    const Vec3 y = pos_active_.get(k) - X;
    S.noalias() += mass_active_[k] * y * y.transpose();
  }
  const double G = gravity::G, trace_S = S.trace();
  Vec3 pull_total = Vec3::Zero(); // sum of m_i a_i over the retired particles
  Eigen::Matrix3d T = Eigen::Matrix3d::Zero();
  acc.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    if (!retired_[i]) continue;
    const Vec3 r = p.pos.get(i) - X;
    const double r2 = r.squaredNorm(), inv_r = 1.0 / std::sqrt(r2), inv_r3 = inv_r / r2, inv_r5 = inv_r3 / r2;
    const Vec3 Sr = S * r;
    const double rSr = r.dot(Sr);
    // grad phi, grad grad phi, and S contracted with the third derivative of phi.
    const Vec3 grad = G * inv_r3 * r;
    const Eigen::Matrix3d hess =
        G * (inv_r3 * Eigen::Matrix3d::Identity() - 3.0 * inv_r5 * r * r.transpose());
    const Vec3 third = -G * (3.0 * inv_r5 * (trace_S * r + 2.0 * Sr) - 15.0 * inv_r5 / r2 * rSr * r);
    const Vec3 a_i = -(M * grad + 0.5 * third);
    acc.set(i, a_i);
    pull_total += p.mass[i] * a_i;
    T.noalias() += p.mass[i] * hess;
    potential += p.mass[i] * (-G * M * inv_r + 0.5 * G * (trace_S * inv_r3 - 3.0 * rSr * inv_r5));
  }
  const Vec3 reaction = -pull_total / M;
  for (std::size_t k = 0; k < na; ++k)
    acc.set(active_[k], acc_active_.get(k) + reaction - T * (pos_active_.get(k) - X));
  return potential;
}

} // namespace rubble
