#include "solver/contact/neighbours.hpp"

#include "solver/core/parallel.hpp"

#include <algorithm>
#include <cmath>
#include <omp.h>

namespace rubble {
namespace {

// Cell coordinates packed into 21 bits each (offset so negatives fit): +-1e6 cells of ~2 r cover any
// debris field a collision produces; coordinates beyond are clamped (still correct, only slower).
constexpr std::int64_t kCellOffset = 1 << 20;
constexpr std::int64_t kCellMax = (1 << 21) - 1;

std::uint64_t cell_key(std::int64_t cx, std::int64_t cy, std::int64_t cz) {
  auto pack = [](std::int64_t c) {
    return static_cast<std::uint64_t>(std::clamp<std::int64_t>(c + kCellOffset, 0, kCellMax));
  };
  return (pack(cx) << 42) | (pack(cy) << 21) | pack(cz);
}

struct CellGrid {
  double size = 1.0;
  std::vector<std::uint64_t> keys; // unique cell keys, ascending
  std::vector<std::int32_t> start; // first slot of each cell in `order`, size keys + 1
  std::vector<std::int32_t> order; // particle indices sorted by cell
  std::vector<std::int64_t> cx, cy, cz;

  void build(const Particles& p, double cell_size, std::span<const std::uint8_t> skip) {
    const std::size_t n = p.size();
    size = cell_size;
    cx.resize(n);
    cy.resize(n);
    cz.resize(n);
    std::vector<std::pair<std::uint64_t, std::int32_t>> sorted;
    sorted.reserve(n);
    for (std::size_t i = 0; i < n; ++i) {
      cx[i] = static_cast<std::int64_t>(std::floor(p.pos.x[i] / size));
      cy[i] = static_cast<std::int64_t>(std::floor(p.pos.y[i] / size));
      cz[i] = static_cast<std::int64_t>(std::floor(p.pos.z[i] / size));
      if (skip.empty() || !skip[i])
        sorted.push_back({cell_key(cx[i], cy[i], cz[i]), static_cast<std::int32_t>(i)});
    }
    std::sort(sorted.begin(), sorted.end());
    keys.clear();
    start.clear();
    const std::size_t m = sorted.size();
    order.resize(m);
    for (std::size_t s = 0; s < m; ++s) {
      order[s] = sorted[s].second;
      if (s == 0 || sorted[s].first != sorted[s - 1].first) {
        keys.push_back(sorted[s].first);
        start.push_back(static_cast<std::int32_t>(s));
      }
    }
    start.push_back(static_cast<std::int32_t>(m));
  }

  // Slot range [first, last) of a cell, empty if absent.
  std::pair<std::int32_t, std::int32_t> cell_range(std::uint64_t key) const {
    auto it = std::lower_bound(keys.begin(), keys.end(), key);
    if (it == keys.end() || *it != key) return {0, 0};
    const auto c = it - keys.begin();
    return {start[c], start[c + 1]};
  }
};

// Copies history of pairs present in both the old and the new list (rows are sorted by partner).
void history_carry(const NeighbourList& old_nl, NeighbourList& nl, std::size_t n) {
  const bool have_old = old_nl.row_start.size() == n + 1;
  const std::size_t pairs = nl.partner.size();
  if (nl.keep_tangential) {
    nl.history.tangential.resize(pairs);
    nl.history.tangential_live.assign(pairs, 0);
  }
  if (nl.keep_rolling) nl.history.rolling.resize(pairs);
  if (nl.keep_twisting) nl.history.twisting.assign(pairs, 0.0);
  if (!have_old) return;
#pragma omp parallel for schedule(static) num_threads(threads_for(n))
  for (std::size_t i = 0; i < n; ++i) {
    std::int32_t a = old_nl.row_start[i];
    const std::int32_t a_end = old_nl.row_start[i + 1];
    for (std::int32_t k = nl.row_start[i]; k < nl.row_start[i + 1]; ++k) {
      while (a < a_end && old_nl.partner[a] < nl.partner[k]) ++a;
      if (a == a_end) break;
      if (old_nl.partner[a] != nl.partner[k]) continue;
      if (nl.keep_tangential) {
        nl.history.tangential.set(k, old_nl.history.tangential.get(a));
        nl.history.tangential_live[k] = a < static_cast<std::int32_t>(old_nl.history.tangential_live.size())
                                            ? old_nl.history.tangential_live[a]
                                            : 1;
      }
      if (nl.keep_rolling) nl.history.rolling.set(k, old_nl.history.rolling.get(a));
      if (nl.keep_twisting) nl.history.twisting[k] = old_nl.history.twisting[a];
    }
  }
}

} // namespace

void neighbours_build(NeighbourList& nl, const Particles& p, std::span<const std::uint8_t> skip) {
  const std::size_t n = p.size();
  double r_max = 0.0;
  for (double r : p.radius) r_max = std::max(r_max, r);
  const double reach = 2.0 * r_max + nl.skin;
  CellGrid grid;
  grid.build(p, reach, skip);

  // Each thread fills the rows of a contiguous block of particles; blocks are concatenated in order, so the
  // list (and everything computed from it) does not depend on scheduling.
  const int threads = threads_for(n);
  std::vector<std::vector<std::int32_t>> block_partner(threads), block_count(threads);
#pragma omp parallel num_threads(threads)
  {
    const int t = omp_get_thread_num();
    const std::size_t lo = n * t / threads, hi = n * (t + 1) / threads;
    auto& partners = block_partner[t];
    auto& counts = block_count[t];
    counts.reserve(hi - lo);
    std::vector<std::int32_t> row;
    for (std::size_t i = lo; i < hi; ++i) {
      row.clear();
      if (!skip.empty() && skip[i]) {
        counts.push_back(0);
        continue;
      }
      const double xi = p.pos.x[i], yi = p.pos.y[i], zi = p.pos.z[i], ri = p.radius[i];
      for (int dx = -1; dx <= 1; ++dx)
        for (int dy = -1; dy <= 1; ++dy)
          for (int dz = -1; dz <= 1; ++dz) {
            const auto [first, last] =
                grid.cell_range(cell_key(grid.cx[i] + dx, grid.cy[i] + dy, grid.cz[i] + dz));
            for (std::int32_t s = first; s < last; ++s) {
              const std::int32_t j = grid.order[s];
              if (j <= static_cast<std::int32_t>(i)) continue;
              const double ex = p.pos.x[j] - xi, ey = p.pos.y[j] - yi, ez = p.pos.z[j] - zi;
              const double cut = ri + p.radius[j] + nl.skin;
              if (ex * ex + ey * ey + ez * ez < cut * cut) row.push_back(j);
            }
          }
      std::sort(row.begin(), row.end());
      counts.push_back(static_cast<std::int32_t>(row.size()));
      partners.insert(partners.end(), row.begin(), row.end());
    }
  }

  NeighbourList old_nl;
  std::swap(old_nl.row_start, nl.row_start);
  std::swap(old_nl.partner, nl.partner);
  std::swap(old_nl.history, nl.history);
  nl.row_start.resize(n + 1);
  nl.row_start[0] = 0;
  std::size_t i = 0;
  for (int t = 0; t < threads; ++t) {
    for (std::int32_t c : block_count[t]) {
      nl.row_start[i + 1] = nl.row_start[i] + c;
      ++i;
    }
    nl.partner.insert(nl.partner.end(), block_partner[t].begin(), block_partner[t].end());
  }
  history_carry(old_nl, nl, n);
  nl.built_at = p.pos;
  ++nl.builds;
}

} // namespace rubble
