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

#include "gici/core/constants.hpp"
#include "gici/core/geodesy.hpp"
#include "gici/scenario/scenario.hpp"
#include "gici/solution/pos_file.hpp"
#include "lc_pipeline.hpp"
#include "pos_pipeline.hpp"
#include "sim_test_util.hpp"

namespace gici {
namespace {

struct PositionErrors {
  int epochs = 0, fixed = 0, wrong_fixes = 0;
  double horizontal_rms = 0.0;
};

PositionErrors position_errors(const std::string& path,
                               const std::map<std::int64_t, Eigen::Vector3d>& ref) {
  PositionErrors out;
  auto sol = solution::read_pos_file(path);
  if (!sol.ok()) {
    ADD_FAILURE() << sol.error().message();
    return out;
  }
  double sq = 0.0;
  for (const NavSolution& s : sol->solutions) {
    const auto it = ref.find(s.time.ns() / 1'000'000);
    if (it == ref.end())
      continue;
    const Eigen::Vector3d d =
        ecef_to_enu_vector(s.position_ecef_m - it->second, ecef_to_geodetic(it->second));
    sq += d.head<2>().squaredNorm();
    ++out.epochs;
    if (s.quality == SolutionQuality::kFix) {
      ++out.fixed;
      if (d.norm() > 0.2)
        ++out.wrong_fixes;
    }
  }
  out.horizontal_rms = out.epochs > 0 ? std::sqrt(sq / out.epochs) : 0.0;
  return out;
}

// The truth's attitude (body FRD against NED) as body -> ENU, keyed by ms.
std::map<std::int64_t, Eigen::Matrix3d> truth_attitude(const std::string& csv) {
  std::map<std::int64_t, Eigen::Matrix3d> out;
  std::ifstream in(csv);
  std::string line;
  Eigen::Matrix3d enu_from_ned;
  enu_from_ned << 0, 1, 0, 1, 0, 0, 0, 0, -1;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#' || line[0] == 'g')
      continue;
    std::stringstream ss(line);
    std::string f;
    double v[11];
    int n = 0;
    while (n < 11 && std::getline(ss, f, ','))
      v[n++] = std::stod(f);
    if (n < 11)
      continue;
    const GpsTime t = GpsTime::from_week_tow(static_cast<std::int32_t>(v[0]), v[1]);
    const Eigen::Matrix3d r_nb = (Eigen::AngleAxisd(v[10] * kDegToRad, Eigen::Vector3d::UnitZ()) *
                                  Eigen::AngleAxisd(v[9] * kDegToRad, Eigen::Vector3d::UnitY()) *
                                  Eigen::AngleAxisd(v[8] * kDegToRad, Eigen::Vector3d::UnitX()))
                                     .toRotationMatrix();
    out[t.ns() / 1'000'000] = enu_from_ned * r_nb;
  }
  return out;
}

TEST(RtkTcSimulated, GivenAnUrbanDriveThenRtkTcFixesWithoutWrongFixesAndTracksTheAttitude) {
  const std::string nav = testing::simulator_nav_file();
  if (!std::filesystem::exists(nav))
    GTEST_SKIP() << nav << " is absent";
  scenario::ScenarioConfig config;
  const std::string dir = testing::simulate_default_drive("gici_rtk_tc_sim", "urban", &config);
  ASSERT_FALSE(dir.empty());

  const pos::PosOptions rtk = testing::simulated_rtk_options(dir);
  auto rtk_run = pos::run(rtk);
  ASSERT_TRUE(rtk_run.ok()) << rtk_run.error().message();

  pos::LcOptions tc;
  tc.coupling = pos::Coupling::kRtkTight;
  tc.spp = rtk;
  tc.imu = dir + "/imu.csv";
  tc.output = dir + "/rtk_tc.pos";
  tc.lc.lever_arm_body_m =
      Eigen::Vector3d(config.lever_arm_b_m[0], config.lever_arm_b_m[1], config.lever_arm_b_m[2]);
  tc.lc.non_holonomic = true;
  auto tc_run = pos::run_lc(tc);
  ASSERT_TRUE(tc_run.ok()) << tc_run.error().message();

  const auto ref = testing::simulated_truth_positions(dir);
  ASSERT_FALSE(ref.empty());
  const PositionErrors a = position_errors(rtk.output, ref);
  const PositionErrors b = position_errors(tc.output, ref);

  const auto att = truth_attitude(dir + "/truth.csv");
  double att_sq = 0.0;
  int att_n = 0;
  for (const auto& [t, q] : tc_run->attitude) {
    const auto it = att.find(t.ns() / 1'000'000);
    if (it == att.end())
      continue;
    const Eigen::Matrix3d est =
        Eigen::Quaterniond(q(0), q(1), q(2), q(3)).normalized().toRotationMatrix();
    const double angle = Eigen::AngleAxisd(est.transpose() * it->second).angle();
    att_sq += angle * angle;
    ++att_n;
  }
  const double att_rms_deg = att_n > 0 ? std::sqrt(att_sq / att_n) * kRadToDeg : 0.0;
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
  std::error_code ec;
  std::filesystem::remove_all(dir, ec);
}

}  // namespace
}  // namespace gici
