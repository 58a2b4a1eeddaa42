#include "gici/estimator/ins/motion_factors.hpp"

#include <cmath>

#include "gici/estimator/graph/block_math.hpp"
#include "gici/estimator/ins/earth.hpp"
#include "gici/estimator/ins/so3.hpp"

namespace gici::ins {
namespace {

using RowMajor3x3 = Eigen::Matrix<double, 3, 3, Eigen::RowMajor>;

Eigen::Matrix3d rotation_of(const double* q) noexcept {
  double r[9];
  graph::quaternion_to_rotation(q, r);
  return Eigen::Map<const RowMajor3x3>(r);
}

// d_theta: rows x 3 on the full rotation vector; the graph's quaternion
// tangent is half of it (theta = 2 d).
template <int Rows>
void attitude_jacobian(const double* q, const Eigen::Matrix<double, Rows, 3>& d_theta,
                       double* out) noexcept {
  const Eigen::Matrix<double, Rows, 3, Eigen::RowMajor> tangent = 2.0 * d_theta;
  graph::tangent_to_ambient(graph::BlockKind::kQuaternion, 4, q, Rows, tangent.data(), out);
}

bool valid_sigma(double s) {
  return std::isfinite(s) && s > 0.0;
}

}  // namespace

NonHolonomicFactor::NonHolonomicFactor() {
  set_num_residuals(2);
  *mutable_parameter_block_sizes() = {4, 9};
}

Status NonHolonomicFactor::set(double lateral_sigma_m_s, double vertical_sigma_m_s) noexcept {
  if (!valid_sigma(lateral_sigma_m_s) || !valid_sigma(vertical_sigma_m_s))
    return make_error(Errc::kInvalidArgument, "non-holonomic factor: sigmas must be positive");
  w_lateral_ = 1.0 / lateral_sigma_m_s;
  w_vertical_ = 1.0 / vertical_sigma_m_s;
  return {};
}

bool NonHolonomicFactor::Evaluate(double const* const* parameters, double* residuals,
                                  double** jacobians) const {
  const Eigen::Matrix3d r = rotation_of(parameters[0]);
  const Eigen::Map<const Eigen::Vector3d> v(parameters[1]);
  const Eigen::Vector3d vb = r.transpose() * v;
  residuals[0] = w_lateral_ * vb.y();
  residuals[1] = w_vertical_ * vb.z();
  if (jacobians == nullptr)
    return true;
  Eigen::Matrix<double, 2, 3> select = Eigen::Matrix<double, 2, 3>::Zero();
  select(0, 1) = w_lateral_;
  select(1, 2) = w_vertical_;
  if (jacobians[0] != nullptr) {
    // (Exp(theta) R)^T v ~ R^T v + R^T [v]x theta.
    const Eigen::Matrix<double, 2, 3> d = select * r.transpose() * skew(v);
    attitude_jacobian<2>(parameters[0], d, jacobians[0]);
  }
  if (jacobians[1] != nullptr) {
    Eigen::Map<Eigen::Matrix<double, 2, 9, Eigen::RowMajor>> j(jacobians[1]);
    j.setZero();
    j.leftCols<3>() = select * r.transpose();
  }
  return true;
}

ZeroVelocityFactor::ZeroVelocityFactor() {
  set_num_residuals(3);
  *mutable_parameter_block_sizes() = {9};
}

Status ZeroVelocityFactor::set(double sigma_m_s) noexcept {
  if (!valid_sigma(sigma_m_s))
    return make_error(Errc::kInvalidArgument, "zero-velocity factor: sigma must be positive");
  w_ = 1.0 / sigma_m_s;
  return {};
}

bool ZeroVelocityFactor::Evaluate(double const* const* parameters, double* residuals,
                                  double** jacobians) const {
  for (int i = 0; i < 3; ++i)
    residuals[i] = w_ * parameters[0][i];
  if (jacobians != nullptr && jacobians[0] != nullptr) {
    Eigen::Map<Eigen::Matrix<double, 3, 9, Eigen::RowMajor>> j(jacobians[0]);
    j.setZero();
    j.leftCols<3>() = w_ * Eigen::Matrix3d::Identity();
  }
  return true;
}

ZeroRateFactor::ZeroRateFactor() {
  set_num_residuals(3);
  *mutable_parameter_block_sizes() = {4, 9};
}

Status ZeroRateFactor::set(const Eigen::Vector3d& mean_gyro_rad_s, double sigma_rad_s) noexcept {
  if (!mean_gyro_rad_s.allFinite() || !valid_sigma(sigma_rad_s))
    return make_error(Errc::kInvalidArgument,
                      "zero-rate factor: non-finite rate or non-positive sigma");
  gyro_ = mean_gyro_rad_s;
  w_ = 1.0 / sigma_rad_s;
  return {};
}

bool ZeroRateFactor::Evaluate(double const* const* parameters, double* residuals,
                              double** jacobians) const {
  const Eigen::Matrix3d r = rotation_of(parameters[0]);
  const Eigen::Map<const Eigen::Vector3d> bg(parameters[1] + 3);
  const Eigen::Vector3d w_ie = earth_rotation_ecef();
  Eigen::Map<Eigen::Vector3d> out(residuals);
  out = w_ * (gyro_ - bg - r.transpose() * w_ie);
  if (jacobians == nullptr)
    return true;
  if (jacobians[0] != nullptr) {
    // -(Exp(theta) R)^T w ~ -R^T w - R^T [w]x theta.
    const Eigen::Matrix3d d = -w_ * r.transpose() * skew(w_ie);
    attitude_jacobian<3>(parameters[0], d, jacobians[0]);
  }
  if (jacobians[1] != nullptr) {
    Eigen::Map<Eigen::Matrix<double, 3, 9, Eigen::RowMajor>> j(jacobians[1]);
    j.setZero();
    j.middleCols<3>(3) = -w_ * Eigen::Matrix3d::Identity();
  }
  return true;
}

}  // namespace gici::ins
