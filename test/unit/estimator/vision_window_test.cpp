// Visual-inertial window (visual_window.hpp) on the loosely coupled
// estimator: SRR (GNSS solution + raw IMU + raw camera) against LC alone.
// Simulated: a car near Tokyo parked for 20 s, then driving an ellipse of
// 20 m x 15 m semi-axes at up to 6 m/s (turning all the time), optionally
// stopping and turning on the spot; exact IMU readings from the analytic
// motion (ins_test_util.hpp) plus constant biases and seeded white noise of
// BMI088 densities at 100 Hz; GNSS antenna positions (2 cm noise) and
// velocities (2 cm/s) at 10 Hz; a forward-looking camera at 20 Hz seeing a
// fixed field of 600 points on two walls either side of the ellipse,
// projected at the exposure time with 0.5 px noise, the images stamped 8 ms
// after the exposure (td = +8 ms: exposed at stamp - td), the offset given
// to the window (held), except on the weaving drive, where it is estimated
// from a wrong start.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "gici/core/alloc_counter.hpp"
#include "gici/core/constants.hpp"
#include "gici/core/geodesy.hpp"
#include "gici/estimator/ins/loose_coupling.hpp"
#include "gici/estimator/ins/so3.hpp"
#include "gici/estimator/vision/visual_window.hpp"
#include "ins_test_util.hpp"

namespace gici::vision {
namespace {

using ins::testing::Truth;

const Eigen::Vector3d kLever(0.3, -0.05, 0.8);  // body forward-left-up: IMU -> antenna
const Eigen::Vector3d kGyroBias(0.002, -0.003, 0.004);
const Eigen::Vector3d kAccelBias(0.05, -0.04, 0.03);
const Eigen::Vector3d kCameraInBody(0.2, 0.0, 0.4);
constexpr double kFocalPx = 460.0;
constexpr double kTrueTdS = 0.008;
constexpr double kPi = 3.14159265358979323846;

BoardTime at_s(double t) {
  return BoardTime::from_ns(static_cast<std::int64_t>(std::llround(t * 1e9)));
}

// Camera -> body: the camera looks forward (z on body x), x right, y down.
Eigen::Matrix3d camera_to_body() {
  Eigen::Matrix3d r;
  r.col(0) = Eigen::Vector3d(0, -1, 0);
  r.col(1) = Eigen::Vector3d(0, 0, -1);
  r.col(2) = Eigen::Vector3d(1, 0, 0);
  return r;
}

// CarTrajectory's ellipse, with a raised-cosine stop at stop_s (over 4 s)
// and then a turn on the spot of spin_rad over 10 s from spin_s. A weaving
// drive (weave) changes speed and yaw rate all the time once under way: the
// speed along the ellipse swings between 1 and 0.5 times its cruise (period
// 7 s) and, from 28 s, the heading swings +-0.1 rad about the direction of
// travel (period 2 s: yaw rate up to 0.31 rad/s on top of the ellipse's,
// yaw acceleration up to 1 rad/s^2).
class Drive {
 public:
  Drive(double stop_s = 1e9, double spin_s = 1e9, double spin_rad = 0.0, bool weave = false)
      : stop_s_(stop_s), spin_s_(spin_s), spin_rad_(spin_rad), weave_(weave) {
    origin_ = Geodetic{35.3 * kDegToRad, 139.5 * kDegToRad, 60.0};
    p0_ = geodetic_to_ecef(origin_);
    c_en_ = rotation_ecef_to_enu(origin_).transpose();
  }
  // u, du/dt, d2u/dt2.
  Eigen::Vector3d parameter(double t) const {
    constexpr double park = 20.0, ramp = 8.0, brake = 4.0;
    const double tau = t - park;
    if (tau <= 0.0)
      return Eigen::Vector3d::Zero();
    const double k = kPi / ramp;
    if (tau < ramp)
      return {0.5 * tau - 0.5 / k * std::sin(k * tau), 0.5 * (1.0 - std::cos(k * tau)),
              0.5 * k * std::sin(k * tau)};
    if (t < stop_s_ && weave_) {  // du/dt = 1 - 0.25 (1 - cos(w x))
      const double w = 2 * kPi / 7.0, x = tau - ramp;
      return {0.5 * ramp + x - 0.25 * (x - std::sin(w * x) / w),
              1.0 - 0.25 * (1.0 - std::cos(w * x)), -0.25 * w * std::sin(w * x)};
    }
    if (t < stop_s_)
      return {0.5 * ramp + (tau - ramp), 1.0, 0.0};
    const double u0 = 0.5 * ramp + (stop_s_ - park - ramp);
    const double kb = kPi / brake;
    const double s = std::min(t - stop_s_, brake);
    return {u0 + 0.5 * s + 0.5 / kb * std::sin(kb * s), 0.5 * (1.0 + std::cos(kb * s)),
            -0.5 * kb * std::sin(kb * s)};
  }
  double spin(double t) const {
    constexpr double period = 10.0;
    const double s = std::clamp(t - spin_s_, 0.0, period);
    return spin_rad_ / period * (s - period / (2 * kPi) * std::sin(2 * kPi * s / period));
  }
  Eigen::Matrix3d rotation(double t) const {
    const double u = parameter(t)(0);
    const Eigen::Vector3d d = ins::testing::CarTrajectory::path(u, 1);
    const double weave = weave_ ? 0.1 * std::sin(kPi * std::max(t - 28.0, 0.0)) : 0.0;
    const double yaw = std::atan2(d.y(), d.x()) + spin(t) + weave;
    const double pitch = -std::atan2(d.z(), std::hypot(d.x(), d.y()));
    const double roll = 0.02 * std::sin(0.4 * u);
    return c_en_ * (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                    Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
                    Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
                       .toRotationMatrix();
  }
  Truth at(double t) const {
    using ins::testing::CarTrajectory;
    const Eigen::Vector3d u = parameter(t);
    return ins::testing::exact_readings(
        t, p0_ + c_en_ * CarTrajectory::path(u(0), 0), c_en_ * CarTrajectory::path(u(0), 1) * u(1),
        c_en_ * (CarTrajectory::path(u(0), 2) * u(1) * u(1) + CarTrajectory::path(u(0), 1) * u(2)),
        [this](double x) { return rotation(x); });
  }
  Eigen::Vector3d ecef(const Eigen::Vector3d& enu) const { return p0_ + c_en_ * enu; }
  [[nodiscard]] Eigen::Vector3d up() const { return p0_.normalized(); }

 private:
  double stop_s_, spin_s_, spin_rad_;
  bool weave_;
  Geodetic origin_;
  Eigen::Vector3d p0_;
  Eigen::Matrix3d c_en_;
};

// Points on an outer wall (1.3 - 1.8 times the ellipse about its centre)
// and an inner one (0.45 - 0.7 times), 0.5 m below to 4 m above the road.
std::vector<Eigen::Vector3d> landmark_field(const Drive& drive) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  std::vector<Eigen::Vector3d> points;
  for (int i = 0; i < 600; ++i) {
    const double theta = 2 * kPi * u01(rng);
    const double scale = i % 3 == 2 ? 0.45 + 0.25 * u01(rng) : 1.3 + 0.5 * u01(rng);
    const Eigen::Vector3d enu(20.0 * std::sin(theta) * scale, 15.0 - 15.0 * std::cos(theta) * scale,
                              -0.5 + 4.5 * u01(rng));
    points.push_back(drive.ecef(enu));
  }
  return points;
}

struct Scenario {
  double duration_s = 100.0;
  double outage_from = 55.0, outage_to = 95.0;  // 40 s without GNSS
  bool camera = true;
  double stop_s = 1e9, spin_s = 1e9, spin_rad = 0.0;
  bool weave = false;
  double pixel_sigma_px = 0.5;
  int window_size = 15;
  // The solver's time budget; 0: LC's default. A budget makes the figures
  // depend on the machine's load and the build (sanitizers are slower).
  double max_solver_time_s = 0.0;
  // The camera-IMU offset is given, or estimated from td_initial_s (only
  // observable when the image flow changes: the weaving drive).
  bool estimate_td = false;
  double td_initial_s = kTrueTdS;
  double alloc_check_from_s = -1.0;  // count allocations of non-keyframe frames from here
};

struct Epoch {
  double t;
  ins::LcOutput out;
  Truth truth;
};

struct SimRun {
  std::vector<Epoch> epochs;
  VisualWindowCounters visual;
  ins::LcCounters lc;
  double td_s = 0.0;
  std::vector<std::pair<double, double>> td_trace;  // (t, td) once a second
  double wall_s = 0.0;
  std::uint64_t quiet_frames = 0;  // non-keyframe frames checked for allocations
  std::uint64_t quiet_allocations = 0;
  bool all_finite = true;
};

SimRun simulate(const Scenario& sc) {
  const auto start = std::chrono::steady_clock::now();
  const Drive drive(sc.stop_s, sc.spin_s, sc.spin_rad, sc.weave);
  const std::vector<Eigen::Vector3d> points = landmark_field(drive);
  ins::LcConfig lc_config;
  lc_config.lever_arm_body_m = kLever;
  lc_config.window_size = sc.window_size;
  if (sc.max_solver_time_s > 0.0)
    lc_config.max_solver_time_s = sc.max_solver_time_s;
  VisualWindowConfig vc;
  vc.focal_px = kFocalPx;
  vc.p_b_c = kCameraInBody;
  vc.r_b_c = camera_to_body();
  vc.max_keyframes = sc.window_size + 2;
  vc.max_landmarks = 80;
  vc.max_features_per_frame = 40;
  vc.estimate_td = sc.estimate_td;
  vc.td_initial_s = sc.td_initial_s;
  if (sc.camera) {
    lc_config.augment_blocks = VisualWindow::required_blocks(vc);
    lc_config.augment_residuals = VisualWindow::required_residuals(vc);
  }
  auto created = ins::LcEstimator::create(lc_config);
  EXPECT_TRUE(created.ok());
  ins::LcEstimator& lc = **created;
  std::unique_ptr<VisualWindow> window;
  if (sc.camera) {
    auto w = VisualWindow::create(vc, lc);
    EXPECT_TRUE(w.ok()) << w.error().message();
    window = std::move(*w);
  }
  std::mt19937_64 rng(42), pixel_rng(7);
  std::normal_distribution<double> n01(0.0, 1.0);
  constexpr double dt = 0.01;
  const double gyro_sigma = lc_config.preintegration.noise.gyro_noise_density / std::sqrt(dt);
  const double accel_sigma = lc_config.preintegration.noise.accel_noise_density / std::sqrt(dt);
  const Eigen::Matrix3d r_bc = camera_to_body();
  std::vector<FrameFeature> frame(static_cast<std::size_t>(vc.max_features_per_frame));
  int next_frame = 0;  // stamps 0.025 + 0.05 k s
  SimRun result;
  alloc::Mark mark;
  const int samples = static_cast<int>(sc.duration_s / dt);
  for (int k = 0; k <= samples; ++k) {
    const double t = k * dt;
    const Truth truth = drive.at(t);
    ImuSample s;
    s.t = at_s(t);
    for (int i = 0; i < 3; ++i) {
      s.gyro_rad_s[static_cast<std::size_t>(i)] =
          truth.gyro(i) + kGyroBias(i) + gyro_sigma * n01(rng);
      s.accel_m_s2[static_cast<std::size_t>(i)] =
          truth.accel(i) + kAccelBias(i) + accel_sigma * n01(rng);
    }
    EXPECT_TRUE(lc.add_imu(s).ok());
    if (k % 10 == 0) {
      ins::GnssFix fix;
      fix.t = s.t;
      fix.position_ecef_m = truth.p + truth.r * kLever;
      fix.position_cov_m2 = Eigen::Matrix3d::Identity() * 4e-4;
      fix.has_velocity = true;
      const Eigen::Vector3d w_eb = truth.gyro - truth.r.transpose() * ins::earth_rotation_ecef();
      fix.velocity_ecef_m_s = truth.v + truth.r * w_eb.cross(kLever);
      fix.velocity_cov_m2_s2 = Eigen::Matrix3d::Identity() * 4e-4;
      for (int i = 0; i < 3; ++i) {
        fix.position_ecef_m(i) += 0.02 * n01(rng);
        fix.velocity_ecef_m_s(i) += 0.02 * n01(rng);
      }
      if (!(t >= sc.outage_from && t < sc.outage_to)) {
        const Status st = lc.add_gnss(fix);
        EXPECT_TRUE(st.ok()) << st.error().message();
      }
      Epoch e{t, {}, truth};
      if (lc.state_at(s.t, &e.out)) {
        result.all_finite = result.all_finite && e.out.state.p_m.allFinite() &&
                            e.out.state.r_eb.allFinite() && e.out.state.v_m_s.allFinite();
        result.epochs.push_back(e);
      }
    }
    // The frame stamped `stamp`, delivered once the IMU is 10 ms past it.
    const double stamp = 0.025 + 0.05 * next_frame;
    if (t < stamp + 0.01)
      continue;
    ++next_frame;
    const Truth at_exposure = drive.at(stamp - kTrueTdS);
    const Eigen::Matrix3d r_wc = at_exposure.r * r_bc;
    const Eigen::Vector3d p_wc = at_exposure.p + at_exposure.r * kCameraInBody;
    int n = 0;
    for (std::size_t id = 0; id < points.size() && n < vc.max_features_per_frame; ++id) {
      const Eigen::Vector3d pc = r_wc.transpose() * (points[id] - p_wc);
      if (pc.z() < 1.0 || pc.z() > 40.0)
        continue;
      const double noise = sc.pixel_sigma_px / kFocalPx;
      const Eigen::Vector2d xy(pc.x() / pc.z() + noise * n01(pixel_rng),
                               pc.y() / pc.z() + noise * n01(pixel_rng));
      if (std::abs(xy.x()) > 376.0 / kFocalPx || std::abs(xy.y()) > 240.0 / kFocalPx)
        continue;
      frame[static_cast<std::size_t>(n++)] = FrameFeature{id, xy, std::max(sc.pixel_sigma_px, 0.1)};
    }
    if (!window)
      continue;
    const std::uint64_t keyframes = window->counters().keyframes;
    const std::uint64_t states = window->counters().keyframe_states;
    const bool check = sc.alloc_check_from_s >= 0.0 && t >= sc.alloc_check_from_s;
    mark.reset();
    const Status st = window->add_frame(
        at_s(stamp), std::span<const FrameFeature>(frame.data(), static_cast<std::size_t>(n)));
    const std::uint64_t allocations = mark.thread_allocations();
    EXPECT_TRUE(st.ok()) << st.error().message();
    if (check && window->counters().keyframes == keyframes &&
        window->counters().keyframe_states == states) {
      ++result.quiet_frames;
      result.quiet_allocations += allocations;
    }
    if (next_frame % 20 == 0)
      result.td_trace.emplace_back(stamp, window->td_s());
  }
  result.lc = lc.counters();
  if (window) {
    result.visual = window->counters();
    result.td_s = window->td_s();
  }
  result.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

struct Errors {
  double horizontal_m = 0.0, position_m = 0.0, yaw_deg = 0.0;
};
// Worst over [from, to), and at the last epoch before `to`.
void errors_over(const SimRun& r, const Drive& drive, double from, double to, Errors* worst,
                 Errors* end) {
  const Eigen::Vector3d up = drive.up();
  for (const Epoch& e : r.epochs) {
    if (e.t < from || e.t >= to)
      continue;
    const Eigen::Vector3d d = e.out.state.p_m - e.truth.p;
    const Eigen::Vector3d att = ins::so3_log(e.out.state.r_eb * e.truth.r.transpose());
    Errors x{(d - d.dot(up) * up).norm(), d.norm(), std::abs(att.dot(up)) * kRadToDeg};
    worst->horizontal_m = std::max(worst->horizontal_m, x.horizontal_m);
    worst->position_m = std::max(worst->position_m, x.position_m);
    worst->yaw_deg = std::max(worst->yaw_deg, x.yaw_deg);
    *end = x;
  }
}

TEST(VisualWindow, GivenAFortySecondGnssOutageWhileDrivingThenSrrStaysFarCloserToTheTruthThanLc) {
  Scenario sc;
  sc.alloc_check_from_s = 40.0;  // frames between keyframes, from 40 s on
  // Iterations alone stop the solves, so the figures are the same in every
  // build and under any load (with LC's 50 ms budget SRR's yaw at the end of
  // the outage ranged from 0.017 deg in Release to 0.39 deg under ASan).
  sc.max_solver_time_s = 1e3;
  Scenario lc_only = sc;
  lc_only.camera = false;
  const SimRun srr = simulate(sc);
  const SimRun lc = simulate(lc_only);
  const Drive drive;
  Errors srr_worst, srr_end, lc_worst, lc_end;
  errors_over(srr, drive, sc.outage_from, sc.outage_to, &srr_worst, &srr_end);
  errors_over(lc, drive, sc.outage_from, sc.outage_to, &lc_worst, &lc_end);
  std::printf(
      "outage %.0f-%.0f s, worst / at the end: LC horizontal %.2f / %.2f m, 3D %.2f / %.2f m, "
      "yaw %.3f / %.3f deg; SRR horizontal %.2f / %.2f m, 3D %.2f / %.2f m, yaw %.3f / %.3f deg; "
      "td %.2f ms; SRR wall %.1f s (LC %.1f s)\n",
      sc.outage_from, sc.outage_to, lc_worst.horizontal_m, lc_end.horizontal_m, lc_worst.position_m,
      lc_end.position_m, lc_worst.yaw_deg, lc_end.yaw_deg, srr_worst.horizontal_m,
      srr_end.horizontal_m, srr_worst.position_m, srr_end.position_m, srr_worst.yaw_deg,
      srr_end.yaw_deg, srr.td_s * 1e3, srr.wall_s, lc.wall_s);
  const VisualWindowCounters& c = srr.visual;
  std::printf(
      "frames %llu keyframes %llu (refused %llu) landmarks created %llu triangulated %llu "
      "refused %llu observations %llu outliers %llu removed %llu reanchored %llu retired %llu\n",
      static_cast<unsigned long long>(c.frames), static_cast<unsigned long long>(c.keyframes),
      static_cast<unsigned long long>(c.keyframes_refused),
      static_cast<unsigned long long>(c.landmarks_created),
      static_cast<unsigned long long>(c.landmarks_triangulated),
      static_cast<unsigned long long>(c.triangulations_refused),
      static_cast<unsigned long long>(c.observations_added),
      static_cast<unsigned long long>(c.outliers_removed),
      static_cast<unsigned long long>(c.landmarks_removed),
      static_cast<unsigned long long>(c.landmarks_reanchored),
      static_cast<unsigned long long>(c.landmarks_retired));
  EXPECT_TRUE(srr.all_finite);
  // Frames between keyframes allocate nothing (keyframes add residual
  // blocks and solve: Ceres allocates there, graph.hpp).
  EXPECT_GT(srr.quiet_frames, 500u);
  EXPECT_EQ(srr.quiet_allocations, 0u);
  EXPECT_GT(c.landmarks_triangulated, 500u);
  EXPECT_EQ(c.keyframes_refused, 0u);
  EXPECT_EQ(srr.lc.augment_errors, 0u);
  // Measured (Release): LC 12.44 m horizontal, 12.45 m 3D worst and at the
  // end, yaw 0.42 deg at the end; SRR 1.64 m, 1.67 m, yaw 0.017 deg at the
  // end (its worst yaw, 1.19 deg, is above LC's 0.43 deg: a known limit).
  EXPECT_GT(lc_worst.horizontal_m, 8.0);
  EXPECT_LT(srr_worst.horizontal_m, 0.25 * lc_worst.horizontal_m);
  EXPECT_LT(srr_worst.position_m, 0.25 * lc_worst.position_m);
  EXPECT_LT(srr_end.position_m, 0.25 * lc_end.position_m);
  EXPECT_LT(srr_end.yaw_deg, 0.5 * lc_end.yaw_deg);
  EXPECT_LT(srr_worst.yaw_deg, 2.0);
}

}  // namespace
}  // namespace gici::vision

namespace gici::vision {
namespace {

TEST(
    VisualWindow,
    GivenTheCarStandingStillThenTurningOnTheSpotWithoutGnssThenNothingBreaksAndItDriftsAsTheInsAlone) {
  Scenario sc;
  sc.duration_s = 75.0;
  sc.stop_s = 40.0;  // braking to 44 s, standing, then turning 3 rad over 55-65 s
  sc.spin_s = 55.0;
  sc.spin_rad = 3.0;
  sc.outage_from = 46.0;
  sc.outage_to = 1e9;
  // Iterations alone bound the solves: the same figures in every build and
  // under any load (with LC's 50 ms budget the drift ranged from 8.7 to 11.8 m
  // with the load).
  sc.max_solver_time_s = 1e3;
  const SimRun srr = simulate(sc);
  Scenario lc_only = sc;
  lc_only.camera = false;
  const SimRun lc = simulate(lc_only);
  const Drive drive(sc.stop_s, sc.spin_s, sc.spin_rad);
  Errors worst, end, lc_worst, lc_end;
  errors_over(srr, drive, sc.outage_from, sc.duration_s + 1.0, &worst, &end);
  errors_over(lc, drive, sc.outage_from, sc.duration_s + 1.0, &lc_worst, &lc_end);
  std::printf("LC alone: worst 3D %.3f m, yaw %.3f deg\n", lc_worst.position_m, lc_worst.yaw_deg);
  const VisualWindowCounters& c = srr.visual;
  std::printf(
      "standing 44-55 s, turning 55-65 s, no GNSS from 46 s: worst 3D %.3f m, yaw %.3f deg; at "
      "the end %.3f m, %.3f deg; triangulations refused %llu of %llu attempts\n",
      worst.position_m, worst.yaw_deg, end.position_m, end.yaw_deg,
      static_cast<unsigned long long>(c.triangulations_refused),
      static_cast<unsigned long long>(c.triangulations_refused + c.landmarks_triangulated));
  EXPECT_TRUE(srr.all_finite);
  EXPECT_EQ(srr.lc.augment_errors, 0u);
  EXPECT_GT(c.triangulations_refused, 100u);
  // Measured: SRR 8.69 m / 0.957 deg, LC alone (no zero-velocity
  // constraint) 6.92 m / 0.958 deg: without parallax the camera adds
  // nothing, and the window costs 1.8 m (a known limit).
  EXPECT_LT(worst.position_m, 1.4 * lc_worst.position_m);
  EXPECT_LT(worst.yaw_deg, lc_worst.yaw_deg + 0.1);
}

}  // namespace
}  // namespace gici::vision

namespace gici::vision {
namespace {

// The weaving drive (speed and yaw rate changing all the time) for 46 s
// without a GNSS outage, 0.5 px noise, td free from a wrong start (0 ms
// against the true 8 ms) once the estimator navigates (28 s) and 20
// keyframes have passed. The window holds 30 states (twice the outage
// test's): with 15 the estimate swings by 1-2 ms from keyframe to keyframe.
TEST(
    VisualWindow,
    GivenAnEightMillisecondCameraDelayOnAWeavingDriveWhenTdStartsAtZeroThenTdIsRecoveredWithinOneMillisecond) {
  Scenario sc;
  sc.duration_s = 46.0;
  sc.window_size = 30;
  sc.outage_from = sc.outage_to = 1e9;
  sc.weave = true;
  sc.estimate_td = true;
  sc.td_initial_s = 0.0;
  sc.max_solver_time_s = 1e3;  // iterations alone: the same figures in every build
  const SimRun r = simulate(sc);
  std::printf("td (ms) by stamp:");
  double first_within_s = -1.0;  // first sample within 1 ms of the truth
  double worst_after_s = 0.0;    // largest error from 2 s after that on
  for (const auto& [t, td] : r.td_trace) {
    std::printf(" %.0f:%.2f", t, td * 1e3);
    const double error = std::abs(td - kTrueTdS);
    if (first_within_s < 0.0 && error < 1e-3)
      first_within_s = t;
    if (first_within_s >= 0.0 && t >= first_within_s + 2.0)
      worst_after_s = std::max(worst_after_s, error);
  }
  std::printf(
      "\ntd at the end %.3f ms; within 1 ms first at %.0f s, worst %.2f ms off from 2 s later; "
      "one-sided velocities %llu; wall %.1f s\n",
      r.td_s * 1e3, first_within_s, worst_after_s * 1e3,
      static_cast<unsigned long long>(r.visual.velocities_one_sided), r.wall_s);
  EXPECT_TRUE(r.all_finite);
  EXPECT_EQ(r.visual.keyframes_refused, 0u);
  EXPECT_EQ(r.lc.augment_errors, 0u);
  // Measured: freed at 28 s, 7.03 ms at 29 s (8.13 at 30 s), 7.93 ms at the
  // end; the once-a-second samples from 31 s on within 1.13 ms (6.87 ms at
  // 44 s: the window's own estimate, which swings from keyframe to keyframe).
  EXPECT_LT(std::abs(r.td_s - kTrueTdS), 1e-3);
  EXPECT_GE(first_within_s, 28.0);
  EXPECT_LE(first_within_s, 31.0);
  EXPECT_LT(worst_after_s, 1.5e-3);
}

}  // namespace
}  // namespace gici::vision

namespace gici::vision {
namespace {

// A host that has no graph yet (as RTK tight coupling before its solver
// exists): it never attaches the augment.
class HostWithoutGraph final : public ins::AugmentHost {
 public:
  ins::AugmentRoom augment_room() const noexcept override { return {15, 100000, 100000}; }
  void set_augment(ins::StateAugment* augment) noexcept override { augment_ = augment; }
  bool has_attitude() const noexcept override { return false; }
  bool navigating() const noexcept override { return false; }
  Result<ins::AugmentState> state_for(BoardTime /*t*/) override {
    return make_error(Errc::kOutOfRange, "no states");
  }
  Eigen::Vector3d position_point_body() const noexcept override { return Eigen::Vector3d::Zero(); }
  void solve() override {}
  ins::StateAugment* augment_ = nullptr;
};

TEST(VisualWindow, GivenAHostWithoutAGraphThenCreateRefusesItAndLeavesTheHostWithoutTheAugment) {
  HostWithoutGraph host;
  VisualWindowConfig c;
  c.max_keyframes = 17;
  auto w = VisualWindow::create(c, host);
  ASSERT_FALSE(w.ok());
  EXPECT_NE(w.error().message().find("no graph"), std::string_view::npos) << w.error().message();
  EXPECT_EQ(host.augment_, nullptr);
}

}  // namespace
}  // namespace gici::vision
