#include "gici/mt9v034/mt9v034.hpp"

#include <algorithm>

#include "gici/mt9v034/registers.hpp"

namespace gici::mt9v034 {

std::string_view state_name(DriverState state) noexcept {
  switch (state) {
    case DriverState::kReset:
      return "reset";
    case DriverState::kWaitForReset:
      return "wait-for-reset";
    case DriverState::kConfigure:
      return "configure";
    case DriverState::kRunning:
      return "running";
    case DriverState::kBackoff:
      return "backoff";
  }
  return "unknown";
}

Result<std::unique_ptr<Mt9v034>> Mt9v034::probe(hal::I2cDevice& i2c, hal::Clock& clock,
                                                const Mt9v034Config& config) {
  const Status valid = validate(config);
  if (!valid.ok())
    return valid.error().with_context(i2c.name());
  std::unique_ptr<Mt9v034> sensor(new Mt9v034(i2c, clock, config));
  GICI_RETURN_IF_ERROR(sensor->bring_up());
  return sensor;
}

Mt9v034::Mt9v034(hal::I2cDevice& i2c, hal::Clock& clock, const Mt9v034Config& config)
    : i2c_(i2c), clock_(clock), config_(config), timing_(mt9v034::frame_timing(config)) {
  build_table();
}

std::uint16_t Mt9v034::chip_control_value() const noexcept {
  const std::uint16_t mode =
      config_.mode == OperatingMode::kSnapshot ? kChipControlSnapshot : kChipControlMaster;
  return static_cast<std::uint16_t>((mode << kChipControlModeShift) | kChipControlParallelOut |
                                    kChipControlSimultaneous | kChipControlReserved9);
}

void Mt9v034::build_table() {
  const auto w = [](Reg r, std::uint16_t v, std::uint16_t mask = 0xFFFF) {
    return TableEntry{reg(r), v, mask, true};
  };
  const auto aec_agc = static_cast<std::uint16_t>((config_.auto_exposure ? kAecEnableA : 0) |
                                                  (config_.auto_gain ? kAgcEnableA : 0));
  const std::array<TableEntry, kTableSize> entries{{
      TableEntry{reg(Reg::kChipVersion), kChipVersion, 0xFFFF, false},
      TableEntry{reg(Reg::kReset), 0, kResetSoft, false},  // not held in reset
      w(Reg::kColumnStart, config_.column_start, 0x03FF),
      w(Reg::kRowStart, config_.row_start, 0x01FF),
      w(Reg::kWindowHeight, config_.height_px, 0x01FF),
      w(Reg::kWindowWidth, config_.width_px, 0x03FF),
      w(Reg::kHorizontalBlanking, config_.hblank_px, 0x03FF),
      w(Reg::kVerticalBlanking, config_.vblank_rows, 0x7FFF),
      w(Reg::kChipControl, chip_control_value(), 0x819F),
      w(Reg::kCoarseShutterWidth, config_.coarse_shutter_rows, 0x7FFF),
      w(Reg::kFineShutterWidth, config_.fine_shutter_px, 0x07FF),
      w(Reg::kAnalogGain, config_.analog_gain_x16, 0x007F),
      w(Reg::kAecAgcEnable, aec_agc, 0x0003),
  }};
  table_ = entries;
  table_size_ = entries.size();
}

Mt9v034::TableEntry* Mt9v034::entry(std::uint8_t r) noexcept {
  for (std::size_t i = 0; i < table_size_; ++i) {
    if (table_[i].reg == r)
      return &table_[i];
  }
  return nullptr;
}

void Mt9v034::set_state(DriverState next, std::string_view reason) {
  if (next == state_)
    return;
  GICI_LOG_INFO("mt9v034 ({}): {} -> {} ({})", i2c_.name(), state_name(state_), state_name(next),
                reason);
  state_ = next;
  ++counters_.transitions;
}

Result<std::uint16_t> Mt9v034::read(std::uint8_t r) {
  ++counters_.register_reads;
  auto value = i2c_.read_register16(r);
  if (!value.ok())
    ++counters_.bus_errors;
  return value;
}

Status Mt9v034::write(std::uint8_t r, std::uint16_t value) {
  ++counters_.register_writes;
  Status status = i2c_.write_register16(r, value);
  if (!status.ok())
    ++counters_.bus_errors;
  return status;
}

Status Mt9v034::bring_up() {
  ++counters_.resets;
  const Status status = bring_up_steps();
  if (!status.ok()) {
    ++counters_.reset_failures;
    backoff_until_ns_ = hal::deadline_after(clock_.now(), config_.reset_backoff_ns);
    set_state(DriverState::kBackoff, status.error().message());
    return status;
  }
  consecutive_faults_ = 0;
  reset_requested_ = false;
  next_verify_ns_ = hal::deadline_after(clock_.now(), config_.verify_period_ns);
  set_state(DriverState::kRunning, "configured");
  return Status::success();
}

Status Mt9v034::bring_up_steps() {
  set_state(DriverState::kReset, "reset sequence");
  auto id = read(reg(Reg::kChipVersion));
  if (!id.ok())
    return id.error();
  if (*id != kChipVersion) {
    ++counters_.chip_id_faults;
    return make_error(Errc::kDeviceFault, "{}: MT9V034 chip version 0x{:04x}, expected 0x{:04x}",
                      i2c_.name(), *id, kChipVersion);
  }
  GICI_RETURN_IF_ERROR(write(reg(Reg::kReset), kResetSoft));
  GICI_RETURN_IF_ERROR(write(reg(Reg::kReset), 0));
  set_state(DriverState::kWaitForReset, "soft reset sent");
  GICI_RETURN_IF_ERROR(clock_.sleep_for(kResetWaitNs));
  set_state(DriverState::kConfigure, "reset over");
  for (std::size_t i = 0; i < table_size_; ++i) {
    if (table_[i].write)
      GICI_RETURN_IF_ERROR(write(table_[i].reg, table_[i].value));
  }
  for (std::size_t i = 0; i < table_size_; ++i) {
    const TableEntry& e = table_[i];
    auto value = read(e.reg);
    if (!value.ok())
      return value.error();
    ++counters_.verify_reads;
    if ((*value & e.mask) == (e.value & e.mask))
      continue;
    if (e.reg == reg(Reg::kChipVersion)) {
      ++counters_.chip_id_faults;
      return make_error(Errc::kDeviceFault,
                        "{}: MT9V034 chip version 0x{:04x} on read-back, expected 0x{:04x}",
                        i2c_.name(), *value, kChipVersion);
    }
    ++counters_.config_mismatches;
    return make_error(Errc::kDeviceFault,
                      "{}: MT9V034 register 0x{:02x} reads back 0x{:04x} after writing 0x{:04x} "
                      "(mask 0x{:04x})",
                      i2c_.name(), e.reg, *value, e.value, e.mask);
  }
  timing_ = mt9v034::frame_timing(config_);
  return Status::success();
}

void Mt9v034::fault(std::string_view what, const Status& detail) {
  GICI_LOG_RATE_LIMITED(fault_log_, clock_.now(), log::Level::kWarn, "mt9v034 ({}): {}: {}",
                        i2c_.name(), what, detail.ok() ? "" : detail.error().message());
}

Status Mt9v034::service() {
  if (state_ == DriverState::kBackoff) {
    if (clock_.now() < backoff_until_ns_)
      return Status::success();
    set_state(DriverState::kReset, "backoff over");
  }
  if (state_ != DriverState::kRunning)
    return bring_up();
  const std::int64_t now = clock_.now();
  if (now < next_verify_ns_)
    return Status::success();
  next_verify_ns_ = hal::deadline_after(now, config_.verify_period_ns);
  const TableEntry& e = table_[verify_index_];
  verify_index_ = (verify_index_ + 1) % table_size_;
  bool faulty = false;
  auto value = read(e.reg);
  if (!value.ok()) {
    faulty = true;
    fault("bus error", value.error());
  } else {
    ++counters_.verify_reads;
    if ((*value & e.mask) != (e.value & e.mask)) {
      faulty = true;
      if (!e.write) {
        ++counters_.chip_id_faults;
        reset_requested_ = true;
        fault("register check",
              make_error(Errc::kDeviceFault, "register 0x{:02x} reads 0x{:04x}, expected 0x{:04x}",
                         e.reg, *value, e.value));
      } else {
        ++counters_.config_mismatches;
        fault("configuration mismatch",
              make_error(Errc::kDeviceFault, "register 0x{:02x} reads 0x{:04x}; rewriting 0x{:04x}",
                         e.reg, *value, e.value));
        (void)write(e.reg, e.value);
      }
    }
  }
  if (!faulty) {
    consecutive_faults_ = 0;
    return Status::success();
  }
  ++counters_.faulty_checks;
  ++consecutive_faults_;
  if (reset_requested_ || consecutive_faults_ >= config_.max_consecutive_faults) {
    set_state(DriverState::kReset, reset_requested_ ? "register check" : "repeated faults");
  }
  return Status::success();
}

Result<std::size_t> Mt9v034::verify_all() {
  std::size_t mismatches = 0;
  for (std::size_t i = 0; i < table_size_; ++i) {
    const TableEntry& e = table_[i];
    auto value = read(e.reg);
    if (!value.ok())
      return value.error();
    ++counters_.verify_reads;
    if ((*value & e.mask) == (e.value & e.mask))
      continue;
    ++mismatches;
    if (!e.write) {
      ++counters_.chip_id_faults;
      reset_requested_ = true;
      continue;
    }
    ++counters_.config_mismatches;
    GICI_RETURN_IF_ERROR(write(e.reg, e.value));
  }
  if (reset_requested_ && state_ == DriverState::kRunning)
    set_state(DriverState::kReset, "register check");
  return mismatches;
}

Status Mt9v034::write_checked(std::uint8_t r, std::uint16_t value) {
  TableEntry* e = entry(r);
  if (e == nullptr) {
    return make_error(Errc::kInvalidArgument, "{}: register 0x{:02x} is not in the table",
                      i2c_.name(), r);
  }
  if (state_ != DriverState::kRunning) {
    return make_error(Errc::kDeviceFault, "{}: MT9V034 is in state {}, not running", i2c_.name(),
                      state_name(state_));
  }
  GICI_RETURN_IF_ERROR(write(r, value));
  auto back = read(r);
  if (!back.ok())
    return back.error();
  ++counters_.verify_reads;
  e->value = value;  // the sensor is expected to hold it from now on
  if ((*back & e->mask) != (value & e->mask)) {
    ++counters_.config_mismatches;
    return make_error(Errc::kDeviceFault,
                      "{}: MT9V034 register 0x{:02x} reads back 0x{:04x} after writing 0x{:04x}",
                      i2c_.name(), r, *back, value);
  }
  return Status::success();
}

Status Mt9v034::set_exposure(std::uint16_t coarse_rows, std::uint16_t fine_px) {
  Mt9v034Config next = config_;
  next.coarse_shutter_rows = coarse_rows;
  next.fine_shutter_px = fine_px;
  const Status valid = validate(next);
  if (!valid.ok())
    return valid.error().with_context(i2c_.name());
  // The timing follows each register as soon as it is confirmed, so a failure
  // of the second write leaves the timing of what the sensor holds.
  GICI_RETURN_IF_ERROR(write_checked(reg(Reg::kCoarseShutterWidth), coarse_rows));
  config_.coarse_shutter_rows = coarse_rows;
  timing_ = mt9v034::frame_timing(config_);
  GICI_RETURN_IF_ERROR(write_checked(reg(Reg::kFineShutterWidth), fine_px));
  config_ = next;
  timing_ = mt9v034::frame_timing(config_);
  ++counters_.exposure_changes;
  return Status::success();
}

Status Mt9v034::set_analog_gain(std::uint16_t gain_x16) {
  Mt9v034Config next = config_;
  next.analog_gain_x16 = gain_x16;
  const Status valid = validate(next);
  if (!valid.ok())
    return valid.error().with_context(i2c_.name());
  GICI_RETURN_IF_ERROR(write_checked(reg(Reg::kAnalogGain), gain_x16));
  config_ = next;
  ++counters_.gain_changes;
  return Status::success();
}

Status Mt9v034::set_mode(OperatingMode mode) {
  const OperatingMode before = config_.mode;
  config_.mode = mode;
  const Status status = write_checked(reg(Reg::kChipControl), chip_control_value());
  if (!status.ok()) {
    config_.mode = before;
    return status;
  }
  ++counters_.mode_changes;
  return Status::success();
}

}  // namespace gici::mt9v034
