// Barnes-Hut octree: Morton-sorted particles, depth-first node array with skip links (stackless walk),
// monopole + traceless quadrupole about each cell's centre of mass, and a group walk (one interaction list
// per group of nearby particles, applied to each of them with vectorised loops).
#include "solver/gravity.hpp"
#include "solver/gravity_kernel.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <numeric>
#include <stdexcept>

namespace rubble::gravity {
namespace {

constexpr int kMaxLevel = 21; // 21 bits per axis in a 63-bit Morton key

// Spread the low 21 bits of v so that bit k lands at bit 3k.
std::uint64_t morton_spread(std::uint64_t v) {
  v &= 0x1fffffULL;
  v = (v | v << 32) & 0x1f00000000ffffULL;
  v = (v | v << 16) & 0x1f0000ff0000ffULL;
  v = (v | v << 8) & 0x100f00f00f00f00fULL;
  v = (v | v << 4) & 0x10c30c30c30c30c3ULL;
  v = (v | v << 2) & 0x1249249249249249ULL;
  return v;
}

// Interaction list of one group, structure-of-arrays so the per-particle loops vectorise.
struct InteractionList {
  std::vector<double> px, py, pz, pm;                         // particles (near field)
  std::vector<double> cx, cy, cz, cm, q0, q1, q2, q3, q4, q5; // cells (far field)
  void clear() {
    for (auto* v : {&px, &py, &pz, &pm, &cx, &cy, &cz, &cm, &q0, &q1, &q2, &q3, &q4, &q5}) v->clear();
  }
};

// Near field: particle-particle, softened, over list entries [j0, j1) (the caller leaves out the particle
// itself, so coincident particles are treated exactly as in the direct sum).
template <bool Softened>
void list_particles_apply(const InteractionList& l, std::size_t j0, std::size_t j1, double xi, double yi,
                          double zi, const Softening& s, double& ax, double& ay, double& az, double& phi) {
  const double *x = l.px.data(), *y = l.py.data(), *z = l.pz.data(), *m = l.pm.data();
  double sx = 0.0, sy = 0.0, sz = 0.0, sp = 0.0;
#pragma omp simd reduction(+ : sx, sy, sz, sp)
  for (std::size_t j = j0; j < j1; ++j) {
    const double dx = x[j] - xi, dy = y[j] - yi, dz = z[j] - zi;
    const double r2 = dx * dx + dy * dy + dz * dz;
    double fac, pot;
    if constexpr (Softened) {
      pair_softened(r2, s, fac, pot);
    } else {
      pair_newton(r2, fac, pot);
    }
    fac *= m[j];
    sx += fac * dx;
    sy += fac * dy;
    sz += fac * dz;
    sp += m[j] * pot;
  }
  ax += sx;
  ay += sy;
  az += sz;
  phi += sp;
}

// Far field: Newtonian monopole + quadrupole. With d from the field point to the cell's centre of mass,
// phi = -(M/r + dQd/(2 r^5)) and a = M d/r^3 - Q d/r^5 + 5/2 (dQd) d/r^7 (G applied by the caller).
template <bool Quadrupole>
void list_cells_apply(const InteractionList& l, double xi, double yi, double zi, double& ax, double& ay,
                      double& az, double& phi) {
  const std::size_t n = l.cx.size();
  const double *x = l.cx.data(), *y = l.cy.data(), *z = l.cz.data(), *m = l.cm.data();
  const double *q0 = l.q0.data(), *q1 = l.q1.data(), *q2 = l.q2.data(), *q3 = l.q3.data(), *q4 = l.q4.data(),
               *q5 = l.q5.data();
  double sx = 0.0, sy = 0.0, sz = 0.0, sp = 0.0;
#pragma omp simd reduction(+ : sx, sy, sz, sp)
  for (std::size_t j = 0; j < n; ++j) {
    const double dx = x[j] - xi, dy = y[j] - yi, dz = z[j] - zi;
    const double r2 = dx * dx + dy * dy + dz * dz;
    const double rinv = 1.0 / std::sqrt(r2);
    const double rinv2 = rinv * rinv;
    const double rinv3 = rinv * rinv2;
    if constexpr (Quadrupole) {
      const double rinv5 = rinv3 * rinv2;
      const double qx = q0[j] * dx + q1[j] * dy + q2[j] * dz;
      const double qy = q1[j] * dx + q3[j] * dy + q4[j] * dz;
      const double qz = q2[j] * dx + q4[j] * dy + q5[j] * dz;
      const double dqd = dx * qx + dy * qy + dz * qz;
      const double fac = m[j] * rinv3 + 2.5 * dqd * rinv5 * rinv2;
      sx += fac * dx - rinv5 * qx;
      sy += fac * dy - rinv5 * qy;
      sz += fac * dz - rinv5 * qz;
      sp -= m[j] * rinv + 0.5 * dqd * rinv5;
    } else {
      const double fac = m[j] * rinv3;
      sx += fac * dx;
      sy += fac * dy;
      sz += fac * dz;
      sp -= m[j] * rinv;
    }
  }
  ax += sx;
  ay += sy;
  az += sz;
  phi += sp;
}

// Add m (3 d d^T - |d|^2 I) to a traceless quadrupole (xx, xy, xz, yy, yz, zz): a point mass at offset d.
void quad_add_point(double q[6], double m, double dx, double dy, double dz) {
  const double d2 = dx * dx + dy * dy + dz * dz;
  q[0] += m * (3.0 * dx * dx - d2);
  q[1] += m * 3.0 * dx * dy;
  q[2] += m * 3.0 * dx * dz;
  q[3] += m * (3.0 * dy * dy - d2);
  q[4] += m * 3.0 * dy * dz;
  q[5] += m * (3.0 * dz * dz - d2);
}

} // namespace

std::int32_t Tree::node_build(std::int32_t begin, std::int32_t end, int level, const double centre[3],
                              double size) {
  const auto idx = static_cast<std::int32_t>(nodes_.size());
  nodes_.emplace_back();
  {
    Node& nd = nodes_[idx];
    std::copy(centre, centre + 3, nd.centre);
    nd.begin = begin;
    nd.end = end;
    nd.leaf = end - begin <= opt_.leaf_size || level == kMaxLevel;
  }
  double mass = 0.0, com[3] = {0.0, 0.0, 0.0}, quad[6] = {0, 0, 0, 0, 0, 0}, bmax = 0.0;
  if (nodes_[idx].leaf) {
    for (std::int32_t k = begin; k < end; ++k) {
      mass += m_[k];
      com[0] += m_[k] * x_[k];
      com[1] += m_[k] * y_[k];
      com[2] += m_[k] * z_[k];
    }
    if (mass > 0.0) {
      for (double& c : com) c /= mass;
    } else {
      std::copy(centre, centre + 3, com);
    }
    for (std::int32_t k = begin; k < end; ++k) {
      const double dx = x_[k] - com[0], dy = y_[k] - com[1], dz = z_[k] - com[2];
      quad_add_point(quad, m_[k], dx, dy, dz);
      bmax = std::max(bmax, std::sqrt(dx * dx + dy * dy + dz * dz));
    }
  } else {
    // Children: the sorted keys of this cell split by the 3 key bits of the next level.
    const int shift = 3 * (kMaxLevel - 1 - level);
    std::int32_t children[8];
    int nchild = 0;
    std::int32_t cursor = begin;
    for (std::uint64_t oct = 0; oct < 8 && cursor < end; ++oct) {
      const auto stop = std::partition_point(keys_.begin() + cursor, keys_.begin() + end,
                                             [&](std::uint64_t k) { return ((k >> shift) & 7U) <= oct; });
      const auto child_end = static_cast<std::int32_t>(stop - keys_.begin());
      if (child_end == cursor) continue;
      const double q = 0.25 * size;
      const double c[3] = {centre[0] + ((oct >> 2) & 1U ? q : -q), centre[1] + ((oct >> 1) & 1U ? q : -q),
                           centre[2] + (oct & 1U ? q : -q)};
      children[nchild++] = node_build(cursor, child_end, level + 1, c, 0.5 * size);
      cursor = child_end;
    }
    for (int c = 0; c < nchild; ++c) {
      const Node& ch = nodes_[children[c]];
      mass += ch.mass;
      for (int a = 0; a < 3; ++a) com[a] += ch.mass * ch.com[a];
    }
    if (mass > 0.0) {
      for (double& c : com) c /= mass;
    } else {
      std::copy(centre, centre + 3, com);
    }
    // Parallel-axis shift of each child's quadrupole to this cell's centre of mass; bmax is an upper bound.
    for (int c = 0; c < nchild; ++c) {
      const Node& ch = nodes_[children[c]];
      const double dx = ch.com[0] - com[0], dy = ch.com[1] - com[1], dz = ch.com[2] - com[2];
      for (int a = 0; a < 6; ++a) quad[a] += ch.quad[a];
      quad_add_point(quad, ch.mass, dx, dy, dz);
      bmax = std::max(bmax, std::sqrt(dx * dx + dy * dy + dz * dz) + ch.bmax);
    }
  }
  Node& nd = nodes_[idx];
  nd.mass = mass;
  std::copy(com, com + 3, nd.com);
  std::copy(quad, quad + 6, nd.quad);
  const double offset =
      std::sqrt((com[0] - centre[0]) * (com[0] - centre[0]) + (com[1] - centre[1]) * (com[1] - centre[1]) +
                (com[2] - centre[2]) * (com[2] - centre[2]));
  // Barnes-Hut with the centre-of-mass offset (robust for lopsided cells), and never closer than h beyond
  // the farthest particle: every accepted cell's particles are outside the softening length of the group.
  nd.open_radius = std::max(size / opt_.theta + offset, bmax + opt_.softening);
  nd.skip = static_cast<std::int32_t>(nodes_.size());
  nd.bmax = bmax;
  return idx;
}

void Tree::build(const Vec3Array& pos, std::span<const double> mass, const Options& opt) {
  const std::size_t n = pos.size();
  if (mass.size() != n) throw std::invalid_argument("gravity: pos and mass sizes differ");
  if (!(opt.theta > 0.0)) throw std::invalid_argument("gravity: theta must be > 0");
  if (opt.softening < 0.0) throw std::invalid_argument("gravity: negative softening");
  if (opt.leaf_size < 1 || opt.group_size < 1) throw std::invalid_argument("gravity: leaf/group size < 1");
  if (n > static_cast<std::size_t>(std::numeric_limits<std::int32_t>::max()))
    throw std::invalid_argument("gravity: too many particles");
  opt_ = opt;
  nodes_.clear();
  groups_.clear();
  x_.resize(n);
  y_.resize(n);
  z_.resize(n);
  m_.resize(n);
  keys_.resize(n);
  order_.resize(n);
  if (n == 0) return;

  double lo[3], hi[3];
  const std::vector<double>* comp[3] = {&pos.x, &pos.y, &pos.z};
  for (int a = 0; a < 3; ++a) {
    const auto [mn, mx] = std::minmax_element(comp[a]->begin(), comp[a]->end());
    lo[a] = *mn;
    hi[a] = *mx;
  }
  double size = std::max({hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]});
  size = size > 0.0 ? size * (1.0 + 1e-9) : 1.0;
  const double scale = static_cast<double>(1U << kMaxLevel) / size;
  const auto cell_max = static_cast<double>((1U << kMaxLevel) - 1);

  // Morton keys, then sort (key, index) pairs: ties broken by index, so the order is deterministic.
  std::vector<std::pair<std::uint64_t, std::int32_t>> sorted(n);
  for (std::size_t i = 0; i < n; ++i) {
    std::uint64_t key = 0;
    for (int a = 0; a < 3; ++a) {
      const double c = std::clamp(std::floor(((*comp[a])[i] - lo[a]) * scale), 0.0, cell_max);
      key |= morton_spread(static_cast<std::uint64_t>(c)) << (2 - a);
    }
    sorted[i] = {key, static_cast<std::int32_t>(i)};
  }
  std::sort(sorted.begin(), sorted.end());
  for (std::size_t k = 0; k < n; ++k) {
    const auto i = static_cast<std::size_t>(sorted[k].second);
    keys_[k] = sorted[k].first;
    order_[k] = sorted[k].second;
    x_[k] = pos.x[i];
    y_[k] = pos.y[i];
    z_[k] = pos.z[i];
    m_[k] = mass[i];
  }

  nodes_.reserve(2 * n / static_cast<std::size_t>(opt.leaf_size) + 16);
  const double centre[3] = {lo[0] + 0.5 * size, lo[1] + 0.5 * size, lo[2] + 0.5 * size};
  node_build(0, static_cast<std::int32_t>(n), 0, centre, size);

  // Walk groups: the largest cells holding at most group_size particles (or leaves).
  for (std::size_t i = 0; i < nodes_.size();) {
    const Node& nd = nodes_[i];
    if (nd.leaf || nd.end - nd.begin <= opt.group_size) {
      groups_.push_back(static_cast<std::int32_t>(i));
      i = static_cast<std::size_t>(nd.skip);
    } else {
      ++i;
    }
  }
}

double Tree::walk(Vec3Array& acc) {
  const std::size_t n = x_.size();
  acc.resize(n);
  ax_.resize(n);
  ay_.resize(n);
  az_.resize(n);
  phi_.resize(n);
  if (n == 0) return 0.0;
  const bool softened = opt_.softening > 0.0;
  const Softening s(softened ? opt_.softening : 1.0);
  const auto nnodes = static_cast<std::int32_t>(nodes_.size());
  const auto ngroups = static_cast<std::int64_t>(groups_.size());

#pragma omp parallel if (n > 256)
  {
    InteractionList list;
    list.px.reserve(1024);
    list.cx.reserve(1024);
#pragma omp for schedule(dynamic, 4)
    for (std::int64_t g = 0; g < ngroups; ++g) {
      const Node& grp = nodes_[groups_[g]];
      double lo[3] = {x_[grp.begin], y_[grp.begin], z_[grp.begin]};
      double hi[3] = {lo[0], lo[1], lo[2]};
      for (std::int32_t k = grp.begin + 1; k < grp.end; ++k) {
        lo[0] = std::min(lo[0], x_[k]);
        hi[0] = std::max(hi[0], x_[k]);
        lo[1] = std::min(lo[1], y_[k]);
        hi[1] = std::max(hi[1], y_[k]);
        lo[2] = std::min(lo[2], z_[k]);
        hi[2] = std::max(hi[2], z_[k]);
      }
      // Stackless depth-first walk: accept a cell if its centre of mass is beyond its opening radius from
      // every point of the group's bounding box; else enter it (a leaf gives its particles).
      list.clear();
      std::size_t self_offset = 0;
      for (std::int32_t i = 0; i < nnodes;) {
        const Node& nd = nodes_[i];
        double d2 = 0.0;
        for (int a = 0; a < 3; ++a) {
          const double d = std::max({lo[a] - nd.com[a], 0.0, nd.com[a] - hi[a]});
          d2 += d * d;
        }
        if (d2 > nd.open_radius * nd.open_radius) {
          list.cx.push_back(nd.com[0]);
          list.cy.push_back(nd.com[1]);
          list.cz.push_back(nd.com[2]);
          list.cm.push_back(nd.mass);
          list.q0.push_back(nd.quad[0]);
          list.q1.push_back(nd.quad[1]);
          list.q2.push_back(nd.quad[2]);
          list.q3.push_back(nd.quad[3]);
          list.q4.push_back(nd.quad[4]);
          list.q5.push_back(nd.quad[5]);
          i = nd.skip;
        } else if (nd.leaf) {
          // The group's leaves are entered in tree order, so its own particles sit contiguously from here.
          if (nd.begin == grp.begin) self_offset = list.px.size();
          list.px.insert(list.px.end(), x_.begin() + nd.begin, x_.begin() + nd.end);
          list.py.insert(list.py.end(), y_.begin() + nd.begin, y_.begin() + nd.end);
          list.pz.insert(list.pz.end(), z_.begin() + nd.begin, z_.begin() + nd.end);
          list.pm.insert(list.pm.end(), m_.begin() + nd.begin, m_.begin() + nd.end);
          i = nd.skip;
        } else {
          ++i;
        }
      }
      for (std::int32_t k = grp.begin; k < grp.end; ++k) {
        double ax = 0.0, ay = 0.0, az = 0.0, phi = 0.0;
        // Split the near-field list around the particle itself.
        const std::size_t self = self_offset + static_cast<std::size_t>(k - grp.begin);
        const std::size_t nlist = list.px.size();
        if (softened) {
          list_particles_apply<true>(list, 0, self, x_[k], y_[k], z_[k], s, ax, ay, az, phi);
          list_particles_apply<true>(list, self + 1, nlist, x_[k], y_[k], z_[k], s, ax, ay, az, phi);
        } else {
          list_particles_apply<false>(list, 0, self, x_[k], y_[k], z_[k], s, ax, ay, az, phi);
          list_particles_apply<false>(list, self + 1, nlist, x_[k], y_[k], z_[k], s, ax, ay, az, phi);
        }
        if (opt_.quadrupole) {
          list_cells_apply<true>(list, x_[k], y_[k], z_[k], ax, ay, az, phi);
        } else {
          list_cells_apply<false>(list, x_[k], y_[k], z_[k], ax, ay, az, phi);
        }
        ax_[k] = ax;
        ay_[k] = ay;
        az_[k] = az;
        phi_[k] = phi;
      }
    }
  }

  double energy = 0.0;
  for (std::size_t k = 0; k < n; ++k) {
    const auto i = static_cast<std::size_t>(order_[k]);
    acc.x[i] = G * ax_[k];
    acc.y[i] = G * ay_[k];
    acc.z[i] = G * az_[k];
    energy += m_[k] * phi_[k];
  }
  return 0.5 * G * energy;
}

} // namespace rubble::gravity
