// Tight-coupling factors: one satellite's pseudorange or range rate (from
// Doppler) on the INS states and the receiver clock, and the receiver clock's
// dynamics between two states.
//
// The antenna is at r_a = p + R l and moves with
// v_a = v + R (w_ib x l) - w_ie x (R l), w_ib = gyro - b_g (l: lever arm in
// the body frame, IMU to antenna; gyro: the IMU reading at the epoch).
//
//   pseudorange:  e = (|r_s - r_a| + sagnac(r_s, r_a) + c_k - z) / sigma
//                 blocks p, q, clk
//   range rate:   e = (u . (v_s - v_a) + d(sagnac)/dt + d - z) / sigma
//                 u = (r_s - r_a) / |r_s - r_a|;  blocks p, q, sb, clk
//   clock:        e = [(c_j - c_i - (d_i + d_j) dt / 2) / sigma_c,
//                      (d_j - d_i) / sigma_d]   for every clock group
//                 sigma_c^2 = q_c dt (+ q_d dt^3 / 12), sigma_d^2 = q_d dt;
//                 blocks clk_i, clk_j
//
// sagnac(r_s, r_a) = w_e (x_s y_a - y_s x_a) / c, the rotation of the earth
// during the signal's flight. The clock block clk holds one bias per clock
// group (m) and one drift (m/s) shared by all groups (one oscillator):
// [c_0 .. c_{G-1}, d], G = kTcClockGroups. Blocks p, q, sb are those of the
// IMU factor (imu_factor.hpp). Analytic Jacobians.
#pragma once

#include <ceres/cost_function.h>

#include <Eigen/Core>

#include "gici/core/result.hpp"

namespace gici::ins {

// GPS (with QZSS, SBAS), GLONASS, Galileo, BeiDou, NavIC.
inline constexpr int kTcClockGroups = 5;
inline constexpr int kTcClockBlockSize = kTcClockGroups + 1;

class PseudorangeFactor final : public ceres::CostFunction {
 public:
  PseudorangeFactor();
  Status set(const Eigen::Vector3d& sat_position_m, double pseudorange_m, double sigma_m,
             int clock_group, const Eigen::Vector3d& lever_arm_body_m) noexcept;
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;
  // The unweighted residual (m) at the given state (p, q, clk).
  [[nodiscard]] double residual_m(const double* p, const double* q, const double* clk) const;
  [[nodiscard]] double sigma_m() const noexcept { return sigma_; }

 private:
  Eigen::Vector3d sat_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d lever_ = Eigen::Vector3d::Zero();
  double z_ = 0.0;
  double sigma_ = 1.0;
  int clock_ = 0;
};

class RangeRateFactor final : public ceres::CostFunction {
 public:
  RangeRateFactor();
  Status set(const Eigen::Vector3d& sat_position_m, const Eigen::Vector3d& sat_velocity_m_s,
             double range_rate_m_s, double sigma_m_s, const Eigen::Vector3d& lever_arm_body_m,
             const Eigen::Vector3d& gyro_rad_s) noexcept;
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;

 private:
  Eigen::Vector3d sat_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d sat_vel_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d lever_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d gyro_ = Eigen::Vector3d::Zero();
  double z_ = 0.0;
  double sigma_ = 1.0;
};

class ClockFactor final : public ceres::CostFunction {
 public:
  ClockFactor();
  // q_bias: white frequency noise of the bias (m^2/s); q_drift: random walk
  // of the drift (m^2/s^3).
  Status set(double dt_s, double q_bias_m2_s, double q_drift_m2_s3) noexcept;
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;

 private:
  double dt_ = 0.0;
  double w_bias_ = 1.0;
  double w_drift_ = 1.0;
};

// The antenna blocks of another estimator's state (the RTK solver's
// position pa and velocity va) tied to the INS state:
//   e = [(p + R l - pa) / sigma_p; (v + R (w_ib x l) - w_ie x R l - va) / sigma_v]
// blocks p, q, sb, pa (3), va (3).
class AntennaLinkFactor final : public ceres::CostFunction {
 public:
  AntennaLinkFactor();
  Status set(const Eigen::Vector3d& lever_arm_body_m, const Eigen::Vector3d& gyro_rad_s,
             double sigma_position_m, double sigma_velocity_m_s) noexcept;
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;

 private:
  Eigen::Vector3d lever_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d gyro_ = Eigen::Vector3d::Zero();
  double wp_ = 1.0;
  double wv_ = 1.0;
};

}  // namespace gici::ins
