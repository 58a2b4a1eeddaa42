#include "gici/core/firmware_config.hpp"

#include <charconv>
#include <cmath>
#include <system_error>

#include "gici/core/config_yaml.hpp"

namespace gici {
namespace {

// The reference text of the defaults; docs/configuration.md quotes it verbatim
// and a unit test checks that it loads to FirmwareConfig{}.
constexpr std::string_view kDefaultYaml = R"yaml(hal: sim                 # sim | linux
replay:
  path: ""               # data set folder or file; "" = the bundled sample data/sample/...
  speed: max             # max | a positive real-time factor such as 1 or 10
  imu_watermark_ms: 50   # BMI088 FIFO watermark of a replayed IMU: the frames of this many ms (1..80)
receiver:
  device: gnss_uart      # board device name
  baud: 460800           # 9600..4000000
  format: oem4           # oem4 | rtcm3 | ubx
rings:
  gnss_bytes: 256        # capacity in chunks (power of two, 8..65536)
  imu_samples: 4096      # capacity in samples (power of two, 8..65536)
threads:                 # one entry per thread: priority (SCHED_FIFO 1..99, 0 = normal), cpu (-1 = any)
  receiver: {priority: 60, cpu: -1}
  estimator: {priority: 40, cpu: -1}
  export: {priority: 70, cpu: -1}
  imu: {priority: 65, cpu: -1}
realtime:
  mlockall: false        # lock all memory at start-up
camera:
  frontend: true         # visual frontend on each camera frame (false: the frames are only checked)
  max_features: 150      # features tracked (8..2000)
  imu_rotation: false    # hand the frontend the gyro-integrated rotation between frames
logging:
  level: info            # trace | debug | info | warn | error | off
  async_queue: 8192      # messages; power of two, 16..1048576
  file: ""               # "" = stderr only
  status_interval: 1     # GPS seconds between status lines (0..86400; 0 = none)
)yaml";

constexpr std::string_view kMaxSpeed = "max";

config::Verdict parse_speed(std::string_view text, std::optional<double>& speed_factor) {
  if (text == kMaxSpeed) {
    speed_factor.reset();
    return config::Verdict::kAccepted;
  }
  double factor = 0.0;
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, factor);
  if (ec != std::errc() || ptr != end || !std::isfinite(factor) || factor <= 0.0) {
    return config::Verdict::kWrongType;
  }
  speed_factor = factor;
  return config::Verdict::kAccepted;
}

std::string format_speed(const std::optional<double>& speed_factor) {
  return speed_factor ? fmt::format("{}", *speed_factor) : std::string(kMaxSpeed);
}

constexpr config::Codec<std::optional<double>> kSpeedCodec{"'max' or a positive real-time factor",
                                                           "max | real-time factor > 0",
                                                           parse_speed, format_speed};

constexpr config::IntRange kRingRange =
    config::power_of_two(RingsConfig::kMinCapacity, RingsConfig::kMaxCapacity);

}  // namespace

void describe(config::Visitor& v, ReplayConfig& c) {
  v.field("path", c.path);
  v.field("speed", c.speed_factor, kSpeedCodec);
  v.field("imu_watermark_ms", c.imu_watermark_ms, config::range(1, 80));
}

void describe(config::Visitor& v, ReceiverConfig& c) {
  v.field("device", c.device);
  v.field("baud", c.baud, config::range(ReceiverConfig::kMinBaud, ReceiverConfig::kMaxBaud));
  v.field("format", c.format, kReceiverFormatNames);
}

void describe(config::Visitor& v, RingsConfig& c) {
  v.field("gnss_bytes", c.gnss_bytes, kRingRange);
  v.field("imu_samples", c.imu_samples, kRingRange);
}

void describe(config::Visitor& v, ThreadConfig& c) {
  v.field("priority", c.priority, config::range(0, ThreadConfig::kMaxPriority));
  v.field("cpu", c.cpu, config::range(-1, ThreadConfig::kMaxCpu));
}

void describe(config::Visitor& v, ThreadsConfig& c) {
  v.section("receiver", c.receiver, config::Style::kFlow);
  v.section("estimator", c.estimator, config::Style::kFlow);
  v.section("export", c.exporter, config::Style::kFlow);
  v.section("imu", c.imu, config::Style::kFlow);
}

void describe(config::Visitor& v, RealtimeConfig& c) {
  v.field("mlockall", c.mlockall);
}

void describe(config::Visitor& v, CameraConfig& c) {
  v.field("frontend", c.frontend);
  v.field("max_features", c.max_features,
          config::range(CameraConfig::kMinFeatures, CameraConfig::kMaxFeatures));
  v.field("imu_rotation", c.imu_rotation);
}

void describe(config::Visitor& v, FirmwareConfig& c) {
  v.field("hal", c.hal, kHalBackendNames);
  v.section("replay", c.replay);
  v.section("receiver", c.receiver);
  v.section("rings", c.rings);
  v.section("threads", c.threads);
  v.section("realtime", c.realtime);
  v.section("camera", c.camera);
  v.section("logging", c.logging);
}

std::string_view default_firmware_config_yaml() noexcept {
  return kDefaultYaml;
}

Result<FirmwareConfig> load_firmware_config(std::string_view yaml_text,
                                            std::string_view source_name) {
  FirmwareConfig loaded;
  GICI_RETURN_IF_ERROR(config::load(yaml_text, source_name, loaded));
  return loaded;
}

Result<FirmwareConfig> load_firmware_config_file(const std::string& path) {
  FirmwareConfig loaded;
  GICI_RETURN_IF_ERROR(config::load_file(path, loaded));
  return loaded;
}

Status validate(const FirmwareConfig& cfg) {
  return config::validate(cfg, "FirmwareConfig");
}

Result<std::string> to_yaml(const FirmwareConfig& cfg) {
  return config::to_yaml(cfg);
}

}  // namespace gici
