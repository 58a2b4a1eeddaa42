// Real-time kinematic positioning on the sliding-window factor graph.
//
// One gici::graph::Graph for the run. Each rover epoch with a base epoch
// becomes a state with three blocks: position (3, ECEF), velocity (3) and
// receiver clock drift (1, m/s). Between consecutive states a constant-
// velocity factor (white acceleration noise, horizontal and vertical power
// spectral densities; static mode: velocity held at zero) and a random walk
// on the drift. Ambiguities are single-difference (rover minus base) blocks
// per satellite and signal that live across states: added when a satellite
// signal appears (initialised from SD phase minus SD code, with a weak prior
// of ambiguity_prior_sigma_m), marginalised into the prior when the signal
// is lost, slips (LLI, a gap) or fails the outlier test, then re-added.
//
// Measurements per epoch (double_difference.hpp): one DD code and one DD
// phase factor per group, a group being one system and one frequency slot
// (GPS L1/L2/L5, Galileo E1/E5b/E5a, BeiDou B1I/B2I/B3I, QZSS L1/L2/L5, the
// third slot with frequencies = 3: QZSS has its own
// reference, it does not share GPS's, since the base's QZSS L2 is L2C and its
// GPS L2 is L2W). The reference of a group is its highest satellite. The DD
// vector is whitened with its full covariance (reference correlation
// included). SD variance per satellite: 2 (a^2 + b^2 / sin^2 el) (two
// receivers). Zero-difference Doppler factors of the rover feed the velocity
// and the clock drift when the rover has Doppler. GLONASS is excluded (FDMA
// inter-frequency biases; not in the DD model). Troposphere: Saastamoinen +
// Niell at each receiver, the rest differenced away; ionosphere: differenced
// away (short baselines, a few km; not estimated).
//
// Outliers: after each solve the newest epoch's DD residuals are checked;
// code |e| > code_outlier_sigma sigma_DD and > code_outlier_min_m, phase
// |e| > phase_outlier_sigma sigma_DD and > phase_outlier_min_m; the worst
// offender is removed from the epoch (its ambiguity reset for phase) and the
// epoch solved again, up to max_outlier_rounds times. Counted.
//
// Ambiguity resolution (when enabled): the SD ambiguities' covariance and
// the newest position's from ceres::Covariance, differenced against each
// group's reference, handed to AmbiguityResolver (MLAMBDA, ratio and
// success-rate validation, partial AR); on a fix the baseline is updated
// conditionally, x_fix = x_float - Q_xa Q_a^-1 (a_float - a_fix), and the
// fixed solution's DD phase residuals are checked (fix_check_m) before it is
// output as fixed; a failed check is counted and the fix discarded. With
// three frequencies the cascade (wide_lane.hpp, rtk_ambiguity.cpp) fixes the
// extra-wide lanes, then the wide lanes, then L1, each stage conditioning the
// float on the previous; lanes fixed without L1 give a float solution at the
// lane-conditioned position and are held (wide_lane_cascade = false: one
// MLAMBDA over all DDs).
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <memory>

#include "gici/core/gnss_obs.hpp"
#include "gici/core/ids.hpp"
#include "gici/core/result.hpp"
#include "gici/core/time.hpp"
#include "gici/estimator/gnss/ambiguity.hpp"
#include "gici/estimator/gnss/satellite_states.hpp"
#include "gici/estimator/graph/graph.hpp"

namespace gici::gnss {

inline constexpr int kRtkMaxFrequencies = 3;

// RINEX band of a frequency slot: GPS/QZSS L1, L2, L5; Galileo E1, E5b, E5a;
// BeiDou B1I, B2I, B3I; 0 for systems RTK does not use.
int rtk_band(GnssSystem system, int slot) noexcept;

struct RtkConfig {
  // GPS, GLONASS, Galileo, BeiDou, QZSS, SBAS, NavIC. GLONASS is never used.
  std::array<bool, kNumSystems> systems{true, false, true, true, true, false, false};
  double elevation_mask_rad = 15.0 * 3.14159265358979323846 / 180.0;
  int frequencies = 2;  // 1: L1/E1/B1I only, 2: plus L2/E5b/B2I, 3: plus L5/E5a/B3I
  // Per-receiver noise sigma^2 = a^2 + b^2 / sin^2(el).
  double code_sigma_a_m = 0.3;
  double code_sigma_b_m = 0.3;
  double phase_sigma_a_m = 0.003;
  double phase_sigma_b_m = 0.003;
  double doppler_sigma_m_s = 0.1;
  bool use_doppler = true;
  // false: code differential positioning (RTD) on the graph. DD code and the
  // rover's Doppler only: no carrier phase, no ambiguities, no resolution
  // (ambiguity_resolution is then ignored; every solution is float). With a
  // motion model (the INS, rtk_ins.hpp) this is RTD tight coupling.
  bool use_phase = true;
  // Graph.
  int window_size = 5;
  int max_iterations = 10;
  double max_solver_time_s = 0.05;
  // Dynamics.
  bool kinematic = true;
  double accel_psd_horizontal_m2_s3 = 1.0;
  double accel_psd_vertical_m2_s3 = 0.1;
  double drift_psd_m2_s3 = 1.0;
  double initial_velocity_sigma_m_s = 30.0;
  double initial_drift_sigma_m_s = 1000.0;
  // Ambiguities.
  double ambiguity_prior_sigma_m = 30.0;
  double max_gap_s = 1.5;  // a signal unseen for longer is reset
  // Outliers (post-fit, newest epoch).
  double code_outlier_sigma = 4.0;
  double code_outlier_min_m = 2.0;
  double phase_outlier_sigma = 4.0;
  double phase_outlier_min_m = 0.10;
  int max_outlier_rounds = 3;
  // Code only (use_phase false): a removal costs no ambiguity, and an urban
  // epoch can hold many reflected codes, so up to this many rounds (on the
  // simulated urban drive RTD-TC's horizontal RMS is 9.5 m after 3 rounds,
  // 0.58 m after 20; no epoch needed more).
  int code_only_outlier_rounds = 20;
  // Ambiguity resolution.
  bool ambiguity_resolution = true;
  double fix_check_m = 0.10;  // largest DD phase residual of a fixed solution
  // Fix and hold: each validated fixed DD ambiguity becomes a constraint
  // a_i - a_ref = N (sigma hold_sigma_cycles) between the two SD blocks, once
  // per ambiguity, until one of them is reset.
  bool hold = true;
  double hold_sigma_cycles = 0.01;
  double ar_min_elevation_rad = 15.0 * 3.14159265358979323846 / 180.0;
  AmbiguityConfig ar;
  // Three frequencies: the cascade extra-wide lane, wide lane, then the first
  // frequency (rtk_ambiguity.cpp; wide_lane.hpp has the transform). The lanes
  // are resolved with wide_lane_ar; a fixed lane's DD phase residual of its
  // combination at the conditioned position must stay below
  // wide_lane_check_cycles of its wavelength. false: one MLAMBDA over all DDs.
  bool wide_lane_cascade = true;
  AmbiguityConfig wide_lane_ar{.min_fixed = 2};
  double wide_lane_check_cycles = 0.25;
  // Receiver antenna phase-centre offsets (east, north, up, m) per system and
  // frequency slot, of the rover and of the base (zero: not applied). Code
  // and phase of a receiver are referred to its ARP: obs + e . d, with e the
  // unit vector receiver -> satellite and d the offset in ECEF.
  using PcoTable = std::array<std::array<std::array<double, 3>, kRtkMaxFrequencies>, kNumSystems>;
  PcoTable rover_pco_enu_m{};
  PcoTable base_pco_enu_m{};
};

enum class RtkStatus : std::uint8_t { kNone, kFloat, kFixed };

struct RtkSolution {
  GpsTime time;
  RtkStatus status = RtkStatus::kNone;
  Eigen::Vector3d position_ecef_m = Eigen::Vector3d::Zero();
  Eigen::Matrix3d position_cov_ecef_m2 = Eigen::Matrix3d::Zero();
  Eigen::Vector3d velocity_ecef_m_s = Eigen::Vector3d::Zero();
  Eigen::Vector3d float_position_ecef_m = Eigen::Vector3d::Zero();
  int num_satellites = 0;  // satellites with at least one DD
  int num_dd_code = 0;
  int num_dd_phase = 0;
  int num_fixed = 0;  // DD ambiguities fixed
  // Cascade (frequencies 3): lanes fixed this epoch; wide_lane_fixed: the
  // float position is the one conditioned on them (Q stays float).
  int num_extra_wide_fixed = 0;
  int num_wide_fixed = 0;
  bool wide_lane_fixed = false;
  double ratio = 0.0;  // of the ambiguity validation, capped at 999.9
  double age_s = 0.0;
  double solve_time_s = 0.0;  // graph solves of the epoch (wall)
  double epoch_time_s = 0.0;  // the whole update (wall)
  [[nodiscard]] bool ok() const noexcept { return status != RtkStatus::kNone; }
};

struct RtkCounters {
  std::uint64_t epochs = 0;
  std::uint64_t float_epochs = 0;
  std::uint64_t fixed_epochs = 0;
  std::uint64_t too_few = 0;  // epochs without enough DDs
  std::uint64_t code_outliers = 0;
  std::uint64_t phase_outliers = 0;
  std::uint64_t resets_lli = 0;
  std::uint64_t resets_gap = 0;
  std::uint64_t resets_slip_detector = 0;
  std::uint64_t ambiguities_added = 0;
  std::uint64_t ar_attempts = 0;
  std::uint64_t ar_failed = 0;           // resolver found no validated fix
  std::uint64_t fix_check_rejected = 0;  // fixed residuals above fix_check_m
  std::uint64_t covariance_failed = 0;
  std::uint64_t holds_added = 0;
  std::uint64_t no_ephemeris = 0;  // satellite-epochs
  // The cascade (frequencies 3): stage attempts, stages that fixed lanes,
  // stages that found no validated fix, fixed lanes whose combination's
  // residual failed wide_lane_check_cycles (the lanes dropped), and float
  // epochs given at the wide-lane-conditioned position.
  std::uint64_t ewl_attempts = 0;
  std::uint64_t ewl_fixed = 0;
  std::uint64_t ewl_rejected = 0;
  std::uint64_t wl_attempts = 0;
  std::uint64_t wl_fixed = 0;
  std::uint64_t wl_rejected = 0;
  std::uint64_t lane_check_rejected = 0;
  std::uint64_t wide_lane_float_epochs = 0;
  std::uint64_t lane_holds_added = 0;  // lanes held while the first frequency was not fixed
  // With a motion model: states it joined, and epochs with too few DDs that
  // it carried (output as float).
  std::uint64_t motion_linked = 0;
  std::uint64_t motion_bridged = 0;
};

// An external motion model between the RTK states: tight coupling with an
// INS (estimator/ins rtk_ins.hpp). For every new state the solver asks it
// for the predicted antenna position and velocity, then to join the state
// (blocks p and v: the antenna) to the previous one with its own blocks and
// factors instead of the constant-velocity factor; while it is not ready
// (INS not aligned, heading unknown) it declines and the constant-velocity
// factor is used. With a model linked, an epoch with too few DDs is still
// solved (the INS carries the state) and given as float.
//
// A model may host other parts of the estimator on the solver's graph (the
// visual window through ins::AugmentHost): bind() gives it the graph once, at
// RtkSolver::create(), before any epoch (and null when the solver goes); extra_blocks() /
// extra_residuals() are added to the graph's sizing (stateless blocks, residuals; with extra
// residuals a residual may join up to 8 blocks); before_marginalize() is
// called before the solver marginalises its oldest state (window full). The
// solver never resets its graph: one graph for the run, states leave it only
// by that marginalisation (ambiguity resets marginalise single stateless
// blocks), so blocks a model handed out stay valid until then.
class RtkMotion {
 public:
  virtual ~RtkMotion() = default;
  // The antenna at t predicted from the model's newest state; false when
  // the model has no state yet.
  virtual bool predict(const graph::Graph& g, BoardTime t, Eigen::Vector3d* position,
                       Eigen::Vector3d* velocity) = 0;
  // The new state at t with its antenna blocks p, v (already in the graph);
  // true when the model joined it (its blocks and factors added).
  virtual Result<bool> link(graph::Graph& g, graph::StateId state, BoardTime t, graph::BlockId p,
                            graph::BlockId v) = 0;
  // After the epoch's solve (state as above; its values are the solution).
  virtual Status solved(graph::Graph& g, graph::StateId state, graph::BlockId p,
                        graph::BlockId v) = 0;
  // Graph room the model needs: blocks per state and residuals per state.
  [[nodiscard]] virtual int blocks_per_state() const noexcept = 0;
  [[nodiscard]] virtual int residuals_per_state() const noexcept = 0;
  // Room for what the model hosts (0 by default).
  [[nodiscard]] virtual int extra_blocks() const noexcept { return 0; }
  [[nodiscard]] virtual int extra_residuals() const noexcept { return 0; }
  // The solver's graph, once at create(); null from the solver's
  // destructor on (the default ignores both).
  virtual void bind(graph::Graph* g) noexcept { (void)g; }
  // The oldest state is about to be marginalised (the default does nothing).
  virtual void before_marginalize(graph::Graph& g, graph::StateId oldest) noexcept {
    (void)g;
    (void)oldest;
  }
};

class RtkSolver {
 public:
  // `motion` (may be null: constant velocity) must outlive the solver.
  static Result<std::unique_ptr<RtkSolver>> create(const RtkConfig& config,
                                                   const SatelliteStateSource& states,
                                                   RtkMotion* motion = nullptr);
  ~RtkSolver();
  RtkSolver(const RtkSolver&) = delete;
  RtkSolver& operator=(const RtkSolver&) = delete;

  // One rover epoch with its base epoch (base not later than the rover).
  // approx: a rover position within some tens of metres (SPP) for the first
  // epoch and after a reset; later epochs predict from the window.
  Result<RtkSolution> update(const ObsEpoch& rover, const ObsEpoch& base,
                             const Eigen::Vector3d& base_position_ecef_m,
                             const Eigen::Vector3d& approx_position_ecef_m);

  [[nodiscard]] const RtkCounters& counters() const noexcept { return counters_; }
  [[nodiscard]] const graph::Graph& graph() const noexcept;
  [[nodiscard]] const RtkConfig& config() const noexcept { return config_; }

 private:
  struct Impl;
  RtkSolver(const RtkConfig& config, const SatelliteStateSource& states, RtkMotion* motion);
  RtkConfig config_;
  RtkCounters counters_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace gici::gnss
