// Onsemi MT9V034 camera sensor: I2C control (the pixels come through the
// capture interface, hal::CameraSource).
//
// Bring-up (data sheet "Reset", "Register List and Default Values"):
//   read CHIP_VERSION (0x1324, else an error naming the device and the value
//   read), RESET = 1 then 0 (soft reset of the digital logic: every register
//   back to its default), wait 1 ms, the configuration table written register
//   by register, then the whole table read back and compared under its masks.
//
// State machine:
//   kReset --soft reset--> kWaitForReset --1 ms--> kConfigure --table written
//   and read back--> kRunning
//   any step failing --> kBackoff --reset_backoff_ns--> kReset
//   kRunning --max_consecutive_faults faulty checks in a row, or a wrong chip
//   version--> kReset
//
// Health: service() (called by the camera thread after each frame) reads back
// one table register every verify_period_ns (chip version included). A bus
// error or a mismatch is a fault; a mismatch is counted and the register
// rewritten. Outside kRunning, service() runs the next recovery step (it does
// not wait: in kBackoff it returns at once until the backoff is over).
//
// Exposure, gain and mode changes write the register, read it back and
// update the table, so health checks expect the new value. frame_timing()
// follows them: the camera stage converts frame stamps to exposure-mid times
// with it (timing.hpp). Not thread-safe: one thread (the camera thread) owns
// the object. No heap allocation after probe() except on error paths
// (messages).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <string_view>

#include "gici/core/logging.hpp"
#include "gici/core/result.hpp"
#include "gici/hal/clock.hpp"
#include "gici/hal/i2c.hpp"
#include "gici/mt9v034/timing.hpp"

namespace gici::mt9v034 {

enum class DriverState : std::uint8_t { kReset, kWaitForReset, kConfigure, kRunning, kBackoff };
[[nodiscard]] std::string_view state_name(DriverState state) noexcept;

struct Mt9v034Counters {
  std::uint64_t register_reads = 0;
  std::uint64_t register_writes = 0;
  std::uint64_t bus_errors = 0;
  std::uint64_t chip_id_faults = 0;
  std::uint64_t config_mismatches = 0;  // read-backs that differed (then rewritten)
  std::uint64_t verify_reads = 0;
  std::uint64_t faulty_checks = 0;
  std::uint64_t resets = 0;          // bring-up sequences started
  std::uint64_t reset_failures = 0;  // of those, failed
  std::uint64_t transitions = 0;
  std::uint64_t exposure_changes = 0;
  std::uint64_t gain_changes = 0;
  std::uint64_t mode_changes = 0;
};

class Mt9v034 {
 public:
  struct TableEntry {
    std::uint8_t reg = 0;
    std::uint16_t value = 0;
    std::uint16_t mask = 0xFFFF;  // bits compared on read-back
    bool write = true;            // false: checked only (chip version)
  };
  static constexpr std::size_t kTableSize = 13;
  // The soft reset needs a few master clocks; the wait is generous.
  static constexpr std::int64_t kResetWaitNs = 1'000'000;

  // Validates the configuration and brings the sensor up. Errors: an invalid
  // configuration (kInvalidArgument), a wrong chip version or a failed
  // read-back (kDeviceFault), a bus error (kIo); each names the device.
  static Result<std::unique_ptr<Mt9v034>> probe(hal::I2cDevice& i2c, hal::Clock& clock,
                                                const Mt9v034Config& config);

  // Health check / recovery step (see above). Bring-up errors are returned
  // (and counted); faults while running are counted, not returned.
  Status service();
  // Reads back the whole table now (rewriting mismatches); returns how many differed.
  Result<std::size_t> verify_all();

  // Coarse rows (and fine pixel clocks) of integration; ranges as in validate().
  Status set_exposure(std::uint16_t coarse_rows, std::uint16_t fine_px = 0);
  // Analog gain, 16..64 (1x..4x).
  Status set_analog_gain(std::uint16_t gain_x16);
  Status set_mode(OperatingMode mode);

  [[nodiscard]] const FrameTiming& frame_timing() const noexcept { return timing_; }
  [[nodiscard]] DriverState state() const noexcept { return state_; }
  [[nodiscard]] const Mt9v034Counters& counters() const noexcept { return counters_; }
  [[nodiscard]] const Mt9v034Config& config() const noexcept { return config_; }
  [[nodiscard]] std::uint32_t consecutive_faults() const noexcept { return consecutive_faults_; }
  [[nodiscard]] std::span<const TableEntry> table() const noexcept {
    return {table_.data(), table_size_};
  }

 private:
  Mt9v034(hal::I2cDevice& i2c, hal::Clock& clock, const Mt9v034Config& config);

  void build_table();
  void set_state(DriverState next, std::string_view reason);
  Status bring_up();
  Status bring_up_steps();
  Result<std::uint16_t> read(std::uint8_t r);
  Status write(std::uint8_t r, std::uint16_t value);
  // Writes `value` to the table entry of `r`, reads it back, updates the table.
  Status write_checked(std::uint8_t r, std::uint16_t value);
  TableEntry* entry(std::uint8_t r) noexcept;
  void fault(std::string_view what, const Status& detail);
  [[nodiscard]] std::uint16_t chip_control_value() const noexcept;

  hal::I2cDevice& i2c_;
  hal::Clock& clock_;
  Mt9v034Config config_;
  FrameTiming timing_;

  DriverState state_ = DriverState::kReset;
  Mt9v034Counters counters_;
  std::uint32_t consecutive_faults_ = 0;
  bool reset_requested_ = false;
  std::int64_t backoff_until_ns_ = 0;
  std::int64_t next_verify_ns_ = 0;
  std::size_t verify_index_ = 0;

  std::array<TableEntry, kTableSize> table_{};
  std::size_t table_size_ = 0;
  log::RateLimitedLog fault_log_{1'000'000'000};
};

}  // namespace gici::mt9v034
