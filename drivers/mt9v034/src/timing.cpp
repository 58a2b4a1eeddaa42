#include "gici/mt9v034/timing.hpp"

#include <algorithm>
#include <cmath>

#include "gici/mt9v034/registers.hpp"

namespace gici::mt9v034 {

namespace {

Status check_range(std::string_view field, std::int64_t value, std::int64_t lo, std::int64_t hi) {
  if (value < lo || value > hi) {
    return make_error(Errc::kInvalidArgument, "mt9v034 config: {} = {} outside [{}, {}]", field,
                      value, lo, hi);
  }
  return Status::success();
}

}  // namespace

Status validate(const Mt9v034Config& c) {
  GICI_RETURN_IF_ERROR(check_range("width_px", c.width_px, 1, kMaxWidth));
  GICI_RETURN_IF_ERROR(check_range("height_px", c.height_px, 1, kMaxHeight));
  GICI_RETURN_IF_ERROR(check_range("column_start", c.column_start, 1, kMaxWidth));
  GICI_RETURN_IF_ERROR(check_range("row_start", c.row_start, 4, 482));
  if (c.column_start + c.width_px - 1 > kMaxWidth) {  // active columns 1..752
    return make_error(Errc::kInvalidArgument,
                      "mt9v034 config: column_start {} + width_px {} passes the array edge",
                      c.column_start, c.width_px);
  }
  if (c.row_start + c.height_px - 1 > kMaxHeight + 3) {  // active rows 4..483
    return make_error(Errc::kInvalidArgument,
                      "mt9v034 config: row_start {} + height_px {} passes the array edge",
                      c.row_start, c.height_px);
  }
  GICI_RETURN_IF_ERROR(
      check_range("hblank_px", c.hblank_px, kMinHorizontalBlanking, kMaxHorizontalBlanking));
  if (c.width_px + c.hblank_px < kMinRowTime) {
    return make_error(Errc::kInvalidArgument,
                      "mt9v034 config: row time width_px + hblank_px = {} below the minimum {}",
                      c.width_px + c.hblank_px, kMinRowTime);
  }
  GICI_RETURN_IF_ERROR(
      check_range("vblank_rows", c.vblank_rows, kMinVerticalBlanking, kMaxVerticalBlanking));
  GICI_RETURN_IF_ERROR(
      check_range("coarse_shutter_rows", c.coarse_shutter_rows, 1, kMaxCoarseShutter));
  GICI_RETURN_IF_ERROR(
      check_range("fine_shutter_px", c.fine_shutter_px, 0, c.width_px + c.hblank_px - 1));
  GICI_RETURN_IF_ERROR(
      check_range("analog_gain_x16", c.analog_gain_x16, kMinAnalogGain, kMaxAnalogGain));
  if (!(c.pixel_clock_hz >= 13e6 && c.pixel_clock_hz <= 27e6)) {
    return make_error(Errc::kInvalidArgument,
                      "mt9v034 config: pixel_clock_hz = {} outside [13e6, 27e6]", c.pixel_clock_hz);
  }
  if (c.verify_period_ns < 0 || c.reset_backoff_ns < 0 || c.max_consecutive_faults < 1) {
    return make_error(Errc::kInvalidArgument,
                      "mt9v034 config: verify_period_ns {} / reset_backoff_ns {} must be >= 0 and "
                      "max_consecutive_faults {} >= 1",
                      c.verify_period_ns, c.reset_backoff_ns, c.max_consecutive_faults);
  }
  return Status::success();
}

std::int64_t px_to_ns(std::int64_t px, double pixel_clock_hz) noexcept {
  return std::llround(static_cast<double>(px) * 1e9 / pixel_clock_hz);
}

FrameTiming frame_timing(std::uint16_t width_px, std::uint16_t height_px, std::uint16_t hblank_px,
                         std::uint16_t vblank_rows, std::uint16_t coarse_rows,
                         std::uint16_t fine_px, double pixel_clock_hz) noexcept {
  FrameTiming t;
  t.pixel_clock_hz = pixel_clock_hz;
  t.row_px = std::int64_t{width_px} + hblank_px;
  const std::int64_t rows = height_px;
  const std::int64_t vblank_px = std::int64_t{vblank_rows} * t.row_px + kFrameOverheadPx;
  const std::int64_t long_vblank_px =
      (std::int64_t{coarse_rows} + 2 - rows) * t.row_px + fine_px + kFrameOverheadPx;
  t.long_integration = long_vblank_px > vblank_px;
  t.readout_px = rows * t.row_px;
  t.frame_px = t.readout_px + std::max(vblank_px, long_vblank_px);
  t.exposure_px = std::int64_t{coarse_rows} * t.row_px + fine_px;
  t.frame_period_ns = px_to_ns(t.frame_px, pixel_clock_hz);
  t.exposure_ns = px_to_ns(t.exposure_px, pixel_clock_hz);
  t.readout_ns = px_to_ns(t.readout_px, pixel_clock_hz);
  return t;
}

FrameTiming frame_timing(const Mt9v034Config& c) noexcept {
  FrameTiming t = frame_timing(c.width_px, c.height_px, c.hblank_px, c.vblank_rows,
                               c.coarse_shutter_rows, c.fine_shutter_px, c.pixel_clock_hz);
  t.exposure_exact = !c.auto_exposure;
  return t;
}

std::uint16_t vblank_rows_for_rate(std::uint16_t width_px, std::uint16_t height_px,
                                   std::uint16_t hblank_px, double rate_hz,
                                   double pixel_clock_hz) noexcept {
  const double row_px = static_cast<double>(width_px) + hblank_px;
  const double frame_px = pixel_clock_hz / rate_hz;
  const double rows = std::round((frame_px - kFrameOverheadPx) / row_px) - height_px;
  return static_cast<std::uint16_t>(
      std::clamp<double>(rows, kMinVerticalBlanking, kMaxVerticalBlanking));
}

std::int64_t exposure_mid_ns(std::int64_t t_ns, hal::FrameTimestamp kind, std::int64_t exposure_ns,
                             std::int64_t readout_ns) noexcept {
  if (kind == hal::FrameTimestamp::kStartOfExposure)
    return t_ns + exposure_ns / 2;
  return t_ns - readout_ns - exposure_ns / 2;
}

}  // namespace gici::mt9v034
