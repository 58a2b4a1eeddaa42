#include "gici/sim/sim_uart.hpp"

#include <algorithm>

namespace gici::sim {

SimUart::SimUart(std::string name, SimClock& clock, std::uint32_t baud)
    : name_(std::move(name)), clock_(clock), baud_(baud == 0 ? 1 : baud) {}

std::int64_t SimUart::arrival_ns(const Burst& burst, std::size_t index) const noexcept {
  return burst.start_ns + hal::uart_line_time_ns(baud_, static_cast<std::int64_t>(index) + 1);
}

Status SimUart::set_receive_fifo(std::size_t trigger_bytes, int idle_char_times) {
  if (trigger_bytes < 1 || trigger_bytes > 4096) {
    return make_error(Errc::kInvalidArgument,
                      "{}: receive FIFO trigger {} bytes is outside 1..4096", name_, trigger_bytes);
  }
  if (idle_char_times < (trigger_bytes > 1 ? 1 : 0) || idle_char_times > 1000) {
    return make_error(Errc::kInvalidArgument,
                      "{}: receive FIFO idle timeout {} character times is outside {}..1000", name_,
                      idle_char_times, trigger_bytes > 1 ? 1 : 0);
  }
  std::lock_guard lock(mutex_);
  fifo_trigger_ = trigger_bytes;
  fifo_idle_ns_ = hal::uart_line_time_ns(baud_, idle_char_times);
  return Status::success();
}

Status SimUart::schedule(std::int64_t t_ns, std::span<const std::uint8_t> bytes) {
  if (bytes.empty())
    return Status::success();
  {
    std::lock_guard lock(mutex_);
    if (input_closed_) {
      return make_error(Errc::kInvalidArgument, "{}: burst at {} ns after close_input()", name_,
                        t_ns);
    }
    // Drop fully read bursts here, on the feeding side, so read() never frees.
    bursts_.erase(bursts_.begin(), bursts_.begin() + static_cast<std::ptrdiff_t>(read_burst_));
    read_burst_ = 0;
    const std::int64_t start_ns = line_used_ ? std::max(t_ns, line_free_ns_) : t_ns;
    bursts_.push_back(Burst{start_ns, std::vector<std::uint8_t>(bytes.begin(), bytes.end())});
    line_free_ns_ = arrival_ns(bursts_.back(), bytes.size() - 1);
    line_used_ = true;
    pending_ += bytes.size();
  }
  bump();
  return Status::success();
}

void SimUart::close_input() {
  {
    std::lock_guard lock(mutex_);
    input_closed_ = true;
  }
  bump();
}

std::int64_t SimUart::line_free_ns() const {
  std::lock_guard lock(mutex_);
  return line_free_ns_;
}

std::size_t SimUart::pending_bytes() const {
  std::lock_guard lock(mutex_);
  return pending_;
}

std::vector<std::uint8_t> SimUart::written() const {
  std::lock_guard lock(mutex_);
  return written_;
}

void SimUart::bump() {
  generation_.fetch_add(1);
  clock_.notify();
}

bool SimUart::advance(Cursor& c) const noexcept {
  if (c.burst >= bursts_.size())
    return false;
  if (++c.offset == bursts_[c.burst].bytes.size()) {
    ++c.burst;
    c.offset = 0;
  }
  return c.burst < bursts_.size();
}

SimUart::Group SimUart::group_at_locked(Cursor from) const noexcept {
  Group group;
  if (from.burst >= bursts_.size())
    return Group{hal::kWaitForever, 0};
  Cursor c = from;
  std::int64_t t = arrival_ns(bursts_[c.burst], c.offset);
  for (;;) {
    ++group.bytes;
    if (group.bytes == fifo_trigger_) {
      group.handed_on_ns = t;
      return group;
    }
    const std::int64_t timeout_ns = t + fifo_idle_ns_;
    if (!advance(c)) {
      group.handed_on_ns = timeout_ns;
      return group;
    }
    const std::int64_t next = arrival_ns(bursts_[c.burst], c.offset);
    if (next > timeout_ns) {
      group.handed_on_ns = timeout_ns;
      return group;
    }
    t = next;
  }
}

std::size_t SimUart::take_arrived_locked(std::span<std::uint8_t> buf, std::int64_t now_ns,
                                         std::int64_t* t_first_ns) {
  std::size_t count = 0;
  while (count < buf.size() && read_burst_ < bursts_.size()) {
    if (visible_ == 0) {
      const Group group = group_at_locked(Cursor{read_burst_, read_offset_});
      if (group.handed_on_ns > now_ns)
        break;
      visible_ = group.bytes;
    }
    const Burst& burst = bursts_[read_burst_];
    if (count == 0)
      *t_first_ns = arrival_ns(burst, read_offset_);
    buf[count++] = burst.bytes[read_offset_++];
    --visible_;
    if (read_offset_ == burst.bytes.size()) {
      ++read_burst_;
      read_offset_ = 0;
    }
  }
  pending_ -= count;
  return count;
}

std::int64_t SimUart::next_handed_on_locked() const noexcept {
  if (read_burst_ >= bursts_.size())
    return hal::kWaitForever;
  if (visible_ > 0)
    return clock_.now();
  return group_at_locked(Cursor{read_burst_, read_offset_}).handed_on_ns;
}

Result<hal::UartRead> SimUart::read(std::span<std::uint8_t> buf, std::int64_t timeout_ns) {
  if (timeout_ns < 0) {
    return make_error(Errc::kInvalidArgument, "{}: negative read timeout {} ns", name_, timeout_ns);
  }
  const std::int64_t deadline_ns = hal::deadline_after(clock_.now(), timeout_ns);
  for (;;) {
    std::int64_t next_ns = hal::kWaitForever;
    std::uint64_t seen = 0;
    {
      std::lock_guard lock(mutex_);
      if (cancelled_.load())
        return make_error(Errc::kEndOfStream, "{}: read cancelled", name_);
      const std::int64_t now_ns = clock_.now();
      hal::UartRead result{0, now_ns};
      result.bytes = take_arrived_locked(buf, now_ns, &result.t_first_byte_ns);
      if (result.bytes > 0 || buf.empty())
        return result;
      next_ns = next_handed_on_locked();
      if (input_closed_ && next_ns == hal::kWaitForever) {
        return make_error(Errc::kEndOfStream, "{}: end of input", name_);
      }
      if (now_ns >= deadline_ns)
        return result;
      seen = generation_.load();
    }
    const auto changed = [this, seen] { return generation_.load() != seen; };
    if (clock_.wait_until(std::min(next_ns, deadline_ns), changed) == WaitOutcome::kShutdown) {
      return make_error(Errc::kEndOfStream, "{}: clock shut down", name_);
    }
  }
}

Status SimUart::reserve_transmit(std::size_t capacity_bytes) {
  constexpr std::size_t kMaxBytes = std::size_t{1} << 30;
  if (capacity_bytes < 1 || capacity_bytes > kMaxBytes) {
    return make_error(Errc::kInvalidArgument, "{}: transmit store of {} bytes is outside 1..{}",
                      name_, capacity_bytes, kMaxBytes);
  }
  std::lock_guard lock(mutex_);
  written_.reserve(std::max(capacity_bytes, written_.size()));
  transmit_capacity_ = std::max(capacity_bytes, written_.size());
  return Status::success();
}

std::uint64_t SimUart::transmit_dropped() const {
  std::lock_guard lock(mutex_);
  return transmit_dropped_;
}

Status SimUart::write(std::span<const std::uint8_t> data) {
  std::lock_guard lock(mutex_);
  std::size_t n = data.size();
  if (transmit_capacity_ > 0)
    n = std::min(n, transmit_capacity_ - written_.size());
  written_.insert(written_.end(), data.begin(), data.begin() + static_cast<std::ptrdiff_t>(n));
  if (n < data.size()) {
    transmit_dropped_ += data.size() - n;
    return make_error(Errc::kOverflow, "{}: transmit store full ({} bytes), {} bytes dropped",
                      name_, transmit_capacity_, data.size() - n);
  }
  return Status::success();
}

void SimUart::cancel() {
  cancelled_.store(true);
  bump();
}

}  // namespace gici::sim
