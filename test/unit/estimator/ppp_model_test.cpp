// The PPP observation model's Jacobian (ppp.hpp ppp_observation_model)
// against central differences, for code and phase.
#include <gtest/gtest.h>

#include <cmath>

#include "gici/estimator/gnss/ppp.hpp"

namespace gici::gnss {
namespace {

PppModelInput sample_input(bool phase) {
  PppModelInput in;
  in.sat_pco_ecef_m = Eigen::Vector3d(15600e3, 7540e3, 20140e3);
  in.receiver_marker_m = Eigen::Vector3d(3582104.73, 532590.16, 5232755.07);
  in.receiver_offset_ecef_m = Eigen::Vector3d(0.12, 0.02, 0.19);
  in.clock_m = 1234.5;
  in.sat_clock_m = -52.3;
  in.zhd_m = 2.31;
  in.zwd_m = 0.12;
  in.map_h = 1.8;
  in.map_w = 1.82;
  in.iono_m = 3.4;
  in.gamma = 1.6469;
  in.ambiguity_m = 7.7;
  in.windup_m = 0.03;
  in.pcv_m = 0.004;
  in.phase = phase;
  return in;
}

void check_jacobian(bool phase) {
  const PppModelInput in = sample_input(phase);
  const PppModelRow row = ppp_observation_model(in);
  // 1 m steps: the value is ~2e7 m, so smaller steps drown in rounding
  // (2e7 * 2.2e-16 / 2h); the truncation error is ~h^2 / range^2.
  const double h = 1.0;
  for (int k = 0; k < 3; ++k) {
    PppModelInput a = in, b = in;
    a.receiver_marker_m(k) += h;
    b.receiver_marker_m(k) -= h;
    const double numeric =
        (ppp_observation_model(a).value_m - ppp_observation_model(b).value_m) / (2 * h);
    EXPECT_NEAR(row.d_position(k), numeric, 1e-7) << "position " << k;
  }
  const auto scalar = [&](double PppModelInput::*field, double analytic, const char* name) {
    PppModelInput a = in, b = in;
    a.*field += h;
    b.*field -= h;
    const double numeric =
        (ppp_observation_model(a).value_m - ppp_observation_model(b).value_m) / (2 * h);
    EXPECT_NEAR(analytic, numeric, 1e-7) << name;
  };
  scalar(&PppModelInput::clock_m, row.d_clock, "clock");
  scalar(&PppModelInput::zwd_m, row.d_zwd, "zwd");
  scalar(&PppModelInput::iono_m, row.d_iono, "iono");
  scalar(&PppModelInput::ambiguity_m, row.d_ambiguity, "ambiguity");
}

TEST(PppObservationModel, GivenCodeWhenDifferentiatedNumericallyThenTheJacobianMatches) {
  check_jacobian(false);
  const PppModelRow row = ppp_observation_model(sample_input(false));
  EXPECT_DOUBLE_EQ(row.d_iono, 1.6469);  // code: +gamma I
  EXPECT_DOUBLE_EQ(row.d_ambiguity, 0.0);
}

TEST(PppObservationModel, GivenPhaseWhenDifferentiatedNumericallyThenTheJacobianMatches) {
  check_jacobian(true);
  const PppModelRow row = ppp_observation_model(sample_input(true));
  EXPECT_DOUBLE_EQ(row.d_iono, -1.6469);  // phase advance: -gamma I
  EXPECT_DOUBLE_EQ(row.d_ambiguity, 1.0);
}

TEST(PppObservationModel, GivenCodeAndPhaseThenTheyDifferByTwiceTheIonosphereAndTheAmbiguity) {
  const double code = ppp_observation_model(sample_input(false)).value_m;
  const double phase = ppp_observation_model(sample_input(true)).value_m;
  EXPECT_NEAR(phase - code, -2.0 * 1.6469 * 3.4 + 7.7 + 0.03, 1e-6);
}

TEST(PppSolverCreate, GivenNoSystemWhenCreatedThenInvalidArgument) {
  PreciseOrbit orbit;
  orbit.finalize();
  const PreciseStates states(orbit, nullptr, nullptr, nullptr);
  PppConfig config;
  config.use_gps = false;
  auto s = PppSolver::create(config, states);
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.error().code(), Errc::kInvalidArgument);
}

TEST(PppSolverCreate, GivenAmbiguityResolutionWithABadSettingWhenCreatedThenInvalidArgument) {
  PreciseOrbit orbit;
  orbit.finalize();
  const PreciseStates states(orbit, nullptr, nullptr, nullptr);
  PppConfig config;
  config.ambiguity_resolution = true;
  EXPECT_TRUE(PppSolver::create(config, states).ok());
  for (int k = 0; k < 3; ++k) {
    PppConfig bad = config;
    if (k == 0)
      bad.ar_guard_sigma = 0.0;
    else if (k == 1)
      bad.ar.min_fixed = 0;
    else
      bad.wide_lane_ar.ratio_threshold = 0.5;
    auto s = PppSolver::create(bad, states);
    ASSERT_FALSE(s.ok()) << k;
    EXPECT_EQ(s.error().code(), Errc::kInvalidArgument);
    EXPECT_NE(s.error().message().find("ambiguity resolution"), std::string::npos);
  }
}

}  // namespace
}  // namespace gici::gnss
