// Loose-coupling factors: a GNSS position and a GNSS velocity (from any GNSS
// estimator's solution, or a solution file) on the INS states, with the
// antenna's lever arm l (body frame, from the IMU to the antenna phase
// centre).
//
//   position:  r = W (p + R l - z_p)                         blocks p, q
//   velocity:  r = W (v + R (w_eb x l) - z_v)                blocks q, sb
//              w_eb = (gyro - b_g) - R^T w_ie, the body rate against ECEF
//              at the epoch (gyro: the IMU sample nearest the epoch)
//
// Blocks as the IMU factor's (imu_factor.hpp): p (3), q (4, left-perturbed
// quaternion), sb (9: v, gyro bias, accelerometer bias). W is the inverse
// square root of the solution's 3x3 covariance. Analytic Jacobians.
#pragma once

#include <ceres/cost_function.h>

#include <Eigen/Core>

#include "gici/core/result.hpp"
#include "gici/estimator/ins/imu_model.hpp"

namespace gici::ins {

class GnssPositionFactor final : public ceres::CostFunction {
 public:
  GnssPositionFactor();
  // Errors when the covariance is not positive definite or a value is not finite.
  Status set(const Eigen::Vector3d& position_ecef_m, const Eigen::Matrix3d& covariance,
             const Eigen::Vector3d& lever_arm_body_m) noexcept;
  // Moves the measured position by delta (the window re-anchored onto a
  // displaced antenna, loose_coupling.hpp).
  void translate(const Eigen::Vector3d& delta_m) noexcept { z_ += delta_m; }
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;

 private:
  Eigen::Vector3d z_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d lever_ = Eigen::Vector3d::Zero();
  Eigen::Matrix3d sqrt_info_ = Eigen::Matrix3d::Identity();
};

class GnssVelocityFactor final : public ceres::CostFunction {
 public:
  GnssVelocityFactor();
  Status set(const Eigen::Vector3d& velocity_ecef_m_s, const Eigen::Matrix3d& covariance,
             const Eigen::Vector3d& lever_arm_body_m, const Eigen::Vector3d& gyro_rad_s) noexcept;
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;

 private:
  Eigen::Vector3d z_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d lever_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d gyro_ = Eigen::Vector3d::Zero();
  Eigen::Matrix3d sqrt_info_ = Eigen::Matrix3d::Identity();
};

// The antenna's position and velocity for an IMU state, as the factors
// above model them: r_a = p + R l, v_a = v + R (w_ib x l) - w_ie x R l with
// w_ib = gyro - b_g.
void antenna_motion(const NavState& s, const ImuBias& b, const Eigen::Vector3d& gyro_rad_s,
                    const Eigen::Vector3d& lever_arm_body_m, Eigen::Vector3d* position_m,
                    Eigen::Vector3d* velocity_m_s) noexcept;

}  // namespace gici::ins
