// IMU-rate propagation of the estimator's newest state for the export.
//
// The estimator publishes its newest graph state (LcSnapshot, a time t_k in
// the past: the newest GNSS epoch or IMU-only state) after each solve; the
// export needs a state at every IMU sample. The propagator keeps the last
// `history_samples` samples in a fixed ring. A new snapshot replaces the base
// and the samples after its time are integrated again from the ring; every
// sample after that adds one step. The state at a sample is the
// pre-integration's predict() (preintegration.hpp: strapdown in ECEF with the
// earth's rotation, exact but for Simpson's rule on the gravitation) from the
// base, with the same steps as the estimator's own interval (trapezoid mean of
// two samples, the step straddling t_k cut at t_k, gaps over 50 ms in equal
// pieces) at the same linearisation bias, so it equals LcEstimator::state_at
// to rounding.
//
// A snapshot whose time lies after the newest sample waits (one slot) until
// a sample reaches it. One older than the history (no sample at or before
// its time is kept) or older than the current base is refused and counted.
// When the interval since the base fills the pre-integration's storage, the
// base moves to the newest sample (a rebase, counted); from then on the
// output is the propagation of the propagated state.
//
// Memory: everything is allocated at construction; set_snapshot() and
// add_sample() allocate nothing.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <vector>

#include "gici/core/imu.hpp"
#include "gici/core/result.hpp"
#include "gici/core/time.hpp"
#include "gici/estimator/ins/loose_coupling.hpp"
#include "gici/estimator/ins/preintegration.hpp"

namespace gici::ins {

struct PropagatorConfig {
  int history_samples = 512;            // 2.56 s at 200 Hz: the longest snapshot delay replayed
  PreintegrationConfig preintegration;  // max_samples: the longest interval before a rebase
};

struct PropagatedState {
  BoardTime t;
  LcStatus status = LcStatus::kAligning;
  NavState state;  // of the IMU
  ImuBias bias;
  Eigen::Vector3d antenna_position_ecef_m = Eigen::Vector3d::Zero();
  double since_gnss_s = 0.0;       // from the newest GNSS-constrained state to t
  double snapshot_age_s = 0.0;     // from the base's time to t
  std::uint64_t base_version = 0;  // snapshots applied so far
};

struct PropagatorCounters {
  std::uint64_t samples = 0;
  std::uint64_t samples_refused = 0;    // not after the previous one, or not finite
  std::uint64_t snapshots = 0;          // applied
  std::uint64_t snapshots_waiting = 0;  // newer than the newest sample when given
  std::uint64_t snapshots_refused = 0;  // older than the history or than the base
  std::uint64_t replayed_steps = 0;     // integrated again after a snapshot
  std::uint64_t rebases = 0;            // interval storage full: base moved forward
};

class Propagator {
 public:
  static Result<Propagator> create(const PropagatorConfig& config);

  // A new base. Errors (the base is kept, counted): the snapshot is older
  // than the history or than the current base, or not finite.
  Status set_snapshot(const LcSnapshot& snapshot) noexcept;
  // The next sample: kept in the history and, with a base, the state
  // propagated to it. Errors: not after the previous sample, not finite.
  Status add_sample(const ImuSample& sample) noexcept;

  // The state at the newest sample; false without a base reaching it.
  bool current(PropagatedState* out) const noexcept;
  [[nodiscard]] const PropagatorCounters& counters() const noexcept { return counters_; }
  [[nodiscard]] const PropagatorConfig& config() const noexcept { return config_; }

 private:
  explicit Propagator(const PropagatorConfig& config);
  [[nodiscard]] const ImuSample& history_at(std::size_t i) const noexcept;  // 0 = oldest
  void push_history(const ImuSample& sample) noexcept;
  Status apply(const LcSnapshot& snapshot) noexcept;
  Status step_to(const ImuSample& from, const ImuSample& to) noexcept;
  void rebase() noexcept;
  void update_output() noexcept;

  PropagatorConfig config_;
  PropagatorCounters counters_;
  std::vector<ImuSample> history_;  // ring, capacity fixed
  std::size_t history_head_ = 0;    // index of the oldest
  std::size_t history_count_ = 0;
  std::optional<LcSnapshot> waiting_;
  bool have_base_ = false;
  LcSnapshot snapshot_;  // status, GNSS time, lever arm of the base
  BoardTime base_t_;
  NavState base_;
  ImuBias bias_;
  Preintegration interval_;
  bool have_output_ = false;
  PropagatedState output_;
};

}  // namespace gici::ins
