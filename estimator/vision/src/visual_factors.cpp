#include "gici/estimator/vision/visual_factors.hpp"

#include <cmath>

#include "gici/estimator/graph/block_math.hpp"

namespace gici::vision {
namespace {

using RowMajor2x3 = Eigen::Matrix<double, 2, 3, Eigen::RowMajor>;
using RowMajor3x3 = Eigen::Matrix<double, 3, 3, Eigen::RowMajor>;

Eigen::Matrix3d rotation_of(const double* q) noexcept {
  double r[9];
  graph::quaternion_to_rotation(q, r);
  return Eigen::Map<const RowMajor3x3>(r);
}

Eigen::Matrix3d skew(const Eigen::Vector3d& v) noexcept {
  Eigen::Matrix3d s;
  s << 0.0, -v.z(), v.y(), v.z(), 0.0, -v.x(), -v.y(), v.x(), 0.0;
  return s;
}

// Jacobian on the rotation vector theta of the left perturbation
// (R' = Exp(theta) R, theta = 2 d for the graph's tangent d), in ambient form.
void attitude_jacobian(const double* q, const RowMajor2x3& d_theta, double* out) noexcept {
  const RowMajor2x3 tangent = 2.0 * d_theta;
  graph::tangent_to_ambient(graph::BlockKind::kQuaternion, 4, q, 2, tangent.data(), out);
}

bool finite(const FeatureTrack& f) noexcept {
  return f.xy.allFinite() && f.velocity_per_s.allFinite();
}

}  // namespace

ReprojectionFactor::ReprojectionFactor() {
  set_num_residuals(2);
  *mutable_parameter_block_sizes() = {3, 4, 3, 4, 3, 4, 1, 1};
}

Status ReprojectionFactor::set(const FeatureTrack& anchor, const FeatureTrack& observed,
                               double td0_s, double focal_px, double sigma_px) noexcept {
  if (!finite(anchor) || !finite(observed) || !std::isfinite(td0_s))
    return make_error(Errc::kInvalidArgument, "reprojection factor: non-finite observation");
  if (!(focal_px > 0.0) || !(sigma_px > 0.0) || !std::isfinite(focal_px / sigma_px))
    return make_error(Errc::kInvalidArgument,
                      "reprojection factor: focal length {} px and sigma {} px must be positive",
                      focal_px, sigma_px);
  anchor_ = anchor;
  observed_ = observed;
  td0_s_ = td0_s;
  scale_ = focal_px / sigma_px;
  return {};
}

bool ReprojectionFactor::Evaluate(double const* const* parameters, double* residuals,
                                  double** jacobians) const {
  const Eigen::Map<const Eigen::Vector3d> p_a(parameters[0]);
  const Eigen::Matrix3d r_a = rotation_of(parameters[1]);
  const Eigen::Map<const Eigen::Vector3d> p_j(parameters[2]);
  const Eigen::Matrix3d r_j = rotation_of(parameters[3]);
  const Eigen::Map<const Eigen::Vector3d> p_bc(parameters[4]);
  const Eigen::Matrix3d r_bc = rotation_of(parameters[5]);
  const double rho = parameters[6][0];
  const double dt = parameters[7][0] - td0_s_;
  if (!(rho > 0.0) || !std::isfinite(dt))
    return false;

  const Eigen::Vector3d bearing(anchor_.xy.x() + anchor_.velocity_per_s.x() * dt,
                                anchor_.xy.y() + anchor_.velocity_per_s.y() * dt, 1.0);
  const Eigen::Vector3d p_ca = bearing / rho;
  const Eigen::Vector3d p_ba = r_bc * p_ca + p_bc;
  const Eigen::Vector3d arm_a = r_a * p_ba;
  // P_w - p_j, formed from the difference of the two ECEF positions first:
  // no 6e6 m coordinate of the landmark itself, whose rounding (1e-9 m)
  // would show at short range.
  const Eigen::Vector3d d = arm_a + (p_a - p_j);
  const Eigen::Vector3d u = r_j.transpose() * d - p_bc;
  const Eigen::Vector3d p_cj = r_bc.transpose() * u;
  if (!(p_cj.z() > kMinDepthM))
    return false;
  const double inv_z = 1.0 / p_cj.z();
  const Eigen::Vector2d z_td = observed_.xy + observed_.velocity_per_s * dt;
  Eigen::Map<Eigen::Vector2d> out(residuals);
  out = scale_ * (Eigen::Vector2d(p_cj.x() * inv_z, p_cj.y() * inv_z) - z_td);
  if (jacobians == nullptr)
    return true;

  RowMajor2x3 a;  // scale * d proj / d P_cj
  a << inv_z, 0.0, -p_cj.x() * inv_z * inv_z, 0.0, inv_z, -p_cj.y() * inv_z * inv_z;
  a *= scale_;
  const RowMajor2x3 a_c = a * r_bc.transpose();  // d r / d u
  const RowMajor2x3 m = a_c * r_j.transpose();   // d r / d P_w
  const RowMajor2x3 m_a = m * r_a;               // d r / d P_ba
  const RowMajor2x3 m_ac = m_a * r_bc;           // d r / d p_ca
  if (jacobians[0] != nullptr)
    Eigen::Map<RowMajor2x3>{jacobians[0]} = m;
  if (jacobians[1] != nullptr)  // Exp(theta) R_a P_ba ~ R_a P_ba - [R_a P_ba]x theta
    attitude_jacobian(parameters[1], -m * skew(arm_a), jacobians[1]);
  if (jacobians[2] != nullptr)
    Eigen::Map<RowMajor2x3>{jacobians[2]} = -m;
  if (jacobians[3] != nullptr)  // R_j^T Exp(-theta) d ~ R_j^T (d + [d]x theta)
    attitude_jacobian(parameters[3], m * skew(d), jacobians[3]);
  if (jacobians[4] != nullptr)
    Eigen::Map<RowMajor2x3>{jacobians[4]} = m_a - a_c;
  if (jacobians[5] != nullptr)  // R_bc enters P_ba and the final camera rotation
    attitude_jacobian(parameters[5], -m_a * skew(r_bc * p_ca) + a_c * skew(u), jacobians[5]);
  if (jacobians[6] != nullptr)
    Eigen::Map<Eigen::Vector2d>{jacobians[6]} = m_ac * (-p_ca / rho);
  if (jacobians[7] != nullptr) {
    const Eigen::Vector3d d_bearing(anchor_.velocity_per_s.x(), anchor_.velocity_per_s.y(), 0.0);
    Eigen::Map<Eigen::Vector2d>{jacobians[7]} =
        m_ac * (d_bearing / rho) - scale_ * observed_.velocity_per_s;
  }
  return true;
}

}  // namespace gici::vision
