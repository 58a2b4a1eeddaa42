// The simulated camera's scene (host/sim/scenario landmarks.hpp): landmarks
// along a drive, rendered through the camera model; and the visual frontend
// (estimator/vision) tracking them on those pixels.
//
// Simulation: a car drive (stop, accelerate to 8 m/s, a 90 deg turn, cruise)
// with landmarks on both sides every 1.5 m; a forward-looking 752x480 camera
// with a radial-tangential lens at 20 Hz. The truth of a tracked feature is
// the projection of the landmark it was detected on.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <set>
#include <vector>

#include "gici/core/geodesy.hpp"
#include "gici/estimator/vision/frontend.hpp"
#include "gici/scenario/landmarks.hpp"

namespace gici::scenario {
namespace {

Trajectory drive() {
  TrajectoryConfig c;
  c.rate_hz = 100.0;
  c.segments = {
      {.kind = SegmentKind::kStop, .duration_s = 2.0},
      {.kind = SegmentKind::kAccelerate, .speed_m_s = 8.0},
      {.kind = SegmentKind::kTurn, .angle_deg = 90.0, .radius_m = 40.0},
      {.kind = SegmentKind::kCruise, .duration_s = 10.0},
  };
  auto t = Trajectory::create(c);
  EXPECT_TRUE(t.ok());
  return std::move(*t);
}

vision::PinholeRadtan lens() {
  vision::PinholeRadtan c;  // 752x480, f 460 px
  c.k1 = -0.25;
  c.k2 = 0.06;
  c.p1 = 2e-4;
  c.p2 = -1e-4;
  return c;
}

TEST(ScenarioLandmarks, GivenADriveWhenTheFieldIsMadeThenLandmarksLineBothSidesAtTheirOffsets) {
  const Trajectory t = drive();
  LandmarkFieldConfig config;
  auto field = make_landmark_field(t, config);
  ASSERT_TRUE(field.ok()) << field.error().message();
  // Path length / spacing, two per step.
  double path = 0.0;
  for (std::size_t k = 1; k < t.grid_size(); ++k)
    path += (t.grid(k).p_ecef_m - t.grid(k - 1).p_ecef_m).norm();
  EXPECT_NEAR(static_cast<double>(field->size()), 2.0 * path / config.spacing_m, 4.0);
  std::set<std::uint32_t> ids;
  for (const Landmark& l : *field)
    ids.insert(l.id);
  EXPECT_EQ(ids.size(), field->size());
  // Each landmark's horizontal distance to the path is within the offsets.
  int inside = 0;
  for (const Landmark& l : *field) {
    double nearest = 1e9;
    for (std::size_t k = 0; k < t.grid_size(); k += 5) {
      const TruthState s = t.grid(k);
      const Eigen::Vector3d d = rotation_ecef_to_enu(s.llh) * (l.p_ecef_m - s.p_ecef_m);
      nearest = std::min(nearest, d.head<2>().norm());
    }
    inside += nearest >= config.min_offset_m - 0.5 && nearest <= config.max_offset_m + 0.5;
  }
  // A few facade points inside the turn lie nearer to another part of the path.
  EXPECT_GE(inside, static_cast<int>(field->size() * 95 / 100));
  // The same seed draws the same field; another seed another one.
  auto again = make_landmark_field(t, config);
  ASSERT_TRUE(again.ok());
  EXPECT_EQ((*again)[10].p_ecef_m, (*field)[10].p_ecef_m);
  config.seed = 2;
  auto other = make_landmark_field(t, config);
  ASSERT_TRUE(other.ok());
  EXPECT_NE((*other)[10].p_ecef_m, (*field)[10].p_ecef_m);
  config.spacing_m = 0.0;
  EXPECT_FALSE(make_landmark_field(t, config).ok());
}

TEST(ScenarioLandmarks, GivenAViewWhenRenderedThenEachCornerSitsOnItsProjection) {
  const Trajectory t = drive();
  auto field = make_landmark_field(t, LandmarkFieldConfig{});
  ASSERT_TRUE(field.ok());
  const vision::PinholeRadtan cam = lens();
  std::vector<std::uint8_t> image(752 * 480);
  std::vector<VisibleLandmark> visible;
  visible.reserve(field->size());
  const RenderConfig rc;
  ASSERT_TRUE(
      render_landmarks(cam, CameraMount{}, rc, *field, t.at(12.0), image, 752, &visible).ok());
  std::printf("view at 12 s: %zu landmarks drawn\n", visible.size());
  ASSERT_GE(visible.size(), 40u);
  // An isolated landmark (no other within 3 half sizes): its quadrants.
  int checked = 0;
  for (const VisibleLandmark& v : visible) {
    bool isolated = v.pixel.x() > 15 && v.pixel.y() > 15 && v.pixel.x() < 736 && v.pixel.y() < 464;
    for (const VisibleLandmark& o : visible)
      isolated = isolated && (o.id == v.id || (o.pixel - v.pixel).norm() > 3.0 * 10.0);
    if (!isolated || v.half_px < 4.0)
      continue;
    const auto at = [&](double dx, double dy) {
      return image[static_cast<std::size_t>(std::lround(v.pixel.y() + dy)) * 752 +
                   static_cast<std::size_t>(std::lround(v.pixel.x() + dx))];
    };
    const double q = v.half_px / 2.0;
    // Opposite quadrants alike, neighbours one lighter and one darker than
    // the background.
    EXPECT_EQ(at(-q, -q), at(q, q));
    EXPECT_EQ(at(q, -q), at(-q, q));
    const int a = at(-q, -q);
    const int b = at(q, -q);
    EXPECT_TRUE((a > rc.background && b < rc.background) ||
                (a < rc.background && b > rc.background))
        << a << " " << b;
    EXPECT_EQ(at(v.half_px + 2.0, 0.0), rc.background);
    ++checked;
  }
  EXPECT_GE(checked, 3);
  // A buffer too small is refused.
  std::vector<std::uint8_t> small(100);
  EXPECT_FALSE(
      render_landmarks(cam, CameraMount{}, rc, *field, t.at(12.0), small, 752, nullptr).ok());
}

// The frontend on the rendered frames at 20 Hz through the acceleration and
// the turn: each feature detected within 1 px of a drawn landmark is tied to
// it; from then on its tracked pixel is compared with that landmark's
// projection.
TEST(ScenarioLandmarks,
     GivenRenderedFramesWhenTheFrontendTracksThemThenFeaturesFollowTheLandmarks) {
  const Trajectory t = drive();
  auto field = make_landmark_field(t, LandmarkFieldConfig{});
  ASSERT_TRUE(field.ok());
  const vision::PinholeRadtan cam = lens();
  auto fe = vision::VisualFrontend::create(cam, vision::FrontendConfig{});
  ASSERT_TRUE(fe.ok()) << fe.error().message();
  std::vector<std::uint8_t> image(752 * 480);
  std::vector<VisibleLandmark> visible;
  visible.reserve(field->size());
  std::map<std::uint64_t, std::uint32_t> tie;  // feature id -> landmark id
  std::vector<double> errors;
  std::size_t features = 0;
  std::size_t tied = 0;
  Eigen::Matrix3d r_ec_prev = Eigen::Matrix3d::Identity();
  for (int i = 0; i < 200; ++i) {  // 4 .. 14 s
    const double ts = 4.0 + 0.05 * i;
    ASSERT_TRUE(
        render_landmarks(cam, CameraMount{}, RenderConfig{}, *field, t.at(ts), image, 752, &visible)
            .ok());
    std::map<std::uint32_t, const VisibleLandmark*> by_id;
    for (const VisibleLandmark& v : visible)
      by_id[v.id] = &v;
    // The IMU's part: the camera's rotation since the last frame, from the
    // truth (R_c_e(t) R_e_c(t - 50 ms)).
    const CameraMount mount;
    const Eigen::Matrix3d r_ec = t.at(ts).r_eb * mount.r_bc;
    vision::FrameMotion motion;
    motion.has_rotation = i > 0;
    motion.R_cur_prev = r_ec.transpose() * r_ec_prev;
    r_ec_prev = r_ec;
    auto f = (*fe)->track(vision::ImageView{image.data(), 752, 480, 752}, ts, motion);
    ASSERT_TRUE(f.ok()) << f.error().message();
    for (const vision::Feature& feat : f->features) {
      ++features;
      const Eigen::Vector2d p = feat.pixel.cast<double>();
      if (feat.is_new) {
        const VisibleLandmark* best = nullptr;
        for (const VisibleLandmark& v : visible) {
          if ((v.pixel - p).norm() < 1.0 && (best == nullptr || v.depth_m < best->depth_m))
            best = &v;
        }
        if (best != nullptr)
          tie[feat.id] = best->id;
        continue;
      }
      const auto it = tie.find(feat.id);
      if (it == tie.end())
        continue;
      ++tied;
      const auto v = by_id.find(it->second);
      errors.push_back(v == by_id.end() ? 1e9 : (v->second->pixel - p).norm());
    }
  }
  ASSERT_GT(errors.size(), 1000u);
  std::sort(errors.begin(), errors.end());
  const double median = errors[errors.size() / 2];
  const double p95 = errors[errors.size() * 95 / 100];
  const vision::FrontendTotals& tot = (*fe)->totals();
  std::size_t over3 = 0;
  for (double e : errors)
    over3 += e > 3.0 ? 1 : 0;
  std::printf(
      "rendered drive: %zu feature-frames, %zu tracked on a known landmark; error to its "
      "projection median %.3f px, p95 %.3f px, %.1f %% over 3 px; inlier ratio %.3f, mean track "
      "%.1f frames, %llu keyframes\n",
      features, tied, median, p95, 100.0 * static_cast<double>(over3) / errors.size(),
      tot.inlier_ratio(), tot.mean_track_length(), static_cast<unsigned long long>(tot.keyframes));
  // Measured: 4958 of 7087 tied; median 0.107 px (the corners refined to
  // sub-pixel at detection), p95 2.48 px, 4.3 % over 3 px: tracks that slip
  // to the next facade corner along the same epipolar line, which two views
  // cannot reject (the estimator's multi-view test will).
  EXPECT_GT(static_cast<double>(tied), 0.5 * static_cast<double>(features));
  EXPECT_LT(median, 0.2);
  EXPECT_LT(p95, 3.0);
  EXPECT_LT(static_cast<double>(over3), 0.08 * static_cast<double>(errors.size()));
}

}  // namespace
}  // namespace gici::scenario
