// Geophysical and signal models for precise point positioning (PPP).
//
// These effects cancel in RTK double differences but not in undifferenced
// PPP observations:
//
//   Sun and Moon: low-precision analytic ephemerides, the Sun of Meeus,
//     "Astronomical Algorithms" (2nd ed., 1998) ch. 25 (low accuracy), the Moon
//     of Montenbruck & Gill, "Satellite Orbits" (2000) eq. 3.47-3.48 (without
//     its -1.3972 T precession term), both referred to the mean equator and
//     equinox of date (mean obliquity of IAU 1980), rotated to ECEF with the Greenwich mean
//     sidereal time (IAU 1982 in the form of Meeus, "Astronomical Algorithms"
//     eq. 12.4), UT1 taken as UTC. Nutation (<= 17"), polar motion (< 1") and
//     UT1-UTC (< 0.9 s, 14") are left out. Accuracy: Sun ~0.01 deg in direction
//     and 1e-5 in distance, Moon ~0.1 deg and ~0.1 % (500 km) in distance
//     (Meeus 47.a: 0.005 deg, 51 km):
//     enough for tides (a 0.1 deg error moves the tide by < 1 mm), eclipse
//     and yaw.
//   Solid earth tide: IERS Conventions 2010 section 7.1.1, step 1 in phase:
//     degree 2 (h2 = 0.6078, l2 = 0.0847 with the latitude dependence h2' =
//     -0.0006, l2' = 0.0002) and degree 3 (h3 = 0.292, l3 = 0.015) for Sun
//     and Moon. Conventional tide free, as the IERS (the permanent tide is
//     not removed, ITRF positions are tide free). Left out: the out-of-phase
//     and l(1) step 1 terms (< 1 mm) and the step 2 frequency corrections
//     (diurnal band, dominated by K1, and long period): the full model of the
//     IERS routine differs by 5.5 to 7.8 mm on its three test cases.
//   Phase wind-up: Wu et al. (1993), "Effects of antenna orientation on GPS
//     carrier phase", with the satellite body axes of the nominal yaw
//     attitude (z to the Earth's centre, y = z x sun direction) and the
//     receiver antenna axes x = north, y = west (z = up) of the local frame,
//     optionally rotated by an antenna azimuth. Unwrapped across epochs with
//     a caller-owned WindUpState per satellite.
//   Relativity: the periodic clock term -2 r.v / c^2 (IS-GPS-200 20.3.3.3.3.1
//     in vector form; broadcast_orbit.cpp already adds its Kepler form
//     F e sqrt(A) sin E to SatState::clock_s of every Kepler ephemeris, so
//     this is for precise (SP3/clock) products, whose clocks do not contain
//     it) and the Shapiro path delay 2 GM/c^2 ln((rs + rr + rho)/(rs + rr - rho)).
//   Eclipse: cylindrical Earth shadow (radius 6378.1366 km, no penumbra; the
//     conical umbra differs by ~1 min per eclipse for GNSS orbits), and a
//     caller-set window after the shadow exit (yaw manoeuvres of e.g. GPS
//     Block IIA last up to ~30 min) for exclusion or down-weighting.
//
// Left out (not in this file): ocean loading, pole tide, atmospheric loading,
// antenna phase centre offsets and variations (drivers/products ANTEX reader).
//
// Every function is allocation-free and safe on real-time paths.
#pragma once

#include <Eigen/Core>

#include "gici/core/time.hpp"
#include "gici/estimator/gnss/precise_orbit.hpp"  // kAstronomicalUnit_m

namespace gici::gnss {

// IERS Conventions 2010 table 1.1 / chapter 7 values used by the models.
inline constexpr double kIersEarthRadius_m = 6378136.6;
inline constexpr double kIersGmEarth_m3_s2 = 3.986004418e14;
inline constexpr double kIersMassRatioSun = 332946.0482;    // GM_sun / GM_earth
inline constexpr double kIersMassRatioMoon = 0.0123000371;  // GM_moon / GM_earth
// TT - TAI = 32.184 s and TAI - GPST = 19 s (both exact by definition).
inline constexpr double kTtMinusGpst_s = 51.184;

// ---------------------------------------------------------------------------
// Time arguments
// ---------------------------------------------------------------------------
// Julian date (days) in the GPS time scale, in TT and in UTC (UTC through the
// leap second table of core/time.hpp).
double julian_date_gpst(GpsTime t) noexcept;
double julian_date_tt(GpsTime t) noexcept;
double julian_date_utc(GpsTime t) noexcept;
// Julian centuries of TT since J2000.0 (JD 2451545.0 TT).
double julian_centuries_tt(GpsTime t) noexcept;

// Greenwich mean sidereal time (rad, 0..2pi) at a Julian date of UT1 (IAU 1982
// GMST, Meeus eq. 12.4).
double gmst_rad(double jd_ut1) noexcept;

// ---------------------------------------------------------------------------
// Sun and Moon
// ---------------------------------------------------------------------------
// Geocentric position (m) in the mean equator and equinox of date at T
// (Julian centuries of TT since J2000).
Eigen::Vector3d sun_position_mod_m(double t_tt_centuries) noexcept;
Eigen::Vector3d moon_position_mod_m(double t_tt_centuries) noexcept;

// Ecliptic longitude, latitude (rad, mean equinox of date) and distance (m)
// of the models above, before the rotation to the equator.
struct EclipticPosition {
  double longitude_rad = 0.0;
  double latitude_rad = 0.0;
  double distance_m = 0.0;
};
EclipticPosition sun_ecliptic(double t_tt_centuries) noexcept;
EclipticPosition moon_ecliptic(double t_tt_centuries) noexcept;

// Geocentric ECEF positions (m) of the Sun and the Moon at a GPS time.
// (precise_orbit.hpp has its own sun_position_ecef_m(), the Astronomical
// Almanac formula used for the antenna offsets; the two agree to ~0.01 deg.)
struct SunMoon {
  Eigen::Vector3d sun_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d moon_m = Eigen::Vector3d::Zero();
};
SunMoon sun_moon_ecef(GpsTime t) noexcept;

// ---------------------------------------------------------------------------
// Solid earth tide
// ---------------------------------------------------------------------------
// Displacement (m, ECEF) of a station (ECEF, m) for given geocentric ECEF Sun
// and Moon positions (m). A zero station position gives a zero displacement.
Eigen::Vector3d solid_tide_displacement_m(const Eigen::Vector3d& station_ecef_m,
                                          const Eigen::Vector3d& sun_ecef_m,
                                          const Eigen::Vector3d& moon_ecef_m) noexcept;
// The same with the Sun and Moon of this file at time t.
Eigen::Vector3d solid_tide_displacement_m(const Eigen::Vector3d& station_ecef_m,
                                          GpsTime t) noexcept;

// ---------------------------------------------------------------------------
// Phase wind-up
// ---------------------------------------------------------------------------
// Per satellite/receiver pair, caller-owned. Reset it (= WindUpState{}) after
// a loss of lock is handled by a new ambiguity.
struct WindUpState {
  double cycles = 0.0;  // last unwrapped value
  bool initialized = false;
};

// Nominal-yaw body axes of a satellite (ECEF unit vectors): z to the Earth's
// centre, y = unit(z x e_sun), x = y x z (x towards the Sun's half plane).
struct SatelliteAxes {
  Eigen::Vector3d x = Eigen::Vector3d::UnitX();
  Eigen::Vector3d y = Eigen::Vector3d::UnitY();
  Eigen::Vector3d z = Eigen::Vector3d::UnitZ();
};
SatelliteAxes nominal_yaw_axes(const Eigen::Vector3d& sat_ecef_m,
                               const Eigen::Vector3d& sun_ecef_m) noexcept;

// Wind-up (cycles) from the unit line of sight k (satellite to receiver) and
// the dipole axes of the satellite (xs, ys) and receiver (xr, yr) antennas.
// The fractional part follows Wu et al.; the integer part continues the
// previous value in `state` (the step between calls is taken within +-0.5
// cycle), and the first call lies in (-0.5, 0.5].
double phase_windup_cycles(const Eigen::Vector3d& k, const Eigen::Vector3d& xs,
                           const Eigen::Vector3d& ys, const Eigen::Vector3d& xr,
                           const Eigen::Vector3d& yr, WindUpState& state) noexcept;

// The same for a satellite in nominal yaw and a receiver antenna at rx
// whose x axis points to the azimuth `antenna_azimuth_rad` (0: north,
// clockwise seen from above; y is 90 deg to its left, z up).
double phase_windup_cycles(const Eigen::Vector3d& sat_ecef_m, const Eigen::Vector3d& sun_ecef_m,
                           const Eigen::Vector3d& rx_ecef_m, WindUpState& state,
                           double antenna_azimuth_rad = 0.0) noexcept;

// ---------------------------------------------------------------------------
// Relativity
// ---------------------------------------------------------------------------
// Periodic relativistic satellite clock correction (s) -2 r.v / c^2, to add to
// a precise satellite clock (position and velocity in ECEF or inertial: the
// dot product is the same).
double relativistic_clock_correction_s(const Eigen::Vector3d& sat_pos_m,
                                       const Eigen::Vector3d& sat_vel_m_s) noexcept;

// Shapiro (gravitational) path delay (m) between satellite and receiver.
double shapiro_delay_m(const Eigen::Vector3d& sat_ecef_m,
                       const Eigen::Vector3d& rx_ecef_m) noexcept;

// ---------------------------------------------------------------------------
// Eclipse
// ---------------------------------------------------------------------------
// True when the satellite is inside the Earth's cylindrical shadow.
bool in_earth_shadow(const Eigen::Vector3d& sat_ecef_m, const Eigen::Vector3d& sun_ecef_m) noexcept;

enum class EclipsePhase { kSunlit, kShadow, kAfterShadow };

// Per satellite, caller-owned.
struct EclipseState {
  bool was_in_shadow = false;
  GpsTime shadow_exit{};  // valid when was_in_shadow
};

// Shadow now, or sunlit for less than `after_shadow` since the last exit
// (kAfterShadow), or sunlit. Epochs must come in time order.
EclipsePhase eclipse_phase(const Eigen::Vector3d& sat_ecef_m, const Eigen::Vector3d& sun_ecef_m,
                           GpsTime t, EclipseState& state,
                           Duration after_shadow = Duration::from_minutes(30)) noexcept;

}  // namespace gici::gnss
