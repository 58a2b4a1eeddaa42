// IMU pre-integration in ECEF against independent truths: published normal
// gravity values, a motionless IMU on the rotating earth, and an analytic
// trajectory (smooth ENU motion near Tokyo with turning attitude) whose exact
// IMU readings come from the strapdown equations; plus the bias Jacobians
// against re-integration and the covariance against a Monte-Carlo run.
#include <gtest/gtest.h>
#include <GeographicLib/NormalGravity.hpp>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "gici/core/alloc_counter.hpp"
#include "gici/core/geodesy.hpp"
#include "gici/estimator/ins/earth.hpp"
#include "gici/estimator/ins/preintegration.hpp"
#include "gici/estimator/ins/so3.hpp"
#include "ins_test_util.hpp"

namespace gici::ins {
namespace {

using testing::nav;
using testing::Trajectory;
using testing::Truth;

TEST(NormalGravity, EqualsTheWgs84DefiningValuesAtEquatorAndPoles) {
  // NIMA TR8350.2 table 3.4: gamma_e and gamma_p.
  EXPECT_NEAR(normal_gravity_m_s2(0.0, 0.0), 9.7803253359, 1e-10);
  EXPECT_NEAR(normal_gravity_m_s2(kHalfPi, 0.0), 9.8321849378, 1e-10);
  EXPECT_NEAR(normal_gravity_m_s2(-kHalfPi, 0.0), 9.8321849378, 1e-10);
}

TEST(NormalGravity, AgreesWithGeographicLibsExactNormalFieldNearTheSurface) {
  // GeographicLib evaluates the closed-form normal potential of the WGS 84
  // ellipsoid; the second-order height expansion must agree near the ground.
  const GeographicLib::NormalGravity& wgs84 = GeographicLib::NormalGravity::WGS84();
  double worst = 0.0;
  for (const double lat_deg : {-89.0, -60.0, -35.3, 0.0, 12.5, 35.3, 45.0, 78.9})
    for (const double h : {-100.0, 0.0, 60.0, 1000.0, 3000.0}) {
      double gy = 0.0, gz = 0.0;
      wgs84.Gravity(lat_deg, h, gy, gz);
      const double expected = std::hypot(gy, gz);
      worst = std::max(worst, std::abs(normal_gravity_m_s2(lat_deg * kDegToRad, h) - expected));
      // The ECEF vector: GeographicLib's gravity (with the centrifugal term).
      const Eigen::Vector3d p = geodetic_to_ecef(Geodetic{lat_deg * kDegToRad, 0.7, h});
      double gx_e = 0.0, gy_e = 0.0, gz_e = 0.0;
      wgs84.U(p.x(), p.y(), p.z(), gx_e, gy_e, gz_e);
      EXPECT_LT((gravity_ecef(p) - Eigen::Vector3d(gx_e, gy_e, gz_e)).norm(), 3e-7)
          << lat_deg << " " << h;
    }
  // The height expansion leaves 0.028 mGal at 3 km (measured), less below.
  EXPECT_LT(worst, 3e-7);
}

TEST(NormalGravity, DecreasesWithTheFreeAirGradientOverHeight) {
  // Free-air gradient 0.3086 mGal/m = 3.086e-6 s^-2.
  const double lat = 45.0 * kDegToRad;
  const double gradient =
      (normal_gravity_m_s2(lat, 0.0) - normal_gravity_m_s2(lat, 1000.0)) / 1000.0;
  EXPECT_NEAR(gradient, 3.086e-6, 0.002e-6);
}

TEST(NormalGravity, GravityVectorPointsDownTheEllipsoidNormalTiltedWithHeight) {
  const Geodetic site{35.3 * kDegToRad, 139.5 * kDegToRad, 60.0};
  const Eigen::Vector3d p = geodetic_to_ecef(site);
  const Eigen::Vector3d g_enu = rotation_ecef_to_enu(site) * gravity_ecef(p);
  EXPECT_NEAR(g_enu.x(), 0.0, 1e-12);
  // The small tilt of the normal field towards the equator with height.
  EXPECT_NEAR(g_enu.y(), -8.08e-9 * site.h_m * std::sin(2.0 * site.lat_rad), 1e-12);
  EXPECT_NEAR(g_enu.z(), -normal_gravity_m_s2(site.lat_rad, site.h_m), 1e-12);
}

// Pre-integrates exact samples at rate_hz over [t0, t0 + duration].
Preintegration integrate(const Trajectory& traj, double t0, double duration, double rate_hz,
                         const ImuBias& bias = {}, const Eigen::Vector3d& accel_offset = {0, 0, 0},
                         const Eigen::Vector3d& gyro_offset = {0, 0, 0}) {
  PreintegrationConfig config;
  config.max_samples = static_cast<int>(duration * rate_hz) + 2;
  Preintegration pre(config);
  pre.reset(bias);
  const int n = static_cast<int>(std::lround(duration * rate_hz));
  const double dt = duration / n;
  Truth prev = traj.at(t0);
  for (int k = 1; k <= n; ++k) {
    const Truth cur = traj.at(t0 + k * dt);
    EXPECT_TRUE(pre.add(dt, 0.5 * (prev.accel + cur.accel) + accel_offset,
                        0.5 * (prev.gyro + cur.gyro) + gyro_offset)
                    .ok());
    prev = cur;
  }
  return pre;
}

struct Errors {
  double p, v, r;
};
Errors compare(const NavState& a, const Truth& b) {
  return {(a.p_m - b.p).norm(), (a.v_m_s - b.v).norm(), so3_log(a.r_eb.transpose() * b.r).norm()};
}

TEST(Preintegration, MotionlessImuOnTheRotatingEarthStaysPut) {
  const Trajectory still(false);
  const Truth s = still.at(0.0);
  // The earth rate is seen by the gyro: 15 deg/h.
  EXPECT_NEAR(s.gyro.norm(), 7.292115e-5, 1e-12);
  const Preintegration pre = integrate(still, 0.0, 20.0, 200.0);
  const Errors e = compare(pre.predict(nav(s), {}), s);
  // Measured: 13 nm, 2e-11 m/s, 4e-13 rad after 20 s.
  EXPECT_LT(e.p, 1e-6);
  EXPECT_LT(e.v, 1e-9);
  EXPECT_LT(e.r, 1e-11);
  // Ignoring the earth's rotation would turn the attitude by 15 deg/h x 20 s
  // = 1.5e-3 rad and move the point by metres; the residual of the true
  // states stays at the rounding level.
  const Vector15 r = pre.residual(nav(s), {}, nav(s), {});
  EXPECT_LT(r.norm(), 1e-6);
}

TEST(Preintegration, PredictsAnAnalyticTrajectoryToSecondOrderInTheStep) {
  const Trajectory traj(true);
  const Truth s0 = traj.at(3.0);
  const Truth s1 = traj.at(4.0);
  const Errors e50 = compare(integrate(traj, 3.0, 1.0, 50.0).predict(nav(s0), {}), s1);
  const Errors e100 = compare(integrate(traj, 3.0, 1.0, 100.0).predict(nav(s0), {}), s1);
  const Errors e200 = compare(integrate(traj, 3.0, 1.0, 200.0).predict(nav(s0), {}), s1);
  // Measured at 200 Hz over 1 s: 0.47 um, 0.29 um/s, 0.11 urad.
  EXPECT_LT(e200.p, 1e-6);
  EXPECT_LT(e200.v, 1e-6);
  EXPECT_LT(e200.r, 3e-7);
  // Halving the step divides the error by about four (second order).
  EXPECT_GT(e50.p / e100.p, 3.0) << e50.p << " " << e100.p;
  EXPECT_GT(e100.p / e200.p, 3.0) << e100.p << " " << e200.p;
  EXPECT_GT(e50.r / e100.r, 3.5) << e50.r << " " << e100.r;
  EXPECT_GT(e100.r / e200.r, 3.5) << e100.r << " " << e200.r;
}

TEST(Preintegration, ResidualOfTheTrueStatesIsAtTheDiscretisationLevel) {
  const Trajectory traj(true);
  const Truth s0 = traj.at(10.0);
  const Truth s1 = traj.at(11.5);
  const Preintegration pre = integrate(traj, 10.0, 1.5, 200.0);
  const Vector15 r = pre.residual(nav(s0), {}, nav(s1), {});
  // Measured: 0.09 urad, 0.7 um/s, 1.6 um over 1.5 s at 200 Hz.
  EXPECT_LT(r.segment<3>(kRot).norm(), 3e-7);
  EXPECT_LT(r.segment<3>(kVel).norm(), 2e-6);
  EXPECT_LT(r.segment<3>(kPos).norm(), 5e-6);
  // A 1 cm error in the end position shows in the position residual.
  NavState wrong = nav(s1);
  wrong.p_m.x() += 0.01;
  EXPECT_NEAR(pre.residual(nav(s0), {}, wrong, {}).segment<3>(kPos).norm(), 0.01, 1e-5);
}

TEST(Preintegration, FirstOrderBiasCorrectionMatchesReintegration) {
  const Trajectory traj(true);
  const Eigen::Vector3d dbg(4e-4, -3e-4, 5e-4);   // rad/s
  const Eigen::Vector3d dba(0.02, -0.015, 0.01);  // m/s^2
  const Preintegration at_zero = integrate(traj, 0.0, 1.0, 200.0);
  for (const double scale : {1.0, 0.1}) {
    const ImuBias b{scale * dbg, scale * dba};
    const Preintegration exact = integrate(traj, 0.0, 1.0, 200.0, b);
    const double change_v = (exact.delta_v() - at_zero.delta_v()).norm();
    const double change_p = (exact.delta_p() - at_zero.delta_p()).norm();
    const double change_r = so3_log(at_zero.delta_r().transpose() * exact.delta_r()).norm();
    const double err_v = (at_zero.corrected_delta_v(b) - exact.delta_v()).norm();
    const double err_p = (at_zero.corrected_delta_p(b) - exact.delta_p()).norm();
    const double err_r = so3_log(at_zero.corrected_delta_r(b).transpose() * exact.delta_r()).norm();
    // What is left is second order in the bias change.
    EXPECT_LT(err_v, 0.01 * change_v) << scale;
    EXPECT_LT(err_p, 0.01 * change_p) << scale;
    EXPECT_LT(err_r, 0.01 * change_r) << scale;
  }
}

TEST(Preintegration, ReintegratesWhenTheBiasMovesFarAndThenEqualsAFreshIntegration) {
  const Trajectory traj(true);
  Preintegration pre = integrate(traj, 0.0, 1.0, 200.0);
  EXPECT_FALSE(
      pre.reintegrate_if_far(ImuBias{Eigen::Vector3d(1e-4, 0, 0), Eigen::Vector3d::Zero()}));
  const ImuBias far{Eigen::Vector3d(5e-3, 0, 0), Eigen::Vector3d(0, 0.1, 0)};
  EXPECT_TRUE(pre.reintegrate_if_far(far));
  const Preintegration fresh = integrate(traj, 0.0, 1.0, 200.0, far);
  EXPECT_LT((pre.delta_v() - fresh.delta_v()).norm(), 1e-12);
  EXPECT_LT((pre.delta_p() - fresh.delta_p()).norm(), 1e-12);
  EXPECT_LT((pre.dv_dbg() - fresh.dv_dbg()).norm(), 1e-12);
  EXPECT_LT((pre.covariance() - fresh.covariance()).norm(), 1e-15);
  EXPECT_EQ(pre.sample_count(), 200);
}

TEST(Preintegration, CovarianceMatchesMonteCarloOfTheNoiseDensities) {
  const Trajectory traj(true);
  constexpr double kRate = 100.0;
  constexpr int kSteps = 100;
  constexpr int kRuns = 4000;
  PreintegrationConfig config;
  config.max_samples = kSteps;
  std::vector<Truth> samples;
  for (int k = 0; k <= kSteps; ++k)
    samples.push_back(traj.at(k / kRate));
  auto run = [&](std::mt19937_64* rng) {
    Preintegration pre(config);
    std::normal_distribution<double> n(0.0, 1.0);
    const double sg = config.noise.gyro_noise_density * std::sqrt(kRate);
    const double sa = config.noise.accel_noise_density * std::sqrt(kRate);
    for (int k = 1; k <= kSteps; ++k) {
      Eigen::Vector3d a = 0.5 * (samples[k - 1].accel + samples[k].accel);
      Eigen::Vector3d g = 0.5 * (samples[k - 1].gyro + samples[k].gyro);
      if (rng != nullptr) {
        // One draw per statement: the order of a constructor's arguments is
        // unspecified, and the draws must go to the same axes on every compiler.
        for (int i = 0; i < 3; ++i)
          a[i] += sa * n(*rng);
        for (int i = 0; i < 3; ++i)
          g[i] += sg * n(*rng);
      }
      EXPECT_TRUE(pre.add(1.0 / kRate, a, g).ok());
    }
    return pre;
  };
  const Preintegration clean = run(nullptr);
  std::mt19937_64 rng(20261216);
  Eigen::Matrix<double, 9, 9> mc = Eigen::Matrix<double, 9, 9>::Zero();
  for (int i = 0; i < kRuns; ++i) {
    const Preintegration noisy = run(&rng);
    Eigen::Matrix<double, 9, 1> e;
    e.segment<3>(kRot) = so3_log(clean.delta_r().transpose() * noisy.delta_r());
    e.segment<3>(kVel) = noisy.delta_v() - clean.delta_v();
    e.segment<3>(kPos) = noisy.delta_p() - clean.delta_p();
    mc += e * e.transpose();
  }
  mc /= kRuns;
  const Eigen::Matrix<double, 9, 9> model = clean.covariance().topLeftCorner<9, 9>();
  // Each entry, normalised by the standard deviations, within 0.1: the
  // sampling error of a variance estimated from N runs is sqrt(2 / N) of it,
  // 0.022 at 4000 runs (at 1000 runs, 0.045, the bound was 2.2 sigma, and one
  // of the 81 entries went past it with another draw order), that of a
  // normalised covariance at most as large.
  for (int r = 0; r < 9; ++r)
    for (int c = 0; c < 9; ++c) {
      const double norm = std::sqrt(model(r, r) * model(c, c));
      EXPECT_NEAR(mc(r, c) / norm, model(r, c) / norm, 0.1) << r << "," << c;
    }
  // The bias block grows with the random walk: variance rw^2 * T.
  const double rw = config.noise.gyro_bias_random_walk;
  EXPECT_NEAR(clean.covariance()(kBg, kBg), rw * rw * 1.0, 1e-12 * rw * rw);
}

TEST(Preintegration, RejectsBadStepsAndLeavesTheIntervalUnchanged) {
  PreintegrationConfig config;
  config.max_samples = 2;
  Preintegration pre(config);
  const Eigen::Vector3d a(0, 0, 9.8), g(0, 0, 0.1);
  ASSERT_TRUE(pre.add(0.005, a, g).ok());
  const Eigen::Vector3d v = pre.delta_v();
  const Status zero = pre.add(0.0, a, g);
  ASSERT_FALSE(zero.ok());
  EXPECT_NE(zero.error().message().find("time went backwards"), std::string_view::npos);
  EXPECT_FALSE(pre.add(-0.005, a, g).ok());
  EXPECT_FALSE(pre.add(2.0, a, g).ok());
  EXPECT_FALSE(pre.add(0.005, Eigen::Vector3d(NAN, 0, 0), g).ok());
  EXPECT_FALSE(pre.add(0.005, a, Eigen::Vector3d(0, INFINITY, 0)).ok());
  EXPECT_EQ(pre.sample_count(), 1);
  EXPECT_EQ(pre.delta_v(), v);
  ASSERT_TRUE(pre.add(0.005, a, g).ok());
  const Status full = pre.add(0.005, a, g);
  ASSERT_FALSE(full.ok());
  EXPECT_EQ(full.error().code(), Errc::kOverflow);
  EXPECT_EQ(pre.sample_count(), 2);
}

TEST(Preintegration, AddingSamplesAndPredictingAllocatesNothing) {
  const Trajectory traj(true);
  PreintegrationConfig config;
  config.max_samples = 400;
  Preintegration pre(config);
  std::vector<Truth> samples;
  for (int k = 0; k <= 400; ++k)
    samples.push_back(traj.at(k / 200.0));
  const NavState start = nav(samples[0]);
  alloc::Mark mark;
  pre.reset({});
  for (int k = 1; k <= 400; ++k)
    ASSERT_TRUE(pre.add(0.005, samples[k].accel, samples[k].gyro).ok());
  const NavState end = pre.predict(start, {});
  const Vector15 r = pre.residual(start, {}, end, {});
  pre.reintegrate(ImuBias{Eigen::Vector3d(1e-3, 0, 0), Eigen::Vector3d::Zero()});
  EXPECT_EQ(mark.thread_allocations(), 0u);
  EXPECT_LT(r.norm(), 1e-6);
}

}  // namespace
}  // namespace gici::ins
