#include "gici/estimator/vision/camera_model.hpp"

#include <Eigen/LU>
#include <cmath>

namespace gici::vision {

Status PinholeRadtan::validate() const {
  const double v[] = {fx, fy, cx, cy, k1, k2, p1, p2};
  for (double x : v) {
    if (!std::isfinite(x))
      return make_error(Errc::kInvalidArgument, "camera model: a non-finite intrinsic");
  }
  if (fx <= 0.0 || fy <= 0.0)
    return make_error(Errc::kInvalidArgument, "camera model: focal lengths must be positive");
  if (width_px == 0 || height_px == 0)
    return make_error(Errc::kInvalidArgument, "camera model: the image size must be positive");
  return {};
}

Eigen::Vector2d PinholeRadtan::distort(const Eigen::Vector2d& xy,
                                       Eigen::Matrix2d* jacobian) const noexcept {
  const double x = xy.x();
  const double y = xy.y();
  const double r2 = x * x + y * y;
  const double radial = 1.0 + k1 * r2 + k2 * r2 * r2;
  const Eigen::Vector2d d(x * radial + 2.0 * p1 * x * y + p2 * (r2 + 2.0 * x * x),
                          y * radial + p1 * (r2 + 2.0 * y * y) + 2.0 * p2 * x * y);
  if (jacobian != nullptr) {
    const double dradial_dr2 = k1 + 2.0 * k2 * r2;
    // d(r2)/dx = 2x, d(r2)/dy = 2y.
    (*jacobian)(0, 0) = radial + x * dradial_dr2 * 2.0 * x + 2.0 * p1 * y + p2 * 6.0 * x;
    (*jacobian)(0, 1) = x * dradial_dr2 * 2.0 * y + 2.0 * p1 * x + p2 * 2.0 * y;
    (*jacobian)(1, 0) = y * dradial_dr2 * 2.0 * x + p1 * 2.0 * x + 2.0 * p2 * y;
    (*jacobian)(1, 1) = radial + y * dradial_dr2 * 2.0 * y + p1 * 6.0 * y + 2.0 * p2 * x;
  }
  return d;
}

Eigen::Vector2d PinholeRadtan::normalised_to_pixel(const Eigen::Vector2d& xy) const noexcept {
  const Eigen::Vector2d d = distort(xy);
  return {fx * d.x() + cx, fy * d.y() + cy};
}

Eigen::Vector2d PinholeRadtan::undistort(const Eigen::Vector2d& pixel,
                                         double* residual_px) const noexcept {
  const Eigen::Vector2d target((pixel.x() - cx) / fx, (pixel.y() - cy) / fy);
  Eigen::Vector2d xy = target;
  // Newton steps on distort(xy) = target; 8 converge to 1e-10 within the
  // field of view of the lenses this board uses (|k1| < 0.5).
  for (int i = 0; i < 8; ++i) {
    Eigen::Matrix2d j;
    const Eigen::Vector2d e = distort(xy, &j) - target;
    if (e.squaredNorm() < 1e-24)
      break;
    const double det = j.determinant();
    if (!(std::abs(det) > 1e-12))
      break;
    xy -= j.inverse() * e;
  }
  if (residual_px != nullptr)
    *residual_px = (normalised_to_pixel(xy) - pixel).norm();
  return xy;
}

Eigen::Vector2d PinholeRadtan::project(const Eigen::Vector3d& p_c,
                                       Eigen::Matrix<double, 2, 3>* jacobian) const noexcept {
  const double inv_z = 1.0 / p_c.z();
  const Eigen::Vector2d xy(p_c.x() * inv_z, p_c.y() * inv_z);
  Eigen::Matrix2d jd;
  const Eigen::Vector2d d = distort(xy, jacobian != nullptr ? &jd : nullptr);
  if (jacobian != nullptr) {
    Eigen::Matrix<double, 2, 3> dxy;
    dxy << inv_z, 0.0, -xy.x() * inv_z, 0.0, inv_z, -xy.y() * inv_z;
    Eigen::Matrix2d k = Eigen::Matrix2d::Zero();
    k(0, 0) = fx;
    k(1, 1) = fy;
    *jacobian = k * jd * dxy;
  }
  return {fx * d.x() + cx, fy * d.y() + cy};
}

}  // namespace gici::vision
