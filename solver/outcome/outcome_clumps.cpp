#include "solver/outcome/outcome_clumps.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <string>

namespace rubble {
namespace {

struct Cell {
  std::int64_t x, y, z;
  auto operator<=>(const Cell&) const = default;
};

// Union-find with path halving and union by size.
class DisjointSets {
public:
  explicit DisjointSets(std::size_t n) : parent_(n), size_(n, 1) {
    std::iota(parent_.begin(), parent_.end(), 0);
  }
  std::int32_t find(std::int32_t i) {
    while (parent_[i] != i) {
      parent_[i] = parent_[parent_[i]];
      i = parent_[i];
    }
    return i;
  }
  void unite(std::int32_t a, std::int32_t b) {
    a = find(a);
    b = find(b);
    if (a == b) return;
    if (size_[a] < size_[b]) std::swap(a, b);
    parent_[b] = a;
    size_[a] += size_[b];
  }

private:
  std::vector<std::int32_t> parent_;
  std::vector<std::int32_t> size_;
};

} // namespace

std::vector<ParticlePair> touching_pairs_find(const Vec3Array& pos, const std::vector<double>& radius,
                                              double touch_tolerance) {
  const std::size_t n = radius.size();
  if (pos.size() != n) throw std::invalid_argument("touching_pairs_find: positions and radii differ in size");
  std::vector<ParticlePair> pairs;
  double r_max = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    if (!std::isfinite(radius[i]) || !std::isfinite(pos.x[i]) || !std::isfinite(pos.y[i]) ||
        !std::isfinite(pos.z[i]))
      throw std::invalid_argument("touching_pairs_find: non-finite position or radius at particle " +
                                  std::to_string(i));
    r_max = std::max(r_max, radius[i]);
  }
  if (n < 2 || r_max <= 0.0) return pairs;

  // Any touching pair lies in the same or adjacent cells when the side is the largest touching distance.
  const double h = 2.0 * (1.0 + touch_tolerance) * r_max;
  const double inv_h = 1.0 / h;
  // Cell indices must fit an int64 exactly; 1e15 cells per axis is far beyond any physical scene.
  constexpr double kMaxCell = 1e15;
  std::vector<std::pair<Cell, std::int32_t>> order(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double cx = std::floor(pos.x[i] * inv_h), cy = std::floor(pos.y[i] * inv_h),
                 cz = std::floor(pos.z[i] * inv_h);
    if (std::abs(cx) > kMaxCell || std::abs(cy) > kMaxCell || std::abs(cz) > kMaxCell)
      throw std::invalid_argument("touching_pairs_find: particle " + std::to_string(i) +
                                  " is too far from the origin for the contact grid");
    order[i] = {
        Cell{static_cast<std::int64_t>(cx), static_cast<std::int64_t>(cy), static_cast<std::int64_t>(cz)},
        static_cast<std::int32_t>(i)};
  }
  std::sort(order.begin(), order.end());

  // Occupied cells as [begin, end) ranges into `order`.
  std::vector<Cell> cells;
  std::vector<std::size_t> start;
  for (std::size_t k = 0; k < n; ++k) {
    if (k == 0 || order[k].first != order[k - 1].first) {
      cells.push_back(order[k].first);
      start.push_back(k);
    }
  }
  start.push_back(n);

  // Positions and radii in cell order, so the inner loops read memory in sequence.
  std::vector<double> sx(n), sy(n), sz(n), sr(n);
  for (std::size_t k = 0; k < n; ++k) {
    const std::int32_t i = order[k].second;
    sx[k] = pos.x[i];
    sy[k] = pos.y[i];
    sz[k] = pos.z[i];
    sr[k] = radius[i];
  }
  const double reach_factor = 1.0 + touch_tolerance;
  auto range_check = [&](std::size_t a0, std::size_t a1, std::size_t b0, std::size_t b1, bool same) {
    for (std::size_t a = a0; a < a1; ++a)
      for (std::size_t b = same ? a + 1 : b0; b < b1; ++b) {
        const double dx = sx[b] - sx[a], dy = sy[b] - sy[a], dz = sz[b] - sz[a];
        const double reach = reach_factor * (sr[a] + sr[b]);
        if (dx * dx + dy * dy + dz * dz < reach * reach) {
          const std::int32_t i = order[a].second, j = order[b].second;
          pairs.emplace_back(std::min(i, j), std::max(i, j));
        }
      }
  };

  // Each cell against itself and the 13 adjacent cells that follow it in (x, y, z) order: the next cell of
  // its own row and three cells (z - 1 .. z + 1) in each of the rows (x, y + 1), (x + 1, y - 1 .. y + 1).
  // A row's cells are contiguous in the sorted list, and the start of the wanted range only moves forward
  // as the cell advances, so one cursor per row offset replaces binary searches: O(cells) in total.
  constexpr std::array<std::array<int, 2>, 4> kRowOffsets{{{0, 1}, {1, -1}, {1, 0}, {1, 1}}};
  std::array<std::size_t, 4> cursor{};
  const std::size_t n_cells = cells.size();
  for (std::size_t c = 0; c < n_cells; ++c) {
    const Cell& cc = cells[c];
    range_check(start[c], start[c + 1], start[c], start[c + 1], true);
    if (c + 1 < n_cells && cells[c + 1] == Cell{cc.x, cc.y, cc.z + 1})
      range_check(start[c], start[c + 1], start[c + 1], start[c + 2], false);
    for (std::size_t r = 0; r < kRowOffsets.size(); ++r) {
      const std::int64_t rx = cc.x + kRowOffsets[r][0], ry = cc.y + kRowOffsets[r][1];
      const Cell first{rx, ry, cc.z - 1};
      std::size_t& k = cursor[r];
      while (k < n_cells && cells[k] < first) ++k;
      for (std::size_t d = k; d < n_cells && cells[d].x == rx && cells[d].y == ry && cells[d].z <= cc.z + 1;
           ++d)
        range_check(start[c], start[c + 1], start[d], start[d + 1], false);
    }
  }
  return pairs;
}

int Clumps::heaviest() const {
  // Clumps are numbered by lowest particle index, so the first maximum wins ties as documented.
  int best = -1;
  for (int c = 0; c < count(); ++c)
    if (best < 0 || mass[c] > mass[best]) best = c;
  return best;
}

Clumps clumps_label(const std::vector<ParticlePair>& pairs, const std::vector<double>& mass,
                    const std::vector<std::uint8_t>& mask) {
  const std::size_t n = mass.size();
  DisjointSets sets(n);
  for (const auto& [i, j] : pairs)
    if (mask[i] && mask[j]) sets.unite(i, j);

  Clumps clumps;
  clumps.label.assign(n, -1);
  std::vector<std::int32_t> root_label(n, -1);
  for (std::size_t i = 0; i < n; ++i) {
    if (!mask[i]) continue;
    const std::int32_t root = sets.find(static_cast<std::int32_t>(i));
    if (root_label[root] < 0) {
      root_label[root] = clumps.count();
      clumps.mass.push_back(0.0);
    }
    clumps.label[i] = root_label[root];
    clumps.mass[root_label[root]] += mass[i];
  }
  return clumps;
}

} // namespace rubble
