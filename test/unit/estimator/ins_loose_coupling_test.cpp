// Loosely coupled GNSS/INS (loose_coupling.hpp) on a simulated car: parked,
// then driving an ellipse. Simulated: exact IMU readings from the analytic
// trajectory (ins_test_util.hpp) plus constant biases and seeded white noise
// of BMI088 densities at 100 Hz; GNSS antenna positions (1 cm noise) and
// velocities (2 cm/s noise) at 4 Hz.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <optional>
#include <random>
#include <vector>

#include "gici/core/alloc_counter.hpp"
#include "gici/core/constants.hpp"
#include "gici/estimator/ins/loose_coupling.hpp"
#include "gici/estimator/ins/so3.hpp"
#include "ins_test_util.hpp"

namespace gici::ins {
namespace {

using testing::CarTrajectory;
using testing::Truth;

const Eigen::Vector3d kLever(0.3, -0.05, 0.8);          // body forward-left-up: IMU -> antenna
const Eigen::Vector3d kGyroBias(0.002, -0.003, 0.004);  // rad/s (0.1-0.2 deg/s)
const Eigen::Vector3d kAccelBias(0.05, -0.04, 0.03);    // m/s^2

BoardTime at_s(double t) {
  return BoardTime::from_ns(static_cast<std::int64_t>(std::llround(t * 1e9)));
}

struct Scenario {
  double duration_s = 120.0;
  double imu_rate = 100.0;
  double gnss_rate = 4.0;
  bool noise = true;
  double outage_from = -1.0, outage_to = -1.0;
  double gnss_delay_s = 0.0;  // delivery delay of each GNSS epoch
  // Alternating delays (epoch k: first, k+1: second) when set: with a
  // difference above the GNSS interval the epochs arrive out of order.
  double gnss_delay_even_s = -1.0, gnss_delay_odd_s = -1.0;
  // No IMU sample in [from, to) (the sensor's FIFO lost them) while the GNSS
  // epochs come on time.
  double imu_silence_from = -1.0, imu_silence_to = -1.0;
  bool gnss_refusals_expected = false;
  // GNSS positions in [jump_from, jump_to) moved by jump_m (ECEF): a
  // displaced antenna, or for one epoch an outlier.
  double jump_from = -1.0, jump_to = -1.0;
  Eigen::Vector3d jump_m = Eigen::Vector3d::Zero();
};

struct LcRun {
  std::vector<LcStatus> statuses;  // one per GNSS epoch time
  std::vector<double> times;
  std::vector<LcOutput> outputs;
  std::vector<Truth> truths;
  LcCounters counters;
  ImuBias final_bias;
  Eigen::Vector3d final_position = Eigen::Vector3d::Zero();
  std::uint64_t solves_over_time = 0;
};

LcRun run_scenario(const Scenario& sc, LcConfig config = {}) {
  const CarTrajectory traj;
  config.lever_arm_body_m = kLever;
  auto created = LcEstimator::create(config);
  EXPECT_TRUE(created.ok());
  LcEstimator& lc = **created;
  std::mt19937_64 rng(42);
  std::normal_distribution<double> n01(0.0, 1.0);
  const double dt = 1.0 / sc.imu_rate;
  const double gyro_sigma = config.preintegration.noise.gyro_noise_density / std::sqrt(dt);
  const double accel_sigma = config.preintegration.noise.accel_noise_density / std::sqrt(dt);
  const int samples = static_cast<int>(sc.duration_s * sc.imu_rate);
  const int per_epoch = static_cast<int>(sc.imu_rate / sc.gnss_rate);
  std::vector<std::pair<std::int64_t, GnssFix>> waiting;  // delivery time, epoch
  int epoch_index = 0;
  LcRun run;
  for (int k = 0; k <= samples; ++k) {
    const double t = k * dt;
    const Truth truth = traj.at(t);
    ImuSample s;
    s.t = at_s(t);
    for (int i = 0; i < 3; ++i) {
      s.gyro_rad_s[static_cast<std::size_t>(i)] =
          truth.gyro(i) + kGyroBias(i) + (sc.noise ? gyro_sigma * n01(rng) : 0.0);
      s.accel_m_s2[static_cast<std::size_t>(i)] =
          truth.accel(i) + kAccelBias(i) + (sc.noise ? accel_sigma * n01(rng) : 0.0);
    }
    const bool silent = t >= sc.imu_silence_from && t < sc.imu_silence_to;
    if (!silent) {
      EXPECT_TRUE(lc.add_imu(s).ok());
    }
    // Epochs whose delivery time has come.
    while (!waiting.empty() && waiting.front().first <= s.t.ns()) {
      const Status st = lc.add_gnss(waiting.front().second);
      // Out of order, the epoch just before the heading is set is refused.
      EXPECT_TRUE(st.ok() || sc.gnss_delay_even_s >= 0.0) << st.error().message();
      waiting.erase(waiting.begin());
    }
    if (k % per_epoch == 0) {
      const bool out = t >= sc.outage_from && t < sc.outage_to;
      if (!out) {
        GnssFix fix;
        fix.t = s.t;
        fix.position_ecef_m = truth.p + truth.r * kLever;
        fix.position_cov_m2 = Eigen::Matrix3d::Identity() * 1e-4;
        fix.has_velocity = true;
        const Eigen::Vector3d w_eb = truth.gyro - truth.r.transpose() * earth_rotation_ecef();
        fix.velocity_ecef_m_s = truth.v + truth.r * w_eb.cross(kLever);
        fix.velocity_cov_m2_s2 = Eigen::Matrix3d::Identity() * 4e-4;
        if (t >= sc.jump_from && t < sc.jump_to)
          fix.position_ecef_m += sc.jump_m;
        if (sc.noise) {
          for (int i = 0; i < 3; ++i) {
            fix.position_ecef_m(i) += 0.01 * n01(rng);
            fix.velocity_ecef_m_s(i) += 0.02 * n01(rng);
          }
        }
        double delay = sc.gnss_delay_s;
        if (sc.gnss_delay_even_s >= 0.0)
          delay = epoch_index % 2 == 0 ? sc.gnss_delay_even_s : sc.gnss_delay_odd_s;
        ++epoch_index;
        if (delay > 0.0) {
          const std::int64_t at = fix.t.ns() + static_cast<std::int64_t>(delay * 1e9);
          auto pos = std::find_if(waiting.begin(), waiting.end(),
                                  [&](const auto& w) { return w.first > at; });
          waiting.insert(pos, {at, fix});
        } else {
          const Status st = lc.add_gnss(fix);
          EXPECT_TRUE(st.ok() || sc.gnss_refusals_expected) << st.error().message();
        }
      }
      // The state at this epoch's time, once the estimator can give it.
      LcOutput o;
      if (sc.gnss_delay_s == 0.0 && sc.gnss_delay_even_s < 0.0 && lc.state_at(s.t, &o)) {
        run.outputs.push_back(o);
        run.truths.push_back(truth);
      }
      run.statuses.push_back(lc.status());
      run.times.push_back(t);
    }
  }
  for (const auto& [at, f] : waiting) {
    const Status st = lc.add_gnss(f);
    EXPECT_TRUE(st.ok()) << st.error().message();
  }
  LcOutput last;
  if (lc.latest(&last)) {
    run.final_position = last.state.p_m;
    run.final_bias = last.bias;
  }
  run.counters = lc.counters();
  run.solves_over_time = lc.graph().counters().solves_over_time;
  return run;
}

// Attitude error split into heading (about the local vertical) and tilt.
struct AttitudeError {
  double yaw_deg, tilt_deg;
};
AttitudeError attitude_error(const LcOutput& o, const Truth& t) {
  const Eigen::Vector3d err = so3_log(o.state.r_eb * t.r.transpose());  // ECEF
  const Eigen::Vector3d up = t.p.normalized();
  const double yaw = err.dot(up);
  return {std::abs(yaw) * kRadToDeg, (err - yaw * up).norm() * kRadToDeg};
}

struct Errors {
  double position_m = 0.0, yaw_deg = 0.0, tilt_deg = 0.0;
};
// Worst errors over the epochs from t_from on.
Errors errors_after(const LcRun& run, double t_from) {
  Errors e;
  for (std::size_t i = 0; i < run.outputs.size(); ++i) {
    if (run.outputs[i].t.ns() < at_s(t_from).ns())
      continue;
    e.position_m = std::max(e.position_m, (run.outputs[i].state.p_m - run.truths[i].p).norm());
    const AttitudeError a = attitude_error(run.outputs[i], run.truths[i]);
    e.yaw_deg = std::max(e.yaw_deg, a.yaw_deg);
    e.tilt_deg = std::max(e.tilt_deg, a.tilt_deg);
  }
  return e;
}

TEST(LooseCoupling, GivenAParkedThenDrivingCarWhenRunThenItAlignsSetsHeadingAndConverges) {
  Scenario sc;
  const LcRun run = run_scenario(sc);
  // The stages in order: aligning while parked and the alignment window
  // fills, heading pending until the car reaches 3 m/s, converging, then
  // navigating.
  ASSERT_FALSE(run.statuses.empty());
  EXPECT_EQ(run.statuses.front(), LcStatus::kAligning);
  EXPECT_EQ(run.statuses.back(), LcStatus::kNavigating);
  int last_rank = 0;
  for (const LcStatus st : run.statuses) {
    const int rank = static_cast<int>(st);
    EXPECT_GE(rank, last_rank) << to_string(st);
    last_rank = rank;
  }
  EXPECT_EQ(run.counters.alignments, 1u);
  EXPECT_EQ(run.counters.imu_refused, 0u);
  EXPECT_EQ(run.counters.position_outliers, 0u);
  // After 60 s, with BMI088 white noise: position within 3 cm, heading within
  // 0.5 deg, tilt within 0.3 deg (a 0.05 m/s^2 horizontal accelerometer bias
  // is 0.3 deg of tilt; the ellipse's accelerations separate them), gyro
  // biases (0.1-0.2 deg/s injected) within 0.02 deg/s.
  const Errors e = errors_after(run, 60.0);
  EXPECT_LT(e.position_m, 0.03);
  EXPECT_LT(e.yaw_deg, 0.5);
  EXPECT_LT(e.tilt_deg, 0.3);
  EXPECT_LT((run.final_bias.gyro_rad_s - kGyroBias).norm() * kRadToDeg, 0.02)
      << run.final_bias.gyro_rad_s.transpose();
}

TEST(LooseCoupling, GivenNoiseFreeSensorsThenPositionAttitudeAndBiasesConvergeToTheTruth) {
  Scenario sc;
  sc.noise = false;
  const LcRun run = run_scenario(sc);
  const Errors e = errors_after(run, 60.0);
  EXPECT_LT(e.position_m, 1e-3);
  EXPECT_LT(e.yaw_deg, 0.02);
  EXPECT_LT(e.tilt_deg, 0.02);
  EXPECT_LT((run.final_bias.gyro_rad_s - kGyroBias).norm() * kRadToDeg, 0.003);
  EXPECT_LT((run.final_bias.accel_m_s2 - kAccelBias).norm(), 0.003);
}

// Worst position error over [t_from, t_to) against the truth moved by `shift_m`.
double shifted_error_m(const LcRun& run, double t_from, double t_to,
                       const Eigen::Vector3d& shift_m) {
  double worst = 0.0;
  for (std::size_t i = 0; i < run.outputs.size(); ++i) {
    const double t = run.outputs[i].t.since_epoch().to_seconds();
    if (t >= t_from && t < t_to)
      worst = std::max(worst, (run.outputs[i].state.p_m - run.truths[i].p - shift_m).norm());
  }
  return worst;
}

LcConfig with_jump_handling() {
  LcConfig c;
  c.jump_handling = true;
  c.jump_reset_epochs = 5;
  return c;
}

// GIVEN jump handling on WHEN one GNSS epoch (at 70 s) is 30 m off THEN it is
// held out (the INS coasts a quarter second), the next fix agrees again, so
// it is counted rejected, nothing is re-anchored, and the error stays at the
// nominal 3 cm of the first test. The fault-free run holds nothing.
TEST(LooseCoupling,
     GivenJumpHandlingWhenOneFixIsThirtyMetresOffThenItIsRejectedAndTheErrorStaysNominal) {
  Scenario nominal;
  nominal.duration_s = 90.0;
  const LcRun clean = run_scenario(nominal, with_jump_handling());
  EXPECT_EQ(clean.counters.jump_held, 0u);
  EXPECT_EQ(clean.counters.fixes_beyond_gate, 0u);
  // Every fix after the one that set the heading is gated.
  EXPECT_EQ(clean.counters.fixes_gated, clean.counters.gnss_used - 1);
  Scenario sc = nominal;
  sc.jump_from = 70.0;
  sc.jump_to = 70.1;  // the 70.00 s epoch only
  sc.jump_m = Eigen::Vector3d(18.0, -24.0, 0.0);
  const LcRun run = run_scenario(sc, with_jump_handling());
  EXPECT_EQ(run.counters.fixes_beyond_gate, 1u);
  EXPECT_EQ(run.counters.jump_held, 1u);
  EXPECT_EQ(run.counters.jump_rejected, 1u);
  EXPECT_EQ(run.counters.jump_reanchors, 0u);
  EXPECT_GT(run.counters.innovation_max_m, 29.0);
  const double worst = shifted_error_m(run, 60.0, 90.0, Eigen::Vector3d::Zero());
  EXPECT_LT(worst, 0.03);
  std::printf(
      "30 m outlier at 70 s: held %llu, rejected %llu; worst error 60-90 s %.4f m "
      "(fault-free %.4f m)\n",
      static_cast<unsigned long long>(run.counters.jump_held),
      static_cast<unsigned long long>(run.counters.jump_rejected), worst,
      shifted_error_m(clean, 60.0, 90.0, Eigen::Vector3d::Zero()));
}

// GIVEN jump handling on WHEN from 70 s on every GNSS position is 20 m off
// (the antenna moved) THEN the first jump_reset_epochs (5) fixes are held,
// the fifth re-anchors the window (once), and from then on the estimate
// agrees with the displaced truth within the nominal error. Without jump
// handling the window's prior holds the old position for seconds.
TEST(LooseCoupling,
     GivenJumpHandlingWhenTheAntennaJumpsTwentyMetresThenTheWindowIsReanchoredAfterFiveFixes) {
  Scenario sc;
  sc.duration_s = 90.0;
  sc.jump_from = 70.0;
  sc.jump_to = 1e9;
  sc.jump_m = Eigen::Vector3d(0.0, 12.0, -16.0);
  const LcRun run = run_scenario(sc, with_jump_handling());
  EXPECT_EQ(run.counters.jump_held, 5u);
  EXPECT_EQ(run.counters.jump_reanchors, 1u);
  EXPECT_EQ(run.counters.jump_rejected, 0u);
  EXPECT_EQ(run.counters.fixes_beyond_gate, 5u);
  const double before = shifted_error_m(run, 60.0, 70.0, Eigen::Vector3d::Zero());
  const double after = shifted_error_m(run, 71.0, 90.0, sc.jump_m);  // the 5th fix: 71.00 s
  EXPECT_LT(before, 0.03);
  EXPECT_LT(after, 0.03);
  const LcRun plain = run_scenario(sc);
  EXPECT_EQ(plain.counters.jump_reanchors, 0u);
  const double plain_after = shifted_error_m(plain, 71.0, 75.0, sc.jump_m);
  EXPECT_GT(plain_after, 1.0) << "without it the prior holds the old position";
  std::printf(
      "20 m jump at 70 s: re-anchored after %llu held fixes; worst error against the "
      "displaced truth from 71 s %.4f m (before the jump %.4f m; without jump handling "
      "%.2f m over 71-75 s)\n",
      static_cast<unsigned long long>(run.counters.jump_held), after, before, plain_after);
}

TEST(LooseCoupling, GivenTenSecondsWithoutGnssThenTheDriftAtTheEndStaysUnderAMetre) {
  Scenario sc;
  sc.outage_from = 80.0;
  sc.outage_to = 90.0;
  const LcRun run = run_scenario(sc);
  double end_error = -1.0;
  bool saw_dead_reckoning = false;
  for (std::size_t i = 0; i < run.outputs.size(); ++i) {
    const double t = run.outputs[i].t.since_epoch().to_seconds();
    if (t >= 81.5 && t < 89.9) {  // 1.5 s (the GNSS timeout) after the last epoch
      EXPECT_EQ(run.outputs[i].status, LcStatus::kDeadReckoning);
      saw_dead_reckoning = true;
    }
    if (std::abs(t - 89.75) < 1e-6)
      end_error = (run.outputs[i].state.p_m - run.truths[i].p).norm();
  }
  EXPECT_TRUE(saw_dead_reckoning);
  ASSERT_GE(end_error, 0.0);
  EXPECT_LT(end_error, 1.0);
  EXPECT_GT(run.counters.imu_only_states, 5u);
  EXPECT_EQ(run.statuses.back(), LcStatus::kNavigating);
}

TEST(LooseCoupling, GivenGnssEpochsDeliveredLateThenTheEstimateEqualsTheTimelyOne) {
  Scenario timely;
  timely.duration_s = 60.0;
  Scenario late = timely;
  late.gnss_delay_s = 0.12;  // each epoch arrives 12 IMU samples after its time
  // No time budget: a solve stopped by the clock would differ by timing.
  LcConfig config;
  config.max_solver_time_s = 60.0;
  const LcRun r1 = run_scenario(timely, config);
  const LcRun r2 = run_scenario(late, config);
  ASSERT_EQ(r1.solves_over_time + r2.solves_over_time, 0u);
  EXPECT_EQ(r1.counters.gnss_used, r2.counters.gnss_used);
  EXPECT_EQ(r2.counters.gnss_too_old, 0u);
  EXPECT_EQ(r1.counters.imu_only_states, r2.counters.imu_only_states);
  // The same problem solved: equal to the solver's tolerances.
  EXPECT_LT((r1.final_position - r2.final_position).norm(), 1e-4);
  EXPECT_LT((r1.final_bias.gyro_rad_s - r2.final_bias.gyro_rad_s).norm(), 1e-6);
}

TEST(LooseCoupling, GivenGnssEpochsOutOfOrderThenTheyAreInsertedAndTheEstimateMatchesInOrder) {
  Scenario in_order;
  in_order.duration_s = 60.0;
  Scenario shuffled = in_order;
  // Epoch k 300 ms late, epoch k+1 45 ms late: k+1 arrives first, and k
  // lands inside the window.
  shuffled.gnss_delay_even_s = 0.300;
  shuffled.gnss_delay_odd_s = 0.045;
  LcConfig config;
  config.max_solver_time_s = 60.0;
  const LcRun r1 = run_scenario(in_order, config);
  const LcRun r2 = run_scenario(shuffled, config);
  // One epoch is refused: the one before the epoch that set the heading (it
  // arrives after it, older than the whole window; in order, the heading is
  // set one epoch earlier instead). Half the rest (71) land inside the
  // window and are inserted.
  EXPECT_EQ(r2.counters.gnss_too_old, 1u);
  EXPECT_EQ(r1.counters.gnss_used, r2.counters.gnss_used);
  EXPECT_GT(r2.counters.gnss_inserted, 60u);
  // The same measurements solved in another sequence: 1.6e-5 m and 6e-7
  // rad/s apart at the end (measured).
  EXPECT_LT((r1.final_position - r2.final_position).norm(), 1e-3)
      << (r1.final_position - r2.final_position).norm();
  EXPECT_LT((r1.final_bias.gyro_rad_s - r2.final_bias.gyro_rad_s).norm(), 1e-5);
}

// What is simulated: the 4 Hz GNSS / 100 Hz IMU car drive of these tests,
// with no IMU sample for 0.9 s (three GNSS epochs) and for 1.6 s (six).
TEST(LooseCoupling, GivenAnImuSilenceThenTheGnssEpochsWaitForTheImuAndTheGapIsBridged) {
  Scenario nominal;
  nominal.duration_s = 60.0;
  Scenario silence = nominal;
  silence.imu_silence_from = 40.01;
  silence.imu_silence_to = 40.91;  // epochs at 40.25, 40.5 and 40.75 come first
  LcConfig config;
  config.max_solver_time_s = 60.0;
  const LcRun r0 = run_scenario(nominal, config);
  const LcRun r1 = run_scenario(silence, config);
  EXPECT_EQ(r1.counters.gnss_too_old, 0u);
  EXPECT_EQ(r1.counters.gnss_used, r0.counters.gnss_used) << "all three waited and were used";
  EXPECT_GE(r1.counters.gnss_ahead_of_imu, r0.counters.gnss_ahead_of_imu + 3);
  EXPECT_EQ(r1.counters.imu_gaps, r0.counters.imu_gaps + 1) << "one 0.91 s step, bridged";
  const Errors e0 = errors_after(r0, 41.0), e1 = errors_after(r1, 41.0);
  EXPECT_LT(e1.position_m, e0.position_m + 0.05);
  // Six epochs during the silence: four wait, the two oldest are given up.
  Scenario longer = nominal;
  longer.imu_silence_from = 40.01;
  longer.imu_silence_to = 41.61;
  longer.gnss_refusals_expected = true;
  const LcRun r2 = run_scenario(longer, config);
  EXPECT_EQ(r2.counters.gnss_too_old, 2u);
  EXPECT_EQ(r2.counters.gnss_used + 2, r0.counters.gnss_used);
}

TEST(LooseCoupling, GivenBadInputThenItIsRefusedCountedAndNamed) {
  LcConfig config;
  auto lc = LcEstimator::create(config);
  ASSERT_TRUE(lc.ok());
  ImuSample s;
  s.t = at_s(1.0);
  s.accel_m_s2 = {0.0, 0.0, 9.8};
  ASSERT_TRUE((*lc)->add_imu(s).ok());
  const Status back = (*lc)->add_imu(s);  // same time
  ASSERT_FALSE(back.ok());
  EXPECT_NE(back.error().message().find("not after"), std::string::npos) << back.error().message();
  s.t = at_s(1.01);
  s.gyro_rad_s[1] = std::nan("");
  const Status nan = (*lc)->add_imu(s);
  ASSERT_FALSE(nan.ok());
  EXPECT_NE(nan.error().message().find("not finite"), std::string::npos);
  EXPECT_EQ((*lc)->counters().imu_refused, 2u);
  LcConfig bad;
  bad.window_size = 1;
  EXPECT_FALSE(LcEstimator::create(bad).ok());
}

TEST(LooseCoupling, GivenTheSteadyStateThenImuSamplesAndStateQueriesAllocateNothing) {
  LcConfig config;
  config.lever_arm_body_m = kLever;
  auto created = LcEstimator::create(config);
  ASSERT_TRUE(created.ok());
  LcEstimator& lc = **created;
  const CarTrajectory traj;
  auto sample = [&](int k) {
    const Truth truth = traj.at(k * 0.01);
    ImuSample s;
    s.t = at_s(k * 0.01);
    for (int i = 0; i < 3; ++i) {
      s.gyro_rad_s[static_cast<std::size_t>(i)] = truth.gyro(i);
      s.accel_m_s2[static_cast<std::size_t>(i)] = truth.accel(i);
    }
    return s;
  };
  auto fix = [&](int k) {
    const Truth truth = traj.at(k * 0.01);
    GnssFix f;
    f.t = at_s(k * 0.01);
    f.position_ecef_m = truth.p + truth.r * kLever;
    f.position_cov_m2 = Eigen::Matrix3d::Identity() * 1e-4;
    f.has_velocity = true;
    const Eigen::Vector3d w_eb = truth.gyro - truth.r.transpose() * earth_rotation_ecef();
    f.velocity_ecef_m_s = truth.v + truth.r * w_eb.cross(kLever);
    f.velocity_cov_m2_s2 = Eigen::Matrix3d::Identity() * 4e-4;
    return f;
  };
  int k = 0;
  for (; k <= 5000; ++k) {  // 50 s: aligned, heading set, window full
    ASSERT_TRUE(lc.add_imu(sample(k)).ok());
    if (k % 25 == 0) {
      ASSERT_TRUE(lc.add_gnss(fix(k)).ok());
    }
  }
  ASSERT_EQ(lc.status(), LcStatus::kNavigating);
  // Between two GNSS epochs: samples and queries allocate nothing.
  alloc::Mark mark;
  LcOutput out;
  int queries = 0;
  for (int j = 1; j < 25; ++j) {
    ASSERT_TRUE(lc.add_imu(sample(k + j)).ok());
    queries += lc.latest(&out) ? 1 : 0;
  }
  EXPECT_EQ(mark.thread_allocations(), 0u);
  EXPECT_EQ(queries, 24);
}

}  // namespace
}  // namespace gici::ins
