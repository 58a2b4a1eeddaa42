#include "gici/estimator/gnss/precise_orbit.hpp"

#include <Eigen/Geometry>
#include <array>
#include <cmath>

#include "gici/core/constants.hpp"

namespace gici::gnss {
namespace {

// Julian date of the GPS time epoch (1980-01-06 00:00).
constexpr double kJdGpsEpoch = 2444244.5;
constexpr double kJdJ2000 = 2451545.0;

double wrap_degrees(double deg) noexcept {
  const double w = std::fmod(deg, 360.0);
  return w < 0.0 ? w + 360.0 : w;
}

Status not_found(SatId sat, std::string_view what, const Error& cause) noexcept {
  return make_error(Errc::kNotFound, "{}: {}: {}", sat, what, cause.message());
}

}  // namespace

Eigen::Vector3d sun_position_ecef_m(GpsTime t) noexcept {
  // UT1 ~ UTC; the formula's TT - UT1 difference (~69 s) moves the Sun by
  // 3 arc seconds and is ignored.
  const double utc_s = static_cast<double>(t.ns()) * 1e-9 - static_cast<double>(gps_minus_utc_s(t));
  const double n = kJdGpsEpoch + utc_s / 86400.0 - kJdJ2000;
  const double mean_longitude = wrap_degrees(280.460 + 0.9856474 * n);
  const double mean_anomaly = wrap_degrees(357.528 + 0.9856003 * n) * kDegToRad;
  const double lambda =
      (mean_longitude + 1.915 * std::sin(mean_anomaly) + 0.020 * std::sin(2.0 * mean_anomaly)) *
      kDegToRad;
  const double obliquity = (23.439 - 0.0000004 * n) * kDegToRad;
  const double distance_au =
      1.00014 - 0.01671 * std::cos(mean_anomaly) - 0.00014 * std::cos(2.0 * mean_anomaly);
  const double r = distance_au * kAstronomicalUnit_m;
  const Eigen::Vector3d eci(r * std::cos(lambda), r * std::cos(obliquity) * std::sin(lambda),
                            r * std::sin(obliquity) * std::sin(lambda));
  const double gmst_h = std::fmod(18.697374558 + 24.06570982441908 * n, 24.0);
  const double theta = gmst_h * (kTwoPi / 24.0);
  const double c = std::cos(theta);
  const double s = std::sin(theta);
  return {c * eci.x() + s * eci.y(), -s * eci.x() + c * eci.y(), eci.z()};
}

Result<Eigen::Matrix3d> nominal_yaw_attitude(const Eigen::Vector3d& sat_ecef_m,
                                             const Eigen::Vector3d& sun_ecef_m) noexcept {
  const double r = sat_ecef_m.norm();
  const Eigen::Vector3d to_sun = sun_ecef_m - sat_ecef_m;
  if (!(r > 1.0) || !(to_sun.norm() > 1.0))
    return make_error(Errc::kInvalidArgument, "satellite or Sun position at the Earth's centre");
  const Eigen::Vector3d ez = -sat_ecef_m / r;
  const Eigen::Vector3d ey_raw = ez.cross(to_sun / to_sun.norm());
  const double ny = ey_raw.norm();
  if (!(ny > 1e-9))
    return make_error(Errc::kInvalidArgument, "Sun, satellite and Earth aligned: yaw undefined");
  const Eigen::Vector3d ey = ey_raw / ny;
  const Eigen::Vector3d ex = ey.cross(ez);
  Eigen::Matrix3d m;
  m.col(0) = ex;
  m.col(1) = ey;
  m.col(2) = ez;
  return m;
}

PreciseStates::PreciseStates(const PreciseOrbit& orbit, const PreciseClock* clocks,
                             const AntennaSet* antennas, const EphemerisStore* broadcast,
                             PreciseStatesOptions options) noexcept
    : orbit_(&orbit),
      clocks_(clocks),
      antennas_(antennas),
      broadcast_(broadcast),
      options_(options) {}

Result<SatState> PreciseStates::centre_of_mass_state(SatId sat, GpsTime t) const noexcept {
  auto orbit = orbit_->state(sat, t);
  if (!orbit.ok())
    return orbit.error();
  Result<ClockState> clock = make_error(Errc::kNotFound, "no clock file");
  if (clocks_ != nullptr)
    clock = clocks_->satellite(sat, t);
  if (!clock.ok() && clock.error().code() == Errc::kNotFound)
    clock = orbit_->clock(sat, t);  // the clock file does not hold it: the SP3 clock
  if (!clock.ok())
    return clock.error();
  SatState s;
  s.position_m = orbit->position_m;
  s.velocity_m_s = orbit->velocity_m_s;
  const double relativity_s =
      -2.0 * s.position_m.dot(s.velocity_m_s) / (kSpeedOfLight_m_s * kSpeedOfLight_m_s);
  s.clock_s = clock->bias_s + relativity_s;
  s.clock_drift_s_s = clock->drift_s_s;
  s.variance_m2 = options_.variance_m2;
  return s;
}

Result<Eigen::Vector3d> PreciseStates::antenna_offset_ecef_m(SatId sat, GpsTime t,
                                                             const Eigen::Vector3d& com_ecef_m,
                                                             int band1, int band2) const noexcept {
  return satellite_antenna_offset_ecef_m(antennas_, options_.missing_antenna, sat, t, com_ecef_m,
                                         band1, band2);
}

Result<Eigen::Vector3d> satellite_antenna_offset_ecef_m(const AntennaSet* antennas,
                                                        MissingAntenna missing, SatId sat,
                                                        GpsTime t,
                                                        const Eigen::Vector3d& com_ecef_m,
                                                        int band1, int band2) noexcept {
  const Antenna* antenna = antennas != nullptr ? antennas->satellite(sat, t) : nullptr;
  if (antenna == nullptr) {
    if (missing == MissingAntenna::kNoOffset)
      return Eigen::Vector3d(Eigen::Vector3d::Zero());
    return make_error(Errc::kNotFound, "{}: no satellite antenna in the ANTEX set", sat);
  }
  const auto band_ok = [](int band) { return band >= 1 && band <= 99; };
  if (!band_ok(band1) || (band2 != 0 && !band_ok(band2)))
    return make_error(Errc::kInvalidArgument, "{}: band {}/{} out of range", sat, band1, band2);
  auto pco1 = antenna->pco_m(AntennaFrequency{sat.system, static_cast<std::uint8_t>(band1)});
  if (!pco1.ok())
    return make_error(Errc::kNotFound, "{}: ANTEX entry has no frequency {}{:02d}", sat,
                      rinex_letter(sat.system), band1);
  Eigen::Vector3d body = *pco1;
  if (band2 != 0) {
    auto pco2 = antenna->pco_m(AntennaFrequency{sat.system, static_cast<std::uint8_t>(band2)});
    const Eigen::Vector3d second = pco2.ok() ? *pco2 : *pco1;
    const double f1 = carrier_frequency_hz(sat.system, band1, 0).value_or(0.0);
    const double f2 = carrier_frequency_hz(sat.system, band2, 0).value_or(0.0);
    if (f1 <= 0.0 || f2 <= 0.0 || f1 == f2)
      return make_error(Errc::kInvalidArgument, "{}: no frequency pair for bands {}/{}", sat, band1,
                        band2);
    const double g = f1 * f1 / (f1 * f1 - f2 * f2);
    body = g * body - (g - 1.0) * second;
  }
  auto attitude = nominal_yaw_attitude(com_ecef_m, sun_position_ecef_m(t));
  if (!attitude.ok())
    return attitude.error();
  return Eigen::Vector3d(*attitude * body);
}

Result<SatState> PreciseStates::antenna_state(SatId sat, GpsTime t, int band1,
                                              int band2) const noexcept {
  auto state = centre_of_mass_state(sat, t);
  if (!state.ok())
    return state;
  auto offset = antenna_offset_ecef_m(sat, t, state->position_m, band1, band2);
  if (!offset.ok())
    return offset.error();
  state->position_m += *offset;
  return state;
}

Status PreciseStates::states(const StateRequest& request, StateResult& out) const noexcept {
  out.group_delay1_s = 0.0;
  out.group_delay2_s = 0.0;
  if (request.receptions.empty() || out.states.size() < request.receptions.size())
    return make_error(Errc::kInvalidArgument, "no reception or no room for the states");
  for (std::size_t i = 0; i < request.receptions.size(); ++i) {
    const Reception& rx = request.receptions[i];
    const GpsTime t_tx = rx.time - Duration::from_seconds(rx.pseudorange_m / kSpeedOfLight_m_s);
    auto first = centre_of_mass_state(request.sat, t_tx);
    if (!first.ok())
      return not_found(request.sat, "precise orbit/clock", first.error());
    auto state = antenna_state(request.sat, t_tx - Duration::from_seconds(first->clock_s),
                               request.band1, request.band2);
    if (!state.ok()) {
      if (state.error().code() == Errc::kNotFound || state.error().code() == Errc::kOutOfRange)
        return not_found(request.sat, "precise state", state.error());
      return state.error();
    }
    out.states[i] = *state;
  }
  if (broadcast_ != nullptr && request.sat.system != GnssSystem::kGlonass &&
      request.sat.system != GnssSystem::kSbas) {
    const Reception& rx = request.receptions.front();
    const GpsTime t_tx = rx.time - Duration::from_seconds(rx.pseudorange_m / kSpeedOfLight_m_s);
    if (const KeplerEphemeris* eph =
            broadcast_->select_kepler(request.sat, t_tx, request.galileo)) {
      out.group_delay1_s = broadcast_group_delay_s(*eph, request.band1);
      out.group_delay2_s = request.band2 > 0 ? broadcast_group_delay_s(*eph, request.band2) : 0.0;
    }
  }
  return Status::success();
}

std::optional<int> PreciseStates::glonass_channel(SatId sat) const noexcept {
  if (broadcast_ == nullptr)
    return std::nullopt;
  return broadcast_->glonass_channel(sat);
}

}  // namespace gici::gnss
