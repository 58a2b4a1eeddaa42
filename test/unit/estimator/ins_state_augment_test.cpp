// The loosely coupled estimator's state augment hook (state_augment.hpp):
// states added at a caller's time between GNSS epochs, and the augment told
// before every marginalisation. Simulated: the parked-then-driving car of
// ins_test_util.hpp with exact IMU readings at 100 Hz and exact GNSS
// antenna positions and velocities at 4 Hz.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "gici/estimator/ins/loose_coupling.hpp"
#include "gici/estimator/ins/state_augment.hpp"
#include "ins_test_util.hpp"

namespace gici::ins {
namespace {

using testing::CarTrajectory;
using testing::Truth;

const Eigen::Vector3d kLever(0.3, -0.05, 0.8);

BoardTime at_s(double t) {
  return BoardTime::from_ns(static_cast<std::int64_t>(std::llround(t * 1e9)));
}

class RecordingAugment final : public StateAugment {
 public:
  void attach(graph::Graph& graph) noexcept override { graph_ = &graph; }
  Status before_marginalize(graph::StateId oldest) noexcept override {
    ++calls;
    oldest_was_first = oldest_was_first && graph_->state_at(0).index == oldest.index &&
                       graph_->state_at(0).generation == oldest.generation;
    return Status::success();
  }
  graph::Graph* graph_ = nullptr;
  int calls = 0;
  bool oldest_was_first = true;
};

ImuSample sample(const CarTrajectory& traj, int k) {
  const Truth truth = traj.at(k * 0.01);
  ImuSample s;
  s.t = at_s(k * 0.01);
  for (int i = 0; i < 3; ++i) {
    s.gyro_rad_s[static_cast<std::size_t>(i)] = truth.gyro(i);
    s.accel_m_s2[static_cast<std::size_t>(i)] = truth.accel(i);
  }
  return s;
}

GnssFix fix(const CarTrajectory& traj, int k) {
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
}

TEST(LcStateAugment, GivenStatesAskedBetweenGnssEpochsThenTheyJoinTheWindowAtTheIntegratedState) {
  LcConfig config;
  config.lever_arm_body_m = kLever;
  auto created = LcEstimator::create(config);
  ASSERT_TRUE(created.ok());
  LcEstimator& lc = **created;
  RecordingAugment augment;
  lc.set_augment(&augment);
  ASSERT_EQ(augment.graph_, &lc.graph());
  const CarTrajectory traj;
  // Before the heading is set: refused, named.
  ASSERT_TRUE(lc.add_imu(sample(traj, 0)).ok());
  ASSERT_TRUE(lc.add_imu(sample(traj, 1)).ok());
  auto early = lc.add_state_at(at_s(0.005));
  ASSERT_FALSE(early.ok());
  EXPECT_NE(early.error().message().find("heading"), std::string::npos);

  int added = 0;
  double worst_position_m = 0.0, worst_rotation = 0.0;
  for (int k = 2; k <= 6000; ++k) {
    ASSERT_TRUE(lc.add_imu(sample(traj, k)).ok());
    if (k % 25 == 0) {
      ASSERT_TRUE(lc.add_gnss(fix(traj, k)).ok());
    } else if (k % 25 == 12 && lc.status() == LcStatus::kNavigating) {
      // Between two samples (5 ms before the newest): the split step.
      const BoardTime t = at_s(k * 0.01 - 0.005);
      LcOutput predicted, placed;
      ASSERT_TRUE(lc.state_at(t, &predicted));
      auto state = lc.add_state_at(t);
      ASSERT_TRUE(state.ok()) << state.error().message();
      ++added;
      ASSERT_TRUE(lc.window_state_at(t, &placed));
      worst_position_m =
          std::max(worst_position_m, (placed.state.p_m - predicted.state.p_m).norm());
      worst_rotation = std::max(worst_rotation,
                                (placed.state.r_eb - predicted.state.r_eb).cwiseAbs().maxCoeff());
      // A time at or before the newest state, or after the newest sample.
      EXPECT_FALSE(lc.add_state_at(t).ok());
      EXPECT_FALSE(lc.add_state_at(at_s(k * 0.01 + 0.001)).ok());
      lc.solve();
    }
  }
  EXPECT_GT(added, 100);
  EXPECT_EQ(lc.counters().augment_states, static_cast<std::uint64_t>(added));
  EXPECT_EQ(lc.counters().augment_errors, 0u);
  EXPECT_LT(worst_position_m, 1e-6);
  // The query integrates the split step on its own path: 2.1e-7 measured
  // (0.04 arcsec).
  EXPECT_LT(worst_rotation, 1e-6);
  // Told before every marginalisation, each time about the oldest state.
  EXPECT_GT(augment.calls, 100);
  EXPECT_EQ(static_cast<std::uint64_t>(augment.calls), lc.graph().counters().marginalizations);
  EXPECT_TRUE(augment.oldest_was_first);
  LcOutput last;
  ASSERT_TRUE(lc.latest(&last));
  EXPECT_LT((last.state.p_m - traj.at(60.0).p).norm(), 0.01);
}

}  // namespace
}  // namespace gici::ins
