// PPP models against published values and their defining properties.
//
//   Sun:  Meeus, "Astronomical Algorithms" (2nd ed.) example 25.a (1992 Oct 13.0 TD).
//   Moon: Meeus example 47.a (1992 Apr 12.0 TD).
//   GMST: Meeus examples 12.a and 12.b (1987 Apr 10).
//   Sun/Moon ECEF and solid tide: the test cases in the header of the IERS
//     Conventions 2010 routine DEHANTTIDEINEL (station, Sun, Moon ECEF and the
//     expected displacement).
//   Relativity: the Kepler form F e sqrt(A) sin E of IS-GPS-200 20.3.3.3.3.1
//     on the real broadcast G05 record of ESBC00DNK 2020-06-25.
#include "gici/estimator/gnss/ppp_models.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <cmath>

#include "gici/core/alloc_counter.hpp"
#include "gici/core/constants.hpp"
#include "gici/core/geodesy.hpp"
#include "gici/estimator/gnss/broadcast_orbit.hpp"

namespace gici::gnss {
namespace {

double t_of_jde(double jde) {
  return (jde - 2451545.0) / 36525.0;
}

double angle_deg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b)) * kRadToDeg;
}

double wrap180(double deg) {
  return std::remainder(deg, 360.0);
}

GpsTime utc(int y, int mo, int d, int h = 0, int mi = 0, int s = 0) {
  return gps_from_utc_civil(CivilTime{y, mo, d, h, mi, s * kNsPerSecond}).value();
}

TEST(PppTime, GivenMeeusExamples12aAnd12bWhenGmstIsComputedThenItMatchesTheBook) {
  // 12.a: 1987 April 10, 0h UT: 13h10m46.3668s.
  const double a = (13.0 + 10.0 / 60.0 + 46.3668 / 3600.0) * 15.0;
  EXPECT_NEAR(gmst_rad(2446895.5) * kRadToDeg, a, 1e-6);
  // 12.b: 1987 April 10, 19h21m00s UT: 8h34m57.0896s.
  const double b = (8.0 + 34.0 / 60.0 + 57.0896 / 3600.0) * 15.0;
  EXPECT_NEAR(gmst_rad(2446895.5 + (19.0 + 21.0 / 60.0) / 24.0) * kRadToDeg, b, 1e-6);
}

TEST(PppTime, GivenAGpsTimeWhenJulianDatesAreTakenThenTheScalesDifferByLeapSecondsAndTt) {
  // 2009-04-13 00:00 UTC: JD 2454934.5; GPST - UTC = 15 s then.
  const GpsTime t = utc(2009, 4, 13);
  EXPECT_NEAR(julian_date_utc(t), 2454934.5, 1e-9);
  EXPECT_NEAR((julian_date_gpst(t) - julian_date_utc(t)) * 86400.0, 15.0, 1e-5);
  EXPECT_NEAR((julian_date_tt(t) - julian_date_utc(t)) * 86400.0, 66.184, 1e-5);
}

TEST(SunMoon, GivenMeeusExample25aWhenTheSunIsComputedThenLongitudeAndDistanceMatch) {
  const double t = t_of_jde(2448908.5);
  const EclipticPosition sun = sun_ecliptic(t);
  // Meeus 25.a: true geometric longitude 199.90988 deg (mean equinox of date), R = 0.99766 AU.
  EXPECT_NEAR(wrap180(sun.longitude_rad * kRadToDeg - 199.90988), 0.0, 1e-4);
  EXPECT_NEAR(sun.distance_m / kAstronomicalUnit_m, 0.99766, 1e-5);
  // Apparent right ascension 198.38083 deg and declination -7.78507 deg; the
  // model has no aberration (-20.5") and no nutation (dpsi, deps ~ 10").
  const Eigen::Vector3d p = sun_position_mod_m(t);
  EXPECT_NEAR(std::atan2(p.y(), p.x()) * kRadToDeg + 360.0, 198.38083, 0.01);
  EXPECT_NEAR(std::asin(p.z() / p.norm()) * kRadToDeg, -7.78507, 0.01);
}

TEST(SunMoon, GivenMeeusExample47aWhenTheMoonIsComputedThenItIsWithinTheModelAccuracy) {
  const EclipticPosition moon = moon_ecliptic(t_of_jde(2448724.5));
  // Meeus 47.a: lambda 133.162655 deg, beta -3.229126 deg, distance 368409.7 km.
  const double dlon = wrap180(moon.longitude_rad * kRadToDeg - 133.162655);
  const double dlat = moon.latitude_rad * kRadToDeg + 3.229126;
  const double ddist_km = moon.distance_m / 1e3 - 368409.7;
  std::printf("Moon 47.a: dlon %.4f deg, dlat %.4f deg, ddist %.1f km\n", dlon, dlat, ddist_km);
  EXPECT_NEAR(dlon, 0.0, 0.05);
  EXPECT_NEAR(dlat, 0.0, 0.02);
  EXPECT_NEAR(ddist_km, 0.0, 300.0);
}

// The published apparent right ascension and declination at a TD instant,
// rotated to ECEF by the GMST (checked above on Meeus 12.a/12.b) of that instant.
Eigen::Vector3d published_ecef_direction(GpsTime t, double ra_deg, double dec_deg) {
  const double ra = ra_deg * kDegToRad;
  const double dec = dec_deg * kDegToRad;
  const Eigen::Vector3d eci(std::cos(dec) * std::cos(ra), std::cos(dec) * std::sin(ra),
                            std::sin(dec));
  const double g = gmst_rad(julian_date_utc(t));
  return Eigen::Vector3d(std::cos(g) * eci.x() + std::sin(g) * eci.y(),
                         -std::sin(g) * eci.x() + std::cos(g) * eci.y(), eci.z());
}

// A TD (TT) instant as GPS time: GPST = TT - 51.184 s.
GpsTime gps_of_td(int y, int mo, int d) {
  return GpsTime::from_civil(CivilTime{y, mo, d, 0, 0, 0}).value() -
         Duration::from_seconds(kTtMinusGpst_s);
}

TEST(SunMoon, GivenTheMeeusExamplesWhenSunAndMoonAreInEcefThenTheyPointAtThePublishedPlaces) {
  const GpsTime ts = gps_of_td(1992, 10, 13);  // 25.a
  const double sun_deg =
      angle_deg(sun_moon_ecef(ts).sun_m, published_ecef_direction(ts, 198.38083, -7.78507));
  const GpsTime tm = gps_of_td(1992, 4, 12);  // 47.a: alpha 134.688470, delta 13.768368
  const double moon_deg =
      angle_deg(sun_moon_ecef(tm).moon_m, published_ecef_direction(tm, 134.688470, 13.768368));
  std::printf("ECEF: Sun %.4f deg, Moon %.4f deg from the published places\n", sun_deg, moon_deg);
  EXPECT_LT(sun_deg, 0.01);
  EXPECT_LT(moon_deg, 0.05);
}

TEST(SunMoon, GivenNoonUtcWhenTheSunIsInEcefThenItStandsNearTheGreenwichMeridian) {
  // At 12:00 UTC the subsolar longitude is minus the equation of time
  // (|E| < 16.5 min, 4.2 deg); its latitude is the declination (|d| < 23.44 deg).
  for (int month = 1; month <= 12; ++month) {
    const Eigen::Vector3d s = sun_moon_ecef(utc(2020, month, 15, 12)).sun_m;
    EXPECT_LT(std::abs(std::atan2(s.y(), s.x()) * kRadToDeg), 4.2) << "month " << month;
    EXPECT_LT(std::abs(std::asin(s.z() / s.norm()) * kRadToDeg), 23.45) << "month " << month;
  }
  // 2020-06-20 21:44 UTC was the June solstice: declination 23.44 deg.
  const Eigen::Vector3d j = sun_moon_ecef(utc(2020, 6, 20, 21, 44)).sun_m;
  EXPECT_NEAR(std::asin(j.z() / j.norm()) * kRadToDeg, 23.44, 0.01);
}

TEST(SunMoon, GivenTheAlmanacSunOfPreciseOrbitWhenComparedOverAYearThenBothAgree) {
  // precise_orbit.hpp's sun_position_ecef_m() is the Astronomical Almanac
  // formula (~0.01 deg); ours is Meeus ch. 25 in the mean equinox of date.
  double worst = 0.0;
  for (int day = 0; day < 365; day += 7) {
    const GpsTime t = utc(2020, 1, 1, 3) + Duration::from_days(day);
    worst = std::max(worst, angle_deg(sun_moon_ecef(t).sun_m, sun_position_ecef_m(t)));
  }
  std::printf("Sun vs the Almanac formula: worst %.4f deg over 2020\n", worst);
  EXPECT_LT(worst, 0.02);
}

// The Sun and Moon of the DEHANTTIDEINEL test case 1, ECEF (the routine's
// header dates the case 2009-04-13 0h UTC, but its Sun stands over longitude
// 21.5 deg, i.e. near 10:30 UTC: the inputs test the displacement formula,
// not an ephemeris).
const Eigen::Vector3d kIersSun1(137859926952.015, 54228127881.4350, 23509422341.6960);
const Eigen::Vector3d kIersMoon1(-179996231.920342, -312468450.131567, -169288918.592160);

struct IersTideCase {
  Eigen::Vector3d station, sun, moon, expected;
};

TEST(SolidTide, GivenTheIersDehantTideInelTestCasesWhenStepOneIsAppliedThenDisplacementsMatch) {
  const IersTideCase cases[] = {
      {{4075578.385, 931852.890, 4801570.154},
       kIersSun1,
       kIersMoon1,
       {0.7700420357108125891e-01, 0.6304056321824967613e-01, 0.5516568152597246810e-01}},
      {{1112189.660, -4842955.026, 3985352.284},
       {-54537460436.2357, 130244288385.279, 56463429031.5996},
       {300396716.912, 243238281.451, 120548075.939},
       {-0.2036831479592075833e-01, 0.5658254776225972449e-01, -0.7597679676871742227e-01}},
      {{1112200.5696, -4842957.8511, 3985345.9122},
       {100210282451.6279, 103055630398.3160, 56855096480.4475},
       {369817604.4348, 1897917.5258, 120804980.8284},
       {0.00509570869172363845, 0.0828663025983528700, -0.0636634925404189617}},
  };
  for (const IersTideCase& c : cases) {
    const Eigen::Vector3d d = solid_tide_displacement_m(c.station, c.sun, c.moon);
    const double err = (d - c.expected).norm();
    std::printf("IERS tide: |d| %.4f m, error %.2f mm\n", c.expected.norm(), err * 1e3);
    // The expected values are the full model (steps 1 and 2); step 2 (the
    // frequency dependence of the Love numbers in the diurnal band, K1 first,
    // and the long-period band) and the out-of-phase/l(1) step 1 terms are
    // left out here: 5.5 to 7.8 mm measured on these three cases.
    EXPECT_LT(err, 0.010);
  }
}

TEST(SolidTide, GivenADayAtAStationWhenTheTideIsSampledThenItStaysBelowFortyCentimetres) {
  const Eigen::Vector3d station(4075578.385, 931852.890, 4801570.154);
  const GpsTime t0 = utc(2020, 6, 25);
  double max_up = 0.0;
  double min_up = 0.0;
  const Geodetic g = ecef_to_geodetic(station);
  for (int i = 0; i < 24 * 6; ++i) {
    const Eigen::Vector3d d =
        solid_tide_displacement_m(station, t0 + Duration::from_minutes(10 * i));
    const double up = ecef_to_enu_vector(d, g).z();
    max_up = std::max(max_up, up);
    min_up = std::min(min_up, up);
  }
  // Radial body tide at mid latitudes: a range of a few decimetres, never 0.5 m.
  EXPECT_GT(max_up - min_up, 0.15);
  EXPECT_LT(max_up, 0.40);
  EXPECT_GT(min_up, -0.40);
}

// G05, toc 2020-06-25 10:00:00 GPST (ESBC00DNK_R_20201770000_01D_MN.rnx.gz).
KeplerEphemeris g05() {
  KeplerEphemeris e;
  e.sat = *make_sat_id(GnssSystem::kGps, 5);
  e.source = NavSource::kGpsLnav;
  e.toc = e.toe = GpsTime::from_week_tow(2111, 381600.0);
  e.week = 2111;
  e.af0 = -1.534540206194e-05;
  e.af1 = -7.958078640513e-13;
  e.iode = 103;
  e.crs = -1.126562500000e+02;
  e.delta_n = 4.394111603814e-09;
  e.m0 = 4.325041434422e-01;
  e.cuc = -5.729496479034e-06;
  e.e = 5.969489342533e-03;
  e.cus = 9.091570973396e-06;
  e.sqrt_a = 5.153692615509e+03;
  e.cic = -7.078051567078e-08;
  e.omega0 = -2.702882276227e+00;
  e.cis = 1.341104507446e-07;
  e.i0 = 9.531619792281e-01;
  e.crc = 1.997500000000e+02;
  e.omega = 8.077275319967e-01;
  e.omega_dot = -8.101051727036e-09;
  e.idot = -2.821546100149e-11;
  e.accuracy_m = 2.0;
  e.iodc = 103;
  return e;
}

TEST(Relativity, GivenTheBroadcastG05OrbitWhenMinusTwoRdotVOverC2IsTakenThenItEqualsTheKeplerForm) {
  const KeplerEphemeris eph = g05();
  const double a = eph.sqrt_a * eph.sqrt_a;
  const double n = std::sqrt(gps::kGm_m3_s2 / (a * a * a)) + eph.delta_n;
  double max_abs = 0.0;
  for (int k = -12; k <= 12; ++k) {
    const double tk = 600.0 * k;
    const auto s = satellite_state(eph, eph.toe + Duration::from_seconds(tk));
    ASSERT_TRUE(s.ok());
    const double e_anom = eccentric_anomaly(eph.m0 + n * tk, eph.e);
    const double kepler = gps::kRelativisticF_s_sqrtm * eph.e * eph.sqrt_a * std::sin(e_anom);
    const double vector_form = relativistic_clock_correction_s(s->position_m, s->velocity_m_s);
    max_abs = std::max(max_abs, std::abs(kepler));
    // The harmonic corrections (crs, crc, ...) perturb r.v slightly.
    EXPECT_NEAR(vector_form, kepler, 0.1e-9) << "tk " << tk;
  }
  EXPECT_GT(max_abs, 5e-9);  // e = 0.006: up to 13.7 ns (4 m)
}

TEST(Relativity, GivenAGpsSatelliteWhenTheShapiroDelayIsTakenThenItIsAboutTwoCentimetres) {
  const Eigen::Vector3d rx(kIersEarthRadius_m, 0.0, 0.0);
  const Eigen::Vector3d zenith(kIersEarthRadius_m + 20200e3, 0.0, 0.0);
  // 2 GM/c^2 = 8.870 mm; ln(53.156 / 12.756) = 1.4272: 12.66 mm at the zenith.
  EXPECT_NEAR(shapiro_delay_m(zenith, rx), 0.01266, 0.00005);
  // At the horizon the path is longest: about 19 mm.
  const double rs = zenith.norm();
  const Eigen::Vector3d horizon(kIersEarthRadius_m,
                                std::sqrt(rs * rs - kIersEarthRadius_m * kIersEarthRadius_m), 0.0);
  const double h = shapiro_delay_m(horizon, rx);
  EXPECT_GT(h, 0.018);
  EXPECT_LT(h, 0.020);
}

TEST(WindUp, GivenAReceiverRotatedThroughOneTurnWhenTrackedThenTheWindUpChangesByOneCycle) {
  const Eigen::Vector3d rx = geodetic_to_ecef(Geodetic{55.5 * kDegToRad, 12.0 * kDegToRad, 50.0});
  const GpsTime t = GpsTime::from_week_tow(2111, 381600.0);
  const auto s = satellite_state(g05(), t);
  ASSERT_TRUE(s.ok());
  const Eigen::Vector3d sun = sun_moon_ecef(t).sun_m;
  WindUpState state;
  const double start = phase_windup_cycles(s->position_m, sun, rx, state, 0.0);
  EXPECT_GT(start, -0.5);
  EXPECT_LE(start, 0.5);
  double previous = start;
  for (int deg = 5; deg <= 360; deg += 5) {
    const double w = phase_windup_cycles(s->position_m, sun, rx, state, deg * kDegToRad);
    EXPECT_LT(std::abs(w - previous), 0.1);
    previous = w;
  }
  EXPECT_NEAR(previous - start, 1.0, 1e-9);
  // And back: the state unwinds the same turn.
  for (int deg = 355; deg >= 0; deg -= 5)
    previous = phase_windup_cycles(s->position_m, sun, rx, state, deg * kDegToRad);
  EXPECT_NEAR(previous, start, 1e-9);
}

TEST(WindUp, GivenASatelliteAtTheZenithWhenTheAntennaTurnsThenTheWindUpFollowsTheAngle) {
  // Wu et al.: with the satellite overhead, turning the receiving antenna by
  // an angle about its boresight changes the phase by that angle.
  const Eigen::Vector3d rx = geodetic_to_ecef(Geodetic{0.0, 0.0, 0.0});
  const Eigen::Vector3d sat(kIersEarthRadius_m + 20200e3, 0.0, 0.0);
  const Eigen::Vector3d sun(0.0, kAstronomicalUnit_m, 0.0);
  WindUpState state;
  const double w0 = phase_windup_cycles(sat, sun, rx, state, 0.0);
  const double w90 = phase_windup_cycles(sat, sun, rx, state, 90.0 * kDegToRad);
  EXPECT_NEAR(w90 - w0, 0.25, 1e-12);
  const double w30 = phase_windup_cycles(sat, sun, rx, state, 30.0 * kDegToRad);
  EXPECT_NEAR(w30 - w0, 30.0 / 360.0, 1e-12);
}

TEST(WindUp, GivenARealG05PassWhenTrackedEveryThirtySecondsThenTheWindUpIsContinuous) {
  const Eigen::Vector3d rx = geodetic_to_ecef(Geodetic{55.5 * kDegToRad, 12.0 * kDegToRad, 50.0});
  const KeplerEphemeris eph = g05();
  WindUpState state;
  double previous = 0.0;
  double lo = 1e9;
  double hi = -1e9;
  int visible = 0;
  for (int i = -240; i <= 240; ++i) {
    const GpsTime t = eph.toe + Duration::from_seconds(30.0 * i);
    const auto s = satellite_state(eph, t);
    ASSERT_TRUE(s.ok());
    if (azimuth_elevation(s->position_m, rx).elevation_rad < 0.0)
      continue;
    const double w = phase_windup_cycles(s->position_m, sun_moon_ecef(t).sun_m, rx, state);
    if (visible++ > 0) {
      EXPECT_LT(std::abs(w - previous), 0.05) << "epoch " << i;
    }
    previous = w;
    lo = std::min(lo, w);
    hi = std::max(hi, w);
  }
  ASSERT_GT(visible, 100);
  // Over a pass the geometry turns by a fraction of a cycle, up to about one.
  EXPECT_GT(hi - lo, 0.01);
  EXPECT_LT(hi - lo, 1.5);
}

TEST(Eclipse, GivenAGpsOrbitInTheSunPlaneWhenSampledThenTheShadowLastsFiftyFiveMinutes) {
  // Circular orbit of radius 26560 km with the Sun in its plane (beta = 0):
  // the longest eclipse of a GPS satellite, 2 asin(R / r) / n = 55.4 min.
  const double r = 26560e3;
  const double n = std::sqrt(kIersGmEarth_m3_s2 / (r * r * r));
  const Eigen::Vector3d sun(kAstronomicalUnit_m, 0.0, 0.0);
  EclipseState state;
  const GpsTime t0 = GpsTime::from_week_tow(2111, 0.0);
  int shadow_s = 0;
  int after_s = 0;
  const int period_s = static_cast<int>(kTwoPi / n);
  for (int s = 0; s < period_s; ++s) {
    const double u = n * s;
    const Eigen::Vector3d sat(r * std::cos(u), r * std::sin(u), 0.0);
    const EclipsePhase p = eclipse_phase(sat, sun, t0 + Duration::from_whole_seconds(s), state);
    if (p == EclipsePhase::kShadow)
      ++shadow_s;
    if (p == EclipsePhase::kAfterShadow)
      ++after_s;
  }
  EXPECT_NEAR(shadow_s / 60.0, 2.0 * std::asin(kIersEarthRadius_m / r) / n / 60.0, 0.05);
  EXPECT_NEAR(shadow_s / 60.0, 55.4, 0.2);
  EXPECT_EQ(after_s, 30 * 60 - 1);
  // Beta angle above asin(R / r) = 13.9 deg: no eclipse.
  EXPECT_FALSE(in_earth_shadow(Eigen::Vector3d(-r * std::cos(0.3), 0.0, r * std::sin(0.3)), sun));
  EXPECT_TRUE(in_earth_shadow(Eigen::Vector3d(-r * std::cos(0.2), 0.0, r * std::sin(0.2)), sun));
}

TEST(PppModels, GivenEveryModelWhenCalledThenNothingIsAllocated) {
  const Eigen::Vector3d rx(4075578.385, 931852.890, 4801570.154);
  const GpsTime t = GpsTime::from_week_tow(2111, 381600.0);
  const Eigen::Vector3d sat(15e6, 5e6, 21e6);
  WindUpState w;
  EclipseState e;
  alloc::Mark mark;
  double sink = 0.0;
  for (int i = 0; i < 10; ++i) {
    const Eigen::Vector3d sun = sun_moon_ecef(t).sun_m;
    sink += sun_moon_ecef(t).moon_m.x() + solid_tide_displacement_m(rx, t).z();
    sink += phase_windup_cycles(sat, sun, rx, w) + shapiro_delay_m(sat, rx);
    sink += relativistic_clock_correction_s(sat, sat);
    sink += eclipse_phase(sat, sun, t, e) == EclipsePhase::kShadow ? 1.0 : 0.0;
  }
  EXPECT_EQ(mark.thread_allocations(), 0u);
  EXPECT_TRUE(std::isfinite(sink));
}

}  // namespace
}  // namespace gici::gnss
