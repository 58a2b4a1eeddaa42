// PPP models on the real orbits of ppp-esbc (GRG0MGXFIN final SP3 of DOY
// 176-177 2020 and the broadcast navigation file ESBC00DNK 2020-06-25).
//
//   Relativity: -2 r.v / c^2 on the SP3 orbit equals the Kepler form
//     F e sqrt(A) sin E (IS-GPS-200 20.3.3.3.3.1) of the broadcast ephemeris.
//   Eclipse: the cylindrical shadow seen along the SP3 orbits agrees with the
//     geometry of each orbit plane: a satellite eclipses iff its Sun beta angle
//     is below asin(R / r), and each shadow lasts 2 acos(sqrt(1 - (R/r)^2) /
//     cos beta) / n.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <filesystem>
#include <string>

#include "gici/core/constants.hpp"
#include "gici/estimator/gnss/broadcast_orbit.hpp"
#include "gici/estimator/gnss/ephemeris_store.hpp"
#include "gici/estimator/gnss/ppp_models.hpp"
#include "gici/products/sp3.hpp"
#include "gici/rinex/nav_reader.hpp"

namespace gici {
namespace {

const std::string kData = std::string(GICI_SHARED_DATA_DIR) + "/ppp-esbc/";
const std::string kSp3Day176 = kData + "GRG0MGXFIN_20201760000_01D_15M_ORB.SP3.gz";
const std::string kSp3Day177 = kData + "GRG0MGXFIN_20201770000_01D_15M_ORB.SP3.gz";
const std::string kNav = kData + "ESBC00DNK_R_20201770000_01D_MN.rnx.gz";

GpsTime day_start() {
  return GpsTime::from_civil_unchecked(CivilTime{2020, 6, 25, 0, 0, 0});
}

class PppModelsEsbc : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!std::filesystem::exists(kSp3Day177) || !std::filesystem::exists(kNav))
      GTEST_SKIP() << "ppp-esbc data absent: " << kData;
    ASSERT_TRUE(products::read_sp3_file(kSp3Day176, orbit_).ok());
    ASSERT_TRUE(products::read_sp3_file(kSp3Day177, orbit_).ok());
    orbit_.finalize();
  }
  PreciseOrbit orbit_;
};

TEST_F(PppModelsEsbc,
       GivenSp3OrbitsWhenMinusTwoRdotVOverC2IsTakenThenItEqualsTheBroadcastKeplerTerm) {
  auto nav = rinex::read_nav_file(kNav);
  ASSERT_TRUE(nav.ok()) << nav.error().message();
  gnss::EphemerisStore store(256);
  store.add_all(nav->data);
  double worst = 0.0;
  double largest = 0.0;
  int n = 0;
  for (const SatId sat : orbit_.satellites()) {
    if (sat.system != GnssSystem::kGps)
      continue;
    for (int minute = 0; minute < 24 * 60; minute += 15) {
      const GpsTime t = day_start() + Duration::from_minutes(minute);
      const KeplerEphemeris* e = store.select_kepler(sat, t);
      if (e == nullptr || std::abs((t - e->toe).to_seconds()) > 7200.0)
        continue;
      auto s = orbit_.state(sat, t);
      if (!s.ok())
        continue;
      const double a = e->sqrt_a * e->sqrt_a;
      const double mean_motion = std::sqrt(gps::kGm_m3_s2 / (a * a * a)) + e->delta_n;
      const double tk = (t - e->toe).to_seconds();
      const double ek = gnss::eccentric_anomaly(e->m0 + mean_motion * tk, e->e);
      const double kepler = gps::kRelativisticF_s_sqrtm * e->e * e->sqrt_a * std::sin(ek);
      const double vector_form =
          gnss::relativistic_clock_correction_s(s->position_m, s->velocity_m_s);
      worst = std::max(worst, std::abs(vector_form - kepler));
      largest = std::max(largest, std::abs(kepler));
      ++n;
    }
  }
  std::printf("relativistic term, %d GPS samples: largest %.2f ns, worst difference %.3f ns\n", n,
              largest * 1e9, worst * 1e9);
  ASSERT_GT(n, 1500);
  EXPECT_GT(largest, 10e-9);
  EXPECT_LT(worst, 0.1e-9);
}

TEST_F(PppModelsEsbc, GivenSp3OrbitsWhenTheShadowIsTrackedThenItFollowsTheBetaAngleGeometry) {
  int eclipsing = 0;
  int checked = 0;
  for (const SatId sat : orbit_.satellites()) {
    if (sat.system != GnssSystem::kGps)
      continue;
    gnss::EclipseState state;
    int run_s = 0;
    int run_start = -1;
    int shadows = 0;
    double max_dev_min = 0.0;
    double beta_deg = 0.0;
    double expected_min = 0.0;
    bool ok = true;
    // 00:00 to 23:45, the last SP3 sample of the day (no extrapolation).
    for (int k = 0; k <= 2850; ++k) {
      const GpsTime t = day_start() + Duration::from_whole_seconds(30 * k);
      auto s = orbit_.state(sat, t);
      if (!s.ok()) {
        ok = false;
        break;
      }
      const Eigen::Vector3d sun = gnss::sun_moon_ecef(t).sun_m;
      // Orbit plane from the inertial velocity; beta and the expected duration.
      const Eigen::Vector3d w(0.0, 0.0, wgs84::kEarthRotation_rad_s);
      const Eigen::Vector3d v_inertial = s->velocity_m_s + w.cross(s->position_m);
      const Eigen::Vector3d h = s->position_m.cross(v_inertial).normalized();
      const double r = s->position_m.norm();
      const double beta = std::asin(h.dot(sun.normalized()));
      if (k == 0)
        beta_deg = beta * kRadToDeg;
      const bool in =
          gnss::eclipse_phase(s->position_m, sun, t, state) == gnss::EclipsePhase::kShadow;
      if (in) {
        if (run_s == 0) {
          run_start = k;
          ++shadows;
          const double n = v_inertial.norm() / r;
          const double cos_u =
              std::sqrt(1.0 - std::pow(gnss::kIersEarthRadius_m / r, 2)) / std::cos(beta);
          expected_min = cos_u < 1.0 ? 2.0 * std::acos(cos_u) / n / 60.0 : 0.0;
        }
        run_s += 30;
      } else if (run_s > 0) {
        // A shadow already under way at the day's start is cut: no duration check.
        if (run_start > 0)
          max_dev_min = std::max(max_dev_min, std::abs(run_s / 60.0 - expected_min));
        run_s = 0;
      }
    }
    if (!ok)
      continue;
    ++checked;
    if (shadows > 0)
      ++eclipsing;
    std::printf("%s beta %6.2f deg: %d shadows, duration error %.2f min\n",
                fmt::format("{}", sat).c_str(), beta_deg, shadows, max_dev_min);
    // Beta limit for r = 26560 km: asin(6378 / 26560) = 13.9 deg.
    if (std::abs(beta_deg) < 13.0) {
      EXPECT_GE(shadows, 1) << fmt::format("{}", sat);
    }
    if (std::abs(beta_deg) > 14.8) {
      EXPECT_EQ(shadows, 0) << fmt::format("{}", sat);
    }
    // 30 s sampling: each edge is known to 30 s, a duration to 1 min
    // (0.41 min is the worst measured).
    EXPECT_LE(max_dev_min, 1.0) << fmt::format("{}", sat);
  }
  std::printf("GPS satellites eclipsing on 2020-06-25: %d of %d\n", eclipsing, checked);
  EXPECT_GT(checked, 25);
}

}  // namespace
}  // namespace gici
