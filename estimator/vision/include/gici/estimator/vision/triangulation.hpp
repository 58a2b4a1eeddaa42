// Triangulation of a landmark from two or more observations (normalised,
// undistorted image coordinates) with known camera poses, and its inverse
// depth in an anchor camera (the landmark block of visual_factors.hpp).
//
// Linear (DLT) solution: each observation (x, y) of camera i gives the rows
// x P3 - P1 and y P3 - P2 of its projection P = [R_c_w | t]; the point is the
// null vector of their 4x4 normal matrix (accumulated in fixed-size storage,
// positions taken from the first camera's centre so ECEF coordinates keep
// their digits). Optional Gauss-Newton refinement of the normalised
// reprojection errors. Refused, with the reason in the error:
//   - fewer than two observations, or a non-finite value   kInvalidArgument
//   - the rays' parallax below the configured minimum (a pure rotation, no
//     motion), a degenerate system or a point at infinity    kOutOfRange
//   - a point behind (or closer than min_depth_m to) any camera  kOutOfRange
// Nothing allocates.
#pragma once

#include <Eigen/Core>
#include <span>

#include "gici/core/result.hpp"

namespace gici::vision {

// Camera in the world: p_w = r_w_c * p_c + p_w_c.
struct CameraPose {
  Eigen::Matrix3d r_w_c = Eigen::Matrix3d::Identity();
  Eigen::Vector3d p_w_c = Eigen::Vector3d::Zero();
};

// The camera of an IMU pose (p, R body -> world) through the extrinsics
// (camera origin p_b_c in body, rotation r_b_c camera -> body).
[[nodiscard]] CameraPose camera_pose(const Eigen::Vector3d& p_w_b, const Eigen::Matrix3d& r_w_b,
                                     const Eigen::Vector3d& p_b_c,
                                     const Eigen::Matrix3d& r_b_c) noexcept;

struct TriangulationConfig {
  double min_parallax_rad = 0.0175;  // ~1 deg: 8 px at a 460 px focal length
  double min_depth_m = 0.1;
  int refine_iterations = 5;  // Gauss-Newton steps after the DLT (0: none)
};

struct Triangulation {
  Eigen::Vector3d p_w = Eigen::Vector3d::Zero();
  double parallax_rad = 0.0;        // largest angle at the point between two camera centres
  double rms_error_normalised = 0;  // reprojection error, normalised image units
};

[[nodiscard]] Result<Triangulation> triangulate(std::span<const CameraPose> cameras,
                                                std::span<const Eigen::Vector2d> xy,
                                                const TriangulationConfig& config) noexcept;

// rho = 1 / z of the point in the anchor camera; an error if the point is
// not at least min_depth_m in front of it.
[[nodiscard]] Result<double> anchor_inverse_depth(const Eigen::Vector3d& p_w,
                                                  const CameraPose& anchor,
                                                  double min_depth_m) noexcept;

}  // namespace gici::vision
