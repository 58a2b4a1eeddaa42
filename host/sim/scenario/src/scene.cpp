#include "gici/scenario/scene.hpp"

#include <cmath>

namespace gici::scenario {

Result<SceneProfile> scene_profile(std::string_view name) {
  SceneProfile s;
  s.name = std::string(name);
  if (name == "open-sky")
    return s;
  if (name == "tree-lined") {
    s.foliage_elevation_deg = 40.0;
    s.foliage_attenuation_db = 9.0;
    return s;
  }
  if (name == "urban") {
    s.building_height_m = 18.0;
    s.street_width_m = 20.0;
    s.block_length_m = 120.0;
    s.gap_length_m = 15.0;
    s.nlos_probability = 0.4;
    s.nlos_bias_min_m = 5.0;
    s.nlos_bias_max_m = 40.0;
    s.nlos_attenuation_db = 8.0;
    return s;
  }
  if (name == "dense-urban") {
    s.building_height_m = 45.0;
    s.street_width_m = 18.0;
    s.block_length_m = 160.0;
    s.gap_length_m = 10.0;
    s.nlos_probability = 0.6;
    s.nlos_bias_min_m = 10.0;
    s.nlos_bias_max_m = 80.0;
    s.nlos_attenuation_db = 10.0;
    s.foliage_elevation_deg = 25.0;
    s.foliage_attenuation_db = 5.0;
    return s;
  }
  return make_error(Errc::kInvalidArgument,
                    "scene '{}' unknown (open-sky, tree-lined, urban, dense-urban)", name);
}

double wall_elevation_rad(const SceneProfile& scene, double relative_azimuth_rad,
                          double distance_m) noexcept {
  if (scene.building_height_m <= 0.0 || scene.street_width_m <= 0.0)
    return 0.0;
  const double period = scene.block_length_m + scene.gap_length_m;
  if (scene.gap_length_m > 0.0 && period > 0.0 &&
      std::fmod(std::max(0.0, distance_m), period) < scene.gap_length_m)
    return 0.0;
  return std::atan(2.0 * scene.building_height_m * std::abs(std::sin(relative_azimuth_rad)) /
                   scene.street_width_m);
}

bool in_outage(const SceneProfile& scene, double t_s) noexcept {
  for (const auto& [t0, t1] : scene.outages)
    if (t_s >= t0 && t_s <= t1)
      return true;
  return false;
}

}  // namespace gici::scenario
