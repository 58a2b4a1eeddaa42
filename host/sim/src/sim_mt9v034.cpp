#include "gici/sim/sim_mt9v034.hpp"

#include <algorithm>
#include <cmath>

namespace gici::sim {

namespace {

constexpr std::uint8_t kRegChipVersion = 0x00;
constexpr std::uint8_t kRegColumnStart = 0x01;
constexpr std::uint8_t kRegRowStart = 0x02;
constexpr std::uint8_t kRegHeight = 0x03;
constexpr std::uint8_t kRegWidth = 0x04;
constexpr std::uint8_t kRegHblank = 0x05;
constexpr std::uint8_t kRegVblank = 0x06;
constexpr std::uint8_t kRegChipControl = 0x07;
constexpr std::uint8_t kRegCoarse = 0x0B;
constexpr std::uint8_t kRegReset = 0x0C;
constexpr std::uint8_t kRegGain = 0x35;
constexpr std::uint8_t kRegAecAgc = 0xAF;
constexpr std::uint8_t kRegFine = 0xD5;

constexpr std::int64_t kFrameOverheadPx = 4;
constexpr std::int64_t kReferenceExposureNs = 10'000'000;  // pattern at nominal brightness

}  // namespace

SimMt9v034::SimMt9v034(SimClock& clock, const SimMt9v034Config& config)
    : clock_(clock), config_(config) {
  const auto set = [this](std::uint8_t r, std::uint16_t reset, std::uint16_t mask, bool writable,
                          bool timing) {
    info_[r] = RegInfo{reset, mask, true, writable, timing};
  };
  set(kRegChipVersion, kChipVersion, 0xFFFF, false, false);
  set(kRegColumnStart, 1, 0x03FF, true, true);
  set(kRegRowStart, 4, 0x01FF, true, true);
  set(kRegHeight, 480, 0x01FF, true, true);
  set(kRegWidth, 752, 0x03FF, true, true);
  set(kRegHblank, 94, 0x03FF, true, true);
  set(kRegVblank, 45, 0x7FFF, true, true);
  set(kRegChipControl, 0x0388, 0x83FF, true, true);
  set(kRegCoarse, 480, 0x7FFF, true, true);
  set(kRegReset, 0, 0x0003, true, false);
  set(kRegGain, 16, 0x007F, true, false);
  set(kRegAecAgc, 0x0003, 0x0303, true, false);
  set(kRegFine, 0, 0x07FF, true, true);
  std::lock_guard lock(mutex_);
  reset_registers_locked();
  restart_grid_locked(clock_.now());
}

void SimMt9v034::reset_registers_locked() {
  for (std::size_t r = 0; r < info_.size(); ++r)
    regs_[r] = info_[r].known ? info_[r].reset_value : 0;
}

void SimMt9v034::restart_grid_locked(std::int64_t now_ns) {
  grid_ns_ = now_ns;
  grid_px_ = 0;
}

std::int64_t SimMt9v034::ns_of(std::int64_t px) const noexcept {
  return std::llround(static_cast<double>(px) * 1e9 / config_.pixel_clock_hz);
}

SimFrameTiming SimMt9v034::timing_locked() const {
  SimFrameTiming t;
  const std::int64_t height = regs_[kRegHeight];
  const std::int64_t coarse = regs_[kRegCoarse];
  const std::int64_t fine = regs_[kRegFine];
  t.row_px = std::int64_t{regs_[kRegWidth]} + regs_[kRegHblank];
  const std::int64_t vblank_px = std::int64_t{regs_[kRegVblank]} * t.row_px + kFrameOverheadPx;
  const std::int64_t long_px = (coarse + 2 - height) * t.row_px + fine + kFrameOverheadPx;
  t.readout_px = height * t.row_px;
  t.frame_px = t.readout_px + std::max(vblank_px, long_px);
  t.exposure_px = coarse * t.row_px + fine;
  t.frame_period_ns = ns_of(t.frame_px);
  t.exposure_ns = ns_of(t.exposure_px);
  t.readout_ns = ns_of(t.readout_px);
  return t;
}

bool SimMt9v034::snapshot_locked() const {
  return ((regs_[kRegChipControl] >> 3) & 0x3) == 3;
}

bool SimMt9v034::next_frame_locked(SimFrameRecord& out) const {
  if ((regs_[kRegReset] & 0x1) != 0)
    return false;  // held in reset
  const SimFrameTiming t = timing_locked();
  const std::uint16_t mode = (regs_[kRegChipControl] >> 3) & 0x3;
  out.index = frames_;
  if (mode == 3) {
    if (trigger_count_ == 0)
      return false;
    out.exposure_start_ns = triggers_[trigger_head_];
    out.exposure_end_ns = out.exposure_start_ns + t.exposure_ns;
    out.readout_end_ns = out.exposure_end_ns + t.readout_ns;
  } else if (mode == 1) {
    const std::int64_t readout_px = grid_px_ + t.frame_px;
    out.exposure_end_ns = grid_ns_ + ns_of(readout_px);
    out.exposure_start_ns = grid_ns_ + ns_of(readout_px - t.exposure_px);
    out.readout_end_ns = grid_ns_ + ns_of(readout_px + t.readout_px);
  } else {
    return false;  // slave mode: frames follow an external line the model does not have
  }
  out.stamp_ns = config_.timestamp_kind == hal::FrameTimestamp::kStartOfExposure
                     ? out.exposure_start_ns
                     : out.readout_end_ns;
  return true;
}

void SimMt9v034::render_locked(const SimFrameRecord& frame, const SimFrameTiming& timing) {
  const std::uint64_t index = frame.index;
  const std::size_t width = regs_[kRegWidth];
  const std::size_t height = regs_[kRegHeight];
  if (image_.size() != width * height)
    image_.resize(width * height);
  if (config_.scene) {
    config_.scene->render(frame.exposure_mid_ns(), image_, static_cast<std::uint32_t>(width),
                          static_cast<std::uint32_t>(height), static_cast<std::uint32_t>(width));
    for (std::size_t b = 0; b < 8 && b < width && height > 0; ++b)
      image_[b] = static_cast<std::uint8_t>(index >> (8 * b));
    return;
  }
  const double scale = (regs_[kRegGain] / 16.0) * (static_cast<double>(timing.exposure_ns) /
                                                   static_cast<double>(kReferenceExposureNs));
  const auto level = [scale](double v) {
    return static_cast<std::uint8_t>(std::clamp(std::lround(v * scale), 0L, 255L));
  };
  const std::uint8_t dark = level(40.0);
  const std::uint8_t bright = level(200.0);
  const std::uint64_t seed = config_.pattern_seed;
  const std::uint64_t ox = seed * 13 + index * (1 + seed % 7);
  const std::uint64_t oy = seed * 7 + index * (1 + (seed / 7) % 5);
  for (std::size_t y = 0; y < height; ++y) {
    const std::uint64_t row_square = (y + oy) >> 5;
    std::uint8_t* row = image_.data() + y * width;
    for (std::size_t x = 0; x < width; ++x)
      row[x] = (((x + ox) >> 5) + row_square) & 1 ? bright : dark;
  }
  for (std::size_t b = 0; b < 8 && b < width && height > 0; ++b)
    image_[b] = static_cast<std::uint8_t>(index >> (8 * b));
}

Result<std::size_t> SimMt9v034::feed(SimCamera& camera, std::int64_t until_ns,
                                     SimFrameRecord* last) {
  std::lock_guard lock(mutex_);
  std::size_t pushed = 0;
  SimFrameRecord rec;
  while (next_frame_locked(rec) && rec.stamp_ns <= until_ns) {
    const SimFrameTiming t = timing_locked();
    render_locked(rec, t);
    ++frames_;
    if (snapshot_locked()) {
      trigger_head_ = (trigger_head_ + 1) % triggers_.size();
      --trigger_count_;
    } else {
      grid_px_ += t.frame_px;
    }
    GICI_RETURN_IF_ERROR(camera.push_frame(rec.stamp_ns, image_));
    ++pushed;
    if (last != nullptr)
      *last = rec;
  }
  return pushed;
}

void SimMt9v034::trigger(std::int64_t t_ns) {
  std::lock_guard lock(mutex_);
  if (!snapshot_locked())
    return;
  if (trigger_count_ == triggers_.size()) {
    ++lost_triggers_;
    return;
  }
  triggers_[(trigger_head_ + trigger_count_) % triggers_.size()] = t_ns;
  ++trigger_count_;
}

std::int64_t SimMt9v034::next_stamp_ns() {
  std::lock_guard lock(mutex_);
  SimFrameRecord rec;
  return next_frame_locked(rec) ? rec.stamp_ns : hal::kWaitForever;
}

SimFrameTiming SimMt9v034::timing() {
  std::lock_guard lock(mutex_);
  return timing_locked();
}

std::uint64_t SimMt9v034::frames_produced() {
  std::lock_guard lock(mutex_);
  return frames_;
}

std::uint64_t SimMt9v034::lost_triggers() {
  std::lock_guard lock(mutex_);
  return lost_triggers_;
}

void SimMt9v034::write_locked(std::uint8_t reg, std::uint16_t value, std::int64_t now_ns) {
  const RegInfo& info = info_[reg];
  if (!info.known || !info.writable)
    return;
  const bool held = (regs_[kRegReset] & 0x1) != 0;
  if (reg == kRegReset) {
    if ((value & 0x1) != 0) {
      reset_registers_locked();
      ++soft_resets_;
      trigger_count_ = 0;
    }
    regs_[kRegReset] = value & info.mask;
    ++writes_;
    if (held && (value & 0x1) == 0)
      restart_grid_locked(now_ns);
    return;
  }
  if (held)
    return;  // the logic is in reset
  regs_[reg] = value & info.mask;
  ++writes_;
  if (info.timing)
    restart_grid_locked(now_ns);
}

std::uint16_t SimMt9v034::read_locked(std::uint8_t reg) {
  std::uint16_t value = regs_[reg];
  if (reg == kRegChipVersion && chip_version_override_)
    value = chip_version_;
  if (corrupt_count_ > 0 && (corrupt_reg_ < 0 || corrupt_reg_ == reg)) {
    value ^= corrupt_mask_;
    --corrupt_count_;
  }
  return value;
}

Status SimMt9v034::on_transfer(std::uint8_t address, std::span<const std::uint8_t> tx,
                               std::span<std::uint8_t> rx) {
  std::lock_guard lock(mutex_);
  if (address != config_.address || !answering_) {
    return make_error(Errc::kIo, "no acknowledge at i2c address 0x{:02x}", address);
  }
  if (fail_count_ > 0 && fail_after_ > 0) {
    --fail_after_;
  } else if (fail_count_ > 0) {
    --fail_count_;
    return make_error(Errc::kIo, "no acknowledge at i2c address 0x{:02x}", address);
  }
  const std::int64_t now = clock_.now();
  if (!tx.empty()) {
    pointer_ = tx[0];
    if ((tx.size() - 1) % 2 != 0) {
      return make_error(Errc::kInvalidArgument,
                        "mt9v034 model: write of {} data bytes is not whole 16-bit registers",
                        tx.size() - 1);
    }
    for (std::size_t i = 1; i + 1 < tx.size(); i += 2) {
      const auto r = static_cast<std::uint8_t>(pointer_ + (i - 1) / 2);
      write_locked(r, static_cast<std::uint16_t>((tx[i] << 8) | tx[i + 1]), now);
    }
  }
  std::uint16_t value = 0;
  for (std::size_t i = 0; i < rx.size(); ++i) {
    if (i % 2 == 0)
      value = read_locked(static_cast<std::uint8_t>(pointer_ + i / 2));
    rx[i] = static_cast<std::uint8_t>(i % 2 == 0 ? value >> 8 : value & 0xFFu);
  }
  return Status::success();
}

void SimMt9v034::fail_transfers(std::uint32_t count, std::uint32_t after) {
  std::lock_guard lock(mutex_);
  fail_count_ = count;
  fail_after_ = after;
}

void SimMt9v034::set_answering(bool answering) {
  std::lock_guard lock(mutex_);
  answering_ = answering;
}

void SimMt9v034::set_chip_version(std::uint16_t value) {
  std::lock_guard lock(mutex_);
  chip_version_override_ = true;
  chip_version_ = value;
}

void SimMt9v034::restore_chip_version() {
  std::lock_guard lock(mutex_);
  chip_version_override_ = false;
}

void SimMt9v034::corrupt_reads(int reg, std::uint16_t xor_mask, std::uint32_t count) {
  std::lock_guard lock(mutex_);
  corrupt_reg_ = reg;
  corrupt_mask_ = xor_mask;
  corrupt_count_ = count;
}

void SimMt9v034::poke(std::uint8_t reg, std::uint16_t value) {
  std::lock_guard lock(mutex_);
  regs_[reg] = value;
}

std::uint16_t SimMt9v034::peek(std::uint8_t reg) {
  std::lock_guard lock(mutex_);
  return reg == kRegChipVersion && chip_version_override_ ? chip_version_ : regs_[reg];
}

std::uint64_t SimMt9v034::soft_resets() {
  std::lock_guard lock(mutex_);
  return soft_resets_;
}

std::uint64_t SimMt9v034::register_writes() {
  std::lock_guard lock(mutex_);
  return writes_;
}

}  // namespace gici::sim
