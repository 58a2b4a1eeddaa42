// Truth trajectory of a car from a list of driving segments.
//
// The car drives at a constant ellipsoidal height with its velocity along its
// heading (no side slip). Speed and heading come in closed form from the
// segments: the longitudinal acceleration (accelerate, decelerate) and the
// path curvature (turns) each follow a shape that rises and falls with
// raised-cosine ramps of `ramp_s`, so acceleration, yaw rate, jerk and yaw
// acceleration are continuous (no steps in the IMU signal). Latitude,
// longitude and the distance driven are integrated from the north and east
// velocity with fourth-order Runge-Kutta on the output grid (the IMU rate):
//   dlat/dt = v_N / (M + h),  dlon/dt = v_E / ((N + h) cos lat).
// Attitude, body frame FRD (forward-right-down), against local NED: yaw =
// heading, roll = -k_roll * a_lateral (the body leans out of a turn), pitch
// = k_pitch * a_longitudinal (squat when accelerating, dive when braking).
// Everything the IMU needs follows analytically from this state:
//   a_e  = R_en (dv_n/dt + w_en x v_n)      (w_en: transport rate)
//   f_b  = R_be (a_e + 2 w_ie x v_e - g(p)) (g: ins::gravity_ecef)
//   w_ib = R_be w_ie + R_bn w_en + w_nb     (w_nb from the Euler rates)
// Road grade is not modelled (the height stays constant).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <string_view>
#include <vector>

#include "gici/core/geodesy.hpp"
#include "gici/core/result.hpp"

namespace gici::scenario {

enum class SegmentKind : std::uint8_t { kStop, kAccelerate, kCruise, kTurn, kDecelerate };

std::string_view to_string(SegmentKind kind) noexcept;

// One driving manoeuvre.
//   stop:       stand still for duration_s (the car must be standing).
//   accelerate: to speed_m_s (up or down) at up to TrajectoryConfig::max_accel_m_s2.
//   cruise:     at the current speed for duration_s, or for distance_m when > 0.
//   turn:       by angle_deg (positive right, negative left) on radius_m, at the
//               current speed (which must be above 0.5 m/s).
//   decelerate: to a stop at up to max_decel_m_s2.
struct Segment {
  SegmentKind kind = SegmentKind::kStop;
  double duration_s = 0.0;
  double speed_m_s = 0.0;
  double distance_m = 0.0;
  double angle_deg = 0.0;
  double radius_m = 0.0;
};

struct TrajectoryConfig {
  Geodetic start{35.3100 * 0.017453292519943295, 139.5300 * 0.017453292519943295, 40.0};
  double heading_deg = 30.0;  // clockwise from north
  std::vector<Segment> segments;
  double rate_hz = 100.0;  // output grid (the IMU rate)
  double max_accel_m_s2 = 1.5;
  double max_decel_m_s2 = 2.0;
  double ramp_s = 1.0;              // acceleration and curvature ramps
  double roll_deg_per_m_s2 = 0.4;   // body roll per lateral acceleration
  double pitch_deg_per_m_s2 = 0.3;  // body pitch per longitudinal acceleration
};

// The full kinematic state at one instant.
struct TruthState {
  double t_s = 0.0;  // since the start
  Geodetic llh;
  Eigen::Vector3d p_ecef_m = Eigen::Vector3d::Zero();  // IMU (body origin)
  Eigen::Vector3d v_ecef_m_s = Eigen::Vector3d::Zero();
  Eigen::Vector3d a_ecef_m_s2 = Eigen::Vector3d::Zero();
  Eigen::Vector3d v_ned_m_s = Eigen::Vector3d::Zero();
  Eigen::Matrix3d r_eb = Eigen::Matrix3d::Identity();  // body -> ECEF
  Eigen::Matrix3d r_nb = Eigen::Matrix3d::Identity();  // body -> NED
  double roll_rad = 0.0, pitch_rad = 0.0, yaw_rad = 0.0;
  double speed_m_s = 0.0;
  double distance_m = 0.0;                               // driven since the start
  Eigen::Vector3d omega_eb_b = Eigen::Vector3d::Zero();  // body against ECEF, body axes
  Eigen::Vector3d gyro_rad_s = Eigen::Vector3d::Zero();  // body against inertial space
  Eigen::Vector3d accel_m_s2 = Eigen::Vector3d::Zero();  // specific force, body axes

  // A point fixed in the body (lever arm, body axes): position and velocity in ECEF.
  [[nodiscard]] Eigen::Vector3d point_ecef_m(const Eigen::Vector3d& lever_b) const {
    return p_ecef_m + r_eb * lever_b;
  }
  [[nodiscard]] Eigen::Vector3d point_velocity_ecef_m_s(const Eigen::Vector3d& lever_b) const {
    return v_ecef_m_s + r_eb * omega_eb_b.cross(lever_b);
  }
};

class Trajectory {
 public:
  // Plans the segments and integrates the grid. Errors name the segment
  // (index from 0) and the reason.
  static Result<Trajectory> create(const TrajectoryConfig& config);

  [[nodiscard]] double duration_s() const noexcept { return duration_s_; }
  [[nodiscard]] double step_s() const noexcept { return step_s_; }
  // Grid points k = 0 .. grid_size() - 1 at t = k * step_s().
  [[nodiscard]] std::size_t grid_size() const noexcept { return nodes_.size(); }
  [[nodiscard]] TruthState grid(std::size_t k) const;
  // Any t in [0, duration] (and up to 1 s beyond either end, where the car
  // keeps its end motion): one Runge-Kutta step from the nearest grid point
  // before it (the first or last one beyond the ends).
  [[nodiscard]] TruthState at(double t_s) const;
  [[nodiscard]] const TrajectoryConfig& config() const noexcept { return config_; }

  // Longitudinal and heading kinematics at t.
  struct Motion {
    double speed = 0.0, accel = 0.0, jerk = 0.0;
    double heading = 0.0, yaw_rate = 0.0, yaw_accel = 0.0;
  };
  [[nodiscard]] Motion motion(double t_s) const noexcept;

  struct Plan {  // one segment as planned
    SegmentKind kind = SegmentKind::kStop;
    double t0 = 0.0, duration = 0.0, ramp = 0.0;
    double v0 = 0.0, heading0 = 0.0;
    double accel = 0.0;      // amplitude of the acceleration shape
    double curvature = 0.0;  // amplitude of the curvature shape (signed, 1/m)
  };
  [[nodiscard]] const std::vector<Plan>& plan() const noexcept { return plan_; }

 private:
  struct Node {
    double lat, lon, s;
  };
  Trajectory() = default;
  [[nodiscard]] Node rk4(const Node& from, double t0, double dt) const noexcept;
  [[nodiscard]] TruthState state(double t_s, const Node& node) const;

  TrajectoryConfig config_;
  std::vector<Plan> plan_;
  std::vector<Node> nodes_;
  double duration_s_ = 0.0;
  double step_s_ = 0.01;
};

}  // namespace gici::scenario
