// gici-pos with the camera (--features, --camera) on the scenario
// simulator against its exact truth. Simulated (gici-sim): a 2-minute drive
// near Kamakura in the urban scene (walls that block and reflect: NLOS code
// and phase biased by metres) with three 90 degree turns, real satellites
// of rtk-kamakura/SEPT2650.21P, BMI088-class IMU errors at 100 Hz, GNSS at
// 1 s; a forward camera at 10 Hz seeing the simulator's landmark field
// (points beside the road) with 0.5 px noise through the lens, stamped 8 ms
// before the exposure mid (td_s). The RTK solution of the simulated rover
// and base is the GNSS input of LC and SRR; 45 s of it, turns included, are
// withheld (the pipeline's --outages: the epochs stay in the output as dead
// reckoning, where a simulated outage would leave no epoch to compare).
#include <gtest/gtest.h>
#include <unistd.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>

#include "gici/core/constants.hpp"
#include "gici/core/geodesy.hpp"
#include "gici/scenario/scenario.hpp"
#include "gici/solution/pos_file.hpp"
#include "lc_pipeline.hpp"
#include "pos_pipeline.hpp"
#include "sim_test_util.hpp"

namespace gici {
namespace {

constexpr double kOutageFrom = 50.0, kOutageTo = 95.0;  // s after the first GNSS epoch

scenario::ScenarioConfig camera_drive() {
  using scenario::SegmentKind;
  scenario::ScenarioConfig c = scenario::default_scenario();
  c.nav_file = testing::simulator_nav_file();
  c.trajectory.segments = {
      {.kind = SegmentKind::kStop, .duration_s = 10.0},
      {.kind = SegmentKind::kAccelerate, .speed_m_s = 8.0},
      {.kind = SegmentKind::kCruise, .duration_s = 25.0},
      {.kind = SegmentKind::kAccelerate, .speed_m_s = 5.0},
      {.kind = SegmentKind::kTurn, .angle_deg = 90.0, .radius_m = 15.0},
      {.kind = SegmentKind::kAccelerate, .speed_m_s = 8.0},
      {.kind = SegmentKind::kCruise, .duration_s = 15.0},
      {.kind = SegmentKind::kAccelerate, .speed_m_s = 5.0},
      {.kind = SegmentKind::kTurn, .angle_deg = -90.0, .radius_m = 12.0},
      {.kind = SegmentKind::kAccelerate, .speed_m_s = 8.0},
      {.kind = SegmentKind::kCruise, .duration_s = 12.0},
      {.kind = SegmentKind::kAccelerate, .speed_m_s = 5.0},
      {.kind = SegmentKind::kTurn, .angle_deg = 90.0, .radius_m = 15.0},
      {.kind = SegmentKind::kAccelerate, .speed_m_s = 8.0},
      {.kind = SegmentKind::kCruise, .duration_s = 25.0},
      {.kind = SegmentKind::kDecelerate},
      {.kind = SegmentKind::kStop, .duration_s = 5.0},
  };
  c.gnss_interval_s = 1.0;
  c.camera_rate_hz = 10.0;
  c.camera.landmarks = true;
  c.camera.pixel_sigma_px = 0.5;
  c.camera.td_s = 0.008;
  return c;
}

// Heading of the body's forward axis (rad, from north towards east) of body -> ENU.
double heading_rad(const Eigen::Matrix3d& r_nb) {
  return std::atan2(r_nb(0, 0), r_nb(1, 0));
}

struct Errors {
  int n = 0;
  double horizontal_rms_m = 0.0, horizontal_max_m = 0.0, rms_3d_m = 0.0, yaw_rms_deg = 0.0,
         yaw_max_deg = 0.0;
};

// Errors of a run against the truth over [from, to) s after the first GNSS epoch.
Errors errors(const pos::LcSummary& run, const std::string& output, const std::string& dir,
              double from, double to) {
  Errors e;
  const auto pos_truth = testing::simulated_truth_positions(dir);
  const auto att_truth = testing::truth_attitude(dir + "/truth.csv");
  auto sol = solution::read_pos_file(output);
  if (!sol.ok() || sol->solutions.empty()) {
    ADD_FAILURE() << output << ": no solutions";
    return e;
  }
  std::map<std::int64_t, Eigen::Vector4d> att;
  for (const auto& [t, q] : run.attitude)
    att[t.ns() / 1'000'000] = q;
  const GpsTime first = sol->solutions.front().time;
  double h_sq = 0.0, d_sq = 0.0, y_sq = 0.0;
  for (const NavSolution& s : sol->solutions) {
    const double rel = (s.time - first).to_seconds();
    const std::int64_t ms = s.time.ns() / 1'000'000;
    const auto p = pos_truth.find(ms);
    const auto r = att_truth.find(ms);
    const auto q = att.find(ms);
    if (rel < from || rel >= to || p == pos_truth.end() || r == att_truth.end() || q == att.end())
      continue;
    const Eigen::Vector3d d =
        ecef_to_enu_vector(s.position_ecef_m - p->second, ecef_to_geodetic(p->second));
    const Eigen::Matrix3d est =
        Eigen::Quaterniond(q->second(0), q->second(1), q->second(2), q->second(3))
            .normalized()
            .toRotationMatrix();
    const double yaw =
        std::remainder(heading_rad(est) - heading_rad(r->second), 2.0 * kPi) * kRadToDeg;
    h_sq += d.head<2>().squaredNorm();
    d_sq += d.squaredNorm();
    y_sq += yaw * yaw;
    e.horizontal_max_m = std::max(e.horizontal_max_m, d.head<2>().norm());
    e.yaw_max_deg = std::max(e.yaw_max_deg, std::abs(yaw));
    ++e.n;
  }
  if (e.n > 0) {
    e.horizontal_rms_m = std::sqrt(h_sq / e.n);
    e.rms_3d_m = std::sqrt(d_sq / e.n);
    e.yaw_rms_deg = std::sqrt(y_sq / e.n);
  }
  return e;
}

void print(const char* name, const char* span, const Errors& e) {
  std::printf(
      "%-6s %-14s %3d epochs: horizontal RMS %7.3f m (max %7.3f), 3D RMS %7.3f m, yaw RMS "
      "%6.3f deg (max %6.3f)\n",
      name, span, e.n, e.horizontal_rms_m, e.horizontal_max_m, e.rms_3d_m, e.yaw_rms_deg,
      e.yaw_max_deg);
}

class SrrSimulated : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    if (!std::filesystem::exists(testing::simulator_nav_file()))
      return;
    dir_ = new std::string(
        (std::filesystem::temp_directory_path() / ("gici_srr_sim_" + std::to_string(::getpid())))
            .string());
    config_ = camera_drive();
    auto profile = scenario::scene_profile("urban");
    if (!profile.ok()) {
      ADD_FAILURE() << profile.error().message();
      dir_->clear();
      return;
    }
    config_.scene = *profile;
    auto sim = scenario::run_scenario(config_, *dir_);
    if (!sim.ok()) {
      ADD_FAILURE() << sim.error().message();
      dir_->clear();
    }
  }
  static void TearDownTestSuite() {
    if (dir_ != nullptr && !dir_->empty()) {
      std::error_code ec;
      std::filesystem::remove_all(*dir_, ec);
    }
    delete dir_;
    dir_ = nullptr;
  }
  void SetUp() override {
    if (dir_ == nullptr)
      GTEST_SKIP() << testing::simulator_nav_file() << " is absent";
    ASSERT_FALSE(dir_->empty());
  }
  static pos::LcOptions loose(const std::string& gnss, const std::string& output, bool camera) {
    pos::LcOptions o;
    o.imu = *dir_ + "/imu.csv";
    o.gnss = gnss;
    o.output = output;
    o.lc.lever_arm_body_m = Eigen::Vector3d(config_.lever_arm_b_m[0], config_.lever_arm_b_m[1],
                                            config_.lever_arm_b_m[2]);
    o.outages = {{kOutageFrom, kOutageTo}};
    if (camera) {
      o.features = *dir_ + "/features.csv";
      o.camera = *dir_ + "/scenario.yaml";
      o.visual.max_landmarks = 100;
      o.visual.max_features_per_frame = 50;
    }
    return o;
  }
  static std::string* dir_;
  static scenario::ScenarioConfig config_;
};
std::string* SrrSimulated::dir_ = nullptr;
scenario::ScenarioConfig SrrSimulated::config_;

TEST_F(SrrSimulated, GivenAGnssOutageWithTurnsWhenTheCameraIsAddedThenSrrBeatsLcDuringAndAfter) {
  const std::string& dir = *dir_;
  const pos::PosOptions rtk = testing::simulated_rtk_options(dir);
  auto rtk_run = pos::run(rtk);
  ASSERT_TRUE(rtk_run.ok()) << rtk_run.error().message();

  const pos::LcOptions lc = loose(rtk.output, dir + "/lc.pos", false);
  auto lc_run = pos::run_lc(lc);
  ASSERT_TRUE(lc_run.ok()) << lc_run.error().message();
  const pos::LcOptions srr = loose(rtk.output, dir + "/srr.pos", true);
  auto srr_run = pos::run_lc(srr);
  ASSERT_TRUE(srr_run.ok()) << srr_run.error().message();
  std::printf("%s", pos::format_lc_summary(*srr_run, srr).c_str());

  const Errors lc_in = errors(*lc_run, lc.output, dir, kOutageFrom, kOutageTo);
  const Errors srr_in = errors(*srr_run, srr.output, dir, kOutageFrom, kOutageTo);
  const Errors lc_after = errors(*lc_run, lc.output, dir, kOutageTo, 1e9);
  const Errors srr_after = errors(*srr_run, srr.output, dir, kOutageTo, 1e9);
  print("LC", "in the outage", lc_in);
  print("SRR", "in the outage", srr_in);
  print("LC", "after it", lc_after);
  print("SRR", "after it", srr_after);

  // Measured: in the outage LC 3.31 m horizontal RMS (max 6.53), 3D 4.01 m, yaw 0.38 deg; SRR
  // 1.79 m (max 3.19), 3D 2.46 m, yaw 0.36 deg. After it both follow the fixes (0.32 m), the
  // yaw RMS 1.12 deg LC, 0.68 deg SRR.
  EXPECT_LT(srr_in.horizontal_rms_m, 0.7 * lc_in.horizontal_rms_m);
  EXPECT_LT(srr_in.horizontal_max_m, 0.7 * lc_in.horizontal_max_m);
  EXPECT_LT(srr_in.rms_3d_m, 0.8 * lc_in.rms_3d_m);
  EXPECT_LT(srr_in.horizontal_rms_m, 2.5);
  EXPECT_LT(srr_after.yaw_rms_deg, 0.8 * lc_after.yaw_rms_deg);
  EXPECT_LT(srr_after.horizontal_rms_m, 1.1 * lc_after.horizontal_rms_m);
  ASSERT_TRUE(srr_run->camera);
  EXPECT_EQ(srr_run->frames_fed + srr_run->frames_not_reached, srr_run->frames_read);
  EXPECT_GT(srr_run->visual.landmarks_triangulated, 100u);
  EXPECT_GT(lc_in.n, 40);
  EXPECT_EQ(srr_in.n, lc_in.n);
  EXPECT_GT(srr_after.n, 20);
}

// SPP tight coupling (LC's estimator on the simulated rover's pseudoranges
// and Dopplers) with and without the camera, the same 45 s withheld.
TEST_F(SrrSimulated, GivenAGnssOutageWhenTheCameraIsAddedToSppTcThenThePositionDriftsLess) {
  const std::string& dir = *dir_;
  auto tight = [&](const std::string& output, bool camera) {
    pos::LcOptions o = loose("", output, camera);
    o.coupling = pos::Coupling::kSppTight;
    o.spp.inputs = {dir + "/rover.obs", dir + "/nav.rnx"};
    o.spp.spp.systems.fill(false);
    for (GnssSystem sys : {GnssSystem::kGps, GnssSystem::kGalileo, GnssSystem::kQzss})
      o.spp.spp.systems[static_cast<std::size_t>(sys)] = true;
    o.lc.tight_coupling = true;
    return o;
  };
  const pos::LcOptions tc = tight(dir + "/spp_tc.pos", false);
  auto tc_run = pos::run_lc(tc);
  ASSERT_TRUE(tc_run.ok()) << tc_run.error().message();
  const pos::LcOptions rrr = tight(dir + "/spp_tc_camera.pos", true);
  auto rrr_run = pos::run_lc(rrr);
  ASSERT_TRUE(rrr_run.ok()) << rrr_run.error().message();
  std::printf("%s", pos::format_lc_summary(*rrr_run, rrr).c_str());

  const Errors tc_in = errors(*tc_run, tc.output, dir, kOutageFrom, kOutageTo);
  const Errors rrr_in = errors(*rrr_run, rrr.output, dir, kOutageFrom, kOutageTo);
  const Errors tc_after = errors(*tc_run, tc.output, dir, kOutageTo, 1e9);
  const Errors rrr_after = errors(*rrr_run, rrr.output, dir, kOutageTo, 1e9);
  print("SPP-TC", "in the outage", tc_in);
  print("+cam", "in the outage", rrr_in);
  print("SPP-TC", "after it", tc_after);
  print("+cam", "after it", rrr_after);
  // Measured: in the outage SPP-TC 16.87 m horizontal RMS (max 21.95), 3D 18.68 m; with the
  // camera 3.81 m (max 4.83), 3D 4.08 m. After it (SPP's metres of urban code error) 12.96 m
  // against 3.30 m.
  EXPECT_LT(rrr_in.horizontal_rms_m, 0.4 * tc_in.horizontal_rms_m);
  EXPECT_LT(rrr_in.horizontal_max_m, 0.4 * tc_in.horizontal_max_m);
  EXPECT_LT(rrr_in.rms_3d_m, 0.4 * tc_in.rms_3d_m);
  EXPECT_LT(rrr_after.horizontal_rms_m, 0.5 * tc_after.horizontal_rms_m);
  ASSERT_TRUE(rrr_run->camera);
  EXPECT_GT(rrr_run->visual.landmarks_triangulated, 100u);
  EXPECT_GT(tc_in.n, 40);
  EXPECT_EQ(rrr_in.n, tc_in.n);
}

// Bad camera input: each refusal names its file (and line) and the reason;
// none needs the IMU or GNSS files (the camera is checked first).
class CameraInputBad : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = (std::filesystem::temp_directory_path() /
            ("gici_camera_input_" + std::to_string(::getpid())))
               .string();
    std::filesystem::create_directories(dir_);
    write("camera.yaml",
          "camera:\n  intrinsics: {fx: 460, fy: 460}\n  mount: {r_bc: [[0, 0, 1], [1, 0, 0], "
          "[0, 1, 0]], p_bc_m: [0.3, 0, -0.4]}\n  td_s: 0.008\n  pixel_sigma_px: 0.5\n");
    write("features.csv",
          "# test\ngps_week,gps_tow_s,frame,id,u_px,v_px,x,y\n"
          "2176,282600.0,0,1,100,100,-0.1,0.1\n2176,282600.1,1,1,101,100,-0.09,0.1\n");
    options_.imu = dir_ + "/absent_imu.csv";
    options_.gnss = dir_ + "/absent.pos";
    options_.output = dir_ + "/out.pos";
    options_.features = dir_ + "/features.csv";
    options_.camera = dir_ + "/camera.yaml";
  }
  void TearDown() override {
    std::error_code ec;
    std::filesystem::remove_all(dir_, ec);
  }
  void write(const std::string& name, const std::string& text) {
    std::ofstream(dir_ + "/" + name, std::ios::binary) << text;
  }
  std::string error() {
    auto run = pos::run_lc(options_);
    return run.ok() ? std::string("(accepted)") : std::string(run.error().message());
  }
  std::string dir_;
  pos::LcOptions options_;
};

TEST_F(CameraInputBad, GivenGoodCameraFilesThenTheRunGoesOnToTheImuLog) {
  EXPECT_NE(error().find("absent_imu.csv"), std::string::npos) << error();
}

TEST_F(CameraInputBad, GivenAMissingFeatureFileThenTheErrorNamesIt) {
  options_.features = dir_ + "/nothing.csv";
  const std::string e = error();
  EXPECT_NE(e.find("nothing.csv"), std::string::npos) << e;
  EXPECT_NE(e.find("cannot be read"), std::string::npos) << e;
}

TEST_F(CameraInputBad, GivenABadFeatureLineThenTheErrorNamesTheFileAndLine) {
  write("features.csv",
        "# test\ngps_week,gps_tow_s,frame,id,u_px,v_px,x,y\n"
        "2176,282600.0,0,1,100,100,-0.1,0.1\n2176,282600.1,1,1,101,100,abc,0.1\n");
  const std::string e = error();
  EXPECT_NE(e.find("features.csv:4"), std::string::npos) << e;
}

TEST_F(CameraInputBad, GivenACameraFileWithoutTdThenTheErrorNamesTheKeyAndLine) {
  write("camera.yaml",
        "camera:\n  intrinsics: {fx: 460, fy: 460}\n  mount: {r_bc: [[0, 0, 1], [1, 0, 0], "
        "[0, 1, 0]], p_bc_m: [0.3, 0, -0.4]}\n  pixel_sigma_px: 0.5\n");
  const std::string e = error();
  EXPECT_NE(e.find("camera.yaml:2"), std::string::npos) << e;
  EXPECT_NE(e.find("'td_s' missing"), std::string::npos) << e;
}

TEST_F(CameraInputBad, GivenACameraFileWithoutACameraSectionThenTheErrorSaysSo) {
  write("camera.yaml", "seed: 1\n");
  const std::string e = error();
  EXPECT_NE(e.find("camera.yaml"), std::string::npos) << e;
  EXPECT_NE(e.find("no 'camera' section"), std::string::npos) << e;
}

TEST_F(CameraInputBad, GivenAMountThatIsNotARotationThenTheErrorNamesIt) {
  write("camera.yaml",
        "camera:\n  intrinsics: {fx: 460, fy: 460}\n  mount: {r_bc: [[0, 0, 1], [1, 0, 0], "
        "[0, 2, 0]], p_bc_m: [0.3, 0, -0.4]}\n  td_s: 0\n  pixel_sigma_px: 0.5\n");
  const std::string e = error();
  EXPECT_NE(e.find("camera.yaml:3"), std::string::npos) << e;
  EXPECT_NE(e.find("not a rotation"), std::string::npos) << e;
}

TEST_F(CameraInputBad, GivenTwoFramesWithOneStampThenTheErrorNamesTheFileAndLine) {
  write("features.csv",
        "# test\ngps_week,gps_tow_s,frame,id,u_px,v_px,x,y\n"
        "2176,282600.0,0,1,100,100,-0.1,0.1\n2176,282600.0,1,1,101,100,-0.09,0.1\n");
  const std::string e = error();
  EXPECT_NE(e.find("features.csv:4"), std::string::npos) << e;
  EXPECT_NE(e.find("does not follow"), std::string::npos) << e;
}

TEST_F(CameraInputBad, GivenTheCameraWithRtkTcThenItIsRefusedWithTheModesThatTakeIt) {
  options_.coupling = pos::Coupling::kRtkTight;
  const std::string e = error();
  EXPECT_NE(e.find("--mode lc or spp-tc"), std::string::npos) << e;
}

TEST_F(CameraInputBad, GivenFeaturesWithoutACameraFileThenBothAreAskedFor) {
  options_.camera.clear();
  const std::string e = error();
  EXPECT_NE(e.find("--camera"), std::string::npos) << e;
}

}  // namespace
}  // namespace gici
