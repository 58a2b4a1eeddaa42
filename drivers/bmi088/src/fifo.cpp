#include "gici/bmi088/fifo.hpp"

namespace gici::bmi088 {
namespace {

RawVector vector_at(std::span<const std::uint8_t> b, std::size_t at) {
  return RawVector{le16(b[at], b[at + 1]), le16(b[at + 2], b[at + 3]), le16(b[at + 4], b[at + 5])};
}

}  // namespace

Status parse_accel_fifo(std::span<const std::uint8_t> burst, AccelFifoBatch& out,
                        std::string_view source) {
  out.sample_count = 0;
  out.skip_frames = out.skipped_frames = out.sensortime_frames = out.sensortime = 0;
  out.config_change_frames = out.drop_frames = out.truncated_frames = 0;
  out.bytes_used = out.error_offset = 0;
  std::size_t at = 0;
  while (at < burst.size()) {
    const std::uint8_t header = burst[at];
    if (header == kFrameOverread)
      break;
    std::size_t payload = 0;
    const bool accel = (header & 0xFCu) == kFrameAccel;  // tag bits [1:0] free
    if (accel)
      payload = 6;
    else if (header == kFrameSkip || header == kFrameConfigChange || header == kFrameDrop)
      payload = 1;
    else if (header == kFrameSensortime)
      payload = 3;
    else {
      out.bytes_used = at;
      out.error_offset = at;
      return make_error(Errc::kParse, "{}: unknown frame header 0x{:02x} at offset {} of {}",
                        source, header, at, burst.size());
    }
    if (burst.size() - at - 1 < payload) {
      ++out.truncated_frames;
      at = burst.size();
      break;
    }
    const std::size_t p = at + 1;
    if (accel) {
      if (out.sample_count < out.samples.size())
        out.samples[out.sample_count++] = vector_at(burst, p);
      else
        ++out.truncated_frames;  // only bursts longer than kAccBurstBytes get here
    } else if (header == kFrameSkip) {
      ++out.skip_frames;
      out.skipped_frames += burst[p];
    } else if (header == kFrameSensortime) {
      ++out.sensortime_frames;
      out.sensortime = static_cast<std::uint32_t>(burst[p]) |
                       (static_cast<std::uint32_t>(burst[p + 1]) << 8) |
                       (static_cast<std::uint32_t>(burst[p + 2]) << 16);
    } else if (header == kFrameConfigChange) {
      ++out.config_change_frames;
    } else {
      ++out.drop_frames;
    }
    at = p + payload;
  }
  out.bytes_used = at;
  return Status::success();
}

Status parse_gyro_fifo(std::span<const std::uint8_t> burst, GyroFifoBatch& out,
                       std::string_view source) {
  out.sample_count = 0;
  const std::size_t frames = burst.size() / kGyroFrameBytes;
  out.truncated_frames = burst.size() % kGyroFrameBytes != 0 ? 1 : 0;
  const std::size_t kept = frames < out.samples.size() ? frames : out.samples.size();
  for (std::size_t i = 0; i < kept; ++i)
    out.samples[i] = vector_at(burst, i * kGyroFrameBytes);
  out.sample_count = kept;
  if (frames > kept) {
    return make_error(Errc::kOverflow, "{}: {} frames in a burst of {} bytes, at most {}", source,
                      frames, burst.size(), out.samples.size());
  }
  return Status::success();
}

}  // namespace gici::bmi088
