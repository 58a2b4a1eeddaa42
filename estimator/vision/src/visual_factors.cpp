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
  if (!(rho >= 0.0) || !std::isfinite(rho) || !std::isfinite(dt))
    return false;

  // The point in camera j scaled by rho (proj() does not see the scale):
  //   h = rho P_cj = R_bc^T (R_j^T (R_a (R_bc b + rho p_bc) + rho (p_a - p_j)) - rho p_bc)
  // finite down to rho = 0, a point at infinity, where only rotations act.
  // p_a - p_j is formed first: no 6e6 m ECEF coordinate of the landmark,
  // whose rounding (1e-9 m) would show at short range.
  const Eigen::Vector3d bearing(anchor_.xy.x() + anchor_.velocity_per_s.x() * dt,
                                anchor_.xy.y() + anchor_.velocity_per_s.y() * dt, 1.0);
  const Eigen::Vector3d bearing_b = r_bc * bearing;
  const Eigen::Vector3d baseline = p_a - p_j;
  const Eigen::Vector3d arm_a = r_a * (bearing_b + rho * p_bc);
  const Eigen::Vector3d d = arm_a + rho * baseline;
  const Eigen::Vector3d u = r_j.transpose() * d - rho * p_bc;
  const Eigen::Vector3d h = r_bc.transpose() * u;
  if (!(h.z() > kMinDepthM * rho) || !(h.z() > 0.0))  // P_cj.z = h.z / rho
    return false;
  const double inv_z = 1.0 / h.z();
  const Eigen::Vector2d z_td = observed_.xy + observed_.velocity_per_s * dt;
  Eigen::Map<Eigen::Vector2d> out(residuals);
  out = scale_ * (Eigen::Vector2d(h.x() * inv_z, h.y() * inv_z) - z_td);
  if (jacobians == nullptr)
    return true;

  RowMajor2x3 a;  // scale * d proj / d h
  a << inv_z, 0.0, -h.x() * inv_z * inv_z, 0.0, inv_z, -h.y() * inv_z * inv_z;
  a *= scale_;
  const RowMajor2x3 a_c = a * r_bc.transpose();  // d r / d u
  const RowMajor2x3 m = a_c * r_j.transpose();   // d r / d d
  const RowMajor2x3 m_a = m * r_a;
  if (jacobians[0] != nullptr)
    Eigen::Map<RowMajor2x3>{jacobians[0]} = rho * m;
  if (jacobians[1] != nullptr)  // Exp(theta) R_a x ~ R_a x - [R_a x]x theta
    attitude_jacobian(parameters[1], -m * skew(arm_a), jacobians[1]);
  if (jacobians[2] != nullptr)
    Eigen::Map<RowMajor2x3>{jacobians[2]} = -rho * m;
  if (jacobians[3] != nullptr)  // R_j^T Exp(-theta) d ~ R_j^T (d + [d]x theta)
    attitude_jacobian(parameters[3], m * skew(d), jacobians[3]);
  if (jacobians[4] != nullptr)
    Eigen::Map<RowMajor2x3>{jacobians[4]} = rho * (m_a - a_c);
  if (jacobians[5] != nullptr)  // R_bc turns the bearing and the final camera axes
    attitude_jacobian(parameters[5], -m_a * skew(bearing_b) + a_c * skew(u), jacobians[5]);
  if (jacobians[6] != nullptr)
    Eigen::Map<Eigen::Vector2d>{jacobians[6]} = m_a * p_bc + m * baseline - a_c * p_bc;
  if (jacobians[7] != nullptr) {
    const Eigen::Vector3d d_bearing(anchor_.velocity_per_s.x(), anchor_.velocity_per_s.y(), 0.0);
    Eigen::Map<Eigen::Vector2d>{jacobians[7]} =
        m_a * (r_bc * d_bearing) - scale_ * observed_.velocity_per_s;
  }
  return true;
}

}  // namespace gici::vision
