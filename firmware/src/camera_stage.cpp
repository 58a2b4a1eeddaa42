#include "gici/fw/camera_stage.hpp"

namespace gici::fw {

CameraReader::CameraReader(hal::CameraSource& camera, CameraRing& ring, WakeSignal& data_ready,
                           WakeSignal& released, const mt9v034::FrameTiming& timing,
                           mt9v034::Mt9v034* sensor)
    : camera_(camera),
      ring_(ring),
      data_ready_(data_ready),
      released_(released),
      timing_(sensor != nullptr ? sensor->frame_timing() : timing),
      sensor_(sensor) {}

Status CameraReader::step(std::int64_t timeout_ns) {
  // The ticket is taken before asking for a frame, so a release between a
  // "every buffer held" answer and the wait below still wakes the wait.
  const WakeSignal::Ticket ticket = released_.prepare_wait();
  auto frame = camera_.next_frame(timeout_ns);
  if (!frame.ok()) {
    const Errc code = frame.error().code();
    if (code == Errc::kOverflow && !stop_.load(std::memory_order_acquire)) {
      starved_.fetch_add(1, std::memory_order_relaxed);
      data_ready_.notify();  // the consumer may be asleep on a stale ticket
      released_.wait(ticket);
      return Status::success();
    }
    released_.cancel_wait();
    if (code == Errc::kEndOfStream)
      return frame.error();
    if (code == Errc::kTimeout) {
      timeouts_.fetch_add(1, std::memory_order_relaxed);
    } else if (code != Errc::kOverflow) {
      source_errors_.fetch_add(1, std::memory_order_relaxed);
    }
    return Status::success();
  }
  released_.cancel_wait();
  const hal::FrameView& view = *frame;
  frames_.fetch_add(1, std::memory_order_relaxed);
  std::uint64_t gap = 0;
  if (have_last_ && view.sequence > last_sequence_ + 1)
    gap = view.sequence - last_sequence_ - 1;
  have_last_ = true;
  last_sequence_ = view.sequence;
  if (gap > 0)
    dropped_sensor_.fetch_add(gap, std::memory_order_relaxed);

  if (sensor_ != nullptr)
    timing_ = sensor_->frame_timing();  // exposure changes made since the last frame
  CameraFrame out;
  out.sequence = view.sequence;
  out.stamp_ns = view.t_ns;
  out.exposure_ns = timing_.exposure_ns;
  out.exposure_exact = timing_.exposure_exact;
  out.exposure_mid_ns = mt9v034::exposure_mid_ns(view.t_ns, view.timestamp_kind, timing_);
  out.dropped_before = gap;
  out.view = view;
  if (ring_.try_push(out)) {
    pushed_.fetch_add(1, std::memory_order_relaxed);
    data_ready_.notify();
  } else {
    dropped_full_.fetch_add(1, std::memory_order_relaxed);
    if (!camera_.release(view).ok())
      release_errors_.fetch_add(1, std::memory_order_relaxed);
  }
  if (sensor_ != nullptr && !sensor_->service().ok())
    sensor_errors_.fetch_add(1, std::memory_order_relaxed);
  return Status::success();
}

Status CameraReader::run(std::int64_t timeout_ns) {
  while (!stop_.load(std::memory_order_acquire)) {
    const Status status = step(timeout_ns);
    if (!status.ok())
      return status.error().code() == Errc::kEndOfStream ? Status::success() : status;
  }
  return Status::success();
}

void CameraReader::stop() noexcept {
  stop_.store(true, std::memory_order_release);
  camera_.cancel();
  released_.notify();
}

CameraReaderStats CameraReader::stats() const noexcept {
  CameraReaderStats s;
  s.frames = frames_.load(std::memory_order_relaxed);
  s.pushed = pushed_.load(std::memory_order_relaxed);
  s.dropped_sensor = dropped_sensor_.load(std::memory_order_relaxed);
  s.dropped_ring_full = dropped_full_.load(std::memory_order_relaxed);
  s.timeouts = timeouts_.load(std::memory_order_relaxed);
  s.starved = starved_.load(std::memory_order_relaxed);
  s.source_errors = source_errors_.load(std::memory_order_relaxed);
  s.release_errors = release_errors_.load(std::memory_order_relaxed);
  s.sensor_errors = sensor_errors_.load(std::memory_order_relaxed);
  return s;
}

CameraFrameSink::CameraFrameSink(CameraRing& ring, hal::CameraSource& camera, WakeSignal& released,
                                 std::size_t max_backlog_frames)
    : ring_(ring),
      camera_(camera),
      released_(released),
      max_backlog_(max_backlog_frames < 1 ? 1 : max_backlog_frames) {}

Status CameraFrameSink::release(const CameraFrame& frame) noexcept {
  const Status status = camera_.release(frame.view);
  if (status.ok()) {
    ++counts_.released;
  } else {
    ++counts_.release_errors;
  }
  released_.notify();
  return status;
}

bool CameraFrameSink::take(CameraFrame& out) noexcept {
  while (ring_.size_approx() > max_backlog_) {
    CameraFrame* oldest = ring_.front();
    if (oldest == nullptr)
      break;
    const hal::FrameView view = oldest->view;
    ring_.pop();
    ++counts_.dropped_late;
    if (!camera_.release(view).ok())
      ++counts_.release_errors;
    released_.notify();
  }
  CameraFrame* next = ring_.front();
  if (next == nullptr)
    return false;
  out = *next;
  ring_.pop();
  ++counts_.taken;
  if (counts_.taken == 1) {
    counts_.first_mid_ns = out.exposure_mid_ns;
  } else {
    if (out.exposure_mid_ns <= counts_.last_mid_ns)
      ++counts_.non_increasing;
    if (out.sequence > last_sequence_ + 1)
      counts_.sequence_gaps += out.sequence - last_sequence_ - 1;
  }
  counts_.last_mid_ns = out.exposure_mid_ns;
  last_sequence_ = out.sequence;
  have_last_ = true;
  return true;
}

std::size_t CameraFrameSink::drain() noexcept {
  std::size_t n = 0;
  CameraFrame frame;
  while (take(frame)) {
    (void)release(frame);
    ++n;
  }
  return n;
}

}  // namespace gici::fw
