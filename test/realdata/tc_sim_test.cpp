// SPP tight coupling on the scenario simulator against its exact truth: the
// default drive (gici-sim: real satellites of rtk-kamakura/SEPT2650.21P,
// BMI088-class IMU errors, GNSS noise, multipath and slips, seed 1) in the
// urban scene -- walls that block and reflect, NLOS pseudoranges biased by
// 5 to 40 m. SPP alone takes the NLOS ranges in; SPP-TC screens each
// satellite against the INS prediction and bridges with the IMU.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <map>
#include <string>

#include "gici/core/geodesy.hpp"
#include "gici/scenario/scenario.hpp"
#include "gici/solution/pos_file.hpp"
#include "lc_pipeline.hpp"
#include "sim_test_util.hpp"

namespace gici {
namespace {

// Horizontal RMS of a .pos against the truth, over the epochs of `only`
// when given (epoch keys in ms).
double horizontal_rms(const std::string& path, const std::map<std::int64_t, Eigen::Vector3d>& ref,
                      const std::map<std::int64_t, bool>* only,
                      std::map<std::int64_t, bool>* keys) {
  auto sol = solution::read_pos_file(path);
  if (!sol.ok()) {
    ADD_FAILURE() << sol.error().message();
    return 0.0;
  }
  double sq = 0.0;
  int n = 0;
  for (const NavSolution& s : sol->solutions) {
    const std::int64_t key = s.time.ns() / 1'000'000;
    const auto it = ref.find(key);
    if (it == ref.end() || (only != nullptr && only->count(key) == 0))
      continue;
    const Eigen::Vector3d d =
        ecef_to_enu_vector(s.position_ecef_m - it->second, ecef_to_geodetic(it->second));
    sq += d.head<2>().squaredNorm();
    ++n;
    if (keys != nullptr)
      (*keys)[key] = true;
  }
  return n > 0 ? std::sqrt(sq / n) : 0.0;
}

TEST(TcSimulated, GivenAnUrbanDriveThenSppTcScreensTheNlosRangesAndBeatsSppAlone) {
  const std::string nav = testing::simulator_nav_file();
  if (!std::filesystem::exists(nav))
    GTEST_SKIP() << nav << " is absent";
  scenario::ScenarioConfig config;
  const std::string dir = testing::simulate_default_drive("gici_tc_sim", "urban", &config);
  ASSERT_FALSE(dir.empty());

  pos::LcOptions o;
  o.coupling = pos::Coupling::kSppTight;
  o.spp.inputs = {dir + "/rover.obs", dir + "/nav.rnx"};
  o.spp.spp.systems.fill(false);
  for (GnssSystem sys : {GnssSystem::kGps, GnssSystem::kGalileo, GnssSystem::kQzss})
    o.spp.spp.systems[static_cast<std::size_t>(sys)] = true;
  o.imu = dir + "/imu.csv";
  o.output = dir + "/tc.pos";
  o.lc.tight_coupling = true;
  o.lc.lever_arm_body_m =
      Eigen::Vector3d(config.lever_arm_b_m[0], config.lever_arm_b_m[1], config.lever_arm_b_m[2]);
  o.lc.non_holonomic = true;
  auto run = pos::run_lc(o);
  ASSERT_TRUE(run.ok()) << run.error().message();

  const auto ref = testing::simulated_truth_positions(dir);
  ASSERT_FALSE(ref.empty());
  std::map<std::int64_t, bool> tc_epochs;
  const double tc = horizontal_rms(o.output, ref, nullptr, &tc_epochs);
  const double spp = horizontal_rms(run->spp_output, ref, &tc_epochs, nullptr);
  std::printf(
      "simulated urban drive, %zu epochs: horizontal RMS SPP %.2f m, SPP-TC %.2f m; %llu of "
      "%llu pseudoranges screened\n",
      tc_epochs.size(), spp, tc,
      static_cast<unsigned long long>(run->counters.pseudoranges_screened),
      static_cast<unsigned long long>(run->counters.pseudoranges +
                                      run->counters.pseudoranges_screened));
  ASSERT_GT(tc_epochs.size(), 150u);  // of 220 (the first 20 s are the alignment at rest)
  // Measured: SPP 14.8 m, SPP-TC 2.4 m; about a fifth of the ranges screened.
  EXPECT_GT(spp, 8.0);
  EXPECT_LT(tc, 4.0);
  EXPECT_LT(tc, 0.3 * spp);
  EXPECT_GT(run->counters.pseudoranges_screened, 100u);
  std::error_code ec;
  std::filesystem::remove_all(dir, ec);
}

}  // namespace
}  // namespace gici
