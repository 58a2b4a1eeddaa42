#include "gici/estimator/graph/latest_state.hpp"

namespace gici::graph {

void LatestStatePublisher::publish(const LatestState& state) noexcept {
  const std::lock_guard<std::mutex> lock(mutex_);
  const std::uint64_t next = state_.sequence + 1;
  state_ = state;
  state_.sequence = next;
}

LatestState LatestStatePublisher::read() const noexcept {
  const std::lock_guard<std::mutex> lock(mutex_);
  return state_;
}

}  // namespace gici::graph
