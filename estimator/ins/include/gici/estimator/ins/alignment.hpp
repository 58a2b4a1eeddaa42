// Static coarse alignment: roll, pitch and gyro bias from an IMU at rest.
//
// Frames: the local level frame is ENU; the body frame is the IMU's own,
// z up when it lies flat (the BMI088 reads +1 g on z then). The attitude
// R_nb = Rz(yaw) Ry(pitch) Rx(roll) turns body vectors into ENU. At rest the
// accelerometers read the reaction to gravity, f_b = R_nb^T [0, 0, g], so
//   roll = atan2(f_y, f_z),  pitch = atan2(-f_x, sqrt(f_y^2 + f_z^2)),
// from the mean specific force. The gyros read the earth's rotation plus
// their bias; the earth rate in ENU is w [0, cos(lat), sin(lat)]. Without a
// heading only its vertical part can be removed: the horizontal part,
// w cos(lat) (11.5 deg/h at 40 deg latitude), stays in the bias estimate
// and is reported as its uncertainty. With a heading (from GNSS velocity,
// later in the initialisation) the whole earth rate is removed.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <span>

#include "gici/core/geodesy.hpp"
#include "gici/core/imu.hpp"
#include "gici/core/result.hpp"

namespace gici::ins {

struct StaticAlignmentConfig {
  int min_samples = 100;
  // Largest standard deviation of any accelerometer and any gyro axis for
  // the IMU to count as at rest. A parked car with its engine running shakes
  // a low-cost IMU by up to 0.14 m/s^2 and 0.045 rad/s (gins-drive); driving
  // gives 0.4-1.3 m/s^2.
  double max_accel_std_m_s2 = 0.2;
  double max_gyro_std_rad_s = 0.06;
  // Largest mean rate for the IMU to count as at rest: a steady turn at
  // constant speed reads a steady rate and a steady specific force (small
  // standard deviations), and the alignment would take its rate for the
  // gyro bias. 5 deg/s is above any bias of a MEMS gyro in use (BMI088 zero-
  // rate offset: +-1 deg/s) and below a car's turn (a 90 deg corner on a
  // 40 m radius at 8 m/s: 11.5 deg/s).
  double max_gyro_mean_rad_s = 5.0 * 3.14159265358979323846 / 180.0;
};

struct StaticAlignment {
  int samples = 0;
  double roll_rad = 0.0;
  double pitch_rad = 0.0;
  std::optional<double> yaw_rad;                       // as given
  Eigen::Matrix3d r_nb = Eigen::Matrix3d::Identity();  // yaw 0 when not given
  Eigen::Vector3d mean_accel_m_s2 = Eigen::Vector3d::Zero();
  Eigen::Vector3d mean_gyro_rad_s = Eigen::Vector3d::Zero();
  Eigen::Vector3d gyro_bias_rad_s = Eigen::Vector3d::Zero();
  double gyro_bias_uncertainty_rad_s = 0.0;  // earth rate left in the estimate
  double accel_std_m_s2 = 0.0;               // largest axis
  double gyro_std_rad_s = 0.0;               // largest axis
  double gravity_m_s2 = 0.0;                 // measured magnitude
};

// Errors: too few samples, non-finite values, or motion (a standard
// deviation above the configured one, named in the message).
Result<StaticAlignment> align_static(std::span<const ImuSample> samples, double latitude_rad,
                                     std::optional<double> yaw_rad = std::nullopt,
                                     const StaticAlignmentConfig& config = {});

// In-motion heading of a vehicle moving forward without side slip: the
// attitude r_eb (body -> ECEF) turned about the local vertical at geo so that
// the body's forward axis points along the horizontal velocity. nullopt when
// the horizontal speed is below min_speed_m_s or the forward axis is within
// about 17 deg of the vertical.
std::optional<Eigen::Matrix3d> heading_from_velocity(const Eigen::Matrix3d& r_eb,
                                                     const Eigen::Vector3d& velocity_ecef_m_s,
                                                     const Geodetic& geo,
                                                     double min_speed_m_s) noexcept;

}  // namespace gici::ins
