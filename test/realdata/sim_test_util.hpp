// Shared by the tests that run the gici-pos pipelines on the scenario
// simulator's output: the pipeline options of its drive and its truth.
#pragma once

#include <gtest/gtest.h>

#include <unistd.h>
#include <Eigen/Core>

#include <cstdint>
#include <filesystem>
#include <map>
#include <string>

#include "gici/core/ids.hpp"
#include "gici/scenario/scenario.hpp"
#include "gici/solution/pos_file.hpp"
#include "pos_pipeline.hpp"

namespace gici::testing {

// The navigation file the simulator takes its satellites from.
inline std::string simulator_nav_file() {
  return std::string(GICI_SHARED_DATA_DIR) + "/rtk-kamakura/SEPT2650.21P";
}

// The default drive in `scene`, simulated into a temporary folder named
// after `stem` (and the process); returns the folder, "" on failure (the
// failure is reported).
inline std::string simulate_default_drive(const std::string& stem, const char* scene,
                                          scenario::ScenarioConfig* config) {
  const std::string dir =
      (std::filesystem::temp_directory_path() / (stem + "_" + std::to_string(::getpid()))).string();
  *config = scenario::default_scenario();
  config->nav_file = simulator_nav_file();
  auto profile = scenario::scene_profile(scene);
  if (!profile.ok()) {
    ADD_FAILURE() << profile.error().message();
    return "";
  }
  config->scene = *profile;
  auto sim = scenario::run_scenario(*config, dir);
  if (!sim.ok()) {
    ADD_FAILURE() << sim.error().message();
    return "";
  }
  return dir;
}

// RTK on the simulated rover and base (GPS, Galileo, QZSS; L1/L2; no
// smoothing), written to dir/rtk.pos.
inline pos::PosOptions simulated_rtk_options(const std::string& dir) {
  pos::PosOptions rtk;
  rtk.mode = pos::Mode::kRtk;
  rtk.inputs = {dir + "/rover.obs", dir + "/base.obs", dir + "/nav.rnx"};
  rtk.spp.systems.fill(false);
  rtk.rtk.systems.fill(false);
  for (GnssSystem sys : {GnssSystem::kGps, GnssSystem::kGalileo, GnssSystem::kQzss}) {
    rtk.spp.systems[static_cast<std::size_t>(sys)] = true;
    rtk.rtk.systems[static_cast<std::size_t>(sys)] = true;
  }
  rtk.rtk.frequencies = 2;
  rtk.smoothing_s = 0.0;
  rtk.output = dir + "/rtk.pos";
  return rtk;
}

// The truth's antenna positions (dir/truth.pos, 100 Hz) keyed by GPS ms.
inline std::map<std::int64_t, Eigen::Vector3d> simulated_truth_positions(const std::string& dir) {
  std::map<std::int64_t, Eigen::Vector3d> ref;
  auto truth = solution::read_pos_file(dir + "/truth.pos");
  if (!truth.ok()) {
    ADD_FAILURE() << truth.error().message();
    return ref;
  }
  for (const NavSolution& s : truth->solutions)
    ref[s.time.ns() / 1'000'000] = s.position_ecef_m;
  return ref;
}

}  // namespace gici::testing
