// Error model of a MEMS IMU and its biases.
//
// Defaults are BMI088-class (Bosch BST-BMI088-DS001 data sheet, typical
// values): gyroscope output noise density 0.014 deg/s/sqrt(Hz), accelerometer
// 175 ug/sqrt(Hz), gyroscope bias instability about 2 deg/h. The data sheet
// gives no bias random walk; the defaults below are assumptions that let the
// bias wander by about its instability in 100 s (gyro) and by about 40 ug in
// 100 s (accelerometer). Measure a board's own figures with an Allan
// variance and put them in the configuration.
#pragma once

#include <Eigen/Core>

#include <string_view>

#include "gici/core/constants.hpp"
#include "gici/core/imu.hpp"
#include "gici/core/result.hpp"

namespace gici::ins {

inline constexpr double kStandardGravity_m_s2 = 9.80665;

struct ImuNoise {
  double gyro_noise_density = 0.014 * kDegToRad;                         // rad/s/sqrt(Hz)
  double accel_noise_density = 175e-6 * kStandardGravity_m_s2;           // m/s^2/sqrt(Hz)
  double gyro_bias_random_walk = 2.0 / 3600.0 * kDegToRad / 10.0;        // rad/s/sqrt(s)
  double accel_bias_random_walk = 40e-6 * kStandardGravity_m_s2 / 10.0;  // m/s^2/sqrt(s)
};

// Spell both members when bracing one (ImuBias{g, Eigen::Vector3d::Zero()}):
// a bare {} for an Eigen vector leaves it uninitialised.
struct ImuBias {
  Eigen::Vector3d gyro_rad_s = Eigen::Vector3d::Zero();
  Eigen::Vector3d accel_m_s2 = Eigen::Vector3d::Zero();
};

// Position, velocity and attitude in ECEF: p and v of the IMU, and the
// rotation body -> ECEF.
struct NavState {
  Eigen::Vector3d p_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d v_m_s = Eigen::Vector3d::Zero();
  Eigen::Matrix3d r_eb = Eigen::Matrix3d::Identity();
};

// An IMU sample an estimator can take: finite, and after `previous` (null:
// the first). The error names `who` and the reason.
Status check_imu_sample(const ImuSample& sample, const ImuSample* previous,
                        std::string_view who) noexcept;

}  // namespace gici::ins
