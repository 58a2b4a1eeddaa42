// The camera's projection: pinhole with radial-tangential distortion (the
// model of OpenCV's calibration and of Kalibr's "pinhole-radtan"), for the
// MT9V034 behind an M12 lens.
//
// A point p_c = (X, Y, Z) in the camera frame (x right, y down, z along the
// optical axis) has the normalised coordinates (x, y) = (X / Z, Y / Z); with
// r^2 = x^2 + y^2 the distorted ones are
//   x_d = x (1 + k1 r^2 + k2 r^4) + 2 p1 x y + p2 (r^2 + 2 x^2)
//   y_d = y (1 + k1 r^2 + k2 r^4) + p1 (r^2 + 2 y^2) + 2 p2 x y
// and the pixel is (fx x_d + cx, fy y_d + cy), pixel centres at integers.
// undistort() inverts the distortion by Gauss-Newton on the 2x2 Jacobian
// (a fixed number of steps; the residual is reported).
//
// Everything here is allocation-free and noexcept.
#pragma once

#include <Eigen/Core>
#include <cstdint>

#include "gici/core/result.hpp"

namespace gici::vision {

struct PinholeRadtan {
  std::uint32_t width_px = 752;
  std::uint32_t height_px = 480;
  double fx = 460.0;  // pixels
  double fy = 460.0;
  double cx = 375.5;
  double cy = 239.5;
  double k1 = 0.0;
  double k2 = 0.0;
  double p1 = 0.0;
  double p2 = 0.0;

  // Errors: a non-positive focal length or image size, non-finite values.
  [[nodiscard]] Status validate() const;

  // Normalised (undistorted) -> distorted normalised, with the 2x2 Jacobian
  // d(distorted) / d(normalised) when jacobian is not null.
  [[nodiscard]] Eigen::Vector2d distort(const Eigen::Vector2d& xy,
                                        Eigen::Matrix2d* jacobian = nullptr) const noexcept;
  // Pixel -> normalised undistorted coordinates. `residual_px`, when not
  // null, gets the pixel distance between the re-projection of the result
  // and the input (0 without distortion).
  [[nodiscard]] Eigen::Vector2d undistort(const Eigen::Vector2d& pixel,
                                          double* residual_px = nullptr) const noexcept;
  // Normalised undistorted -> pixel.
  [[nodiscard]] Eigen::Vector2d normalised_to_pixel(const Eigen::Vector2d& xy) const noexcept;
  // Camera-frame point -> pixel, with d(pixel) / d(p_c) when jacobian is not
  // null. The point must be in front of the camera (Z > 0): the caller checks.
  [[nodiscard]] Eigen::Vector2d project(
      const Eigen::Vector3d& p_c, Eigen::Matrix<double, 2, 3>* jacobian = nullptr) const noexcept;
  // Ideal (undistorted) pixel of normalised coordinates: K (x, y, 1), the
  // image of a distortion-free camera with the same intrinsics.
  [[nodiscard]] Eigen::Vector2d ideal_pixel(const Eigen::Vector2d& xy) const noexcept {
    return {fx * xy.x() + cx, fy * xy.y() + cy};
  }
  [[nodiscard]] bool inside(const Eigen::Vector2d& pixel, double border_px = 0.0) const noexcept {
    return pixel.x() >= border_px && pixel.y() >= border_px &&
           pixel.x() <= static_cast<double>(width_px) - 1.0 - border_px &&
           pixel.y() <= static_cast<double>(height_px) - 1.0 - border_px;
  }
};

}  // namespace gici::vision
