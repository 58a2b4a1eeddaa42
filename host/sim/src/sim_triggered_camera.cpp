#include "gici/sim/sim_triggered_camera.hpp"

#include <algorithm>
#include <limits>
#include <utility>

namespace gici::sim {

SimTriggeredCamera::SimTriggeredCamera(SimClock& clock, std::shared_ptr<SimMt9v034> sensor,
                                       std::shared_ptr<SimCamera> capture,
                                       std::vector<std::int64_t> trigger_ns, std::vector<bool> lost,
                                       bool lossless, Bound bound, std::function<void()> wake)
    : clock_(clock),
      sensor_(std::move(sensor)),
      capture_(std::move(capture)),
      trigger_ns_(std::move(trigger_ns)),
      lost_(std::move(lost)),
      lossless_(lossless),
      bound_(std::move(bound)),
      wake_(std::move(wake)) {}

std::int64_t SimTriggeredCamera::next_event_ns() {
  const std::int64_t t_trigger =
      next_ < trigger_ns_.size() ? trigger_ns_[next_] : hal::kWaitForever;
  return std::min(t_trigger, sensor_->next_stamp_ns());
}

Result<bool> SimTriggeredCamera::play(std::int64_t now_ns) {
  for (;;) {
    const std::int64_t t_stamp = sensor_->next_stamp_ns();
    const std::int64_t t_trigger =
        next_ < trigger_ns_.size() ? trigger_ns_[next_] : hal::kWaitForever;
    if (t_stamp <= t_trigger && t_stamp <= now_ns) {
      if (lossless_ && capture_->free_buffers() == 0)
        return true;
      auto fed = sensor_->feed(*capture_, t_stamp);
      if (!fed.ok())
        return fed.error();
      continue;
    }
    if (t_trigger > now_ns)
      break;
    if (next_ < lost_.size() && lost_[next_]) {
      GICI_RETURN_IF_ERROR(capture_->lose_frame(t_trigger));
    } else {
      sensor_->trigger(t_trigger);
      triggered_.fetch_add(1, std::memory_order_relaxed);
    }
    ++next_;
  }
  if (!closed_ && next_ == trigger_ns_.size() && sensor_->next_stamp_ns() == hal::kWaitForever) {
    capture_->close_input();
    closed_ = true;
  }
  return false;
}

Result<hal::FrameView> SimTriggeredCamera::next_frame(std::int64_t timeout_ns) {
  if (timeout_ns < 0)
    return make_error(Errc::kInvalidArgument, "{}: negative timeout {} ns", name(), timeout_ns);
  std::int64_t timeout = timeout_ns;
  if (bound_) {
    const std::optional<std::int64_t> t = bound_(timeout_ns, cancelled_, reached_);
    if (t)
      timeout = *t;
  }
  const std::int64_t deadline_ns = hal::deadline_after(clock_.now(), timeout);
  for (;;) {
    if (cancelled_.load(std::memory_order_acquire))
      return make_error(Errc::kEndOfStream, "{}: cancelled", name());
    const std::int64_t now_ns = clock_.now();
    auto held = play(now_ns);
    if (!held.ok())
      return held.error();
    auto frame = capture_->next_frame(0);
    if (frame.ok() || frame.error().code() != Errc::kTimeout) {
      if (!frame.ok() && frame.error().code() == Errc::kEndOfStream) {
        done_.store(true, std::memory_order_release);
        if (wake_)
          wake_();
      }
      return frame;
    }
    if (*held)
      return make_error(Errc::kOverflow, "{}: a frame waits for a free buffer", name());
    if (now_ns >= deadline_ns) {
      reached_ = deadline_ns;
      progress_.store(deadline_ns, std::memory_order_release);
      if (wake_)
        wake_();
      return make_error(Errc::kTimeout, "{}: no frame within {} ns", name(), timeout);
    }
    const auto cancelled = [this] { return cancelled_.load(std::memory_order_acquire); };
    if (clock_.wait_until(std::min(next_event_ns(), deadline_ns), cancelled) ==
        WaitOutcome::kShutdown)
      return make_error(Errc::kEndOfStream, "{}: clock shut down", name());
  }
}

void SimTriggeredCamera::cancel() {
  cancelled_.store(true, std::memory_order_release);
  capture_->cancel();
  clock_.notify();
  if (wake_)
    wake_();
}

}  // namespace gici::sim
