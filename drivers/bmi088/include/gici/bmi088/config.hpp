// BMI088 measurement configuration and the register values it maps to.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "gici/core/result.hpp"

namespace gici::bmi088 {

enum class AccelRange : std::uint8_t { k3g = 0, k6g = 1, k12g = 2, k24g = 3 };
// ACC_CONF acc_bwp: oversampling (filter) setting.
enum class AccelFilter : std::uint8_t { kOsr4 = 0x08, kOsr2 = 0x09, kNormal = 0x0A };
enum class GyroRange : std::uint8_t {
  k2000dps = 0,
  k1000dps = 1,
  k500dps = 2,
  k250dps = 3,
  k125dps = 4
};
enum class FifoMode : std::uint8_t { kStream, kStopAtFull };

struct Bmi088Config {
  AccelRange accel_range = AccelRange::k24g;
  double accel_odr_hz = 400.0;  // 12.5, 25, 50, 100, 200, 400, 800 or 1600
  AccelFilter accel_filter = AccelFilter::kNormal;
  GyroRange gyro_range = GyroRange::k2000dps;
  double gyro_odr_hz = 400.0;  // with gyro_bandwidth_hz one row of the GYRO_BANDWIDTH table
  double gyro_bandwidth_hz = 47.0;
  // Gyro FIFO watermark: the gyro interrupt fires when this many frames are
  // stored; every read() takes one such batch. 1..80.
  std::uint32_t gyro_watermark_frames = 8;
  FifoMode fifo_mode = FifoMode::kStream;

  // Health checks and recovery.
  std::int64_t verify_period_ns = 100'000'000;  // one configuration register per period
  std::uint32_t max_consecutive_faults = 3;     // faulty reads in a row before a reset
  std::uint32_t stuck_sample_limit = 200;       // identical raw values on one axis (0: off)
  std::int64_t reset_backoff_ns = 100'000'000;  // wait after a failed reset
  std::int64_t temperature_period_ns = 1'280'000'000;
  // An edge-anchored sample time further than this fraction of a period from
  // the continued one is not trusted (see "timestamp rule" in bmi088.hpp).
  double anchor_tolerance_periods = 0.5;
};

// Register values of a configuration (checked by validate()).
struct RegisterValues {
  std::uint8_t acc_conf = 0;
  std::uint8_t acc_range = 0;
  std::uint16_t acc_fifo_watermark_bytes = 0;
  std::uint32_t acc_watermark_frames = 0;
  std::uint8_t gyro_range = 0;
  std::uint8_t gyro_bandwidth = 0;
  std::int64_t accel_period_ns = 0;
  std::int64_t gyro_period_ns = 0;
  double accel_m_s2_per_lsb = 0.0;
  double gyro_rad_s_per_lsb = 0.0;
};

// Checks the configuration and derives the register values. Errors name the
// field and the allowed values (e.g. a gyro ODR/bandwidth pair not in the
// GYRO_BANDWIDTH table, or a watermark the accelerometer FIFO cannot hold).
Result<RegisterValues> validate(const Bmi088Config& config);

// Scale factors (DS 5.3.4 / 5.5.5), in SI units.
[[nodiscard]] double accel_m_s2_per_lsb(AccelRange range) noexcept;
[[nodiscard]] double gyro_rad_s_per_lsb(GyroRange range) noexcept;

// Temperature from TEMP_MSB / TEMP_LSB (DS 5.3.7); NaN for the invalid code.
[[nodiscard]] float temperature_c(std::uint8_t msb, std::uint8_t lsb) noexcept;

}  // namespace gici::bmi088
