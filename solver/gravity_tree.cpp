// Barnes-Hut octree: Morton-sorted particles, depth-first node array with skip links (stackless walk),
// monopole + traceless quadrupole about each cell's centre of mass, and a group walk (one interaction list
// per group of nearby particles, applied to each of them with vectorised loops).
#include "solver/gravity.hpp"
#include "solver/gravity_kernel.hpp"
#include "solver/parallel.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <numeric>
#include <omp.h>
#include <stdexcept>

namespace rubble::gravity {
namespace {

constexpr int kMaxLevel = 21; // 21 bits per axis in a 63-bit Morton key
constexpr std::int32_t kLeafAsParticles = 2;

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

// Interaction list of one group, structure-of-arrays so the per-particle loops vectorise. A view on scratch
// storage of fixed capacity (all particles, all nodes) kept by the Tree per thread, so that appending is a
// plain store and repeated walks neither allocate nor page-fault.
struct InteractionList {
  static std::size_t storage_size(std::size_t particles, std::size_t cells) {
    return 8 * particles + 10 * cells;
  }
  // Particles: spline candidates (may be within h of the group) from the front; surely-Newtonian ones
  // collected separately and appended after them before use.
  double *px, *py, *pz, *pm, *nx, *ny, *nz, *nm;
  double *cx, *cy, *cz, *cm, *q0, *q1, *q2, *q3, *q4, *q5; // cells (far field)
  std::size_t np = 0, nn = 0, nc = 0;
  InteractionList(double* storage, std::size_t particles, std::size_t cells) {
    for (auto* a : {&px, &py, &pz, &pm, &nx, &ny, &nz, &nm}) {
      *a = storage;
      storage += particles;
    }
    for (auto* a : {&cx, &cy, &cz, &cm, &q0, &q1, &q2, &q3, &q4, &q5}) {
      *a = storage;
      storage += cells;
    }
  }
  void clear() { np = nn = nc = 0; }
  void cell_add(const Tree::Node& nd) {
    cx[nc] = nd.com[0];
    cy[nc] = nd.com[1];
    cz[nc] = nd.com[2];
    cm[nc] = nd.mass;
    q0[nc] = nd.quad[0];
    q1[nc] = nd.quad[1];
    q2[nc] = nd.quad[2];
    q3[nc] = nd.quad[3];
    q4[nc] = nd.quad[4];
    q5[nc] = nd.quad[5];
    ++nc;
  }
  // Particles [b, e) of the tree-ordered arrays, to the spline or to the Newtonian part.
  void particles_add(const double* x, const double* y, const double* z, const double* m, std::int32_t b,
                     std::int32_t e, bool newton) {
    double *lx = newton ? nx : px, *ly = newton ? ny : py, *lz = newton ? nz : pz, *lm = newton ? nm : pm;
    std::size_t& count = newton ? nn : np;
    for (std::int32_t k = b; k < e; ++k, ++count) {
      lx[count] = x[k];
      ly[count] = y[k];
      lz[count] = z[k];
      lm[count] = m[k];
    }
  }
  // One near-field list: the spline candidates, then the Newtonian particles.
  void particles_merge() {
    std::copy_n(nx, nn, px + np);
    std::copy_n(ny, nn, py + np);
    std::copy_n(nz, nn, pz + np);
    std::copy_n(nm, nn, pm + np);
  }
};

// Far field: Newtonian monopole + quadrupole. With d from the field point to the cell's centre of mass,
// phi = -(M/r + dQd/(2 r^5)) and a = M d/r^3 - Q d/r^5 + 5/2 (dQd) d/r^7 (G applied by the caller).
template <bool Quadrupole>
void list_cells_apply(const InteractionList& l, double xi, double yi, double zi, double& ax, double& ay,
                      double& az, double& phi) {
  const std::size_t n = l.nc;
  const double *x = l.cx, *y = l.cy, *z = l.cz, *m = l.cm;
  const double *q0 = l.q0, *q1 = l.q1, *q2 = l.q2, *q3 = l.q3, *q4 = l.q4, *q5 = l.q5;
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

  walk_nodes_.resize(nodes_.size());
  for (std::size_t i = 0; i < nodes_.size(); ++i) {
    const Node& nd = nodes_[i];
    const double reach = nd.bmax + opt.softening;
    walk_nodes_[i] = {{nd.com[0], nd.com[1], nd.com[2]},
                      nd.open_radius * nd.open_radius,
                      reach * reach,
                      nd.skip,
                      nd.begin,
                      nd.end,
                      (nd.leaf ? kWalkLeaf : 0) |
                          (nd.leaf && nd.end - nd.begin <= kLeafAsParticles ? 0 : kWalkMultipole)};
  }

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

  const bool parallel = n >= kParallelMinParticles;
  const std::size_t threads = parallel ? static_cast<std::size_t>(omp_get_max_threads()) : 1;
  if (scratch_.size() < threads) scratch_.resize(threads);
  for (std::size_t t = 0; t < threads; ++t)
    scratch_[t].resize(InteractionList::storage_size(n, nodes_.size()));
  std::int64_t near = 0, far = 0, spline = 0;
#pragma omp parallel if (parallel) reduction(+ : near, far, spline)
  {
    InteractionList list(scratch_[static_cast<std::size_t>(omp_get_thread_num())].data(), n, nodes_.size());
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
        const WalkNode& wn = walk_nodes_[i];
        const double dx = std::max(std::max(lo[0] - wn.com[0], wn.com[0] - hi[0]), 0.0);
        const double dy = std::max(std::max(lo[1] - wn.com[1], wn.com[1] - hi[1]), 0.0);
        const double dz = std::max(std::max(lo[2] - wn.com[2], wn.com[2] - hi[2]), 0.0);
        const double d2 = dx * dx + dy * dy + dz * dz;
        const bool far = d2 > wn.open2;
        const bool leaf = (wn.flags & kWalkLeaf) != 0;
        if (far && (wn.flags & kWalkMultipole)) {
          list.cell_add(nodes_[i]);
          i = wn.skip;
        } else if (leaf) {
          // Far leaves of one or two particles come here too: their exact pairs cost no more than a cell.
          // Leaves whose every particle is beyond h of the group skip the spline (the common case).
          // The group's leaves are entered in tree order, so its own particles sit contiguously from here.
          if (wn.begin == grp.begin) self_offset = list.np;
          list.particles_add(x_.data(), y_.data(), z_.data(), m_.data(), wn.begin, wn.end,
                             softened && d2 > wn.reach2);
          i = wn.skip;
        } else {
          ++i;
        }
      }
      spline += static_cast<std::int64_t>(list.np - 1) * (grp.end - grp.begin);
      // Surely-Newtonian particles go after the spline candidates: one loop per particle covers both, and
      // the spline pass (limited to the index range of pairs closer than h) stays within the first part.
      list.particles_merge();
      const std::size_t nlist = list.np + list.nn;
      near += static_cast<std::int64_t>(nlist - 1) * (grp.end - grp.begin);
      far += static_cast<std::int64_t>(list.nc) * (grp.end - grp.begin);
      for (std::int32_t k = grp.begin; k < grp.end; ++k) {
        double ax = 0.0, ay = 0.0, az = 0.0, phi = 0.0;
        // Split the near-field list around the particle itself.
        const std::size_t self = self_offset + static_cast<std::size_t>(k - grp.begin);
        const double *px = list.px, *py = list.py, *pz = list.pz, *pm = list.pm;
        if (softened) {
          near_field_accumulate<true>(px, py, pz, pm, 0, self, x_[k], y_[k], z_[k], s, ax, ay, az, phi);
          near_field_accumulate<true>(px, py, pz, pm, self + 1, nlist, x_[k], y_[k], z_[k], s, ax, ay, az,
                                      phi);
        } else {
          near_field_accumulate<false>(px, py, pz, pm, 0, self, x_[k], y_[k], z_[k], s, ax, ay, az, phi);
          near_field_accumulate<false>(px, py, pz, pm, self + 1, nlist, x_[k], y_[k], z_[k], s, ax, ay, az,
                                       phi);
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

  stats_ = {near, far, spline};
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
