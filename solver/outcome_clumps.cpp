#include "solver/outcome_clumps.hpp"

#include <algorithm>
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

  auto pair_check = [&](std::int32_t i, std::int32_t j) {
    const double dx = pos.x[j] - pos.x[i], dy = pos.y[j] - pos.y[i], dz = pos.z[j] - pos.z[i];
    const double reach = (1.0 + touch_tolerance) * (radius[i] + radius[j]);
    if (dx * dx + dy * dy + dz * dz < reach * reach) pairs.emplace_back(std::min(i, j), std::max(i, j));
  };

  // Each cell against itself and the 13 neighbours that follow it in lexicographic order: every adjacent
  // cell pair is visited exactly once.
  for (std::size_t c = 0; c < cells.size(); ++c) {
    for (std::size_t a = start[c]; a < start[c + 1]; ++a)
      for (std::size_t b = a + 1; b < start[c + 1]; ++b) pair_check(order[a].second, order[b].second);
    for (int ox = -1; ox <= 1; ++ox)
      for (int oy = -1; oy <= 1; ++oy)
        for (int oz = -1; oz <= 1; ++oz) {
          const Cell nb{cells[c].x + ox, cells[c].y + oy, cells[c].z + oz};
          if (!(cells[c] < nb)) continue;
          const auto it =
              std::lower_bound(cells.begin() + static_cast<std::ptrdiff_t>(c) + 1, cells.end(), nb);
          if (it == cells.end() || *it != nb) continue;
          const std::size_t d = static_cast<std::size_t>(it - cells.begin());
          for (std::size_t a = start[c]; a < start[c + 1]; ++a)
            for (std::size_t b = start[d]; b < start[d + 1]; ++b)
              pair_check(order[a].second, order[b].second);
        }
  }
  std::sort(pairs.begin(), pairs.end()); // deterministic order, independent of the grid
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
