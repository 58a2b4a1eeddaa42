// The recording folder of a hardware-in-loop replay (gici-fw --replay DIR).
//
// Layout: the scenario simulator's output folder works as it is —
//   DIR/rover.obs   RINEX observations (required)
//   DIR/nav.rnx     RINEX navigation (required)
//   DIR/imu.csv     gici IMU CSV (optional)
//   DIR/camera.csv  camera frame times (optional; camera_replay.hpp)
// or a manifest DIR/replay.yaml names the files (paths relative to DIR, or
// absolute), one "key: value" per line, '#' comments:
//   obs: SEPT265G.21O
//   nav: [SEPT2650.21P]          # a flow list or one file; the key may repeat
//   imu: imu_1934.csv            # optional
//   imu_format: gins             # gici (default) | gins
//   imu_tag: imu_1934.csv.tag    # gins only (default: IMU path + ".tag")
//   camera: camera.csv           # optional: the camera's frame trigger times
//   camera_exposure_ms: 4        # its exposure (default 4 ms)
//   camera_seed: 3               # the rendered test pattern's seed (default 1)
// and the recording's installation, for the navigation (all optional):
//   lever_arm: [0, -0.05, 0]     # IMU -> antenna in the body frame (m)
//   imu_mounting: [180, 0, -90]  # roll, pitch, yaw (deg): body = Rz Ry Rx sensor
//   imu_time_offset: -0.25       # s added to the IMU log's times
//   non_holonomic: true          # the body is a car on its axes (forward-right-down)
//   heading_min_speed: 0.8       # m/s of GNSS speed from which the heading is set
//   rest_thresholds: [0.4, 3.44] # accelerometer (m/s^2) and gyro (deg/s) sd of rest
// Values may be double-quoted. Errors name "replay.yaml:line" and the reason
// (unknown key, missing value, a second obs, an unknown imu_format, a line
// that is not "key: value", a missing required key).
//
// Fault injection: a "faults:" line opens a list of indented "- kind: {...}"
// items (flow maps). Times are seconds from the first observation epoch of
// the recording (`from`/`to`: the window [from, to); `at`: one moment):
//   faults:
//     - gnss_outage: {from: 60, to: 90}       # the receiver tracks nothing
//     - satellite_bias: {sat: G05, metres: 30, from: 60, to: 120}
//     - uart_garbage: {at: 50, bytes: 200, seed: 7}  # random bytes inserted
//     - uart_drop: {at: 70, bytes: 100}       # bytes lost from the stream
//     - pps_loss: {from: 60, to: 120}         # no PPS edges
//     - clock_step: {at: 100, ns: 50000}      # the board clock steps
//     - imu_stuck_axis: {die: gyro, axis: z, from: 60, to: 70}  # BMI088 model
//     - camera_drop: {from: 60, to: 90, probability: 0.5, seed: 7}  # frames lost
//     - imu_fifo_overflow: {at: 80, pause_s: 2.5}  # the IMU reader is held
//     - imu_saturation: {die: accel, axis: x, from: 90, to: 90.2, value: 300}
//     - late_messages: {at: 100, duration: 30, min_ms: 50, max_ms: 1500, seed: 7}
//       # each epoch's logs (its TIME log too) reach the UART late by a delay
//       # drawn from [min_ms, max_ms]: beyond the epoch interval they overtake
//     - position_jump: {at: 120, east: 20, north: 0, up: 0}  # the antenna moves
//       # (its observations from then on: code and phase shifted by the range change)
// Errors name "replay.yaml:line", the fault and the key (unknown kind, an
// unknown or missing key, a value that is not a number, a window that ends
// before it starts, a bad satellite, a pause outside 0..60 s, a delay outside
// 0..60000 ms or max_ms below min_ms, a displacement over 10 km).
#pragma once

#include <array>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "gici/core/ids.hpp"
#include "gici/core/result.hpp"

namespace gici::replay {

enum class ImuLogFormat : std::uint8_t { kNone, kGici, kGins };

enum class FaultKind : std::uint8_t {
  kGnssOutage,
  kSatelliteBias,
  kUartGarbage,
  kUartDrop,
  kPpsLoss,
  kClockStep,
  kImuStuckAxis,
  kImuFifoOverflow,
  kImuSaturation,
  kCameraDrop,
  kLateMessages,
  kPositionJump,
};
[[nodiscard]] std::string_view to_string(FaultKind kind) noexcept;

// One injected fault; times in seconds from the first observation epoch.
struct ReplayFault {
  FaultKind kind = FaultKind::kGnssOutage;
  double from_s = 0.0;       // window start, or the moment (`at`)
  double to_s = 0.0;         // window end (windowed kinds)
  SatId sat;                 // satellite_bias
  double metres = 0.0;       // satellite_bias
  std::size_t bytes = 0;     // uart_garbage / uart_drop
  std::uint64_t seed = 1;    // uart_garbage, camera_drop, late_messages
  double probability = 1.0;  // camera_drop
  std::int64_t step_ns = 0;  // clock_step
  bool gyro = false;         // imu_stuck_axis / imu_saturation: the die (false: accel)
  int axis = 0;              // imu_stuck_axis / imu_saturation: 0 x, 1 y, 2 z
  double pause_s = 0.0;      // imu_fifo_overflow: how long the reader is held
  double value = 0.0;        // imu_saturation: the input, m/s^2 (accel) or deg/s (gyro)
  double duration_s = 0.0;   // late_messages: the window is [at, at + duration)
  double min_ms = 0.0;       // late_messages: each epoch's delay, uniform in [min_ms, max_ms]
  double max_ms = 0.0;
  std::array<double, 3> enu_m{};  // position_jump: the antenna's displacement, east north up (m)
  std::size_t line = 0;           // manifest line, for messages
};

// What a recording says of its installation (replay.yaml); unset = the
// navigation's default.
struct ReplayInstallation {
  std::optional<std::array<double, 3>> lever_arm_m;
  std::optional<std::array<double, 3>> imu_mounting_deg;
  std::optional<double> imu_time_offset_s;
  std::optional<bool> non_holonomic;
  std::optional<double> heading_min_speed_m_s;
  std::optional<std::array<double, 2>> rest_thresholds;  // m/s^2, deg/s
};

struct ReplaySet {
  std::string dir;
  std::string manifest;  // "" when the default layout was used
  std::string obs;
  std::vector<std::string> nav;
  std::string imu;  // "" = no IMU
  ImuLogFormat imu_format = ImuLogFormat::kNone;
  std::string imu_tag;
  std::string camera;  // "" = no camera
  double camera_exposure_ms = 4.0;
  std::uint64_t camera_seed = 1;
  std::vector<ReplayFault> faults;
  ReplayInstallation installation;
};

inline constexpr std::string_view kReplayManifestName = "replay.yaml";
inline constexpr std::size_t kMaxManifestBytes = 64 * 1024;

// Reads DIR/replay.yaml when present, else the default layout; checks that
// every named file exists.
Result<ReplaySet> read_replay_dir(const std::string& dir);

// The manifest text alone (no file checks); `source` names it in errors.
Result<ReplaySet> parse_replay_manifest(std::string_view text, std::string_view source,
                                        const std::string& dir);

}  // namespace gici::replay
