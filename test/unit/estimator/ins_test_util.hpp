// Truth trajectories for the inertial tests: a motionless IMU on the
// rotating earth, and a smooth analytic motion near Tokyo (ENU offsets of
// tens of metres, turning yaw, small roll and pitch) with its exact IMU
// readings from the strapdown equations in ECEF.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>

#include "gici/core/constants.hpp"
#include "gici/core/geodesy.hpp"
#include "gici/estimator/ins/earth.hpp"
#include "gici/estimator/ins/imu_model.hpp"

namespace gici::ins::testing {

struct Truth {
  Eigen::Vector3d p, v;
  Eigen::Matrix3d r;            // body -> ECEF
  Eigen::Vector3d accel, gyro;  // exact IMU readings (body)
};

// The exact IMU readings of a motion: position, velocity and acceleration
// in ECEF at t, and the attitude as a function of time (its rate from
// five-point central differences, error ~h^4).
template <typename Rotation>
Truth exact_readings(double t, const Eigen::Vector3d& p, const Eigen::Vector3d& v,
                     const Eigen::Vector3d& a, const Rotation& rotation) {
  constexpr double h = 1e-3;
  Truth s;
  s.p = p;
  s.v = v;
  s.r = rotation(t);
  const Eigen::Matrix3d r_dot =
      (rotation(t - 2 * h) - 8 * rotation(t - h) + 8 * rotation(t + h) - rotation(t + 2 * h)) /
      (12 * h);
  const Eigen::Matrix3d w_eb = s.r.transpose() * r_dot;  // skew of the rate against ECEF
  const Eigen::Vector3d w_ie = earth_rotation_ecef();
  s.gyro = Eigen::Vector3d(w_eb(2, 1), w_eb(0, 2), w_eb(1, 0)) + s.r.transpose() * w_ie;
  // v_dot = R f - 2 w x v + g  =>  f = R^T (a + 2 w x v - g).
  s.accel = s.r.transpose() * (a + 2.0 * w_ie.cross(s.v) - gravity_ecef(s.p));
  return s;
}

class Trajectory {
 public:
  // moving = false: the IMU stands still, body axes = local ENU.
  explicit Trajectory(bool moving) : moving_(moving) {
    origin_ = Geodetic{35.3 * kDegToRad, 139.5 * kDegToRad, 60.0};
    p0_ = geodetic_to_ecef(origin_);
    c_en_ = rotation_ecef_to_enu(origin_).transpose();
  }

  // ENU offset from the origin and its analytic derivatives (order 0, 1, 2);
  // differentiating ECEF coordinates numerically would lose digits.
  Eigen::Vector3d enu(double t, int order) const {
    if (!moving_)
      return Eigen::Vector3d::Zero();
    switch (order) {
      case 0:
        return {20.0 * std::sin(0.3 * t), 15.0 * (1.0 - std::cos(0.3 * t)),
                0.5 * std::sin(0.5 * t)};
      case 1:
        return {6.0 * std::cos(0.3 * t), 4.5 * std::sin(0.3 * t), 0.25 * std::cos(0.5 * t)};
      default:
        return {-1.8 * std::sin(0.3 * t), 1.35 * std::cos(0.3 * t), -0.125 * std::sin(0.5 * t)};
    }
  }
  Eigen::Matrix3d rotation(double t) const {
    if (!moving_)
      return c_en_;
    const double yaw = 0.3 * t + 0.2 * std::sin(0.7 * t);
    const double pitch = 0.05 * std::sin(0.4 * t);
    const double roll = 0.08 * std::sin(0.6 * t);
    const Eigen::Matrix3d r_nb = (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                                  Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
                                  Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
                                     .toRotationMatrix();
    return c_en_ * r_nb;
  }

  // Position derivatives analytic; the attitude rate from five-point central
  // differences of the analytic rotation (error ~h^4).
  Truth at(double t) const {
    return exact_readings(t, p0_ + c_en_ * enu(t, 0), c_en_ * enu(t, 1), c_en_ * enu(t, 2),
                          [this](double x) { return rotation(x); });
  }

 private:
  bool moving_;
  Geodetic origin_;
  Eigen::Vector3d p0_;
  Eigen::Matrix3d c_en_;
};

// A car near Tokyo: parked for park_s seconds, then it pulls away (speed
// ramping up over ramp_s with a raised cosine) along an ellipse of 20 m x 15 m
// semi-axes, at up to about 6 m/s, with its forward axis (body x) on the
// path's tangent -- no side slip -- and a small pitch and roll. Body frame
// forward-left-up; at rest its axes are ENU. The IMU readings are exact, as
// Trajectory's.
class CarTrajectory {
 public:
  CarTrajectory(double park_s = 20.0, double ramp_s = 8.0) : park_s_(park_s), ramp_s_(ramp_s) {
    origin_ = Geodetic{35.3 * kDegToRad, 139.5 * kDegToRad, 60.0};
    p0_ = geodetic_to_ecef(origin_);
    c_en_ = rotation_ecef_to_enu(origin_).transpose();
  }

  // Path parameter u(t) and its first two derivatives.
  Eigen::Vector3d path_parameter(double t) const {
    const double tau = t - park_s_;
    if (tau <= 0.0)
      return Eigen::Vector3d::Zero();
    const double k = kPi / ramp_s_;
    if (tau < ramp_s_)
      return {0.5 * tau - 0.5 / k * std::sin(k * tau), 0.5 * (1.0 - std::cos(k * tau)),
              0.5 * k * std::sin(k * tau)};
    return {0.5 * ramp_s_ + (tau - ramp_s_), 1.0, 0.0};
  }
  // Ellipse and its derivatives in u.
  static Eigen::Vector3d path(double u, int order) {
    switch (order) {
      case 0:
        return {20.0 * std::sin(0.3 * u), 15.0 * (1.0 - std::cos(0.3 * u)),
                0.5 * std::sin(0.2 * u)};
      case 1:
        return {6.0 * std::cos(0.3 * u), 4.5 * std::sin(0.3 * u), 0.1 * std::cos(0.2 * u)};
      default:
        return {-1.8 * std::sin(0.3 * u), 1.35 * std::cos(0.3 * u), -0.02 * std::sin(0.2 * u)};
    }
  }
  Eigen::Matrix3d rotation(double t) const {
    const double u = path_parameter(t)(0);
    const Eigen::Vector3d d = path(u, 1);
    const double yaw = std::atan2(d.y(), d.x());
    const double pitch = -std::atan2(d.z(), std::hypot(d.x(), d.y()));
    const double roll = 0.02 * std::sin(0.4 * u);
    const Eigen::Matrix3d r_nb = (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                                  Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
                                  Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
                                     .toRotationMatrix();
    return c_en_ * r_nb;
  }
  Truth at(double t) const {
    const Eigen::Vector3d u = path_parameter(t);
    return exact_readings(t, p0_ + c_en_ * path(u(0), 0), c_en_ * path(u(0), 1) * u(1),
                          c_en_ * (path(u(0), 2) * u(1) * u(1) + path(u(0), 1) * u(2)),
                          [this](double x) { return rotation(x); });
  }
  [[nodiscard]] const Geodetic& origin() const noexcept { return origin_; }

 private:
  static constexpr double kPi = 3.14159265358979323846;
  double park_s_, ramp_s_;
  Geodetic origin_;
  Eigen::Vector3d p0_;
  Eigen::Matrix3d c_en_;
};

inline NavState nav(const Truth& s) {
  return NavState{s.p, s.v, s.r};
}

}  // namespace gici::ins::testing
