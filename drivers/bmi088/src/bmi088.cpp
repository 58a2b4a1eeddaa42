#include "gici/bmi088/bmi088.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "gici/bmi088/registers.hpp"

namespace gici::bmi088 {

std::string_view state_name(DriverState state) noexcept {
  switch (state) {
    case DriverState::kReset:
      return "reset";
    case DriverState::kWaitForReset:
      return "wait-for-reset";
    case DriverState::kConfigure:
      return "configure";
    case DriverState::kFifoReset:
      return "fifo-reset";
    case DriverState::kRunning:
      return "running";
    case DriverState::kBackoff:
      return "backoff";
  }
  return "unknown";
}

std::string_view fault_name(Fault fault) noexcept {
  switch (fault) {
    case Fault::kNone:
      return "none";
    case Fault::kBus:
      return "bus error";
    case Fault::kChipId:
      return "wrong chip id";
    case Fault::kFifoOverflow:
      return "fifo overflow";
    case Fault::kConfigMismatch:
      return "configuration mismatch";
    case Fault::kStuckData:
      return "stuck data";
    case Fault::kFifoData:
      return "malformed fifo data";
    case Fault::kInterruptTimeout:
      return "no interrupt";
  }
  return "unknown";
}

Result<std::unique_ptr<Bmi088>> Bmi088::probe(hal::SpiDevice& accel, hal::SpiDevice& gyro,
                                              hal::InterruptLine& accel_int1,
                                              hal::InterruptLine& gyro_int3, hal::Clock& clock,
                                              const Bmi088Config& config) {
  auto values = validate(config);
  if (!values.ok())
    return values.error();
  std::unique_ptr<Bmi088> imu(
      new Bmi088(accel, gyro, accel_int1, gyro_int3, clock, config, values.value()));
  GICI_RETURN_IF_ERROR(imu->bring_up());
  return imu;
}

Bmi088::Bmi088(hal::SpiDevice& accel, hal::SpiDevice& gyro, hal::InterruptLine& accel_int1,
               hal::InterruptLine& gyro_int3, hal::Clock& clock, const Bmi088Config& config,
               const RegisterValues& values)
    : accel_(accel),
      gyro_(gyro),
      accel_int1_(accel_int1),
      gyro_int3_(gyro_int3),
      clock_(clock),
      config_(config),
      values_(values) {
  temperature_c_ = std::numeric_limits<float>::quiet_NaN();
  build_table();
}

void Bmi088::build_table() {
  const bool stream = config_.fifo_mode == FifoMode::kStream;
  const auto acc = [](AccReg r, std::uint8_t v, std::uint8_t mask = 0xFF, bool write = true) {
    return TableEntry{true, reg(r), v, mask, write};
  };
  const auto gyr = [](GyroReg r, std::uint8_t v, std::uint8_t mask = 0xFF, bool write = true) {
    return TableEntry{false, reg(r), v, mask, write};
  };
  const std::array<TableEntry, kTableSize> entries{{
      acc(AccReg::kChipId, kAccChipId, 0xFF, false),
      acc(AccReg::kPwrConf, kAccPwrConfActive),
      acc(AccReg::kPwrCtrl, kAccPwrCtrlOn),
      acc(AccReg::kConf, values_.acc_conf),
      acc(AccReg::kRange, values_.acc_range, 0x03),
      acc(AccReg::kFifoDowns, 0x80),
      acc(AccReg::kFifoWtm0, static_cast<std::uint8_t>(values_.acc_fifo_watermark_bytes & 0xFF)),
      acc(AccReg::kFifoWtm1, static_cast<std::uint8_t>(values_.acc_fifo_watermark_bytes >> 8),
          0x1F),
      acc(AccReg::kFifoConfig0, static_cast<std::uint8_t>(0x02 | (stream ? 0x01 : 0x00)), 0x03),
      acc(AccReg::kFifoConfig1, 0x50, 0x5C),  // acc_en, bit 4 set, no input
      acc(AccReg::kInt1IoCtrl, 0x0A, 0x1E),   // output, push-pull, active high
      acc(AccReg::kIntMapData, 0x01, 0x77),   // INT1: FIFO watermark
      gyr(GyroReg::kChipId, kGyroChipId, 0xFF, false),
      gyr(GyroReg::kLpm1, kGyroLpm1Normal),
      gyr(GyroReg::kRange, values_.gyro_range, 0x07),
      gyr(GyroReg::kBandwidth, values_.gyro_bandwidth, 0x0F),
      gyr(GyroReg::kIntCtrl, 0x40, 0xC0),      // FIFO interrupt on, data ready off
      gyr(GyroReg::kInt34IoConf, 0x01, 0x03),  // INT3 push-pull, active high
      gyr(GyroReg::kInt34IoMap, 0x04, 0xA5),   // INT3: FIFO
      gyr(GyroReg::kFifoWmEnable, 0x88),
      gyr(GyroReg::kFifoConfig0, static_cast<std::uint8_t>(config_.gyro_watermark_frames), 0x7F),
      gyr(GyroReg::kFifoConfig1, stream ? kGyroFifoModeStream : kGyroFifoModeFifo, 0xC0),
  }};
  table_ = entries;
  table_size_ = entries.size();
}

void Bmi088::set_state(DriverState next, std::string_view reason) {
  if (next == state_)
    return;
  GICI_LOG_INFO("bmi088 ({}, {}): {} -> {} ({})", accel_.name(), gyro_.name(), state_name(state_),
                state_name(next), reason);
  state_ = next;
  ++counters_.transitions;
}

// SpiDevice errors already name the device.
Status Bmi088::bus(Status status, bool /*accel_die*/) {
  return status;
}

Status Bmi088::read_acc(std::uint8_t r, std::span<std::uint8_t> out) {
  return bus(accel_.read_registers(r, out, kAccDummyBytes), true);
}

Status Bmi088::read_gyr(std::uint8_t r, std::span<std::uint8_t> out) {
  return bus(gyro_.read_registers(r, out, 0), false);
}

Status Bmi088::write_entry(const TableEntry& e) {
  if (e.accel) {
    GICI_RETURN_IF_ERROR(bus(accel_.write_register(e.reg, e.value), true));
    GICI_RETURN_IF_ERROR(clock_.sleep_for(kAccWriteGapNs));
    if (e.reg == reg(AccReg::kPwrConf) || e.reg == reg(AccReg::kPwrCtrl))
      GICI_RETURN_IF_ERROR(clock_.sleep_for(kAccPowerModeNs));
    return Status::success();
  }
  return bus(gyro_.write_register(e.reg, e.value), false);
}

Result<bool> Bmi088::verify_entry(const TableEntry& e) {
  std::uint8_t value = 0;
  std::span<std::uint8_t> one(&value, 1);
  GICI_RETURN_IF_ERROR(e.accel ? read_acc(e.reg, one) : read_gyr(e.reg, one));
  ++counters_.verify_reads;
  return (value & e.mask) == (e.value & e.mask);
}

Status Bmi088::bring_up() {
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
  const std::int64_t now = clock_.now();
  next_verify_ns_ = hal::deadline_after(now, config_.verify_period_ns);
  next_temperature_ns_ = now;
  set_state(DriverState::kRunning, "configured");
  return Status::success();
}

Status Bmi088::bring_up_steps() {
  set_state(DriverState::kReset, "reset sequence");
  // Power may have come up just now: both dies answer only after their boot time.
  GICI_RETURN_IF_ERROR(clock_.sleep_for(std::max(kAccBootNs, kGyroBootNs)));
  std::uint8_t scratch = 0;
  std::span<std::uint8_t> one(&scratch, 1);
  // Rising CSB1 edge: the accelerometer leaves I2C mode (its answer is void).
  GICI_RETURN_IF_ERROR(read_acc(reg(AccReg::kChipId), one));
  GICI_RETURN_IF_ERROR(
      bus(accel_.write_register(reg(AccReg::kSoftreset), kSoftResetCommand), true));
  GICI_RETURN_IF_ERROR(
      bus(gyro_.write_register(reg(GyroReg::kSoftreset), kSoftResetCommand), false));
  set_state(DriverState::kWaitForReset, "soft reset sent");
  GICI_RETURN_IF_ERROR(clock_.sleep_for(std::max(kAccBootNs, kGyroBootNs)));
  set_state(DriverState::kConfigure, "boot time over");
  GICI_RETURN_IF_ERROR(read_acc(reg(AccReg::kChipId), one));  // back to SPI after the reset
  for (std::size_t i = 0; i < table_size_; ++i) {
    const TableEntry& e = table_[i];
    if (e.write) {
      GICI_RETURN_IF_ERROR(write_entry(e));
      continue;
    }
    auto ok = verify_entry(e);
    if (!ok.ok())
      return ok.error();
    if (!ok.value()) {
      std::uint8_t id = 0;
      std::span<std::uint8_t> got(&id, 1);
      GICI_RETURN_IF_ERROR(e.accel ? read_acc(e.reg, got) : read_gyr(e.reg, got));
      ++counters_.chip_id_faults;
      return make_error(Errc::kDeviceFault, "{}: chip id 0x{:02x}, expected 0x{:02x}",
                        e.accel ? accel_.name() : gyro_.name(), id, e.value);
    }
  }
  std::uint8_t err = 0;
  GICI_RETURN_IF_ERROR(read_acc(reg(AccReg::kErrReg), std::span<std::uint8_t>(&err, 1)));
  if (err != 0) {
    return make_error(Errc::kDeviceFault, "{}: ACC_ERR_REG 0x{:02x} after configuration",
                      accel_.name(), err);
  }
  for (std::size_t i = 0; i < table_size_; ++i) {
    auto ok = verify_entry(table_[i]);
    if (!ok.ok())
      return ok.error();
    if (!ok.value()) {
      ++counters_.config_mismatches;
      return make_error(Errc::kDeviceFault,
                        "{}: register 0x{:02x} reads back wrong after writing "
                        "0x{:02x}",
                        table_[i].accel ? accel_.name() : gyro_.name(), table_[i].reg,
                        table_[i].value);
    }
  }
  set_state(DriverState::kFifoReset, "configuration read back");
  GICI_RETURN_IF_ERROR(flush_fifo(true));
  return flush_fifo(false);
}

Status Bmi088::flush_fifo(bool accel_die) {
  // Edges from before the flush belong to frames that are gone.
  if (accel_die) {
    GICI_RETURN_IF_ERROR(
        bus(accel_.write_register(reg(AccReg::kSoftreset), kAccFifoFlushCommand), true));
    (void)accel_int1_.wait_edge(0);
    acc_clock_ = FrameClock{};
    acc_history_count_ = 0;
    std::fill(same_count_.begin(), same_count_.begin() + 3, 0U);
    return Status::success();
  }
  GICI_RETURN_IF_ERROR(
      bus(gyro_.write_register(reg(GyroReg::kFifoConfig1), config_.fifo_mode == FifoMode::kStream
                                                               ? kGyroFifoModeStream
                                                               : kGyroFifoModeFifo),
          false));
  (void)gyro_int3_.wait_edge(0);
  gyro_backlog_ = false;
  gyro_clock_ = FrameClock{};
  std::fill(same_count_.begin() + 3, same_count_.end(), 0U);
  return Status::success();
}

Result<std::size_t> Bmi088::verify_all() {
  std::size_t mismatches = 0;
  std::array<bool, 2> die_gone{false, false};  // accel, gyro: wrong chip id
  for (std::size_t i = 0; i < table_size_; ++i) {
    const TableEntry& e = table_[i];
    if (die_gone[e.accel ? 0 : 1])
      continue;  // the reset rewrites it all
    auto ok = verify_entry(e);
    if (!ok.ok())
      return ok.error();
    if (ok.value())
      continue;
    ++mismatches;
    if (!e.write) {
      ++counters_.chip_id_faults;
      reset_requested_ = true;
      die_gone[e.accel ? 0 : 1] = true;
      GICI_LOG_WARN("bmi088: {} chip id register reads wrong",
                    e.accel ? accel_.name() : gyro_.name());
      continue;
    }
    ++counters_.config_mismatches;
    GICI_LOG_WARN("bmi088: {} register 0x{:02x} changed; rewriting 0x{:02x}",
                  e.accel ? accel_.name() : gyro_.name(), e.reg, e.value);
    GICI_RETURN_IF_ERROR(write_entry(e));
  }
  return mismatches;
}

void Bmi088::fault(Fault kind, std::string_view detail, bool count) {
  switch (count ? kind : Fault::kNone) {
    case Fault::kNone:
      break;
    case Fault::kBus:
      ++counters_.bus_errors;
      break;
    case Fault::kChipId:
      ++counters_.chip_id_faults;
      reset_requested_ = true;
      break;
    case Fault::kFifoOverflow:
      ++counters_.fifo_overflows;
      break;
    case Fault::kConfigMismatch:
      ++counters_.config_mismatches;
      break;
    case Fault::kStuckData:
      ++counters_.stuck_faults;
      break;
    case Fault::kFifoData:
      ++counters_.fifo_data_faults;
      break;
    case Fault::kInterruptTimeout:
      ++counters_.interrupt_timeouts;
      break;
  }
  fault_this_read_ = true;
  GICI_LOG_RATE_LIMITED(fault_log_, clock_.now(), log::Level::kWarn, "bmi088 ({}, {}): {}: {}",
                        accel_.name(), gyro_.name(), fault_name(kind), detail);
}

Result<std::size_t> Bmi088::read(std::span<ImuSample> out, std::int64_t timeout_ns) {
  if (state_ == DriverState::kBackoff) {
    const std::int64_t deadline = hal::deadline_after(clock_.now(), timeout_ns);
    GICI_RETURN_IF_ERROR(clock_.sleep_until(std::min(deadline, backoff_until_ns_)));
    if (clock_.now() < backoff_until_ns_)
      return std::size_t{0};
    set_state(DriverState::kReset, "backoff over");
  }
  if (state_ != DriverState::kRunning) {
    GICI_RETURN_IF_ERROR(bring_up());
    return std::size_t{0};
  }
  fault_this_read_ = false;
  auto n = read_running(out, timeout_ns);
  if (!n.ok())
    return n;
  if (fault_this_read_) {
    ++counters_.faulty_reads;
    ++consecutive_faults_;
    // After a fault the whole table is read back (a bus error may be the sign
    // of an upset; a wrong chip id means the die was reset or is gone).
    auto checked = verify_all();
    if (!checked.ok()) {
      ++counters_.bus_errors;
    }
    if (reset_requested_ || consecutive_faults_ >= config_.max_consecutive_faults) {
      set_state(DriverState::kReset, reset_requested_ ? "wrong chip id" : "repeated faults");
    }
  } else {
    consecutive_faults_ = 0;
  }
  return n;
}

Result<std::size_t> Bmi088::read_running(std::span<ImuSample> out, std::int64_t timeout_ns) {
  ++counters_.reads;
  // After a failed FIFO read the frames wait above the watermark and raise no
  // edge: look without waiting. A missing edge is a fault, but the FIFOs are
  // still read (polled) so that a lost edge does not stall the stream.
  auto edge = gyro_int3_.wait_edge(gyro_backlog_ ? 0 : timeout_ns);
  if (!edge.ok()) {
    if (edge.error().code() == Errc::kEndOfStream)
      return edge.error();
    if (!gyro_backlog_)
      fault(Fault::kInterruptTimeout, edge.error().message());
  }
  auto acc_edge = accel_int1_.wait_edge(0);
  if (!acc_edge.ok() && acc_edge.error().code() == Errc::kEndOfStream)
    return acc_edge.error();
  const std::int64_t now = clock_.now();
  const bool acc_ok = read_accel(acc_edge.ok(), acc_edge.ok() ? acc_edge->t_ns : 0, now);
  const bool gyro_ok = read_gyro(edge.ok(), edge.ok() ? edge->t_ns : 0, now);
  read_temperature(now);
  std::size_t produced = 0;
  if (acc_ok && gyro_ok) {
    for (std::size_t k = 0; k < gyro_batch_.sample_count; ++k) {
      if (produced == out.size()) {
        counters_.dropped_samples += gyro_batch_.sample_count - k;
        break;
      }
      const RawVector& g = gyro_batch_.samples[k];
      ImuSample& s = out[produced++];
      s.t = BoardTime::from_ns(gyro_times_[k]);
      s.accel_clipped = false;
      s.accel_m_s2 = accel_at(gyro_times_[k], &s.accel_clipped);
      s.gyro_rad_s = {g.x * values_.gyro_rad_s_per_lsb, g.y * values_.gyro_rad_s_per_lsb,
                      g.z * values_.gyro_rad_s_per_lsb};
      s.gyro_clipped = at_full_scale(g);
      s.temperature_c = temperature_c_;
    }
    counters_.samples += produced;
  } else if (gyro_ok) {
    counters_.dropped_frames += gyro_batch_.sample_count;  // no accel data to pair with
  }
  health_checks(now);
  return produced;
}

void Bmi088::stamp(FrameClock& fc, std::size_t n, bool have_edge, std::int64_t edge_ns,
                   std::int64_t period_ns, std::uint32_t watermark, std::int64_t now_ns,
                   std::int64_t* times) {
  if (n == 0)
    return;
  const auto at = [&](std::int64_t base, std::int64_t k) { return base + k * period_ns; };
  const bool can_anchor = have_edge && n >= watermark;
  const std::int64_t anchor0 = edge_ns - static_cast<std::int64_t>(watermark - 1) * period_ns;
  bool anchored = false;
  if (can_anchor) {
    if (fc.has_last) {
      const double diff = std::fabs(static_cast<double>(anchor0 - at(fc.last_ns, 1)));
      anchored = diff <= config_.anchor_tolerance_periods * static_cast<double>(period_ns);
      if (!anchored)
        ++counters_.anchor_rejects;
    } else {
      anchored = true;
    }
  }
  std::int64_t first = 0;
  if (anchored) {
    first = anchor0;
    ++counters_.anchored_batches;
  } else if (fc.has_last) {
    first = at(fc.last_ns, 1);
    ++counters_.continued_batches;
  } else {
    first = now_ns - static_cast<std::int64_t>(n - 1) * period_ns;
    ++counters_.unanchored_batches;
  }
  for (std::size_t k = 0; k < n; ++k)
    times[k] = at(first, static_cast<std::int64_t>(k));
  fc.has_last = true;
  fc.last_ns = times[n - 1];
}

void Bmi088::check_stuck(const RawVector& v, std::array<std::int16_t, 6>& last,
                         std::array<std::uint32_t, 6>& same, std::size_t base, bool& stuck) {
  const std::array<std::int16_t, 3> axes{v.x, v.y, v.z};
  bool saturated = false;
  for (std::size_t i = 0; i < 3; ++i) {
    const std::size_t j = base + i;
    same[j] = axes[i] == last[j] ? same[j] + 1 : 0;
    last[j] = axes[i];
    if (axes[i] == std::numeric_limits<std::int16_t>::max() ||
        axes[i] == std::numeric_limits<std::int16_t>::min())
      saturated = true;
  }
  // Stuck: one axis repeats while the die's other two changed during its run
  // (all three repeating together is a still input, or a replay's held record).
  for (std::size_t i = 0; i < 3 && config_.stuck_sample_limit > 0; ++i) {
    const std::size_t j = base + i;
    const std::size_t k1 = base + (i + 1) % 3;
    const std::size_t k2 = base + (i + 2) % 3;
    if (same[j] + 1 >= config_.stuck_sample_limit && same[k1] < same[j] && same[k2] < same[j])
      stuck = true;
  }
  if (saturated)
    ++counters_.saturated_samples;
}

bool Bmi088::read_accel(bool have_edge, std::int64_t edge_ns, std::int64_t now_ns) {
  std::array<std::uint8_t, 2> len{};
  Status st = read_acc(reg(AccReg::kFifoLength0), len);
  if (!st.ok()) {
    fault(Fault::kBus, st.error().message());
    return false;
  }
  const std::size_t fill = static_cast<std::size_t>(len[0]) | ((len[1] & 0x3Fu) << 8);
  if (fill > kAccFifoBytes + 2) {
    fault(Fault::kFifoData, "accel FIFO_LENGTH above the FIFO size");
    (void)flush_fifo(true);
    return false;
  }
  // The sensortime frame follows the stored frames in the same burst.
  const std::size_t burst = std::min(fill + 4, acc_buf_.size());
  st = read_acc(reg(AccReg::kFifoData), std::span<std::uint8_t>(acc_buf_.data(), burst));
  if (!st.ok()) {
    fault(Fault::kBus, st.error().message());
    return false;
  }
  const Status parsed = parse_accel_fifo(std::span<const std::uint8_t>(acc_buf_.data(), burst),
                                         acc_batch_, accel_.name());
  counters_.skip_frames += acc_batch_.skip_frames;
  counters_.skipped_frames += acc_batch_.skipped_frames;
  counters_.sensortime_frames += acc_batch_.sensortime_frames;
  counters_.config_change_frames += acc_batch_.config_change_frames;
  counters_.drop_frames += acc_batch_.drop_frames;
  counters_.truncated_frames += acc_batch_.truncated_frames;
  if (acc_batch_.sensortime_frames > 0)
    last_sensortime_ = acc_batch_.sensortime;
  if (!parsed.ok()) {
    counters_.dropped_frames += acc_batch_.sample_count;
    fault(Fault::kFifoData, parsed.error().message());
    (void)flush_fifo(true);
    return false;
  }
  if (acc_batch_.skip_frames > 0) {
    counters_.dropped_frames += acc_batch_.sample_count;
    fault(Fault::kFifoOverflow, "accel FIFO skip frame (frames lost)");
    (void)flush_fifo(true);
    return false;
  }
  // Not counted here: the table read-back after the fault counts what changed.
  if (acc_batch_.config_change_frames > 0)
    fault(Fault::kConfigMismatch, "accel FIFO config-change frame while running", false);
  counters_.accel_frames += acc_batch_.sample_count;
  stamp(acc_clock_, acc_batch_.sample_count, have_edge, edge_ns, values_.accel_period_ns,
        values_.acc_watermark_frames, now_ns, acc_times_.data());
  bool stuck = false;
  for (std::size_t k = 0; k < acc_batch_.sample_count; ++k) {
    check_stuck(acc_batch_.samples[k], last_raw_, same_count_, 0, stuck);
    acc_history_[acc_history_next_] = Stamped{acc_times_[k], acc_batch_.samples[k]};
    acc_history_next_ = (acc_history_next_ + 1) % kHistory;
    acc_history_count_ = std::min(acc_history_count_ + 1, kHistory);
  }
  if (stuck)
    fault(Fault::kStuckData, "accel axis repeats the same raw value");
  return true;
}

bool Bmi088::read_gyro(bool have_edge, std::int64_t edge_ns, std::int64_t now_ns) {
  std::uint8_t status = 0;
  // Until the FIFO is read, frames above the watermark raise no new edge.
  gyro_backlog_ = true;
  Status st = read_gyr(reg(GyroReg::kFifoStatus), std::span<std::uint8_t>(&status, 1));
  if (!st.ok()) {
    fault(Fault::kBus, st.error().message());
    return false;
  }
  const std::size_t count = status & kGyroFifoCountMask;
  if ((status & kGyroFifoOverrunBit) != 0) {
    counters_.dropped_frames += count;
    fault(Fault::kFifoOverflow, "gyro FIFO overrun");
    (void)flush_fifo(false);
    return false;
  }
  if (count > kGyroFifoFrames) {
    fault(Fault::kFifoData, "gyro FIFO frame count above the FIFO size");
    (void)flush_fifo(false);
    return false;
  }
  const std::size_t bytes = count * kGyroFrameBytes;
  st = read_gyr(reg(GyroReg::kFifoData), std::span<std::uint8_t>(gyro_buf_.data(), bytes));
  if (!st.ok()) {
    fault(Fault::kBus, st.error().message());
    return false;
  }
  gyro_backlog_ = false;
  const Status parsed = parse_gyro_fifo(std::span<const std::uint8_t>(gyro_buf_.data(), bytes),
                                        gyro_batch_, gyro_.name());
  if (!parsed.ok()) {
    fault(Fault::kFifoData, parsed.error().message());
    return false;
  }
  counters_.gyro_frames += gyro_batch_.sample_count;
  stamp(gyro_clock_, gyro_batch_.sample_count, have_edge, edge_ns, values_.gyro_period_ns,
        config_.gyro_watermark_frames, now_ns, gyro_times_.data());
  bool stuck = false;
  for (std::size_t k = 0; k < gyro_batch_.sample_count; ++k)
    check_stuck(gyro_batch_.samples[k], last_raw_, same_count_, 3, stuck);
  if (stuck)
    fault(Fault::kStuckData, "gyro axis repeats the same raw value");
  return true;
}

std::array<double, 3> Bmi088::accel_at(std::int64_t t_ns, bool* clipped) const {
  const double s = values_.accel_m_s2_per_lsb;
  if (acc_history_count_ == 0) {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    return {nan, nan, nan};
  }
  const auto entry = [&](std::size_t age) -> const Stamped& {  // 0 = newest
    return acc_history_[(acc_history_next_ + kHistory - 1 - age) % kHistory];
  };
  const auto scaled = [&](const RawVector& v) {
    *clipped = *clipped || at_full_scale(v);
    return std::array<double, 3>{v.x * s, v.y * s, v.z * s};
  };
  if (t_ns >= entry(0).t_ns) {
    // Beyond the newest sample: extrapolated from the last two over at most
    // one accel period (the gyro sample closing a batch usually lies there).
    if (acc_history_count_ < 2 || t_ns - entry(0).t_ns > values_.accel_period_ns)
      return scaled(entry(0).raw);
    const Stamped& a = entry(1);
    const Stamped& b = entry(0);
    const double f = static_cast<double>(t_ns - a.t_ns) / static_cast<double>(b.t_ns - a.t_ns);
    const auto va = scaled(a.raw);
    const auto vb = scaled(b.raw);
    return {va[0] + f * (vb[0] - va[0]), va[1] + f * (vb[1] - va[1]), va[2] + f * (vb[2] - va[2])};
  }
  for (std::size_t age = 1; age < acc_history_count_; ++age) {
    const Stamped& a = entry(age);
    if (a.t_ns <= t_ns) {
      const Stamped& b = entry(age - 1);
      const double f = static_cast<double>(t_ns - a.t_ns) / static_cast<double>(b.t_ns - a.t_ns);
      const auto va = scaled(a.raw);
      const auto vb = scaled(b.raw);
      return {va[0] + f * (vb[0] - va[0]), va[1] + f * (vb[1] - va[1]),
              va[2] + f * (vb[2] - va[2])};
    }
  }
  return scaled(entry(acc_history_count_ - 1).raw);
}

void Bmi088::read_temperature(std::int64_t now_ns) {
  if (now_ns < next_temperature_ns_)
    return;
  std::array<std::uint8_t, 2> t{};
  const Status st = read_acc(reg(AccReg::kTempMsb), t);
  if (st.ok()) {
    temperature_c_ = bmi088::temperature_c(t[0], t[1]);
    ++counters_.temperature_reads;
  } else {
    fault(Fault::kBus, st.error().message());
  }
  next_temperature_ns_ = hal::deadline_after(now_ns, config_.temperature_period_ns);
}

void Bmi088::health_checks(std::int64_t now_ns) {
  if (now_ns < next_verify_ns_ || table_size_ == 0)
    return;
  next_verify_ns_ = hal::deadline_after(now_ns, config_.verify_period_ns);
  const TableEntry& e = table_[verify_index_];
  verify_index_ = (verify_index_ + 1) % table_size_;
  auto ok = verify_entry(e);
  if (!ok.ok()) {
    fault(Fault::kBus, ok.error().message());
    return;
  }
  if (ok.value())
    return;
  // Counted, and rewritten, by the table read-back that follows a fault.
  fault(e.write ? Fault::kConfigMismatch : Fault::kChipId,
        e.write ? "a configuration register changed" : "a chip id reads wrong", false);
}

}  // namespace gici::bmi088
