#include "solver/io/result_io.hpp"

#include "solver/io/atomic_file.hpp"

#include <cmath>

namespace rubble {

namespace {
// The fragments of 2 or more particles (fragment 0 the LR, 1 the SLR, then by falling mass).
nlohmann::json fragments_json(const Outcome& o) {
  nlohmann::json list = nlohmann::json::array();
  const auto vec = [](const Vec3& v) { return nlohmann::json::array({v.x(), v.y(), v.z()}); };
  for (const auto& f : o.fragments)
    list.push_back({{"mass_kg", f.mass_kg},
                    {"n", f.n},
                    {"position_m", vec(f.position)},
                    {"velocity_mps", vec(f.velocity)},
                    {"spin_period_h", json_number(f.spin_period_h)}});
  return list;
}
} // namespace

nlohmann::json outcome_to_json(const Outcome& o) {
  auto arr = [](const auto& a) { return nlohmann::json(std::vector<double>(a.begin(), a.end())); };
  return {{"M_tot_kg", o.M_tot},
          {"M_LR_kg", o.M_LR},
          {"M_LR_over_M_tot", o.M_LR_over_M_tot},
          {"M_SLR_kg", o.M_SLR},
          {"M_SLR_over_M_tot", o.M_SLR_over_M_tot},
          {"n_fragments", o.n_fragments},
          {"n_LR", o.n_LR},
          {"n_SLR", o.n_SLR},
          {"M_proj_in_LR_kg", o.M_proj_in_LR},
          {"LR_spin_period_h", json_number(o.LR_spin_period_h)},
          {"LR_axis_ratio_b_over_a", o.LR_axis_ratio_b_over_a},
          {"LR_axis_ratio_c_over_a", o.LR_axis_ratio_c_over_a},
          {"bound_iterations", o.bound_iterations},
          {"bound_converged", o.bound_converged},
          {"fragments", fragments_json(o)},
          {"n_single_particles", o.n_single_particles},
          {"provenance",
           {{"lon_bin_edges_deg", arr(o.lon_bin_edges_deg)},
            {"lon_mass_kg", arr(o.lon_mass)},
            {"lon_mass_in_LR_kg", arr(o.lon_mass_in_LR)},
            {"lat_bin_edges_deg", arr(o.lat_bin_edges_deg)},
            {"lat_mass_kg", arr(o.lat_mass)},
            {"lat_mass_in_LR_kg", arr(o.lat_mass_in_LR)}}}};
}

void result_write(const std::filesystem::path& dir, const nlohmann::json& result) {
  file_write_atomic(dir / "result.json", result.dump(2) + "\n");
}

} // namespace rubble
