// PPP models: see ppp_models.hpp for the sources, conventions and accuracy.
#include "gici/estimator/gnss/ppp_models.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "gici/core/constants.hpp"
#include "gici/core/geodesy.hpp"

namespace gici::gnss {
namespace {

constexpr double kJdGpsEpoch = 2444244.5;   // 1980-01-06 00:00
constexpr double kJdUnixEpoch = 2440587.5;  // 1970-01-01 00:00
constexpr double kJdJ2000 = 2451545.0;
constexpr double kDaysPerCentury = 36525.0;
constexpr double kArcsecToRad = kDegToRad / 3600.0;

double ns_to_days(std::int64_t ns) noexcept {
  const std::int64_t days = detail::floor_div(ns, kNsPerDay);
  const std::int64_t rest = ns - days * kNsPerDay;
  return static_cast<double>(days) + static_cast<double>(rest) / static_cast<double>(kNsPerDay);
}

double wrap_two_pi(double a) noexcept {
  a = std::fmod(a, kTwoPi);
  return a < 0.0 ? a + kTwoPi : a;
}

// Mean obliquity of the ecliptic of date (IAU 1980), rad.
double mean_obliquity_rad(double t) noexcept {
  return (23.43929111 - 46.8150 / 3600.0 * t) * kDegToRad;
}

Eigen::Vector3d ecliptic_to_equatorial(const EclipticPosition& p, double t) noexcept {
  const double cb = std::cos(p.latitude_rad);
  const Eigen::Vector3d ecl(p.distance_m * cb * std::cos(p.longitude_rad),
                            p.distance_m * cb * std::sin(p.longitude_rad),
                            p.distance_m * std::sin(p.latitude_rad));
  const double eps = mean_obliquity_rad(t);
  const double ce = std::cos(eps);
  const double se = std::sin(eps);
  return Eigen::Vector3d(ecl.x(), ce * ecl.y() - se * ecl.z(), se * ecl.y() + ce * ecl.z());
}

// Rotation from the mean equator and equinox of date to ECEF (GMST about z).
Eigen::Vector3d mod_to_ecef(const Eigen::Vector3d& v, GpsTime t) noexcept {
  const double theta = gmst_rad(julian_date_utc(t));
  const double c = std::cos(theta);
  const double s = std::sin(theta);
  return Eigen::Vector3d(c * v.x() + s * v.y(), -s * v.x() + c * v.y(), v.z());
}

}  // namespace

double julian_date_gpst(GpsTime t) noexcept {
  return kJdGpsEpoch + ns_to_days(t.ns());
}

double julian_date_tt(GpsTime t) noexcept {
  return julian_date_gpst(t) + kTtMinusGpst_s / static_cast<double>(kSecondsPerDay);
}

double julian_date_utc(GpsTime t) noexcept {
  return kJdUnixEpoch + ns_to_days(UtcTime::from_gps(t).ns());
}

double julian_centuries_tt(GpsTime t) noexcept {
  return (julian_date_tt(t) - kJdJ2000) / kDaysPerCentury;
}

double gmst_rad(double jd_ut1) noexcept {
  // Split the day count so the large linear term keeps its precision.
  const double d = jd_ut1 - kJdJ2000;
  const double t = d / kDaysPerCentury;
  const double whole = std::floor(d);
  const double frac = d - whole;
  // 360.98564736629 d = 360 whole + 360 frac + 0.98564736629 d; 360 whole adds nothing.
  double deg =
      280.46061837 + 360.0 * frac + 0.98564736629 * d + (0.000387933 - t / 38710000.0) * t * t;
  deg = std::fmod(deg, 360.0);
  return wrap_two_pi(deg * kDegToRad);
}

EclipticPosition sun_ecliptic(double t) noexcept {
  // Meeus, "Astronomical Algorithms" ch. 25 (low accuracy, 0.01 deg): mean
  // longitude and anomaly of date, equation of the centre, orbit eccentricity.
  const double l0 = 280.46646 + (36000.76983 + 0.0003032 * t) * t;
  const double m_deg = 357.52911 + (35999.05029 - 0.0001537 * t) * t;
  const double e = 0.016708634 - (0.000042037 + 0.0000001267 * t) * t;
  const double m = m_deg * kDegToRad;
  const double c = (1.914602 - (0.004817 + 0.000014 * t) * t) * std::sin(m) +
                   (0.019993 - 0.000101 * t) * std::sin(2.0 * m) + 0.000289 * std::sin(3.0 * m);
  const double nu = (m_deg + c) * kDegToRad;
  EclipticPosition p;
  p.longitude_rad = wrap_two_pi((l0 + c) * kDegToRad);
  p.latitude_rad = 0.0;
  p.distance_m = 1.000001018 * (1.0 - e * e) / (1.0 + e * std::cos(nu)) * kAstronomicalUnit_m;
  return p;
}

EclipticPosition moon_ecliptic(double t) noexcept {
  // Montenbruck & Gill eq. 3.47 (mean longitude without the -1.3972 T term:
  // the mean equinox of date).
  const double l0 = (218.31617 + 481267.88088 * t) * kDegToRad;
  const double l = (134.96292 + 477198.86753 * t) * kDegToRad;
  const double lp = (357.52543 + 35999.04944 * t) * kDegToRad;
  const double f = (93.27283 + 483202.01873 * t) * kDegToRad;
  const double d = (297.85027 + 445267.11135 * t) * kDegToRad;
  const double dlon =
      22640.0 * std::sin(l) + 769.0 * std::sin(2.0 * l) - 4586.0 * std::sin(l - 2.0 * d) +
      2370.0 * std::sin(2.0 * d) - 668.0 * std::sin(lp) - 412.0 * std::sin(2.0 * f) -
      212.0 * std::sin(2.0 * l - 2.0 * d) - 206.0 * std::sin(l + lp - 2.0 * d) +
      192.0 * std::sin(l + 2.0 * d) - 165.0 * std::sin(lp - 2.0 * d) + 148.0 * std::sin(l - lp) -
      125.0 * std::sin(d) - 110.0 * std::sin(l + lp) - 55.0 * std::sin(2.0 * f - 2.0 * d);
  const double lon = l0 + dlon * kArcsecToRad;
  const double lat =
      (18520.0 * std::sin(f + lon - l0 +
                          (412.0 * std::sin(2.0 * f) + 541.0 * std::sin(lp)) * kArcsecToRad) -
       526.0 * std::sin(f - 2.0 * d) + 44.0 * std::sin(l + f - 2.0 * d) -
       31.0 * std::sin(-l + f - 2.0 * d) - 25.0 * std::sin(-2.0 * l + f) -
       23.0 * std::sin(lp + f - 2.0 * d) + 21.0 * std::sin(-l + f) +
       11.0 * std::sin(-lp + f - 2.0 * d)) *
      kArcsecToRad;
  const double r_km = 385000.0 - 20905.0 * std::cos(l) - 3699.0 * std::cos(2.0 * d - l) -
                      2956.0 * std::cos(2.0 * d) - 570.0 * std::cos(2.0 * l) +
                      246.0 * std::cos(2.0 * l - 2.0 * d) - 205.0 * std::cos(lp - 2.0 * d) -
                      171.0 * std::cos(l + 2.0 * d) - 152.0 * std::cos(l + lp - 2.0 * d);
  EclipticPosition p;
  p.longitude_rad = wrap_two_pi(lon);
  p.latitude_rad = lat;
  p.distance_m = r_km * 1e3;
  return p;
}

Eigen::Vector3d sun_position_mod_m(double t) noexcept {
  return ecliptic_to_equatorial(sun_ecliptic(t), t);
}

Eigen::Vector3d moon_position_mod_m(double t) noexcept {
  return ecliptic_to_equatorial(moon_ecliptic(t), t);
}

SunMoon sun_moon_ecef(GpsTime t) noexcept {
  const double tc = julian_centuries_tt(t);
  SunMoon sm;
  sm.sun_m = mod_to_ecef(sun_position_mod_m(tc), t);
  sm.moon_m = mod_to_ecef(moon_position_mod_m(tc), t);
  return sm;
}

Eigen::Vector3d solid_tide_displacement_m(const Eigen::Vector3d& station,
                                          const Eigen::Vector3d& sun,
                                          const Eigen::Vector3d& moon) noexcept {
  const double r = station.norm();
  if (!(r > 0.0) || !(sun.norm() > 0.0) || !(moon.norm() > 0.0))
    return Eigen::Vector3d::Zero();
  const Eigen::Vector3d rhat = station / r;
  // Latitude dependence of the degree-2 numbers (IERS 2010 eq. 7.2, geocentric latitude).
  const double sin_phi = rhat.z();
  const double p2 = 0.5 * (3.0 * sin_phi * sin_phi - 1.0);
  const double h2 = 0.6078 - 0.0006 * p2;
  const double l2 = 0.0847 + 0.0002 * p2;
  constexpr double h3 = 0.292;
  constexpr double l3 = 0.015;

  Eigen::Vector3d dx = Eigen::Vector3d::Zero();
  const auto body = [&](const Eigen::Vector3d& pos, double mass_ratio) {
    const double rj = pos.norm();
    const Eigen::Vector3d rjhat = pos / rj;
    const double c = rjhat.dot(rhat);
    const Eigen::Vector3d tangential = rjhat - c * rhat;
    const double re_over_rj = kIersEarthRadius_m / rj;
    // Degree 2 (IERS 2010 eq. 7.5).
    const double f2 = mass_ratio * kIersEarthRadius_m * re_over_rj * re_over_rj * re_over_rj;
    dx += f2 * (h2 * rhat * (1.5 * c * c - 0.5) + 3.0 * l2 * c * tangential);
    // Degree 3 (IERS 2010 eq. 7.6).
    const double f3 = f2 * re_over_rj;
    dx += f3 * (h3 * rhat * (2.5 * c * c * c - 1.5 * c) + l3 * (7.5 * c * c - 1.5) * tangential);
  };
  body(sun, kIersMassRatioSun);
  body(moon, kIersMassRatioMoon);
  return dx;
}

Eigen::Vector3d solid_tide_displacement_m(const Eigen::Vector3d& station_ecef_m,
                                          GpsTime t) noexcept {
  const SunMoon sm = sun_moon_ecef(t);
  return solid_tide_displacement_m(station_ecef_m, sm.sun_m, sm.moon_m);
}

SatelliteAxes nominal_yaw_axes(const Eigen::Vector3d& sat, const Eigen::Vector3d& sun) noexcept {
  SatelliteAxes a;
  const double r = sat.norm();
  if (!(r > 0.0))
    return a;
  a.z = -sat / r;
  const Eigen::Vector3d to_sun = sun - sat;
  Eigen::Vector3d y = a.z.cross(to_sun.normalized());
  const double ny = y.norm();
  if (!(ny > 1e-12)) {
    // Sun on the z axis: any y perpendicular to z is a valid nominal attitude.
    y = a.z.cross(std::abs(a.z.z()) < 0.9 ? Eigen::Vector3d::UnitZ() : Eigen::Vector3d::UnitX());
  }
  a.y = y.normalized();
  a.x = a.y.cross(a.z);
  return a;
}

double phase_windup_cycles(const Eigen::Vector3d& k, const Eigen::Vector3d& xs,
                           const Eigen::Vector3d& ys, const Eigen::Vector3d& xr,
                           const Eigen::Vector3d& yr, WindUpState& state) noexcept {
  const Eigen::Vector3d ds = xs - k * k.dot(xs) - k.cross(ys);
  const Eigen::Vector3d dr = xr - k * k.dot(xr) + k.cross(yr);
  const double norm = ds.norm() * dr.norm();
  double frac = 0.0;
  if (norm > 0.0) {
    const double cosine = std::clamp(ds.dot(dr) / norm, -1.0, 1.0);
    const double sign = k.dot(ds.cross(dr)) < 0.0 ? -1.0 : 1.0;
    frac = sign * std::acos(cosine) / kTwoPi;  // [-0.5, 0.5]
  }
  if (!state.initialized) {
    if (frac <= -0.5)
      frac += 1.0;
    state.cycles = frac;
    state.initialized = true;
    return frac;
  }
  state.cycles = frac + std::round(state.cycles - frac);
  return state.cycles;
}

double phase_windup_cycles(const Eigen::Vector3d& sat_ecef_m, const Eigen::Vector3d& sun_ecef_m,
                           const Eigen::Vector3d& rx_ecef_m, WindUpState& state,
                           double antenna_azimuth_rad) noexcept {
  const SatelliteAxes sa = nominal_yaw_axes(sat_ecef_m, sun_ecef_m);
  const Geodetic rx = ecef_to_geodetic(rx_ecef_m);
  const Eigen::Matrix3d r_enu_ecef = rotation_ecef_to_enu(rx);
  const Eigen::Vector3d east = r_enu_ecef.row(0).transpose();
  const Eigen::Vector3d north = r_enu_ecef.row(1).transpose();
  const double ca = std::cos(antenna_azimuth_rad);
  const double sa_ = std::sin(antenna_azimuth_rad);
  const Eigen::Vector3d xr = ca * north + sa_ * east;
  const Eigen::Vector3d yr = sa_ * north - ca * east;
  const Eigen::Vector3d k = (rx_ecef_m - sat_ecef_m).normalized();
  return phase_windup_cycles(k, sa.x, sa.y, xr, yr, state);
}

double relativistic_clock_correction_s(const Eigen::Vector3d& sat_pos_m,
                                       const Eigen::Vector3d& sat_vel_m_s) noexcept {
  return -2.0 * sat_pos_m.dot(sat_vel_m_s) / (kSpeedOfLight_m_s * kSpeedOfLight_m_s);
}

double shapiro_delay_m(const Eigen::Vector3d& sat_ecef_m,
                       const Eigen::Vector3d& rx_ecef_m) noexcept {
  const double rs = sat_ecef_m.norm();
  const double rr = rx_ecef_m.norm();
  const double rho = (sat_ecef_m - rx_ecef_m).norm();
  const double den = rs + rr - rho;
  if (!(den > 0.0))
    return 0.0;
  return 2.0 * kIersGmEarth_m3_s2 / (kSpeedOfLight_m_s * kSpeedOfLight_m_s) *
         std::log((rs + rr + rho) / den);
}

bool in_earth_shadow(const Eigen::Vector3d& sat_ecef_m,
                     const Eigen::Vector3d& sun_ecef_m) noexcept {
  const double ns = sun_ecef_m.norm();
  if (!(ns > 0.0))
    return false;
  const Eigen::Vector3d s = sun_ecef_m / ns;
  const double along = sat_ecef_m.dot(s);
  if (along >= 0.0)
    return false;
  return (sat_ecef_m - along * s).norm() < kIersEarthRadius_m;
}

EclipsePhase eclipse_phase(const Eigen::Vector3d& sat_ecef_m, const Eigen::Vector3d& sun_ecef_m,
                           GpsTime t, EclipseState& state, Duration after_shadow) noexcept {
  if (in_earth_shadow(sat_ecef_m, sun_ecef_m)) {
    state.was_in_shadow = true;
    state.shadow_exit = t;  // the latest shadowed epoch; the exit is at or after it
    return EclipsePhase::kShadow;
  }
  if (state.was_in_shadow && t - state.shadow_exit < after_shadow)
    return EclipsePhase::kAfterShadow;
  return EclipsePhase::kSunlit;
}

}  // namespace gici::gnss
