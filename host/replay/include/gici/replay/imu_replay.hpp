// Hardware-in-loop replay of a recorded IMU log into the BMI088 register
// model (sim::SimBmi088): the model samples its truth callback on its own ODR
// grid, so the driver reads back the recorded values through the real
// register, FIFO and interrupt path.
//
// Inputs: the gici IMU CSV (GPS-stamped, what gici-sim writes), or a gins-*
// logger CSV with its RTKLIB .tag (the counter placed in GPS time as gici-pos
// does: imu_log::fit_counter_to_gps).
//
// Rule (hold): at board time t the model sees the newest record whose board
// time is <= t (before the first record: the first; after the last: the
// last). No resampling filter: a record is held until the next one, so each
// model sample equals one recorded sample (rounded to the LSB). When the
// model ODR differs from the recorded rate, records are skipped (ODR lower)
// or repeated (ODR higher). Temperature: 25 degC (the logs carry none).
//
// Board time of a record: t_board = offset_ns + t_gps (the firmware chooses
// the offset so that GNSS and IMU share one origin).
//
// Model configuration (model_config_for): ODR nearest to the recorded rate
// (median record interval) on a log scale, accel from 12.5..1600 Hz, gyro
// from 100..2000 Hz (GYRO_BANDWIDTH rows 100/32, 200/64, 400/47, 1000/116,
// 2000/230); both ranges the smallest that hold 1.05 x the recorded peak;
// gyro watermark = the frames of `watermark_s` (default 50 ms; 1..80 frames).
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "gici/bmi088/config.hpp"
#include "gici/core/result.hpp"
#include "gici/core/time.hpp"
#include "gici/sim/sim_bmi088.hpp"

namespace gici::replay {

struct ImuRecord {
  GpsTime time;
  std::array<double, 3> accel_m_s2{};
  std::array<double, 3> gyro_rad_s{};
};

struct ImuRecording {
  std::string source;
  std::vector<ImuRecord> records;  // strictly increasing times
  double rate_hz = 0.0;            // 1 / median interval
  double peak_accel_m_s2 = 0.0;    // largest |axis|
  double peak_gyro_rad_s = 0.0;
  std::uint64_t dropped_lines = 0;  // gins CSV lines that were not samples
};

// gici IMU CSV. Errors name file:line (imu_log::read_gici_imu_csv).
Result<ImuRecording> load_gici_imu(const std::string& path);
// gins-* logger CSV + RTKLIB .tag.
Result<ImuRecording> load_gins_imu(const std::string& csv_path, const std::string& tag_path);

// The BMI088 configuration the model and driver run for a recording (above).
bmi088::Bmi088Config model_config_for(const ImuRecording& recording, double watermark_s = 0.05);

// The truth callback of the model (hold rule). Keeps a reference to the
// recording; at() allocates nothing (binary search).
class ImuReplayTruth {
 public:
  ImuReplayTruth(const ImuRecording& recording, std::int64_t offset_ns);
  [[nodiscard]] sim::ImuTruth at(std::int64_t board_ns) const noexcept;
  // Index of the record held at board_ns.
  [[nodiscard]] std::size_t index_at(std::int64_t board_ns) const noexcept;
  [[nodiscard]] std::int64_t begin_board_ns() const noexcept;
  [[nodiscard]] std::int64_t end_board_ns() const noexcept;
  [[nodiscard]] std::int64_t board_ns(const ImuRecord& r) const noexcept {
    return r.time.ns() + offset_ns_;
  }

 private:
  const ImuRecording* recording_;
  std::int64_t offset_ns_;
};

}  // namespace gici::replay
