#include "gici/sim/sim_gpio.hpp"

#include <algorithm>

namespace gici::sim {

SimInterruptLine::SimInterruptLine(std::string name, SimClock& clock, CatchUp catch_up)
    : name_(std::move(name)), clock_(clock), catch_up_(std::move(catch_up)) {}

void SimInterruptLine::record_edge(std::int64_t t_ns) {
  {
    std::lock_guard lock(mutex_);
    latest_ = hal::InterruptEdge{t_ns, latest_.sequence + 1};
  }
  generation_.fetch_add(1);
}

void SimInterruptLine::discard_pending() {
  std::lock_guard lock(mutex_);
  returned_sequence_ = latest_.sequence;
}

std::uint64_t SimInterruptLine::edges() const {
  std::lock_guard lock(mutex_);
  return latest_.sequence;
}

Result<hal::InterruptEdge> SimInterruptLine::wait_edge(std::int64_t timeout_ns) {
  if (timeout_ns < 0) {
    return make_error(Errc::kInvalidArgument, "{}: negative timeout {} ns", name_, timeout_ns);
  }
  const std::int64_t deadline_ns = hal::deadline_after(clock_.now(), timeout_ns);
  for (;;) {
    if (cancelled_.load())
      return make_error(Errc::kEndOfStream, "{}: cancelled", name_);
    const std::int64_t now_ns = clock_.now();
    const std::int64_t next_ns = catch_up_ ? catch_up_(now_ns) : hal::kWaitForever;
    std::uint64_t seen = 0;
    {
      std::lock_guard lock(mutex_);
      if (latest_.sequence > returned_sequence_) {
        returned_sequence_ = latest_.sequence;
        return latest_;
      }
      seen = generation_.load();
    }
    if (now_ns >= deadline_ns) {
      return make_error(Errc::kTimeout, "{}: no edge within {} ns", name_, timeout_ns);
    }
    const auto changed = [this, seen] { return generation_.load() != seen || cancelled_.load(); };
    // Never wait for a time at or before now: the model reported the next
    // possible edge, which lies ahead; guard against a model that does not.
    const std::int64_t wake_ns = std::max(std::min(next_ns, deadline_ns), now_ns + 1);
    if (clock_.wait_until(wake_ns, changed) == WaitOutcome::kShutdown) {
      return make_error(Errc::kEndOfStream, "{}: clock shut down", name_);
    }
  }
}

void SimInterruptLine::cancel() {
  cancelled_.store(true);
  generation_.fetch_add(1);
  clock_.notify();
}

}  // namespace gici::sim
