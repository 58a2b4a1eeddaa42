// The scenario simulator's truth trajectory and IMU: the analytic derivatives
// agree with finite differences of the trajectory, and a noise-free simulated
// IMU integrated by the estimator's pre-integration reproduces the truth.
#include <gtest/gtest.h>

#include <cmath>

#include "gici/core/constants.hpp"
#include "gici/estimator/ins/earth.hpp"
#include "gici/estimator/ins/preintegration.hpp"
#include "gici/estimator/ins/so3.hpp"
#include "gici/scenario/imu_sim.hpp"
#include "gici/scenario/trajectory.hpp"

namespace gici::scenario {
namespace {

TrajectoryConfig city_drive(double rate_hz) {
  TrajectoryConfig c;
  c.rate_hz = rate_hz;
  c.segments = {
      {.kind = SegmentKind::kStop, .duration_s = 3.0},
      {.kind = SegmentKind::kAccelerate, .speed_m_s = 12.0},
      {.kind = SegmentKind::kCruise, .distance_m = 60.0},
      {.kind = SegmentKind::kTurn, .angle_deg = 90.0, .radius_m = 30.0},
      {.kind = SegmentKind::kAccelerate, .speed_m_s = 7.0},
      {.kind = SegmentKind::kTurn, .angle_deg = -120.0, .radius_m = 15.0},
      {.kind = SegmentKind::kCruise, .duration_s = 20.0},
      {.kind = SegmentKind::kDecelerate},
      {.kind = SegmentKind::kStop, .duration_s = 5.0},
  };
  return c;
}

GpsTime start_time() {
  return GpsTime::from_week_tow(2176, 282600.0);
}

TEST(ScenarioTrajectory, GivenSegmentsWhenPlannedThenSpeedsHeadingsAndDurationFollowThem) {
  auto tr = Trajectory::create(city_drive(100.0));
  ASSERT_TRUE(tr.ok()) << tr.error().message();
  const auto& plan = tr->plan();
  ASSERT_EQ(plan.size(), 9U);
  // Accelerate 0 -> 12 at 1.5 m/s^2 with 1-s ramps: 8 s + 1 s.
  EXPECT_NEAR(plan[1].duration, 9.0, 1e-12);
  // Cruise 60 m at 12 m/s.
  EXPECT_NEAR(plan[2].duration, 5.0, 1e-12);
  const auto end_of = [&](std::size_t i) { return plan[i].t0 + plan[i].duration - 1e-9; };
  EXPECT_NEAR(tr->motion(end_of(1)).speed, 12.0, 1e-6);
  EXPECT_NEAR(tr->motion(end_of(3)).heading, (30.0 + 90.0) * kDegToRad, 1e-6);
  EXPECT_NEAR(tr->motion(end_of(5)).heading, (30.0 - 30.0) * kDegToRad, 1e-6);
  EXPECT_NEAR(tr->motion(end_of(7)).speed, 0.0, 1e-6);
  // The distance driven equals the integral of the speed.
  const TruthState last = tr->grid(tr->grid_size() - 1);
  EXPECT_NEAR(last.speed_m_s, 0.0, 1e-9);
  EXPECT_GT(last.distance_m, 150.0);
}

TEST(ScenarioTrajectory, GivenBadSegmentsWhenPlannedThenErrorsNameTheSegment) {
  TrajectoryConfig c;
  c.segments = {{.kind = SegmentKind::kTurn, .angle_deg = 90.0, .radius_m = 10.0}};
  auto tr = Trajectory::create(c);
  ASSERT_FALSE(tr.ok());
  EXPECT_NE(std::string(tr.error().message()).find("segment 0 (turn)"), std::string::npos)
      << tr.error().message();
  c.segments = {{.kind = SegmentKind::kAccelerate, .speed_m_s = 5.0},
                {.kind = SegmentKind::kStop, .duration_s = 1.0}};
  tr = Trajectory::create(c);
  ASSERT_FALSE(tr.ok());
  EXPECT_NE(std::string(tr.error().message()).find("segment 1 (stop)"), std::string::npos);
  c.segments.clear();
  EXPECT_FALSE(Trajectory::create(c).ok());
}

TEST(ScenarioTrajectory, GivenTheTruthWhenDifferentiatedNumericallyThenTheAnalyticRatesAgree) {
  auto tr = Trajectory::create(city_drive(100.0));
  ASSERT_TRUE(tr.ok());
  const double h = 1e-3;
  for (double t = 2.5; t < tr->duration_s() - 1.0; t += 1.37) {
    const TruthState a = tr->at(t - h);
    const TruthState b = tr->at(t + h);
    const TruthState m = tr->at(t);
    const Eigen::Vector3d v_num = (b.p_ecef_m - a.p_ecef_m) / (2 * h);
    const Eigen::Vector3d a_num = (b.v_ecef_m_s - a.v_ecef_m_s) / (2 * h);
    EXPECT_LT((v_num - m.v_ecef_m_s).norm(), 1e-5) << "t " << t;
    EXPECT_LT((a_num - m.a_ecef_m_s2).norm(), 1e-5) << "t " << t;
    // R_eb(t + h) = R_eb(t - h) Exp(2 h w_eb) to second order.
    const Eigen::Vector3d w_num = ins::so3_log(a.r_eb.transpose() * b.r_eb) / (2 * h);
    EXPECT_LT((w_num - m.omega_eb_b).norm(), 1e-6) << "t " << t;
    // The body stays close to level: roll and pitch within a few degrees.
    EXPECT_LT(std::abs(m.roll_rad), 5.0 * kDegToRad);
    EXPECT_LT(std::abs(m.pitch_rad), 2.0 * kDegToRad);
  }
}

TEST(ScenarioTrajectory, GivenAStandingCarThenTheImuSeesGravityAndTheEarthRate) {
  auto tr = Trajectory::create(city_drive(100.0));
  ASSERT_TRUE(tr.ok());
  const TruthState s = tr->grid(100);  // 1 s, standing
  // Level body: specific force straight up (-z in FRD) of normal gravity's size.
  EXPECT_NEAR(s.accel_m_s2.z(), -9.797, 2e-3);
  EXPECT_LT(s.accel_m_s2.head<2>().norm(), 1e-4);  // the normal field's tilt only
  EXPECT_NEAR(s.gyro_rad_s.norm(), ins::earth_rotation_ecef().norm(), 1e-12);
}

// Noise-free IMU -> pre-integration over 60 s of driving -> the truth end state.
double preintegrated_position_error(double rate_hz, double* velocity_error,
                                    double* attitude_error) {
  auto tr = Trajectory::create(city_drive(rate_hz));
  EXPECT_TRUE(tr.ok());
  ImuErrorConfig errors;
  errors.enabled = false;
  const ImuSimOutput imu = simulate_imu(*tr, start_time(), errors, 1);
  // Chained one-second intervals, as between GNSS epochs (the pre-integration
  // evaluates the gravitation with Simpson's rule over each interval).
  const auto to_sample = [](const SimImuSample& s) {
    ImuSample out;
    out.t = BoardTime::from_ns(s.time.ns());
    for (int i = 0; i < 3; ++i) {
      out.accel_m_s2[static_cast<std::size_t>(i)] = s.accel_m_s2[i];
      out.gyro_rad_s[static_cast<std::size_t>(i)] = s.gyro_rad_s[i];
    }
    return out;
  };
  const auto per_interval = static_cast<std::size_t>(std::lround(rate_hz));
  const std::size_t n_end = 60 * per_interval;
  if (n_end >= imu.samples.size()) {
    ADD_FAILURE() << "the drive is shorter than 60 s";
    return 1e9;
  }
  const ins::ImuBias zero{Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
  const TruthState s0 = tr->grid(0);
  ins::NavState j{s0.p_ecef_m, s0.v_ecef_m_s, s0.r_eb};
  ins::Preintegration pre;
  for (std::size_t k0 = 0; k0 < n_end; k0 += per_interval) {
    pre.reset(zero);
    for (std::size_t k = k0; k < k0 + per_interval; ++k) {
      const Status st = pre.add(to_sample(imu.samples[k]), to_sample(imu.samples[k + 1]));
      EXPECT_TRUE(st.ok()) << st.error().message();
    }
    j = pre.predict(j, zero);
  }
  const TruthState s1 = tr->grid(n_end);
  *velocity_error = (j.v_m_s - s1.v_ecef_m_s).norm();
  *attitude_error = ins::so3_log(j.r_eb.transpose() * s1.r_eb).norm();
  return (j.p_m - s1.p_ecef_m).norm();
}

// The pre-integration integrates each step with the mean of two samples
// (second order in the step), so what is left at the IMU rate is its own
// discretisation error, not a mismatch of models: it falls with the square
// of the rate, to under a millimetre over 60 s at 1 kHz.
TEST(ScenarioImu, GivenANoiseFreeImuWhenPreintegratedOverSixtySecondsThenItReproducesTheTruth) {
  double dv = 0.0, dtheta = 0.0;
  const double dp100 = preintegrated_position_error(100.0, &dv, &dtheta);
  std::printf("100 Hz, 60 s: position %.3g m, velocity %.3g m/s, attitude %.3g rad\n", dp100, dv,
              dtheta);
  EXPECT_LT(dp100, 0.05);
  const double dp400 = preintegrated_position_error(400.0, &dv, &dtheta);
  std::printf("400 Hz, 60 s: position %.3g m, velocity %.3g m/s, attitude %.3g rad\n", dp400, dv,
              dtheta);
  const double dp1000 = preintegrated_position_error(1000.0, &dv, &dtheta);
  std::printf("1000 Hz, 60 s: position %.3g m, velocity %.3g m/s, attitude %.3g rad\n", dp1000, dv,
              dtheta);
  EXPECT_LT(dp1000, 1e-3);
  EXPECT_LT(dv, 5e-5);
  EXPECT_LT(dtheta, 1e-7);
  // Second order: 2.5 times the rate, 6.25 times less error.
  EXPECT_GT(dp400 / dp1000, 4.5);
}

TEST(ScenarioImu, GivenTheSameSeedThenTheSamplesAreIdenticalAndAnotherSeedDiffers) {
  auto tr = Trajectory::create(city_drive(100.0));
  ASSERT_TRUE(tr.ok());
  ImuErrorConfig errors;
  errors.gyro_scale_ppm = 1000.0;
  errors.jitter_s = 1e-4;
  const ImuSimOutput a = simulate_imu(*tr, start_time(), errors, 42);
  const ImuSimOutput b = simulate_imu(*tr, start_time(), errors, 42);
  const ImuSimOutput c = simulate_imu(*tr, start_time(), errors, 43);
  ASSERT_EQ(a.samples.size(), b.samples.size());
  bool differs = false;
  for (std::size_t k = 0; k < a.samples.size(); ++k) {
    ASSERT_EQ(a.samples[k].accel_m_s2, b.samples[k].accel_m_s2);
    ASSERT_EQ(a.samples[k].gyro_rad_s, b.samples[k].gyro_rad_s);
    differs = differs || a.samples[k].gyro_rad_s != c.samples[k].gyro_rad_s;
  }
  EXPECT_TRUE(differs);
}

TEST(ScenarioImu, GivenTheDefaultErrorsThenTheWhiteNoiseMatchesTheBmi088Density) {
  TrajectoryConfig c;
  c.segments = {{.kind = SegmentKind::kStop, .duration_s = 200.0}};
  auto tr = Trajectory::create(c);
  ASSERT_TRUE(tr.ok());
  ImuErrorConfig errors;
  errors.noise.gyro_bias_random_walk = 0.0;
  errors.noise.accel_bias_random_walk = 0.0;
  const ImuSimOutput imu = simulate_imu(*tr, start_time(), errors, 7);
  double sum = 0.0, sum2 = 0.0;
  const TruthState s = tr->grid(0);
  for (const auto& x : imu.samples) {
    const double e = x.gyro_rad_s.x() - s.gyro_rad_s.x();
    sum += e;
    sum2 += e * e;
  }
  const double n = static_cast<double>(imu.samples.size());
  const double mean = sum / n;
  const double sigma = std::sqrt(sum2 / n - mean * mean);
  const double expected = errors.noise.gyro_noise_density * std::sqrt(100.0);
  EXPECT_NEAR(sigma / expected, 1.0, 0.02);
  EXPECT_NEAR(mean, imu.draws.turn_on_bias.gyro_rad_s.x(), 4 * expected / std::sqrt(n));
}

}  // namespace
}  // namespace gici::scenario

namespace gici::scenario {
namespace {

TEST(ScenarioTrajectory, GivenTimesJustPastTheEndsThenTheCarKeepsItsEndMotion) {
  TrajectoryConfig c;
  c.segments = {{.kind = SegmentKind::kAccelerate, .speed_m_s = 10.0},
                {.kind = SegmentKind::kCruise, .duration_s = 5.0}};
  auto tr = Trajectory::create(c);
  ASSERT_TRUE(tr.ok());
  const TruthState end = tr->at(tr->duration_s());
  const TruthState after = tr->at(tr->duration_s() + 0.5);
  EXPECT_NEAR((after.p_ecef_m - end.p_ecef_m).norm(), 5.0, 1e-6);
  EXPECT_LT((after.v_ecef_m_s - end.v_ecef_m_s).norm(), 1e-5);
  const TruthState before = tr->at(-0.5);
  EXPECT_LT((before.p_ecef_m - tr->grid(0).p_ecef_m).norm(), 1e-9);  // standing at the start
}

}  // namespace
}  // namespace gici::scenario
