// Factor-graph factors: manifold arithmetic against Ceres' QuaternionManifold,
// and every analytic Jacobian against central differences.
#include <ceres/manifold.h>
#include <gtest/gtest.h>

#include <random>

#include "gici/core/alloc_counter.hpp"
#include "gici/estimator/graph/block_math.hpp"
#include "gici/estimator/graph/factors.hpp"
#include "graph_test_util.hpp"

namespace gici::graph {
namespace {

using testing::check_jacobians;
using testing::quaternion_from_rotation_vector;
using testing::TestBlock;

SqrtInformation random_sqrt_information(std::mt19937& rng, int n) {
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  SqrtInformation w = SqrtInformation::Zero();
  for (int i = 0; i < n; ++i) {
    w(i, i) = 1.0 + std::abs(u(rng)) * 4.0;
    for (int j = i + 1; j < n; ++j) {
      w(i, j) = u(rng);
    }
  }
  return w;
}

// Bound on |analytic - central difference| for h = 1e-6: truncation h^2 times
// third derivatives of order 1, plus rounding eps/h of order 1e-10.
constexpr double kJacobianBound = 1e-7;

TEST(GraphBlockMath, GivenQuaternionsWhenPlusAndMinusThenTheyMatchCeresQuaternionManifold) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  ceres::QuaternionManifold manifold;
  for (int trial = 0; trial < 50; ++trial) {
    const auto x = quaternion_from_rotation_vector(2 * u(rng), 2 * u(rng), 2 * u(rng));
    const double d[3] = {0.4 * u(rng), 0.4 * u(rng), 0.4 * u(rng)};
    double ours[4];
    double theirs[4];
    block_plus(BlockKind::kQuaternion, 4, x.data(), d, ours);
    ASSERT_TRUE(manifold.Plus(x.data(), d, theirs));
    for (int i = 0; i < 4; ++i) {
      EXPECT_NEAR(ours[i], theirs[i], 1e-15);
    }
    double back_ours[3];
    double back_theirs[3];
    block_minus(BlockKind::kQuaternion, 4, ours, x.data(), back_ours);
    ASSERT_TRUE(manifold.Minus(ours, x.data(), back_theirs));
    for (int i = 0; i < 3; ++i) {
      EXPECT_NEAR(back_ours[i], back_theirs[i], 1e-14);
      EXPECT_NEAR(back_ours[i], d[i], 1e-14);
    }
    double p_ours[12];
    double p_theirs[12];
    block_plus_jacobian(BlockKind::kQuaternion, 4, x.data(), p_ours);
    ASSERT_TRUE(manifold.PlusJacobian(x.data(), p_theirs));
    for (int i = 0; i < 12; ++i) {
      EXPECT_NEAR(p_ours[i], p_theirs[i], 1e-15);
    }
  }
}

TEST(GraphBlockMath, GivenRotationsWhenMinusJacobianThenItMatchesCentralDifferences) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  double worst = 0.0;
  for (int trial = 0; trial < 50; ++trial) {
    const auto y = quaternion_from_rotation_vector(2 * u(rng), 2 * u(rng), 2 * u(rng));
    const auto x = quaternion_from_rotation_vector(2 * u(rng), 2 * u(rng), 2 * u(rng));
    double jac[9];
    block_minus_jacobian(BlockKind::kQuaternion, 4, y.data(), x.data(), jac);
    const double h = 1e-6;
    for (int i = 0; i < 3; ++i) {
      double d[3] = {0, 0, 0};
      double yp[4], ym[4], ep[3], em[3];
      d[i] = h;
      block_plus(BlockKind::kQuaternion, 4, y.data(), d, yp);
      d[i] = -h;
      block_plus(BlockKind::kQuaternion, 4, y.data(), d, ym);
      block_minus(BlockKind::kQuaternion, 4, yp, x.data(), ep);
      block_minus(BlockKind::kQuaternion, 4, ym, x.data(), em);
      for (int row = 0; row < 3; ++row) {
        worst = std::max(worst, std::abs((ep[row] - em[row]) / (2 * h) - jac[3 * row + i]));
      }
    }
  }
  EXPECT_LT(worst, kJacobianBound);
}

TEST(GraphFactors, GivenVectorPseudoMeasurementWhenJacobianThenCentralDifferencesAgree) {
  std::mt19937 rng(1);
  std::normal_distribution<double> n(0.0, 10.0);
  PseudoMeasurementFactor f;
  const std::vector<double> z = {n(rng), n(rng), n(rng), n(rng), n(rng)};
  ASSERT_TRUE(f.set(BlockKind::kVector, 5, z, random_sqrt_information(rng, 5)).ok());
  const auto check =
      check_jacobians(f, {{BlockKind::kVector, {n(rng), n(rng), n(rng), n(rng), n(rng)}}});
  EXPECT_GT(check.max_abs_value, 0.5);
  EXPECT_LT(check.max_abs_error, kJacobianBound * check.max_abs_value);
}

TEST(GraphFactors, GivenQuaternionPseudoMeasurementWhenJacobianThenCentralDifferencesAgree) {
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 20; ++trial) {
    PseudoMeasurementFactor f;
    const auto z = quaternion_from_rotation_vector(u(rng), u(rng), u(rng));
    ASSERT_TRUE(f.set(BlockKind::kQuaternion, 4, z, random_sqrt_information(rng, 3)).ok());
    const auto x = quaternion_from_rotation_vector(2 * u(rng), 2 * u(rng), 2 * u(rng));
    const auto check = check_jacobians(f, {{BlockKind::kQuaternion, x}});
    EXPECT_GT(check.max_abs_value, 0.5);
    EXPECT_LT(check.max_abs_error, kJacobianBound * check.max_abs_value) << "trial " << trial;
  }
}

TEST(GraphFactors, GivenVectorBetweenWhenJacobianThenCentralDifferencesAgree) {
  std::mt19937 rng(3);
  std::normal_distribution<double> n(0.0, 10.0);
  BetweenFactor f;
  const std::vector<double> d = {n(rng), n(rng), n(rng)};
  ASSERT_TRUE(f.set(BlockKind::kVector, 3, d, random_sqrt_information(rng, 3)).ok());
  const auto check = check_jacobians(f, {{BlockKind::kVector, {n(rng), n(rng), n(rng)}},
                                         {BlockKind::kVector, {n(rng), n(rng), n(rng)}}});
  EXPECT_GT(check.max_abs_value, 0.5);
  EXPECT_LT(check.max_abs_error, kJacobianBound * check.max_abs_value);
}

TEST(GraphFactors, GivenQuaternionBetweenWhenJacobianThenCentralDifferencesAgree) {
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 20; ++trial) {
    BetweenFactor f;
    const auto d = quaternion_from_rotation_vector(u(rng), u(rng), u(rng));
    ASSERT_TRUE(f.set(BlockKind::kQuaternion, 4, d, random_sqrt_information(rng, 3)).ok());
    const auto qi = quaternion_from_rotation_vector(2 * u(rng), 2 * u(rng), 2 * u(rng));
    const auto qj = quaternion_from_rotation_vector(2 * u(rng), 2 * u(rng), 2 * u(rng));
    const auto check =
        check_jacobians(f, {{BlockKind::kQuaternion, qi}, {BlockKind::kQuaternion, qj}});
    EXPECT_GT(check.max_abs_value, 0.5);
    EXPECT_LT(check.max_abs_error, kJacobianBound * check.max_abs_value) << "trial " << trial;
  }
}

TEST(GraphFactors, GivenMarginalPriorOnVectorAndQuaternionWhenJacobianThenCentralDifferencesAgree) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  MarginalPriorFactor f(4, 16);
  const std::vector<double> x0_vec = {1.0, -2.0, 3.0};
  const auto x0_q = quaternion_from_rotation_vector(0.3, -0.2, 0.5);
  const std::vector<double> x0_clock = {12.0, -7.0};
  ASSERT_TRUE(f.add_block(BlockKind::kVector, 3, x0_vec.data()).ok());
  ASSERT_TRUE(f.add_block(BlockKind::kQuaternion, 4, x0_q.data()).ok());
  ASSERT_TRUE(f.add_block(BlockKind::kVector, 2, x0_clock.data()).ok());
  EXPECT_EQ(f.dimension(), 8);
  const int rows = 7;  // one direction without information
  auto j = f.jacobian(rows);
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < 8; ++c) {
      j(r, c) = u(rng);
    }
  }
  auto r0 = f.residual(rows);
  for (int r = 0; r < rows; ++r) {
    r0(r) = u(rng);
  }
  f.set_rows(rows);
  EXPECT_EQ(f.num_residuals(), rows);
  const auto check =
      check_jacobians(f, {{BlockKind::kVector, {1.5, -2.5, 2.0}},
                          {BlockKind::kQuaternion, quaternion_from_rotation_vector(0.9, 0.4, -0.7)},
                          {BlockKind::kVector, {11.0, -6.0}}});
  EXPECT_GT(check.max_abs_value, 0.3);
  EXPECT_LT(check.max_abs_error, kJacobianBound * std::max(1.0, check.max_abs_value));
  // At the linearisation point the residual is r0.
  const double* at_x0[3] = {x0_vec.data(), x0_q.data(), x0_clock.data()};
  double res[7];
  ASSERT_TRUE(f.Evaluate(at_x0, res, nullptr));
  for (int r = 0; r < rows; ++r) {
    EXPECT_NEAR(res[r], r0(r), 1e-15);
  }
}

TEST(GraphFactors, GivenWrongBlockSizesWhenSetThenClearErrors) {
  PseudoMeasurementFactor f;
  const std::vector<double> three = {1, 2, 3};
  const auto w = SqrtInformation::Identity();
  const auto bad_quaternion = f.set(BlockKind::kQuaternion, 3, three, w);
  ASSERT_FALSE(bad_quaternion.ok());
  EXPECT_NE(bad_quaternion.error().message().find("quaternion"), std::string_view::npos);
  const auto mismatch = f.set(BlockKind::kVector, 4, three, w);
  ASSERT_FALSE(mismatch.ok());
  EXPECT_EQ(mismatch.error().code(), Errc::kInvalidArgument);
  MarginalPriorFactor prior(1, 3);
  ASSERT_TRUE(prior.add_block(BlockKind::kVector, 3, three.data()).ok());
  const auto full = prior.add_block(BlockKind::kVector, 3, three.data());
  ASSERT_FALSE(full.ok());
  EXPECT_EQ(full.error().code(), Errc::kOverflow);
}

TEST(GraphFactors, GivenArmedPoolsWhenReusedThenNothingIsAllocated) {
  ASSERT_TRUE(alloc::hook_installed());
  FactorPool<BetweenFactor> pool(8);
  FactorPool<MarginalPriorFactor> priors(2, 8, 32);
  const std::vector<double> d = {0.1, 0.2, 0.3};
  const auto w = SqrtInformation::Identity();
  const std::vector<double> x = {1.0, 2.0, 3.0};
  const double* params[2] = {x.data(), x.data()};
  double res[32];
  double jac0[96];
  double jac1[96];
  double* jacs[2] = {jac0, jac1};
  alloc::Mark mark;
  for (int i = 0; i < 100; ++i) {
    BetweenFactor* f = pool.acquire();
    ASSERT_NE(f, nullptr);
    ASSERT_TRUE(f->set(BlockKind::kVector, 3, d, w).ok());
    ASSERT_TRUE(f->Evaluate(params, res, jacs));
    pool.release(f);
    MarginalPriorFactor* p = priors.acquire();
    ASSERT_NE(p, nullptr);
    p->clear();
    ASSERT_TRUE(p->add_block(BlockKind::kVector, 3, x.data()).ok());
    ASSERT_TRUE(p->add_block(BlockKind::kVector, 3, x.data()).ok());
    p->jacobian(6).setIdentity();
    p->residual(6).setZero();
    p->set_rows(6);
    ASSERT_TRUE(p->Evaluate(params, res, jacs));
    priors.release(p);
  }
  EXPECT_EQ(mark.thread_allocations(), 0u);
  EXPECT_EQ(pool.available(), 8);
  EXPECT_EQ(priors.available(), 2);
}

}  // namespace
}  // namespace gici::graph
