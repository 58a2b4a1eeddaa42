// Helpers shared by the factor-graph tests.
#pragma once

#include <ceres/cost_function.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <vector>

#include "gici/estimator/graph/block_math.hpp"

namespace gici::graph::testing {

struct TestBlock {
  BlockKind kind = BlockKind::kVector;
  std::vector<double> x;
};

struct JacobianCheck {
  double max_abs_error = 0.0;  // analytic vs central differences, tangent space
  double max_abs_value = 0.0;  // largest analytic entry
  // The same two figures per block, in the factor's block order.
  std::vector<double> block_error;
  std::vector<double> block_value;
};

// Compares the factor's Jacobians (converted to the tangent space with the
// block's plus-Jacobian, as Ceres does) with central differences of the
// residual along plus(x, +-h e_i).
inline JacobianCheck check_jacobians(const ceres::CostFunction& factor,
                                     const std::vector<TestBlock>& blocks, double h = 1e-6) {
  const int rows = factor.num_residuals();
  std::vector<const double*> params;
  for (const auto& b : blocks) {
    params.push_back(b.x.data());
  }
  std::vector<std::vector<double>> jac(blocks.size());
  std::vector<double*> jac_ptr;
  for (std::size_t k = 0; k < blocks.size(); ++k) {
    jac[k].assign(static_cast<std::size_t>(rows) * blocks[k].x.size(), 0.0);
    jac_ptr.push_back(jac[k].data());
  }
  std::vector<double> r(static_cast<std::size_t>(rows));
  factor.Evaluate(params.data(), r.data(), jac_ptr.data());
  JacobianCheck check;
  check.block_error.assign(blocks.size(), 0.0);
  check.block_value.assign(blocks.size(), 0.0);
  for (std::size_t k = 0; k < blocks.size(); ++k) {
    const int ambient = static_cast<int>(blocks[k].x.size());
    const int tangent = tangent_size(blocks[k].kind, ambient);
    std::vector<double> p(static_cast<std::size_t>(ambient * tangent));
    block_plus_jacobian(blocks[k].kind, ambient, blocks[k].x.data(), p.data());
    Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> ja(
        jac[k].data(), rows, ambient);
    Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> pm(
        p.data(), ambient, tangent);
    const Eigen::MatrixXd analytic = ja * pm;
    for (int i = 0; i < tangent; ++i) {
      std::vector<double> d(static_cast<std::size_t>(tangent), 0.0);
      std::vector<double> xp(static_cast<std::size_t>(ambient));
      std::vector<double> xm(static_cast<std::size_t>(ambient));
      d[static_cast<std::size_t>(i)] = h;
      block_plus(blocks[k].kind, ambient, blocks[k].x.data(), d.data(), xp.data());
      d[static_cast<std::size_t>(i)] = -h;
      block_plus(blocks[k].kind, ambient, blocks[k].x.data(), d.data(), xm.data());
      std::vector<double> rp(static_cast<std::size_t>(rows));
      std::vector<double> rm(static_cast<std::size_t>(rows));
      auto shifted = params;
      shifted[k] = xp.data();
      factor.Evaluate(shifted.data(), rp.data(), nullptr);
      shifted[k] = xm.data();
      factor.Evaluate(shifted.data(), rm.data(), nullptr);
      for (int row = 0; row < rows; ++row) {
        const double numeric =
            (rp[static_cast<std::size_t>(row)] - rm[static_cast<std::size_t>(row)]) / (2.0 * h);
        const double error = std::abs(numeric - analytic(row, i));
        check.max_abs_error = std::max(check.max_abs_error, error);
        check.max_abs_value = std::max(check.max_abs_value, std::abs(analytic(row, i)));
        check.block_error[k] = std::max(check.block_error[k], error);
        check.block_value[k] = std::max(check.block_value[k], std::abs(analytic(row, i)));
      }
    }
  }
  return check;
}

// A unit quaternion [w, x, y, z] from a rotation vector (radians).
inline std::vector<double> quaternion_from_rotation_vector(double x, double y, double z) {
  const double half[3] = {0.5 * x, 0.5 * y, 0.5 * z};
  const double identity[4] = {1.0, 0.0, 0.0, 0.0};
  std::vector<double> q(4);
  block_plus(BlockKind::kQuaternion, 4, identity, half, q.data());
  return q;
}

}  // namespace gici::graph::testing
