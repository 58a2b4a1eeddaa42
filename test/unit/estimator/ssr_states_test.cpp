// SSR application (ssr_states.hpp) against hand-computed cases of RTCM
// 10403.3 3.5.13: the radial/along/cross frame, the sign of the orbit and
// clock corrections, the IOD match, ages, IOD SSR and solution changes.
#include "gici/estimator/gnss/ssr_states.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

#include "gici/core/alloc_counter.hpp"
#include "gici/core/constants.hpp"
#include "gici/estimator/gnss/broadcast_orbit.hpp"

namespace gici::gnss {
namespace {

const GpsTime kToe = GpsTime::from_week_tow(2111, 388800.0);

// A GPS-like orbit (made-up elements, no harmonics), toe kToe.
KeplerEphemeris ephemeris(int iode, double toe_offset_s = 0.0) {
  KeplerEphemeris e;
  e.sat = *make_sat_id(GnssSystem::kGps, 7);
  e.toe = e.toc = e.ttr = kToe + Duration::from_seconds(toe_offset_s);
  e.iode = e.iodc = iode;
  e.sqrt_a = 5153.6;
  e.e = 0.01;
  e.i0 = 0.96;
  e.omega0 = 1.2;
  e.omega = 0.4;
  e.m0 = 0.3 + toe_offset_s * 1.4585e-4;
  e.omega_dot = -8e-9;
  e.af0 = 1e-5;
  e.af1 = 1e-12;
  return e;
}

SsrMessage combined(GpsTime epoch, int iod, std::array<double, 3> orbit, std::array<double, 3> rate,
                    std::array<double, 3> clock, std::uint8_t iod_ssr = 3) {
  SsrMessage m;
  m.header.message_number = 1060;
  m.header.kind = SsrKind::kCombined;
  m.header.system = GnssSystem::kGps;
  m.header.epoch = epoch;
  m.header.update_interval_s = 5.0;
  m.header.iod_ssr = iod_ssr;
  m.num_sats = 1;
  m.sats[0].sat = *make_sat_id(GnssSystem::kGps, 7);
  m.sats[0].iod = static_cast<std::uint32_t>(iod);
  m.sats[0].orbit_m = orbit;
  m.sats[0].orbit_rate_m_s = rate;
  m.sats[0].clock = clock;
  return m;
}

TEST(SsrStates, GivenAnEquatorialGeometryWhenRacIsMappedThenTheFrameIsRadialAlongCross) {
  // r on the x axis, v along y: along = y, cross = r x v = z, radial = along
  // x cross = x (outwards). A correction of (1, 2, 3) m is dX = (1, 2, 3).
  const Eigen::Vector3d r(26.56e6, 0.0, 0.0);
  const Eigen::Vector3d v(0.0, 3874.0, 0.0);
  const Eigen::Vector3d dx = ssr_rac_to_ecef(r, v, Eigen::Vector3d(1.0, 2.0, 3.0));
  EXPECT_NEAR((dx - Eigen::Vector3d(1.0, 2.0, 3.0)).norm(), 0.0, 1e-12);
  // Inclined velocity: along-track is the velocity's direction, the radial
  // is perpendicular to it in the orbit plane (not r itself for e != 0).
  const Eigen::Vector3d v2(10.0, 3000.0, 3000.0);
  const Eigen::Vector3d along = ssr_rac_to_ecef(r, v2, Eigen::Vector3d(0.0, 1.0, 0.0));
  EXPECT_NEAR((along - v2.normalized()).norm(), 0.0, 1e-12);
  const Eigen::Vector3d cross = ssr_rac_to_ecef(r, v2, Eigen::Vector3d(0.0, 0.0, 1.0));
  EXPECT_NEAR((cross - Eigen::Vector3d(0.0, -1.0, 1.0).normalized()).norm(), 0.0, 1e-12);
  const Eigen::Vector3d radial = ssr_rac_to_ecef(r, v2, Eigen::Vector3d(1.0, 0.0, 0.0));
  EXPECT_NEAR(radial.dot(v2), 0.0, 1e-9);
  EXPECT_GT(radial.dot(r), 0.0);  // outwards
  const Eigen::Vector3d back = ssr_ecef_to_rac(r, v2, Eigen::Vector3d(0.3, -0.2, 0.7));
  EXPECT_NEAR((ssr_rac_to_ecef(r, v2, back) - Eigen::Vector3d(0.3, -0.2, 0.7)).norm(), 0.0, 1e-12);
}

TEST(SsrStates, GivenACorrectionWhenAppliedThenPositionMovesAgainstDxAndClockByDcOverC) {
  EphemerisStore store;
  ASSERT_TRUE(store.add(ephemeris(40)).ok());
  SsrStates ssr(store, nullptr);
  const GpsTime t0 = kToe + Duration::from_seconds(600.0);
  ssr.add(combined(t0, 40, {1.0, -2.0, 0.5}, {0.01, 0.02, -0.03}, {3.0, 0.001, 1e-6}));
  const GpsTime t = t0 + Duration::from_seconds(4.0);
  auto corrected = ssr.corrected_state(*make_sat_id(GnssSystem::kGps, 7), t);
  ASSERT_TRUE(corrected.ok()) << corrected.error().message();
  auto b = satellite_state(ephemeris(40), t);
  ASSERT_TRUE(b.ok());
  // Hand-computed: dO(t) = dO + dO_dot * 4 s = (1.04, -1.92, 0.38) m.
  const Eigen::Vector3d e_along = b->velocity_m_s.normalized();
  const Eigen::Vector3d e_cross = b->position_m.cross(b->velocity_m_s).normalized();
  const Eigen::Vector3d e_radial = e_along.cross(e_cross);
  const Eigen::Vector3d dx = 1.04 * e_radial - 1.92 * e_along + 0.38 * e_cross;
  EXPECT_NEAR((corrected->position_m - (b->position_m - dx)).norm(), 0.0, 1e-6);
  // A positive radial correction brings the satellite closer to the Earth.
  EXPECT_LT(corrected->position_m.dot(e_radial), b->position_m.dot(e_radial));
  // dC = 3 + 0.001 * 4 + 1e-6 * 16 m; the satellite clock is later by dC / c.
  const double dc = 3.0 + 0.004 + 16e-6;
  EXPECT_NEAR((corrected->clock_s - b->clock_s) * kSpeedOfLight_m_s, dc, 1e-6);
  EXPECT_GT(corrected->clock_s, b->clock_s);
}

TEST(SsrStates, GivenACorrectionForAnOlderIssueWhenOnlyTheNewerEphemerisIsHeldThenNotFound) {
  EphemerisStore store;
  ASSERT_TRUE(store.add(ephemeris(41, 7200.0)).ok());  // the newer issue only
  SsrStates ssr(store, nullptr);
  const GpsTime t0 = kToe + Duration::from_seconds(3600.0);
  ssr.add(combined(t0, 40, {0.1, 0.2, 0.3}, {}, {0.5, 0.0, 0.0}));
  const SatId g07 = *make_sat_id(GnssSystem::kGps, 7);
  auto state = ssr.corrected_state(g07, t0);
  ASSERT_FALSE(state.ok());
  EXPECT_EQ(state.error().code(), Errc::kNotFound);
  EXPECT_EQ(ssr.counts().no_iod_match, 1u);
  // Once the ephemeris of IOD 40 arrives the correction is applied to it,
  // although 41 is the one select_kepler() would pick (nearer toe).
  ASSERT_TRUE(store.add(ephemeris(40)).ok());
  EXPECT_EQ(store.select_kepler(g07, t0 + Duration::from_seconds(1000.0))->iode, 41);
  SsrCorrection c;
  ASSERT_TRUE(ssr.corrected_state(g07, t0 + Duration::from_seconds(1.0), &c).ok());
  EXPECT_EQ(c.iod, 40);
}

TEST(SsrStates, GivenOldOrInconsistentCorrectionsWhenAppliedThenNotFoundCountedByReason) {
  EphemerisStore store;
  ASSERT_TRUE(store.add(ephemeris(40)).ok());
  SsrStates ssr(store, nullptr);  // age limit 2 x 5 s + 5 s = 15 s
  const SatId g07 = *make_sat_id(GnssSystem::kGps, 7);
  const GpsTime t0 = kToe + Duration::from_seconds(100.0);
  EXPECT_FALSE(ssr.corrected_state(g07, t0).ok());
  EXPECT_EQ(ssr.counts().no_orbit, 1u);
  ssr.add(combined(t0, 40, {0.1, 0.2, 0.3}, {}, {0.5, 0.0, 0.0}));
  EXPECT_TRUE(ssr.corrected_state(g07, t0 + Duration::from_seconds(15.0)).ok());
  EXPECT_FALSE(ssr.corrected_state(g07, t0 + Duration::from_seconds(15.5)).ok());
  EXPECT_EQ(ssr.counts().stale_orbit, 1u);
  // A clock-only message of a new IOD SSR: orbit and clock no longer match.
  SsrMessage clock = combined(t0 + Duration::from_seconds(5.0), 40, {}, {}, {0.4, 0.0, 0.0}, 4);
  clock.header.message_number = 1058;
  clock.header.kind = SsrKind::kClock;
  ssr.add(clock);
  EXPECT_FALSE(ssr.corrected_state(g07, t0 + Duration::from_seconds(6.0)).ok());
  EXPECT_EQ(ssr.counts().iod_ssr_mismatch, 1u);
  // Another provider's message is dropped, an older epoch too.
  SsrMessage other = combined(t0 + Duration::from_seconds(10.0), 40, {}, {}, {}, 3);
  other.header.provider_id = 9;
  ssr.add(other);
  EXPECT_EQ(ssr.counts().other_solution, 1u);
  ssr.add(combined(t0 - Duration::from_seconds(5.0), 40, {}, {}, {}, 3));
  EXPECT_EQ(ssr.counts().older_epoch, 2u);  // its orbit and its clock
}

TEST(SsrStates, GivenAStreamWhenAddedAndAppliedThenNothingIsAllocated) {
  EphemerisStore store;
  ASSERT_TRUE(store.add(ephemeris(40)).ok());
  SsrStates ssr(store, nullptr);
  const SatId g07 = *make_sat_id(GnssSystem::kGps, 7);
  const SsrMessage first = combined(kToe, 40, {0.1, 0.2, 0.3}, {}, {0.5, 0.0, 0.0});
  ssr.add(first);
  ASSERT_TRUE(ssr.corrected_state(g07, kToe).ok());
  SsrMessage next = first;
  const alloc::Mark mark;
  for (int i = 1; i <= 100; ++i) {
    next.header.epoch = kToe + Duration::from_seconds(5.0 * i);
    ssr.add(next);
    (void)ssr.corrected_state(g07, next.header.epoch + Duration::from_seconds(2.0));
  }
  EXPECT_EQ(mark.thread_allocations(), 0u);
}

}  // namespace
}  // namespace gici::gnss
