// RTK-LC on the scenario simulator against its exact truth: the default
// open-sky drive (gici-sim, real satellites of rtk-kamakura/SEPT2650.21P,
// BMI088-class IMU errors, GNSS noise, multipath and slips, seed 1), solved
// by RTK (the gici-pos pipeline), then loosely coupled with the simulated IMU,
// with GNSS withheld for 15 s while the car drives.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "gici/core/geodesy.hpp"
#include "gici/scenario/scenario.hpp"
#include "gici/solution/pos_file.hpp"
#include "lc_pipeline.hpp"
#include "pos_pipeline.hpp"
#include "sim_test_util.hpp"

namespace gici {
namespace {

TEST(LcSimulated, GivenAnOpenSkyDriveThenRtkLcFollowsTheTruthAndBridgesAnOutage) {
  const std::string nav = std::string(GICI_SHARED_DATA_DIR) + "/rtk-kamakura/SEPT2650.21P";
  if (!std::filesystem::exists(nav))
    GTEST_SKIP() << nav << " is absent";
  const std::string dir =
      (std::filesystem::temp_directory_path() / ("gici_lc_sim_" + std::to_string(::getpid())))
          .string();
  scenario::ScenarioConfig config = scenario::default_scenario();
  config.nav_file = nav;
  auto sim = scenario::run_scenario(config, dir);
  ASSERT_TRUE(sim.ok()) << sim.error().message();

  const pos::PosOptions rtk = testing::simulated_rtk_options(dir);
  auto rtk_run = pos::run(rtk);
  ASSERT_TRUE(rtk_run.ok()) << rtk_run.error().message();

  pos::LcOptions lc;
  lc.imu = dir + "/imu.csv";
  lc.gnss = rtk.output;
  lc.output = dir + "/lc.pos";
  lc.lc.lever_arm_body_m =
      Eigen::Vector3d(config.lever_arm_b_m[0], config.lever_arm_b_m[1], config.lever_arm_b_m[2]);
  lc.lc.non_holonomic = true;
  lc.outages = {{120.0, 135.0}};
  auto run = pos::run_lc(lc);
  ASSERT_TRUE(run.ok()) << run.error().message();
  EXPECT_FALSE(run->time_offset_estimated);  // GPS-stamped IMU CSV

  auto out = solution::read_pos_file(lc.output);
  ASSERT_TRUE(out.ok());
  const auto ref = testing::simulated_truth_positions(dir);
  ASSERT_FALSE(ref.empty());
  const GpsTime first = out->solutions.front().time;
  double sq = 0.0, end_error = -1.0;
  int aided = 0;
  for (const NavSolution& s : out->solutions) {
    const auto it = ref.find(s.time.ns() / 1'000'000);
    ASSERT_NE(it, ref.end());
    const Eigen::Vector3d d =
        ecef_to_enu_vector(s.position_ecef_m - it->second, ecef_to_geodetic(it->second));
    if (s.quality != SolutionQuality::kDeadReckoning) {
      sq += d.squaredNorm();
      ++aided;
    }
    (void)first;
  }
  for (const pos::OutageResult& r : run->outages) {
    if (r.evaluated)
      end_error = r.horizontal_error_m;
  }
  ASSERT_GT(aided, 150) << run->solutions << " solutions, RTK fixed " << rtk_run->fixed;
  // With GNSS: 3D RMS against the exact truth 0.8 cm measured.
  EXPECT_LT(std::sqrt(sq / aided), 0.02);
  // 15 s without GNSS: 0.15 m at the end (against the RTK fix there) measured.
  ASSERT_GE(end_error, 0.0);
  EXPECT_LT(end_error, 0.5) << end_error;
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace gici
