// The visual frontend: corners tracked from frame to frame on 8-bit grey
// images (the MT9V034's 752x480 GREY), the measurement source of the visual
// factors.
//
// Per frame (track()):
//   1. Pyramid: cv::buildOpticalFlowPyramid into the frontend's own pyramid
//      buffers (pyramid_levels levels above the image, window klt_window_px).
//   2. Prediction: with the IMU's rotation from the previous camera frame to
//      this one (FrameMotion::R_cur_prev), each feature's first guess is the
//      image of its bearing rotated by it (the infinite homography
//      K R K^-1 through the distortion model): a fast turn then starts the
//      KLT search where the corner went, not where it was.
//   3. Tracking: pyramidal Lucas-Kanade (cv::calcOpticalFlowPyrLK) from
//      that guess; lost when the KLT fails, leaves the image (border_px) or,
//      with backward_check, when tracking back lands more than
//      backward_max_px from where it started.
//   4. Outliers: RANSAC on the undistorted ("ideal") pixels of previous and
//      current frame, threshold ransac_threshold_px: features that do not
//      move with the static scene (moving objects, KLT slips) are dropped.
//      Model: a homography (cv::findHomography) first; when it leaves more
//      than a tenth of the tracks out and the rotation-compensated median
//      parallax is 2 px or more, the fundamental matrix
//      (cv::findFundamentalMat, FM_RANSAC). A homography explains zero
//      motion, pure rotation and planar or distant scenes, where the
//      fundamental matrix is degenerate and would fit outliers too.
//      With fewer than 8 tracks the test is skipped (counted). Two views
//      cannot tell an object moving along the epipolar lines of a
//      translating camera from a nearer static point: the estimator's
//      multi-view reprojection test is what catches those.
//   5. Detection: the image is split into grid_cols x grid_rows cells with a
//      quota of max_features / cells (rounded up) each. Shi-Tomasi response
//      (cv::cornerMinEigenVal, block shi_tomasi_block) into the frontend's
//      own image; candidates are its 3x3 local maxima above
//      shi_tomasi_quality x the strongest, outside the mask image (zero
//      pixels of the create() mask: e.g. the car's bonnet) and min_distance_px
//      away from the tracked features; strongest first, a cell takes up to
//      its quota and each new corner masks its own disc. So features spread
//      over the image instead of gathering on one texture. New corners are
//      refined to sub-pixel (cv::cornerSubPix, subpixel_half_window_px).
//   6. Keyframe: the frame is a keyframe when it is the first, or the
//      tracked share of the last keyframe's features falls below
//      keyframe_min_tracked_ratio, or the median parallax to the last
//      keyframe (rotation-compensated with the accumulated IMU rotation when
//      given) exceeds keyframe_parallax_px, or the rotation since it exceeds
//      keyframe_angle_deg, or the distance travelled (FrameMotion, from the
//      estimator) exceeds keyframe_distance_m, or keyframe_interval_s has
//      passed.
//
// Output (FrameFeatures): per feature a stable id, the pixel, the undistorted
// normalised coordinates (the bearing (x, y, 1)), the track length in frames
// and whether it is new in this frame. Counters per frame and in total;
// every finished track's length goes into a histogram.
//
// Memory: everything of the frontend's own (feature arrays, pyramids, mask,
// scratch point lists) is sized in create(); a frame of the size given there
// allocates nothing of it. OpenCV allocates its own scratch inside the calls
// (their APIs take no workspace): cornerMinEigenVal (gradient images),
// findHomography / findFundamentalMat (a few blocks), and
// calcOpticalFlowPyrLK per level and pass: about 90 blocks per frame
// (measured). That is the allocation left per frame; the frontend runs in
// its own thread off the IMU / GNSS path, so it never delays them. The tests
// count it.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <memory>
#include <span>

#include "gici/core/result.hpp"
#include "gici/estimator/vision/camera_model.hpp"

namespace gici::vision {

// An 8-bit grey image in someone else's memory: pixel (x, y) is
// pixels[y * stride_bytes + x].
struct ImageView {
  const std::uint8_t* pixels = nullptr;
  std::uint32_t width_px = 0;
  std::uint32_t height_px = 0;
  std::uint32_t stride_bytes = 0;
};

struct FrontendConfig {
  int max_features = 150;
  int grid_cols = 8;
  int grid_rows = 5;
  double min_distance_px = 20.0;
  double shi_tomasi_quality = 0.01;
  int shi_tomasi_block = 3;
  // New corners refined to sub-pixel (cv::cornerSubPix over a
  // (2 w + 1)^2 window; 0: integer positions).
  int subpixel_half_window_px = 3;
  int pyramid_levels = 3;
  int klt_window_px = 21;
  int klt_max_iterations = 30;
  double klt_epsilon = 0.01;
  double border_px = 2.0;
  bool backward_check = true;
  double backward_max_px = 0.5;
  double ransac_threshold_px = 1.0;
  double ransac_confidence = 0.99;
  double keyframe_min_tracked_ratio = 0.6;
  double keyframe_parallax_px = 15.0;
  double keyframe_angle_deg = 10.0;
  double keyframe_distance_m = 2.0;
  double keyframe_interval_s = 1.0;
  // create() sets OpenCV to run its loops on the calling thread
  // (cv::setNumThreads(0), process-wide): no worker threads beside the
  // real-time ones, the same results run to run, and every allocation on
  // the frontend's thread where the tests count it.
  bool opencv_sequential = true;
};

// What the IMU and the estimator know of the motion since the previous frame.
struct FrameMotion {
  bool has_rotation = false;
  // Rotation from the previous camera frame to this one: a direction d_prev
  // in the previous camera frame is R_cur_prev * d_prev in this one.
  Eigen::Matrix3d R_cur_prev = Eigen::Matrix3d::Identity();
  // Distance travelled since the last keyframe (m); negative: unknown.
  double distance_since_keyframe_m = -1.0;
};

struct Feature {
  std::uint64_t id = 0;
  Eigen::Vector2f pixel = Eigen::Vector2f::Zero();
  Eigen::Vector2d normalised = Eigen::Vector2d::Zero();  // undistorted (x, y) of (x, y, 1)
  std::uint32_t track_length = 1;                        // frames seen, this one included
  bool is_new = true;
};

struct FrameCounts {
  int tracked = 0;          // features carried over from the previous frame
  int klt_lost = 0;         // KLT failed or left the image
  int backward_lost = 0;    // forward-backward check failed
  int ransac_outliers = 0;  // did not fit the fundamental matrix
  int detected = 0;         // new corners
  bool ransac_skipped = false;
};

struct FrameFeatures {
  double t_s = 0.0;
  bool keyframe = false;
  int num_features = 0;
  std::span<const Feature> features;  // into the frontend's storage; valid until the next track()
  FrameCounts counts;
};

inline constexpr int kTrackLengthBins = 64;  // the last bin holds every track that long or longer

struct FrontendTotals {
  std::uint64_t frames = 0;
  std::uint64_t keyframes = 0;
  std::uint64_t ransac_input = 0;     // tracks tested
  std::uint64_t ransac_inliers = 0;   // of them kept
  std::uint64_t ransac_skipped = 0;   // frames with too few tracks for the test
  std::uint64_t homography_fits = 0;  // frames tested with a homography
  std::uint64_t fundamental_fits = 0;
  std::uint64_t candidates_dropped = 0;  // corner candidates beyond the fixed store
  std::uint64_t klt_lost = 0;
  std::uint64_t backward_lost = 0;
  std::uint64_t detected = 0;
  std::uint64_t tracks_finished = 0;  // lost or rejected after at least one frame
  std::uint64_t rejected_frames = 0;  // wrong size, time not increasing
  // Finished tracks by length in frames (index = length, last bin: longer).
  std::array<std::uint64_t, kTrackLengthBins> track_lengths{};
  [[nodiscard]] double inlier_ratio() const noexcept {
    return ransac_input == 0
               ? 0.0
               : static_cast<double>(ransac_inliers) / static_cast<double>(ransac_input);
  }
  [[nodiscard]] double mean_track_length() const noexcept;
};

class VisualFrontend {
 public:
  // mask: optional, width x height, zero where no corner may be taken
  // (copied). Errors: a bad camera model or configuration, a mask of another
  // size.
  static Result<std::unique_ptr<VisualFrontend>> create(const PinholeRadtan& camera,
                                                        const FrontendConfig& config,
                                                        const ImageView* mask = nullptr);
  ~VisualFrontend();
  VisualFrontend(const VisualFrontend&) = delete;
  VisualFrontend& operator=(const VisualFrontend&) = delete;

  // One frame at time t_s (exposure mid, seconds on any monotonic scale).
  // Errors (the frame is dropped and counted; the tracks stay): an image of
  // another size than the camera's, a time not after the previous frame's.
  Result<FrameFeatures> track(const ImageView& image, double t_s, const FrameMotion& motion);

  [[nodiscard]] const FrontendTotals& totals() const noexcept;
  [[nodiscard]] const PinholeRadtan& camera() const noexcept;
  [[nodiscard]] const FrontendConfig& config() const noexcept;

 private:
  struct Impl;
  explicit VisualFrontend(std::unique_ptr<Impl> impl) noexcept;
  std::unique_ptr<Impl> impl_;
};

}  // namespace gici::vision
