// PPP and PPP tight coupling (gici-pos --mode ppp / ppp-tc, tools/pos) on the
// scenario simulator against its exact truth. The simulator
// (host/sim/scenario) drives a car with a BMI088-class IMU and receives the
// real GPS satellites of rtk-kamakura/SEPT2650.21P with code and phase on
// L1/L2, Klobuchar ionosphere (code +, phase -), Saastamoinen troposphere,
// receiver clock, noise, multipath and cycle slips; it writes the orbits and
// clocks it used as SP3 and RINEX clock files (products.hpp), which PPP reads.
// The simulator has no solid earth tide, no phase wind-up and no antenna
// offsets: PPP runs without them (--no-solid-tide --no-windup,
// --missing-sat-antenna com).
#include <gtest/gtest.h>
#include <unistd.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "gici/core/constants.hpp"
#include "gici/core/geodesy.hpp"
#include "gici/scenario/scenario.hpp"
#include "gici/solution/pos_file.hpp"
#include "lc_pipeline.hpp"
#include "pos_pipeline.hpp"

namespace gici {
namespace {

std::string nav_file() {
  return std::string(GICI_SHARED_DATA_DIR) + "/rtk-kamakura/SEPT2650.21P";
}

// Horizontal error per solution epoch: (seconds since the scenario start, m).
using Series = std::vector<std::pair<double, double>>;

Series horizontal_errors(const std::string& path, const std::string& dir, GpsTime start) {
  Series out;
  auto truth = solution::read_pos_file(dir + "/truth.pos");
  auto sol = solution::read_pos_file(path);
  if (!truth.ok() || !sol.ok()) {
    ADD_FAILURE() << (truth.ok() ? sol.error().message() : truth.error().message());
    return out;
  }
  std::map<std::int64_t, Eigen::Vector3d> ref;
  for (const NavSolution& s : truth->solutions)
    ref[s.time.ns() / 1'000'000] = s.position_ecef_m;
  for (const NavSolution& s : sol->solutions) {
    const auto it = ref.find(s.time.ns() / 1'000'000);
    if (it == ref.end())
      continue;
    const Eigen::Vector3d d =
        ecef_to_enu_vector(s.position_ecef_m - it->second, ecef_to_geodetic(it->second));
    out.emplace_back((s.time - start).to_seconds(), d.head<2>().norm());
  }
  return out;
}

// The first time in [from, to) after which the error stays below `limit`
// until `to` (nullopt: it does not).
std::optional<double> converged(const Series& e, double from, double to, double limit) {
  std::optional<double> since;
  for (const auto& [t, h] : e) {
    if (t < from || t >= to)
      continue;
    if (h >= limit)
      since.reset();
    else if (!since)
      since = t;
  }
  return since;
}

double rms(const Series& e, double from, double to) {
  double sq = 0.0;
  int n = 0;
  for (const auto& [t, h] : e) {
    if (t >= from && t < to) {
      sq += h * h;
      ++n;
    }
  }
  return n > 0 ? std::sqrt(sq / n) : 1e9;
}

std::string temp_dir(const std::string& stem) {
  return (std::filesystem::temp_directory_path() / (stem + "_" + std::to_string(::getpid())))
      .string();
}

pos::PosOptions ppp_options(const std::string& dir, const std::string& out) {
  pos::PosOptions o;
  o.mode = pos::Mode::kPpp;
  o.inputs = {dir + "/rover.obs", dir + "/nav.rnx"};
  o.sp3 = {dir + "/sim.sp3"};
  o.clock = {dir + "/sim.clk"};
  o.missing_antenna = gnss::MissingAntenna::kNoOffset;
  o.spp.systems.fill(false);
  o.spp.systems[static_cast<std::size_t>(GnssSystem::kGps)] = true;
  o.spp.frequencies = gnss::SppFrequencies::kIonosphereFree;
  o.spp.elevation_mask_rad = 10.0 * kDegToRad;
  o.smoothing_s = 0.0;
  o.ppp.use_gps = true;
  o.ppp.use_galileo = false;
  o.ppp.elevation_mask_rad = 10.0 * kDegToRad;
  o.ppp.solid_tide = false;
  o.ppp.windup = false;
  o.output = out;
  return o;
}

// The thirty-minute city drive of the benchmark (tools/bench/ppp-tc-urban).
Result<scenario::ScenarioConfig> city_drive(const char* scene) {
  auto loaded = scenario::load_scenario_yaml(std::string(GICI_SOURCE_DIR) +
                                             "/tools/bench/scenarios/city-30min.yaml");
  if (!loaded.ok())
    return loaded.error();
  loaded->nav_file = nav_file();
  auto profile = scenario::scene_profile(scene);
  if (!profile.ok())
    return profile.error();
  loaded->scene = *profile;
  return loaded;
}

TEST(PppSimulated,
     GivenTheSimulatorsOwnProductsOnAThirtyMinuteOpenSkyDriveThenKinematicPppConvergesBelow10cm) {
  if (!std::filesystem::exists(nav_file()))
    GTEST_SKIP() << nav_file() << " is absent";
  const std::string dir = temp_dir("gici_ppp_sim");
  auto config = city_drive("open-sky");
  ASSERT_TRUE(config.ok()) << config.error().message();
  auto sim = scenario::run_scenario(*config, dir);
  ASSERT_TRUE(sim.ok()) << sim.error().message();
  const pos::PosOptions ppp = ppp_options(dir, dir + "/ppp.pos");
  auto ran = pos::run(ppp);
  ASSERT_TRUE(ran.ok()) << ran.error().message();
  const Series e = horizontal_errors(ppp.output, dir, config->start);
  ASSERT_GT(e.size(), 800U);
  const auto conv = converged(e, 0.0, 1e9, 0.10);
  ASSERT_TRUE(conv.has_value());
  std::printf("PPP open sky: converged below 10 cm after %.0f s; horizontal RMS after it %.3f m\n",
              *conv, rms(e, *conv, 1e9));
  EXPECT_LT(*conv, 1200.0);  // measured 804 s on this run (tools/bench/ppp-tc-urban open sky)
  EXPECT_LT(rms(e, *conv, 1e9), 0.07);  // measured 0.054 m
  std::filesystem::remove_all(dir);
}

TEST(PppTcSimulated, GivenAnUrbanDriveWithTwoOutagesThenPppTcIsCloserThanPppAfterEachOutage) {
  if (!std::filesystem::exists(nav_file()))
    GTEST_SKIP() << nav_file() << " is absent";
  const std::string dir = temp_dir("gici_ppp_tc_sim");
  auto config = city_drive("urban");
  ASSERT_TRUE(config.ok()) << config.error().message();
  const std::pair<double, double> outages[2] = {{900.0, 930.0}, {1300.0, 1330.0}};
  for (const auto& w : outages)
    config->scene.outages.push_back(w);
  auto sim = scenario::run_scenario(*config, dir);
  ASSERT_TRUE(sim.ok()) << sim.error().message();
  const pos::PosOptions ppp = ppp_options(dir, dir + "/ppp.pos");
  auto ran = pos::run(ppp);
  ASSERT_TRUE(ran.ok()) << ran.error().message();

  pos::LcOptions tc;
  tc.coupling = pos::Coupling::kPppTight;
  tc.spp = ppp;
  tc.imu = dir + "/imu.csv";
  tc.output = dir + "/ppp_tc.pos";
  tc.lc.lever_arm_body_m = config->lever_arm_b_m;
  auto tc_run = pos::run_lc(tc);
  ASSERT_TRUE(tc_run.ok()) << tc_run.error().message();
  EXPECT_GT(tc_run->rtk.ppp.motion_predicted, 1000U);

  const Series a = horizontal_errors(ppp.output, dir, config->start);
  const Series b = horizontal_errors(tc.output, dir, config->start);
  ASSERT_GT(a.size(), 1000U);
  ASSERT_GT(b.size(), 1000U);
  // From each outage's end to the next outage (or the end of the drive).
  // Measured: 29.9 / 16.5 m after the first, 23.7 / 4.2 m after the second.
  for (int i = 0; i < 2; ++i) {
    const double from = outages[i].second;
    const double to = i == 0 ? outages[1].first : 1e9;
    const double ppp_rms = rms(a, from, to);
    const double tc_rms = rms(b, from, to);
    std::printf("after the outage ending at %.0f s: horizontal RMS PPP %.3f m, PPP-TC %.3f m\n",
                from, ppp_rms, tc_rms);
    EXPECT_LT(tc_rms, 0.75 * ppp_rms) << "outage " << i;
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace gici
