// The scene the simulated camera sees: a field of point landmarks along the
// drive, and their image through the camera model, so the visual frontend
// runs on pixels rather than on feature lists.
//
// Field (make_landmark_field): walking the trajectory every spacing_m of
// path, one landmark on each side (the facades of a street): lateral offset
// uniform in [min_offset_m, max_offset_m] perpendicular to the heading,
// height above the IMU uniform in [min_height_m, max_height_m], seeded
// (stream "landmarks"). Stops are skipped (no path travelled).
//
// Image (render_landmarks): a flat background (background grey) with every
// landmark in front of the camera (depth in [min_depth_m, max_depth_m]) drawn
// as a 2x2 checker corner centred on its projection: half size
// h = clamp(fx * corner_size_m / depth, min_half_px, max_half_px), one pair
// of opposite quadrants light, the other dark; each landmark's two levels
// and which pair is light follow from its id (light between bright and 45 %
// of the way to the background, dark likewise from dark), since real corners
// differ and identical ones side by side let a tracker slip. Pixels are
// area-sampled (pixel centres at integers, each pixel the mean of the
// pattern over its square), so the corner's true position is the projected
// point to sub-pixel precision. Far landmarks are drawn first: near ones hide
// them. The camera: camera_model.hpp's pinhole-radtan behind a mount
// (camera axes in the body frame and its origin); the default looks forward
// (camera z = body x, camera x = body y (right), camera y = body z (down)).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <span>
#include <vector>

#include "gici/core/result.hpp"
#include "gici/estimator/vision/camera_model.hpp"
#include "gici/scenario/camera_files.hpp"
#include "gici/scenario/trajectory.hpp"

namespace gici::scenario {

struct LandmarkFieldConfig {
  std::uint64_t seed = 1;
  double spacing_m = 1.5;
  double min_offset_m = 6.0;
  double max_offset_m = 25.0;
  double min_height_m = -1.0;
  double max_height_m = 8.0;
};

// Errors: a non-positive spacing, offsets or heights out of order.
Result<std::vector<Landmark>> make_landmark_field(const Trajectory& trajectory,
                                                  const LandmarkFieldConfig& config);

struct CameraMount {
  // Columns: the camera's x, y, z axes in the body frame (FRD).
  Eigen::Matrix3d r_bc = (Eigen::Matrix3d() << 0, 0, 1, 1, 0, 0, 0, 1, 0).finished();
  Eigen::Vector3d p_bc_m{0.3, 0.0, -0.4};  // camera origin in the body frame
};

struct RenderConfig {
  std::uint8_t background = 90;
  std::uint8_t bright = 220;
  std::uint8_t dark = 25;
  double corner_size_m = 0.25;
  double min_half_px = 3.0;
  double max_half_px = 10.0;
  double min_depth_m = 1.0;
  double max_depth_m = 60.0;
};

struct VisibleLandmark {
  std::uint32_t id = 0;
  Eigen::Vector2d pixel = Eigen::Vector2d::Zero();
  double depth_m = 0.0;
  double half_px = 0.0;
};

// Renders the view from the body state `body` (its r_eb, p_ecef_m) into
// `image` (width x height of the camera, row stride `stride_bytes`).
// `visible`, when not null, gets the landmarks drawn (cleared first; its
// capacity should cover them: it is the caller's buffer). Errors: an image
// buffer smaller than the camera's frame.
Status render_landmarks(const vision::PinholeRadtan& camera, const CameraMount& mount,
                        const RenderConfig& config, std::span<const Landmark> landmarks,
                        const TruthState& body, std::span<std::uint8_t> image,
                        std::uint32_t stride_bytes, std::vector<VisibleLandmark>* visible);

// The landmarks the camera sees from `body` as point features (the feature
// list): depth in [config.min_depth_m, config.max_depth_m] and the
// projection inside the image (camera.inside); `pixel` is the exact
// projection, half_px 0. `seen` is cleared first, in landmark order.
void observe_landmarks(const vision::PinholeRadtan& camera, const CameraMount& mount,
                       const RenderConfig& config, std::span<const Landmark> landmarks,
                       const TruthState& body, std::vector<VisibleLandmark>& seen);

}  // namespace gici::scenario
