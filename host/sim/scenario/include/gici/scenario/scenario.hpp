// A whole simulated scenario: truth trajectory, IMU, GNSS rover and base,
// scene, and the files written for it.
//
// Output folder:
//   rover.obs, base.obs  RINEX 3.04 observations (rinex::ObsWriter)
//   nav.rnx              RINEX 3.04 navigation: the ephemerides used, with the
//                        source file's ionosphere and time parameters
//   imu.csv              gici IMU CSV (docs/formats.md; imu_log::read_gici_imu_csv)
//   sim.sp3, sim.clk     the orbits and clocks of the simulated satellites as SP3-c
//                        (5 min) and RINEX clock (30 s) for PPP (products.hpp)
//   truth.pos            rover antenna, RTKLIB .pos with velocities, IMU rate
//   truth.csv            IMU (body origin) ECEF position and velocity, roll/pitch/yaw
//                        against local NED, latitude/longitude/height, NED velocity;
//                        IMU rate
//   scenario.yaml        every parameter used, seed included, and the drawn
//                        IMU biases; loading it repeats the run
//   camera.csv,          with a camera (camera_rate_hz > 0): the exposure start
//   replay.yaml          of each frame (GPS week, seconds), the board's trigger
//                        times from the first epoch on; the replay manifest
//                        naming every file, the exposure and the seed of the
//                        MT9V034 model's test pattern (docs/formats.md)
//   landmarks.csv,       with camera.landmarks (needs a camera rate): the
//   features.csv         landmark field (ECEF) and the feature list, every
//                        landmark seen in each frame (camera_files.hpp);
//                        frame k's stamp is its exposure mid (camera.csv
//                        start + exposure / 2), the view is the truth pose at
//                        stamp + td_s through the mount and the intrinsics
// Two runs of one configuration write identical bytes.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "gici/core/result.hpp"
#include "gici/core/time.hpp"
#include "gici/scenario/gnss_sim.hpp"
#include "gici/scenario/imu_sim.hpp"
#include "gici/scenario/landmarks.hpp"
#include "gici/scenario/scene.hpp"
#include "gici/scenario/trajectory.hpp"

namespace gici::scenario {

// The simulated camera's scene and feature list (scenario YAML camera:).
struct CameraSceneConfig {
  bool landmarks = false;            // landmarks.csv and features.csv
  vision::PinholeRadtan intrinsics;  // MT9V034 752x480, pinhole-radtan
  CameraMount mount;
  LandmarkFieldConfig field;
  double min_depth_m = 1.0;  // visibility: depth range
  double max_depth_m = 60.0;
  double pixel_sigma_px = 0.5;  // per axis, on the distorted pixel
  // Camera-IMU time offset: the true exposure mid of a frame is its stamp + td_s.
  double td_s = 0.0;
};

struct ScenarioConfig {
  std::uint64_t seed = 1;
  std::string nav_file;  // RINEX navigation file of the real satellites
  GpsTime start = GpsTime::from_week_tow(2176, 282600.0);  // 2021-09-22 06:30:00 GPST
  TrajectoryConfig trajectory;
  ImuErrorConfig imu;
  Eigen::Vector3d lever_arm_b_m{0.4, 0.0, -1.1};  // rover antenna from the IMU, body FRD
  double gnss_interval_s = 1.0;
  std::string systems = "GEJC";  // of those with ephemerides in the file
  GnssErrorConfig gnss;          // rover and base
  ClockConfig rover_clock;
  ClockConfig base_clock{1.5e-4, -2.0e-8, 2e-19, 2e-20};
  Eigen::Vector3d base_offset_enu_m{2400.0, 1800.0, 15.0};  // from the start point
  SceneProfile scene;           // the rover's; the base is always open sky
  double camera_rate_hz = 0.0;  // 0: no camera; else 1..40 (snapshot frames)
  double camera_exposure_ms = 4.0;
  CameraSceneConfig camera;
};

// The default: a 5-minute drive near Kamakura (35.31 N, 139.53 E) at the
// time of the rtk-kamakura data, open sky. nav_file is left to the caller.
ScenarioConfig default_scenario();

// A scenario YAML (the keys scenario.yaml has; absent keys keep their
// defaults, unknown keys are errors naming the key). `source` names the text
// in errors.
Result<ScenarioConfig> parse_scenario_yaml(std::string_view text, std::string_view source);
Result<ScenarioConfig> load_scenario_yaml(const std::string& path);
std::string format_scenario_yaml(const ScenarioConfig& config, const ImuDraws* draws = nullptr);

struct ScenarioSummary {
  double duration_s = 0.0;
  std::uint64_t imu_samples = 0;
  std::uint64_t rover_epochs = 0;  // written (outage epochs are not)
  std::uint64_t base_epochs = 0;
  std::vector<EpochCounts> rover_counts;  // one per GNSS epoch, outages included
  std::uint64_t ephemerides = 0;
  Eigen::Vector3d base_position_ecef_m = Eigen::Vector3d::Zero();
  ImuDraws imu;
};

using Progress = std::function<void(double fraction)>;
// Called after each rover epoch is simulated (outage epochs included) with
// the epoch and the receiver (its ambiguity truth: ambiguity_cycles()).
using RoverEpochHook = std::function<void(const ObsEpoch& epoch, const GnssReceiverSim& rover)>;

// Runs the scenario and writes the files into `out_dir` (created if absent).
Result<ScenarioSummary> run_scenario(const ScenarioConfig& config, const std::string& out_dir,
                                     const Progress& progress = {},
                                     const RoverEpochHook& on_rover_epoch = {});

}  // namespace gici::scenario
