// Satellite states from the GRG0MGXFIN final products of ppp-esbc (SP3 15 min
// for DOY 176-177 2020, RINEX clock 30 s, igs05-derived satellite antenna
// subset) and their agreement with the broadcast orbits of the same day.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "gici/core/constants.hpp"
#include "gici/estimator/gnss/broadcast_orbit.hpp"
#include "gici/estimator/gnss/ephemeris_store.hpp"
#include "gici/estimator/gnss/precise_orbit.hpp"
#include "gici/products/antex.hpp"
#include "gici/products/clock_file.hpp"
#include "gici/products/sp3.hpp"
#include "gici/rinex/nav_reader.hpp"

namespace gici {
namespace {

const std::string kData = std::string(GICI_SHARED_DATA_DIR) + "/ppp-esbc/";
const std::string kSp3Day176 = kData + "GRG0MGXFIN_20201760000_01D_15M_ORB.SP3.gz";
const std::string kSp3Day177 = kData + "GRG0MGXFIN_20201770000_01D_15M_ORB.SP3.gz";
const std::string kClk = kData + "GRG0MGXFIN_20201770000_01D_30S_CLK.CLK.gz";
const std::string kAtx = kData + "sat_rcv_igs05subset_GR_2020177.atx";
const std::string kNav = kData + "ESBC00DNK_R_20201770000_01D_MN.rnx.gz";

GpsTime at(int hour, int minute, int second = 0) {
  return GpsTime::from_civil_unchecked(
      CivilTime{2020, 6, 25, hour, minute, static_cast<std::int64_t>(second) * 1'000'000'000});
}

struct Products {
  PreciseOrbit orbit;
  PreciseClock clock;
  AntennaSet antennas;
};

// Loaded once for the whole suite (the clock file is 17 MB of text).
class PreciseOrbitEsbc : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    if (!std::filesystem::exists(kSp3Day177))
      return;
    products_ = std::make_unique<Products>();
    ASSERT_TRUE(products::read_sp3_file(kSp3Day176, products_->orbit).ok());
    ASSERT_TRUE(products::read_sp3_file(kSp3Day177, products_->orbit).ok());
    products_->orbit.finalize();
    auto clk = products::read_clock_file(kClk, products_->clock);
    ASSERT_TRUE(clk.ok()) << clk.error().message();
    products_->clock.finalize();
    auto atx = products::read_antex_file(kAtx);
    ASSERT_TRUE(atx.ok()) << atx.error().message();
    products_->antennas = std::move(atx->antennas);
  }
  static void TearDownTestSuite() { products_.reset(); }
  void SetUp() override {
    if (!products_)
      GTEST_SKIP() << "ppp-esbc data absent: " << kData;
  }
  static std::unique_ptr<Products> products_;
};
std::unique_ptr<Products> PreciseOrbitEsbc::products_;

TEST_F(PreciseOrbitEsbc, GivenTabulatedEpochWhenInterpolatedThenEqualsTheTable) {
  for (const SatId sat : products_->orbit.satellites()) {
    const SampleSeries* series = products_->orbit.positions(sat);
    ASSERT_NE(series, nullptr);
    for (std::size_t i = 10; i + 10 < series->size(); i += 17) {
      const GpsTime t = GpsTime::from_ns(series->time_ns(i));
      auto p = products_->orbit.position(sat, t);
      ASSERT_TRUE(p.ok()) << fmt::format("{}", sat) << ": " << p.error().message();
      for (int k = 0; k < 3; ++k)
        EXPECT_NEAR((*p)(k), series->value(i, k), 1e-6) << fmt::format("{}", sat);
    }
  }
}

// Leave-one-out: sample k taken out, the interpolant through the others at
// t_k against the table, and at the midpoints t_k -+ 7.5 min against the
// interpolant through all samples. Galileo E14 and E18 (eccentricity 0.16,
// in their elliptical orbits since the 2014 launch) are reported apart.
TEST_F(PreciseOrbitEsbc, GivenOneSampleLeftOutWhenInterpolatedThenAgreesWithinMillimetres) {
  std::map<std::string, double> worst;
  std::map<std::string, double> worst_mid;
  std::map<std::string, double> sum2;
  std::map<std::string, int> count;
  for (const SatId sat : products_->orbit.satellites()) {
    const bool eccentric = sat.system == GnssSystem::kGalileo && (sat.prn == 14 || sat.prn == 18);
    const std::string group = eccentric ? "Galileo E14/E18" : std::string(system_name(sat.system));
    const SampleSeries* series = products_->orbit.positions(sat);
    for (std::size_t k = 12; k + 12 < series->size(); k += 5) {
      PreciseOrbit left_out({11, 2.5, 1.5});  // the one-sample hole is not a gap
      for (std::size_t i = 0; i < series->size(); ++i) {
        if (i != k) {
          left_out.add_position(sat, GpsTime::from_ns(series->time_ns(i)),
                                {series->value(i, 0), series->value(i, 1), series->value(i, 2)});
        }
      }
      left_out.finalize();
      const GpsTime t = GpsTime::from_ns(series->time_ns(k));
      auto p = left_out.position(sat, t);
      if (!p.ok())
        continue;  // next to a gap of the product
      const Eigen::Vector3d table(series->value(k, 0), series->value(k, 1), series->value(k, 2));
      const double e = (*p - table).norm();
      worst[group] = std::max(worst[group], e);
      sum2[group] += e * e;
      ++count[group];
      for (const double half : {-450.0, 450.0}) {
        const GpsTime mid = t + Duration::from_seconds(half);
        auto full_mid = products_->orbit.position(sat, mid);
        auto loo_mid = left_out.position(sat, mid);
        if (full_mid.ok() && loo_mid.ok())
          worst_mid[group] = std::max(worst_mid[group], (*full_mid - *loo_mid).norm());
      }
    }
  }
  for (const auto& [group, error] : worst) {
    std::printf(
        "%-16s leave-one-out at t_k: RMS %.4f m, worst %.4f m; at t_k -+ 7.5 min: worst %.4f m\n",
        group.c_str(), std::sqrt(sum2[group] / count[group]), error, worst_mid[group]);
  }
  ASSERT_EQ(worst.size(), 4U);  // GPS, GLONASS, Galileo, Galileo E14/E18
  // Circular orbits: a few mm RMS (the 30-min hole is the whole error), the
  // worst case below 2 cm (GLONASS 3 cm); E14/E18 in decimetres.
  for (const char* group : {"GPS", "Galileo", "GLONASS"}) {
    EXPECT_LT(std::sqrt(sum2[group] / count[group]), 0.003) << group;
    EXPECT_LT(worst[group], std::string(group) == "GLONASS" ? 0.03 : 0.02) << group;
    EXPECT_LT(worst_mid[group], 0.02) << group;
  }
  EXPECT_LT(std::sqrt(sum2["Galileo E14/E18"] / count["Galileo E14/E18"]), 0.15);
}

TEST_F(PreciseOrbitEsbc, GivenPolynomialWhenDifferentiatedThenVelocityMatchesFiniteDifference) {
  const SatId sat{GnssSystem::kGps, 5};
  const GpsTime t = at(12, 7, 30);
  auto state = products_->orbit.state(sat, t);
  ASSERT_TRUE(state.ok());
  EXPECT_FALSE(state->velocity_from_product);
  const auto p_plus = products_->orbit.position(sat, t + Duration::from_ms(500));
  const auto p_minus = products_->orbit.position(sat, t - Duration::from_ms(500));
  const Eigen::Vector3d v_fd = *p_plus - *p_minus;
  EXPECT_LT((state->velocity_m_s - v_fd).norm(), 1e-4);
  EXPECT_GT(state->velocity_m_s.norm(), 2500.0);  // ~3.9 km/s in ECI, less in ECEF
}

TEST_F(PreciseOrbitEsbc, GivenTimeOutsideOrInGapWhenEvaluatedThenErrorNotExtrapolation) {
  const SatId sat{GnssSystem::kGps, 5};
  // The last sample of DOY 177 is 23:45:00.
  EXPECT_TRUE(products_->orbit.position(sat, at(23, 45)).ok());
  auto after = products_->orbit.position(sat, at(23, 45, 1));
  ASSERT_FALSE(after.ok());
  EXPECT_EQ(after.error().code(), Errc::kOutOfRange);
  // A gap: three samples taken out around 12:00.
  const SampleSeries* series = products_->orbit.positions(sat);
  PreciseOrbit holed;
  for (std::size_t i = 0; i < series->size(); ++i) {
    const GpsTime t = GpsTime::from_ns(series->time_ns(i));
    if (t >= at(11, 45) && t <= at(12, 15))
      continue;
    holed.add_position(sat, t, {series->value(i, 0), series->value(i, 1), series->value(i, 2)});
  }
  holed.finalize();
  auto in_gap = holed.position(sat, at(12, 0));
  ASSERT_FALSE(in_gap.ok());
  EXPECT_EQ(in_gap.error().code(), Errc::kOutOfRange);
  EXPECT_TRUE(holed.position(sat, at(18, 0)).ok());
  // The estimator's source reports it as no state (kNotFound, counted as
  // such by SPP), naming the satellite.
  gnss::PreciseStates states(holed, nullptr, nullptr, nullptr,
                             {gnss::MissingAntenna::kNoOffset, 0.01});
  auto s = states.antenna_state(sat, at(12, 0), 1, 2);
  EXPECT_FALSE(s.ok());
}

TEST_F(PreciseOrbitEsbc, GivenClockFileWhenEvaluatedThenLinearWithRelativisticCorrection) {
  const SatId sat{GnssSystem::kGps, 5};
  gnss::PreciseStates states(products_->orbit, &products_->clock, &products_->antennas, nullptr);
  // Tabulated: AS G05 2020 6 25 0 0 30.0 -0.153201916405E-04.
  auto s = states.centre_of_mass_state(sat, at(0, 0, 30));
  ASSERT_TRUE(s.ok()) << s.error().message();
  const double rel =
      -2.0 * s->position_m.dot(s->velocity_m_s) / (kSpeedOfLight_m_s * kSpeedOfLight_m_s);
  EXPECT_NEAR(s->clock_s - rel, -0.153201916405E-04, 1e-15);
  EXPECT_GT(std::abs(rel), 1e-10);  // tens of ns for an eccentricity of ~0.01
  // Midway between 00:00:00 and 00:00:30.
  auto mid = states.centre_of_mass_state(sat, at(0, 0, 15));
  ASSERT_TRUE(mid.ok());
  const double rel_mid =
      -2.0 * mid->position_m.dot(mid->velocity_m_s) / (kSpeedOfLight_m_s * kSpeedOfLight_m_s);
  EXPECT_NEAR(mid->clock_s - rel_mid, 0.5 * (-0.153202221931E-04 + -0.153201916405E-04), 1e-15);
}

TEST_F(PreciseOrbitEsbc, GivenAntennaOffsetWhenAppliedThenAlongNominalAttitude) {
  const GpsTime t = at(6, 0);
  const Eigen::Vector3d sun = gnss::sun_position_ecef_m(t);
  // 2020-06-25: 0.0166 AU from the aphelion-side distance, declination +23.4 deg.
  EXPECT_NEAR(sun.norm() / gnss::kAstronomicalUnit_m, 1.0166, 0.001);
  EXPECT_NEAR(std::asin(sun.z() / sun.norm()) * kRadToDeg, 23.38, 0.1);
  // At 06:00 UTC the subsolar point is at longitude 90 deg - 15 deg/h x EoT
  // (equation of time -2.6 min on 25 June): 90.65 deg E.
  EXPECT_NEAR(std::atan2(sun.y(), sun.x()) * kRadToDeg, 90.65, 0.3);

  const SatId sat{GnssSystem::kGps, 5};
  gnss::PreciseStates states(products_->orbit, &products_->clock, &products_->antennas, nullptr);
  auto com = states.centre_of_mass_state(sat, t);
  ASSERT_TRUE(com.ok());
  auto offset = states.antenna_offset_ecef_m(sat, t, com->position_m, 1, 2);
  ASSERT_TRUE(offset.ok()) << offset.error().message();
  const Antenna* antenna = products_->antennas.satellite(sat, t);
  ASSERT_NE(antenna, nullptr);
  const Eigen::Vector3d pco = *antenna->pco_m({GnssSystem::kGps, 1});
  auto attitude = gnss::nominal_yaw_attitude(com->position_m, sun);
  ASSERT_TRUE(attitude.ok());
  // Orthonormal, z to the Earth's centre, y perpendicular to the Sun.
  EXPECT_LT((attitude->transpose() * *attitude - Eigen::Matrix3d::Identity()).norm(), 1e-12);
  EXPECT_NEAR(attitude->col(2).dot(-com->position_m.normalized()), 1.0, 1e-12);
  EXPECT_NEAR(attitude->col(1).dot((sun - com->position_m).normalized()), 0.0, 1e-12);
  EXPECT_NEAR(offset->norm(), pco.norm(), 1e-9);  // L1 = L2 offset in igs05
  EXPECT_NEAR(offset->dot(attitude->col(2)), pco.z(), 1e-9);
  // A satellite absent from the subset: rejected, or its centre of mass.
  const SatId absent{GnssSystem::kGalileo, 1};
  EXPECT_FALSE(states.antenna_offset_ecef_m(absent, t, com->position_m, 1, 5).ok());
  gnss::PreciseStates lenient(products_->orbit, &products_->clock, &products_->antennas, nullptr,
                              {gnss::MissingAntenna::kNoOffset, 0.01});
  EXPECT_TRUE(lenient.antenna_offset_ecef_m(absent, t, com->position_m, 1, 5)->isZero());
}

// Broadcast orbit (antenna phase centre) against SP3 + offset, every 15 min
// of DOY 177 for every satellite with both; figures in docs/benchmarks.md.
TEST_F(PreciseOrbitEsbc, GivenBroadcastOrbitWhenComparedWithSp3ThenGpsWithinMetres) {
  auto nav = rinex::read_nav_file(kNav);
  ASSERT_TRUE(nav.ok()) << nav.error().message();
  gnss::EphemerisStore store(256);
  store.add_all(nav->data);
  gnss::PreciseStates with_pco(products_->orbit, &products_->clock, &products_->antennas, &store);
  gnss::PreciseStates com_only(products_->orbit, &products_->clock, nullptr, &store,
                               {gnss::MissingAntenna::kNoOffset, 0.01});
  struct Stat {
    double sum2 = 0.0;
    double max = 0.0;
    int n = 0;
  };
  std::map<std::pair<GnssSystem, bool>, Stat> stats;  // (system, with offset)
  int too_old = 0;
  for (const SatId sat : products_->orbit.satellites()) {
    for (int minute = 0; minute < 24 * 60; minute += 15) {
      const GpsTime t = at(0, 0) + Duration::from_minutes(minute);
      Result<gnss::SatState> bc = make_error(Errc::kNotFound, "none");
      // Within the age a receiver works with: 2 h from toe (Kepler), 15 min
      // from t_b (GLONASS); older ones (the nav file lacks Galileo uploads
      // for hours on some satellites) are left out and counted.
      if (sat.system == GnssSystem::kGlonass) {
        if (const auto* e = store.select_glonass(sat, t)) {
          if (std::abs((t - e->toe).to_seconds()) <= 900.0)
            bc = gnss::satellite_state(*e, t);
          else
            ++too_old;
        }
      } else if (const auto* e = store.select_kepler(sat, t)) {
        if (std::abs((t - e->toe).to_seconds()) <= 7200.0)
          bc = gnss::satellite_state(*e, t);
        else
          ++too_old;
      }
      if (!bc.ok())
        continue;
      const int band2 = sat.system == GnssSystem::kGalileo ? 5 : 2;
      auto precise = with_pco.antenna_state(sat, t, 1, band2);
      const bool has_pco = precise.ok();
      if (!has_pco)
        precise = com_only.antenna_state(sat, t, 1, band2);
      if (!precise.ok())
        continue;
      Stat& s = stats[{sat.system, has_pco}];
      const double d = (bc->position_m - precise->position_m).norm();
      s.sum2 += d * d;
      s.max = std::max(s.max, d);
      ++s.n;
    }
  }
  for (const auto& [key, s] : stats) {
    std::printf("%-8s %-22s n %4d  3D RMS %.3f m  max %.3f m\n",
                std::string(system_name(key.first)).c_str(),
                key.second ? "SP3 + ANTEX offset" : "SP3 centre of mass", s.n,
                std::sqrt(s.sum2 / s.n), s.max);
  }
  std::printf("left out: %d satellite-epochs with only an older ephemeris\n", too_old);
  const Stat& gps = stats[{GnssSystem::kGps, true}];
  ASSERT_GT(gps.n, 1000);  // 18 satellites x 96 epochs, less the unhealthy/absent
  EXPECT_LT(std::sqrt(gps.sum2 / gps.n), 2.0);
  EXPECT_LT(gps.max, 5.0);
  // Galileo, no ANTEX entry: the centre of mass, so the comparison includes
  // the antenna offset (~1 m, mostly along the body z axis).
  const Stat& gal = stats[{GnssSystem::kGalileo, false}];
  ASSERT_GT(gal.n, 1000);
  EXPECT_LT(std::sqrt(gal.sum2 / gal.n), 3.5);
}

}  // namespace
}  // namespace gici
