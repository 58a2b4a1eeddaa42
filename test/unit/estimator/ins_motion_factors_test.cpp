// Motion-constraint factors (motion_factors.hpp): Jacobians against central
// differences, and their residuals on the simulated car (ins_test_util.hpp:
// exact states of a car that does not slide; at rest while parked).
#include <gtest/gtest.h>

#include <array>

#include "gici/estimator/ins/earth.hpp"
#include "gici/estimator/ins/imu_factor.hpp"
#include "gici/estimator/ins/motion_factors.hpp"
#include "graph_test_util.hpp"
#include "ins_test_util.hpp"

namespace gici::ins {
namespace {

using graph::BlockKind;
using testing::CarTrajectory;
using testing::Truth;

struct Packed {
  std::array<double, 3> p{};
  std::array<double, 4> q{};
  std::array<double, 9> sb{};
};

Packed packed(const Truth& t, const ImuBias& b = {}) {
  Packed out;
  pack_state(NavState{t.p, t.v, t.r}, b, out.p.data(), out.q.data(), out.sb.data());
  return out;
}

TEST(MotionFactors, AnalyticJacobiansMatchCentralDifferences) {
  const CarTrajectory car;
  const Truth t = car.at(40.0);  // driving
  ImuBias b{Eigen::Vector3d(0.01, -0.02, 0.03), Eigen::Vector3d(0.1, 0.2, -0.1)};
  Packed x = packed(t, b);
  // Off the constraint so that every term of the Jacobian is exercised.
  x.sb[0] += 0.7;
  x.sb[1] -= 0.4;
  x.sb[2] += 0.3;
  NonHolonomicFactor nhc;
  ASSERT_TRUE(nhc.set(0.1, 0.05).ok());
  const auto cn =
      graph::testing::check_jacobians(nhc,
                                      {{BlockKind::kQuaternion, {x.q.begin(), x.q.end()}},
                                       {BlockKind::kVector, {x.sb.begin(), x.sb.end()}}},
                                      1e-6);
  EXPECT_LT(cn.max_abs_error, 1e-7 * cn.max_abs_value) << cn.max_abs_error;
  ZeroVelocityFactor zv;
  ASSERT_TRUE(zv.set(0.02).ok());
  const auto cz =
      graph::testing::check_jacobians(zv, {{BlockKind::kVector, {x.sb.begin(), x.sb.end()}}}, 1e-6);
  EXPECT_LT(cz.max_abs_error, 1e-7 * cz.max_abs_value);
  ZeroRateFactor zr;
  ASSERT_TRUE(zr.set(Eigen::Vector3d(0.011, -0.018, 0.031), 1e-3).ok());
  const auto cr =
      graph::testing::check_jacobians(zr,
                                      {{BlockKind::kQuaternion, {x.q.begin(), x.q.end()}},
                                       {BlockKind::kVector, {x.sb.begin(), x.sb.end()}}},
                                      1e-6);
  EXPECT_LT(cr.max_abs_error, 1e-7 * cr.max_abs_value) << cr.max_abs_error;
}

TEST(MotionFactors, GivenTheTrueStatesOfACarThenTheConstraintsHold) {
  const CarTrajectory car;
  // The simulated car's body frame is forward-left-up and it does not slide:
  // lateral and vertical body velocities vanish while it drives.
  NonHolonomicFactor nhc;
  ASSERT_TRUE(nhc.set(1.0, 1.0).ok());
  for (const double t : {30.0, 45.0, 60.0, 90.0}) {
    const Truth s = car.at(t);
    ASSERT_GT(s.v.norm(), 1.0);
    Packed x = packed(s);
    const double* params[2] = {x.q.data(), x.sb.data()};
    double r[2];
    ASSERT_TRUE(nhc.Evaluate(params, r, nullptr));
    EXPECT_LT(std::abs(r[0]), 1e-6) << t;
    EXPECT_LT(std::abs(r[1]), 1e-6) << t;
  }
  // Parked: the gyros read the earth's rotation plus the bias.
  const Truth parked = car.at(5.0);
  const ImuBias bias{Eigen::Vector3d(0.002, -0.001, 0.003), Eigen::Vector3d::Zero()};
  Packed x = packed(parked, bias);
  ZeroRateFactor zr;
  ASSERT_TRUE(zr.set(parked.gyro + bias.gyro_rad_s, 1e-4).ok());
  const double* params[2] = {x.q.data(), x.sb.data()};
  double r[3];
  ASSERT_TRUE(zr.Evaluate(params, r, nullptr));
  EXPECT_LT(Eigen::Map<Eigen::Vector3d>(r).norm(), 1e-6);
  EXPECT_FALSE(zr.set(Eigen::Vector3d::Zero(), 0.0).ok());
  EXPECT_FALSE(nhc.set(-1.0, 1.0).ok());
}

}  // namespace
}  // namespace gici::ins
