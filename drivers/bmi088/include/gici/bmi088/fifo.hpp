// BMI088 FIFO frame parsers (accelerometer header mode, gyroscope stream frames).
//
// Both decode a burst read into a caller-owned fixed-capacity batch: nothing
// is allocated, nothing is read past the input. Frame formats: registers.hpp.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>

#include "gici/bmi088/registers.hpp"
#include "gici/core/result.hpp"

namespace gici::bmi088 {

struct RawVector {
  std::int16_t x = 0;
  std::int16_t y = 0;
  std::int16_t z = 0;
};

// An axis at the full-scale code: the input was beyond the range (clipped).
[[nodiscard]] constexpr bool at_full_scale(const RawVector& v) noexcept {
  constexpr auto limit = [](std::int16_t a) { return a == INT16_MAX || a == INT16_MIN; };
  return limit(v.x) || limit(v.y) || limit(v.z);
}

// Largest accelerometer burst: the whole FIFO plus the sensortime frame.
inline constexpr std::size_t kAccBurstBytes = kAccFifoBytes + 4;
inline constexpr std::size_t kAccMaxFrames = kAccBurstBytes / kAccFrameBytes + 1;

struct AccelFifoBatch {
  std::array<RawVector, kAccMaxFrames> samples{};
  std::size_t sample_count = 0;
  // A skip frame means the FIFO overflowed and frames were lost.
  std::uint32_t skip_frames = 0;
  std::uint32_t skipped_frames = 0;  // sum of the skip frames' counts
  std::uint32_t sensortime_frames = 0;
  std::uint32_t sensortime = 0;  // of the last sensortime frame (24 bits)
  std::uint32_t config_change_frames = 0;
  std::uint32_t drop_frames = 0;
  std::uint32_t truncated_frames = 0;  // a frame cut by the end of the burst
  std::size_t bytes_used = 0;          // up to the over-read marker or the end
  std::size_t error_offset = 0;        // offset of an unknown header (when the parse failed)
};

// Parses an accelerometer FIFO burst. Stops at the over-read header 0x80 or at
// the end of the input; a frame cut by the end is counted in
// truncated_frames (not an error: the burst was sized from FIFO_LENGTH, which
// counts whole frames only). An unknown header ends the parse with
// Errc::kParse naming `source` and the offset; the frames before it are kept.
Status parse_accel_fifo(std::span<const std::uint8_t> burst, AccelFifoBatch& out,
                        std::string_view source = "bmi088 accel fifo");

struct GyroFifoBatch {
  std::array<RawVector, kGyroFifoFrames> samples{};
  std::size_t sample_count = 0;
  std::uint32_t truncated_frames = 0;  // trailing bytes that do not make a frame
};

// Parses a gyroscope FIFO burst of 6-byte frames. More than kGyroFifoFrames
// frames is Errc::kOverflow (the first kGyroFifoFrames are kept).
Status parse_gyro_fifo(std::span<const std::uint8_t> burst, GyroFifoBatch& out,
                       std::string_view source = "bmi088 gyro fifo");

[[nodiscard]] constexpr std::int16_t le16(std::uint8_t lsb, std::uint8_t msb) noexcept {
  return static_cast<std::int16_t>(static_cast<std::uint16_t>(lsb | (msb << 8)));
}

}  // namespace gici::bmi088
