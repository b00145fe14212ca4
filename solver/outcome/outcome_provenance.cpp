#include "solver/outcome/outcome_provenance.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

namespace rubble {

TargetOrigins target_origins_compute(const Vec3Array& pos, double approach_azimuth_rad) {
  constexpr double deg = 180.0 / std::numbers::pi;
  TargetOrigins o;
  o.longitude_deg.resize(pos.size());
  o.latitude_deg.resize(pos.size());
  for (std::size_t i = 0; i < pos.size(); ++i) {
    const double r = std::sqrt(pos.x[i] * pos.x[i] + pos.y[i] * pos.y[i] + pos.z[i] * pos.z[i]);
    // remainder() wraps into [-pi, pi] without a branch per turn.
    o.longitude_deg[i] =
        std::remainder(std::atan2(pos.y[i], pos.x[i]) - approach_azimuth_rad, 2.0 * std::numbers::pi) * deg;
    o.latitude_deg[i] = r > 0.0 ? std::asin(std::clamp(pos.z[i] / r, -1.0, 1.0)) * deg : 0.0;
  }
  return o;
}

void outcome_provenance_fill(const Particles& p, const TargetOrigins& origins, Outcome& out) {
  out.lon_mass.fill(0.0);
  out.lon_mass_in_LR.fill(0.0);
  out.lat_mass.fill(0.0);
  out.lat_mass_in_LR.fill(0.0);
  for (int k = 0; k <= kLongitudeBins; ++k) out.lon_bin_edges_deg[k] = -180.0 + 360.0 * k / kLongitudeBins;

  struct Entry {
    double abs_lat;
    std::size_t index;
  };
  std::vector<Entry> target;
  const std::size_t n_origins = std::min(origins.longitude_deg.size(), origins.latitude_deg.size());
  double M_t = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (p.body[i] != static_cast<std::int32_t>(Body::Target)) continue;
    const std::int32_t o = p.origin[i];
    if (o < 0 || static_cast<std::size_t>(o) >= n_origins)
      throw std::invalid_argument("outcome: target particle " + std::to_string(i) + " has origin " +
                                  std::to_string(o) + ", outside the " + std::to_string(n_origins) +
                                  " target origins");
    const double lon = origins.longitude_deg[o];
    const int bin = std::clamp(static_cast<int>(std::floor((lon + 180.0) / (360.0 / kLongitudeBins))), 0,
                               kLongitudeBins - 1);
    out.lon_mass[bin] += p.mass[i];
    if (out.in_LR[i]) out.lon_mass_in_LR[bin] += p.mass[i];
    target.push_back({std::abs(origins.latitude_deg[o]), i});
    M_t += p.mass[i];
  }

  std::sort(target.begin(), target.end(), [](const Entry& a, const Entry& b) {
    return a.abs_lat != b.abs_lat ? a.abs_lat < b.abs_lat : a.index < b.index;
  });
  out.lat_bin_edges_deg.fill(90.0);
  out.lat_bin_edges_deg[0] = 0.0;
  double before = 0.0; // target mass before the current particle in |latitude| order
  int prev_bin = 0;
  for (std::size_t k = 0; k < target.size(); ++k) {
    const std::size_t i = target[k].index;
    // M_t > 0 whenever there are target particles of positive mass; massless ones all go to bin 0.
    const int bin =
        M_t > 0.0 ? std::min(kLatitudeBins - 1, static_cast<int>(std::floor(kLatitudeBins * before / M_t)))
                  : 0;
    // Every edge between the previous particle's bin and this one sits between the two particles.
    for (int e = prev_bin + 1; e <= bin; ++e)
      out.lat_bin_edges_deg[e] = k > 0 ? 0.5 * (target[k - 1].abs_lat + target[k].abs_lat) : 0.0;
    prev_bin = bin;
    out.lat_mass[bin] += p.mass[i];
    if (out.in_LR[i]) out.lat_mass_in_LR[bin] += p.mass[i];
    before += p.mass[i];
  }
}

} // namespace rubble
