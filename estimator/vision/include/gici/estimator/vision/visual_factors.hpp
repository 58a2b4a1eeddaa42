// Visual factors of the graph: a landmark seen from two keyframes.
//
// Landmark: inverse depth anchored in a keyframe. The anchor's observation
// gives the bearing b = [x_a, y_a, 1] (normalised, undistorted image plane,
// held fixed) and the landmark is one parameter block, the inverse depth rho:
// p_in_anchor_cam = b / rho. One parameter instead of three, and far points
// stay well conditioned: rho -> 0 is a finite value with a near-linear
// residual, where a Euclidean point runs off to infinity along a flat
// valley.
//
// Reprojection into an observing keyframe j (j != anchor; the anchor's own
// observation defines b, so it is not a factor):
//   P_w  = R_a (R_bc b(td) / rho + p_bc) + p_a
//   P_cj = R_bc^T (R_j^T (P_w - p_j) - p_bc)
//   r    = f / sigma_px * (proj(P_cj) - z_j(td)),  proj(P) = (P_x / P_z, P_y / P_z)
// with f the focal length in pixels (sigma is in pixels). It is evaluated as
// proj(rho P_cj), which stays finite at rho = 0 (a point at infinity, seen
// through the rotations only): far points need no special case.
//
// Time offset td (Qin and Shen 2018, online temporal calibration): an image
// stamped t was exposed at t - td on the IMU clock, and its keyframe state
// sits at t - td0 (td0: the offset in use when the keyframe was made). A
// feature moving at v (normalised units per second, from the frontend's
// consecutive positions) is, at the state's time,
//   z(td) = z + v (td - td0),
// for the observing frame's z_j and the anchor's [x_a, y_a] alike (the anchor
// velocity may be zero when unknown). td is observable from moving features.
//
// Parameter blocks, in this order:
//   p_a 3, q_a 4   anchor IMU pose: ECEF position, body -> ECEF quaternion
//   p_j 3, q_j 4   observing IMU pose
//   p_bc 3, q_bc 4 camera -> body extrinsics (camera origin in body, rotation)
//   rho 1          inverse depth in the anchor camera (1/m)
//   td 1           camera-IMU time offset (s)
// Quaternions are [w, x, y, z] with the graph's left perturbation
// (block_math.hpp); each block may be held constant. Jacobians are analytic,
// in the ambient form Ceres expects. Evaluate() fails (returns false) for
// rho < 0 (behind the anchor) or a point less than kMinDepthM in front of
// camera j, so the solver refuses such a step. set() re-arms the factor without allocating.
#pragma once

#include <ceres/cost_function.h>

#include <Eigen/Core>

#include "gici/core/result.hpp"

namespace gici::vision {

inline constexpr double kMinDepthM = 1e-3;  // a point closer than this is not in front

struct FeatureTrack {
  Eigen::Vector2d xy = Eigen::Vector2d::Zero();              // normalised, undistorted
  Eigen::Vector2d velocity_per_s = Eigen::Vector2d::Zero();  // d xy / dt
};

class ReprojectionFactor final : public ceres::CostFunction {
 public:
  ReprojectionFactor();

  // Errors when a value is not finite, the focal length or sigma is not
  // positive.
  Status set(const FeatureTrack& anchor, const FeatureTrack& observed, double td0_s,
             double focal_px, double sigma_px) noexcept;

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;

 private:
  FeatureTrack anchor_;
  FeatureTrack observed_;
  double td0_s_ = 0.0;
  double scale_ = 1.0;  // f / sigma
};

}  // namespace gici::vision
