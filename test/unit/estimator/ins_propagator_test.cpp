// Propagator (propagator.hpp): the estimator's newest state carried to every
// IMU sample. Checked against LcEstimator::state_at on the simulated car of
// ins_test_util.hpp (exact readings, GNSS at 4 Hz), with the snapshot handed
// over at once and with a delay (replayed from the history), and for
// allocation in the steady state.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <deque>

#include "gici/core/alloc_counter.hpp"
#include "gici/estimator/ins/loose_coupling.hpp"
#include "gici/estimator/ins/propagator.hpp"
#include "gici/estimator/ins/so3.hpp"
#include "ins_test_util.hpp"

namespace gici::ins {
namespace {

using testing::CarTrajectory;
using testing::Truth;

const Eigen::Vector3d kLever(0.3, -0.05, 0.8);

BoardTime at_s(double t) {
  return BoardTime::from_ns(static_cast<std::int64_t>(std::llround(t * 1e9)));
}

ImuSample sample_at(const CarTrajectory& traj, int k) {
  const Truth truth = traj.at(k * 0.01);
  ImuSample s;
  s.t = at_s(k * 0.01);
  for (int i = 0; i < 3; ++i) {
    s.gyro_rad_s[static_cast<std::size_t>(i)] = truth.gyro(i) + 0.002;
    s.accel_m_s2[static_cast<std::size_t>(i)] = truth.accel(i) - 0.03;
  }
  return s;
}

// GNSS at 4 Hz, between IMU samples (2 ms after one), so that the estimator
// cuts the straddling step.
GnssFix fix_at(const CarTrajectory& traj, double t) {
  const Truth truth = traj.at(t);
  GnssFix f;
  f.t = at_s(t);
  f.position_ecef_m = truth.p + truth.r * kLever;
  f.position_cov_m2 = Eigen::Matrix3d::Identity() * 1e-4;
  f.has_velocity = true;
  const Eigen::Vector3d w_eb = truth.gyro - truth.r.transpose() * earth_rotation_ecef();
  f.velocity_ecef_m_s = truth.v + truth.r * w_eb.cross(kLever);
  f.velocity_cov_m2_s2 = Eigen::Matrix3d::Identity() * 4e-4;
  return f;
}

struct Worst {
  double position_m = 0.0, velocity_m_s = 0.0, attitude_rad = 0.0;
  int compared = 0;
  int status_mismatch = 0;
};

void compare(const PropagatedState& p, const LcOutput& o, Worst* w) {
  ++w->compared;
  w->position_m = std::max(w->position_m, (p.state.p_m - o.state.p_m).norm());
  w->velocity_m_s = std::max(w->velocity_m_s, (p.state.v_m_s - o.state.v_m_s).norm());
  w->attitude_rad =
      std::max(w->attitude_rad, so3_log(p.state.r_eb * o.state.r_eb.transpose()).norm());
  if (p.status != o.status)
    ++w->status_mismatch;
}

// Runs the car for `seconds` with a snapshot handed over `delay` samples
// after the estimator made it; compares at every sample where the
// propagator's base is the estimator's current snapshot. An outage from 45 s
// to 50 s takes the estimator through IMU-only states and dead reckoning.
Worst run(int delay, double seconds, PropagatorCounters* counters) {
  const CarTrajectory traj;
  LcConfig config;
  config.lever_arm_body_m = kLever;
  auto lc = LcEstimator::create(config);
  EXPECT_TRUE(lc.ok());
  auto prop = Propagator::create(PropagatorConfig{});
  EXPECT_TRUE(prop.ok());
  std::deque<std::pair<int, LcSnapshot>> in_flight;
  Worst worst;
  const int n = static_cast<int>(seconds * 100.0);
  double next_fix = 0.002;
  for (int k = 0; k <= n; ++k) {
    const ImuSample s = sample_at(traj, k);
    EXPECT_TRUE((*lc)->add_imu(s).ok());
    const double t = k * 0.01;
    while (next_fix <= t) {
      if (next_fix < 45.0 || next_fix > 50.0) {
        EXPECT_TRUE((*lc)->add_gnss(fix_at(traj, next_fix)).ok());
      }
      next_fix += 0.25;
    }
    LcSnapshot snap;
    if ((*lc)->snapshot(&snap))
      in_flight.emplace_back(k + delay, snap);
    EXPECT_TRUE(prop->add_sample(s).ok());
    while (!in_flight.empty() && in_flight.front().first <= k) {
      EXPECT_TRUE(prop->set_snapshot(in_flight.front().second).ok());
      in_flight.pop_front();
    }
    PropagatedState p;
    LcOutput o;
    LcSnapshot now;
    if (!prop->current(&p) || !(*lc)->latest(&o) || !(*lc)->snapshot(&now))
      continue;
    // The same base as the estimator has now (a delayed one may be older).
    if (p.t.ns() - static_cast<std::int64_t>(p.snapshot_age_s * 1e9 + 0.5) != now.t_ns)
      continue;
    compare(p, o, &worst);
  }
  *counters = prop->counters();
  return worst;
}

TEST(Propagator, GivenSnapshotsAtOnceThenEverySampleEqualsTheEstimatorsStateAt) {
  PropagatorCounters c;
  const Worst w = run(0, 60.0, &c);
  EXPECT_GT(w.compared, 2500);    // from the heading (about 28 s) to 60 s
  EXPECT_LT(w.position_m, 4e-9);  // a few units in the last place at 6.4e6 m
  EXPECT_LT(w.velocity_m_s, 1e-10);
  EXPECT_LT(w.attitude_rad, 1e-12);
  EXPECT_EQ(w.status_mismatch, 0);
  EXPECT_EQ(c.snapshots_refused, 0u);
  EXPECT_EQ(c.rebases, 0u);
  std::printf("immediate: %d samples compared, worst %.3g m %.3g m/s %.3g rad\n", w.compared,
              w.position_m, w.velocity_m_s, w.attitude_rad);
}

TEST(Propagator, GivenSnapshotsDelayedBy10SamplesThenTheReplayEqualsTheEstimator) {
  PropagatorCounters c;
  const Worst w = run(10, 60.0, &c);
  EXPECT_GT(w.compared, 1000);
  EXPECT_LT(w.position_m, 4e-9);  // a few units in the last place at 6.4e6 m
  EXPECT_LT(w.velocity_m_s, 1e-10);
  EXPECT_LT(w.attitude_rad, 1e-12);
  EXPECT_EQ(w.status_mismatch, 0);
  EXPECT_GT(c.replayed_steps, 10000u);
  EXPECT_EQ(c.snapshots_refused, 0u);
  std::printf("delayed: %d samples compared, worst %.3g m %.3g m/s %.3g rad, %llu replayed\n",
              w.compared, w.position_m, w.velocity_m_s, w.attitude_rad,
              static_cast<unsigned long long>(c.replayed_steps));
}

LcSnapshot still_snapshot(std::int64_t t_ns) {
  LcSnapshot s;
  s.t_ns = t_ns;
  s.newest_gnss_t_ns = t_ns;
  s.status = LcStatus::kNavigating;
  s.gnss_timeout_s = 1.5;
  s.p_m = {-3961904.9, 3348993.8, 3698211.8};
  s.r_eb = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  return s;
}

TEST(Propagator, GivenASnapshotOlderThanTheHistoryOrTheBaseThenItIsRefusedAndCounted) {
  PropagatorConfig config;
  config.history_samples = 10;
  auto prop = Propagator::create(config);
  ASSERT_TRUE(prop.ok());
  for (int k = 0; k < 30; ++k) {
    ImuSample s;
    s.t = at_s(k * 0.01);
    s.accel_m_s2 = {0.0, 0.0, 9.8};
    ASSERT_TRUE(prop->add_sample(s).ok());
  }
  const Status old = prop->set_snapshot(still_snapshot(at_s(0.1).ns()));
  ASSERT_FALSE(old.ok());
  EXPECT_NE(old.error().message().find("older than the history"), std::string::npos);
  ASSERT_TRUE(prop->set_snapshot(still_snapshot(at_s(0.25).ns())).ok());
  const Status older = prop->set_snapshot(still_snapshot(at_s(0.24).ns()));
  ASSERT_FALSE(older.ok());
  EXPECT_NE(older.error().message().find("older than the base"), std::string::npos);
  LcSnapshot nan = still_snapshot(at_s(0.29).ns());
  nan.v_m_s[1] = std::nan("");
  EXPECT_FALSE(prop->set_snapshot(nan).ok());
  EXPECT_EQ(prop->counters().snapshots_refused, 3u);
  // A sample out of order is refused too.
  ImuSample back;
  back.t = at_s(0.1);
  EXPECT_FALSE(prop->add_sample(back).ok());
  EXPECT_EQ(prop->counters().samples_refused, 1u);
  // A snapshot ahead of the samples waits until one reaches it.
  ASSERT_TRUE(prop->set_snapshot(still_snapshot(at_s(0.325).ns())).ok());
  EXPECT_EQ(prop->counters().snapshots_waiting, 1u);
  PropagatedState p;
  ASSERT_TRUE(prop->current(&p));
  EXPECT_EQ(p.base_version, 1u);
  ImuSample next;
  next.t = at_s(0.33);
  next.accel_m_s2 = {0.0, 0.0, 9.8};
  ASSERT_TRUE(prop->add_sample(next).ok());
  ASSERT_TRUE(prop->current(&p));
  EXPECT_EQ(p.base_version, 2u);
  EXPECT_NEAR(p.snapshot_age_s, 0.005, 1e-12);
}

TEST(Propagator, GivenALongOutageThenTheIntervalRebasesInsteadOfOverflowing) {
  PropagatorConfig config;
  config.preintegration.max_samples = 50;
  auto prop = Propagator::create(config);
  ASSERT_TRUE(prop.ok());
  ImuSample s;
  s.t = at_s(0.0);
  s.accel_m_s2 = {0.0, 0.0, 9.8};
  ASSERT_TRUE(prop->add_sample(s).ok());
  ASSERT_TRUE(prop->set_snapshot(still_snapshot(0)).ok());
  for (int k = 1; k <= 120; ++k) {
    s.t = at_s(k * 0.01);
    ASSERT_TRUE(prop->add_sample(s).ok());
  }
  EXPECT_EQ(prop->counters().rebases, 2u);
  PropagatedState p;
  ASSERT_TRUE(prop->current(&p));
  EXPECT_EQ(p.t.ns(), at_s(1.2).ns());
  EXPECT_EQ(p.status, LcStatus::kNavigating);
}

TEST(Propagator, GivenTheSteadyStateThenSamplesAndSnapshotsAllocateNothing) {
  const CarTrajectory traj;
  LcConfig config;
  config.lever_arm_body_m = kLever;
  auto lc = LcEstimator::create(config);
  ASSERT_TRUE(lc.ok());
  auto prop = Propagator::create(PropagatorConfig{});
  ASSERT_TRUE(prop.ok());
  int k = 0;
  for (; k <= 4000; ++k) {
    ASSERT_TRUE((*lc)->add_imu(sample_at(traj, k)).ok());
    if (k % 25 == 0) {
      ASSERT_TRUE((*lc)->add_gnss(fix_at(traj, k * 0.01)).ok());
    }
    ASSERT_TRUE(prop->add_sample(sample_at(traj, k)).ok());
  }
  LcSnapshot snap;
  ASSERT_TRUE((*lc)->snapshot(&snap));
  std::vector<ImuSample> next;
  for (int j = 1; j <= 200; ++j)
    next.push_back(sample_at(traj, k + j));
  alloc::Mark mark;
  PropagatedState p;
  int have = 0;
  for (int j = 0; j < 200; ++j) {
    ASSERT_TRUE(prop->add_sample(next[static_cast<std::size_t>(j)]).ok());
    if (j % 25 == 0) {
      ASSERT_TRUE(prop->set_snapshot(snap).ok());
    }
    have += prop->current(&p) ? 1 : 0;
  }
  EXPECT_EQ(mark.thread_allocations(), 0u);
  EXPECT_EQ(have, 200);
}

}  // namespace
}  // namespace gici::ins
