// A simulated camera with a fixed pool of frame buffers (zero-copy hand-out).
//
// The feeder pushes frames with their board time; a frame becomes available to
// next_frame() when the SimClock reaches its time. As with V4L2, a frame pushed
// while every buffer is queued or lent out is dropped: its sequence number is
// used up and dropped_frames() counts it.
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <mutex>
#include <span>
#include <string>
#include <vector>

#include "gici/hal/board.hpp"
#include "gici/hal/camera.hpp"
#include "gici/sim/sim_clock.hpp"

namespace gici::sim {

class SimCamera final : public hal::CameraSource {
 public:
  // Width, height and buffer count come from the board entry (all buffers are
  // allocated here).
  SimCamera(std::string name, SimClock& clock, const hal::CameraConfig& config,
            hal::FrameTimestamp timestamp_kind = hal::FrameTimestamp::kEndOfFrame);

  // Feeding side (any thread). pixels must be width * height bytes, rows
  // packed; frames must come in time order.
  Status push_frame(std::int64_t t_ns, std::span<const std::uint8_t> pixels);
  // After the queued frames, next_frame() returns Errc::kEndOfStream.
  void close_input();
  [[nodiscard]] std::uint64_t dropped_frames() const noexcept { return dropped_.load(); }
  // A frame lost before the capture (a link fault): its sequence number is
  // used up, so the reader sees the gap; counted by lost_frames().
  Status lose_frame(std::int64_t t_ns);
  [[nodiscard]] std::uint64_t lost_frames() const noexcept { return lost_.load(); }
  // Buffers neither queued nor lent out.
  [[nodiscard]] std::size_t free_buffers() const;

  Status start() override;
  Status stop() override;
  Result<hal::FrameView> next_frame(std::int64_t timeout_ns) override;
  Status release(const hal::FrameView& frame) override;
  void cancel() override;
  [[nodiscard]] std::string_view name() const noexcept override { return name_; }

 private:
  enum class BufferState : std::uint8_t { kFree, kQueued, kLent };
  struct Buffer {
    std::vector<std::uint8_t> pixels;
    BufferState state = BufferState::kFree;
    std::int64_t t_ns = 0;
    std::uint64_t sequence = 0;
  };
  [[nodiscard]] hal::FrameView view_of(std::uint32_t index) const;
  // Index of the queued frame due first, or -1.
  [[nodiscard]] int first_queued_locked() const;
  void bump();

  const std::string name_;
  SimClock& clock_;
  const std::uint32_t width_px_;
  const std::uint32_t height_px_;
  const hal::FrameTimestamp timestamp_kind_;
  mutable std::mutex mutex_;
  std::vector<Buffer> buffers_;
  std::uint64_t next_sequence_ = 0;
  std::int64_t last_pushed_ns_ = 0;
  bool started_ = false;
  bool input_closed_ = false;
  std::atomic<std::uint64_t> dropped_{0};
  std::atomic<std::uint64_t> lost_{0};
  std::atomic<bool> cancelled_{false};
  std::atomic<std::uint64_t> generation_{0};
};

}  // namespace gici::sim
