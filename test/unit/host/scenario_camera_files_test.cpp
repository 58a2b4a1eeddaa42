// The simulated camera's feature list (gici-sim camera.landmarks): the
// landmark field and every landmark seen per frame, written by run_scenario
// and read back.
//
// What is simulated: a 18 s drive near Kamakura (stop, accelerate to 8 m/s,
// a 90 deg turn of 40 m radius, cruise) with the real satellites of
// rtk-kamakura/SEPT2650.21P, a 20 Hz camera with a radial-tangential lens
// looking forward, a camera-IMU time offset td of 30 ms. The independent
// truth of each observation is the projection of its landmark (from
// landmarks.csv) from the trajectory's truth pose at the frame's stamp + td,
// through the mount and the lens, computed here from the camera model.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <string>

#include "gici/scenario/camera_files.hpp"
#include "gici/scenario/scenario.hpp"

namespace gici::scenario {
namespace {

namespace fs = std::filesystem;

ScenarioConfig camera_drive(double sigma_px) {
  ScenarioConfig c = default_scenario();
  c.nav_file = std::string(GICI_SHARED_DATA_DIR) + "/rtk-kamakura/SEPT2650.21P";
  c.trajectory.segments = {
      {.kind = SegmentKind::kStop, .duration_s = 1.0},
      {.kind = SegmentKind::kAccelerate, .speed_m_s = 8.0},
      {.kind = SegmentKind::kTurn, .angle_deg = 90.0, .radius_m = 40.0},
      {.kind = SegmentKind::kCruise, .duration_s = 2.0},
  };
  c.camera_rate_hz = 20.0;
  c.camera.landmarks = true;
  c.camera.intrinsics.k1 = -0.25;
  c.camera.intrinsics.k2 = 0.06;
  c.camera.intrinsics.p1 = 2e-4;
  c.camera.intrinsics.p2 = -1e-4;
  c.camera.pixel_sigma_px = sigma_px;
  c.camera.td_s = 0.03;
  return c;
}

fs::path temp_dir(const std::string& name) {
  return fs::temp_directory_path() /
         ("gici_scenario_camera_" + name + "_" + std::to_string(::getpid()));
}

struct Residuals {
  std::size_t count = 0;
  std::size_t frames = 0;
  std::size_t frames_scheduled = 0;  // camera.csv's
  double max_px = 0.0;
  double max_xy = 0.0;
  double sum_sq_px = 0.0;          // per axis
  double max_px_without_td = 0.0;  // the same against the pose at the stamp itself
};

// Runs the scenario and compares every observation with its projection.
Residuals simulate_and_compare(const ScenarioConfig& c, const std::string& name) {
  Residuals r;
  const fs::path dir = temp_dir(name);
  fs::remove_all(dir);
  auto run = run_scenario(c, dir.string());
  EXPECT_TRUE(run.ok()) << (run.ok() ? "" : run.error().message());
  if (!run.ok())
    return r;
  auto landmarks = read_landmarks_csv((dir / "landmarks.csv").string());
  auto features = read_features_csv((dir / "features.csv").string());
  EXPECT_TRUE(landmarks.ok()) << (landmarks.ok() ? "" : landmarks.error().message());
  EXPECT_TRUE(features.ok()) << (features.ok() ? "" : features.error().message());
  if (!landmarks.ok() || !features.ok())
    return r;
  r.frames_scheduled =
      static_cast<std::size_t>(std::floor((run->duration_s - 1.0) * c.camera_rate_hz + 1e-9)) + 1;
  std::map<std::uint32_t, Eigen::Vector3d> field;
  for (const Landmark& l : *landmarks)
    field[l.id] = l.p_ecef_m;
  auto tr = Trajectory::create(c.trajectory);
  EXPECT_TRUE(tr.ok());
  const vision::PinholeRadtan& cam = c.camera.intrinsics;
  const auto project = [&](double t_s, const Eigen::Vector3d& p_e) {
    const TruthState s = tr->at(t_s);
    const Eigen::Matrix3d r_ec = s.r_eb * c.camera.mount.r_bc;
    const Eigen::Vector3d p_c =
        r_ec.transpose() * (p_e - (s.p_ecef_m + s.r_eb * c.camera.mount.p_bc_m));
    return p_c;
  };
  std::uint64_t last_frame = ~0ULL;
  for (const FeatureObservation& o : *features) {
    const auto it = field.find(o.id);
    EXPECT_NE(it, field.end()) << o.id;
    if (it == field.end())
      continue;
    const double t_s = (o.stamp - c.start).to_seconds();
    const Eigen::Vector3d p_c = project(t_s + c.camera.td_s, it->second);
    EXPECT_GT(p_c.z(), c.camera.min_depth_m);
    const Eigen::Vector2d d = o.pixel - cam.project(p_c);
    r.max_px = std::max(r.max_px, d.cwiseAbs().maxCoeff());
    r.sum_sq_px += d.squaredNorm();
    r.max_xy = std::max(r.max_xy, (o.xy - cam.undistort(o.pixel)).cwiseAbs().maxCoeff());
    r.max_px_without_td =
        std::max(r.max_px_without_td,
                 (o.pixel - cam.project(project(t_s, it->second))).cwiseAbs().maxCoeff());
    ++r.count;
    if (o.frame != last_frame)
      ++r.frames;
    last_frame = o.frame;
  }
  fs::remove_all(dir);
  return r;
}

// GIVEN the drive with pixel noise 0 WHEN features.csv is read back THEN
// every observation is the projection of its landmark from the truth pose at
// stamp + td to 1e-6 px (the file's 6 decimals), x, y its undistortion; the
// pose at the stamp alone misses by pixels (the offset is applied).
TEST(ScenarioCameraFiles, GivenNoNoiseWhenFeaturesAreReadBackThenEachIsItsLandmarksProjection) {
  const Residuals r = simulate_and_compare(camera_drive(0.0), "exact");
  std::printf("features: %zu observations in %zu frames, max %.2g px, without td max %.2f px\n",
              r.count, r.frames, r.max_px, r.max_px_without_td);
  // Frames see landmarks but for some of the first second's (the stop: the
  // field begins beside the car); measured: 339 of 344 frames, 46 landmarks
  // per frame on average.
  EXPECT_LE(r.frames, r.frames_scheduled);
  EXPECT_GE(r.frames, r.frames_scheduled - 20);
  EXPECT_GT(r.count, r.frames * 30u);
  EXPECT_LT(r.max_px, 1e-6);
  EXPECT_LT(r.max_xy, 1e-8);
  EXPECT_GT(r.max_px_without_td, 5.0);
}

// GIVEN pixel noise 0.5 px THEN the residuals against the projections have an
// RMS of 0.5 px per axis (within 3 %: several thousand draws).
TEST(ScenarioCameraFiles, GivenHalfAPixelOfNoiseThenTheResidualsHaveThatSigma) {
  const Residuals r = simulate_and_compare(camera_drive(0.5), "noisy");
  ASSERT_GT(r.count, 1000u);
  const double rms = std::sqrt(r.sum_sq_px / (2.0 * static_cast<double>(r.count)));
  std::printf("features with noise: rms %.4f px per axis over %zu observations\n", rms, r.count);
  EXPECT_NEAR(rms, 0.5, 0.015);
  EXPECT_LT(r.max_px, 0.5 * 6.0);
}

std::string parse_error_features(const std::string& text) {
  auto r = parse_features_csv(text, "f.csv");
  return r.ok() ? "ok" : std::string(r.error().message());
}

std::string parse_error_landmarks(const std::string& text) {
  auto r = parse_landmarks_csv(text, "l.csv");
  return r.ok() ? "ok" : std::string(r.error().message());
}

TEST(ScenarioCameraFiles, GivenBadLinesThenTheReadersNameTheSourceTheLineAndTheReason) {
  const std::string h = "# c\ngps_week,gps_tow_s,frame,id,u_px,v_px,x,y\n";
  EXPECT_EQ(parse_error_features(h + "2176,10.5,0,3,100.5,200.25,-0.5,0.1\n"
                                     "2176,10.5,0,4,101,201,-0.4,0.1\n2176,10.55,1,3,1,2,0,0\n"),
            "ok");
  EXPECT_NE(parse_error_features("2176,10.5,0,3,1,2,0,0\n").find("f.csv:1: expected the header"),
            std::string::npos);
  EXPECT_NE(parse_error_features(h + "2176,10.5,0,3,1,2,0\n").find("f.csv:3: not 8 fields"),
            std::string::npos);
  EXPECT_NE(parse_error_features(h + "2176,10.5,0,3,1,2,0,0,9\n").find("f.csv:3: not 8 fields"),
            std::string::npos);
  EXPECT_NE(parse_error_features(h + "2176,710000,0,3,1,2,0,0\n").find("f.csv:3: not a GPS week"),
            std::string::npos);
  EXPECT_NE(parse_error_features(h + "2176,10.5,-1,3,1,2,0,0\n").find("f.csv:3: frame or id"),
            std::string::npos);
  EXPECT_NE(parse_error_features(h + "2176,10.5,0,3,nan,2,0,0\n").find("f.csv:3: a pixel"),
            std::string::npos);
  EXPECT_NE(parse_error_features(h + "2176,10.5,1,3,1,2,0,0\n2176,10.6,0,3,1,2,0,0\n")
                .find("f.csv:4: frame 0 at 10.600000000 s does not follow frame 1"),
            std::string::npos);
  EXPECT_NE(parse_error_features(h + "2176,10.5,1,3,1,2,0,0\n2176,10.5,2,3,1,2,0,0\n")
                .find("f.csv:4: frame 2"),
            std::string::npos);
  EXPECT_NE(parse_error_features("# only a comment\n").find("f.csv: no 'gps_week"),
            std::string::npos);
  const std::string lh = "id,x_m,y_m,z_m\n";
  EXPECT_EQ(parse_error_landmarks(lh + "1,-3961000.5,3348000,3698000\n"), "ok");
  EXPECT_NE(
      parse_error_landmarks(lh + "1,2,3,4\n1,2,3,5\n").find("l.csv:3: landmark id 1 repeated"),
      std::string::npos);
  EXPECT_NE(parse_error_landmarks(lh + "1,2,x,4\n").find("l.csv:2: an id or an ECEF"),
            std::string::npos);
  EXPECT_NE(parse_error_landmarks(lh + "1,2,3\n").find("l.csv:2: not 4 fields"), std::string::npos);
  EXPECT_NE(read_landmarks_csv("/nonexistent/landmarks.csv").error().message().find("cannot open"),
            std::string::npos);
}

TEST(ScenarioCameraFiles, GivenCameraKeysInTheScenarioYamlThenTheyAreReadAndWrittenBack) {
  auto c = parse_scenario_yaml(
      "camera:\n  rate_hz: 20\n  landmarks: true\n  pixel_sigma_px: 0.25\n  td_s: -0.01\n"
      "  intrinsics: {fx: 450, k1: -0.2}\n"
      "  mount: {r_bc: [[0, 0, 1], [1, 0, 0], [0, 1, 0]], p_bc_m: [0.5, 0, -0.3]}\n"
      "  field: {seed: 4, spacing_m: 2}\n",
      "s.yaml");
  ASSERT_TRUE(c.ok()) << c.error().message();
  EXPECT_TRUE(c->camera.landmarks);
  EXPECT_DOUBLE_EQ(c->camera.pixel_sigma_px, 0.25);
  EXPECT_DOUBLE_EQ(c->camera.td_s, -0.01);
  EXPECT_DOUBLE_EQ(c->camera.intrinsics.fx, 450.0);
  EXPECT_DOUBLE_EQ(c->camera.intrinsics.fy, 460.0);
  EXPECT_DOUBLE_EQ(c->camera.intrinsics.k1, -0.2);
  EXPECT_DOUBLE_EQ(c->camera.mount.p_bc_m.x(), 0.5);
  EXPECT_EQ(c->camera.field.seed, 4u);
  EXPECT_DOUBLE_EQ(c->camera.field.spacing_m, 2.0);
  const std::string text = format_scenario_yaml(*c);
  auto back = parse_scenario_yaml(text, "back.yaml");
  ASSERT_TRUE(back.ok()) << back.error().message();
  EXPECT_EQ(format_scenario_yaml(*back), text);
  EXPECT_EQ(back->camera.mount.r_bc, c->camera.mount.r_bc);
  auto bad = parse_scenario_yaml("camera:\n  lens: 3\n", "s.yaml");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message().find("s.yaml:2: unknown key 'lens' in camera"),
            std::string::npos);
  // A mount that is not a rotation and landmarks without a camera: run_scenario says so.
  ScenarioConfig s = camera_drive(0.0);
  s.camera.mount.r_bc(0, 0) = 0.5;
  auto r = run_scenario(s, temp_dir("badmount").string());
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message().find("r_bc is not a rotation"), std::string::npos);
  s = camera_drive(0.0);
  s.camera_rate_hz = 0.0;
  r = run_scenario(s, temp_dir("norate").string());
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message().find("need a camera rate"), std::string::npos);
}

}  // namespace
}  // namespace gici::scenario
