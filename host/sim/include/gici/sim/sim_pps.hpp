// A simulated PPS input whose edges happen on the SimClock.
//
// Edge k (k = 0, 1, ...) is nominally at offset_ns + k * period_ns and really
// at that time plus a jitter drawn uniformly from [-jitter_ns, +jitter_ns] by a
// generator seeded with `seed` (the same config gives the same edges on every
// run). Optionally the board oscillator that times the edges has a frequency
// error (drift_ppm, a linear ramp, a random walk) and the board clock steps
// once; SimPpsTimeline (sim_pps_timeline.hpp) states that model. Edges whose nominal time lies in a
// dropout window do not happen and do not count: like the kernel's assert_sequence, the sequence
// counts edges that occurred, starting at 1.
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "gici/hal/pps.hpp"
#include "gici/sim/sim_clock.hpp"
#include "gici/sim/sim_pps_timeline.hpp"

namespace gici::sim {

struct SimPpsConfig {
  std::int64_t period_ns = 1'000'000'000;
  std::int64_t offset_ns = 0;
  std::int64_t jitter_ns = 0;  // must be below period_ns / 2
  std::uint64_t seed = 1;
  // Board oscillator (see sim_pps_timeline.hpp); all zero: the nominal times above.
  double drift_ppm = 0.0;             // board clock fast by this (> 0) against GPS time
  double drift_rate_ppm_per_s = 0.0;  // linear frequency ramp (warm-up, ageing)
  double random_walk_ns_per_s = 0.0;  // frequency random walk, 1-sigma per sqrt(s), ns/s
  std::int64_t step_at_ns = 0;        // board clock step from this (stepless) nominal time
  std::int64_t step_ns = 0;           // the step; 0: none; above -period/2
};

class SimPps final : public hal::PpsSource {
 public:
  static Result<std::unique_ptr<SimPps>> create(std::string name, SimClock& clock,
                                                const SimPpsConfig& config);

  // No edges with a nominal time in [begin_ns, end_ns). Set up before use.
  Status add_dropout(std::int64_t begin_ns, std::int64_t end_ns);

  Result<hal::PpsEdge> wait_edge(std::int64_t timeout_ns) override;
  void cancel() override;
  [[nodiscard]] std::string_view name() const noexcept override { return name_; }

 private:
  struct Dropout {
    std::int64_t begin_ns;
    std::int64_t end_ns;
  };
  SimPps(std::string name, SimClock& clock, const SimPpsConfig& config);
  void draw_next_edge_locked();
  void catch_up_locked(std::int64_t now_ns);
  [[nodiscard]] bool dropped_locked(std::int64_t nominal_ns) const;

  const std::string name_;
  SimClock& clock_;
  const SimPpsConfig config_;
  std::mutex mutex_;
  SimPpsTimeline timeline_;
  std::vector<Dropout> dropouts_;
  std::int64_t next_nominal_ns_ = 0;
  std::int64_t next_edge_ns_ = 0;
  std::uint64_t edges_seen_ = 0;
  hal::PpsEdge latest_{};
  std::uint64_t returned_sequence_ = 0;
  std::atomic<bool> cancelled_{false};
  std::atomic<std::uint64_t> generation_{0};
};

}  // namespace gici::sim
