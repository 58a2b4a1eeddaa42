// Tight-coupling factors (tight_factors.hpp): analytic Jacobians against
// central differences, and the residuals of exact measurements (a simulated
// satellite in a GPS-like orbit, the analytic car trajectory of
// ins_test_util.hpp) are zero.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <vector>

#include "gici/core/constants.hpp"
#include "gici/estimator/ins/earth.hpp"
#include "gici/estimator/ins/imu_factor.hpp"
#include "gici/estimator/ins/so3.hpp"
#include "gici/estimator/ins/tight_factors.hpp"
#include "graph_test_util.hpp"
#include "ins_test_util.hpp"

namespace gici::ins {
namespace {

using graph::BlockKind;
using testing::nav;
using testing::Trajectory;
using testing::Truth;

const Eigen::Vector3d kLever(0.10, -0.05, 0.65);
constexpr double kOmegaOverC = gps::kEarthRotation_rad_s / kSpeedOfLight_m_s;

struct Packed {
  std::array<double, 3> p{};
  std::array<double, 4> q{};
  std::array<double, 9> sb{};
  std::array<double, kTcClockBlockSize> clk{};
};

Packed packed(const NavState& s, const ImuBias& b) {
  Packed out;
  pack_state(s, b, out.p.data(), out.q.data(), out.sb.data());
  for (int k = 0; k < kTcClockGroups; ++k)
    out.clk[static_cast<std::size_t>(k)] = 1000.0 * (k + 1);
  out.clk[kTcClockGroups] = -35.0;
  return out;
}

// A satellite 20,000 km up, moving at 3.9 km/s across the line of sight.
struct Satellite {
  Eigen::Vector3d p, v;
};
Satellite satellite_above(const Eigen::Vector3d& receiver) {
  const Eigen::Vector3d up = receiver.normalized();
  const Eigen::Vector3d east = Eigen::Vector3d::UnitZ().cross(up).normalized();
  Satellite s;
  s.p = receiver + 2.0e7 * (0.8 * up + 0.6 * east).normalized();
  s.v = 3900.0 * up.cross(east);
  return s;
}

Eigen::Vector3d antenna_position(const Truth& s) {
  return s.p + s.r * kLever;
}
Eigen::Vector3d antenna_velocity(const Truth& s) {
  const Eigen::Vector3d w_eb = s.gyro - s.r.transpose() * earth_rotation_ecef();
  return s.v + s.r * w_eb.cross(kLever);
}

TEST(TightFactors, GivenExactMeasurementsThenTheResidualsAreZero) {
  const Trajectory traj(true);
  const Truth s = traj.at(12.0);
  const Packed x = packed(nav(s), ImuBias{});
  const Satellite sat = satellite_above(s.p);
  const Eigen::Vector3d ra = antenna_position(s), va = antenna_velocity(s);
  const double sagnac = kOmegaOverC * (sat.p.x() * ra.y() - sat.p.y() * ra.x());
  const double rho = (sat.p - ra).norm();
  PseudorangeFactor pr;
  ASSERT_TRUE(pr.set(sat.p, rho + sagnac + x.clk[2], 2.0, 2, kLever).ok());
  const double* params[4] = {x.p.data(), x.q.data(), x.clk.data(), nullptr};
  double e = 1.0;
  ASSERT_TRUE(pr.Evaluate(params, &e, nullptr));
  EXPECT_NEAR(e, 0.0, 1e-7);
  EXPECT_NEAR(pr.residual_m(x.p.data(), x.q.data(), x.clk.data()), 0.0, 1e-6);

  const Eigen::Vector3d u = (sat.p - ra).normalized();
  const double sagnac_rate = kOmegaOverC * (sat.v.x() * ra.y() + sat.p.x() * va.y() -
                                            sat.v.y() * ra.x() - sat.p.y() * va.x());
  RangeRateFactor rr;
  ASSERT_TRUE(rr.set(sat.p, sat.v, u.dot(sat.v - va) + sagnac_rate + x.clk[kTcClockGroups], 0.05,
                     kLever, s.gyro)
                  .ok());
  const double* rparams[4] = {x.p.data(), x.q.data(), x.sb.data(), x.clk.data()};
  ASSERT_TRUE(rr.Evaluate(rparams, &e, nullptr));
  EXPECT_NEAR(e, 0.0, 1e-6);
}

TEST(TightFactors, GivenAnOffsetStateThenAnalyticJacobiansMatchCentralDifferences) {
  const Trajectory traj(true);
  const Truth s = traj.at(7.0);
  NavState off = nav(s);
  off.r_eb = so3_exp(Eigen::Vector3d(0.03, -0.02, 0.2)) * off.r_eb;
  off.v_m_s += Eigen::Vector3d(0.2, -0.1, 0.05);
  off.p_m += Eigen::Vector3d(3.0, -2.0, 1.0);
  const Packed x =
      packed(off, ImuBias{Eigen::Vector3d(1e-3, -2e-3, 3e-3), Eigen::Vector3d::Zero()});
  const Satellite sat = satellite_above(s.p);

  PseudorangeFactor pr;
  ASSERT_TRUE(pr.set(sat.p, 2.1e7, 3.0, 1, kLever).ok());
  const auto cp =
      graph::testing::check_jacobians(pr,
                                      {{BlockKind::kVector, {x.p.begin(), x.p.end()}},
                                       {BlockKind::kQuaternion, {x.q.begin(), x.q.end()}},
                                       {BlockKind::kVector, {x.clk.begin(), x.clk.end()}}},
                                      1e-3);
  // Steps of 1 mm on a 2e7 m range: each residual carries a rounding of
  // 2.2e-16 * 2.1e7 m / 3 m, so a difference quotient is good to about
  // 2 * 1.5e-9 / 2e-3 = 1.5e-6 (the third-order term, lever * h^2 / 6, is 1e-7).
  EXPECT_LT(cp.max_abs_error, 3e-6) << cp.max_abs_error;
  EXPECT_GT(cp.max_abs_value, 0.3);

  RangeRateFactor rr;
  ASSERT_TRUE(rr.set(sat.p, sat.v, 120.0, 0.1, kLever, Eigen::Vector3d(0.4, -0.3, 0.9)).ok());
  const auto cr =
      graph::testing::check_jacobians(rr,
                                      {{BlockKind::kVector, {x.p.begin(), x.p.end()}},
                                       {BlockKind::kQuaternion, {x.q.begin(), x.q.end()}},
                                       {BlockKind::kVector, {x.sb.begin(), x.sb.end()}},
                                       {BlockKind::kVector, {x.clk.begin(), x.clk.end()}}},
                                      1e-4);
  EXPECT_LT(cr.max_abs_error, 1e-6 * cr.max_abs_value) << cr.max_abs_error;

  ClockFactor clock;
  ASSERT_TRUE(clock.set(0.25, 4.0, 0.5).ok());
  Packed y = x;
  for (double& c : y.clk)
    c += 3.7;
  y.clk[kTcClockGroups] += 0.4;
  const auto cc =
      graph::testing::check_jacobians(clock,
                                      {{BlockKind::kVector, {x.clk.begin(), x.clk.end()}},
                                       {BlockKind::kVector, {y.clk.begin(), y.clk.end()}}},
                                      1e-3);
  EXPECT_LT(cc.max_abs_error, 1e-8 * cc.max_abs_value) << cc.max_abs_error;
}

TEST(TightFactors, GivenTheAntennaLinkThenExactBlocksGiveZeroAndJacobiansMatch) {
  const Trajectory traj(true);
  const Truth s = traj.at(9.0);
  const Packed x = packed(nav(s), ImuBias{});
  AntennaLinkFactor link;
  ASSERT_TRUE(link.set(kLever, s.gyro, 0.001, 0.01).ok());
  const Eigen::Vector3d pa = antenna_position(s), va = antenna_velocity(s);
  const double* params[5] = {x.p.data(), x.q.data(), x.sb.data(), pa.data(), va.data()};
  std::array<double, 6> e{};
  ASSERT_TRUE(link.Evaluate(params, e.data(), nullptr));
  for (double v : e)
    EXPECT_NEAR(v, 0.0, 1e-6);  // 1 nm and 10 nm/s: the ECEF coordinates' rounding
  NavState off = nav(s);
  off.r_eb = so3_exp(Eigen::Vector3d(0.02, 0.01, -0.1)) * off.r_eb;
  const Packed y =
      packed(off, ImuBias{Eigen::Vector3d(2e-3, 1e-3, -1e-3), Eigen::Vector3d::Zero()});
  const auto c =
      graph::testing::check_jacobians(link,
                                      {{BlockKind::kVector, {y.p.begin(), y.p.end()}},
                                       {BlockKind::kQuaternion, {y.q.begin(), y.q.end()}},
                                       {BlockKind::kVector, {y.sb.begin(), y.sb.end()}},
                                       {BlockKind::kVector, {pa.data(), pa.data() + 3}},
                                       {BlockKind::kVector, {va.data(), va.data() + 3}}},
                                      1e-4);
  // Steps of 0.1 mm on 6e6 m coordinates weighted by 1000/m: rounding
  // 1e-9 m * 1000 / 2e-4 = 5e-3 on entries of 1000.
  EXPECT_LT(c.max_abs_error, 1e-5 * c.max_abs_value) << c.max_abs_error;
}

TEST(TightFactors, GivenAClockFollowingItsDriftThenTheClockResidualIsZero) {
  ClockFactor clock;
  ASSERT_TRUE(clock.set(0.5, 1.0, 1.0).ok());
  std::array<double, kTcClockBlockSize> a{}, b{};
  for (int k = 0; k < kTcClockGroups; ++k) {
    a[static_cast<std::size_t>(k)] = 100.0 * k;
    b[static_cast<std::size_t>(k)] = 100.0 * k + 0.5 * (20.0 + 22.0) * 0.5;
  }
  a[kTcClockGroups] = 20.0;
  b[kTcClockGroups] = 22.0;
  const double* params[2] = {a.data(), b.data()};
  std::array<double, kTcClockBlockSize> r{};
  ASSERT_TRUE(clock.Evaluate(params, r.data(), nullptr));
  for (int k = 0; k < kTcClockGroups; ++k)
    EXPECT_NEAR(r[static_cast<std::size_t>(k)], 0.0, 1e-12);
  EXPECT_NEAR(r[kTcClockGroups], 2.0 / std::sqrt(0.5), 1e-12);
}

TEST(TightFactors, GivenBadInputThenSetRefusesIt) {
  PseudorangeFactor pr;
  EXPECT_FALSE(pr.set(Eigen::Vector3d(NAN, 0, 0), 2e7, 1.0, 0, kLever).ok());
  EXPECT_FALSE(pr.set(Eigen::Vector3d(2e7, 0, 0), 2e7, 0.0, 0, kLever).ok());
  EXPECT_FALSE(pr.set(Eigen::Vector3d(2e7, 0, 0), 2e7, 1.0, kTcClockGroups, kLever).ok());
  RangeRateFactor rr;
  EXPECT_FALSE(rr.set(Eigen::Vector3d(2e7, 0, 0), Eigen::Vector3d::Zero(), NAN, 0.1, kLever,
                      Eigen::Vector3d::Zero())
                   .ok());
  ClockFactor c;
  EXPECT_FALSE(c.set(0.0, 1.0, 1.0).ok());
  EXPECT_FALSE(c.set(1.0, -1.0, 1.0).ok());
}

}  // namespace
}  // namespace gici::ins
