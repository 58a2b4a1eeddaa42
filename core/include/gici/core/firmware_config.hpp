// The firmware's configuration: compiled-in defaults (the member initializers,
// written out in default_firmware_config_yaml()) overlaid by an optional YAML
// file. docs/configuration.md describes every key.
//
//   Result<FirmwareConfig> cfg = load_firmware_config_file("board.yaml");
//   if (!cfg.ok()) { /* cfg.error().message(): "board.yaml:4:3: key ..." */ }
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "gici/core/config.hpp"
#include "gici/core/logging_config.hpp"
#include "gici/core/result.hpp"

namespace gici {

enum class HalBackend : std::uint8_t { kSim, kLinux };
inline constexpr std::array<config::EnumName<HalBackend>, 2> kHalBackendNames{
    {{"sim", HalBackend::kSim}, {"linux", HalBackend::kLinux}}};

enum class ReceiverFormat : std::uint8_t { kOem4, kRtcm3, kUbx };
inline constexpr std::array<config::EnumName<ReceiverFormat>, 3> kReceiverFormatNames{
    {{"oem4", ReceiverFormat::kOem4},
     {"rtcm3", ReceiverFormat::kRtcm3},
     {"ubx", ReceiverFormat::kUbx}}};

struct ReplayConfig {
  std::string path;  // data set folder or file; "" = the bundled sample under data/sample
  // Real-time factor of the replay; nullopt = as fast as possible ("max").
  std::optional<double> speed_factor;
  // BMI088 FIFO watermark of a replayed IMU log: the gyro frames of this many
  // ms at the model's ODR (at least one). The IMU thread wakes once per
  // watermark, so it bounds the export latency from below.
  std::int64_t imu_watermark_ms = 50;

  bool operator==(const ReplayConfig&) const = default;
};

struct ReceiverConfig {
  static constexpr std::int64_t kMinBaud = 9600;
  static constexpr std::int64_t kMaxBaud = 4000000;

  std::string device = "gnss_uart";  // board device name
  std::uint32_t baud = 460800;
  ReceiverFormat format = ReceiverFormat::kOem4;

  bool operator==(const ReceiverConfig&) const = default;
};

struct RingsConfig {
  static constexpr std::int64_t kMinCapacity = 8;
  static constexpr std::int64_t kMaxCapacity = 65536;

  std::size_t gnss_bytes = 256;    // capacity of the receiver byte ring, in chunks
  std::size_t imu_samples = 4096;  // capacity of the IMU sample ring, in samples

  bool operator==(const RingsConfig&) const = default;
};

struct ThreadConfig {
  static constexpr int kMaxPriority = 99;  // SCHED_FIFO 1..99
  static constexpr int kMaxCpu = 1023;     // CPU_SETSIZE - 1

  int priority = 0;  // SCHED_FIFO priority 1..99; 0 = normal scheduling
  int cpu = -1;      // CPU the thread is pinned to; -1 = any

  bool operator==(const ThreadConfig&) const = default;
};

struct ThreadsConfig {
  ThreadConfig receiver{60, -1};
  ThreadConfig estimator{40, -1};
  ThreadConfig exporter{70, -1};  // YAML key "export"
  ThreadConfig imu{65, -1};       // the IMU thread (BMI088 FIFO reads)

  bool operator==(const ThreadsConfig&) const = default;
};

struct RealtimeConfig {
  bool mlockall = false;  // lock all current and future pages in memory at start-up

  bool operator==(const RealtimeConfig&) const = default;
};

// The camera's frontend thread: the visual frontend (estimator/vision) on
// every frame it takes, or only the frame checks and counts.
struct CameraConfig {
  static constexpr int kMinFeatures = 8;
  static constexpr int kMaxFeatures = 2000;
  bool frontend = true;
  int max_features = 150;
  // The gyro-integrated rotation between frames handed to the frontend
  // (its KLT first guesses); a replay's test pattern does not move with the
  // vehicle and gets none. Off by default: on the simulated street scene it
  // keeps fewer tracks through a turn (docs/architecture.md, camera pipeline).
  bool imu_rotation = false;
  bool operator==(const CameraConfig&) const = default;
};

struct FirmwareConfig {
  HalBackend hal = HalBackend::kSim;
  ReplayConfig replay;
  ReceiverConfig receiver;
  RingsConfig rings;
  ThreadsConfig threads;
  RealtimeConfig realtime;
  CameraConfig camera;
  LoggingConfig logging;

  bool operator==(const FirmwareConfig&) const = default;
};

// Descriptions (config.hpp) of each section; usable by other configuration
// structs that embed one of these.
void describe(config::Visitor& v, ReplayConfig& c);
void describe(config::Visitor& v, ReceiverConfig& c);
void describe(config::Visitor& v, RingsConfig& c);
void describe(config::Visitor& v, ThreadConfig& c);
void describe(config::Visitor& v, ThreadsConfig& c);
void describe(config::Visitor& v, RealtimeConfig& c);
void describe(config::Visitor& v, CameraConfig& c);
void describe(config::Visitor& v, FirmwareConfig& c);

// The compiled-in defaults as YAML text; equal to FirmwareConfig{} when loaded.
std::string_view default_firmware_config_yaml() noexcept;

// The defaults overlaid with `yaml_text`; messages start with `source_name`.
Result<FirmwareConfig> load_firmware_config(std::string_view yaml_text,
                                            std::string_view source_name = "<string>");

// The defaults overlaid with the YAML file at `path`; messages start with the path.
Result<FirmwareConfig> load_firmware_config_file(const std::string& path);

// Checks a configuration built or changed in code (every field's constraints).
Status validate(const FirmwareConfig& cfg);

// The effective configuration as YAML (for --print-config); loads back equal.
Result<std::string> to_yaml(const FirmwareConfig& cfg);

}  // namespace gici
