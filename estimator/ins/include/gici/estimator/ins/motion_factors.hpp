// Motion constraints of a land vehicle as factors on the INS states.
//
//   NonHolonomicFactor  r = W [e_y, e_z]^T R^T v        blocks q, sb
//     A car neither slides sideways nor jumps: the velocity of the IMU in
//     the body frame (forward-right-down, axes on the car's) has near-zero
//     right and down components. The IMU's offset from the rear axle turns
//     yaw rate into a small lateral velocity; the sigmas cover it.
//   ZeroVelocityFactor  r = W v                           block sb
//   ZeroRateFactor      r = W (gyro - b_g - R^T w_ie)     blocks q, sb
//     At rest the body does not turn against the earth: the mean gyro
//     reading over the rest interval is the earth rate plus the bias.
//
// Blocks as imu_factor.hpp's: q (4, left-perturbed quaternion, tangent half
// the rotation vector), sb (9: v, gyro bias, accelerometer bias). Analytic
// Jacobians.
#pragma once

#include <ceres/cost_function.h>

#include <Eigen/Core>

#include "gici/core/result.hpp"

namespace gici::ins {

class NonHolonomicFactor final : public ceres::CostFunction {
 public:
  NonHolonomicFactor();
  Status set(double lateral_sigma_m_s, double vertical_sigma_m_s) noexcept;
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;

 private:
  double w_lateral_ = 1.0, w_vertical_ = 1.0;
};

class ZeroVelocityFactor final : public ceres::CostFunction {
 public:
  ZeroVelocityFactor();
  Status set(double sigma_m_s) noexcept;
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;

 private:
  double w_ = 1.0;
};

class ZeroRateFactor final : public ceres::CostFunction {
 public:
  ZeroRateFactor();
  // mean_gyro: the mean reading over the rest interval; sigma per axis.
  Status set(const Eigen::Vector3d& mean_gyro_rad_s, double sigma_rad_s) noexcept;
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;

 private:
  Eigen::Vector3d gyro_ = Eigen::Vector3d::Zero();
  double w_ = 1.0;
};

}  // namespace gici::ins
