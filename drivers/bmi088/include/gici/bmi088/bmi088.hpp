// Bosch BMI088 IMU driver: both dies on their own SPI chip-select, FIFO
// batches paced by the FIFO watermark interrupts, samples in SI units stamped
// on the board clock, and a self-healing state machine.
//
// Bring-up (DS 3 quick start, 4.1 power modes, 4.8 soft reset):
//   wait 30 ms (power may have just come up), accel dummy read of 0x00 (rising CSB1 edge: I2C ->
//   SPI), soft reset of both dies (0xB6), wait 30 ms (gyro boot; accel needs 1 ms), accel dummy
//   read again (the reset put it back into I2C mode), chip ids 0x1E / 0x0F,
//   ACC_PWR_CONF = 0 (active), wait 5 ms, ACC_PWR_CTRL = 4 (on), wait 5 ms,
//   the configuration table written register by register and read back,
//   ACC_ERR_REG checked, both FIFOs flushed, stale interrupt edges dropped.
//
// Reading: read() waits for the gyro FIFO watermark edge (INT3), reads the
// accel FIFO (FIFO_LENGTH, then one burst of that length plus the 4-byte
// sensortime frame into a fixed buffer) and the gyro FIFO (FIFO_STATUS, then
// one burst of count * 6 bytes), and emits one ImuSample per gyro frame with
// the accelerometer interpolated linearly to the gyro sample time (beyond the
// newest accel sample: extrapolated from the last two over at most one accel
// period, held after that; NaN before the first accel frame after a reset).
//
// Timestamp rule (per die, period T = 1/ODR, watermark W frames): the edge of
// the watermark interrupt is stamped by the interrupt line at the moment the
// W-th frame entered the FIFO, so in a batch of frames 0..n-1 read after that
// edge at t_e, frame k was sampled at t_e + (k - (W - 1)) * T ("anchored").
// Without a new edge (accel batches may miss one) frames continue the previous
// batch: t_last + (k + 1) * T ("continued"). When both exist and differ by more
// than anchor_tolerance_periods * T the edge belongs to another batch (it came
// between the edge check and the burst) and the continued times are used
// (counted in anchor_rejects). The first batch after a reset without an edge
// is placed so that its last frame is at the read time (counted unanchored).
// A sample whose gyro frame has an axis at the full-scale code is flagged
// ImuSample::gyro_clipped, one whose accel value comes from such a frame
// accel_clipped (saturated_samples counts those frames of both dies).
// A batch with a FIFO overflow is dropped (counted), the FIFO flushed, and
// timing restarts from the next edge. When no gyro edge comes within the
// timeout (counted as a fault) or the previous FIFO read failed, the FIFOs are
// read anyway and the frames continue the previous batch.
//
// Health: every verify_period_ns one register of the configuration table (chip
// ids included) is read back; after any fault the whole table is. A mismatch
// is counted and the register rewritten. Faults: bus error, wrong chip id,
// FIFO overflow, configuration mismatch, stuck data (an axis with identical
// raw values for stuck_sample_limit samples), malformed FIFO data, missing
// interrupt. max_consecutive_faults faulty reads in a row (a wrong chip id at
// once) start the reset sequence:
//
//   kReset --soft reset both dies--> kWaitForReset --30 ms--> kConfigure
//     --ids, power, table, read-back ok--> kFifoReset --flush--> kRunning
//   any step failing --> kBackoff --reset_backoff_ns--> kReset
//   kRunning --N faults in a row / wrong chip id--> kReset
//
// Every transition is logged (spdlog, info), faults as rate-limited warnings.
// No heap allocation after probe(): read() works in fixed member buffers.
// One thread (the IMU thread) calls read(); the object is not shared.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <string_view>

#include "gici/bmi088/config.hpp"
#include "gici/bmi088/fifo.hpp"
#include "gici/core/imu.hpp"
#include "gici/core/logging.hpp"
#include "gici/core/result.hpp"
#include "gici/hal/clock.hpp"
#include "gici/hal/gpio.hpp"
#include "gici/hal/spi.hpp"

namespace gici::bmi088 {

enum class DriverState : std::uint8_t {
  kReset,
  kWaitForReset,
  kConfigure,
  kFifoReset,
  kRunning,
  kBackoff,
};
[[nodiscard]] std::string_view state_name(DriverState state) noexcept;

enum class Fault : std::uint8_t {
  kNone,
  kBus,
  kChipId,
  kFifoOverflow,
  kConfigMismatch,
  kStuckData,
  kFifoData,
  kInterruptTimeout,
};
[[nodiscard]] std::string_view fault_name(Fault fault) noexcept;

struct Bmi088Counters {
  std::uint64_t reads = 0;  // read() calls that ran in kRunning
  std::uint64_t samples = 0;
  std::uint64_t accel_frames = 0;
  std::uint64_t gyro_frames = 0;
  // Faults.
  std::uint64_t bus_errors = 0;
  std::uint64_t chip_id_faults = 0;
  std::uint64_t fifo_overflows = 0;
  std::uint64_t config_mismatches = 0;
  std::uint64_t stuck_faults = 0;
  std::uint64_t fifo_data_faults = 0;
  std::uint64_t interrupt_timeouts = 0;
  std::uint64_t faulty_reads = 0;
  // FIFO frames seen.
  std::uint64_t skip_frames = 0;
  std::uint64_t skipped_frames = 0;
  std::uint64_t sensortime_frames = 0;
  std::uint64_t config_change_frames = 0;
  std::uint64_t drop_frames = 0;
  std::uint64_t truncated_frames = 0;
  // Drops and data quality.
  std::uint64_t dropped_frames = 0;     // discarded batches (overflow, bad data)
  std::uint64_t dropped_samples = 0;    // output span too short
  std::uint64_t saturated_samples = 0;  // an axis at the int16 limit
  // Time stamping.
  std::uint64_t anchored_batches = 0;
  std::uint64_t continued_batches = 0;
  std::uint64_t unanchored_batches = 0;
  std::uint64_t anchor_rejects = 0;
  // Health checks and recovery.
  std::uint64_t verify_reads = 0;
  std::uint64_t temperature_reads = 0;
  std::uint64_t resets = 0;          // bring-up sequences started
  std::uint64_t reset_failures = 0;  // of those, failed
  std::uint64_t transitions = 0;
};

class Bmi088 {
 public:
  // Samples one read() can produce (a gyro FIFO full).
  static constexpr std::size_t kMaxSamplesPerRead = kGyroFifoFrames;

  // Validates the configuration and brings both dies up. Errors: an invalid
  // configuration (kInvalidArgument), a wrong chip id or a failed read-back
  // (kDeviceFault), a bus error; each names the device and the reason.
  static Result<std::unique_ptr<Bmi088>> probe(hal::SpiDevice& accel, hal::SpiDevice& gyro,
                                               hal::InterruptLine& accel_int1,
                                               hal::InterruptLine& gyro_int3, hal::Clock& clock,
                                               const Bmi088Config& config);

  // One batch: waits at most timeout_ns for the gyro watermark edge, reads
  // both FIFOs and writes up to out.size() samples (oldest first), returning
  // how many. Faults are counted and return 0 samples; outside kRunning a call
  // runs the next recovery step instead (bring-up errors are returned).
  // Errc::kEndOfStream when the interrupt line or the clock was shut down.
  Result<std::size_t> read(std::span<ImuSample> out, std::int64_t timeout_ns);

  // Reads back the whole configuration table now; returns the mismatches.
  Result<std::size_t> verify_all();

  [[nodiscard]] DriverState state() const noexcept { return state_; }
  [[nodiscard]] const Bmi088Counters& counters() const noexcept { return counters_; }
  [[nodiscard]] const RegisterValues& register_values() const noexcept { return values_; }
  [[nodiscard]] std::uint32_t consecutive_faults() const noexcept { return consecutive_faults_; }
  [[nodiscard]] float temperature_c() const noexcept { return temperature_c_; }
  [[nodiscard]] std::uint32_t last_sensortime() const noexcept { return last_sensortime_; }

  // The configuration table entries (for tests and documentation).
  struct TableEntry {
    bool accel = true;     // die
    std::uint8_t reg = 0;  // address
    std::uint8_t value = 0;
    std::uint8_t mask = 0xFF;  // bits compared on read-back
    bool write = true;         // false: checked only (chip ids)
  };
  static constexpr std::size_t kTableSize = 22;
  [[nodiscard]] std::span<const TableEntry> table() const noexcept {
    return {table_.data(), table_size_};
  }

 private:
  struct Stamped {
    std::int64_t t_ns = 0;
    RawVector raw;
  };
  struct FrameClock {
    bool has_last = false;
    std::int64_t last_ns = 0;
  };

  Bmi088(hal::SpiDevice& accel, hal::SpiDevice& gyro, hal::InterruptLine& accel_int1,
         hal::InterruptLine& gyro_int3, hal::Clock& clock, const Bmi088Config& config,
         const RegisterValues& values);

  void build_table();
  void set_state(DriverState next, std::string_view reason);
  Status bring_up();
  Status bring_up_steps();
  Status flush_fifo(bool accel_die);
  Result<bool> verify_entry(const TableEntry& e);
  Status write_entry(const TableEntry& e);
  void fault(Fault kind, std::string_view detail, bool count = true);
  Result<std::size_t> read_running(std::span<ImuSample> out, std::int64_t timeout_ns);
  bool read_accel(bool have_edge, std::int64_t edge_ns, std::int64_t now_ns);
  bool read_gyro(bool have_edge, std::int64_t edge_ns, std::int64_t now_ns);
  void stamp(FrameClock& fc, std::size_t n, bool have_edge, std::int64_t edge_ns,
             std::int64_t period_ns, std::uint32_t watermark, std::int64_t now_ns,
             std::int64_t* times);
  void check_stuck(const RawVector& v, std::array<std::int16_t, 6>& last,
                   std::array<std::uint32_t, 6>& same, std::size_t base, bool& stuck);
  // The accelerometer at t_ns; *clipped set when a frame it used is at full scale.
  [[nodiscard]] std::array<double, 3> accel_at(std::int64_t t_ns, bool* clipped) const;
  void health_checks(std::int64_t now_ns);
  void read_temperature(std::int64_t now_ns);
  Status read_acc(std::uint8_t reg, std::span<std::uint8_t> out);
  Status read_gyr(std::uint8_t reg, std::span<std::uint8_t> out);
  Status bus(Status status, bool accel_die);

  hal::SpiDevice& accel_;
  hal::SpiDevice& gyro_;
  hal::InterruptLine& accel_int1_;
  hal::InterruptLine& gyro_int3_;
  hal::Clock& clock_;
  const Bmi088Config config_;
  const RegisterValues values_;

  DriverState state_ = DriverState::kReset;
  Bmi088Counters counters_;
  std::uint32_t consecutive_faults_ = 0;
  bool fault_this_read_ = false;
  bool reset_requested_ = false;
  bool gyro_backlog_ = false;  // frames may wait in the gyro FIFO without an edge
  std::int64_t backoff_until_ns_ = 0;
  std::int64_t next_verify_ns_ = 0;
  std::int64_t next_temperature_ns_ = 0;
  std::size_t verify_index_ = 0;
  float temperature_c_ = 0.0F;
  std::uint32_t last_sensortime_ = 0;

  std::array<TableEntry, kTableSize> table_{};
  std::size_t table_size_ = 0;

  // Burst buffers (one dummy byte ahead of the accel data is not stored: the
  // HAL sends it in the address phase).
  std::array<std::uint8_t, kAccBurstBytes> acc_buf_{};
  std::array<std::uint8_t, kGyroFifoFrames * kGyroFrameBytes> gyro_buf_{};
  AccelFifoBatch acc_batch_;
  GyroFifoBatch gyro_batch_;
  std::array<std::int64_t, kAccMaxFrames> acc_times_{};
  std::array<std::int64_t, kGyroFifoFrames> gyro_times_{};
  FrameClock acc_clock_;
  FrameClock gyro_clock_;
  // Newest accel samples, a ring (for interpolation to gyro times).
  static constexpr std::size_t kHistory = 256;
  std::array<Stamped, kHistory> acc_history_{};
  std::size_t acc_history_count_ = 0;
  std::size_t acc_history_next_ = 0;
  // Stuck-data detection: last raw value and repeat count per axis (accel 0..2, gyro 3..5).
  std::array<std::int16_t, 6> last_raw_{};
  std::array<std::uint32_t, 6> same_count_{};
  log::RateLimitedLog fault_log_{1'000'000'000};
};

}  // namespace gici::bmi088
