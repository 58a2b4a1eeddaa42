// The edges of a simulated PPS line computed without a clock: the board
// oscillator model behind SimPps, and the truth the clock-model tests use.
//
// Edge k (k = 0, 1, ...) marks the k-th second of the receiver's time scale
// (GPS second first_second + k, see SimReceiverTime). The board oscillator runs
// at a constant frequency error y_k (ns of board time per s) over second k, so
// board time is piecewise linear in GPS time between edges:
//   nominal_0     = offset_ns
//   nominal_{k+1} = nominal_k + period_ns * (1 + y_k * 1e-9)
//   y_k           = 1e3 * (drift_ppm + drift_rate_ppm_per_s * k * period_s) + w_k
//   w_{k+1}       = w_k + N(0, random_walk_ns_per_s^2 * period_s),  w_0 = 0
// A board clock step: every edge whose stepless nominal time is at or past
// step_at_ns is step_ns later on the board clock (the step happens just before
// that edge). The edge really happens at round(nominal_k) plus a jitter drawn
// uniformly from [-jitter_ns, +jitter_ns] by a generator seeded with `seed`,
// exactly as SimPps has always drawn it. With drift, ramp, random walk and step
// all zero, nominal_k = offset_ns + k * period_ns.
#pragma once

#include <cstdint>
#include <random>
#include <string_view>
#include <vector>

#include "gici/core/result.hpp"

namespace gici::sim {

struct SimPpsConfig;

struct SimPpsEdgeTruth {
  std::int64_t k = 0;               // edge index (0 = first)
  double nominal_ns = 0.0;          // exact board time of the second it marks (no jitter)
  std::int64_t edge_ns = 0;         // board time the edge happens (rounded nominal + jitter)
  double frequency_ns_per_s = 0.0;  // y_k: board rate error over the second that follows
  bool stepped = false;             // the board clock step applies to this edge
};

class SimPpsTimeline {
 public:
  // The config must be valid (SimPps::create / validate_pps_config checks it).
  explicit SimPpsTimeline(const SimPpsConfig& config);

  // The next edge (k = 0, 1, ... on successive calls).
  SimPpsEdgeTruth next();

 private:
  std::int64_t period_ns_;
  std::int64_t offset_ns_;
  std::int64_t jitter_ns_;
  double drift_ns_per_s_;
  double drift_rate_ns_per_s2_;
  double random_walk_ns_per_s_;
  std::int64_t step_at_ns_;
  std::int64_t step_ns_;
  std::mt19937_64 jitter_rng_;
  std::mt19937_64 walk_rng_;
  std::int64_t k_ = 0;
  double deviation_ns_ = 0.0;  // sum of period * y_i over the seconds before edge k
  double walk_ns_per_s_ = 0.0;
};

// Checks the fields of a SimPpsConfig; the error names `name`.
Status validate_pps_config(std::string_view name, const SimPpsConfig& config);

// Receiver time messages for the edges of a SimPpsTimeline: the message naming
// the GPS second edge k marks (first_second_gps_ns + k * 1 s), arriving on the
// board latency_min_ns..latency_max_ns (uniform) after the edge's nominal time,
// lost with probability loss_probability. Deterministic for a seed.
struct SimReceiverTimeConfig {
  std::int64_t first_second_gps_ns = 0;
  std::int64_t latency_min_ns = 20'000'000;
  std::int64_t latency_max_ns = 200'000'000;
  double loss_probability = 0.0;
  std::uint8_t time_status = 180;  // NovAtel FINESTEERING
  std::uint64_t seed = 7;
};

struct SimReceiverTimeMessage {
  std::int64_t arrival_ns = 0;  // board time
  std::int64_t gps_ns = 0;      // the GPS second it names
  std::uint8_t time_status = 0;
  bool lost = false;  // the message never arrives
};

class SimReceiverTime {
 public:
  static Result<SimReceiverTime> create(const SimReceiverTimeConfig& config);
  // The message for one edge (call once per edge, in order).
  SimReceiverTimeMessage message_for(const SimPpsEdgeTruth& edge);

 private:
  explicit SimReceiverTime(const SimReceiverTimeConfig& config)
      : config_(config), rng_(config.seed) {}
  SimReceiverTimeConfig config_;
  std::mt19937_64 rng_;
};

// The exact board <-> GPS relation of a run, from its recorded edges (edge k
// marks GPS second first_second_gps_ns + k s; between edges board time is
// linear in GPS time with the edge's frequency). For tests and benchmarks:
// it stores every edge.
class SimPpsTruth {
 public:
  explicit SimPpsTruth(std::int64_t first_second_gps_ns)
      : first_second_gps_ns_(first_second_gps_ns) {}
  // Edges in order, k = 0, 1, ... without gaps.
  void record(const SimPpsEdgeTruth& edge) { edges_.push_back(edge); }
  [[nodiscard]] std::size_t size() const noexcept { return edges_.size(); }

  // estimate - true GPS time at board time board_ns (ns); board_ns must lie
  // between the first and the last recorded edge.
  [[nodiscard]] double gps_error_ns(std::int64_t board_ns, std::int64_t estimated_gps_ns) const;
  // estimate - true board time of a GPS instant inside the recorded seconds.
  [[nodiscard]] double board_error_ns(std::int64_t gps_ns, std::int64_t estimated_board_ns) const;

 private:
  std::int64_t first_second_gps_ns_;
  std::vector<SimPpsEdgeTruth> edges_;
};

}  // namespace gici::sim
