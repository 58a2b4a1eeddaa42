// Onsemi MT9V034 register map, as far as this driver uses it (context A).
//
// Source: MT9V034 data sheet (onsemi MT9V034/D, "1/3-Inch Wide-VGA CMOS Digital
// Image Sensor"): "Register List and Default Values", "Chip Control", "Reset",
// "Window Control", "Blanking Control", "Pixel Integration Control", "Frame
// Time" and "Serial Bus Description". Every register is 16 bits wide behind an
// 8-bit address; on I2C a write is [addr, MSB, LSB], a read sends [addr] and
// reads MSB then LSB (big-endian).
//
//   addr  name                           default  range / bits
//   0x00  CHIP_VERSION (read-only)       0x1324
//   0x01  COLUMN_START_A                 1        1..752
//   0x02  ROW_START_A                    4        4..482
//   0x03  WINDOW_HEIGHT_A                480      1..480
//   0x04  WINDOW_WIDTH_A                 752      1..752
//   0x05  HORIZONTAL_BLANKING_A          94       61..1023 pixel clocks (width + hblank >= 690)
//   0x06  VERTICAL_BLANKING_A            45       4..3000 rows
//   0x07  CHIP_CONTROL                   0x0388   [2:0] scan mode (0 progressive),
//                                                 [4:3] operating mode (1 master, 3 snapshot),
//                                                 [7] parallel output enable,
//                                                 [8] simultaneous (1) / sequential (0),
//                                                 [15] context B (0: context A)
//   0x0B  COARSE_SHUTTER_WIDTH_TOTAL_A   480      rows of integration, 1..32765
//   0x0C  RESET                          0x0000   [0] soft reset (write 1 then 0),
//                                                 [1] auto-block soft reset
//   0x35  ANALOG_GAIN_A                  16       16..64, gain = value / 16
//   0xAF  AEC_AGC_ENABLE                 0x0003   [0] AEC context A, [1] AGC context A,
//                                                 [8] AEC context B, [9] AGC context B
//   0xD5  FINE_SHUTTER_WIDTH_TOTAL_A     0        pixel clocks of integration added
//
// Timing ("Frame Time" table; A = active data time per row, Q = horizontal
// blanking, both in pixel clocks; the pixel clock equals the master clock,
// 26.6 MHz typical, 27 MHz maximum):
//   row time           A + Q  = R0x04 + R0x05                       (default 846)
//   vertical blanking  V      = R0x06 * (A + Q) + 4                 (default 38,074)
//   frame valid time          = R0x03 * (A + Q)                     (default 406,080)
//   total frame time   F      = V + R0x03 * (A + Q)                 (default 444,154: 60 fps)
//   long integration: when R0x0B + 2 > R0x03 + R0x06 the sensor extends
//   vertical blanking to V' = (R0x0B + 2 - R0x03) * (A + Q) + R0xD5 + 4.
//   integration time   t_int  = R0x0B * (A + Q) + R0xD5 pixel clocks.
#pragma once

#include <cstdint>

namespace gici::mt9v034 {

enum class Reg : std::uint8_t {
  kChipVersion = 0x00,
  kColumnStart = 0x01,
  kRowStart = 0x02,
  kWindowHeight = 0x03,
  kWindowWidth = 0x04,
  kHorizontalBlanking = 0x05,
  kVerticalBlanking = 0x06,
  kChipControl = 0x07,
  kCoarseShutterWidth = 0x0B,
  kReset = 0x0C,
  kAnalogGain = 0x35,
  kAecAgcEnable = 0xAF,
  kFineShutterWidth = 0xD5,
};

[[nodiscard]] constexpr std::uint8_t reg(Reg r) noexcept {
  return static_cast<std::uint8_t>(r);
}

inline constexpr std::uint16_t kChipVersion = 0x1324;
inline constexpr std::uint16_t kChipControlDefault = 0x0388;

// CHIP_CONTROL fields.
inline constexpr std::uint16_t kChipControlModeShift = 3;
inline constexpr std::uint16_t kChipControlModeMask = 0x0018;
inline constexpr std::uint16_t kChipControlMaster = 1;
inline constexpr std::uint16_t kChipControlSnapshot = 3;
inline constexpr std::uint16_t kChipControlParallelOut = 0x0080;
inline constexpr std::uint16_t kChipControlSimultaneous = 0x0100;
inline constexpr std::uint16_t kChipControlReserved9 = 0x0200;  // reads 1 after reset
inline constexpr std::uint16_t kChipControlContextB = 0x8000;

// RESET fields.
inline constexpr std::uint16_t kResetSoft = 0x0001;

// AEC_AGC_ENABLE fields (context A).
inline constexpr std::uint16_t kAecEnableA = 0x0001;
inline constexpr std::uint16_t kAgcEnableA = 0x0002;

// Ranges.
inline constexpr std::uint16_t kMaxWidth = 752;
inline constexpr std::uint16_t kMaxHeight = 480;
inline constexpr std::uint16_t kMinHorizontalBlanking = 61;
inline constexpr std::uint16_t kMaxHorizontalBlanking = 1023;
inline constexpr std::uint16_t kMinRowTime = 690;
inline constexpr std::uint16_t kMinVerticalBlanking = 4;
inline constexpr std::uint16_t kMaxVerticalBlanking = 3000;
inline constexpr std::uint16_t kMaxCoarseShutter = 32765;
inline constexpr std::uint16_t kMinAnalogGain = 16;
inline constexpr std::uint16_t kMaxAnalogGain = 64;

// Frame timing constant of the "Frame Time" table (pixel clocks).
inline constexpr std::int64_t kFrameOverheadPx = 4;

}  // namespace gici::mt9v034
