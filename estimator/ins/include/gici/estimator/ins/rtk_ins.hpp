// RTK tight coupling: the INS as the RTK solver's motion model
// (gnss::RtkMotion). The RTK graph keeps its states, DD code and phase
// factors, ambiguities, resolution and holds; each of its states gains the
// INS blocks p, q, sb (imu_factor.hpp), joined to the previous state's by a
// pre-integration factor and to the state's antenna blocks (the RTK position
// and velocity) by an AntennaLinkFactor (tight_factors.hpp) -- in place of
// the constant-velocity factor. So every DD measurement constrains the INS
// state directly, the INS predicts each new epoch (the RTK's linearisation
// point, outlier test and slip-free ambiguity continuity), and an epoch
// with too few satellites is carried by the IMU.
//
// Initialisation as in loose_coupling.hpp: static alignment (roll, pitch,
// gyro bias) at rest, then the heading from the first solved RTK velocity of
// at least heading_min_speed_m_s (the body's forward axis turned onto it);
// from the next epoch on, states are joined. If the newest joined state
// leaves the window (epochs it did not join pushed it out) or the interval
// outgrows its storage, the IMU-propagated state re-starts the chain at the
// next epoch (counted).
//
// The caller feeds every IMU sample up to an epoch's time before the RTK
// solver's update() of that epoch. Memory: sized at create(); add_imu(),
// predict(), link(), solved() and state_for() allocate nothing of ours
// (Ceres allocates per residual block added and inside Solve).
//
// Host of a StateAugment (state_augment.hpp; the visual window: RRR, raw
// GNSS + raw IMU + raw camera). The RTK solver gives its graph at create()
// (RtkMotion::bind); set_augment() attaches the augment at once when the
// graph is there, else at bind() -- so create the solver before the window
// (the window's own blocks go into the graph when it is created); the
// augment's graph goes with the solver (bind(null): the host then refuses
// states), so stop using the augment before the solver is destroyed. The
// graph is sized for the augment by augment_blocks / augment_residuals
// (through extra_blocks() / extra_residuals()).
//   state_for(t): the newest joined epoch state within max_augment_gap_s of
//   t (p: the state's antenna block, q: its INS attitude, t: the epoch's
//   time; the augment carries the frame-to-epoch gap). Each state is given
//   once: a second request near the same epoch is refused, as are times
//   farther than the gap from every joined state (a frame nearer an epoch
//   still to come), states before the heading is set, and requests without
//   the solver's graph. Refusals are counted (augment_refused); the error is built in
//   place (no allocation).
//   position_point_body(): the antenna lever arm (p is the antenna).
//   has_attitude(): coupled (the heading is set). navigating(): coupled and
//   the RTK solver's newest state joined by the INS and solved (a bridged
//   epoch with too few DDs counts; an epoch the IMU had not reached, or a
//   chain re-start, ends it until the next joined state is solved).
//   augment_room(): the RTK window (0 states before bind()) and the
//   configured blocks and residuals.
//   solve(): by default left to the next epoch's solve (deferred); with
//   augment_solve_now, a float re-solve of the RTK graph now (within its
//   budget; the fixed solution and holds wait for the next epoch), and the
//   open IMU interval integrated again at the newest state's new bias. (On
//   the simulated RRR drive of rtk_augment_sim_test.cpp the re-solve cost
//   RTK-TC more accuracy than deferring.)
//   The solver calls before_marginalize() before it marginalises its oldest
//   state; the augment's failure there is counted (augment_errors), logged,
//   and the marginalisation goes on. The solver never resets its graph, so
//   the augment's blocks and residuals stay valid for the run; a chain
//   re-start only means state_for() waits for the next joined state.
#pragma once

#include <Eigen/Core>
#include <memory>

#include "gici/core/imu.hpp"
#include "gici/core/result.hpp"
#include "gici/estimator/gnss/rtk.hpp"
#include "gici/estimator/ins/alignment.hpp"
#include "gici/estimator/ins/preintegration.hpp"
#include "gici/estimator/ins/state_augment.hpp"

namespace gici::ins {

inline PreintegrationConfig long_intervals() {
  PreintegrationConfig c;
  c.max_samples = 24000;
  return c;
}

struct RtkInsConfig {
  // max_samples bounds the longest interval between two RTK epochs (an
  // outage): 24000 = 2 min at 200 Hz.
  PreintegrationConfig preintegration = long_intervals();
  Eigen::Vector3d lever_arm_body_m = Eigen::Vector3d::Zero();  // IMU -> antenna, body
  StaticAlignmentConfig alignment;
  double static_alignment_s = 5.0;
  double heading_min_speed_m_s = 3.0;
  // The antenna link's standard deviations (a tie, not a measurement).
  double link_position_sigma_m = 0.001;
  double link_velocity_sigma_m_s = 0.01;
  // Non-holonomic constraint at every joined state (a car, body FRD).
  bool non_holonomic = false;
  double nhc_lateral_sigma_m_s = 0.1;
  double nhc_vertical_sigma_m_s = 0.1;
  // Priors on the first joined state (standard deviations).
  double initial_attitude_sigma_rad = 5.0 * 3.14159265358979323846 / 180.0;
  double initial_velocity_sigma_m_s = 0.5;
  double initial_gyro_bias_sigma_rad_s = 50.0 / 3600.0 * 3.14159265358979323846 / 180.0;
  double initial_accel_bias_sigma_m_s2 = 0.2;
  // Host of a StateAugment (see above): the largest |t - epoch| a state is
  // given for (below half the augment's spacing of requests, so a state is
  // asked for once), the room in the RTK graph, and solve() now or later.
  double max_augment_gap_s = 0.06;
  int augment_blocks = 0;
  int augment_residuals = 0;
  bool augment_solve_now = false;
};

enum class RtkInsStatus : std::uint8_t { kAligning, kHeadingPending, kCoupled };
const char* to_string(RtkInsStatus status) noexcept;

struct RtkInsCounters {
  std::uint64_t imu_samples = 0;
  std::uint64_t imu_refused = 0;  // out of order or not finite
  std::uint64_t alignments = 0;
  std::uint64_t alignment_retries = 0;
  std::uint64_t linked = 0;                 // RTK states joined
  std::uint64_t not_linked_imu_behind = 0;  // the IMU had not reached the epoch
  std::uint64_t restarts = 0;               // chain re-started from the propagated state
  std::uint64_t non_holonomic = 0;
  // Host of a StateAugment.
  std::uint64_t augment_states = 0;   // states given by state_for()
  std::uint64_t augment_refused = 0;  // state_for() refusals (the error says why)
  std::uint64_t augment_errors = 0;   // before_marginalize() failures (logged)
  std::uint64_t augment_solves = 0;   // re-solves by solve()
};

struct RtkInsState {
  BoardTime t;
  NavState state;  // of the IMU
  ImuBias bias;
};

class RtkInsMotion final : public gnss::RtkMotion, public AugmentHost {
 public:
  static Result<std::unique_ptr<RtkInsMotion>> create(const RtkInsConfig& config);
  ~RtkInsMotion() override;
  RtkInsMotion(const RtkInsMotion&) = delete;
  RtkInsMotion& operator=(const RtkInsMotion&) = delete;

  // Samples strictly increasing in time (body frame).
  Status add_imu(const ImuSample& sample);

  bool predict(const graph::Graph& g, BoardTime t, Eigen::Vector3d* position,
               Eigen::Vector3d* velocity) override;
  Result<bool> link(graph::Graph& g, graph::StateId state, BoardTime t, graph::BlockId p,
                    graph::BlockId v) override;
  Status solved(graph::Graph& g, graph::StateId state, graph::BlockId p, graph::BlockId v) override;
  [[nodiscard]] int blocks_per_state() const noexcept override { return 3; }
  [[nodiscard]] int residuals_per_state() const noexcept override { return 6; }
  [[nodiscard]] int extra_blocks() const noexcept override;
  [[nodiscard]] int extra_residuals() const noexcept override;
  void bind(graph::Graph* g) noexcept override;
  void before_marginalize(graph::Graph& g, graph::StateId oldest) noexcept override;

  // AugmentHost (see above).
  [[nodiscard]] AugmentRoom augment_room() const noexcept override;
  void set_augment(StateAugment* augment) noexcept override;
  [[nodiscard]] bool has_attitude() const noexcept override;
  [[nodiscard]] bool navigating() const noexcept override;
  Result<AugmentState> state_for(BoardTime t) override;
  [[nodiscard]] Eigen::Vector3d position_point_body() const noexcept override;
  void solve() override;

  [[nodiscard]] RtkInsStatus status() const noexcept;
  // The newest joined state as last solved; false before the first.
  bool newest(RtkInsState* out) const noexcept;
  [[nodiscard]] const RtkInsCounters& counters() const noexcept;

 private:
  struct Impl;
  explicit RtkInsMotion(const RtkInsConfig& config);
  std::unique_ptr<Impl> impl_;
};

}  // namespace gici::ins
