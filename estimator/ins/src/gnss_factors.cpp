#include "gici/estimator/ins/gnss_factors.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Geometry>

#include "gici/estimator/graph/block_math.hpp"
#include "gici/estimator/ins/earth.hpp"
#include "gici/estimator/ins/so3.hpp"

namespace gici::ins {
namespace {

using RowMajor3x3 = Eigen::Matrix<double, 3, 3, Eigen::RowMajor>;
using RowMajor3x9 = Eigen::Matrix<double, 3, 9, Eigen::RowMajor>;

Eigen::Matrix3d rotation_of(const double* q) noexcept {
  double r[9];
  graph::quaternion_to_rotation(q, r);
  return Eigen::Map<const RowMajor3x3>(r);
}

Result<Eigen::Matrix3d> sqrt_information(const Eigen::Matrix3d& covariance, const char* what) {
  const Eigen::LLT<Eigen::Matrix3d> llt(covariance);
  if (!covariance.allFinite() || llt.info() != Eigen::Success)
    return make_error(Errc::kInvalidArgument, "{}: covariance not positive definite", what);
  return Eigen::Matrix3d(llt.matrixL().solve(Eigen::Matrix3d::Identity()));
}

// Jacobian on the graph's quaternion tangent (theta = 2 d), in ambient form.
void attitude_jacobian(const double* q, const Eigen::Matrix3d& d_theta, double* out) noexcept {
  const RowMajor3x3 tangent = 2.0 * d_theta;
  graph::tangent_to_ambient(graph::BlockKind::kQuaternion, 4, q, 3, tangent.data(), out);
}

}  // namespace

GnssPositionFactor::GnssPositionFactor() {
  set_num_residuals(3);
  *mutable_parameter_block_sizes() = {3, 4};
}

Status GnssPositionFactor::set(const Eigen::Vector3d& position_ecef_m,
                               const Eigen::Matrix3d& covariance,
                               const Eigen::Vector3d& lever_arm_body_m) noexcept {
  if (!position_ecef_m.allFinite() || !lever_arm_body_m.allFinite())
    return make_error(Errc::kInvalidArgument, "GNSS position factor: non-finite input");
  auto w = sqrt_information(covariance, "GNSS position factor");
  if (!w.ok())
    return w.error();
  z_ = position_ecef_m;
  lever_ = lever_arm_body_m;
  sqrt_info_ = *w;
  return {};
}

bool GnssPositionFactor::Evaluate(double const* const* parameters, double* residuals,
                                  double** jacobians) const {
  const Eigen::Map<const Eigen::Vector3d> p(parameters[0]);
  const Eigen::Matrix3d r = rotation_of(parameters[1]);
  const Eigen::Vector3d arm = r * lever_;
  Eigen::Map<Eigen::Vector3d> out(residuals);
  out = sqrt_info_ * (p + arm - z_);
  if (jacobians == nullptr)
    return true;
  if (jacobians[0] != nullptr) {
    Eigen::Map<RowMajor3x3> j(jacobians[0]);
    j = sqrt_info_;
  }
  if (jacobians[1] != nullptr)  // Exp(theta) R l ~ R l - [R l]x theta
    attitude_jacobian(parameters[1], -sqrt_info_ * skew(arm), jacobians[1]);
  return true;
}

GnssVelocityFactor::GnssVelocityFactor() {
  set_num_residuals(3);
  *mutable_parameter_block_sizes() = {4, 9};
}

Status GnssVelocityFactor::set(const Eigen::Vector3d& velocity_ecef_m_s,
                               const Eigen::Matrix3d& covariance,
                               const Eigen::Vector3d& lever_arm_body_m,
                               const Eigen::Vector3d& gyro_rad_s) noexcept {
  if (!velocity_ecef_m_s.allFinite() || !lever_arm_body_m.allFinite() || !gyro_rad_s.allFinite())
    return make_error(Errc::kInvalidArgument, "GNSS velocity factor: non-finite input");
  auto w = sqrt_information(covariance, "GNSS velocity factor");
  if (!w.ok())
    return w.error();
  z_ = velocity_ecef_m_s;
  lever_ = lever_arm_body_m;
  gyro_ = gyro_rad_s;
  sqrt_info_ = *w;
  return {};
}

bool GnssVelocityFactor::Evaluate(double const* const* parameters, double* residuals,
                                  double** jacobians) const {
  const Eigen::Matrix3d r = rotation_of(parameters[0]);
  const Eigen::Map<const Eigen::Vector3d> v(parameters[1]);
  const Eigen::Map<const Eigen::Vector3d> bg(parameters[1] + 3);
  const Eigen::Vector3d w_ie = earth_rotation_ecef();
  const Eigen::Vector3d w_ib = gyro_ - bg;
  // R (w_eb x l) = R (w_ib x l) - w_ie x (R l).
  const Eigen::Vector3d rot_term = r * w_ib.cross(lever_);
  const Eigen::Vector3d arm = r * lever_;
  Eigen::Map<Eigen::Vector3d> out(residuals);
  out = sqrt_info_ * (v + rot_term - w_ie.cross(arm) - z_);
  if (jacobians == nullptr)
    return true;
  if (jacobians[0] != nullptr)
    attitude_jacobian(parameters[0], sqrt_info_ * (-skew(rot_term) + skew(w_ie) * skew(arm)),
                      jacobians[0]);
  if (jacobians[1] != nullptr) {
    Eigen::Map<RowMajor3x9> j(jacobians[1]);
    j.setZero();
    j.leftCols<3>() = sqrt_info_;
    j.middleCols<3>(3) = sqrt_info_ * r * skew(lever_);  // d(-bg x l) = l x dbg
  }
  return true;
}

void antenna_motion(const NavState& s, const ImuBias& b, const Eigen::Vector3d& gyro_rad_s,
                    const Eigen::Vector3d& lever_arm_body_m, Eigen::Vector3d* position_m,
                    Eigen::Vector3d* velocity_m_s) noexcept {
  const Eigen::Vector3d arm = s.r_eb * lever_arm_body_m;
  *position_m = s.p_m + arm;
  *velocity_m_s = s.v_m_s + s.r_eb * (gyro_rad_s - b.gyro_rad_s).cross(lever_arm_body_m) -
                  earth_rotation_ecef().cross(arm);
}

}  // namespace gici::ins
