#include "gici/fw/imu_stage.hpp"

#include <algorithm>
#include <span>

namespace gici::fw {
namespace {

// v = C v for the accelerometer and the gyro (C row-major).
void rotate(const std::array<double, 9>& c, ImuSample* s) noexcept {
  const auto apply = [&c](std::array<double, 3>& v) {
    const std::array<double, 3> in = v;
    for (std::size_t r = 0; r < 3; ++r)
      v[r] = c[3 * r] * in[0] + c[3 * r + 1] * in[1] + c[3 * r + 2] * in[2];
  };
  apply(s->accel_m_s2);
  apply(s->gyro_rad_s);
}

}  // namespace

ImuReader::ImuReader(bmi088::Bmi088& imu, ImuRing& ring, WakeSignal& data_ready, WakeSignal& space,
                     ImuFullRingPolicy policy, std::int64_t begin_ns, std::int64_t end_ns)
    : imu_(imu),
      ring_(ring),
      data_ready_(data_ready),
      space_(space),
      policy_(policy),
      begin_ns_(begin_ns),
      end_ns_(end_ns) {}

bool ImuReader::wait_for_space() noexcept {
  waits_.fetch_add(1, std::memory_order_relaxed);
  for (;;) {
    const WakeSignal::Ticket ticket = space_.prepare_wait();
    if (stop_.load(std::memory_order_acquire)) {
      space_.cancel_wait();
      return false;
    }
    if (ring_.size_approx() < ring_.capacity()) {
      space_.cancel_wait();
      return true;
    }
    data_ready_.notify();  // the consumer may be asleep on a stale ticket
    space_.wait(ticket);
  }
}

Status ImuReader::step(std::int64_t timeout_ns) {
  if (hold_clock_ != nullptr) {
    const std::int64_t now = hold_clock_->now();
    if (now >= hold_begin_ns_ && now < hold_end_ns_) {
      held_.fetch_add(1, std::memory_order_relaxed);
      return hold_clock_->sleep_until(std::min(hold_end_ns_, now + hold_step_ns_));
    }
  }
  reads_.fetch_add(1, std::memory_order_relaxed);
  auto n = imu_.read(std::span<ImuSample>(batch_.data(), batch_.size()), timeout_ns);
  if (!n.ok()) {
    if (n.error().code() == Errc::kEndOfStream)
      return n.error();
    empty_reads_.fetch_add(1, std::memory_order_relaxed);  // a failed bring-up step: retried
    return Status::success();
  }
  if (*n == 0)
    empty_reads_.fetch_add(1, std::memory_order_relaxed);
  samples_.fetch_add(*n, std::memory_order_relaxed);
  bool pushed_any = false;
  for (std::size_t i = 0; i < *n; ++i) {
    ImuSample s = batch_[i];
    if (s.accel_clipped || s.gyro_clipped) {
      clipped_.fetch_add(1, std::memory_order_relaxed);
      if (bridge(&s))
        bridged_.fetch_add(1, std::memory_order_relaxed);
    } else {
      last_accel_m_s2_ = s.accel_m_s2;
      last_gyro_rad_s_ = s.gyro_rad_s;
      have_accel_ = have_gyro_ = true;
    }
    if (rotate_)
      rotate(c_body_sensor_, &s);
    if (s.t.ns() > end_ns_) {
      past_end_.store(true, std::memory_order_release);
      outside_.fetch_add(1, std::memory_order_relaxed);
      continue;
    }
    if (s.t.ns() < begin_ns_) {
      outside_.fetch_add(1, std::memory_order_relaxed);
      continue;
    }
    if (policy_ == ImuFullRingPolicy::kWait && ring_.size_approx() >= ring_.capacity()) {
      if (pushed_any)
        data_ready_.notify();
      if (!wait_for_space())
        return Status::success();
    }
    if (ring_.try_push(s)) {
      pushed_.fetch_add(1, std::memory_order_relaxed);
      pushed_any = true;
    } else {
      dropped_.fetch_add(1, std::memory_order_relaxed);
    }
    // The export's copy: never waited for (a full export ring counts the
    // sample in its overflow counter).
    if (export_ring_ != nullptr && export_ring_->try_push(s))
      export_ready_->notify();
  }
  if (pushed_any)
    data_ready_.notify();
  return Status::success();
}

void ImuReader::set_mounting(const std::array<double, 9>& c_body_sensor) noexcept {
  c_body_sensor_ = c_body_sensor;
  rotate_ = c_body_sensor != std::array<double, 9>{1, 0, 0, 0, 1, 0, 0, 0, 1};
}

bool ImuReader::bridge(ImuSample* s) noexcept {
  bool bridged = true;
  if (s->accel_clipped) {
    bridged = bridged && have_accel_;
    if (have_accel_)
      s->accel_m_s2 = last_accel_m_s2_;
  } else {
    last_accel_m_s2_ = s->accel_m_s2;
    have_accel_ = true;
  }
  if (s->gyro_clipped) {
    bridged = bridged && have_gyro_;
    if (have_gyro_)
      s->gyro_rad_s = last_gyro_rad_s_;
  } else {
    last_gyro_rad_s_ = s->gyro_rad_s;
    have_gyro_ = true;
  }
  return bridged;
}

void ImuReader::set_hold(hal::Clock& clock, std::int64_t begin_ns, std::int64_t end_ns,
                         std::int64_t step_ns) noexcept {
  hold_clock_ = &clock;
  hold_begin_ns_ = begin_ns;
  hold_end_ns_ = end_ns;
  hold_step_ns_ = std::max<std::int64_t>(step_ns, 1);
}

Status ImuReader::run(std::int64_t timeout_ns) {
  while (!stop_.load(std::memory_order_acquire) && !past_end_.load(std::memory_order_acquire)) {
    const Status status = step(timeout_ns);
    if (!status.ok())
      return status.error().code() == Errc::kEndOfStream ? Status::success() : status;
  }
  return Status::success();
}

void ImuReader::stop() noexcept {
  stop_.store(true, std::memory_order_release);
  space_.notify();
}

ImuReaderStats ImuReader::stats() const noexcept {
  ImuReaderStats s;
  s.reads = reads_.load(std::memory_order_relaxed);
  s.empty_reads = empty_reads_.load(std::memory_order_relaxed);
  s.samples = samples_.load(std::memory_order_relaxed);
  s.pushed = pushed_.load(std::memory_order_relaxed);
  s.dropped_full = dropped_.load(std::memory_order_relaxed);
  s.waits_for_space = waits_.load(std::memory_order_relaxed);
  s.outside_window = outside_.load(std::memory_order_relaxed);
  s.held_steps = held_.load(std::memory_order_relaxed);
  s.clipped = clipped_.load(std::memory_order_relaxed);
  s.clipped_bridged = bridged_.load(std::memory_order_relaxed);
  return s;
}

void ImuSampleSink::take() noexcept {
  const ImuSample* s = ring_.front();
  if (s == nullptr)
    return;
  const std::int64_t t = s->t.ns();
  if (counts_.samples == 0) {
    counts_.first_t_ns = t;
  } else {
    if (t <= counts_.last_t_ns)
      ++counts_.non_increasing;
    counts_.max_gap_ns = std::max(counts_.max_gap_ns, t - counts_.last_t_ns);
  }
  counts_.last_t_ns = t;
  for (std::size_t k = 0; k < 3; ++k) {
    counts_.accel_sum[k] += s->accel_m_s2[k];
    counts_.gyro_sum[k] += s->gyro_rad_s[k];
  }
  ++counts_.samples;
  ring_.pop();
  space_.notify();
}

std::size_t ImuSampleSink::drain() noexcept {
  std::size_t n = 0;
  while (ring_.front() != nullptr) {
    take();
    ++n;
  }
  return n;
}

}  // namespace gici::fw
