#include "gici/nav_export/nav_nmea.hpp"

#include <cmath>
#include <cstdio>

#include "gici/core/constants.hpp"
#include "gici/core/geodesy.hpp"

namespace gici::nav_export {

Result<std::size_t> encode_hdt(double heading_deg, std::string_view talker,
                               std::span<char> out) noexcept {
  if (!std::isfinite(heading_deg))
    return make_error(Errc::kInvalidArgument, "NMEA HDT: heading is not finite");
  if (talker.size() != 2)
    return make_error(Errc::kInvalidArgument, "NMEA HDT: talker '{}' is not two characters",
                      talker);
  double h = std::fmod(heading_deg, 360.0);
  if (h < 0.0)
    h += 360.0;
  if (std::round(h * 100.0) >= 36000.0)
    h = 0.0;
  char body[32];
  const int n = std::snprintf(body, sizeof(body), "%c%cHDT,%.2f,T", talker[0], talker[1], h);
  if (n <= 0 || static_cast<std::size_t>(n) >= sizeof(body))
    return make_error(Errc::kInternal, "NMEA HDT: formatting failed");
  unsigned checksum = 0;
  for (int i = 0; i < n; ++i)
    checksum ^= static_cast<unsigned char>(body[i]);
  const std::size_t total = static_cast<std::size_t>(n) + 6;  // '$', '*', 2 hex, CR LF
  if (out.size() < total + 1)
    return make_error(Errc::kOverflow, "NMEA HDT: {} characters do not fit in {}", total,
                      out.size());
  const int written = std::snprintf(out.data(), out.size(), "$%s*%02X\r\n", body, checksum & 0xffU);
  if (written != static_cast<int>(total))
    return make_error(Errc::kInternal, "NMEA HDT: formatting failed");
  return total;
}

NavSolution to_nav_solution(const NavExportState& s, SolutionQuality quality) noexcept {
  NavSolution sol;
  sol.time = s.gps_time;
  switch (s.status) {
    case NavStatus::kAligning:
    case NavStatus::kHeadingPending:
      sol.quality = SolutionQuality::kNone;
      break;
    case NavStatus::kDeadReckoning:
      sol.quality = SolutionQuality::kDeadReckoning;
      break;
    case NavStatus::kConverging:
    case NavStatus::kNavigating:
      sol.quality = quality;
      break;
  }
  const Geodetic geo{s.lat_deg * kDegToRad, s.lon_deg * kDegToRad, s.height_m};
  sol.position_ecef_m = geodetic_to_ecef(geo);
  const Eigen::Matrix3d r_enu_e = rotation_ecef_to_enu(geo);
  const Eigen::Vector3d v_enu(s.vel_ned_m_s[1], s.vel_ned_m_s[0], -s.vel_ned_m_s[2]);
  sol.velocity_ecef_m_s = Eigen::Vector3d(r_enu_e.transpose() * v_enu);
  if (s.sigma_valid) {
    const Eigen::Vector3d var_enu(s.pos_sigma_ned_m[1] * s.pos_sigma_ned_m[1],
                                  s.pos_sigma_ned_m[0] * s.pos_sigma_ned_m[0],
                                  s.pos_sigma_ned_m[2] * s.pos_sigma_ned_m[2]);
    sol.position_cov_ecef_m2 = r_enu_e.transpose() * var_enu.asDiagonal() * r_enu_e;
  }
  return sol;
}

Result<std::size_t> encode_nmea(const NavExportState& s, const NmeaExportOptions& options,
                                std::span<char> out) noexcept {
  if (!s.gps_time_valid)
    return make_error(Errc::kUnsupported, "NMEA: sample {} has no GPS time (NMEA carries UTC)",
                      s.sequence);
  const NavSolution sol = to_nav_solution(s, options.quality);
  std::size_t used = 0;
  if (options.gga) {
    auto n = solution::nmea::encode_gga(sol, options.encode, out.subspan(used));
    if (!n)
      return n.error();
    used += *n;
  }
  if (options.rmc) {
    auto n = solution::nmea::encode_rmc(sol, options.encode, out.subspan(used));
    if (!n)
      return n.error();
    used += *n;
  }
  if (options.hdt) {
    auto n = encode_hdt(s.yaw_deg, solution::nmea::talker_for(options.encode.systems_mask),
                        out.subspan(used));
    if (!n)
      return n.error();
    used += *n;
  }
  return used;
}

}  // namespace gici::nav_export
