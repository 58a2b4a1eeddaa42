// Shared by the tests that run the gici-pos pipelines on the scenario
// simulator's output: the pipeline options of its drive and its truth.
#pragma once

#include <gtest/gtest.h>

#include <unistd.h>
#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>

#include "gici/core/constants.hpp"
#include "gici/core/geodesy.hpp"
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

struct PositionErrors {
  int epochs = 0, fixed = 0, wrong_fixes = 0;
  double horizontal_rms = 0.0;
};

inline PositionErrors position_errors(const std::string& path,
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
inline std::map<std::int64_t, Eigen::Matrix3d> truth_attitude(const std::string& csv) {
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

}  // namespace gici::testing
