#include "gici/sim/sim_pps.hpp"

#include <algorithm>
#include <cmath>

namespace gici::sim {

Result<std::unique_ptr<SimPps>> SimPps::create(std::string name, SimClock& clock,
                                               const SimPpsConfig& config) {
  if (Status s = validate_pps_config(name, config); !s.ok())
    return s.error();
  return std::unique_ptr<SimPps>(new SimPps(std::move(name), clock, config));
}

SimPps::SimPps(std::string name, SimClock& clock, const SimPpsConfig& config)
    : name_(std::move(name)), clock_(clock), config_(config), timeline_(config) {
  draw_next_edge_locked();
}

void SimPps::draw_next_edge_locked() {
  const SimPpsEdgeTruth edge = timeline_.next();
  next_nominal_ns_ = std::llround(edge.nominal_ns);
  next_edge_ns_ = edge.edge_ns;
}

bool SimPps::dropped_locked(std::int64_t nominal_ns) const {
  return std::any_of(dropouts_.begin(), dropouts_.end(), [&](const Dropout& d) {
    return nominal_ns >= d.begin_ns && nominal_ns < d.end_ns;
  });
}

void SimPps::catch_up_locked(std::int64_t now_ns) {
  while (next_edge_ns_ <= now_ns) {
    if (!dropped_locked(next_nominal_ns_))
      latest_ = hal::PpsEdge{next_edge_ns_, ++edges_seen_};
    draw_next_edge_locked();
  }
}

Status SimPps::add_dropout(std::int64_t begin_ns, std::int64_t end_ns) {
  if (end_ns <= begin_ns) {
    return make_error(Errc::kInvalidArgument, "{}: empty dropout [{}, {}) ns", name_, begin_ns,
                      end_ns);
  }
  std::lock_guard lock(mutex_);
  dropouts_.push_back(Dropout{begin_ns, end_ns});
  return Status::success();
}

Result<hal::PpsEdge> SimPps::wait_edge(std::int64_t timeout_ns) {
  if (timeout_ns < 0) {
    return make_error(Errc::kInvalidArgument, "{}: negative timeout {} ns", name_, timeout_ns);
  }
  const std::int64_t deadline_ns = hal::deadline_after(clock_.now(), timeout_ns);
  for (;;) {
    std::int64_t next_ns = 0;
    std::uint64_t seen = 0;
    {
      std::lock_guard lock(mutex_);
      if (cancelled_.load())
        return make_error(Errc::kEndOfStream, "{}: cancelled", name_);
      const std::int64_t now_ns = clock_.now();
      catch_up_locked(now_ns);
      if (latest_.sequence > returned_sequence_) {
        returned_sequence_ = latest_.sequence;
        return latest_;
      }
      if (now_ns >= deadline_ns) {
        return make_error(Errc::kTimeout, "{}: no edge within {} ns", name_, timeout_ns);
      }
      next_ns = next_edge_ns_;
      seen = generation_.load();
    }
    const auto changed = [this, seen] { return generation_.load() != seen; };
    if (clock_.wait_until(std::min(next_ns, deadline_ns), changed) == WaitOutcome::kShutdown) {
      return make_error(Errc::kEndOfStream, "{}: clock shut down", name_);
    }
  }
}

void SimPps::cancel() {
  cancelled_.store(true);
  generation_.fetch_add(1);
  clock_.notify();
}

}  // namespace gici::sim
