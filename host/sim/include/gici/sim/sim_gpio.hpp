// A simulated interrupt line whose edges are produced by a device model on the
// SimClock (e.g. the BMI088 data-ready / FIFO watermark pins of SimBmi088).
//
// The model brings itself up to a board time through `catch_up(now_ns)`,
// calling record_edge() for every edge up to then, and returns the earliest
// board time a further edge may happen (kWaitForever: none expected).
// wait_edge() calls it, returns an edge newer than the last returned one, or
// waits on the clock until that time, the deadline or cancel(). In kMaxSpeed
// such a wait jumps time forward, so a single-threaded test runs at once.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <mutex>
#include <string>

#include "gici/hal/gpio.hpp"
#include "gici/sim/sim_clock.hpp"

namespace gici::sim {

class SimInterruptLine final : public hal::InterruptLine {
 public:
  using CatchUp = std::function<std::int64_t(std::int64_t now_ns)>;

  SimInterruptLine(std::string name, SimClock& clock, CatchUp catch_up);

  // Called by the model (it may hold its own lock; this takes only the line's).
  void record_edge(std::int64_t t_ns);
  // Forgets the edges recorded so far as if they had been returned (tests).
  void discard_pending();
  [[nodiscard]] std::uint64_t edges() const;

  Result<hal::InterruptEdge> wait_edge(std::int64_t timeout_ns) override;
  void cancel() override;
  [[nodiscard]] std::string_view name() const noexcept override { return name_; }

 private:
  const std::string name_;
  SimClock& clock_;
  CatchUp catch_up_;
  mutable std::mutex mutex_;
  hal::InterruptEdge latest_{};
  std::uint64_t returned_sequence_ = 0;
  std::atomic<bool> cancelled_{false};
  std::atomic<std::uint64_t> generation_{0};
};

}  // namespace gici::sim
