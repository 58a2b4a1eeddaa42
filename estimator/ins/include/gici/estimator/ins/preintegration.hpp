// IMU pre-integration in ECEF with the earth's rotation.
//
// Between two states i and j the IMU samples are summed, relative to the body
// frame at i, into the increments
//   dR = prod Exp((w_k - bg) dt),  dv = sum dR_k (a_k - ba) dt,
//   dp = sum (dv_k dt + 1/2 dR_k (a_k - ba) dt^2),
// with their Jacobians on the biases (Forster et al., "On-Manifold
// Preintegration for Real-Time Visual-Inertial Odometry", 2017) and their
// covariance from the noise densities. The earth enters through the inertial
// frame that coincides with ECEF at t_i: with E = Rz(omega dt) (earth.hpp)
// the strapdown equations in that frame give, exactly,
//   E R_j                         = R_i dR
//   E (v_j + w x p_j) - (v_i + w x p_i) = R_i dv + G_v dt
//   E p_j - p_i - (v_i + w x p_i) dt    = R_i dp + 1/2 G_p dt^2
// where G_v and G_p are the single and double time integrals of the
// gravitation seen in that frame, divided by dt and dt^2/2, evaluated with
// Simpson's rule from its values at p_i, at the mean position and at p_j
// (turned by E) -- the only approximation of the model. predict() solves these for state j;
// residual() evaluates them for the factor of the graph.
//
// Memory: the samples are kept (for re-integration when the bias estimate
// moves away from the linearisation point) in storage reserved at
// construction; add() never allocates and refuses a sample past capacity.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <span>
#include <vector>

#include "gici/core/imu.hpp"
#include "gici/core/result.hpp"
#include "gici/estimator/ins/imu_model.hpp"

namespace gici::ins {

struct PreintegrationConfig {
  ImuNoise noise;
  int max_samples = 4000;  // 20 s at 200 Hz
  // Re-integrate instead of the first-order bias correction when the bias
  // has moved this far from the linearisation point.
  double reintegrate_gyro_bias_rad_s = 2e-3;
  double reintegrate_accel_bias_m_s2 = 0.05;
};

// Index blocks of the 15-dimensional error state [dphi, dv, dp, dbg, dba].
inline constexpr int kRot = 0, kVel = 3, kPos = 6, kBg = 9, kBa = 12;
using Matrix15 = Eigen::Matrix<double, 15, 15>;
using Vector15 = Eigen::Matrix<double, 15, 1>;

// What a pre-integrated interval hands to its factor: the increments at the
// linearisation bias and their bias Jacobians.
struct Increments {
  double dt_s = 0.0;
  ImuBias bias;  // linearisation point
  Eigen::Matrix3d delta_r = Eigen::Matrix3d::Identity();
  Eigen::Vector3d delta_v = Eigen::Vector3d::Zero();
  Eigen::Vector3d delta_p = Eigen::Vector3d::Zero();
  Eigen::Matrix3d dr_dbg = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d dv_dbg = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d dv_dba = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d dp_dbg = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d dp_dba = Eigen::Matrix3d::Zero();
};

// Jacobians of the 15 residuals on each state quantity (15 x 3 each). The
// attitudes are perturbed on the left in ECEF, R <- Exp(theta) R, with
// theta a full-angle rotation vector.
struct ImuResidualJacobians {
  using Block = Eigen::Matrix<double, 15, 3>;
  Block p_i, theta_i, v_i, bg_i, ba_i;
  Block p_j, theta_j, v_j, bg_j, ba_j;
};

// The residual of the relations above for increments `inc` between states i
// and j (bias_i corrects the increments to first order), and optionally its
// Jacobians. The gravitation's dependence on position uses a point-mass
// gradient (the J2 part of the gradient, 0.1 %, is left out).
[[nodiscard]] Vector15 imu_residual(const Increments& inc, const NavState& i, const ImuBias& bias_i,
                                    const NavState& j, const ImuBias& bias_j,
                                    ImuResidualJacobians* jacobians = nullptr) noexcept;

class Preintegration {
 public:
  // One kept integration step: constant specific force and rate over dt.
  struct Step {
    double dt;
    Eigen::Vector3d accel;
    Eigen::Vector3d gyro;
  };

  explicit Preintegration(const PreintegrationConfig& config = {});

  // Starts an empty interval linearised at `bias`.
  void reset(const ImuBias& bias);

  // One integration step of dt seconds with a specific force and an angular
  // rate taken as constant over the step. Errors: dt <= 0 or above 1 s,
  // non-finite values, storage full (the interval is left unchanged).
  Status add(double dt_s, const Eigen::Vector3d& accel_m_s2, const Eigen::Vector3d& gyro_rad_s);
  // The step between two consecutive samples, with their mean (trapezoid).
  Status add(const ImuSample& from, const ImuSample& to);

  // Integrates the kept samples again at a new linearisation point.
  void reintegrate(const ImuBias& bias);
  // Re-integrates if `bias` is past the configured distance; true if it did.
  bool reintegrate_if_far(const ImuBias& bias);

  [[nodiscard]] double duration_s() const noexcept { return inc_.dt_s; }
  [[nodiscard]] int sample_count() const noexcept { return static_cast<int>(samples_.size()); }
  [[nodiscard]] const ImuBias& linearisation_bias() const noexcept { return inc_.bias; }
  [[nodiscard]] const Increments& increments() const noexcept { return inc_; }
  // The kept steps, oldest first (what reintegrate() integrates again).
  [[nodiscard]] std::span<const Step> steps() const noexcept { return samples_; }
  [[nodiscard]] int capacity() const noexcept { return static_cast<int>(samples_.capacity()); }

  // Increments at the linearisation point.
  [[nodiscard]] const Eigen::Matrix3d& delta_r() const noexcept { return inc_.delta_r; }
  [[nodiscard]] const Eigen::Vector3d& delta_v() const noexcept { return inc_.delta_v; }
  [[nodiscard]] const Eigen::Vector3d& delta_p() const noexcept { return inc_.delta_p; }
  // Increments corrected to first order for another bias.
  [[nodiscard]] Eigen::Matrix3d corrected_delta_r(const ImuBias& bias) const noexcept;
  [[nodiscard]] Eigen::Vector3d corrected_delta_v(const ImuBias& bias) const noexcept;
  [[nodiscard]] Eigen::Vector3d corrected_delta_p(const ImuBias& bias) const noexcept;

  // Bias Jacobians of the increments (rotation as a right perturbation).
  [[nodiscard]] const Eigen::Matrix3d& dr_dbg() const noexcept { return inc_.dr_dbg; }
  [[nodiscard]] const Eigen::Matrix3d& dv_dbg() const noexcept { return inc_.dv_dbg; }
  [[nodiscard]] const Eigen::Matrix3d& dv_dba() const noexcept { return inc_.dv_dba; }
  [[nodiscard]] const Eigen::Matrix3d& dp_dbg() const noexcept { return inc_.dp_dbg; }
  [[nodiscard]] const Eigen::Matrix3d& dp_dba() const noexcept { return inc_.dp_dba; }

  // Covariance of [dphi, dv, dp] of the increments and of the bias changes
  // over the interval (random walk), 15 x 15 in the error-state order above.
  [[nodiscard]] const Matrix15& covariance() const noexcept { return covariance_; }

  // State j from state i over the interval, with `bias` held constant.
  [[nodiscard]] NavState predict(const NavState& i, const ImuBias& bias) const noexcept;

  // The 15 residuals of the three relations above plus the bias random walk
  // (bias_j - bias_i), in the body frame at i:
  //   r_R = Log(dR(bg)^T R_i^T E R_j), r_v = R_i^T (...) - dv(b), r_p likewise.
  [[nodiscard]] Vector15 residual(const NavState& i, const ImuBias& bias_i, const NavState& j,
                                  const ImuBias& bias_j) const noexcept;

 private:
  void integrate(const Step& step) noexcept;
  void clear_increments(const ImuBias& bias) noexcept;
  PreintegrationConfig config_;
  std::vector<Step> samples_;
  Increments inc_;
  int steps_ = 0;
  Matrix15 covariance_;
};

// Two steps closer than this (s) are one cut.
inline constexpr double kPreintegrationSplitTolerance_s = 1e-9;

// Integrates the steps of `src` covering its first `duration` seconds into
// `head` and the rest into `tail` (either may be null), both linearised at
// `bias`; the step straddling the cut is split in two. Returns the gyro
// reading of the step at the cut. Allocates nothing.
Eigen::Vector3d split_preintegration(const Preintegration& src, double duration,
                                     const ImuBias& bias, Preintegration* head,
                                     Preintegration* tail) noexcept;

}  // namespace gici::ins
