// PPP tight coupling: the INS as the PPP filter's motion model
// (gnss::PppMotion, ppp.hpp). The PPP filter (an extended Kalman filter,
// not a graph) keeps its states, models and screening; its position becomes
// the IMU's and it carries the INS error states. Between two epochs this
// model integrates the IMU (pre-integration, preintegration.hpp) and gives
// the filter the predicted state and the linearised transition of the 15
// error states [p, theta, v, bg, ba] (theta: left perturbation in ECEF,
// R <- Exp(theta) R), taken from the pre-integration residual's Jacobians:
// with r(x_i, x_j) = 0 the interval's relation (imu_residual) and w its
// noise (covariance() of the interval),
//   J_i dx_i + J_j dx_j + w = 0  =>  Phi = -J_j^-1 J_i,  Q = J_j^-1 C J_j^-T.
// So the filter propagates with the same model the graph estimators use.
//
// Why a filter and not the graph of RTK-TC: a PPP ambiguity and the slant
// ionosphere live for a whole pass, so a sliding window would hold little
// but marginalisation priors (ppp.hpp); the PPP filter already holds them in
// one covariance, and the INS joins it as 12 more states.
//
// Start: static alignment at rest (roll, pitch, gyro bias; alignment.hpp),
// then, at the first solved PPP epoch where the given GNSS velocity (the
// SPP's Doppler velocity) has a horizontal speed of at least
// heading_min_speed_m_s, the heading from that velocity; the IMU position is
// the PPP antenna position minus R l. If the IMU has not reached an epoch,
// the model drops back to heading-pending (counted) and starts again.
//
// IMU stamps are GPS time on the board clock (BoardTime ns = GpsTime ns).
// The caller gives every IMU sample up to and including the first one past
// an epoch's time before the filter's update of that epoch. Memory: sized at
// create(); add_imu(), predict() and corrected() allocate nothing.
#pragma once

#include <Eigen/Core>
#include <memory>

#include "gici/core/imu.hpp"
#include "gici/core/result.hpp"
#include "gici/estimator/gnss/ppp.hpp"
#include "gici/estimator/ins/alignment.hpp"
#include "gici/estimator/ins/preintegration.hpp"
#include "gici/estimator/ins/rtk_ins.hpp"

namespace gici::ins {

struct PppInsConfig {
  // max_samples bounds the longest interval between two PPP epochs (an
  // outage): 24000 = 2 min at 200 Hz.
  PreintegrationConfig preintegration = long_intervals();
  Eigen::Vector3d lever_arm_body_m = Eigen::Vector3d::Zero();  // IMU -> antenna, body
  StaticAlignmentConfig alignment;
  double static_alignment_s = 5.0;
  double heading_min_speed_m_s = 3.0;
  // Standard deviations of the error states at the start.
  double initial_attitude_sigma_rad = 5.0 * 3.14159265358979323846 / 180.0;
  double initial_velocity_sigma_m_s = 0.5;
  double initial_gyro_bias_sigma_rad_s = 50.0 / 3600.0 * 3.14159265358979323846 / 180.0;
  double initial_accel_bias_sigma_m_s2 = 0.2;
};

enum class PppInsStatus : std::uint8_t { kAligning, kHeadingPending, kCoupled };
const char* to_string(PppInsStatus status) noexcept;

struct PppInsCounters {
  std::uint64_t imu_samples = 0;
  std::uint64_t imu_refused = 0;  // out of order or not finite
  std::uint64_t alignments = 0;
  std::uint64_t alignment_retries = 0;
  std::uint64_t starts = 0;
  std::uint64_t predictions = 0;
  std::uint64_t imu_behind = 0;  // an epoch the IMU had not reached: back to heading-pending
  std::uint64_t restarts = 0;    // interval storage full while coupled
  std::uint64_t losses = 0;      // the filter dropped the INS states
};

// The transition of the 15 error states over `interval` from state i at
// bias (held constant), and the predicted state j.
void ins_transition(const Preintegration& interval, const NavState& i, const ImuBias& bias,
                    gnss::PppMatrix15* phi, gnss::PppMatrix15* q, NavState* j) noexcept;

class PppInsMotion final : public gnss::PppMotion {
 public:
  static Result<std::unique_ptr<PppInsMotion>> create(const PppInsConfig& config);
  ~PppInsMotion() override;
  PppInsMotion(const PppInsMotion&) = delete;
  PppInsMotion& operator=(const PppInsMotion&) = delete;

  // Samples strictly increasing in time (body frame).
  Status add_imu(const ImuSample& sample);
  // The GNSS position and velocity of the coming epoch (the SPP's): the
  // alignment's latitude and the heading. has_velocity false: position only.
  void set_gnss(GpsTime t, const Eigen::Vector3d& position_ecef_m,
                const Eigen::Vector3d& velocity_ecef_m_s, bool has_velocity) noexcept;

  bool predict(GpsTime t, gnss::PppMotionStep* step) override;
  bool corrected(GpsTime t, bool predicted, const gnss::PppSolution& solution,
                 const gnss::PppVector15& dx, gnss::PppMotionStart* start) override;
  void lost() override;

  [[nodiscard]] PppInsStatus status() const noexcept;
  // The state at the newest epoch; false before the start.
  bool newest(RtkInsState* out) const noexcept;
  [[nodiscard]] const PppInsCounters& counters() const noexcept;

 private:
  struct Impl;
  explicit PppInsMotion(const PppInsConfig& config);
  std::unique_ptr<Impl> impl_;
};

}  // namespace gici::ins
