// The gici IMU CSV (docs/formats.md, "gici IMU CSV"): what gici-sim writes
// and any logger can produce. Lines starting with '#' are comments; an
// optional title line starts with "gps_week"; then one sample per line:
//   gps_week,gps_tow_s,ax,ay,az,gx,gy,gz
// GPS week (0..9999), GPS seconds of week [0, 604800), specific force in
// m/s^2 and angular rate in rad/s, body frame FRD (forward-right-down).
// LF or CRLF line ends. Times must increase strictly.
//
// Errors (the first bad line ends the read) name "file:line" and the
// reason: wrong field count, a field that is not a finite number, week or
// time of week out of range, a value beyond +-2000 m/s^2 or +-100 rad/s,
// time not increasing; a file without samples is an error too.
#pragma once

#include <array>
#include <string>
#include <string_view>
#include <vector>

#include "gici/core/result.hpp"
#include "gici/core/time.hpp"

namespace gici::imu_log {

struct GiciImuRecord {
  GpsTime time;
  std::array<double, 3> accel_m_s2{};
  std::array<double, 3> gyro_rad_s{};
};

struct GiciImuCsv {
  std::vector<GiciImuRecord> samples;
  std::vector<std::string> comments;  // the '#' lines, without the '#'
};

Result<GiciImuCsv> parse_gici_imu_csv(std::string_view text, std::string_view source);
Result<GiciImuCsv> read_gici_imu_csv(const std::string& path);

}  // namespace gici::imu_log
