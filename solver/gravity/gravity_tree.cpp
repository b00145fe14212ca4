// Barnes-Hut octree: Morton-sorted particles, depth-first node array with skip links (stackless walk),
// monopole + traceless quadrupole about each cell's centre of mass, and a group walk (one interaction list
// per group of nearby particles, applied to each of them with vectorised loops).
#include "solver/core/morton.hpp"
#include "solver/core/parallel.hpp"
#include "solver/gravity/gravity.hpp"
#include "solver/gravity/gravity_simd.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <numeric>
#include <omp.h>
#include <stdexcept>

namespace rubble::gravity {
namespace {

constexpr int kMaxLevel = kMortonBits; // the levels one Morton key can split
constexpr std::int32_t kLeafAsParticles = 2;

// Interaction list of one group in float, structure-of-arrays, coordinates relative to the group's centre
// (gravity_simd.hpp). A view on scratch storage of fixed capacity (all particles, all nodes, the largest
// group's sinks) kept by the Tree per thread, so that appending is a plain store and repeated walks neither
// allocate nor page-fault.
struct InteractionList {
  static std::size_t storage_size(std::size_t particles, std::size_t cells, std::size_t sinks) {
    return 4 * particles + 10 * cells + 3 * sinks;
  }
  float *px, *py, *pz, *pm;                               // particles (near field)
  float *cx, *cy, *cz, *cm, *q0, *q1, *q2, *q3, *q4, *q5; // cells (far field)
  float *sx, *sy, *sz;                                    // the group's particles (sinks), padded
  std::size_t np = 0, nc = 0;
  double origin[3] = {0.0, 0.0, 0.0};
  InteractionList(float* storage, std::size_t particles, std::size_t cells, std::size_t sinks) {
    for (auto* a : {&px, &py, &pz, &pm}) {
      *a = storage;
      storage += particles;
    }
    for (auto* a : {&cx, &cy, &cz, &cm, &q0, &q1, &q2, &q3, &q4, &q5}) {
      *a = storage;
      storage += cells;
    }
    for (auto* a : {&sx, &sy, &sz}) {
      *a = storage;
      storage += sinks;
    }
  }
  void clear(const double centre[3]) {
    np = nc = 0;
    std::copy(centre, centre + 3, origin);
  }
  // A cell: centre of mass (double, from the walk record) and mass + quadrupole (float, 8 per node).
  void cell_add(const double com[3], const float* mq) {
    cx[nc] = static_cast<float>(com[0] - origin[0]);
    cy[nc] = static_cast<float>(com[1] - origin[1]);
    cz[nc] = static_cast<float>(com[2] - origin[2]);
    cm[nc] = mq[0];
    q0[nc] = mq[1];
    q1[nc] = mq[2];
    q2[nc] = mq[3];
    q3[nc] = mq[4];
    q4[nc] = mq[5];
    q5[nc] = mq[6];
    ++nc;
  }
  // Particles [b, e) of the tree-ordered arrays (one long loop per run of adjacent leaves: it vectorises).
  void particles_add(const double* x, const double* y, const double* z, const float* m, std::int32_t b,
                     std::int32_t e) {
    const auto n = static_cast<std::size_t>(e - b);
    float *lx = px + np, *ly = py + np, *lz = pz + np, *lm = pm + np;
    const double ox = origin[0], oy = origin[1], oz = origin[2];
    for (std::size_t k = 0; k < n; ++k) {
      lx[k] = static_cast<float>(x[b + k] - ox);
      ly[k] = static_cast<float>(y[b + k] - oy);
      lz[k] = static_cast<float>(z[b + k] - oz);
      lm[k] = m[b + k];
    }
    np += n;
  }
  // The group's particles [b, e) as sinks, converted exactly as particles_add does (so that a particle meets
  // itself at r = 0), padded with copies of the last one.
  std::size_t sinks_set(const double* x, const double* y, const double* z, std::int32_t b, std::int32_t e) {
    const auto n = static_cast<std::size_t>(e - b);
    const std::size_t padded = (n + simd::kSinkPad - 1) / simd::kSinkPad * simd::kSinkPad;
    for (std::size_t i = 0; i < padded; ++i) {
      const std::size_t k = static_cast<std::size_t>(b) + std::min(i, n - 1);
      sx[i] = static_cast<float>(x[k] - origin[0]);
      sy[i] = static_cast<float>(y[k] - origin[1]);
      sz[i] = static_cast<float>(z[k] - origin[2]);
    }
    return n;
  }
};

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

// The walk's view of the tree: one block of children per internal node (the children of node i are i + 1,
// then each one's skip until i's skip) and one block holding the root.
void Tree::blocks_build() {
  const auto nnodes = static_cast<std::int32_t>(nodes_.size());
  std::vector<std::int32_t> block_of(nodes_.size(), -1);
  std::int32_t nblocks = 0;
  for (std::int32_t i = 0; i < nnodes; ++i)
    if (!nodes_[i].leaf) block_of[i] = nblocks++;
  root_block_ = nblocks;
  blocks_.assign(static_cast<std::size_t>(nblocks) + 1, simd::ChildBlock{});
  const auto lane_set = [&](simd::ChildBlock& b, int k, std::int32_t c) {
    const Node& ch = nodes_[c];
    const double reach = ch.bmax + opt_.softening;
    const std::int32_t count = ch.end - ch.begin;
    b.x[k] = ch.com[0];
    b.y[k] = ch.com[1];
    b.z[k] = ch.com[2];
    b.open2[k] = ch.open_radius * ch.open_radius;
    b.reach2[k] = reach * reach;
    b.leaf_count[k] = ch.leaf ? static_cast<double>(count) : 0.0;
    b.node[k] = c;
    b.block[k] = block_of[c];
    const auto bit = static_cast<std::uint8_t>(1U << k);
    if (!(ch.leaf && count <= kLeafAsParticles)) b.multipole_bits |= bit;
    if (ch.leaf)
      b.leaf_bits |= bit;
    else
      b.internal_bits |= bit;
  };
  for (simd::ChildBlock& b : blocks_) {
    for (int k = 0; k < simd::kFanout; ++k) {
      b.open2[k] = -1.0; // an unused lane is far and records nothing
      b.reach2[k] = -1.0;
    }
  }
  for (std::int32_t i = 0; i < nnodes; ++i) {
    if (nodes_[i].leaf) continue;
    simd::ChildBlock& b = blocks_[static_cast<std::size_t>(block_of[i])];
    int k = 0;
    for (std::int32_t c = i + 1; c < nodes_[i].skip; c = nodes_[c].skip) lane_set(b, k++, c);
  }
  lane_set(blocks_[static_cast<std::size_t>(root_block_)], 0, 0);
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

  // Morton keys over the bounding cube, then (key, index) pairs sorted: ties broken by index, so the order is
  // deterministic. The sort starts from the last build's order (nearly sorted when particles moved little).
  const MortonCube cube = morton_cube(pos);
  const double* lo = cube.lo;
  const double size = cube.size;
  std::vector<MortonEntry>& sorted = sorted_;
  morton_resort(pos, cube, sorted);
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

  blocks_build();
  // What a cell and a particle give an interaction list in float (gravity_simd.hpp).
  cell_mq_.resize(8 * nodes_.size());
  for (std::size_t i = 0; i < nodes_.size(); ++i) {
    float* mq = &cell_mq_[8 * i];
    mq[0] = static_cast<float>(nodes_[i].mass);
    for (int a = 0; a < 6; ++a) mq[1 + a] = static_cast<float>(nodes_[i].quad[a]);
    mq[7] = 0.0f;
  }
  mf_.resize(n);
  for (std::size_t k = 0; k < n; ++k) mf_[k] = static_cast<float>(m_[k]);

  // Walk groups: the largest cells holding at most group_size particles (or leaves). Merging runs of small
  // adjacent cells into fuller groups was measured: their larger boxes cost more list entries (pairs/p 836 ->
  // 1134 at N = 11000) than the fuller sink lanes and fewer walks saved (no faster).
  for (std::size_t i = 0; i < nodes_.size();) {
    const Node& nd = nodes_[i];
    if (nd.leaf || nd.end - nd.begin <= opt.group_size) {
      groups_.emplace_back(nd.begin, nd.end);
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
  const auto h = static_cast<float>(opt_.softening);
  const auto nnodes = static_cast<std::int32_t>(nodes_.size());
  const auto ngroups = static_cast<std::int64_t>(groups_.size());
  std::size_t group_max = 0;
  for (const auto& [begin, end] : groups_)
    group_max = std::max(group_max, static_cast<std::size_t>(end - begin));
  const std::size_t sink_capacity = group_max + simd::kSinkPad;

  const bool parallel = n >= kParallelMinParticles;
  const std::size_t threads = parallel ? static_cast<std::size_t>(omp_get_max_threads()) : 1;
  if (scratch_.size() < threads) scratch_.resize(threads);
  if (walk_scratch_.size() < threads) walk_scratch_.resize(threads);
  for (std::size_t t = 0; t < threads; ++t) {
    scratch_[t].resize(InteractionList::storage_size(n, nodes_.size(), sink_capacity));
    walk_scratch_[t].resize(2 * (nodes_.size() + simd::kFanout) + blocks_.size() + simd::kFanout);
  }
  std::int64_t near = 0, far = 0, spline = 0;
#pragma omp parallel if (parallel) reduction(+ : near, far, spline)
  {
    const auto thread = static_cast<std::size_t>(omp_get_thread_num());
    InteractionList list(scratch_[thread].data(), n, nodes_.size(), sink_capacity);
    std::int32_t* walk_ids = walk_scratch_[thread].data(); // accepted cells, entered leaves, stack
#pragma omp for schedule(dynamic, 4)
    for (std::int64_t g = 0; g < ngroups; ++g) {
      const auto [grp_begin, grp_end] = groups_[static_cast<std::size_t>(g)];
      double lo[3] = {x_[grp_begin], y_[grp_begin], z_[grp_begin]};
      double hi[3] = {lo[0], lo[1], lo[2]};
      for (std::int32_t k = grp_begin + 1; k < grp_end; ++k) {
        lo[0] = std::min(lo[0], x_[k]);
        hi[0] = std::max(hi[0], x_[k]);
        lo[1] = std::min(lo[1], y_[k]);
        hi[1] = std::max(hi[1], y_[k]);
        lo[2] = std::min(lo[2], z_[k]);
        hi[2] = std::max(hi[2], z_[k]);
      }
      const double centre[3] = {0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1]), 0.5 * (lo[2] + hi[2])};
      // Accept a cell if its centre of mass is beyond its opening radius from every point of the group's
      // bounding box; else enter it (a leaf gives its particles). Far leaves of one or two particles come as
      // leaves too: their exact pairs cost no more than a cell. The eight children of a node are tested at
      // once (simd::group_walk); the lists are filled from the node indices it records.
      list.clear(centre);
      std::int32_t* cells = walk_ids;
      std::int32_t* leaves = cells + nnodes + simd::kFanout;
      std::int32_t* stack = leaves + nnodes + simd::kFanout;
      const simd::WalkResult found =
          simd::group_walk(blocks_.data(), root_block_, lo, hi, cells, leaves, stack);
      for (std::int32_t c = 0; c < found.ncell; ++c) {
        const auto i = static_cast<std::size_t>(cells[c]);
        list.cell_add(nodes_[i].com, &cell_mq_[8 * i]);
      }
      // The group's own particles are among the leaves (each meets itself at r = 0: no force). Leaves
      // adjacent in tree order are copied as one range.
      std::int32_t run_begin = 0, run_end = 0;
      for (std::int32_t l = 0; l < found.nleaf; ++l) {
        const Node& leaf = nodes_[static_cast<std::size_t>(leaves[l])];
        if (leaf.begin != run_end) {
          list.particles_add(x_.data(), y_.data(), z_.data(), mf_.data(), run_begin, run_end);
          run_begin = leaf.begin;
        }
        run_end = leaf.end;
      }
      list.particles_add(x_.data(), y_.data(), z_.data(), mf_.data(), run_begin, run_end);
      auto candidates = static_cast<std::int64_t>(found.spline_candidates);
      if (!softened) candidates = 0;
      const std::size_t ns = list.sinks_set(x_.data(), y_.data(), z_.data(), grp_begin, grp_end);
      const auto members = static_cast<std::int64_t>(ns);
      near += (static_cast<std::int64_t>(list.np) - 1) * members;
      far += static_cast<std::int64_t>(list.nc) * members;
      spline += (candidates - 1) * members;
      const auto b = static_cast<std::size_t>(grp_begin);
      std::fill_n(ax_.begin() + grp_begin, ns, 0.0);
      std::fill_n(ay_.begin() + grp_begin, ns, 0.0);
      std::fill_n(az_.begin() + grp_begin, ns, 0.0);
      std::fill_n(phi_.begin() + grp_begin, ns, 0.0);
      const simd::Sinks sinks{list.sx,        list.sy,        list.sz,        ns,
                              ax_.data() + b, ay_.data() + b, az_.data() + b, phi_.data() + b};
      simd::near_field(sinks, {list.px, list.py, list.pz, list.pm, list.np}, h);
      simd::far_field(
          sinks,
          {list.cx, list.cy, list.cz, list.cm, list.q0, list.q1, list.q2, list.q3, list.q4, list.q5, list.nc},
          opt_.quadrupole);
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
