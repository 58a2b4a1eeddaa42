#include "gici/estimator/vision/triangulation.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

namespace gici::vision {
namespace {

double angle_between(const Eigen::Vector3d& a, const Eigen::Vector3d& b) noexcept {
  return std::atan2(a.cross(b).norm(), a.dot(b));
}

// Largest angle between two of the vectors v(i), i < n.
template <typename Vectors>
double largest_angle(std::size_t n, const Vectors& v) noexcept {
  double best = 0.0;
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t k = i + 1; k < n; ++k)
      best = std::max(best, angle_between(v(i), v(k)));
  return best;
}

Status check_input(std::span<const CameraPose> cameras, std::span<const Eigen::Vector2d> xy,
                   const TriangulationConfig& config) noexcept {
  if (cameras.size() != xy.size())
    return make_error(Errc::kInvalidArgument, "triangulation: {} cameras for {} observations",
                      cameras.size(), xy.size());
  if (cameras.size() < 2)
    return make_error(Errc::kInvalidArgument, "triangulation: {} observation(s), need 2",
                      cameras.size());
  if (!(config.min_depth_m > 0.0) || !(config.min_parallax_rad >= 0.0))
    return make_error(Errc::kInvalidArgument, "triangulation: bad configuration");
  for (std::size_t i = 0; i < cameras.size(); ++i) {
    if (!cameras[i].r_w_c.allFinite() || !cameras[i].p_w_c.allFinite() || !xy[i].allFinite())
      return make_error(Errc::kInvalidArgument, "triangulation: observation {} not finite", i);
  }
  return {};
}

// Null vector of the DLT system, the point relative to `origin`.
Result<Eigen::Vector3d> linear_solution(std::span<const CameraPose> cameras,
                                        std::span<const Eigen::Vector2d> xy,
                                        const Eigen::Vector3d& origin) noexcept {
  Eigen::Matrix4d normal = Eigen::Matrix4d::Zero();
  for (std::size_t i = 0; i < cameras.size(); ++i) {
    const Eigen::Matrix3d r_c_w = cameras[i].r_w_c.transpose();
    const Eigen::Vector3d t = -r_c_w * (cameras[i].p_w_c - origin);
    Eigen::Matrix<double, 3, 4> p;
    p << r_c_w, t;
    for (int k = 0; k < 2; ++k) {
      Eigen::Matrix<double, 1, 4> row = xy[i](k) * p.row(2) - p.row(k);
      row.normalize();
      normal += row.transpose() * row;
    }
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d> eig(normal);
  const Eigen::Vector4d values = eig.eigenvalues();  // ascending
  if (eig.info() != Eigen::Success || !(values(1) > 1e-12 * values(3)))
    return make_error(Errc::kOutOfRange, "triangulation: degenerate system");
  const Eigen::Vector4d h = eig.eigenvectors().col(0);
  if (!(std::abs(h(3)) > 1e-12 * h.head<3>().norm()))
    return make_error(Errc::kOutOfRange, "triangulation: point at infinity");
  return Eigen::Vector3d(h.head<3>() / h(3));
}

// Gauss-Newton on the normalised reprojection errors; returns their RMS.
double refine(std::span<const CameraPose> cameras, std::span<const Eigen::Vector2d> xy,
              const Eigen::Vector3d& origin, int iterations, Eigen::Vector3d* x) noexcept {
  double rms = 0.0;
  for (int it = 0; it <= iterations; ++it) {
    Eigen::Matrix3d h = Eigen::Matrix3d::Zero();
    Eigen::Vector3d g = Eigen::Vector3d::Zero();
    double sum = 0.0;
    for (std::size_t i = 0; i < cameras.size(); ++i) {
      const Eigen::Matrix3d r_c_w = cameras[i].r_w_c.transpose();
      const Eigen::Vector3d p = r_c_w * (*x - (cameras[i].p_w_c - origin));
      const double iz = 1.0 / p.z();
      const Eigen::Vector2d r(p.x() * iz - xy[i].x(), p.y() * iz - xy[i].y());
      Eigen::Matrix<double, 2, 3> d;
      d << iz, 0.0, -p.x() * iz * iz, 0.0, iz, -p.y() * iz * iz;
      const Eigen::Matrix<double, 2, 3> j = d * r_c_w;
      h += j.transpose() * j;
      g += j.transpose() * r;
      sum += r.squaredNorm();
    }
    rms = std::sqrt(sum / static_cast<double>(cameras.size()));
    if (it == iterations)
      break;
    const Eigen::LDLT<Eigen::Matrix3d> ldlt(h);
    const Eigen::Vector3d step = ldlt.solve(-g);
    if (ldlt.info() != Eigen::Success || !step.allFinite())
      break;
    *x += step;
    if (step.norm() <= 1e-14 * std::max(1.0, x->norm()))
      iterations = it + 1;  // one more pass for the final RMS
  }
  return rms;
}

Status check_depths(std::span<const CameraPose> cameras, const Eigen::Vector3d& x,
                    const Eigen::Vector3d& origin, double min_depth_m) noexcept {
  for (std::size_t i = 0; i < cameras.size(); ++i) {
    const double z = cameras[i].r_w_c.col(2).dot(x - (cameras[i].p_w_c - origin));
    if (!(z >= min_depth_m))
      return make_error(Errc::kOutOfRange,
                        "triangulation: point {:.3f} m deep in camera {} (behind or nearer "
                        "than {} m)",
                        z, i, min_depth_m);
  }
  return {};
}

}  // namespace

CameraPose camera_pose(const Eigen::Vector3d& p_w_b, const Eigen::Matrix3d& r_w_b,
                       const Eigen::Vector3d& p_b_c, const Eigen::Matrix3d& r_b_c) noexcept {
  return CameraPose{r_w_b * r_b_c, p_w_b + r_w_b * p_b_c};
}

Result<Triangulation> triangulate(std::span<const CameraPose> cameras,
                                  std::span<const Eigen::Vector2d> xy,
                                  const TriangulationConfig& config) noexcept {
  if (auto ok = check_input(cameras, xy, config); !ok.ok())
    return ok.error();
  const std::size_t n = cameras.size();
  const double ray_parallax = largest_angle(n, [&](std::size_t i) {
    return Eigen::Vector3d(cameras[i].r_w_c * Eigen::Vector3d(xy[i].x(), xy[i].y(), 1.0));
  });
  if (!(ray_parallax >= config.min_parallax_rad))
    return make_error(Errc::kOutOfRange, "triangulation: ray parallax {:.4f} deg below {:.4f} deg",
                      ray_parallax * 57.29577951308232,
                      config.min_parallax_rad * 57.29577951308232);
  const Eigen::Vector3d origin = cameras[0].p_w_c;
  auto linear = linear_solution(cameras, xy, origin);
  if (!linear.ok())
    return linear.error();
  Eigen::Vector3d x = *linear;
  if (auto ok = check_depths(cameras, x, origin, config.min_depth_m); !ok.ok())
    return ok.error();
  Triangulation out;
  out.rms_error_normalised = refine(cameras, xy, origin, std::max(0, config.refine_iterations), &x);
  if (!x.allFinite())
    return make_error(Errc::kOutOfRange, "triangulation: refinement diverged");
  if (auto ok = check_depths(cameras, x, origin, config.min_depth_m); !ok.ok())
    return ok.error();
  out.parallax_rad = largest_angle(
      n, [&](std::size_t i) { return Eigen::Vector3d(cameras[i].p_w_c - origin - x); });
  if (!(out.parallax_rad >= config.min_parallax_rad))
    return make_error(
        Errc::kOutOfRange, "triangulation: parallax at the point {:.4f} deg below {:.4f} deg",
        out.parallax_rad * 57.29577951308232, config.min_parallax_rad * 57.29577951308232);
  out.p_w = x + origin;
  return out;
}

Result<double> anchor_inverse_depth(const Eigen::Vector3d& p_w, const CameraPose& anchor,
                                    double min_depth_m) noexcept {
  const double z = anchor.r_w_c.col(2).dot(p_w - anchor.p_w_c);
  if (!std::isfinite(z) || !(z >= min_depth_m))
    return make_error(Errc::kOutOfRange, "inverse depth: point {:.3f} m deep in the anchor", z);
  return 1.0 / z;
}

}  // namespace gici::vision
