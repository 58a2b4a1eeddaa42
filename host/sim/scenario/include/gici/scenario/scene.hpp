// Scene profiles: what the surroundings of the rover do to the signals.
//
// A street canyon has walls of height H on both sides of a street of width W
// (the rover in its middle), in blocks of `block_length_m` separated by open
// crossings of `gap_length_m` (by the distance driven). A satellite at
// azimuth a relative to the heading is behind a wall when its elevation is
// below atan(2 H |sin a| / W): open along the street, highest across it.
// A blocked satellite is received by reflection (NLOS) with probability
// `nlos_probability`, drawn when it becomes blocked and kept while blocked:
// a code and phase excess path uniform in [nlos_bias_min_m, nlos_bias_max_m]
// and C/N0 lower by nlos_attenuation_db; otherwise it is not tracked.
// Foliage (tree-lined streets): satellites below `foliage_elevation_deg` on
// the sides (relative azimuth 30..150 deg either way) lose
// foliage_attenuation_db, varying +-50 % slowly per satellite; signals that
// fall below the tracking threshold are lost. Outages (tunnels,
// underpasses): no signal at all in each [t0, t1] (seconds from the start).
//
//   profile       H (m)  W (m)  block/gap (m)  NLOS p  bias (m)  NLOS dB  foliage
//   open-sky        0      -        -            -        -         -      -
//   tree-lined      0      -        -            -        -         -     < 40 deg, 9 dB
//   urban          18     20      120 / 15      0.4     5 - 40      8      -
//   dense-urban    45     18      160 / 10      0.6    10 - 80     10     < 25 deg, 5 dB
#pragma once

#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "gici/core/result.hpp"

namespace gici::scenario {

struct SceneProfile {
  std::string name = "open-sky";
  double building_height_m = 0.0;  // 0: no canyon
  double street_width_m = 20.0;
  double block_length_m = 100.0;
  double gap_length_m = 0.0;
  double nlos_probability = 0.0;
  double nlos_bias_min_m = 0.0;
  double nlos_bias_max_m = 0.0;
  double nlos_attenuation_db = 0.0;
  double foliage_elevation_deg = 0.0;  // 0: no foliage
  double foliage_attenuation_db = 0.0;
  std::vector<std::pair<double, double>> outages;  // [t0, t1] s from the start
};

// "open-sky", "tree-lined", "urban", "dense-urban"; other names are an error.
Result<SceneProfile> scene_profile(std::string_view name);

// Elevation (rad) of the canyon wall at relative azimuth a (rad); 0 in a
// crossing or without walls.
double wall_elevation_rad(const SceneProfile& scene, double relative_azimuth_rad,
                          double distance_m) noexcept;

bool in_outage(const SceneProfile& scene, double t_s) noexcept;

}  // namespace gici::scenario
