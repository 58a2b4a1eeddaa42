#include "gici/estimator/vision/frontend.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>
#include <vector>

namespace gici::vision {

namespace {

constexpr double kRadToDeg = 180.0 / 3.14159265358979323846;
// Below this median rotation-compensated parallax (ideal pixels) the epipolar
// geometry is degenerate (no translation seen): the outlier test fits a
// homography instead of a fundamental matrix (zero motion, pure rotation).
constexpr double kSmallParallaxPx = 2.0;
constexpr int kMinRansacTracks = 8;
// Corner candidates (local maxima of the Shi-Tomasi response) kept per frame;
// a textured 752x480 frame has a few thousand above 1 % of the strongest.
constexpr std::size_t kMaxCandidates = 32768;

Status check_config(const FrontendConfig& c) {
  if (c.max_features < 1 || c.max_features > 2000)
    return make_error(Errc::kInvalidArgument, "frontend: max_features {} outside 1..2000",
                      c.max_features);
  if (c.grid_cols < 1 || c.grid_rows < 1 || c.grid_cols * c.grid_rows > c.max_features)
    return make_error(Errc::kInvalidArgument,
                      "frontend: grid {}x{} must be at least 1x1 and at most max_features cells",
                      c.grid_cols, c.grid_rows);
  if (c.pyramid_levels < 0 || c.pyramid_levels > 6)
    return make_error(Errc::kInvalidArgument, "frontend: pyramid_levels {} outside 0..6",
                      c.pyramid_levels);
  if (c.klt_window_px < 5 || c.klt_window_px % 2 == 0)
    return make_error(Errc::kInvalidArgument, "frontend: klt_window_px {} must be odd and >= 5",
                      c.klt_window_px);
  if (!(c.min_distance_px >= 1.0) || !(c.ransac_threshold_px > 0.0) ||
      !(c.shi_tomasi_quality > 0.0 && c.shi_tomasi_quality < 1.0) ||
      !(c.ransac_confidence > 0.0 && c.ransac_confidence < 1.0))
    return make_error(Errc::kInvalidArgument,
                      "frontend: min_distance_px >= 1, ransac_threshold_px > 0, "
                      "shi_tomasi_quality and ransac_confidence in (0, 1) required");
  return {};
}

double rotation_angle_deg(const Eigen::Matrix3d& r) {
  const double c = std::clamp((r.trace() - 1.0) * 0.5, -1.0, 1.0);
  return std::acos(c) * kRadToDeg;
}

}  // namespace

double FrontendTotals::mean_track_length() const noexcept {
  std::uint64_t n = 0;
  std::uint64_t sum = 0;
  for (std::size_t i = 0; i < track_lengths.size(); ++i) {
    n += track_lengths[i];
    sum += track_lengths[i] * i;
  }
  return n == 0 ? 0.0 : static_cast<double>(sum) / static_cast<double>(n);
}

struct VisualFrontend::Impl {
  PinholeRadtan camera;
  FrontendConfig config;
  cv::Mat user_mask;  // 255 allowed, 0 forbidden
  cv::Mat work_mask;
  std::vector<cv::Mat> prev_pyr;
  std::vector<cv::Mat> cur_pyr;
  cv::Size window;
  cv::TermCriteria criteria;

  std::vector<Feature> features;  // sorted by id
  std::vector<Feature> next;
  struct Candidate {
    float score;
    int x, y;
  };
  std::vector<cv::Point2f> prev_pts, cur_pts, back_pts, ideal_prev, ideal_cur;
  std::vector<Candidate> candidates;
  std::vector<cv::Point2f> corner_pts;
  cv::Mat eigen;  // Shi-Tomasi response
  std::vector<unsigned char> status, back_status, inliers;
  std::vector<float> err;
  std::vector<int> cell_count;
  std::vector<double> scratch;

  // The last keyframe: its features (sorted by id) and the rotation since.
  std::vector<std::pair<std::uint64_t, Eigen::Vector2d>> kf;
  Eigen::Matrix3d R_cur_kf = Eigen::Matrix3d::Identity();
  double kf_t_s = 0.0;

  bool have_frame = false;
  double last_t_s = 0.0;
  std::uint64_t next_id = 1;
  FrontendTotals totals;

  void reserve() {
    const auto n = static_cast<std::size_t>(config.max_features);
    features.reserve(n);
    next.reserve(n);
    for (auto* v : {&prev_pts, &cur_pts, &back_pts, &ideal_prev, &ideal_cur})
      v->reserve(n);
    candidates.reserve(kMaxCandidates);
    corner_pts.reserve(n);
    for (auto* v : {&status, &back_status, &inliers})
      v->reserve(n);
    err.reserve(n);
    scratch.reserve(n);
    kf.reserve(n);
    cell_count.assign(static_cast<std::size_t>(config.grid_cols * config.grid_rows), 0);
  }

  int cell_of(const cv::Point2f& p) const {
    const int cx = std::clamp(static_cast<int>(p.x * static_cast<float>(config.grid_cols) /
                                               static_cast<float>(camera.width_px)),
                              0, config.grid_cols - 1);
    const int cy = std::clamp(static_cast<int>(p.y * static_cast<float>(config.grid_rows) /
                                               static_cast<float>(camera.height_px)),
                              0, config.grid_rows - 1);
    return cy * config.grid_cols + cx;
  }

  void finish_track(const Feature& f) {
    ++totals.tracks_finished;
    ++totals.track_lengths[std::min<std::size_t>(f.track_length, kTrackLengthBins - 1)];
  }

  Eigen::Vector2d predicted_pixel(const Feature& f, const FrameMotion& motion) const {
    if (!motion.has_rotation)
      return f.pixel.cast<double>();
    const Eigen::Vector3d d =
        motion.R_cur_prev * Eigen::Vector3d(f.normalised.x(), f.normalised.y(), 1.0);
    if (d.z() < 0.1)
      return f.pixel.cast<double>();
    const Eigen::Vector2d p = camera.normalised_to_pixel(d.head<2>() / d.z());
    return camera.inside(p, config.border_px) ? p : f.pixel.cast<double>();
  }

  // Steps 2-3: KLT from the previous pyramid; the survivors go to `next`.
  void track_features(const FrameMotion& motion, FrameCounts& counts) {
    prev_pts.clear();
    cur_pts.clear();
    for (const Feature& f : features) {
      prev_pts.emplace_back(f.pixel.x(), f.pixel.y());
      const Eigen::Vector2d p = predicted_pixel(f, motion);
      cur_pts.emplace_back(static_cast<float>(p.x()), static_cast<float>(p.y()));
    }
    next.clear();
    if (features.empty())
      return;
    cv::calcOpticalFlowPyrLK(prev_pyr, cur_pyr, prev_pts, cur_pts, status, err, window,
                             config.pyramid_levels, criteria, cv::OPTFLOW_USE_INITIAL_FLOW);
    if (config.backward_check) {
      back_pts.assign(prev_pts.begin(), prev_pts.end());
      cv::calcOpticalFlowPyrLK(cur_pyr, prev_pyr, cur_pts, back_pts, back_status, err, window,
                               config.pyramid_levels, criteria, cv::OPTFLOW_USE_INITIAL_FLOW);
    }
    for (std::size_t i = 0; i < features.size(); ++i) {
      const Eigen::Vector2d p(cur_pts[i].x, cur_pts[i].y);
      if (status[i] == 0 || !camera.inside(p, config.border_px)) {
        ++counts.klt_lost;
        finish_track(features[i]);
        continue;
      }
      if (config.backward_check) {
        const double dx = back_pts[i].x - prev_pts[i].x;
        const double dy = back_pts[i].y - prev_pts[i].y;
        if (back_status[i] == 0 ||
            dx * dx + dy * dy > config.backward_max_px * config.backward_max_px) {
          ++counts.backward_lost;
          finish_track(features[i]);
          continue;
        }
      }
      Feature f = features[i];
      f.pixel = Eigen::Vector2f(cur_pts[i].x, cur_pts[i].y);
      f.normalised = camera.undistort(p);
      ++f.track_length;
      f.is_new = false;
      next.push_back(f);
      // Both bearings as ideal pixels for the outlier test.
      const Eigen::Vector2d ip = camera.ideal_pixel(features[i].normalised);
      ideal_prev.emplace_back(static_cast<float>(ip.x()), static_cast<float>(ip.y()));
      const Eigen::Vector2d ic = camera.ideal_pixel(f.normalised);
      ideal_cur.emplace_back(static_cast<float>(ic.x()), static_cast<float>(ic.y()));
    }
  }

  // Median rotation-compensated parallax between ideal_prev and ideal_cur.
  double median_parallax(const FrameMotion& motion) {
    scratch.clear();
    for (std::size_t i = 0; i < ideal_prev.size(); ++i) {
      Eigen::Vector2d prev((ideal_prev[i].x - camera.cx) / camera.fx,
                           (ideal_prev[i].y - camera.cy) / camera.fy);
      if (motion.has_rotation) {
        const Eigen::Vector3d d = motion.R_cur_prev * Eigen::Vector3d(prev.x(), prev.y(), 1.0);
        if (d.z() > 0.1)
          prev = d.head<2>() / d.z();
      }
      const Eigen::Vector2d ip = camera.ideal_pixel(prev);
      scratch.push_back(std::hypot(ip.x() - ideal_cur[i].x, ip.y() - ideal_cur[i].y));
    }
    if (scratch.empty())
      return 0.0;
    auto mid = scratch.begin() + static_cast<std::ptrdiff_t>(scratch.size() / 2);
    std::nth_element(scratch.begin(), mid, scratch.end());
    return *mid;
  }

  // Step 4: RANSAC; the outliers leave `next`.
  void reject_outliers(const FrameMotion& motion, FrameCounts& counts) {
    if (next.size() < static_cast<std::size_t>(kMinRansacTracks)) {
      counts.ransac_skipped = true;
      ++totals.ransac_skipped;
      return;
    }
    // A homography explains zero motion, a pure rotation and a planar or
    // distant scene; there the fundamental matrix is degenerate (a family
    // of them fits, outliers included). So: the homography first, and the
    // fundamental matrix only when it leaves more than a tenth out and
    // the tracks show parallax.
    cv::findHomography(ideal_prev, ideal_cur, cv::RANSAC, config.ransac_threshold_px, inliers, 2000,
                       config.ransac_confidence);
    const auto fitted = static_cast<std::size_t>(std::count(inliers.begin(), inliers.end(), 1));
    if (inliers.size() == next.size() && fitted * 10 < next.size() * 9 &&
        median_parallax(motion) >= kSmallParallaxPx) {
      cv::findFundamentalMat(ideal_prev, ideal_cur, cv::FM_RANSAC, config.ransac_threshold_px,
                             config.ransac_confidence, inliers);
      ++totals.fundamental_fits;
    } else {
      ++totals.homography_fits;
    }
    if (inliers.size() != next.size()) {
      // The fit failed (degenerate set): keep the tracks, count the frame.
      counts.ransac_skipped = true;
      ++totals.ransac_skipped;
      return;
    }
    totals.ransac_input += next.size();
    std::size_t kept = 0;
    for (std::size_t i = 0; i < next.size(); ++i) {
      if (inliers[i] == 0) {
        ++counts.ransac_outliers;
        Feature lost = next[i];
        --lost.track_length;  // seen up to the previous frame
        finish_track(lost);
        continue;
      }
      next[kept++] = next[i];
    }
    next.resize(kept);
    totals.ransac_inliers += kept;
  }

  // Step 5: new corners in the cells below quota.
  void detect(const cv::Mat& image, FrameCounts& counts) {
    const int cells = config.grid_cols * config.grid_rows;
    const int quota = (config.max_features + cells - 1) / cells;
    const int missing = config.max_features - static_cast<int>(next.size());
    if (missing <= 0)
      return;
    std::fill(cell_count.begin(), cell_count.end(), 0);
    user_mask.copyTo(work_mask);
    const int radius = static_cast<int>(std::lround(config.min_distance_px));
    for (const Feature& f : next) {
      ++cell_count[static_cast<std::size_t>(cell_of(cv::Point2f(f.pixel.x(), f.pixel.y())))];
      cv::circle(work_mask,
                 cv::Point(static_cast<int>(std::lround(f.pixel.x())),
                           static_cast<int>(std::lround(f.pixel.y()))),
                 radius, cv::Scalar(0), cv::FILLED);
    }
    // Shi-Tomasi: the smaller eigenvalue of the gradients' structure tensor
    // over a block, into the frontend's own image. Candidates are its local
    // maxima (3x3) above quality x the image's strongest corner and inside
    // the mask; strongest first, each cell takes up to its quota, each
    // accepted corner masks its min_distance disc.
    cv::cornerMinEigenVal(image, eigen, config.shi_tomasi_block, 3);
    double strongest = 0.0;
    cv::minMaxLoc(eigen, nullptr, &strongest);
    const auto threshold = static_cast<float>(config.shi_tomasi_quality * strongest);
    candidates.clear();
    const int b = std::max(1, static_cast<int>(std::ceil(config.border_px)));
    for (int y = b; y < eigen.rows - b; ++y) {
      const float* up = eigen.ptr<float>(y - 1);
      const float* row = eigen.ptr<float>(y);
      const float* down = eigen.ptr<float>(y + 1);
      const std::uint8_t* allowed = work_mask.ptr<std::uint8_t>(y);
      for (int x = b; x < eigen.cols - b; ++x) {
        const float v = row[x];
        if (v <= threshold || allowed[x] == 0)
          continue;
        // Ties go to the first in scan order.
        if (v <= up[x - 1] || v <= up[x] || v <= up[x + 1] || v <= row[x - 1] || v < row[x + 1] ||
            v < down[x - 1] || v < down[x] || v < down[x + 1])
          continue;
        if (candidates.size() == candidates.capacity()) {
          ++totals.candidates_dropped;
          continue;
        }
        candidates.push_back(Candidate{v, x, y});
      }
    }
    std::sort(candidates.begin(), candidates.end(), [](const Candidate& l, const Candidate& r) {
      return l.score > r.score || (l.score == r.score && (l.y < r.y || (l.y == r.y && l.x < r.x)));
    });
    int added = 0;
    for (const Candidate& c : candidates) {
      if (added >= missing)
        break;
      const cv::Point2f p(static_cast<float>(c.x), static_cast<float>(c.y));
      const int cell = cell_of(p);
      if (cell_count[static_cast<std::size_t>(cell)] >= quota ||
          work_mask.at<std::uint8_t>(c.y, c.x) == 0)
        continue;
      ++cell_count[static_cast<std::size_t>(cell)];
      cv::circle(work_mask, cv::Point(c.x, c.y), radius, cv::Scalar(0), cv::FILLED);
      Feature f;
      f.id = next_id++;
      f.pixel = Eigen::Vector2f(p.x, p.y);
      f.normalised = camera.undistort(Eigen::Vector2d(c.x, c.y));
      f.track_length = 1;
      f.is_new = true;
      next.push_back(f);
      ++added;
    }
    counts.detected = added;
    refine_new(image, next.size() - static_cast<std::size_t>(added));
  }

  // Sub-pixel positions of the corners just detected (cv::cornerSubPix: the
  // point where the gradients around it are orthogonal to the offsets, a
  // saddle or a corner); a refinement that moves more than 1 px, leaves the
  // image, enters the mask or another grid cell keeps the integer position.
  void refine_new(const cv::Mat& image, std::size_t first) {
    if (config.subpixel_half_window_px <= 0 || first >= next.size())
      return;
    corner_pts.clear();
    for (std::size_t i = first; i < next.size(); ++i)
      corner_pts.emplace_back(next[i].pixel.x(), next[i].pixel.y());
    const int w = config.subpixel_half_window_px;
    cv::cornerSubPix(image, corner_pts, cv::Size(w, w), cv::Size(-1, -1),
                     cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 20, 0.01));
    for (std::size_t i = first; i < next.size(); ++i) {
      const cv::Point2f& r = corner_pts[i - first];
      const Eigen::Vector2d p(r.x, r.y);
      if (!std::isfinite(r.x) || !std::isfinite(r.y) ||
          (p - next[i].pixel.cast<double>()).norm() > 1.0 || !camera.inside(p, config.border_px) ||
          user_mask.at<std::uint8_t>(static_cast<int>(std::lround(r.y)),
                                     static_cast<int>(std::lround(r.x))) == 0 ||
          cell_of(r) != cell_of(cv::Point2f(next[i].pixel.x(), next[i].pixel.y())))
        continue;
      next[i].pixel = Eigen::Vector2f(r.x, r.y);
      next[i].normalised = camera.undistort(p);
    }
  }

  // Step 6.
  bool keyframe(double t_s, const FrameMotion& motion) {
    if (kf.empty())
      return true;
    if (motion.has_rotation)
      R_cur_kf = motion.R_cur_prev * R_cur_kf;
    // Features are sorted by id in both lists: merge.
    scratch.clear();
    std::size_t j = 0;
    for (const Feature& f : next) {
      while (j < kf.size() && kf[j].first < f.id)
        ++j;
      if (j == kf.size())
        break;
      if (kf[j].first != f.id)
        continue;
      Eigen::Vector2d k = kf[j].second;
      const Eigen::Vector3d d = R_cur_kf * Eigen::Vector3d(k.x(), k.y(), 1.0);
      if (d.z() > 0.1)
        k = d.head<2>() / d.z();
      scratch.push_back((camera.ideal_pixel(k) - camera.ideal_pixel(f.normalised)).norm());
    }
    const double tracked_ratio =
        static_cast<double>(scratch.size()) / static_cast<double>(kf.size());
    double parallax = 0.0;
    if (!scratch.empty()) {
      auto mid = scratch.begin() + static_cast<std::ptrdiff_t>(scratch.size() / 2);
      std::nth_element(scratch.begin(), mid, scratch.end());
      parallax = *mid;
    }
    return tracked_ratio < config.keyframe_min_tracked_ratio ||
           parallax > config.keyframe_parallax_px ||
           rotation_angle_deg(R_cur_kf) > config.keyframe_angle_deg ||
           motion.distance_since_keyframe_m > config.keyframe_distance_m ||
           t_s - kf_t_s >= config.keyframe_interval_s;
  }

  void make_keyframe(double t_s) {
    kf.clear();
    for (const Feature& f : features)
      kf.emplace_back(f.id, f.normalised);
    R_cur_kf.setIdentity();
    kf_t_s = t_s;
    ++totals.keyframes;
  }
};

Result<std::unique_ptr<VisualFrontend>> VisualFrontend::create(const PinholeRadtan& camera,
                                                               const FrontendConfig& config,
                                                               const ImageView* mask) {
  if (Status s = camera.validate(); !s.ok())
    return s.error();
  if (Status s = check_config(config); !s.ok())
    return s.error();
  if (config.opencv_sequential)
    cv::setNumThreads(0);
  auto impl = std::make_unique<Impl>();
  impl->camera = camera;
  impl->config = config;
  const int w = static_cast<int>(camera.width_px);
  const int h = static_cast<int>(camera.height_px);
  if (mask != nullptr) {
    if (mask->width_px != camera.width_px || mask->height_px != camera.height_px ||
        mask->pixels == nullptr || mask->stride_bytes < mask->width_px)
      return make_error(Errc::kInvalidArgument, "frontend: the mask is {}x{}, the camera {}x{}",
                        mask->width_px, mask->height_px, camera.width_px, camera.height_px);
    const cv::Mat m(h, w, CV_8UC1, const_cast<std::uint8_t*>(mask->pixels), mask->stride_bytes);
    cv::compare(m, 0, impl->user_mask, cv::CMP_NE);  // 255 where allowed
  } else {
    impl->user_mask = cv::Mat(h, w, CV_8UC1, cv::Scalar(255));
  }
  impl->work_mask = cv::Mat(h, w, CV_8UC1, cv::Scalar(0));
  impl->eigen = cv::Mat(h, w, CV_32FC1, cv::Scalar(0));
  impl->window = cv::Size(config.klt_window_px, config.klt_window_px);
  impl->criteria = cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS,
                                    config.klt_max_iterations, config.klt_epsilon);
  impl->reserve();
  // Warm the pyramids at the frame size, so the first frames allocate them
  // here and not in track().
  const cv::Mat blank(h, w, CV_8UC1, cv::Scalar(0));
  cv::buildOpticalFlowPyramid(blank, impl->prev_pyr, impl->window, config.pyramid_levels, true,
                              cv::BORDER_REFLECT_101, cv::BORDER_CONSTANT, false);
  cv::buildOpticalFlowPyramid(blank, impl->cur_pyr, impl->window, config.pyramid_levels, true,
                              cv::BORDER_REFLECT_101, cv::BORDER_CONSTANT, false);
  return std::unique_ptr<VisualFrontend>(new VisualFrontend(std::move(impl)));
}

VisualFrontend::VisualFrontend(std::unique_ptr<Impl> impl) noexcept : impl_(std::move(impl)) {}
VisualFrontend::~VisualFrontend() = default;

const FrontendTotals& VisualFrontend::totals() const noexcept {
  return impl_->totals;
}
const PinholeRadtan& VisualFrontend::camera() const noexcept {
  return impl_->camera;
}
const FrontendConfig& VisualFrontend::config() const noexcept {
  return impl_->config;
}

Result<FrameFeatures> VisualFrontend::track(const ImageView& image, double t_s,
                                            const FrameMotion& motion) {
  Impl& m = *impl_;
  if (image.pixels == nullptr || image.width_px != m.camera.width_px ||
      image.height_px != m.camera.height_px || image.stride_bytes < image.width_px) {
    ++m.totals.rejected_frames;
    return make_error(Errc::kInvalidArgument,
                      "frontend: frame at {:.6f} s is {}x{} (stride {}), the camera {}x{}: dropped",
                      t_s, image.width_px, image.height_px, image.stride_bytes, m.camera.width_px,
                      m.camera.height_px);
  }
  if (!std::isfinite(t_s) || (m.have_frame && !(t_s > m.last_t_s))) {
    ++m.totals.rejected_frames;
    return make_error(Errc::kInvalidArgument,
                      "frontend: frame at {:.6f} s is not after the previous one ({:.6f} s): "
                      "dropped",
                      t_s, m.last_t_s);
  }
  const cv::Mat img(static_cast<int>(image.height_px), static_cast<int>(image.width_px), CV_8UC1,
                    const_cast<std::uint8_t*>(image.pixels), image.stride_bytes);
  cv::buildOpticalFlowPyramid(img, m.cur_pyr, m.window, m.config.pyramid_levels, true,
                              cv::BORDER_REFLECT_101, cv::BORDER_CONSTANT, false);
  FrameCounts counts;
  m.ideal_prev.clear();
  m.ideal_cur.clear();
  if (m.have_frame) {
    m.track_features(motion, counts);
    m.reject_outliers(motion, counts);
  } else {
    m.next.clear();
  }
  counts.tracked = static_cast<int>(m.next.size());
  m.detect(m.cur_pyr[0], counts);
  const bool is_keyframe = m.keyframe(t_s, motion);
  m.features.swap(m.next);
  if (is_keyframe)
    m.make_keyframe(t_s);
  std::swap(m.prev_pyr, m.cur_pyr);
  m.have_frame = true;
  m.last_t_s = t_s;

  FrontendTotals& t = m.totals;
  ++t.frames;
  t.klt_lost += static_cast<std::uint64_t>(counts.klt_lost);
  t.backward_lost += static_cast<std::uint64_t>(counts.backward_lost);
  t.detected += static_cast<std::uint64_t>(counts.detected);
  FrameFeatures out;
  out.t_s = t_s;
  out.keyframe = is_keyframe;
  out.num_features = static_cast<int>(m.features.size());
  out.features = std::span<const Feature>(m.features.data(), m.features.size());
  out.counts = counts;
  return out;
}

}  // namespace gici::vision
