// gici-pos camera input (--camera FILE, --features FILE) for the visual
// window on the LC estimator (SRR: GNSS solution + raw IMU + raw camera).
//
// The camera's YAML: a `camera:` section with the keys gici-sim writes in its
// scenario.yaml (a real camera's file gives the same keys; other keys of the
// section and of the file are not read):
//   camera:
//     intrinsics: {fx: 460, fy: 460, ...}   # focal lengths (px): the pixel sigma's scale
//     mount: {r_bc: [[r00, r01, r02], [r10, r11, r12], [r20, r21, r22]],  # rows; columns:
//             p_bc_m: [x, y, z]}            # the camera axes in the body; camera origin
//     td_s: 0.008                           # time offset: exposure mid = stamp + td_s
//     pixel_sigma_px: 0.5                   # per axis, of every feature
// The body frame is the IMU's after --imu-mounting (LC's body).
//
// The feature list: gici-sim's features.csv (docs/formats.md; the reader of
// host/sim/scenario camera_files.hpp): one line per (frame, feature), the
// frame's stamp in GPS time, the normalised undistorted x, y. Grouped here
// into frames with strictly increasing stamps.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "gici/core/result.hpp"
#include "gici/core/time.hpp"
#include "gici/estimator/vision/visual_window.hpp"

namespace gici::pos {

struct CameraInput {
  double fx_px = 0.0, fy_px = 0.0;
  Eigen::Matrix3d r_b_c = Eigen::Matrix3d::Identity();  // camera -> body
  Eigen::Vector3d p_b_c_m = Eigen::Vector3d::Zero();    // camera origin in the body
  double td_s = 0.0;                                    // exposure mid = stamp + td_s
  double pixel_sigma_px = 0.0;
};

// Errors name `source`, the line and the key (missing, not a number, out of
// range, a rotation that is not one).
Result<CameraInput> parse_camera_yaml(std::string_view text, std::string_view source);
Result<CameraInput> read_camera_yaml(const std::string& path);

// Frame k: stamps[k], its features features[begin[k] .. begin[k + 1]).
struct FeatureFrames {
  std::vector<GpsTime> stamps;
  std::vector<std::uint32_t> begin;  // stamps.size() + 1 entries
  std::vector<vision::FrameFeature> features;
  [[nodiscard]] std::size_t size() const noexcept { return stamps.size(); }
};

// Every feature gets `sigma_px`. Errors name the file (and the line where the
// reader knows it); two frames with one stamp are an error.
Result<FeatureFrames> read_feature_frames(const std::string& path, double sigma_px);

}  // namespace gici::pos
