// Publication of the latest estimate to other threads.
//
// The estimator thread solves; any other thread (output, control, logging)
// reads the newest state. Readers never touch the parameter blocks Ceres
// writes during Solve(): after each solve the estimator copies the newest
// state into a LatestState snapshot and publishes it here; readers copy it out.
// Both copies are of a fixed-size struct under a mutex held only for the copy
// (a few hundred bytes), so neither side waits long and TSan sees a plain
// happens-before edge.
#pragma once

#include <array>
#include <cstdint>
#include <mutex>

#include "gici/estimator/graph/block_math.hpp"

namespace gici::graph {

inline constexpr int kMaxPublishedBlocks = 8;

struct LatestState {
  std::uint64_t sequence = 0;  // 0: nothing published yet; +1 per publication
  std::int64_t t_ns = 0;       // board time of the state
  int num_blocks = 0;
  std::array<int, kMaxPublishedBlocks> ambient{};
  std::array<std::array<double, kMaxBlockAmbient>, kMaxPublishedBlocks> values{};
  double solve_time_s = 0.0;  // of the solve that produced it
  bool budget_exceeded = false;
};

class LatestStatePublisher {
 public:
  // Copies `state` in; its sequence is set to the next number.
  void publish(const LatestState& state) noexcept;
  // Copies the newest publication out (sequence 0 when none yet).
  [[nodiscard]] LatestState read() const noexcept;

 private:
  mutable std::mutex mutex_;
  LatestState state_;
};

}  // namespace gici::graph
