// An interrupt input line (a sensor's INT pin on a GPIO).
//
// Like hal::PpsSource, an edge is reported with the board time it happened:
// the line's backend stamps it (the kernel's GPIO character device on the
// board, the device model in simulation), so the waiting thread's own latency
// does not enter the time stamp.
#pragma once

#include <cstdint>
#include <string_view>

#include "gici/core/result.hpp"

namespace gici::hal {

struct InterruptEdge {
  std::int64_t t_ns = 0;       // board time of the active edge
  std::uint64_t sequence = 0;  // edge counter of the line, first edge is 1
};

class InterruptLine {
 public:
  virtual ~InterruptLine() = default;

  // Returns the newest edge with a sequence above the last one returned,
  // waiting at most timeout_ns for it (0: only look; kWaitForever: no limit).
  // When several edges passed since the last call only the newest is
  // returned; the jump in sequence shows how many were missed.
  // Errc::kTimeout when no edge came, Errc::kEndOfStream after cancel().
  virtual Result<InterruptEdge> wait_edge(std::int64_t timeout_ns) = 0;

  // Wakes a blocked wait_edge(); from then on it returns Errc::kEndOfStream.
  virtual void cancel() = 0;

  [[nodiscard]] virtual std::string_view name() const noexcept = 0;
};

}  // namespace gici::hal
