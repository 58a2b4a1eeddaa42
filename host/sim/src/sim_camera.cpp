#include "gici/sim/sim_camera.hpp"

#include <algorithm>

namespace gici::sim {

SimCamera::SimCamera(std::string name, SimClock& clock, const hal::CameraConfig& config,
                     hal::FrameTimestamp timestamp_kind)
    : name_(std::move(name)),
      clock_(clock),
      width_px_(config.width_px),
      height_px_(config.height_px),
      timestamp_kind_(timestamp_kind),
      buffers_(std::max<std::uint32_t>(config.buffer_count, 1)) {
  for (Buffer& b : buffers_)
    b.pixels.resize(std::size_t{width_px_} * height_px_);
}

void SimCamera::bump() {
  generation_.fetch_add(1);
  clock_.notify();
}

Status SimCamera::push_frame(std::int64_t t_ns, std::span<const std::uint8_t> pixels) {
  const std::size_t frame_bytes = std::size_t{width_px_} * height_px_;
  if (pixels.size() != frame_bytes) {
    return make_error(Errc::kInvalidArgument, "{}: frame of {} bytes, expected {}x{} = {}", name_,
                      pixels.size(), width_px_, height_px_, frame_bytes);
  }
  {
    std::lock_guard lock(mutex_);
    if (next_sequence_ > 0 && t_ns < last_pushed_ns_) {
      return make_error(Errc::kInvalidArgument, "{}: frame at {} ns before previous at {} ns",
                        name_, t_ns, last_pushed_ns_);
    }
    last_pushed_ns_ = t_ns;
    const std::uint64_t sequence = next_sequence_++;
    const auto free = std::find_if(buffers_.begin(), buffers_.end(),
                                   [](const Buffer& b) { return b.state == BufferState::kFree; });
    if (free == buffers_.end()) {
      dropped_.fetch_add(1);
      return Status::success();
    }
    std::copy(pixels.begin(), pixels.end(), free->pixels.begin());
    free->state = BufferState::kQueued;
    free->t_ns = t_ns;
    free->sequence = sequence;
  }
  bump();
  return Status::success();
}

Status SimCamera::lose_frame(std::int64_t t_ns) {
  std::lock_guard lock(mutex_);
  if (next_sequence_ > 0 && t_ns < last_pushed_ns_) {
    return make_error(Errc::kInvalidArgument, "{}: lost frame at {} ns before previous at {} ns",
                      name_, t_ns, last_pushed_ns_);
  }
  last_pushed_ns_ = t_ns;
  ++next_sequence_;
  lost_.fetch_add(1);
  return Status::success();
}

std::size_t SimCamera::free_buffers() const {
  std::lock_guard lock(mutex_);
  return static_cast<std::size_t>(
      std::count_if(buffers_.begin(), buffers_.end(),
                    [](const Buffer& b) { return b.state == BufferState::kFree; }));
}

void SimCamera::close_input() {
  {
    std::lock_guard lock(mutex_);
    input_closed_ = true;
  }
  bump();
}

Status SimCamera::start() {
  std::lock_guard lock(mutex_);
  started_ = true;
  return Status::success();
}

Status SimCamera::stop() {
  {
    std::lock_guard lock(mutex_);
    started_ = false;
    for (Buffer& b : buffers_) {
      if (b.state == BufferState::kQueued)
        b.state = BufferState::kFree;
    }
  }
  bump();
  return Status::success();
}

int SimCamera::first_queued_locked() const {
  int best = -1;
  for (std::size_t i = 0; i < buffers_.size(); ++i) {
    const Buffer& b = buffers_[i];
    if (b.state != BufferState::kQueued)
      continue;
    if (best < 0 || b.sequence < buffers_[static_cast<std::size_t>(best)].sequence) {
      best = static_cast<int>(i);
    }
  }
  return best;
}

hal::FrameView SimCamera::view_of(std::uint32_t index) const {
  const Buffer& b = buffers_[index];
  return hal::FrameView{b.pixels, width_px_,  height_px_, width_px_,
                        b.t_ns,   b.sequence, index,      timestamp_kind_};
}

Result<hal::FrameView> SimCamera::next_frame(std::int64_t timeout_ns) {
  if (timeout_ns < 0) {
    return make_error(Errc::kInvalidArgument, "{}: negative timeout {} ns", name_, timeout_ns);
  }
  const std::int64_t deadline_ns = hal::deadline_after(clock_.now(), timeout_ns);
  for (;;) {
    std::int64_t due_ns = hal::kWaitForever;
    std::uint64_t seen = 0;
    {
      std::lock_guard lock(mutex_);
      if (cancelled_.load())
        return make_error(Errc::kEndOfStream, "{}: cancelled", name_);
      if (!started_)
        return make_error(Errc::kInvalidArgument, "{}: not started", name_);
      const int first = first_queued_locked();
      const std::int64_t now_ns = clock_.now();
      if (first >= 0) {
        Buffer& b = buffers_[static_cast<std::size_t>(first)];
        if (b.t_ns <= now_ns) {
          b.state = BufferState::kLent;
          return view_of(static_cast<std::uint32_t>(first));
        }
        due_ns = b.t_ns;
      } else if (input_closed_) {
        return make_error(Errc::kEndOfStream, "{}: end of input", name_);
      } else if (std::all_of(buffers_.begin(), buffers_.end(),
                             [](const Buffer& b) { return b.state == BufferState::kLent; })) {
        return make_error(Errc::kOverflow, "{}: all {} buffers are held by the caller", name_,
                          buffers_.size());
      }
      if (now_ns >= deadline_ns) {
        return make_error(Errc::kTimeout, "{}: no frame within {} ns", name_, timeout_ns);
      }
      seen = generation_.load();
    }
    const auto changed = [this, seen] { return generation_.load() != seen; };
    if (clock_.wait_until(std::min(due_ns, deadline_ns), changed) == WaitOutcome::kShutdown) {
      return make_error(Errc::kEndOfStream, "{}: clock shut down", name_);
    }
  }
}

Status SimCamera::release(const hal::FrameView& frame) {
  {
    std::lock_guard lock(mutex_);
    if (frame.buffer_index >= buffers_.size() ||
        buffers_[frame.buffer_index].state != BufferState::kLent ||
        buffers_[frame.buffer_index].sequence != frame.sequence) {
      return make_error(Errc::kInvalidArgument, "{}: release of frame {} (buffer {}) not lent out",
                        name_, frame.sequence, frame.buffer_index);
    }
    buffers_[frame.buffer_index].state = BufferState::kFree;
  }
  bump();
  return Status::success();
}

void SimCamera::cancel() {
  cancelled_.store(true);
  bump();
}

}  // namespace gici::sim
