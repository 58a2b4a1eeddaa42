// The camera stream of a recording folder: camera.csv, the GPS time of each
// frame's exposure start (the board's trigger pulse to the sensor), one frame
// a line (docs/formats.md):
//   # comments
//   gps_week,gps_tow_s
//   2176,282600.000000
// Times must increase. Errors name the file, the line and the reason.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "gici/core/result.hpp"
#include "gici/core/time.hpp"

namespace gici::replay {

struct CameraSchedule {
  std::string source;
  std::vector<GpsTime> exposure_start;
};

Result<CameraSchedule> load_camera_times(const std::string& path);
// The same from the file's text; `path` names it in errors.
Result<CameraSchedule> parse_camera_times(std::string_view text, const std::string& path);

// Which frames a camera_drop window [from_s, to_s) (seconds from `zero`)
// loses: every one with probability 1, else each with `probability` from a
// generator seeded with `seed` (the same seed loses the same frames).
void mark_lost_frames(const CameraSchedule& schedule, GpsTime zero, double from_s, double to_s,
                      double probability, std::uint64_t seed, std::vector<bool>& lost);

}  // namespace gici::replay
