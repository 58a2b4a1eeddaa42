// MT9V034 configuration, the frame timing it implies, and the exposure-mid
// time stamp rule.
//
// Frame timing (data sheet "Frame Time" table, pixel clocks; see registers.hpp):
//   row_px     = width + hblank
//   frame_px   = height * row_px + max(vblank * row_px + 4,
//                                      (coarse + 2 - height) * row_px + fine + 4)
//   exposure_px = coarse * row_px + fine
//   readout_px  = height * row_px          (the frame-valid time)
// and ns = px * 1e9 / pixel_clock_hz.
//
// Exposure-mid time (global shutter: every pixel integrates over the same
// interval; in simultaneous master mode the exposure of a frame ends when its
// readout starts):
//   end-of-frame stamp t_eof (V4L2 default, last row read out):
//       t_mid = t_eof - readout_ns - exposure_ns / 2
//   start-of-exposure stamp t_soe:
//       t_mid = t_soe + exposure_ns / 2
// t_mid is the time the estimator must use for the image.
#pragma once

#include <cstdint>

#include "gici/core/result.hpp"
#include "gici/hal/camera.hpp"

namespace gici::mt9v034 {

enum class OperatingMode : std::uint8_t {
  kMaster,    // free-running frames at the frame period
  kSnapshot,  // one frame per pulse on the EXPOSURE input
};

struct Mt9v034Config {
  // Window (context A).
  std::uint16_t column_start = 1;
  std::uint16_t row_start = 4;
  std::uint16_t width_px = 752;
  std::uint16_t height_px = 480;
  // Blanking: 94 pixel clocks per row and 1092 rows give a 49.997 ms frame
  // (20.0 Hz) at 26.6 MHz.
  std::uint16_t hblank_px = 94;
  std::uint16_t vblank_rows = 1092;
  // Exposure: coarse rows of the row time plus fine pixel clocks (AEC off).
  std::uint16_t coarse_shutter_rows = 315;  // 10.0 ms at 846 px / 26.6 MHz
  std::uint16_t fine_shutter_px = 0;
  std::uint16_t analog_gain_x16 = 16;  // 1x
  bool auto_exposure = false;          // AEC: the exposure then varies frame to frame
  bool auto_gain = false;
  OperatingMode mode = OperatingMode::kMaster;
  double pixel_clock_hz = 26.6e6;

  // Health checks and recovery.
  std::int64_t verify_period_ns = 200'000'000;  // one table register per period
  std::uint32_t max_consecutive_faults = 3;     // faulty checks in a row before a reset
  std::int64_t reset_backoff_ns = 100'000'000;  // wait after a failed bring-up
};

// Checks ranges (each error names the field, its value and the allowed range).
Status validate(const Mt9v034Config& config);

struct FrameTiming {
  double pixel_clock_hz = 26.6e6;
  std::int64_t row_px = 0;
  std::int64_t frame_px = 0;
  std::int64_t exposure_px = 0;
  std::int64_t readout_px = 0;
  std::int64_t frame_period_ns = 0;
  std::int64_t exposure_ns = 0;
  std::int64_t readout_ns = 0;
  bool long_integration = false;  // the exposure stretched vertical blanking
  // False with AEC on: the sensor picks the exposure per frame and exposure_ns
  // is the configured start value only.
  bool exposure_exact = true;
};

// Pixel clocks to nanoseconds, rounded to the nearest ns.
[[nodiscard]] std::int64_t px_to_ns(std::int64_t px, double pixel_clock_hz) noexcept;

// The timing of a register set (no validation).
[[nodiscard]] FrameTiming frame_timing(std::uint16_t width_px, std::uint16_t height_px,
                                       std::uint16_t hblank_px, std::uint16_t vblank_rows,
                                       std::uint16_t coarse_rows, std::uint16_t fine_px,
                                       double pixel_clock_hz) noexcept;
[[nodiscard]] FrameTiming frame_timing(const Mt9v034Config& config) noexcept;

// Vertical blanking rows whose frame period is closest to 1 / rate_hz
// (clamped to the register range); exposure assumed shorter than the frame.
[[nodiscard]] std::uint16_t vblank_rows_for_rate(std::uint16_t width_px, std::uint16_t height_px,
                                                 std::uint16_t hblank_px, double rate_hz,
                                                 double pixel_clock_hz) noexcept;

// The exposure-mid board time of a frame stamped t_ns of `kind` (formula above).
[[nodiscard]] std::int64_t exposure_mid_ns(std::int64_t t_ns, hal::FrameTimestamp kind,
                                           std::int64_t exposure_ns,
                                           std::int64_t readout_ns) noexcept;
[[nodiscard]] inline std::int64_t exposure_mid_ns(std::int64_t t_ns, hal::FrameTimestamp kind,
                                                  const FrameTiming& timing) noexcept {
  return exposure_mid_ns(t_ns, kind, timing.exposure_ns, timing.readout_ns);
}

}  // namespace gici::mt9v034
