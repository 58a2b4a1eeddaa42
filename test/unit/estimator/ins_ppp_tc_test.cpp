// PPP tight coupling (ppp_ins.hpp, ppp.hpp motion model): the linearised
// transition of the INS error states against central differences of the
// pre-integration's own prediction, its noise, the attitude column of a PPP
// observation of the antenna on a lever arm, and the motion model's start
// and prediction on the analytic car drive of ins_test_util.hpp (exact IMU
// readings: the prediction follows the truth).
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>

#include "gici/estimator/gnss/ppp.hpp"
#include "gici/estimator/ins/ppp_ins.hpp"
#include "gici/estimator/ins/so3.hpp"
#include "ins_test_util.hpp"

namespace gici::ins {
namespace {

using gnss::PppMatrix15;
using gnss::PppVector15;
using testing::nav;
using testing::Trajectory;
using testing::Truth;

Preintegration drive_interval(const Trajectory& traj, double t0, double duration, double rate_hz) {
  PreintegrationConfig config;
  config.max_samples = static_cast<int>(duration * rate_hz) + 2;
  Preintegration pre(config);
  pre.reset(ImuBias{Eigen::Vector3d(1e-4, -2e-4, 3e-4), Eigen::Vector3d(0.02, -0.01, 0.03)});
  const int n = static_cast<int>(std::lround(duration * rate_hz));
  const double dt = duration / n;
  Truth prev = traj.at(t0);
  for (int k = 1; k <= n; ++k) {
    const Truth cur = traj.at(t0 + k * dt);
    EXPECT_TRUE(pre.add(dt, 0.5 * (prev.accel + cur.accel), 0.5 * (prev.gyro + cur.gyro)).ok());
    prev = cur;
  }
  return pre;
}

// State i moved along error-state direction k by eps.
void perturb(int k, double eps, NavState* s, ImuBias* b) {
  Eigen::Vector3d d = Eigen::Vector3d::Zero();
  d(k % 3) = eps;
  switch (k / 3) {
    case 0:
      s->p_m += d;
      break;
    case 1:
      s->r_eb = so3_exp(d) * s->r_eb;
      break;
    case 2:
      s->v_m_s += d;
      break;
    case 3:
      b->gyro_rad_s += d;
      break;
    default:
      b->accel_m_s2 += d;
  }
}

// The error of (s, b) against (ref, rb) in the order p, theta, v, bg, ba.
PppVector15 difference(const NavState& s, const ImuBias& b, const NavState& ref,
                       const ImuBias& rb) {
  PppVector15 e;
  e << s.p_m - ref.p_m, so3_log(s.r_eb * ref.r_eb.transpose()), s.v_m_s - ref.v_m_s,
      b.gyro_rad_s - rb.gyro_rad_s, b.accel_m_s2 - rb.accel_m_s2;
  return e;
}

TEST(PppTcTransition,
     GivenAOneSecondIntervalOfADriveWhenEachStateIsPerturbedThenPhiMatchesCentralDifferences) {
  const Trajectory traj(true);
  const Preintegration pre = drive_interval(traj, 14.0, 1.0, 200.0);
  const NavState i = nav(traj.at(14.0));
  const ImuBias bias = pre.linearisation_bias();
  PppMatrix15 phi, q;
  NavState j;
  ins_transition(pre, i, bias, &phi, &q, &j);
  // Steps per block: position and velocity in metres, angles and biases small.
  const double eps[5] = {1e-2, 1e-5, 1e-3, 1e-6, 1e-4};
  for (int k = 0; k < 15; ++k) {
    const double h = eps[k / 3];
    NavState sp = i, sm = i;
    ImuBias bp = bias, bm = bias;
    perturb(k, h, &sp, &bp);
    perturb(k, -h, &sm, &bm);
    const PppVector15 numeric = (difference(pre.predict(sp, bp), bp, j, bias) -
                                 difference(pre.predict(sm, bm), bm, j, bias)) /
                                (2.0 * h);
    for (int r = 0; r < 15; ++r) {
      // The residual's gravitation gradient is the point mass (0.1 % of it).
      const double tol = 2e-3 * std::max(1.0, std::abs(numeric(r))) + 1e-6;
      EXPECT_NEAR(phi(r, k), numeric(r), tol) << "row " << r << " column " << k;
    }
  }
}

TEST(PppTcTransition, GivenAnIntervalThenTheNoiseIsSymmetricPositiveAndGrowsWithTheInterval) {
  const Trajectory traj(true);
  const Preintegration short_pre = drive_interval(traj, 14.0, 1.0, 200.0);
  const Preintegration long_pre = drive_interval(traj, 14.0, 30.0, 200.0);
  const NavState i = nav(traj.at(14.0));
  PppMatrix15 phi, q_short, q_long;
  NavState j;
  ins_transition(short_pre, i, short_pre.linearisation_bias(), &phi, &q_short, &j);
  ins_transition(long_pre, i, long_pre.linearisation_bias(), &phi, &q_long, &j);
  EXPECT_LT((q_short - q_short.transpose()).norm(), 1e-12 * q_short.norm());
  const Eigen::SelfAdjointEigenSolver<PppMatrix15> eig(q_short);
  EXPECT_GT(eig.eigenvalues().minCoeff(), 0.0);
  // Position noise over 30 s of BMI088 noise: far above 1 s (random walk
  // of velocity integrated: ~t^3).
  const double pos_long = q_long.block<3, 3>(0, 0).trace();
  const double pos_short = q_short.block<3, 3>(0, 0).trace();
  EXPECT_GT(pos_long, 1000.0 * pos_short);
}

TEST(PppTcObservation, GivenAnAntennaOnALeverArmThenTheAttitudeColumnMatchesCentralDifferences) {
  const Trajectory traj(true);
  const Truth s = traj.at(20.0);
  const Eigen::Vector3d lever_b(0.4, 0.0, -1.1);
  gnss::PppModelInput in;
  const Eigen::Vector3d up = s.p.normalized();
  in.sat_pco_ecef_m =
      s.p + 2.0e7 * (0.7 * up + 0.7 * Eigen::Vector3d::UnitZ().cross(up)).normalized();
  in.phase = true;
  const auto model_at = [&](const Eigen::Vector3d& theta) {
    gnss::PppModelInput x = in;
    x.receiver_marker_m = s.p + so3_exp(theta) * s.r * lever_b;
    return gnss::ppp_observation_model(x);
  };
  const gnss::PppModelRow row = model_at(Eigen::Vector3d::Zero());
  const Eigen::Vector3d lever = s.r * lever_b;
  const Eigen::Vector3d d_theta = lever.cross(row.d_position);  // as the filter uses it
  for (int k = 0; k < 3; ++k) {
    const double h = 1e-3;  // 1.2 mm at the antenna: above the rounding of a 2e7 m range
    Eigen::Vector3d d = Eigen::Vector3d::Zero();
    d(k) = h;
    const double numeric = (model_at(d).value_m - model_at(-d).value_m) / (2.0 * h);
    EXPECT_NEAR(d_theta(k), numeric, 1e-5) << "axis " << k;
  }
  EXPECT_GT(d_theta.norm(), 0.1);  // the lever arm is seen
}

TEST(PppTcMotion,
     GivenAParkedStartThenADriveWhenStartedFromAGnssFixThenThePredictionFollowsTheTruth) {
  const testing::CarTrajectory traj;  // 20 s parked, then the drive
  PppInsConfig config;
  config.lever_arm_body_m = Eigen::Vector3d(0.4, 0.0, -1.1);
  auto created = PppInsMotion::create(config);
  ASSERT_TRUE(created.ok());
  PppInsMotion& motion = **created;
  const double rate = 200.0;
  double t = 0.0;
  std::size_t k = 0;
  const auto gps = [](double seconds) { return GpsTime::from_week_tow(2200, 1000.0 + seconds); };
  // Every sample up to and including the first past `until`.
  const auto feed_to = [&](double until) {
    for (; t <= until; ++k) {
      t = static_cast<double>(k) / rate;
      const Truth s = traj.at(t);
      ImuSample sample;
      sample.t = BoardTime::from_ns(gps(t).ns());
      for (int a = 0; a < 3; ++a) {
        sample.accel_m_s2[static_cast<std::size_t>(a)] = s.accel(a);
        sample.gyro_rad_s[static_cast<std::size_t>(a)] = s.gyro(a);
      }
      ASSERT_TRUE(motion.add_imu(sample).ok());
    }
  };
  gnss::PppSolution sol;
  sol.status = gnss::PppStatus::kFloat;
  gnss::PppMotionStep step;
  int predicted = 0;
  for (int epoch = 1; epoch <= 60; ++epoch) {
    const double te = epoch;
    feed_to(te);
    const Truth s = traj.at(te);
    const Eigen::Vector3d antenna = s.p + s.r * config.lever_arm_body_m;
    motion.set_gnss(gps(te), antenna, s.v, true);
    if (motion.status() != PppInsStatus::kCoupled) {
      EXPECT_FALSE(motion.predict(gps(te), &step));
      sol.time = gps(te);
      sol.position_ecef_m = antenna;
      gnss::PppMotionStart start;
      if (motion.corrected(gps(te), false, sol, gnss::PppVector15::Zero(), &start)) {
        EXPECT_LT((start.lever_ecef_m - s.r * config.lever_arm_body_m).norm(), 0.02);
        EXPECT_GT(te, 20.0);  // not before the car moves
      }
      continue;
    }
    ASSERT_TRUE(motion.predict(gps(te), &step));
    ++predicted;
    // Exact readings; roll/pitch from the alignment, heading from the
    // velocity at the start (within about a degree while the car
    // accelerates: 0.17 m/s^2 of gravity and acceleration turned aside, so
    // under 0.1 m over a 1 s prediction) -- the first predictions follow the truth.
    if (predicted <= 5) {
      EXPECT_LT((step.position_m - s.p).norm(), 0.1) << "epoch " << epoch;
    }
    // A position fix: the correction is applied to the model's state.
    gnss::PppVector15 dx = gnss::PppVector15::Zero();
    dx.head<3>() = s.p - step.position_m;
    (void)motion.corrected(gps(te), true, sol, dx, nullptr);
    RtkInsState now;
    ASSERT_TRUE(motion.newest(&now));
    EXPECT_LT((now.state.p_m - s.p).norm(), 1e-6);
  }
  EXPECT_GT(predicted, 10);
  EXPECT_EQ(motion.counters().starts, 1U);
}

}  // namespace
}  // namespace gici::ins
