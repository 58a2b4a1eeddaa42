// RTK tight coupling on the scenario simulator against its exact truth: the
// default drive (gici-sim: real satellites of rtk-kamakura/SEPT2650.21P,
// BMI088-class IMU errors, GNSS noise, multipath and slips, seed 1) in the
// urban scene (walls that block and reflect: NLOS code and phase biased by
// metres). RTK alone fixes wrong integers on the reflected signals; with
// the INS as its motion model every DD constrains the INS state, the INS
// predicts each epoch and the outlier test sees the reflections.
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
#include <utility>

#include "gici/core/constants.hpp"
#include "gici/core/geodesy.hpp"
#include "gici/scenario/scenario.hpp"
#include "gici/solution/pos_file.hpp"
#include "lc_pipeline.hpp"
#include "pos_pipeline.hpp"
#include "sim_test_util.hpp"

namespace gici {
namespace {

// Attitude RMS (deg) of a tight-coupling run against the truth, and the
// epochs compared.
std::pair<double, int> attitude_rms_deg(const pos::LcSummary& run, const std::string& truth_csv) {
  const auto att = testing::truth_attitude(truth_csv);
  double att_sq = 0.0;
  int att_n = 0;
  for (const auto& [t, q] : run.attitude) {
    const auto it = att.find(t.ns() / 1'000'000);
    if (it == att.end())
      continue;
    const Eigen::Matrix3d est =
        Eigen::Quaterniond(q(0), q(1), q(2), q(3)).normalized().toRotationMatrix();
    const double angle = Eigen::AngleAxisd(est.transpose() * it->second).angle();
    att_sq += angle * angle;
    ++att_n;
  }
  return {att_n > 0 ? std::sqrt(att_sq / att_n) * kRadToDeg : 0.0, att_n};
}

// The urban drive is simulated once for the tests of this suite.
class RtkTcSimulated : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    if (!std::filesystem::exists(testing::simulator_nav_file()))
      return;
    dir_ = new std::string(testing::simulate_default_drive("gici_rtk_tc_sim", "urban", &config_));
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
  // Tight coupling of the simulated IMU with the pipeline `gnss`.
  static pos::LcOptions tight(const pos::PosOptions& gnss, const std::string& output) {
    pos::LcOptions tc;
    tc.coupling = pos::Coupling::kRtkTight;
    tc.spp = gnss;
    tc.imu = *dir_ + "/imu.csv";
    tc.output = output;
    tc.lc.lever_arm_body_m = Eigen::Vector3d(config_.lever_arm_b_m[0], config_.lever_arm_b_m[1],
                                             config_.lever_arm_b_m[2]);
    tc.lc.non_holonomic = true;
    return tc;
  }
  static std::string* dir_;
  static scenario::ScenarioConfig config_;
};
std::string* RtkTcSimulated::dir_ = nullptr;
scenario::ScenarioConfig RtkTcSimulated::config_;

TEST_F(RtkTcSimulated, GivenAnUrbanDriveThenRtkTcFixesWithoutWrongFixesAndTracksTheAttitude) {
  const std::string& dir = *dir_;
  const pos::PosOptions rtk = testing::simulated_rtk_options(dir);
  auto rtk_run = pos::run(rtk);
  ASSERT_TRUE(rtk_run.ok()) << rtk_run.error().message();

  const pos::LcOptions tc = tight(rtk, dir + "/rtk_tc.pos");
  auto tc_run = pos::run_lc(tc);
  ASSERT_TRUE(tc_run.ok()) << tc_run.error().message();

  const auto ref = testing::simulated_truth_positions(dir);
  ASSERT_FALSE(ref.empty());
  const testing::PositionErrors a = testing::position_errors(rtk.output, ref);
  const testing::PositionErrors b = testing::position_errors(tc.output, ref);
  const auto [att_rms_deg, att_n] = attitude_rms_deg(*tc_run, dir + "/truth.csv");
  std::printf(
      "simulated urban drive: RTK %d epochs, %d fixed (%d wrong), horizontal RMS %.3f m; RTK-TC "
      "%d epochs, %d fixed (%d wrong), horizontal RMS %.3f m, attitude RMS %.3f deg over %d "
      "epochs; %llu states joined\n",
      a.epochs, a.fixed, a.wrong_fixes, a.horizontal_rms, b.epochs, b.fixed, b.wrong_fixes,
      b.horizontal_rms, att_rms_deg, att_n,
      static_cast<unsigned long long>(tc_run->rtk.rtk.motion_linked));
  // Measured: RTK 154 fixed, 35 wrong, 2.8 m; RTK-TC 198 fixed, none wrong, 2.6 cm, attitude
  // RMS below 0.2 deg.
  EXPECT_GT(a.wrong_fixes, 10);  // the scene is hard for RTK alone
  EXPECT_EQ(b.wrong_fixes, 0);
  EXPECT_GT(b.fixed, a.fixed);
  EXPECT_LT(b.horizontal_rms, 0.1);
  EXPECT_LT(b.horizontal_rms, 0.1 * a.horizontal_rms);
  EXPECT_GT(att_n, 150);
  EXPECT_LT(att_rms_deg, 0.5);
}

// RTD tight coupling (the RTK graph on DD code and Doppler alone, the INS
// as its motion model) against the code differential snapshot solution of
// the same rover and base: the multipath and NLOS code errors of the urban
// scene are averaged by the INS instead of passed through epoch by epoch.
TEST_F(RtkTcSimulated, GivenAnUrbanDriveThenRtdTcBeatsTheCodeDifferentialSnapshot) {
  const std::string& dir = *dir_;
  pos::PosOptions rtd = testing::simulated_rtk_options(dir);
  rtd.mode = pos::Mode::kRtd;
  rtd.output = dir + "/rtd.pos";
  auto rtd_run = pos::run(rtd);
  ASSERT_TRUE(rtd_run.ok()) << rtd_run.error().message();

  pos::PosOptions code = testing::simulated_rtk_options(dir);
  code.rtk.use_phase = false;
  const pos::LcOptions tc = tight(code, dir + "/rtd_tc.pos");
  auto tc_run = pos::run_lc(tc);
  ASSERT_TRUE(tc_run.ok()) << tc_run.error().message();

  const auto ref = testing::simulated_truth_positions(dir);
  ASSERT_FALSE(ref.empty());
  const testing::PositionErrors a = testing::position_errors(rtd.output, ref);
  const testing::PositionErrors b = testing::position_errors(tc.output, ref);
  const auto [att_rms_deg, att_n] = attitude_rms_deg(*tc_run, dir + "/truth.csv");
  std::printf(
      "simulated urban drive: RTD %d epochs, horizontal RMS %.3f m; RTD-TC %d epochs, %d fixed, "
      "horizontal RMS %.3f m, attitude RMS %.3f deg over %d epochs; %llu states joined\n",
      a.epochs, a.horizontal_rms, b.epochs, b.fixed, b.horizontal_rms, att_rms_deg, att_n,
      static_cast<unsigned long long>(tc_run->rtk.rtk.motion_linked));
  // Measured: RTD 199 epochs, 27.3 m; RTD-TC 220 epochs, 0.58 m (about six reflected codes
  // removed per epoch), attitude RMS 0.22 deg.
  EXPECT_EQ(b.fixed, 0);  // no phase: nothing to fix
  EXPECT_GT(b.epochs, a.epochs);
  EXPECT_LT(b.horizontal_rms, 1.0);
  EXPECT_LT(b.horizontal_rms, 0.1 * a.horizontal_rms);
  EXPECT_GT(att_n, 150);
  EXPECT_LT(att_rms_deg, 0.5);
  EXPECT_GT(tc_run->rtk.rtk.code_outliers, 500u);
  EXPECT_EQ(tc_run->rtk.rtk.phase_outliers, 0u);
}

}  // namespace
}  // namespace gici
