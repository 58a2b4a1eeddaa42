// The navigation state the IMU-rate export writes (binary record, CAN frames,
// NMEA): what an estimator's propagated state becomes at one IMU sample.
// Plain numbers, trivially copyable; conversions from an ECEF state here.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>

#include "gici/core/time.hpp"

namespace gici::nav_export {

// Numbered as gici::ins::LcStatus (loose_coupling.hpp).
enum class NavStatus : std::uint8_t {
  kAligning = 0,
  kHeadingPending = 1,
  kConverging = 2,
  kNavigating = 3,
  kDeadReckoning = 4,
};
inline constexpr std::uint8_t kNavStatusMax = 4;
// The largest GPS week the decoders accept: nanoseconds since the GPS epoch
// (GpsTime) overflow 64 bits past week 15250 (year 2272).
inline constexpr std::int32_t kMaxGpsWeek = 15000;
const char* to_string(NavStatus status) noexcept;

struct NavExportState {
  std::uint32_t sequence = 0;      // one per exported sample, wraps
  std::int64_t board_time_ns = 0;  // board clock of the IMU sample
  bool gps_time_valid = false;
  GpsTime gps_time;  // of the sample, when valid
  NavStatus status = NavStatus::kAligning;
  bool sigma_valid = false;  // the sigmas below are filled
  // Position of the output point (IMU plus the configured lever arm), WGS 84.
  double lat_deg = 0.0;
  double lon_deg = 0.0;
  double height_m = 0.0;  // ellipsoidal
  std::array<double, 3> vel_ned_m_s{};
  // Body (forward-right-down) to local NED, z-y-x Euler angles; yaw in [0, 360).
  double roll_deg = 0.0;
  double pitch_deg = 0.0;
  double yaw_deg = 0.0;
  std::array<double, 3> pos_sigma_ned_m{};
  std::array<double, 3> vel_sigma_ned_m_s{};
  std::array<double, 3> att_sigma_deg{};  // roll, pitch, yaw
  double since_gnss_s = 0.0;              // from the newest GNSS-constrained state
};

// Fills position, velocity and attitude from an ECEF position, ECEF velocity
// and the body -> ECEF rotation.
void set_from_ecef(const Eigen::Vector3d& p_ecef_m, const Eigen::Vector3d& v_ecef_m_s,
                   const Eigen::Matrix3d& r_eb, NavExportState* state) noexcept;

}  // namespace gici::nav_export
