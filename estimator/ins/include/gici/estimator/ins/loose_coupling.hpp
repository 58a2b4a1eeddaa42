// Loosely coupled GNSS/INS on the sliding-window factor graph.
//
// Inputs: IMU samples in the body frame (forward-right-down for a car; the
// mounting rotation is the caller's), in time order, and GNSS solutions
// (position with its covariance, optionally velocity with its covariance)
// of the antenna, stamped on the same clock. Output: the state of the IMU,
// at any time from the newest graph state to the newest IMU sample.
//
// Initialisation, in stages that the status reports:
//   kAligning        waiting for the IMU to be at rest for
//                    static_alignment_s: roll, pitch and gyro bias from a
//                    static coarse alignment (alignment.hpp). Rest is judged
//                    on the IMU's own scatter.
//   kHeadingPending  roll and pitch known and carried by the gyros (bias
//                    removed, earth rotation accounted for); the heading is
//                    not observable yet. The first GNSS epoch with velocity and a
//                    horizontal speed of at least heading_min_speed_m_s sets
//                    the heading: the body's forward axis is turned about the
//                    local vertical onto the velocity's direction (a car moving
//                    forward without side slip; reversing out of a parking bay
//                    at that moment gives a heading off by 180 degrees).
//   kConverging      states in the graph; fewer than window_size GNSS epochs
//                    since the heading was set (GICI's rule that states are not
//                    to be trusted until the yaw is observed is this status).
//   kNavigating      the window has been filled with GNSS-constrained states.
//   kDeadReckoning   no GNSS epoch for more than gnss_timeout_s: the output
//                    is the IMU propagation of the last estimate.
//
// The graph (gici/estimator/graph): one state per GNSS epoch with blocks p
// (3), q (4) and sb (9: velocity, gyro bias, accelerometer bias) as in
// imu_factor.hpp, joined by pre-integration factors; a GNSS position factor
// and, when enabled and present, a GNSS velocity factor (gnss_factors.hpp)
// per GNSS state; priors on the first state. When no GNSS epoch comes for
// max_imu_interval_s + max_gnss_delay_s, a state without GNSS is added
// max_imu_interval_s after the newest state (no solve is needed: the
// propagation is its optimum), so that no pre-integration interval outgrows
// its storage during outages and an epoch up to max_gnss_delay_s late still
// lands after the newest state. A GNSS epoch at the time of such a state joins it. When the
// window is full the oldest state is marginalised into the prior.
//
// A GNSS epoch may arrive late and out of order. Newer than the newest
// state: the pre-integration since the newest state keeps its steps; they are
// split at the epoch's time (the step straddling it is cut in two) and the
// rest integrated again from the new state. Inside the window: each state
// keeps the steps of the IMU factor into it, so the epoch either joins a
// state of its time that has no GNSS yet, or a state is inserted for it
// (graph insert_state) and the factor it falls in is replaced by the two
// halves. Older than the window, or a repeat: refused (counted).
//
// Innovation gate (every GNSS position of an epoch newer than the newest
// state, loose coupling): before its factors are added, the fix is compared
// with the antenna position the INS predicts at its time, whitened by the
// fix's covariance (position_sigma_floor_m applied). Beyond jump_gate_sigmas
// it is counted (fixes_beyond_gate, the longest run, the largest innovation).
// With jump_handling on (off by default; the firmware's navigation stage
// turns it on for its SPP fixes) such a fix is also held out: its state is
// added with its velocity factor only if that passes the same gate on the
// velocity, else with none, and the INS coasts (the status turns
// kDeadReckoning after gnss_timeout_s). Then:
//   - a run of held fixes that ends with a fix inside the gate was outliers
//     (jump_rejected += the run's length, logged);
//   - when jump_reset_epochs held fixes in a row agree with each other (each
//     innovation within the gate, by its own covariance, of the run's mean)
//     the antenna has moved: the window is re-anchored by that mean delta.
//     Every state's position += delta, the measurement of every GNSS position
//     factor in the window += delta (those fixes saw the old antenna) and the
//     marginal prior's linearisation point of every position block += delta
//     (graph translate_blocks), so that nothing in the window pulls back to
//     the old place. The fix completing the run is then used as any other;
//     the earlier held fixes stay out (their states keep the coasted
//     positions, translated). Counted (jump_reanchors) and logged.
// A fix placed in the window (late, see above) is not gated.
//
// Outliers (optional, off by default): after a solve, a GNSS position whose
// whitened residual norm exceeds position_outlier_chi is taken out and the
// epoch solved again (counted); its velocity likewise.
//
// Memory: every buffer is sized at create(); add_imu(), add_gnss() and
// state_at() allocate nothing of ours (Ceres allocates inside Solve and per
// residual block added, as graph.hpp says).
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <memory>

#include "gici/core/imu.hpp"
#include "gici/core/result.hpp"
#include "gici/estimator/graph/graph.hpp"
#include "gici/estimator/ins/alignment.hpp"
#include "gici/estimator/ins/imu_model.hpp"
#include "gici/estimator/ins/motion_factors.hpp"
#include "gici/estimator/ins/preintegration.hpp"
#include "gici/estimator/ins/state_augment.hpp"
#include "gici/estimator/ins/tight_factors.hpp"

namespace gici::ins {

// One satellite's corrected code and Doppler measurement for tight coupling
// (tight_factors.hpp gives the model): pseudorange = |r_s - r_a| + sagnac +
// c_k + e, range rate = u . (v_s - v_a) + d(sagnac)/dt + d + e.
struct RawSatellite {
  std::uint16_t id = 0;  // the caller's satellite number (for the counters' logs)
  int clock = 0;         // receiver clock group, 0 .. kTcClockGroups - 1
  Eigen::Vector3d sat_position_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d sat_velocity_m_s = Eigen::Vector3d::Zero();
  double pseudorange_m = 0.0;
  double pseudorange_sigma_m = 1.0;
  bool has_range_rate = false;
  double range_rate_m_s = 0.0;
  double range_rate_sigma_m_s = 0.1;
};
inline constexpr int kMaxRawSatellites = 48;
struct RawGnss {
  int count = 0;
  std::array<RawSatellite, kMaxRawSatellites> sats{};
};

struct GnssFix {
  BoardTime t;                                                // the IMU's clock
  Eigen::Vector3d position_ecef_m = Eigen::Vector3d::Zero();  // antenna
  Eigen::Matrix3d position_cov_m2 = Eigen::Matrix3d::Identity();
  bool has_velocity = false;
  Eigen::Vector3d velocity_ecef_m_s = Eigen::Vector3d::Zero();
  Eigen::Matrix3d velocity_cov_m2_s2 = Eigen::Matrix3d::Identity();
  // The velocity was derived from neighbouring positions (a solution file
  // without velocities): used to set the heading, never as a factor (it is
  // correlated with the positions).
  bool velocity_for_heading_only = false;
  // Tight coupling (LcConfig::tight_coupling): the epoch's raw measurements.
  // They, not the position and velocity, constrain the states; the position
  // (an SPP solution, say) and velocity serve the alignment and the heading.
  // Without a position (the SPP failed) the epoch still counts once the
  // states exist.
  bool has_position = true;
  RawGnss raw;
};

inline constexpr int kMaxJumpRun = 32;  // largest LcConfig::jump_reset_epochs

struct LcConfig {
  PreintegrationConfig preintegration;                         // noise, samples per interval
  Eigen::Vector3d lever_arm_body_m = Eigen::Vector3d::Zero();  // IMU -> antenna
  bool use_velocity = true;
  // Floors on the GNSS standard deviations (a receiver's formal sigmas of
  // an RTK fix are optimistic).
  double position_sigma_floor_m = 0.02;
  double velocity_sigma_floor_m_s = 0.02;
  // Hard rejection (0: off, the default): a GNSS position or velocity whose
  // whitened post-fit residual norm exceeds this is taken out. On gins-drive a
  // threshold of 6 (12 cm at the 2 cm floor) rejected 590 good fixes in
  // bursts: each rejection lets the INS drift, which makes the next fix look
  // worse.
  double position_outlier_chi = 0.0;
  double velocity_outlier_chi = 0.0;
  // Innovation gate and re-anchoring (see above): the gate in the fix's
  // sigmas, whether fixes beyond it are held out, and how many held fixes
  // in a row that agree re-anchor the window (2 .. kMaxJumpRun).
  double jump_gate_sigmas = 5.0;
  bool jump_handling = false;
  int jump_reset_epochs = 5;
  // Graph.
  int window_size = 10;
  int max_iterations = 10;
  double max_solver_time_s = 0.05;
  double max_imu_interval_s = 0.25;  // longest interval without a state
  double max_gnss_delay_s = 0.5;     // latest a GNSS epoch may arrive and still be used
  double gnss_timeout_s = 1.5;       // past this without GNSS: dead reckoning
  // Motion constraints (motion_factors.hpp), off by default: they need the
  // body frame on the car's axes (forward-right-down). At every state: the
  // non-holonomic constraint; when the IMU was at rest over the last
  // rest_window_s (every axis' standard deviation below the alignment's
  // thresholds), zero velocity and zero angular rate.
  bool non_holonomic = false;
  double nhc_lateral_sigma_m_s = 0.1;
  double nhc_vertical_sigma_m_s = 0.1;
  bool zero_velocity = false;
  double rest_window_s = 1.0;
  double zero_velocity_sigma_m_s = 0.02;
  // Initialisation.
  StaticAlignmentConfig alignment;
  double static_alignment_s = 5.0;
  double heading_min_speed_m_s = 3.0;
  // Priors on the first state (standard deviations).
  double initial_attitude_sigma_rad = 5.0 * 3.14159265358979323846 / 180.0;
  double initial_velocity_sigma_m_s = 0.5;
  double initial_gyro_bias_sigma_rad_s = 50.0 / 3600.0 * 3.14159265358979323846 / 180.0;
  double initial_accel_bias_sigma_m_s2 = 0.2;
  // Tight coupling: every state carries the receiver clock (one bias per
  // clock group and a drift, tight_factors.hpp) joined by clock factors;
  // GNSS epochs with raw measurements add one pseudorange and one range-rate
  // factor per satellite instead of the position and velocity factors.
  bool tight_coupling = false;
  double pseudorange_sigma_floor_m = 0.3;
  double range_rate_sigma_floor_m_s = 0.02;
  double clock_bias_noise_m2_s = 1.0;    // white frequency noise of the bias
  double clock_drift_noise_m2_s3 = 0.1;  // random walk of the drift
  // Screening against the INS prediction: at each new epoch the residuals of
  // the predicted state, less their median per clock group (the clock's
  // share), are compared with max(screen_min, screen_sigmas * sigma): larger
  // ones are left out (counted). A clock group whose median exceeds
  // clock_jump_m re-starts its bias there (receiver clock reset).
  double pseudorange_screen_min_m = 10.0;
  double range_rate_screen_min_m_s = 1.0;
  double screen_sigmas = 5.0;
  double clock_jump_m = 1000.0;
  // Huber loss on the whitened raw residuals (0: plain least squares).
  double raw_huber_threshold = 2.0;
  // Room in the graph for a StateAugment (state_augment.hpp): stateless
  // blocks and residuals beyond the estimator's own. With residuals, a
  // residual may join up to 8 blocks (the reprojection factor's).
  int augment_blocks = 0;
  int augment_residuals = 0;
};

enum class LcStatus : std::uint8_t {
  kAligning,
  kHeadingPending,
  kConverging,
  kNavigating,
  kDeadReckoning,
};
const char* to_string(LcStatus status) noexcept;

struct LcOutput {
  BoardTime t;
  LcStatus status = LcStatus::kAligning;
  NavState state;  // of the IMU
  ImuBias bias;
  Eigen::Vector3d antenna_position_ecef_m = Eigen::Vector3d::Zero();
  double since_gnss_s = 0.0;  // from the newest GNSS-constrained state to t
};

// The newest graph state as the estimator hands it to the IMU-rate export
// (propagator.hpp), in plain numbers so that it is trivially copyable
// (LatestValue). Propagating it with the IMU samples after t_ns at `bias`,
// the steps integrated at `interval_bias`, gives what state_at() gives.
struct LcSnapshot {
  std::int64_t t_ns = 0;                  // board time of the newest state
  std::int64_t newest_gnss_t_ns = 0;      // newest GNSS-constrained state
  LcStatus status = LcStatus::kAligning;  // without the dead-reckoning timeout
  double gnss_timeout_s = 0.0;            // past this since newest_gnss_t_ns: dead reckoning
  std::array<double, 3> p_m{};            // IMU position, ECEF
  std::array<double, 3> v_m_s{};          // IMU velocity, ECEF
  std::array<double, 9> r_eb{};           // body -> ECEF, row-major
  std::array<double, 3> gyro_bias_rad_s{};
  std::array<double, 3> accel_bias_m_s2{};
  std::array<double, 3> interval_gyro_bias_rad_s{};  // linearisation of the steps after t_ns
  std::array<double, 3> interval_accel_bias_m_s2{};
  std::array<double, 3> lever_arm_body_m{};  // IMU -> antenna
};

struct LcCounters {
  std::uint64_t imu_samples = 0;
  std::uint64_t imu_refused = 0;  // out of order, duplicate, non-finite, gap too long
  std::uint64_t imu_gaps = 0;     // steps longer than 50 ms bridged
  std::uint64_t gnss_epochs = 0;
  std::uint64_t gnss_used = 0;
  std::uint64_t gnss_before_heading = 0;  // used for alignment only
  std::uint64_t gnss_too_old = 0;         // older than the window, repeated or given up: refused
  std::uint64_t gnss_joined = 0;          // at the time of a state without GNSS: joined it
  std::uint64_t gnss_inserted = 0;        // inside the window: a state inserted for it
  std::uint64_t gnss_ahead_of_imu = 0;    // queued (kept until the IMU passes it)
  std::uint64_t position_outliers = 0;
  std::uint64_t velocity_outliers = 0;
  // Innovation gate (jump_gate_sigmas).
  std::uint64_t fixes_gated = 0;          // positions compared with the INS prediction
  std::uint64_t fixes_beyond_gate = 0;    // of them, beyond the gate
  std::uint64_t beyond_gate_run_max = 0;  // most beyond the gate in a row
  double innovation_max_m = 0.0;          // largest fix - prediction distance
  std::uint64_t jump_held = 0;            // jump_handling: position factors held out
  std::uint64_t jump_velocity_held = 0;   // of those epochs, velocity beyond its gate as well
  std::uint64_t jump_rejected = 0;        // held fixes of runs that ended inside the gate
  std::uint64_t jump_reanchors = 0;       // window translated onto a moved antenna
  std::uint64_t imu_only_states = 0;
  std::uint64_t non_holonomic = 0;  // constraints added
  std::uint64_t zero_velocity = 0;  // states found at rest (zero velocity and rate added)
  std::uint64_t solves = 0;
  std::uint64_t solve_failures = 0;
  std::uint64_t reintegrations = 0;
  std::uint64_t alignments = 0;
  std::uint64_t alignment_retries = 0;  // alignment windows refused for motion
  // Tight coupling.
  std::uint64_t pseudoranges = 0;  // factors added
  std::uint64_t range_rates = 0;
  std::uint64_t pseudoranges_screened = 0;  // left out by the screening
  std::uint64_t range_rates_screened = 0;
  std::uint64_t clock_jumps = 0;
  std::uint64_t raw_epochs_too_few = 0;  // fewer than one satellite left: no factor
  // State augment.
  std::uint64_t augment_states = 0;  // states added by add_state_at()
  std::uint64_t augment_errors = 0;  // before_marginalize() failures (logged)
};

class LcEstimator final : public AugmentHost {
 public:
  static Result<std::unique_ptr<LcEstimator>> create(const LcConfig& config);
  ~LcEstimator();
  LcEstimator(const LcEstimator&) = delete;
  LcEstimator& operator=(const LcEstimator&) = delete;

  // Samples strictly increasing in time. A refused sample is counted and
  // reported; the estimator carries on with the next.
  Status add_imu(const ImuSample& sample);
  // An epoch newer than the newest state. Processed at once when the IMU
  // has passed its time, else kept (up to four epochs, in time order; a fifth
  // gives up the oldest, counted in gnss_too_old) until it has.
  Status add_gnss(const GnssFix& fix);

  [[nodiscard]] LcStatus status() const noexcept;
  // The state at t, newest state <= t <= newest IMU sample; false before the
  // heading is set or outside that span.
  bool state_at(BoardTime t, LcOutput* out) const noexcept;
  // The window's estimate at its state of time t (e.g. a late GNSS epoch
  // placed in the window behind the newest state); false when no state of
  // the window is at t.
  bool window_state_at(BoardTime t, LcOutput* out) const noexcept;
  // At the newest IMU sample.
  bool latest(LcOutput* out) const noexcept;
  // The newest graph state for the export (LcSnapshot); false before the
  // heading is set.
  bool snapshot(LcSnapshot* out) const noexcept;

  // The augment (may be null: none) is attached to the graph at once; it
  // must outlive the estimator or be replaced first.
  void set_augment(StateAugment* augment) noexcept override;
  // An IMU-only state at t, the newest state < t <= the newest IMU sample
  // (after the heading is set), for the augment's measurements at t. The
  // oldest state is marginalised first when the window is full.
  Result<graph::StateId> add_state_at(BoardTime t);
  // Solves the window (after the augment added residuals) and integrates
  // the interval since the newest state again at its new bias.
  void solve() override;
  // AugmentHost: state_for(t) is add_state_at(t) (the state is at t); the
  // state's p block is the body origin (IMU); has_attitude() once the
  // heading is set; navigating() in LcStatus::kNavigating.
  Result<AugmentState> state_for(BoardTime t) override;
  [[nodiscard]] bool has_attitude() const noexcept override;
  [[nodiscard]] bool navigating() const noexcept override;
  [[nodiscard]] AugmentRoom augment_room() const noexcept override {
    return {config_.window_size, config_.augment_blocks, config_.augment_residuals};
  }
  [[nodiscard]] Eigen::Vector3d position_point_body() const noexcept override {
    return Eigen::Vector3d::Zero();
  }

  [[nodiscard]] const LcCounters& counters() const noexcept;
  [[nodiscard]] const graph::Graph& graph() const noexcept;
  [[nodiscard]] const LcConfig& config() const noexcept { return config_; }

 private:
  struct Impl;
  explicit LcEstimator(const LcConfig& config);
  LcConfig config_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace gici::ins
