#include "gici/scenario/trajectory.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "gici/core/constants.hpp"
#include "gici/estimator/ins/earth.hpp"

namespace gici::scenario {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kMinTurnSpeed_m_s = 0.5;
constexpr double kStandingSpeed_m_s = 1e-9;
constexpr double kExtension_s = 1.0;

// The segment shape: 0 -> 1 by a raised cosine over `ramp`, 1, then back
// to 0 over the last `ramp` of `total` (total >= 2 ramp).
struct Shape {
  double value, rate, integral;
};
Shape shape(double tau, double total, double ramp) noexcept {
  const double hold = total - 2.0 * ramp;
  if (ramp <= 0.0)
    return {1.0, 0.0, tau};
  if (tau < ramp) {
    const double w = kPi / ramp;
    return {0.5 * (1.0 - std::cos(w * tau)), 0.5 * w * std::sin(w * tau),
            0.5 * tau - std::sin(w * tau) / (2.0 * w)};
  }
  if (tau <= ramp + hold)
    return {1.0, 0.0, 0.5 * ramp + (tau - ramp)};
  const double u = std::max(0.0, total - tau);
  const double w = kPi / ramp;
  return {0.5 * (1.0 - std::cos(w * u)), -0.5 * w * std::sin(w * u),
          (total - ramp) - (0.5 * u - std::sin(w * u) / (2.0 * w))};
}

Eigen::Matrix3d rotation_ned_to_ecef(double lat, double lon) {
  const Eigen::Matrix3d enu = rotation_ecef_to_enu(lat, lon);  // rows e, n, u
  Eigen::Matrix3d r;
  r.col(0) = enu.row(1).transpose();
  r.col(1) = enu.row(0).transpose();
  r.col(2) = -enu.row(2).transpose();
  return r;
}

Eigen::Matrix3d rotation_from_euler(double roll, double pitch, double yaw) {
  const double cr = std::cos(roll), sr = std::sin(roll);
  const double cp = std::cos(pitch), sp = std::sin(pitch);
  const double cy = std::cos(yaw), sy = std::sin(yaw);
  Eigen::Matrix3d rz, ry, rx;
  rz << cy, -sy, 0, sy, cy, 0, 0, 0, 1;
  ry << cp, 0, sp, 0, 1, 0, -sp, 0, cp;
  rx << 1, 0, 0, 0, cr, -sr, 0, sr, cr;
  return rz * ry * rx;
}

}  // namespace

std::string_view to_string(SegmentKind kind) noexcept {
  switch (kind) {
    case SegmentKind::kStop:
      return "stop";
    case SegmentKind::kAccelerate:
      return "accelerate";
    case SegmentKind::kCruise:
      return "cruise";
    case SegmentKind::kTurn:
      return "turn";
    case SegmentKind::kDecelerate:
      return "decelerate";
  }
  return "unknown";
}

Result<Trajectory> Trajectory::create(const TrajectoryConfig& config) {
  if (!(config.rate_hz >= 1.0 && config.rate_hz <= 2000.0))
    return make_error(Errc::kOutOfRange, "trajectory: rate {} Hz outside 1 .. 2000 Hz",
                      config.rate_hz);
  if (!(config.max_accel_m_s2 > 0.0 && config.max_accel_m_s2 <= 10.0) ||
      !(config.max_decel_m_s2 > 0.0 && config.max_decel_m_s2 <= 10.0))
    return make_error(Errc::kOutOfRange,
                      "trajectory: max_accel / max_decel must be in (0, 10] m/s^2");
  if (!(config.ramp_s >= 0.0 && config.ramp_s <= 30.0))
    return make_error(Errc::kOutOfRange, "trajectory: ramp {} s outside 0 .. 30 s", config.ramp_s);
  if (!(std::abs(config.start.lat_rad) < 80.0 * kDegToRad) ||
      !(std::abs(config.start.h_m) < 10000.0) || !std::isfinite(config.start.lon_rad))
    return make_error(Errc::kOutOfRange,
                      "trajectory: start latitude beyond +-80 deg or height beyond +-10 km");
  if (config.segments.empty())
    return make_error(Errc::kInvalidArgument, "trajectory: no segments");
  if (!std::isfinite(config.heading_deg) || !std::isfinite(config.roll_deg_per_m_s2) ||
      !std::isfinite(config.pitch_deg_per_m_s2))
    return make_error(Errc::kInvalidArgument, "trajectory: non-finite heading or attitude gain");

  Trajectory tr;
  tr.config_ = config;
  tr.step_s_ = 1.0 / config.rate_hz;
  double t = 0.0;
  double v = 0.0;
  double heading = config.heading_deg * kDegToRad;
  for (std::size_t i = 0; i < config.segments.size(); ++i) {
    const Segment& seg = config.segments[i];
    Plan p;
    p.kind = seg.kind;
    p.t0 = t;
    p.v0 = v;
    p.heading0 = heading;
    const auto fail = [&](std::string_view why) {
      return make_error(Errc::kInvalidArgument, "trajectory: segment {} ({}): {}", i,
                        to_string(seg.kind), why);
    };
    switch (seg.kind) {
      case SegmentKind::kStop:
        if (v > kStandingSpeed_m_s)
          return fail("the car is moving (decelerate first)");
        if (!(seg.duration_s > 0.0 && seg.duration_s <= 86400.0))
          return fail("duration_s must be in (0, 86400]");
        p.duration = seg.duration_s;
        break;
      case SegmentKind::kCruise:
        if (seg.distance_m > 0.0) {
          if (v < kMinTurnSpeed_m_s)
            return fail("cruise by distance needs a speed above 0.5 m/s");
          if (!(seg.distance_m <= 1e6))
            return fail("distance_m above 1000 km");
          p.duration = seg.distance_m / v;
        } else {
          if (!(seg.duration_s > 0.0 && seg.duration_s <= 86400.0))
            return fail("give distance_m > 0 or duration_s in (0, 86400]");
          p.duration = seg.duration_s;
        }
        break;
      case SegmentKind::kAccelerate:
      case SegmentKind::kDecelerate: {
        const double target = seg.kind == SegmentKind::kDecelerate ? 0.0 : seg.speed_m_s;
        if (!(target >= 0.0 && target <= 70.0))
          return fail("speed_m_s must be in [0, 70]");
        const double dv = target - v;
        const double limit = dv >= 0.0 ? config.max_accel_m_s2 : config.max_decel_m_s2;
        if (std::abs(dv) < 1e-9)
          return fail("already at that speed");
        const double hold_plus_ramp = std::abs(dv) / limit;
        if (hold_plus_ramp >= config.ramp_s) {
          p.ramp = config.ramp_s;
          p.duration = hold_plus_ramp + config.ramp_s;
          p.accel = std::copysign(limit, dv);
        } else {
          p.ramp = config.ramp_s;
          p.duration = 2.0 * config.ramp_s;
          p.accel = dv / config.ramp_s;
        }
        if (p.ramp == 0.0) {
          p.duration = hold_plus_ramp;
          p.accel = std::copysign(limit, dv);
        }
        v = target;
        break;
      }
      case SegmentKind::kTurn: {
        if (v < kMinTurnSpeed_m_s)
          return fail("turns need a speed above 0.5 m/s (accelerate first)");
        if (!(seg.radius_m >= 3.0 && seg.radius_m <= 1e5))
          return fail("radius_m must be in [3, 1e5]");
        if (!(std::abs(seg.angle_deg) > 0.0 && std::abs(seg.angle_deg) <= 720.0))
          return fail("angle_deg must be non-zero, within +-720");
        const double angle = seg.angle_deg * kDegToRad;
        const double arc_time = std::abs(angle) * seg.radius_m / v;  // duration - ramp
        p.ramp = std::min(config.ramp_s, arc_time);
        p.duration = arc_time + p.ramp;
        p.curvature = std::copysign(1.0 / seg.radius_m, angle);
        heading += angle;
        break;
      }
    }
    t += p.duration;
    tr.plan_.push_back(p);
  }
  tr.duration_s_ = t;
  if (t > 7.0 * 86400.0)
    return make_error(Errc::kOutOfRange, "trajectory: {} s is longer than a week", t);

  const auto n = static_cast<std::size_t>(std::floor(t * config.rate_hz + 1e-9)) + 1;
  tr.nodes_.reserve(n);
  tr.nodes_.push_back({config.start.lat_rad, config.start.lon_rad, 0.0});
  for (std::size_t k = 1; k < n; ++k)
    tr.nodes_.push_back(
        tr.rk4(tr.nodes_.back(), static_cast<double>(k - 1) * tr.step_s_, tr.step_s_));
  return tr;
}

Trajectory::Motion Trajectory::motion(double t_s) const noexcept {
  Motion m;
  if (plan_.empty())
    return m;
  auto it = std::upper_bound(plan_.begin(), plan_.end(), t_s,
                             [](double t, const Plan& p) { return t < p.t0; });
  const Plan& p = it == plan_.begin() ? plan_.front() : *std::prev(it);
  const double tau = std::clamp(t_s - p.t0, 0.0, p.duration);
  const Shape s = shape(tau, p.duration, p.ramp);
  m.speed = p.v0 + p.accel * s.integral;
  m.accel = p.accel * s.value;
  m.jerk = p.accel * s.rate;
  if (m.speed < 0.0)
    m.speed = 0.0;
  m.heading = p.heading0 + p.v0 * p.curvature * s.integral;
  m.yaw_rate = p.v0 * p.curvature * s.value;
  m.yaw_accel = p.v0 * p.curvature * s.rate;
  return m;
}

Trajectory::Node Trajectory::rk4(const Node& from, double t0, double dt) const noexcept {
  const double h = config_.start.h_m;
  auto f = [&](const Node& x, double t) {
    const Motion m = motion(t);
    const double vn = m.speed * std::cos(m.heading);
    const double ve = m.speed * std::sin(m.heading);
    return Node{vn / (meridian_radius_m(x.lat) + h),
                ve / ((prime_vertical_radius_m(x.lat) + h) * std::cos(x.lat)), m.speed};
  };
  auto add = [](const Node& x, const Node& d, double k) {
    return Node{x.lat + k * d.lat, x.lon + k * d.lon, x.s + k * d.s};
  };
  const Node k1 = f(from, t0);
  const Node k2 = f(add(from, k1, 0.5 * dt), t0 + 0.5 * dt);
  const Node k3 = f(add(from, k2, 0.5 * dt), t0 + 0.5 * dt);
  const Node k4 = f(add(from, k3, dt), t0 + dt);
  return Node{from.lat + dt / 6.0 * (k1.lat + 2.0 * k2.lat + 2.0 * k3.lat + k4.lat),
              from.lon + dt / 6.0 * (k1.lon + 2.0 * k2.lon + 2.0 * k3.lon + k4.lon),
              from.s + dt / 6.0 * (k1.s + 2.0 * k2.s + 2.0 * k3.s + k4.s)};
}

TruthState Trajectory::grid(std::size_t k) const {
  k = std::min(k, nodes_.size() - 1);
  return state(static_cast<double>(k) * step_s_, nodes_[k]);
}

TruthState Trajectory::at(double t_s) const {
  // Up to a second past either end the car keeps its end motion (the GNSS
  // Doppler differences reach 50 ms beyond the first and last epochs).
  t_s = std::clamp(t_s, -kExtension_s, duration_s_ + kExtension_s);
  const double last = static_cast<double>(nodes_.size() - 1);
  const auto k = static_cast<std::size_t>(std::clamp(std::floor(t_s / step_s_), 0.0, last));
  const double t_k = static_cast<double>(k) * step_s_;
  const double dt = t_s - t_k;
  if (dt == 0.0)
    return state(t_s, nodes_[k]);
  return state(t_s, rk4(nodes_[k], t_k, dt));
}

TruthState Trajectory::state(double t_s, const Node& node) const {
  const Motion m = motion(t_s);
  TruthState s;
  s.t_s = t_s;
  s.llh = Geodetic{node.lat, node.lon, config_.start.h_m};
  s.distance_m = node.s;
  s.speed_m_s = m.speed;
  const double h = config_.start.h_m;
  const double rn = prime_vertical_radius_m(node.lat) + h;
  const double rm = meridian_radius_m(node.lat) + h;
  const double ch = std::cos(m.heading), sh = std::sin(m.heading);
  s.v_ned_m_s = Eigen::Vector3d(m.speed * ch, m.speed * sh, 0.0);
  const Eigen::Vector3d vdot_ned(m.accel * ch - m.speed * m.yaw_rate * sh,
                                 m.accel * sh + m.speed * m.yaw_rate * ch, 0.0);
  const double vn = s.v_ned_m_s.x(), ve = s.v_ned_m_s.y();
  const Eigen::Vector3d omega_en_n(ve / rn, -vn / rm, -ve * std::tan(node.lat) / rn);

  const double k_roll = config_.roll_deg_per_m_s2 * kDegToRad;
  const double k_pitch = config_.pitch_deg_per_m_s2 * kDegToRad;
  const double a_lat = m.speed * m.yaw_rate;
  const double roll = -k_roll * a_lat;
  const double roll_rate = -k_roll * (m.accel * m.yaw_rate + m.speed * m.yaw_accel);
  const double pitch = k_pitch * m.accel;
  const double pitch_rate = k_pitch * m.jerk;
  const double yaw = m.heading;
  const double yaw_rate = m.yaw_rate;
  s.roll_rad = roll;
  s.pitch_rad = pitch;
  s.yaw_rad = std::remainder(yaw, 2.0 * kPi);
  if (s.yaw_rad < 0.0)
    s.yaw_rad += 2.0 * kPi;

  const Eigen::Matrix3d r_en = rotation_ned_to_ecef(node.lat, node.lon);
  s.r_nb = rotation_from_euler(roll, pitch, yaw);
  s.r_eb = r_en * s.r_nb;
  s.p_ecef_m = geodetic_to_ecef(s.llh);
  s.v_ecef_m_s = r_en * s.v_ned_m_s;
  s.a_ecef_m_s2 = r_en * (vdot_ned + omega_en_n.cross(s.v_ned_m_s));

  const double cr = std::cos(roll), sr = std::sin(roll);
  const double cp = std::cos(pitch), sp = std::sin(pitch);
  const Eigen::Vector3d omega_nb_b(roll_rate - yaw_rate * sp, pitch_rate * cr + yaw_rate * sr * cp,
                                   -pitch_rate * sr + yaw_rate * cr * cp);
  s.omega_eb_b = s.r_nb.transpose() * omega_en_n + omega_nb_b;
  const Eigen::Vector3d w_ie = ins::earth_rotation_ecef();
  s.gyro_rad_s = s.r_eb.transpose() * w_ie + s.omega_eb_b;
  const Eigen::Vector3d f_e =
      s.a_ecef_m_s2 + 2.0 * w_ie.cross(s.v_ecef_m_s) - ins::gravity_ecef(s.p_ecef_m);
  s.accel_m_s2 = s.r_eb.transpose() * f_e;
  return s;
}

}  // namespace gici::scenario
