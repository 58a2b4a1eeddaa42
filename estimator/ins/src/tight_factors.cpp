#include "gici/estimator/ins/tight_factors.hpp"

#include <Eigen/Geometry>
#include <cmath>

#include "gici/core/constants.hpp"
#include "gici/estimator/graph/block_math.hpp"
#include "gici/estimator/ins/earth.hpp"
#include "gici/estimator/ins/so3.hpp"

namespace gici::ins {
namespace {

using RowMajor3x3 = Eigen::Matrix<double, 3, 3, Eigen::RowMajor>;
constexpr double kOmegaOverC = gps::kEarthRotation_rad_s / kSpeedOfLight_m_s;

Eigen::Matrix3d rotation_of(const double* q) noexcept {
  double r[9];
  graph::quaternion_to_rotation(q, r);
  return Eigen::Map<const RowMajor3x3>(r);
}

// A 1x3 Jacobian on the graph's quaternion tangent (theta = 2 d), written in
// ambient form (1x4).
void attitude_jacobian(const double* q, const Eigen::RowVector3d& d_theta, double* out) noexcept {
  const Eigen::RowVector3d tangent = 2.0 * d_theta;
  graph::tangent_to_ambient(graph::BlockKind::kQuaternion, 4, q, 1, tangent.data(), out);
}

bool finite(const Eigen::Vector3d& v) noexcept {
  return v.allFinite();
}

}  // namespace

// --- Pseudorange -----------------------------------------------------------------------------

PseudorangeFactor::PseudorangeFactor() {
  set_num_residuals(1);
  *mutable_parameter_block_sizes() = {3, 4, kTcClockBlockSize};
}

Status PseudorangeFactor::set(const Eigen::Vector3d& sat_position_m, double pseudorange_m,
                              double sigma_m, int clock_group,
                              const Eigen::Vector3d& lever_arm_body_m) noexcept {
  if (!finite(sat_position_m) || !std::isfinite(pseudorange_m) || !finite(lever_arm_body_m))
    return make_error(Errc::kInvalidArgument, "pseudorange factor: non-finite input");
  if (!(sigma_m > 0.0) || !std::isfinite(sigma_m))
    return make_error(Errc::kInvalidArgument, "pseudorange factor: sigma {} m", sigma_m);
  if (clock_group < 0 || clock_group >= kTcClockGroups)
    return make_error(Errc::kInvalidArgument, "pseudorange factor: clock group {}", clock_group);
  sat_ = sat_position_m;
  z_ = pseudorange_m;
  sigma_ = sigma_m;
  clock_ = clock_group;
  lever_ = lever_arm_body_m;
  return {};
}

double PseudorangeFactor::residual_m(const double* p, const double* q, const double* clk) const {
  const Eigen::Vector3d ra = Eigen::Map<const Eigen::Vector3d>(p) + rotation_of(q) * lever_;
  const double sagnac = kOmegaOverC * (sat_.x() * ra.y() - sat_.y() * ra.x());
  return (sat_ - ra).norm() + sagnac + clk[clock_] - z_;
}

bool PseudorangeFactor::Evaluate(double const* const* parameters, double* residuals,
                                 double** jacobians) const {
  const Eigen::Matrix3d r = rotation_of(parameters[1]);
  const Eigen::Vector3d arm = r * lever_;
  const Eigen::Vector3d ra = Eigen::Map<const Eigen::Vector3d>(parameters[0]) + arm;
  const Eigen::Vector3d d = sat_ - ra;
  const double rho = d.norm();
  const double sagnac = kOmegaOverC * (sat_.x() * ra.y() - sat_.y() * ra.x());
  residuals[0] = (rho + sagnac + parameters[2][clock_] - z_) / sigma_;
  if (jacobians == nullptr)
    return true;
  // de/dr_a = -u^T + w/c [-y_s, x_s, 0].
  const Eigen::RowVector3d de_dra =
      (-d.transpose() / rho +
       Eigen::RowVector3d(-kOmegaOverC * sat_.y(), kOmegaOverC * sat_.x(), 0.0)) /
      sigma_;
  if (jacobians[0] != nullptr)
    Eigen::Map<Eigen::RowVector3d>{jacobians[0]} = de_dra;
  if (jacobians[1] != nullptr)  // r_a(theta) = p + Exp(theta) R l ~ r_a - [R l]x theta
    attitude_jacobian(parameters[1], -de_dra * skew(arm), jacobians[1]);
  if (jacobians[2] != nullptr) {
    for (int i = 0; i < kTcClockBlockSize; ++i)
      jacobians[2][i] = i == clock_ ? 1.0 / sigma_ : 0.0;
  }
  return true;
}

// --- Range rate ------------------------------------------------------------------------------

RangeRateFactor::RangeRateFactor() {
  set_num_residuals(1);
  *mutable_parameter_block_sizes() = {3, 4, 9, kTcClockBlockSize};
}

Status RangeRateFactor::set(const Eigen::Vector3d& sat_position_m,
                            const Eigen::Vector3d& sat_velocity_m_s, double range_rate_m_s,
                            double sigma_m_s, const Eigen::Vector3d& lever_arm_body_m,
                            const Eigen::Vector3d& gyro_rad_s) noexcept {
  if (!finite(sat_position_m) || !finite(sat_velocity_m_s) || !std::isfinite(range_rate_m_s) ||
      !finite(lever_arm_body_m) || !finite(gyro_rad_s))
    return make_error(Errc::kInvalidArgument, "range-rate factor: non-finite input");
  if (!(sigma_m_s > 0.0) || !std::isfinite(sigma_m_s))
    return make_error(Errc::kInvalidArgument, "range-rate factor: sigma {} m/s", sigma_m_s);
  sat_ = sat_position_m;
  sat_vel_ = sat_velocity_m_s;
  z_ = range_rate_m_s;
  sigma_ = sigma_m_s;
  lever_ = lever_arm_body_m;
  gyro_ = gyro_rad_s;
  return {};
}

bool RangeRateFactor::Evaluate(double const* const* parameters, double* residuals,
                               double** jacobians) const {
  const Eigen::Matrix3d r = rotation_of(parameters[1]);
  const Eigen::Map<const Eigen::Vector3d> v(parameters[2]);
  const Eigen::Map<const Eigen::Vector3d> bg(parameters[2] + 3);
  const Eigen::Vector3d w_ie = earth_rotation_ecef();
  const Eigen::Vector3d arm = r * lever_;
  const Eigen::Vector3d rot_term = r * (gyro_ - bg).cross(lever_);
  const Eigen::Vector3d ra = Eigen::Map<const Eigen::Vector3d>(parameters[0]) + arm;
  const Eigen::Vector3d va = v + rot_term - w_ie.cross(arm);
  const Eigen::Vector3d d = sat_ - ra;
  const double rho = d.norm();
  const Eigen::Vector3d u = d / rho;
  const Eigen::Vector3d w = sat_vel_ - va;
  const double sagnac_rate = kOmegaOverC * (sat_vel_.x() * ra.y() + sat_.x() * va.y() -
                                            sat_vel_.y() * ra.x() - sat_.y() * va.x());
  residuals[0] = (u.dot(w) + sagnac_rate + parameters[3][kTcClockGroups] - z_) / sigma_;
  if (jacobians == nullptr)
    return true;
  // d(u.w)/dr_a = -w^T (I - u u^T) / rho; d(u.w)/dv_a = -u^T.
  const Eigen::RowVector3d de_dra =
      (-(w - u * u.dot(w)).transpose() / rho +
       kOmegaOverC * Eigen::RowVector3d(-sat_vel_.y(), sat_vel_.x(), 0.0)) /
      sigma_;
  const Eigen::RowVector3d de_dva =
      (-u.transpose() + kOmegaOverC * Eigen::RowVector3d(-sat_.y(), sat_.x(), 0.0)) / sigma_;
  if (jacobians[0] != nullptr)
    Eigen::Map<Eigen::RowVector3d>{jacobians[0]} = de_dra;
  if (jacobians[1] != nullptr) {
    // dr_a/dtheta = -[R l]x; dv_a/dtheta = -[R (w_ib x l)]x + [w_ie]x [R l]x.
    const Eigen::RowVector3d d_theta =
        -de_dra * skew(arm) + de_dva * (-skew(rot_term) + skew(w_ie) * skew(arm));
    attitude_jacobian(parameters[1], d_theta, jacobians[1]);
  }
  if (jacobians[2] != nullptr) {
    Eigen::Map<Eigen::Matrix<double, 1, 9>> j(jacobians[2]);
    j.setZero();
    j.segment<3>(0) = de_dva;
    j.segment<3>(3) = de_dva * r * skew(lever_);  // d(-b_g x l) = l x db_g
  }
  if (jacobians[3] != nullptr) {
    for (int i = 0; i < kTcClockBlockSize; ++i)
      jacobians[3][i] = i == kTcClockGroups ? 1.0 / sigma_ : 0.0;
  }
  return true;
}

// --- Clock -------------------------------------------------------------------------------------

ClockFactor::ClockFactor() {
  set_num_residuals(kTcClockBlockSize);
  *mutable_parameter_block_sizes() = {kTcClockBlockSize, kTcClockBlockSize};
}

Status ClockFactor::set(double dt_s, double q_bias_m2_s, double q_drift_m2_s3) noexcept {
  if (!(dt_s > 0.0) || !std::isfinite(dt_s))
    return make_error(Errc::kInvalidArgument, "clock factor: interval {} s", dt_s);
  if (!(q_bias_m2_s > 0.0) || !(q_drift_m2_s3 > 0.0) || !std::isfinite(q_bias_m2_s) ||
      !std::isfinite(q_drift_m2_s3))
    return make_error(Errc::kInvalidArgument, "clock factor: noise {} m^2/s, {} m^2/s^3",
                      q_bias_m2_s, q_drift_m2_s3);
  dt_ = dt_s;
  w_bias_ = 1.0 / std::sqrt(q_bias_m2_s * dt_s + q_drift_m2_s3 * dt_s * dt_s * dt_s / 12.0);
  w_drift_ = 1.0 / std::sqrt(q_drift_m2_s3 * dt_s);
  return {};
}

bool ClockFactor::Evaluate(double const* const* parameters, double* residuals,
                           double** jacobians) const {
  const double* ci = parameters[0];
  const double* cj = parameters[1];
  const double di = ci[kTcClockGroups], dj = cj[kTcClockGroups];
  for (int k = 0; k < kTcClockGroups; ++k)
    residuals[k] = w_bias_ * (cj[k] - ci[k] - 0.5 * (di + dj) * dt_);
  residuals[kTcClockGroups] = w_drift_ * (dj - di);
  if (jacobians == nullptr)
    return true;
  constexpr int n = kTcClockBlockSize;
  for (int b = 0; b < 2; ++b) {
    double* j = jacobians[b];
    if (j == nullptr)
      continue;
    const double sign = b == 0 ? -1.0 : 1.0;
    for (int i = 0; i < n * n; ++i)
      j[i] = 0.0;
    for (int k = 0; k < kTcClockGroups; ++k) {
      j[k * n + k] = sign * w_bias_;
      j[k * n + kTcClockGroups] = -0.5 * dt_ * w_bias_;
    }
    j[kTcClockGroups * n + kTcClockGroups] = sign * w_drift_;
  }
  return true;
}

// --- Antenna link ------------------------------------------------------------------------------

AntennaLinkFactor::AntennaLinkFactor() {
  set_num_residuals(6);
  *mutable_parameter_block_sizes() = {3, 4, 9, 3, 3};
}

Status AntennaLinkFactor::set(const Eigen::Vector3d& lever_arm_body_m,
                              const Eigen::Vector3d& gyro_rad_s, double sigma_position_m,
                              double sigma_velocity_m_s) noexcept {
  if (!finite(lever_arm_body_m) || !finite(gyro_rad_s))
    return make_error(Errc::kInvalidArgument, "antenna link factor: non-finite input");
  if (!(sigma_position_m > 0.0) || !(sigma_velocity_m_s > 0.0))
    return make_error(Errc::kInvalidArgument, "antenna link factor: sigmas {} m, {} m/s",
                      sigma_position_m, sigma_velocity_m_s);
  lever_ = lever_arm_body_m;
  gyro_ = gyro_rad_s;
  wp_ = 1.0 / sigma_position_m;
  wv_ = 1.0 / sigma_velocity_m_s;
  return {};
}

bool AntennaLinkFactor::Evaluate(double const* const* parameters, double* residuals,
                                 double** jacobians) const {
  const Eigen::Map<const Eigen::Vector3d> p(parameters[0]);
  const Eigen::Matrix3d r = rotation_of(parameters[1]);
  const Eigen::Map<const Eigen::Vector3d> v(parameters[2]);
  const Eigen::Map<const Eigen::Vector3d> bg(parameters[2] + 3);
  const Eigen::Map<const Eigen::Vector3d> pa(parameters[3]);
  const Eigen::Map<const Eigen::Vector3d> va(parameters[4]);
  const Eigen::Vector3d w_ie = earth_rotation_ecef();
  const Eigen::Vector3d arm = r * lever_;
  const Eigen::Vector3d rot_term = r * (gyro_ - bg).cross(lever_);
  Eigen::Map<Eigen::Vector3d> ep(residuals), ev(residuals + 3);
  ep = wp_ * (p + arm - pa);
  ev = wv_ * (v + rot_term - w_ie.cross(arm) - va);
  if (jacobians == nullptr)
    return true;
  using RowMajor6x3 = Eigen::Matrix<double, 6, 3, Eigen::RowMajor>;
  if (jacobians[0] != nullptr) {
    Eigen::Map<RowMajor6x3> j(jacobians[0]);
    j.setZero();
    j.topRows<3>() = wp_ * Eigen::Matrix3d::Identity();
  }
  if (jacobians[1] != nullptr) {
    Eigen::Matrix<double, 6, 3, Eigen::RowMajor> d_theta;
    d_theta.topRows<3>() = -wp_ * skew(arm);
    d_theta.bottomRows<3>() = wv_ * (-skew(rot_term) + skew(w_ie) * skew(arm));
    const Eigen::Matrix<double, 6, 3, Eigen::RowMajor> tangent = 2.0 * d_theta;
    graph::tangent_to_ambient(graph::BlockKind::kQuaternion, 4, parameters[1], 6, tangent.data(),
                              jacobians[1]);
  }
  if (jacobians[2] != nullptr) {
    Eigen::Map<Eigen::Matrix<double, 6, 9, Eigen::RowMajor>> j(jacobians[2]);
    j.setZero();
    j.block<3, 3>(3, 0) = wv_ * Eigen::Matrix3d::Identity();
    j.block<3, 3>(3, 3) = wv_ * r * skew(lever_);
  }
  if (jacobians[3] != nullptr) {
    Eigen::Map<RowMajor6x3> j(jacobians[3]);
    j.setZero();
    j.topRows<3>() = -wp_ * Eigen::Matrix3d::Identity();
  }
  if (jacobians[4] != nullptr) {
    Eigen::Map<RowMajor6x3> j(jacobians[4]);
    j.setZero();
    j.bottomRows<3>() = -wv_ * Eigen::Matrix3d::Identity();
  }
  return true;
}

}  // namespace gici::ins
