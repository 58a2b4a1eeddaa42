#include "gici/sim/sim_bmi088.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace gici::sim {
namespace {

constexpr double kG0 = 9.80665;
constexpr double kPi = 3.14159265358979323846;
constexpr std::int64_t kAccBootNs = 1'000'000;
constexpr std::int64_t kGyroBootNs = 30'000'000;
constexpr std::int64_t kTempUpdateNs = 1'280'000'000;
constexpr std::size_t kAccFifoCapacity = 1024;
constexpr std::size_t kGyroFifoCapacity = 100 * 6;

// Accelerometer registers.
constexpr std::uint8_t kAccChipIdReg = 0x00, kAccErr = 0x02, kAccStatus = 0x03, kAccData = 0x12,
                       kAccSensortime = 0x18, kAccIntStat1 = 0x1D, kAccTempMsb = 0x22,
                       kAccTempLsb = 0x23, kAccFifoLen0 = 0x24, kAccFifoLen1 = 0x25,
                       kAccFifoData = 0x26, kAccConf = 0x40, kAccRange = 0x41, kAccFifoWtm0 = 0x46,
                       kAccFifoWtm1 = 0x47, kAccFifoCfg0 = 0x48, kAccFifoCfg1 = 0x49,
                       kAccInt1Io = 0x53, kAccIntMap = 0x58, kAccPwrConf = 0x7C, kAccPwrCtrl = 0x7D,
                       kAccSoftreset = 0x7E;
// Gyroscope registers.
constexpr std::uint8_t kGyroChipIdReg = 0x00, kGyroData = 0x02, kGyroIntStat1 = 0x0A,
                       kGyroFifoStatus = 0x0E, kGyroRange = 0x0F, kGyroBw = 0x10, kGyroLpm1 = 0x11,
                       kGyroSoftreset = 0x14, kGyroIntCtrl = 0x15, kGyroIoConf = 0x16,
                       kGyroIoMap = 0x18, kGyroFifoWmEn = 0x1E, kGyroFifoCfg0 = 0x3D,
                       kGyroFifoCfg1 = 0x3E, kGyroFifoData = 0x3F;

constexpr std::array<std::int64_t, 8> kGyroPeriodNs{500'000,   500'000,    1'000'000, 2'500'000,
                                                    5'000'000, 10'000'000, 5'000'000, 10'000'000};

bool writable(Bmi088Die die, std::uint8_t reg) {
  if (die == Bmi088Die::kAccel) {
    switch (reg) {
      case 0x40:
      case 0x41:
      case 0x45:
      case 0x46:
      case 0x47:
      case 0x48:
      case 0x49:  // NOLINT
      case 0x53:
      case 0x54:
      case 0x58:
      case 0x6D:
      case 0x7C:
      case 0x7D:
      case 0x7E:  // NOLINT
        return true;
      default:
        return false;
    }
  }
  switch (reg) {
    case 0x0F:
    case 0x10:
    case 0x11:
    case 0x14:
    case 0x15:
    case 0x16:  // NOLINT
    case 0x18:
    case 0x1E:
    case 0x34:
    case 0x3C:
    case 0x3D:
    case 0x3E:  // NOLINT
      return true;
    default:
      return false;
  }
}

std::int16_t to_raw(double value, double lsb) {
  const double counts = std::nearbyint(value / lsb);
  return static_cast<std::int16_t>(std::clamp(counts, -32768.0, 32767.0));
}

// Length of the accelerometer FIFO frame with this header (stored frames only).
std::size_t acc_frame_size(std::uint8_t header) {
  return (header & 0xFCu) == 0x84 ? 7 : 2;
}

}  // namespace

struct SimBmi088::DieState {
  Bmi088Die die = Bmi088Die::kAccel;
  std::array<std::uint8_t, 128> regs{};
  std::int64_t power_on_ns = 0;
  std::int64_t boot_until_ns = 0;
  bool spi_mode = true;
  std::int64_t next_sample_ns = hal::kWaitForever;
  std::array<std::int16_t, 3> last_raw{};
  // FIFO bytes, oldest first.
  std::array<std::uint8_t, kAccFifoCapacity> fifo{};
  std::size_t fifo_size = 0;
  std::uint32_t pending_skip = 0;  // accel: frames lost since the last skip frame
  bool overrun = false;            // gyro FIFO_STATUS bit 7
  // The FIFO burst in progress.
  std::size_t burst_offset = 0;
  bool burst_active = false;
  std::uint32_t burst_sensortime = 0;
  // Faults.
  int chip_id_override = -1;
  int stuck_axis = -1;
  bool stuck_captured = false;
  int window_axis = -1;  // set_stuck_axis_window
  std::int64_t window_begin_ns = 0;
  std::int64_t window_end_ns = 0;
  std::array<std::int16_t, 3> held{};
  std::uint32_t fail_count = 0;
  std::uint32_t corrupt_count = 0;
  std::uint8_t corrupt_mask = 0;
  bool answering = true;
  // Counters.
  std::uint64_t samples = 0;
  std::uint64_t lost = 0;
  std::uint64_t soft_resets = 0;
};

class SimBmi088::DieModel final : public SpiRegisterModel {
 public:
  DieModel(SimBmi088& owner, Bmi088Die die) : owner_(owner), die_(die) {}
  Status on_transfer(std::span<const std::uint8_t> tx, std::span<std::uint8_t> rx) override {
    return owner_.on_transfer(die_, tx, rx);
  }

 private:
  SimBmi088& owner_;
  const Bmi088Die die_;
};

SimBmi088::SimBmi088(SimClock& clock, ImuTruthSource truth, const SimBmi088Config& config)
    : clock_(clock),
      truth_(std::move(truth)),
      config_(config),
      acc_(std::make_unique<DieState>()),
      gyro_(std::make_unique<DieState>()),
      rng_(config.seed) {
  acc_->die = Bmi088Die::kAccel;
  gyro_->die = Bmi088Die::kGyro;
  acc_model_ = std::make_shared<DieModel>(*this, Bmi088Die::kAccel);
  gyro_model_ = std::make_shared<DieModel>(*this, Bmi088Die::kGyro);
  accel_int1_ = std::make_unique<SimInterruptLine>(
      "imu_accel_int1", clock_,
      [this](std::int64_t now) { return catch_up(Bmi088Die::kAccel, now); });
  gyro_int3_ = std::make_unique<SimInterruptLine>(
      "imu_gyro_int3", clock_,
      [this](std::int64_t now) { return catch_up(Bmi088Die::kGyro, now); });
  const std::int64_t now = clock_.now();
  std::lock_guard lock(mutex_);
  reset_die_locked(*acc_, now);
  reset_die_locked(*gyro_, now);
  acc_->soft_resets = gyro_->soft_resets = 0;
}

SimBmi088::~SimBmi088() = default;

std::shared_ptr<SpiRegisterModel> SimBmi088::accel_model() const {
  return acc_model_;
}
std::shared_ptr<SpiRegisterModel> SimBmi088::gyro_model() const {
  return gyro_model_;
}

void SimBmi088::set_truth(ImuTruthSource truth) {
  std::lock_guard lock(mutex_);
  truth_ = std::move(truth);
}

void SimBmi088::reset_die_locked(DieState& d, std::int64_t now_ns) {
  d.regs.fill(0);
  d.fifo_size = 0;
  d.pending_skip = 0;
  d.overrun = false;
  d.burst_active = false;
  d.last_raw = {};
  d.stuck_captured = false;
  d.power_on_ns = now_ns;
  ++d.soft_resets;
  if (d.die == Bmi088Die::kAccel) {
    d.regs[kAccChipIdReg] = 0x1E;
    d.regs[kAccConf] = 0xA8;
    d.regs[kAccRange] = 0x01;
    d.regs[0x45] = 0x80;  // FIFO_DOWNS
    d.regs[kAccFifoWtm0] = 0x00;
    d.regs[kAccFifoWtm1] = 0x02;
    d.regs[kAccFifoCfg0] = 0x02;
    d.regs[kAccFifoCfg1] = 0x10;
    d.regs[kAccPwrConf] = 0x03;
    d.regs[kAccPwrCtrl] = 0x00;
    d.regs[kAccTempMsb] = 0x80;
    d.boot_until_ns = now_ns + kAccBootNs;
    d.spi_mode = false;
  } else {
    d.regs[kGyroChipIdReg] = 0x0F;
    d.regs[kGyroRange] = 0x00;
    d.regs[kGyroBw] = 0x80;
    d.regs[kGyroLpm1] = 0x00;
    d.regs[kGyroIoConf] = 0x0F;
    d.regs[kGyroFifoWmEn] = 0x08;
    d.boot_until_ns = now_ns + kGyroBootNs;
    d.spi_mode = true;
  }
  regrid_locked(d, now_ns);
}

bool SimBmi088::sampling_locked(const DieState& d) const {
  if (d.die == Bmi088Die::kAccel) {
    const std::uint8_t conf = d.regs[kAccConf];
    const unsigned odr = conf & 0x0Fu;
    const unsigned bwp = conf >> 4;
    return d.regs[kAccPwrCtrl] == 0x04 && d.regs[kAccPwrConf] == 0x00 && odr >= 5 && odr <= 12 &&
           bwp >= 8 && bwp <= 10;
  }
  return d.regs[kGyroLpm1] == 0x00;
}

std::int64_t SimBmi088::period_locked(const DieState& d) const {
  if (d.die == Bmi088Die::kAccel) {
    const unsigned odr = std::clamp(d.regs[kAccConf] & 0x0Fu, 5u, 12u);
    return std::int64_t{625'000} << (12 - odr);
  }
  return kGyroPeriodNs[d.regs[kGyroBw] & 0x07u];
}

void SimBmi088::regrid_locked(DieState& d, std::int64_t now_ns) {
  d.next_sample_ns =
      sampling_locked(d) ? std::max(now_ns, d.boot_until_ns) + period_locked(d) : hal::kWaitForever;
}

std::int64_t SimBmi088::catch_up(Bmi088Die die, std::int64_t now_ns) {
  std::lock_guard lock(mutex_);
  catch_up_locked(now_ns);
  const DieState& d = die == Bmi088Die::kAccel ? *acc_ : *gyro_;
  return d.answering ? d.next_sample_ns : hal::kWaitForever;
}

void SimBmi088::catch_up_locked(std::int64_t now_ns) {
  while (acc_->next_sample_ns <= now_ns) {
    sample_accel_locked(acc_->next_sample_ns);
    acc_->next_sample_ns += period_locked(*acc_);
  }
  while (gyro_->next_sample_ns <= now_ns) {
    sample_gyro_locked(gyro_->next_sample_ns);
    gyro_->next_sample_ns += period_locked(*gyro_);
  }
}

namespace {
void apply_stuck(std::array<std::int16_t, 3>& raw, int axis, bool& captured,
                 std::array<std::int16_t, 3>& held, const std::array<std::int16_t, 3>& last) {
  if (axis < 0 || axis > 2)
    return;
  if (!captured) {
    held = last;
    captured = true;
  }
  raw[static_cast<std::size_t>(axis)] = held[static_cast<std::size_t>(axis)];
}
// The axis held at t_ns (set_stuck_axis, else the window's), -1: none. A
// window's hold is released (captured again next time) outside it.
int stuck_axis_at(int axis, bool& captured, int window_axis, std::int64_t begin_ns,
                  std::int64_t end_ns, std::int64_t t_ns) {
  if (axis >= 0 || window_axis < 0)
    return axis;
  if (t_ns >= begin_ns && t_ns < end_ns)
    return window_axis;
  captured = false;
  return -1;
}
}  // namespace

void SimBmi088::sample_accel_locked(std::int64_t t_ns) {
  DieState& d = *acc_;
  const ImuTruth truth = truth_ ? truth_(t_ns) : ImuTruth{};
  const double lsb = 1.5 * std::ldexp(1.0, (d.regs[kAccRange] & 0x03) + 1) * kG0 / 32768.0;
  std::array<std::int16_t, 3> raw{};
  for (std::size_t i = 0; i < 3; ++i) {
    double a = truth.specific_force_m_s2[i];
    if (config_.accel_noise_m_s2 > 0.0)
      a += config_.accel_noise_m_s2 * normal_(rng_);
    raw[i] = to_raw(a, lsb);
  }
  apply_stuck(raw,
              stuck_axis_at(d.stuck_axis, d.stuck_captured, d.window_axis, d.window_begin_ns,
                            d.window_end_ns, t_ns),
              d.stuck_captured, d.held, d.last_raw);
  d.last_raw = raw;
  ++d.samples;
  std::array<std::uint8_t, 7> frame{0x84};
  for (std::size_t i = 0; i < 3; ++i) {
    const auto u = static_cast<std::uint16_t>(raw[i]);
    frame[1 + 2 * i] = d.regs[kAccData + 2 * i] = static_cast<std::uint8_t>(u & 0xFFu);
    frame[2 + 2 * i] = d.regs[kAccData + 2 * i + 1] = static_cast<std::uint8_t>(u >> 8);
  }
  d.regs[kAccStatus] |= 0x80;
  d.regs[kAccIntStat1] |= 0x80;
  const bool int1_out = d.answering && (d.regs[kAccInt1Io] & 0x0A) == 0x0A;  // enabled, high
  if ((d.regs[kAccFifoCfg1] & 0x40) != 0)
    push_accel_frame_locked(frame.data(), frame.size(), t_ns);
  if (int1_out && (d.regs[kAccIntMap] & 0x04) != 0)
    accel_int1_->record_edge(t_ns);
}

void SimBmi088::push_accel_frame_locked(const std::uint8_t* frame, std::size_t size,
                                        std::int64_t t_ns) {
  DieState& d = *acc_;
  const std::size_t before = d.fifo_size;
  const bool stream = (d.regs[kAccFifoCfg0] & 0x01) != 0;
  if (d.fifo_size + size > kAccFifoCapacity) {
    if (!stream) {
      ++d.pending_skip;
      ++d.lost;
      return;
    }
    while (d.fifo_size + size > kAccFifoCapacity && d.fifo_size > 0) {
      const std::size_t n = std::min(acc_frame_size(d.fifo[0]), d.fifo_size);
      if (d.fifo[0] != 0x48) {
        ++d.pending_skip;
        ++d.lost;
      }
      std::memmove(d.fifo.data(), d.fifo.data() + n, d.fifo_size - n);
      d.fifo_size -= n;
    }
  }
  std::memcpy(d.fifo.data() + d.fifo_size, frame, size);
  d.fifo_size += size;
  const std::size_t wtm = d.regs[kAccFifoWtm0] | ((d.regs[kAccFifoWtm1] & 0x1Fu) << 8);
  const bool int1_out = d.answering && (d.regs[kAccInt1Io] & 0x0A) == 0x0A;
  if (int1_out && (d.regs[kAccIntMap] & 0x01) != 0 && wtm > 0 && before < wtm &&
      d.fifo_size >= wtm) {
    accel_int1_->record_edge(t_ns);
  }
}

void SimBmi088::sample_gyro_locked(std::int64_t t_ns) {
  DieState& d = *gyro_;
  const ImuTruth truth = truth_ ? truth_(t_ns) : ImuTruth{};
  const double lsb_per_dps = 16.384 * std::ldexp(1.0, std::min(d.regs[kGyroRange] & 0x07, 4));
  std::array<std::int16_t, 3> raw{};
  for (std::size_t i = 0; i < 3; ++i) {
    double w = truth.angular_rate_rad_s[i];
    if (config_.gyro_noise_rad_s > 0.0)
      w += config_.gyro_noise_rad_s * normal_(rng_);
    raw[i] = to_raw(w * 180.0 / kPi, 1.0 / lsb_per_dps);
  }
  apply_stuck(raw,
              stuck_axis_at(d.stuck_axis, d.stuck_captured, d.window_axis, d.window_begin_ns,
                            d.window_end_ns, t_ns),
              d.stuck_captured, d.held, d.last_raw);
  d.last_raw = raw;
  ++d.samples;
  std::array<std::uint8_t, 6> frame{};
  for (std::size_t i = 0; i < 3; ++i) {
    const auto u = static_cast<std::uint16_t>(raw[i]);
    frame[2 * i] = d.regs[kGyroData + 2 * i] = static_cast<std::uint8_t>(u & 0xFFu);
    frame[2 * i + 1] = d.regs[kGyroData + 2 * i + 1] = static_cast<std::uint8_t>(u >> 8);
  }
  d.regs[kGyroIntStat1] |= 0x80;
  const std::uint8_t mode = d.regs[kGyroFifoCfg1];
  const bool active_high = d.answering && (d.regs[kGyroIoConf] & 0x01) != 0;
  if (mode == 0x40 || mode == 0x80) {
    const std::size_t before = d.fifo_size / 6;
    bool stored = true;
    if (d.fifo_size + 6 > kGyroFifoCapacity) {
      d.overrun = true;
      ++d.lost;
      if (mode == 0x80) {
        std::memmove(d.fifo.data(), d.fifo.data() + 6, d.fifo_size - 6);
        d.fifo_size -= 6;
      } else {
        stored = false;
      }
    }
    if (stored) {
      std::memcpy(d.fifo.data() + d.fifo_size, frame.data(), 6);
      d.fifo_size += 6;
    }
    const std::size_t wtm = d.regs[kGyroFifoCfg0] & 0x7Fu;
    const std::size_t after = d.fifo_size / 6;
    if (active_high && (d.regs[kGyroFifoWmEn] & 0x80) != 0 && (d.regs[kGyroIntCtrl] & 0x40) != 0 &&
        (d.regs[kGyroIoMap] & 0x04) != 0 && wtm > 0 && before < wtm && after >= wtm) {
      gyro_int3_->record_edge(t_ns);
    }
  }
  if (active_high && (d.regs[kGyroIntCtrl] & 0x80) != 0 && (d.regs[kGyroIoMap] & 0x01) != 0)
    gyro_int3_->record_edge(t_ns);
}

void SimBmi088::write_locked(DieState& d, std::uint8_t reg, std::uint8_t value,
                             std::int64_t now_ns) {
  if (!writable(d.die, reg))
    return;
  write_log_[write_count_ % write_log_.size()] = SimRegisterWrite{d.die, reg, value, now_ns};
  ++write_count_;
  if (d.die == Bmi088Die::kAccel) {
    switch (reg) {
      case kAccSoftreset:
        if (value == 0xB6) {
          reset_die_locked(d, now_ns);
        } else if (value == 0xB0) {
          d.fifo_size = 0;
          d.pending_skip = 0;
        }
        return;
      case kAccConf: {
        d.regs[reg] = value;
        const unsigned odr = value & 0x0Fu;
        const unsigned bwp = value >> 4;
        const bool valid = odr >= 5 && odr <= 12 && bwp >= 8 && bwp <= 10;
        d.regs[kAccErr] = valid ? 0x00 : static_cast<std::uint8_t>(0x01 << 2);
        regrid_locked(d, now_ns);
        if ((d.regs[kAccFifoCfg1] & 0x40) != 0) {
          const std::array<std::uint8_t, 2> frame{0x48, 0x01};
          push_accel_frame_locked(frame.data(), frame.size(), now_ns);
        }
        return;
      }
      case kAccRange:
        d.regs[reg] = value & 0x03;
        if ((d.regs[kAccFifoCfg1] & 0x40) != 0) {
          const std::array<std::uint8_t, 2> frame{0x48, 0x01};
          push_accel_frame_locked(frame.data(), frame.size(), now_ns);
        }
        return;
      case kAccPwrConf:
      case kAccPwrCtrl: {
        const bool was = sampling_locked(d);
        d.regs[reg] = value;
        if (sampling_locked(d) != was)
          regrid_locked(d, now_ns);
        return;
      }
      case kAccFifoCfg0:
        d.regs[reg] = static_cast<std::uint8_t>(value | 0x02);
        return;
      case kAccFifoCfg1:
        d.regs[reg] = static_cast<std::uint8_t>((value & 0x4C) | 0x10);
        return;
      case 0x45:
        d.regs[reg] = static_cast<std::uint8_t>(value | 0x80);
        return;
      default:
        d.regs[reg] = value;
        return;
    }
  }
  switch (reg) {
    case kGyroSoftreset:
      if (value == 0xB6)
        reset_die_locked(d, now_ns);
      return;
    case kGyroBw:
      if ((value & 0x7F) > 7)
        return;
      d.regs[reg] = static_cast<std::uint8_t>(value | 0x80);
      regrid_locked(d, now_ns);
      return;
    case kGyroRange:
      if (value > 4)
        return;
      d.regs[reg] = value;
      return;
    case kGyroLpm1: {
      const bool was = sampling_locked(d);
      d.regs[reg] = value;
      if (sampling_locked(d) != was)
        regrid_locked(d, now_ns);
      return;
    }
    case kGyroFifoCfg1:
      d.regs[reg] = value;
      d.fifo_size = 0;
      d.overrun = false;
      return;
    default:
      d.regs[reg] = value;
      return;
  }
}

std::uint8_t SimBmi088::read_locked(DieState& d, std::uint8_t reg, std::int64_t now_ns) {
  if (reg == 0x00 && d.chip_id_override >= 0)
    return static_cast<std::uint8_t>(d.chip_id_override);
  if (d.die == Bmi088Die::kAccel) {
    switch (reg) {
      case kAccFifoLen0:
      case kAccFifoLen1: {
        const std::size_t n = d.fifo_size + (d.pending_skip > 0 ? 2 : 0);
        return reg == kAccFifoLen0 ? static_cast<std::uint8_t>(n & 0xFFu)
                                   : static_cast<std::uint8_t>((n >> 8) & 0x3Fu);
      }
      case kAccFifoData:
        return next_fifo_byte_locked(d, now_ns);
      case kAccSensortime:
      case kAccSensortime + 1:
      case kAccSensortime + 2: {
        const auto ticks =
            static_cast<std::uint32_t>(((now_ns - d.power_on_ns) * 16 / 625'000) & 0xFFFFFF);
        return static_cast<std::uint8_t>(ticks >> (8 * (reg - kAccSensortime)));
      }
      case kAccTempMsb:
      case kAccTempLsb: {
        if (!sampling_locked(d))
          return reg == kAccTempMsb ? 0x80 : 0x00;
        const std::int64_t since = now_ns - d.power_on_ns;
        const std::int64_t t = d.power_on_ns + since / kTempUpdateNs * kTempUpdateNs;
        const double temp_c = truth_ ? truth_(t).temperature_c : ImuTruth{}.temperature_c;
        const int raw =
            std::clamp(static_cast<int>(std::lround((temp_c - 23.0) / 0.125)), -1024, 1023);
        const auto u = static_cast<unsigned>(raw) & 0x7FFu;
        return reg == kAccTempMsb ? static_cast<std::uint8_t>(u >> 3)
                                  : static_cast<std::uint8_t>((u & 0x07u) << 5);
      }
      case kAccIntStat1: {
        const std::uint8_t v = d.regs[reg];
        d.regs[reg] = 0;
        return v;
      }
      case kAccData:
        d.regs[kAccStatus] &= 0x7F;
        return d.regs[reg];
      default:
        return d.regs[reg];
    }
  }
  switch (reg) {
    case kGyroFifoStatus:
      return static_cast<std::uint8_t>((d.overrun ? 0x80 : 0x00) | ((d.fifo_size / 6) & 0x7F));
    case kGyroFifoData:
      return next_fifo_byte_locked(d, now_ns);
    case kGyroIntStat1: {
      const std::uint8_t v = d.regs[reg];
      d.regs[reg] = 0;
      return v;
    }
    default:
      return d.regs[reg];
  }
}

std::uint8_t SimBmi088::next_fifo_byte_locked(DieState& d, std::int64_t now_ns) {
  if (!d.burst_active) {
    d.burst_active = true;
    d.burst_offset = 0;
    d.burst_sensortime =
        static_cast<std::uint32_t>(((now_ns - d.power_on_ns) * 16 / 625'000) & 0xFFFFFF);
  }
  const std::size_t i = d.burst_offset++;
  if (d.die == Bmi088Die::kGyro)
    return i < d.fifo_size ? d.fifo[i] : 0x00;
  const std::size_t skip = d.pending_skip > 0 ? 2 : 0;
  if (i < skip)
    return i == 0 ? 0x40 : static_cast<std::uint8_t>(std::min<std::uint32_t>(d.pending_skip, 255));
  const std::size_t j = i - skip;
  if (j < d.fifo_size)
    return d.fifo[j];
  const std::size_t k = j - d.fifo_size;
  if (k == 0)
    return 0x44;
  if (k <= 3)
    return static_cast<std::uint8_t>(d.burst_sensortime >> (8 * (k - 1)));
  return 0x80;
}

// Removes the frames a burst delivered whole; a frame cut by the end of the
// burst stays and is delivered again by the next one.
void SimBmi088::finish_fifo_read_locked(DieState& d) {
  if (!d.burst_active)
    return;
  d.burst_active = false;
  std::size_t delivered = d.burst_offset;
  if (d.die == Bmi088Die::kGyro) {
    const std::size_t n = std::min(delivered / 6 * 6, d.fifo_size);
    std::memmove(d.fifo.data(), d.fifo.data() + n, d.fifo_size - n);
    d.fifo_size -= n;
    if (n > 0)
      d.overrun = false;
    return;
  }
  if (d.pending_skip > 0) {
    if (delivered < 2)
      return;
    d.pending_skip = 0;
    delivered -= 2;
  }
  std::size_t used = 0;
  while (used < d.fifo_size) {
    const std::size_t n = acc_frame_size(d.fifo[used]);
    if (used + n > delivered || used + n > d.fifo_size)
      break;
    used += n;
  }
  std::memmove(d.fifo.data(), d.fifo.data() + used, d.fifo_size - used);
  d.fifo_size -= used;
}

Status SimBmi088::on_transfer(Bmi088Die die, std::span<const std::uint8_t> tx,
                              std::span<std::uint8_t> rx) {
  std::lock_guard lock(mutex_);
  const std::int64_t now = clock_.now();
  catch_up_locked(now);
  DieState& d = die == Bmi088Die::kAccel ? *acc_ : *gyro_;
  const char* name = die == Bmi088Die::kAccel ? "accel" : "gyro";
  if (d.fail_count > 0) {
    --d.fail_count;
    return make_error(Errc::kIo, "bmi088 model: {} transfer lost on the bus", name);
  }
  std::fill(rx.begin(), rx.end(), std::uint8_t{0xFF});
  if (!d.answering || now < d.boot_until_ns || tx.empty())
    return Status::success();
  if (!d.spi_mode) {
    d.spi_mode = true;  // the rising chip-select edge switches the die to SPI
    return Status::success();
  }
  std::uint8_t addr = tx[0] & 0x7Fu;
  const std::uint8_t fifo_port = die == Bmi088Die::kAccel ? kAccFifoData : kGyroFifoData;
  if ((tx[0] & 0x80u) == 0) {
    for (std::size_t i = 1; i < tx.size(); ++i) {
      write_locked(d, addr, tx[i], now);
      if (addr != fifo_port)
        addr = static_cast<std::uint8_t>((addr + 1) & 0x7Fu);
    }
    return Status::success();
  }
  const std::size_t dummy = die == Bmi088Die::kAccel ? 1 : 0;
  const std::size_t total = tx.size() - 1 + rx.size();
  for (std::size_t p = 0; p < total; ++p) {
    std::uint8_t value = 0xFF;
    if (p >= dummy) {
      value = read_locked(d, addr, now);
      if (addr != fifo_port)
        addr = static_cast<std::uint8_t>((addr + 1) & 0x7Fu);
    }
    if (p >= tx.size() - 1)
      rx[p - (tx.size() - 1)] = value;
  }
  finish_fifo_read_locked(d);
  if (d.corrupt_count > 0) {
    --d.corrupt_count;
    for (std::uint8_t& b : rx)
      b ^= d.corrupt_mask;
  }
  return Status::success();
}

void SimBmi088::set_chip_id(Bmi088Die die, std::uint8_t chip_id) {
  std::lock_guard lock(mutex_);
  (die == Bmi088Die::kAccel ? *acc_ : *gyro_).chip_id_override = chip_id;
}
void SimBmi088::restore_chip_id(Bmi088Die die) {
  std::lock_guard lock(mutex_);
  (die == Bmi088Die::kAccel ? *acc_ : *gyro_).chip_id_override = -1;
}
void SimBmi088::set_stuck_axis(Bmi088Die die, int axis) {
  std::lock_guard lock(mutex_);
  DieState& d = die == Bmi088Die::kAccel ? *acc_ : *gyro_;
  d.stuck_axis = axis;
  d.stuck_captured = false;
}
void SimBmi088::set_stuck_axis_window(Bmi088Die die, int axis, std::int64_t begin_ns,
                                      std::int64_t end_ns) {
  std::lock_guard lock(mutex_);
  DieState& d = die == Bmi088Die::kAccel ? *acc_ : *gyro_;
  d.window_axis = axis;
  d.window_begin_ns = begin_ns;
  d.window_end_ns = end_ns;
}
void SimBmi088::fail_transfers(Bmi088Die die, std::uint32_t count) {
  std::lock_guard lock(mutex_);
  (die == Bmi088Die::kAccel ? *acc_ : *gyro_).fail_count = count;
}
void SimBmi088::corrupt_transfers(Bmi088Die die, std::uint32_t count, std::uint8_t xor_mask) {
  std::lock_guard lock(mutex_);
  DieState& d = die == Bmi088Die::kAccel ? *acc_ : *gyro_;
  d.corrupt_count = count;
  d.corrupt_mask = xor_mask;
}
void SimBmi088::set_answering(Bmi088Die die, bool answering) {
  std::lock_guard lock(mutex_);
  (die == Bmi088Die::kAccel ? *acc_ : *gyro_).answering = answering;
}
void SimBmi088::poke(Bmi088Die die, std::uint8_t reg, std::uint8_t value) {
  std::lock_guard lock(mutex_);
  (die == Bmi088Die::kAccel ? *acc_ : *gyro_).regs[reg & 0x7Fu] = value;
}
void SimBmi088::power_cycle() {
  std::lock_guard lock(mutex_);
  const std::int64_t now = clock_.now();
  reset_die_locked(*acc_, now);
  reset_die_locked(*gyro_, now);
}

std::uint8_t SimBmi088::peek(Bmi088Die die, std::uint8_t reg) {
  std::lock_guard lock(mutex_);
  catch_up_locked(clock_.now());
  return (die == Bmi088Die::kAccel ? *acc_ : *gyro_).regs[reg & 0x7Fu];
}
std::size_t SimBmi088::accel_fifo_bytes() {
  std::lock_guard lock(mutex_);
  catch_up_locked(clock_.now());
  return acc_->fifo_size;
}
std::size_t SimBmi088::gyro_fifo_frames() {
  std::lock_guard lock(mutex_);
  catch_up_locked(clock_.now());
  return gyro_->fifo_size / 6;
}
std::uint64_t SimBmi088::samples_produced(Bmi088Die die) {
  std::lock_guard lock(mutex_);
  catch_up_locked(clock_.now());
  return (die == Bmi088Die::kAccel ? *acc_ : *gyro_).samples;
}
std::uint64_t SimBmi088::frames_lost(Bmi088Die die) {
  std::lock_guard lock(mutex_);
  catch_up_locked(clock_.now());
  return (die == Bmi088Die::kAccel ? *acc_ : *gyro_).lost;
}
std::uint64_t SimBmi088::soft_resets(Bmi088Die die) {
  std::lock_guard lock(mutex_);
  return (die == Bmi088Die::kAccel ? *acc_ : *gyro_).soft_resets;
}
bool SimBmi088::accel_in_spi_mode() {
  std::lock_guard lock(mutex_);
  return acc_->spi_mode;
}
std::vector<SimRegisterWrite> SimBmi088::writes() {
  std::lock_guard lock(mutex_);
  std::vector<SimRegisterWrite> out;
  const std::size_t n = std::min(write_count_, write_log_.size());
  out.reserve(n);
  for (std::size_t i = write_count_ - n; i < write_count_; ++i)
    out.push_back(write_log_[i % write_log_.size()]);
  return out;
}
void SimBmi088::clear_writes() {
  std::lock_guard lock(mutex_);
  write_count_ = 0;
}

}  // namespace gici::sim
