// The visual frontend (estimator/vision frontend.hpp) and the camera model
// (camera_model.hpp).
//
// Simulation: a 752x480 grey texture (seeded noise, blurred, with random
// rectangles and discs for corners) is warped by a known motion with OpenCV
// (a sub-pixel translation, or the homography K R K^-1 of a pure camera
// rotation); the truth of every feature is the same warp applied to its
// pixel. Real imagery: the tree.avi sequence of Debian's opencv-doc package
// (a hand-held camera, 320x240, 15 Hz).
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <vector>

#include "gici/core/alloc_counter.hpp"
#include "gici/estimator/vision/camera_model.hpp"
#include "gici/estimator/vision/frontend.hpp"

namespace gici::vision {
namespace {

constexpr double kPi = 3.14159265358979323846;

cv::Mat texture(int w, int h, std::uint64_t seed) {
  cv::RNG rng(seed);
  cv::Mat noise(h, w, CV_32F);
  rng.fill(noise, cv::RNG::UNIFORM, 0.0, 255.0);
  cv::GaussianBlur(noise, noise, cv::Size(0, 0), 2.0);
  cv::Mat img;
  cv::normalize(noise, img, 0, 160, cv::NORM_MINMAX, CV_8U);
  for (int i = 0; i < 400; ++i) {
    const cv::Point a(rng.uniform(0, w), rng.uniform(0, h));
    const int s = rng.uniform(4, 24);
    const auto grey = cv::Scalar(rng.uniform(0, 256));
    if (i % 2 == 0)
      cv::rectangle(img, a, a + cv::Point(s, s), grey, cv::FILLED);
    else
      cv::circle(img, a, s / 2, grey, cv::FILLED, cv::LINE_AA);
  }
  return img;
}

ImageView view(const cv::Mat& m) {
  return ImageView{m.data, static_cast<std::uint32_t>(m.cols), static_cast<std::uint32_t>(m.rows),
                   static_cast<std::uint32_t>(m.step[0])};
}

PinholeRadtan camera752() {
  return PinholeRadtan{};
}  // 752x480, f 460 px, no distortion

cv::Mat shifted(const cv::Mat& src, double dx, double dy) {
  const cv::Mat a = (cv::Mat_<double>(2, 3) << 1, 0, dx, 0, 1, dy);
  cv::Mat out;
  cv::warpAffine(src, out, a, src.size(), cv::INTER_LINEAR, cv::BORDER_REFLECT_101);
  return out;
}

// The homography of a camera rotation R_cur_prev for the ideal camera.
cv::Matx33d rotation_homography(const PinholeRadtan& c, const Eigen::Matrix3d& r) {
  Eigen::Matrix3d k;
  k << c.fx, 0, c.cx, 0, c.fy, c.cy, 0, 0, 1;
  const Eigen::Matrix3d h = k * r * k.inverse();
  cv::Matx33d out;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      out(i, j) = h(i, j);
  return out;
}

// A yaw of the camera by `deg` between two frames: the rotation R_cur_prev and
// the frame `a` seen after it (the homography K R K^-1 of the ideal camera).
struct Turn {
  Eigen::Matrix3d r;
  cv::Matx33d h;
  cv::Mat image;
};
Turn yaw_view(const PinholeRadtan& cam, const cv::Mat& a, double deg) {
  Turn t;
  t.r = Eigen::AngleAxisd(deg * kPi / 180.0, Eigen::Vector3d::UnitY()).toRotationMatrix();
  t.h = rotation_homography(cam, t.r);
  cv::warpPerspective(a, t.image, t.h, a.size(), cv::INTER_LINEAR, cv::BORDER_REFLECT_101);
  return t;
}

TEST(CameraModel, GivenARadtanLensWhenPixelsAreUndistortedThenTheyProjectBack) {
  PinholeRadtan c;
  c.k1 = -0.28;
  c.k2 = 0.07;
  c.p1 = 1.8e-4;
  c.p2 = -2.1e-4;
  ASSERT_TRUE(c.validate().ok());
  double worst = 0.0;
  for (int y = 0; y < 480; y += 16) {
    for (int x = 0; x < 752; x += 16) {
      double residual = 1.0;
      const Eigen::Vector2d n = c.undistort(Eigen::Vector2d(x, y), &residual);
      worst = std::max(worst, residual);
      EXPECT_LT((c.normalised_to_pixel(n) - Eigen::Vector2d(x, y)).norm(), 1e-6);
    }
  }
  EXPECT_LT(worst, 1e-6);
}

TEST(CameraModel, GivenAPointWhenProjectedThenTheJacobianMatchesNumericDifferences) {
  PinholeRadtan c;
  c.k1 = -0.28;
  c.k2 = 0.07;
  c.p1 = 1.8e-4;
  c.p2 = -2.1e-4;
  for (const Eigen::Vector3d& p : {Eigen::Vector3d(0.3, -0.2, 2.0), Eigen::Vector3d(-1.1, 0.7, 3.5),
                                   Eigen::Vector3d(0.0, 0.0, 1.0)}) {
    Eigen::Matrix<double, 2, 3> j;
    const Eigen::Vector2d u = c.project(p, &j);
    Eigen::Matrix<double, 2, 3> numeric;
    for (int k = 0; k < 3; ++k) {
      Eigen::Vector3d d = Eigen::Vector3d::Zero();
      d[k] = 1e-6;
      numeric.col(k) = (c.project(p + d) - c.project(p - d)) / 2e-6;
    }
    EXPECT_LT((j - numeric).norm(), 1e-5 * (1.0 + numeric.norm())) << p.transpose();
    EXPECT_LT((u - c.normalised_to_pixel(p.head<2>() / p.z())).norm(), 1e-12);
  }
  Eigen::Matrix2d jd;
  const Eigen::Vector2d xy(0.4, -0.3);
  (void)c.distort(xy, &jd);
  Eigen::Matrix2d numeric;
  for (int k = 0; k < 2; ++k) {
    Eigen::Vector2d d = Eigen::Vector2d::Zero();
    d[k] = 1e-7;
    numeric.col(k) = (c.distort(xy + d) - c.distort(xy - d)) / 2e-7;
  }
  EXPECT_LT((jd - numeric).norm(), 1e-6);
}

TEST(CameraModel, GivenBadIntrinsicsWhenValidatedThenTheyAreRefused) {
  PinholeRadtan c;
  c.fx = 0.0;
  EXPECT_FALSE(c.validate().ok());
  c = PinholeRadtan{};
  c.k1 = std::nan("");
  EXPECT_FALSE(c.validate().ok());
  c = PinholeRadtan{};
  c.width_px = 0;
  EXPECT_FALSE(c.validate().ok());
}

TEST(VisualFrontend, GivenASubPixelShiftWhenTrackedThenEveryFeatureMovesByIt) {
  const cv::Mat a = texture(752, 480, 1);
  const double dx = 3.3;
  const double dy = -1.7;
  const cv::Mat b = shifted(a, dx, dy);
  auto fe = VisualFrontend::create(camera752(), FrontendConfig{});
  ASSERT_TRUE(fe.ok()) << fe.error().message();
  auto f0 = (*fe)->track(view(a), 0.0, FrameMotion{});
  ASSERT_TRUE(f0.ok());
  EXPECT_TRUE(f0->keyframe);
  EXPECT_EQ(f0->num_features, 150);
  std::vector<Feature> first(f0->features.begin(), f0->features.end());
  auto f1 = (*fe)->track(view(b), 0.05, FrameMotion{});
  ASSERT_TRUE(f1.ok());
  double sum = 0.0;
  double worst = 0.0;
  int matched = 0;
  int compared = 0;
  for (const Feature& f : f1->features) {
    if (f.is_new)
      continue;
    for (const Feature& g : first) {
      if (g.id != f.id)
        continue;
      EXPECT_EQ(f.track_length, 2u);
      ++matched;
      // Within 15 px of the border the KLT window sees the warp's reflected
      // band, which is no shift of the scene: no truth there.
      if (!camera752().inside(g.pixel.cast<double>(), 15.0))
        continue;
      const double e =
          std::hypot(f.pixel.x() - (g.pixel.x() + dx), f.pixel.y() - (g.pixel.y() + dy));
      sum += e;
      worst = std::max(worst, e);
      ++compared;
    }
  }
  std::printf(
      "shift: %d of 150 tracked; %d away from the border: mean error %.4f px, max %.4f px; %d "
      "RANSAC outliers\n",
      matched, compared, sum / compared, worst, f1->counts.ransac_outliers);
  EXPECT_GE(matched, 140);
  ASSERT_GE(compared, 100);
  // The truth is exact but the shifted image is a bilinear interpolation,
  // which blurs the corners by up to a tenth of a pixel on its own.
  EXPECT_LT(sum / compared, 0.05);
  EXPECT_LT(worst, 0.25);
  EXPECT_LE(f1->counts.ransac_outliers, 2);
}

// A 12 deg yaw between two frames (a fast turn at 20 Hz: 240 deg/s) moves
// the image centre by about 98 px, beyond the KLT's reach from the old
// position; started from the IMU-predicted one it tracks.
TEST(VisualFrontend, GivenAFastTurnWhenTheImuRotationIsGivenThenTheTracksSurviveIt) {
  const PinholeRadtan cam = camera752();
  const cv::Mat a = texture(752, 480, 2);
  const Turn turn = yaw_view(cam, a, 12.0);
  const Eigen::Matrix3d& r = turn.r;
  const cv::Matx33d& h = turn.h;
  const cv::Mat& b = turn.image;
  int tracked[2] = {0, 0};
  double worst[2] = {0.0, 0.0};
  std::vector<double> errors;
  for (int with_imu = 0; with_imu < 2; ++with_imu) {
    auto fe = VisualFrontend::create(cam, FrontendConfig{});
    ASSERT_TRUE(fe.ok());
    auto f0 = (*fe)->track(view(a), 0.0, FrameMotion{});
    ASSERT_TRUE(f0.ok());
    std::vector<Feature> first(f0->features.begin(), f0->features.end());
    FrameMotion m;
    m.has_rotation = with_imu == 1;
    m.R_cur_prev = r;
    auto f1 = (*fe)->track(view(b), 0.05, m);
    ASSERT_TRUE(f1.ok());
    // Features whose true position stays inside the image.
    int visible = 0;
    for (const Feature& g : first) {
      const cv::Vec3d q = h * cv::Vec3d(g.pixel.x(), g.pixel.y(), 1.0);
      if (cam.inside(Eigen::Vector2d(q[0] / q[2], q[1] / q[2]), 12.0))
        ++visible;
    }
    for (const Feature& f : f1->features) {
      if (f.is_new)
        continue;
      for (const Feature& g : first) {
        if (g.id != f.id)
          continue;
        const cv::Vec3d q = h * cv::Vec3d(g.pixel.x(), g.pixel.y(), 1.0);
        const double e = std::hypot(f.pixel.x() - q[0] / q[2], f.pixel.y() - q[1] / q[2]);
        worst[with_imu] = std::max(worst[with_imu], e);
        if (with_imu == 1)
          errors.push_back(e);
        ++tracked[with_imu];
      }
    }
    std::printf("12 deg turn %s the IMU rotation: %d of %d visible tracked, worst %.3f px\n",
                with_imu ? "with" : "without", tracked[with_imu], visible, worst[with_imu]);
    if (with_imu == 1) {
      std::sort(errors.begin(), errors.end());
      const double median = errors.empty() ? 1e9 : errors[errors.size() / 2];
      std::printf("  median error %.3f px\n", median);
      EXPECT_GE(tracked[1], visible * 9 / 10);
      // The KLT's translation model meets a perspective warp: 12 deg turns
      // the image up to 2 % across the 21 px window at the border.
      EXPECT_LT(median, 0.35);
      EXPECT_LT(worst[1], 1.5);
    }
  }
  EXPECT_LT(tracked[0], tracked[1] / 2);
}

TEST(VisualFrontend, GivenAStillCameraWhenFramesRepeatThenNothingDriftsOrIsRejected) {
  const cv::Mat a = texture(752, 480, 3);
  auto fe = VisualFrontend::create(camera752(), FrontendConfig{});
  ASSERT_TRUE(fe.ok());
  auto f0 = (*fe)->track(view(a), 0.0, FrameMotion{});
  ASSERT_TRUE(f0.ok());
  std::vector<Feature> first(f0->features.begin(), f0->features.end());
  int keyframes = 1;
  FrameFeatures last;
  for (int i = 1; i <= 40; ++i) {
    FrameMotion still;
    still.has_rotation = true;  // the IMU says: no rotation
    auto f = (*fe)->track(view(a), 0.05 * i, still);
    ASSERT_TRUE(f.ok());
    keyframes += f->keyframe ? 1 : 0;
    EXPECT_EQ(f->counts.ransac_outliers, 0) << i;
    EXPECT_EQ(f->counts.klt_lost + f->counts.backward_lost, 0) << i;
    last = *f;
  }
  ASSERT_EQ(last.num_features, static_cast<int>(first.size()));
  for (std::size_t i = 0; i < first.size(); ++i) {
    EXPECT_EQ(last.features[i].id, first[i].id);
    EXPECT_LT((last.features[i].pixel - first[i].pixel).norm(), 0.01f);
    EXPECT_EQ(last.features[i].track_length, 41u);
  }
  // Only the time rule makes keyframes: frames 0, 20 (1 s) and 40.
  EXPECT_EQ(keyframes, 3);
  EXPECT_EQ((*fe)->totals().ransac_skipped, 0u);
}

// The camera turns 2 deg (the IMU says so) while an object crosses the view
// on its own: the rotation-compensated scene does not move, the object does.
// (Two views cannot tell an object moving along the epipolar lines of a
// translating camera from a nearer static one; the estimator's multi-view
// reprojection test is what catches those.)
TEST(VisualFrontend, GivenAnObjectMovingAgainstTheSceneWhenTrackedThenRansacRejectsIt) {
  const PinholeRadtan cam = camera752();
  const cv::Mat a = texture(752, 480, 4);
  const Turn view2 = yaw_view(cam, a, 2.0);
  const Eigen::Matrix3d& r = view2.r;
  const cv::Matx33d& h = view2.h;
  cv::Mat b = view2.image.clone();  // the object is pasted into it
  const cv::Rect patch(260, 120, 240, 220);
  cv::Mat moved;
  cv::warpPerspective(shifted(a, -5.0, 4.0), moved, h, a.size(), cv::INTER_LINEAR,
                      cv::BORDER_REFLECT_101);
  moved(patch).copyTo(b(patch));  // the object: the turn plus its own (-5, 4) px
  auto fe = VisualFrontend::create(cam, FrontendConfig{});
  ASSERT_TRUE(fe.ok());
  auto f0 = (*fe)->track(view(a), 0.0, FrameMotion{});
  ASSERT_TRUE(f0.ok());
  std::vector<Feature> first(f0->features.begin(), f0->features.end());
  FrameMotion turn;
  turn.has_rotation = true;
  turn.R_cur_prev = r;
  auto f1 = (*fe)->track(view(b), 0.05, turn);
  ASSERT_TRUE(f1.ok());
  // Features well inside the object's region in the new frame (the KLT
  // window must not see its edge), and those well away from it.
  const cv::Rect inner(patch.x + 15, patch.y + 15, patch.width - 30, patch.height - 30);
  const cv::Rect outer(patch.x - 15, patch.y - 15, patch.width + 30, patch.height + 30);
  int inside = 0;
  int inside_kept = 0;
  int outside = 0;
  int outside_kept = 0;
  for (const Feature& g : first) {
    const cv::Vec3d q = h * cv::Vec3d(g.pixel.x() - 5.0, g.pixel.y() + 4.0, 1.0);
    const cv::Point2d on_object(q[0] / q[2], q[1] / q[2]);
    const cv::Vec3d s = h * cv::Vec3d(g.pixel.x(), g.pixel.y(), 1.0);
    const cv::Point2d on_scene(s[0] / s[2], s[1] / s[2]);
    const bool in =
        inner.contains(on_object) && inner.contains(cv::Point2d(g.pixel.x(), g.pixel.y()));
    const bool away = !outer.contains(on_scene) &&
                      !outer.contains(cv::Point2d(g.pixel.x(), g.pixel.y())) &&
                      cam.inside(Eigen::Vector2d(on_scene.x, on_scene.y), 12.0);
    if (!in && !away)
      continue;
    bool kept = false;
    for (const Feature& f : f1->features)
      kept = kept || (f.id == g.id);
    (in ? inside : outside) += 1;
    (in ? inside_kept : outside_kept) += kept ? 1 : 0;
  }
  std::printf("moving object: %d of %d features on it kept, %d of %d of the scene kept\n",
              inside_kept, inside, outside_kept, outside);
  ASSERT_GE(inside, 8);
  EXPECT_EQ(inside_kept, 0);
  EXPECT_GE(outside_kept, outside * 95 / 100);
  EXPECT_EQ((*fe)->totals().homography_fits, 1u);
}

TEST(VisualFrontend, GivenAMaskWhenCornersAreDetectedThenNoneLiesInItAndTheGridIsFilled) {
  const cv::Mat a = texture(752, 480, 5);
  cv::Mat mask(480, 752, CV_8UC1, cv::Scalar(255));
  mask(cv::Rect(0, 384, 752, 96)).setTo(0);  // the bottom fifth: the car's bonnet
  const ImageView mv = view(mask);
  FrontendConfig config;
  auto fe = VisualFrontend::create(camera752(), config, &mv);
  ASSERT_TRUE(fe.ok());
  auto f0 = (*fe)->track(view(a), 0.0, FrameMotion{});
  ASSERT_TRUE(f0.ok());
  std::vector<int> per_cell(static_cast<std::size_t>(config.grid_cols * config.grid_rows), 0);
  for (const Feature& f : f0->features) {
    EXPECT_LT(f.pixel.y(), 384.0f);
    const int cx = static_cast<int>(f.pixel.x() * config.grid_cols / 752.0f);
    const int cy = static_cast<int>(f.pixel.y() * config.grid_rows / 480.0f);
    ++per_cell[static_cast<std::size_t>(cy * config.grid_cols + cx)];
  }
  const int cells = config.grid_cols * config.grid_rows;
  const int quota = (config.max_features + cells - 1) / cells;
  int filled = 0;
  for (int c = 0; c < config.grid_cols * (config.grid_rows - 1); ++c) {  // the unmasked rows
    EXPECT_LE(per_cell[static_cast<std::size_t>(c)], quota);
    filled += per_cell[static_cast<std::size_t>(c)] > 0 ? 1 : 0;
  }
  EXPECT_EQ(filled, config.grid_cols * (config.grid_rows - 1));
  // A mask of the wrong size is refused.
  const cv::Mat small(240, 320, CV_8UC1, cv::Scalar(255));
  const ImageView sv = view(small);
  EXPECT_FALSE(VisualFrontend::create(camera752(), config, &sv).ok());
}

TEST(VisualFrontend, GivenBadFramesWhenTrackedThenTheyAreRefusedCountedAndTheTracksKept) {
  const cv::Mat a = texture(752, 480, 6);
  auto fe = VisualFrontend::create(camera752(), FrontendConfig{});
  ASSERT_TRUE(fe.ok());
  ASSERT_TRUE((*fe)->track(view(a), 1.0, FrameMotion{}).ok());
  const cv::Mat small(240, 320, CV_8UC1, cv::Scalar(0));
  auto wrong_size = (*fe)->track(view(small), 1.05, FrameMotion{});
  ASSERT_FALSE(wrong_size.ok());
  EXPECT_NE(std::string(wrong_size.error().message()).find("320x240"), std::string::npos);
  auto backwards = (*fe)->track(view(a), 0.9, FrameMotion{});
  ASSERT_FALSE(backwards.ok());
  EXPECT_NE(std::string(backwards.error().message()).find("not after"), std::string::npos);
  EXPECT_EQ((*fe)->totals().rejected_frames, 2u);
  auto next = (*fe)->track(view(shifted(a, 1.0, 1.0)), 1.1, FrameMotion{});
  ASSERT_TRUE(next.ok());
  EXPECT_GE(next->counts.tracked, 140);
}

// The camera pans 1 px per frame: the 16th frame is the first whose median
// parallax to the first keyframe exceeds 15 px.
TEST(VisualFrontend, GivenASteadyPanWhenTrackedThenTheParallaxRuleMakesTheKeyframe) {
  const cv::Mat a = texture(900, 480, 7);
  FrontendConfig config;
  config.keyframe_interval_s = 100.0;
  auto fe = VisualFrontend::create(camera752(), config);
  ASSERT_TRUE(fe.ok());
  std::vector<int> keyframes;
  for (int i = 0; i <= 20; ++i) {
    const cv::Mat frame = a(cv::Rect(100 + i, 0, 752, 480)).clone();
    auto f = (*fe)->track(view(frame), 0.05 * i, FrameMotion{});
    ASSERT_TRUE(f.ok());
    if (f->keyframe)
      keyframes.push_back(i);
  }
  ASSERT_GE(keyframes.size(), 2u);
  EXPECT_EQ(keyframes[0], 0);
  EXPECT_EQ(keyframes[1], 16);
}

// With OpenCV on the calling thread (FrontendConfig::opencv_sequential, the
// default) every allocation of a frame is counted on this thread.
TEST(VisualFrontend, GivenFramesAfterWarmUpWhenTrackedThenTheAllocationsAreOpenCvsScratchOnly) {
  if (!alloc::hook_installed())
    GTEST_SKIP() << "no allocation hook in this build";
  const cv::Mat a = texture(1100, 480, 8);
  std::vector<cv::Mat> frames;
  for (int i = 0; i < 30; ++i)
    frames.push_back(a(cv::Rect(50 + 8 * i, 0, 752, 480)).clone());
  auto fe = VisualFrontend::create(camera752(), FrontendConfig{});
  ASSERT_TRUE(fe.ok());
  for (int i = 0; i < 5; ++i)
    ASSERT_TRUE((*fe)->track(view(frames[static_cast<std::size_t>(i)]), 0.05 * i, {}).ok());
  std::uint64_t most = 0;
  std::uint64_t total = 0;
  int detected = 0;
  for (int i = 5; i < 30; ++i) {
    alloc::Mark mark;
    auto f = (*fe)->track(view(frames[static_cast<std::size_t>(i)]), 0.05 * i, {});
    const std::uint64_t n = mark.thread_allocations();
    ASSERT_TRUE(f.ok());
    detected += f->counts.detected;
    most = std::max(most, n);
    total += n;
  }
  std::printf("allocations per frame after warm-up: mean %.1f, most %llu (%d corners detected)\n",
              static_cast<double>(total) / 25.0, static_cast<unsigned long long>(most), detected);
  EXPECT_GT(detected, 0);  // the pan makes the detector run
  // Measured at most 94: OpenCV's per-call scratch (KLT per level and pass,
  // gradient images, RANSAC). The frontend's own buffers are sized in
  // create(); a buffer growing per frame or a per-feature allocation (150
  // features) would exceed the bound.
  EXPECT_LT(most, 120u);
}

// Real imagery: OpenCV's tree.avi (opencv-doc), a hand-held camera moving
// past a tree and a hand, 68 frames 320x240 at 15 Hz.
TEST(VisualFrontendRealImages, GivenTheTreeSequenceWhenTrackedThenTracksLastAndRansacKeepsMost) {
  const std::string path = "/usr/share/doc/opencv-doc/examples/data/tree.avi";
  if (!std::filesystem::exists(path))
    GTEST_SKIP() << path << " is absent (Debian package opencv-doc; tools/install-deps)";
  cv::VideoCapture video(path);
  ASSERT_TRUE(video.isOpened()) << path;
  PinholeRadtan cam;
  cam.width_px = 320;
  cam.height_px = 240;
  cam.fx = cam.fy = 300.0;  // uncalibrated: about 56 deg across
  cam.cx = 159.5;
  cam.cy = 119.5;
  FrontendConfig config;
  config.max_features = 120;
  config.grid_cols = 6;
  config.grid_rows = 4;
  config.min_distance_px = 10.0;
  auto fe = VisualFrontend::create(cam, config);
  ASSERT_TRUE(fe.ok());
  cv::Mat frame;
  cv::Mat grey;
  int n = 0;
  while (video.read(frame)) {
    cv::cvtColor(frame, grey, cv::COLOR_BGR2GRAY);
    ASSERT_TRUE((*fe)->track(view(grey), n / 15.0, FrameMotion{}).ok());
    ++n;
  }
  const FrontendTotals& t = (*fe)->totals();
  std::printf(
      "tree.avi: %d frames, %llu keyframes, %llu tracks finished, mean track length %.1f frames, "
      "RANSAC inlier ratio %.3f, KLT lost %llu, backward check %llu, detected %llu\n",
      n, static_cast<unsigned long long>(t.keyframes),
      static_cast<unsigned long long>(t.tracks_finished), t.mean_track_length(), t.inlier_ratio(),
      static_cast<unsigned long long>(t.klt_lost), static_cast<unsigned long long>(t.backward_lost),
      static_cast<unsigned long long>(t.detected));
  EXPECT_EQ(n, 68);
  // Measured: inlier ratio 0.941, finished tracks 7.6 frames long on
  // average (the hand moving in front of the trees and the leaves in the
  // wind end many tracks early).
  EXPECT_GT(t.inlier_ratio(), 0.9);
  EXPECT_GT(t.mean_track_length(), 6.0);
  EXPECT_GT(t.keyframes, 3u);
}

}  // namespace
}  // namespace gici::vision
