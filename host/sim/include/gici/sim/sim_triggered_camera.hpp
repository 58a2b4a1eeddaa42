// The board's camera in a replay: the MT9V034 model in snapshot mode,
// triggered at the recording's frame times, its frames captured by a
// SimCamera (zero-copy buffers), behind the hal::CameraSource a camera thread
// reads.
//
// next_frame() plays the board's part in board-time order: the exposure
// pulse of each scheduled frame at its time (SimMt9v034::trigger), the
// sensor's readout into the capture at the frame's stamp (SimMt9v034::feed),
// and hands out the oldest captured frame. Frames marked lost (a link fault)
// never reach the capture: their sequence number is used up
// (SimCamera::lose_frame), so the reader counts the gap.
//
// Lossless (an as-fast-as-possible replay): a frame due while every buffer is
// queued or lent out is held back, and next_frame() returns Errc::kOverflow
// until the consumer releases one (the reader waits on its release signal);
// nothing is dropped for lack of buffers, so the run repeats exactly. Real
// time: the capture drops such a frame as V4L2 does (SimCamera counts it).
//
// Pacing (lossless replay): `bound` limits each wait to the time the other
// inputs have reached (see gici-fw's ImuPacer); progress_ns() is how far the
// schedule has been played.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <limits>
#include <memory>
#include <optional>
#include <string_view>
#include <vector>

#include "gici/hal/camera.hpp"
#include "gici/sim/sim_camera.hpp"
#include "gici/sim/sim_clock.hpp"
#include "gici/sim/sim_mt9v034.hpp"

namespace gici::sim {

class SimTriggeredCamera final : public hal::CameraSource {
 public:
  // (timeout, cancelled flag, time reached) -> the timeout to wait with, or
  // nullopt when unpaced.
  using Bound = std::function<std::optional<std::int64_t>(std::int64_t, const std::atomic<bool>&,
                                                          std::int64_t)>;

  // `trigger_ns`: exposure start of each frame, board time, increasing;
  // `lost[k]`: frame k never reaches the capture (empty = none lost).
  SimTriggeredCamera(SimClock& clock, std::shared_ptr<SimMt9v034> sensor,
                     std::shared_ptr<SimCamera> capture, std::vector<std::int64_t> trigger_ns,
                     std::vector<bool> lost, bool lossless, Bound bound = {},
                     std::function<void()> wake = {});

  Status start() override { return capture_->start(); }
  Status stop() override { return capture_->stop(); }
  Result<hal::FrameView> next_frame(std::int64_t timeout_ns) override;
  Status release(const hal::FrameView& frame) override { return capture_->release(frame); }
  void cancel() override;
  [[nodiscard]] std::string_view name() const noexcept override { return capture_->name(); }

  [[nodiscard]] std::int64_t progress_ns() const noexcept { return progress_.load(); }
  [[nodiscard]] bool done() const noexcept { return done_.load(); }
  [[nodiscard]] std::uint64_t triggered() const noexcept { return triggered_.load(); }
  [[nodiscard]] std::uint64_t lost() const noexcept { return capture_->lost_frames(); }
  [[nodiscard]] std::uint64_t capture_dropped() const noexcept {
    return capture_->dropped_frames();
  }
  [[nodiscard]] std::size_t scheduled() const noexcept { return trigger_ns_.size(); }

 private:
  // Plays triggers and readouts up to now_ns; true when a frame is held back
  // for want of a buffer (lossless).
  Result<bool> play(std::int64_t now_ns);
  [[nodiscard]] std::int64_t next_event_ns();

  SimClock& clock_;
  std::shared_ptr<SimMt9v034> sensor_;
  std::shared_ptr<SimCamera> capture_;
  const std::vector<std::int64_t> trigger_ns_;
  const std::vector<bool> lost_;
  const bool lossless_;
  Bound bound_;
  std::function<void()> wake_;
  std::size_t next_ = 0;  // next trigger to play
  std::int64_t reached_ = std::numeric_limits<std::int64_t>::min();
  std::atomic<std::int64_t> progress_{std::numeric_limits<std::int64_t>::min()};
  std::atomic<bool> done_{false};
  std::atomic<bool> cancelled_{false};
  std::atomic<std::uint64_t> triggered_{0};
  bool closed_ = false;
};

}  // namespace gici::sim
