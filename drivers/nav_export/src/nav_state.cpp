#include "gici/nav_export/nav_state.hpp"

#include <algorithm>
#include <cmath>

#include "gici/core/constants.hpp"
#include "gici/core/geodesy.hpp"

namespace gici::nav_export {

const char* to_string(NavStatus status) noexcept {
  switch (status) {
    case NavStatus::kAligning:
      return "aligning";
    case NavStatus::kHeadingPending:
      return "heading-pending";
    case NavStatus::kConverging:
      return "converging";
    case NavStatus::kNavigating:
      return "navigating";
    case NavStatus::kDeadReckoning:
      return "dead-reckoning";
  }
  return "unknown";
}

void set_from_ecef(const Eigen::Vector3d& p_ecef_m, const Eigen::Vector3d& v_ecef_m_s,
                   const Eigen::Matrix3d& r_eb, NavExportState* state) noexcept {
  const Geodetic geo = ecef_to_geodetic(p_ecef_m);
  state->lat_deg = geo.lat_rad * kRadToDeg;
  state->lon_deg = geo.lon_rad * kRadToDeg;
  state->height_m = geo.h_m;
  const Eigen::Matrix3d r_enu_e = rotation_ecef_to_enu(geo);
  Eigen::Matrix3d r_ned_e;
  r_ned_e.row(0) = r_enu_e.row(1);
  r_ned_e.row(1) = r_enu_e.row(0);
  r_ned_e.row(2) = -r_enu_e.row(2);
  const Eigen::Vector3d v_ned = r_ned_e * v_ecef_m_s;
  for (int i = 0; i < 3; ++i)
    state->vel_ned_m_s[static_cast<std::size_t>(i)] = v_ned(i);
  const Eigen::Matrix3d r_nb = r_ned_e * r_eb;
  state->roll_deg = std::atan2(r_nb(2, 1), r_nb(2, 2)) * kRadToDeg;
  state->pitch_deg = -std::asin(std::clamp(r_nb(2, 0), -1.0, 1.0)) * kRadToDeg;
  double yaw = std::atan2(r_nb(1, 0), r_nb(0, 0)) * kRadToDeg;
  if (yaw < 0.0)
    yaw += 360.0;
  if (yaw >= 360.0)
    yaw -= 360.0;
  state->yaw_deg = yaw;
}

}  // namespace gici::nav_export
