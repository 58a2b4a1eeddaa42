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
// leaves the window unjoined (the RTK reset its window) or the interval
// outgrows its storage, the IMU-propagated state re-starts the chain at the
// next epoch (counted).
//
// The caller feeds every IMU sample up to an epoch's time before the RTK
// solver's update() of that epoch. Memory: sized at create(); add_imu(),
// predict(), link() and solved() allocate nothing of ours (Ceres allocates
// per residual block added).
#pragma once

#include <Eigen/Core>
#include <memory>

#include "gici/core/imu.hpp"
#include "gici/core/result.hpp"
#include "gici/estimator/gnss/rtk.hpp"
#include "gici/estimator/ins/alignment.hpp"
#include "gici/estimator/ins/preintegration.hpp"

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
};

struct RtkInsState {
  BoardTime t;
  NavState state;  // of the IMU
  ImuBias bias;
};

class RtkInsMotion final : public gnss::RtkMotion {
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
