// RTK tight coupling as the host of a state augment (ins::AugmentHost of
// ins::RtkInsMotion), on the scenario simulator against its exact truth: the
// default drive (gici-sim: real satellites of rtk-kamakura/SEPT2650.21P,
// BMI088-class IMU errors, GNSS noise, multipath and slips, seed 1; GNSS at
// 1 Hz) in the urban scene, as in rtk_tc_sim_test.cpp. Camera frames are
// simulated as times only: 20 per second, 20 ms after each GNSS epoch and
// every 50 ms from there, each handed to the host once the epoch before it
// is solved (a time-ordered pipeline). The test's augment asks a state for
// each frame and puts a weak prior on the state's antenna position and
// attitude at their current values (it pulls nothing).
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <map>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "camera_input.hpp"
#include "gici/core/alloc_counter.hpp"
#include "gici/core/geodesy.hpp"
#include "gici/estimator/graph/factors.hpp"
#include "gici/estimator/graph/graph.hpp"
#include "gici/estimator/ins/loose_coupling.hpp"
#include "gici/estimator/ins/rtk_ins.hpp"
#include "gici/estimator/ins/state_augment.hpp"
#include "gici/estimator/vision/visual_window.hpp"
#include "gici/imu_log/gici_csv.hpp"
#include "gici/scenario/scenario.hpp"
#include "gici/solution/pos_file.hpp"
#include "pos_pipeline.hpp"
#include "sim_test_util.hpp"

namespace gici {
namespace {

bool same(graph::StateId a, graph::StateId b) {
  return a.index == b.index && a.generation == b.generation;
}

BoardTime board(GpsTime t) {
  return BoardTime::from_ns(t.ns());
}

// A StateAugment of the test: weak priors (10 m, 0.5 rad) on the antenna
// position and the attitude of each state it is given, at their values.
// Before a marginalisation it records the id (and whether it is the graph's
// oldest state), takes its priors on every other given state out (the rest
// are left to the marginalisation), and fails once on purpose (the host
// must count it and go on).
class PriorAugment final : public ins::StateAugment {
 public:
  static constexpr int kFailAt = 10;  // the call that fails

  void attach(graph::Graph& g) noexcept override {
    graph_ = &g;
    ++attached;
  }
  Status before_marginalize(graph::StateId oldest) noexcept override {
    ++calls;
    if (graph_ == nullptr || !same(oldest, graph_->state_at(0)) || !graph_->state_time(oldest).ok())
      ++not_oldest;
    if (marginalised.size() < marginalised.capacity())
      marginalised.push_back(oldest);
    for (Given& g : given) {
      if (!same(g.state, oldest) || g.removed)
        continue;
      if (g.remove_at_marginalisation) {
        removed_ok += graph_->remove_residual(g.p).ok() && graph_->remove_residual(g.q).ok();
        g.removed = true;
      } else {
        ++left_to_graph;
      }
    }
    if (calls == kFailAt)
      return make_error(Errc::kInternal, "test augment: failing call {} on purpose", calls);
    return Status::success();
  }
  Status add(const ins::AugmentState& s) {
    graph::SqrtInformation w = graph::SqrtInformation::Zero();
    for (int k = 0; k < 3; ++k)
      w(k, k) = 1.0 / 10.0;
    Given g;
    g.state = s.state;
    g.remove_at_marginalisation = given.size() % 2 == 0;
    auto p = prior(s.p, graph::BlockKind::kVector, 3, w);
    if (!p.ok())
      return p.error();
    for (int k = 0; k < 3; ++k)
      w(k, k) = 1.0 / (0.5 * 0.5);  // tangent: half the angle
    auto q = prior(s.q, graph::BlockKind::kQuaternion, 4, w);
    if (!q.ok())
      return q.error();
    g.p = *p;
    g.q = *q;
    if (given.size() >= given.capacity())
      return make_error(Errc::kOverflow, "test augment: store full");
    given.push_back(g);
    return Status::success();
  }

  struct Given {
    graph::StateId state;
    graph::ResidualId p, q;
    bool remove_at_marginalisation = false;
    bool removed = false;
    bool alive_at_end = true;  // in the window after the last epoch
  };
  graph::Graph* graph_ = nullptr;
  graph::FactorPool<graph::PseudoMeasurementFactor> pool{64};
  std::vector<Given> given = reserved<Given>(1024);
  std::vector<graph::StateId> marginalised = reserved<graph::StateId>(1024);
  int attached = 0;
  int calls = 0;
  int not_oldest = 0;
  int removed_ok = 0;
  int left_to_graph = 0;

 private:
  template <typename T>
  static std::vector<T> reserved(std::size_t n) {
    std::vector<T> v;
    v.reserve(n);
    return v;
  }
  Result<graph::ResidualId> prior(graph::BlockId b, graph::BlockKind kind, int ambient,
                                  const graph::SqrtInformation& w) {
    graph::PseudoMeasurementFactor* f = pool.acquire();
    if (f == nullptr)
      return make_error(Errc::kOverflow, "test augment: prior factors exhausted");
    const double* z = graph_->values(b);
    GICI_RETURN_IF_ERROR(
        f->set(kind, ambient, std::span<const double>(z, static_cast<std::size_t>(ambient)), w));
    const graph::BlockId ids[1] = {b};
    auto r = graph_->add_residual(f, nullptr, ids, &pool);
    if (!r.ok())
      pool.release(f);
    return r;
  }
};

std::string file_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// The urban drive is simulated once for the tests of this suite.
class RtkAugmentSimulated : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    if (!std::filesystem::exists(testing::simulator_nav_file()))
      return;
    dir_ =
        new std::string(testing::simulate_default_drive("gici_rtk_augment_sim", "urban", &config_));
    if (dir_->empty())
      return;
    auto csv = imu_log::read_gici_imu_csv(*dir_ + "/imu.csv");
    if (!csv.ok()) {
      ADD_FAILURE() << csv.error().message();
      return;
    }
    imu_ = new std::vector<ImuSample>();
    imu_->reserve(csv->samples.size());
    for (const imu_log::GiciImuRecord& r : csv->samples) {
      ImuSample s;
      s.t = board(r.time);
      s.accel_m_s2 = r.accel_m_s2;
      s.gyro_rad_s = r.gyro_rad_s;
      imu_->push_back(s);
    }
  }
  static void TearDownTestSuite() {
    if (dir_ != nullptr && !dir_->empty()) {
      std::error_code ec;
      std::filesystem::remove_all(*dir_, ec);
    }
    delete dir_;
    dir_ = nullptr;
    delete imu_;
    imu_ = nullptr;
  }
  void SetUp() override {
    if (dir_ == nullptr)
      GTEST_SKIP() << testing::simulator_nav_file() << " is absent";
    ASSERT_FALSE(dir_->empty());
    ASSERT_NE(imu_, nullptr);
  }
  // The INS as gici-pos --mode rtk-tc sets it up for this drive.
  static ins::RtkInsConfig motion_config() {
    const ins::LcConfig lc;
    ins::RtkInsConfig ic;
    ic.preintegration.noise = lc.preintegration.noise;
    ic.lever_arm_body_m = config_.lever_arm_b_m;
    ic.alignment = lc.alignment;
    ic.static_alignment_s = lc.static_alignment_s;
    ic.heading_min_speed_m_s = lc.heading_min_speed_m_s;
    ic.non_holonomic = true;
    ic.nhc_lateral_sigma_m_s = lc.nhc_lateral_sigma_m_s;
    ic.nhc_vertical_sigma_m_s = lc.nhc_vertical_sigma_m_s;
    return ic;
  }
  // RTK-TC of the drive with `motion`, written to `output`; `after` runs
  // after each epoch's update.
  static Result<pos::RunSummary> run(ins::RtkInsMotion& motion, const std::string& output,
                                     std::function<void(const gnss::RtkSolution&)> after) {
    pos::PosOptions rtk = testing::simulated_rtk_options(*dir_);
    rtk.output = output;
    // The figures are the algorithm's: solves stop on iterations alone (a
    // wall-time budget would make them depend on the machine's load).
    rtk.rtk.max_solver_time_s = 1e3;
    rtk.rtk_motion = &motion;
    std::size_t next = 0;
    rtk.before_rtk_epoch = [&](GpsTime t) -> Status {
      for (; next < imu_->size() && (*imu_)[next].t <= board(t); ++next)
        (void)motion.add_imu((*imu_)[next]);
      return Status::success();
    };
    rtk.after_rtk_epoch = std::move(after);
    return pos::run(rtk);
  }
  static std::string* dir_;
  static std::vector<ImuSample>* imu_;
  static scenario::ScenarioConfig config_;
};
std::string* RtkAugmentSimulated::dir_ = nullptr;
std::vector<ImuSample>* RtkAugmentSimulated::imu_ = nullptr;
scenario::ScenarioConfig RtkAugmentSimulated::config_;

TEST_F(RtkAugmentSimulated,
       GivenFramesBetweenEpochsWhenAnAugmentAsksStatesThenItGetsTheNewestEpochOrAClearRefusal) {
  ins::RtkInsConfig ic = motion_config();
  ic.augment_blocks = 4;
  ic.augment_residuals = 32;
  ic.augment_solve_now = true;  // the re-solve path
  auto created = ins::RtkInsMotion::create(ic);
  ASSERT_TRUE(created.ok()) << created.error().message();
  ins::RtkInsMotion& motion = **created;
  ins::AugmentHost& host = motion;
  ASSERT_TRUE(alloc::hook_installed());
  EXPECT_EQ(host.augment_room().states, 0);  // no graph yet
  EXPECT_EQ(host.augment_room().residuals, 32);
  EXPECT_TRUE((host.position_point_body() - config_.lever_arm_b_m).norm() == 0.0);
  // Before the solver gave its graph: refused, and the augment waits.
  auto early = host.state_for(board(GpsTime::from_week_tow(2180, 100.0)));
  ASSERT_FALSE(early.ok());
  EXPECT_NE(early.error().message().find("without the RTK solver's graph"), std::string_view::npos)
      << early.error().message();
  PriorAugment augment;
  host.set_augment(&augment);
  EXPECT_EQ(augment.attached, 0);

  constexpr double kGap = 0.06;  // the default max_augment_gap_s
  int accepted = 0, refused = 0, duplicates_refused = 0, wrong_state = 0, wrong_value = 0;
  int navigating_epochs = 0, navigating_missed = 0, far_accepted = 0, add_failed = 0;
  int appended = 0, room_states = -1, final_states = 0;
  std::uint64_t state_for_allocations = 0;
  graph::StateId last_newest;
  std::string a_refusal;
  auto ran = run(motion, *dir_ + "/rtk_tc_augment.pos", [&](const gnss::RtkSolution& r) {
    const graph::Graph* g = augment.graph_;
    if (g == nullptr || g->num_states() == 0)
      return;
    room_states = host.augment_room().states;
    final_states = g->num_states();
    const graph::StateId newest = g->state_at(g->num_states() - 1);
    if (!same(newest, last_newest)) {
      ++appended;
      last_newest = newest;
    }
    ins::RtkInsState s;
    const bool navigating = host.navigating();
    const bool joined_now = motion.newest(&s) && s.t == board(r.time);
    navigating_epochs += navigating;
    for (int i = 0; i < 20; ++i) {
      const BoardTime frame = board(r.time) + Duration::from_seconds(0.02 + 0.05 * i);
      const alloc::Mark mark;
      auto st = host.state_for(frame);
      state_for_allocations += mark.thread_allocations();
      if (!st.ok()) {
        ++refused;
        if (i == 0 && navigating)
          ++navigating_missed;
        if (i == 19)
          a_refusal = std::string(st.error().message());
        continue;
      }
      ++accepted;
      if (std::abs((frame - st->t).to_seconds()) > kGap)
        ++far_accepted;
      // The newest epoch's state, at the values of the epoch's float solve.
      if (!joined_now || st->t != board(r.time) || !same(st->state, newest))
        ++wrong_state;
      const Eigen::Map<const Eigen::Vector3d> p(g->values(st->p));
      const Eigen::Map<const Eigen::Vector4d> q(g->values(st->q));
      if ((p - r.float_position_ecef_m).norm() != 0.0 || std::abs(q.norm() - 1.0) > 1e-12)
        ++wrong_value;
      // Asked again near the same epoch: refused (each state is given once).
      const alloc::Mark again_mark;
      auto again = host.state_for(frame + Duration::from_seconds(0.001));
      state_for_allocations += again_mark.thread_allocations();
      if (!again.ok() && again.error().message().find("already given") != std::string_view::npos)
        ++duplicates_refused;
      if (!augment.add(*st).ok())
        ++add_failed;
      host.solve();
    }
    for (PriorAugment::Given& gv : augment.given)
      gv.alive_at_end = g->state_time(gv.state).ok();
  });
  ASSERT_TRUE(ran.ok()) << ran.error().message();
  const ins::RtkInsCounters& c = motion.counters();
  // The solver (and its graph) is gone: the host refuses states.
  auto late = host.state_for(board(GpsTime::from_week_tow(2180, 100.0)));
  ASSERT_FALSE(late.ok());
  EXPECT_NE(late.error().message().find("without the RTK solver's graph"), std::string_view::npos)
      << late.error().message();
  std::printf(
      "RTK-TC host: %d epochs with a state, %d navigating; %d frames given a state, %d refused "
      "(e.g. \"%s\"); %d marginalisations told, %d priors removed there, %d left to the graph; "
      "%llu states joined\n",
      appended, navigating_epochs, accepted, refused, a_refusal.c_str(), augment.calls,
      augment.removed_ok, augment.left_to_graph,
      static_cast<unsigned long long>(ran->rtk.motion_linked));

  EXPECT_EQ(augment.attached, 1);  // at the solver's create(), before the first epoch
  EXPECT_EQ(room_states, 5);       // the RTK window
  // One frame per joined epoch (20 ms after it); the 19 later ones are
  // farther than 60 ms from every joined state, the last nearer the next epoch.
  EXPECT_GT(accepted, 150);
  EXPECT_EQ(navigating_missed, 0);
  EXPECT_EQ(accepted, navigating_epochs);
  EXPECT_EQ(far_accepted, 0);
  EXPECT_EQ(wrong_state, 0);
  EXPECT_EQ(wrong_value, 0);
  EXPECT_EQ(duplicates_refused, accepted);
  EXPECT_EQ(add_failed, 0);
  EXPECT_NE(a_refusal.find("no joined epoch state within 0.060 s"), std::string::npos) << a_refusal;
  EXPECT_EQ(c.augment_states, static_cast<std::uint64_t>(accepted));
  EXPECT_EQ(c.augment_refused, static_cast<std::uint64_t>(refused + duplicates_refused + 2));
  EXPECT_EQ(c.augment_solves, static_cast<std::uint64_t>(accepted));
  EXPECT_EQ(state_for_allocations, 0u);
  // Every marginalised state told first, by its id, the graph's oldest.
  EXPECT_EQ(augment.calls, appended - final_states);
  EXPECT_EQ(augment.not_oldest, 0);
  int given_left = 0, given_told = 0;
  for (const PriorAugment::Given& gv : augment.given) {
    if (gv.alive_at_end)
      continue;
    ++given_left;
    for (const graph::StateId m : augment.marginalised)
      given_told += same(m, gv.state);
  }
  EXPECT_EQ(given_told, given_left);
  EXPECT_GT(augment.removed_ok, 50);
  EXPECT_GT(augment.left_to_graph, 50);
  EXPECT_EQ(c.augment_errors, 1u);  // the augment's failing call: counted, the run went on
  // The run itself: RTK-TC's figures (rtk_tc_sim_test.cpp: 198 fixed, none
  // wrong, 2.6 cm) hold under the weak priors and the extra solves.
  const testing::PositionErrors e = testing::position_errors(
      *dir_ + "/rtk_tc_augment.pos", testing::simulated_truth_positions(*dir_));
  std::printf("RTK-TC with the augment: %d epochs, %d fixed (%d wrong), horizontal RMS %.3f m\n",
              e.epochs, e.fixed, e.wrong_fixes, e.horizontal_rms);
  EXPECT_EQ(e.wrong_fixes, 0);
  EXPECT_GT(e.fixed, 180);
  EXPECT_LT(e.horizontal_rms, 0.1);
}

// Room for an augment, and none set: the graph is sized larger but solves
// the same problem, so RTK-TC writes the same bytes as without the room.
TEST_F(RtkAugmentSimulated, GivenRoomForAnAugmentAndNoneSetThenRtkTcWritesTheSameSolutions) {
  auto plain = ins::RtkInsMotion::create(motion_config());
  ASSERT_TRUE(plain.ok()) << plain.error().message();
  ins::RtkInsConfig ic = motion_config();
  ic.augment_blocks = 200;
  ic.augment_residuals = 2000;
  auto roomy = ins::RtkInsMotion::create(ic);
  ASSERT_TRUE(roomy.ok()) << roomy.error().message();
  const std::string a = *dir_ + "/rtk_tc_plain.pos";
  const std::string b = *dir_ + "/rtk_tc_room.pos";
  auto ra = run(**plain, a, nullptr);
  ASSERT_TRUE(ra.ok()) << ra.error().message();
  auto rb = run(**roomy, b, nullptr);
  ASSERT_TRUE(rb.ok()) << rb.error().message();
  const std::string bytes_a = file_bytes(a);
  EXPECT_GT(bytes_a.size(), 10000u);
  EXPECT_TRUE(bytes_a == file_bytes(b));
  EXPECT_EQ(ra->rtk.motion_linked, rb->rtk.motion_linked);
  EXPECT_EQ((*roomy)->counters().augment_states, 0u);
  const testing::PositionErrors e =
      testing::position_errors(a, testing::simulated_truth_positions(*dir_));
  std::printf("RTK-TC without an augment: %d epochs, %d fixed (%d wrong), horizontal RMS %.3f m\n",
              e.epochs, e.fixed, e.wrong_fixes, e.horizontal_rms);
  EXPECT_EQ(e.wrong_fixes, 0);
  EXPECT_GT(e.fixed, 180);
  EXPECT_LT(e.horizontal_rms, 0.1);
}

// RRR (raw GNSS + raw IMU + raw camera), the library half: the visual
// window on RTK-TC. The default drive in the urban scene with gici-sim's
// camera (10 Hz from the first epoch, a landmark field, 0.5 px, td 8 ms) and
// its feature list; one keyframe a second, each frame fed once the IMU has
// passed its exposure (after the epoch at or after it is solved).
TEST(RtkAugmentRrrSimulated,
     GivenTheVisualWindowOnRtkTcThenKeyframesGetEpochStatesWithoutWrongFixes) {
  if (!std::filesystem::exists(testing::simulator_nav_file()))
    GTEST_SKIP() << testing::simulator_nav_file() << " is absent";
  const std::string dir =
      (std::filesystem::temp_directory_path() / ("gici_rtk_rrr_sim_" + std::to_string(::getpid())))
          .string();
  scenario::ScenarioConfig sc = scenario::default_scenario();
  sc.nav_file = testing::simulator_nav_file();
  auto profile = scenario::scene_profile("urban");
  ASSERT_TRUE(profile.ok()) << profile.error().message();
  sc.scene = *profile;
  sc.camera_rate_hz = 10.0;
  sc.camera.landmarks = true;
  sc.camera.pixel_sigma_px = 0.5;
  sc.camera.td_s = 0.008;
  auto sim = scenario::run_scenario(sc, dir);
  ASSERT_TRUE(sim.ok()) << sim.error().message();
  struct Cleanup {
    std::string dir;
    ~Cleanup() {
      std::error_code ec;
      std::filesystem::remove_all(dir, ec);
    }
  } cleanup{dir};
  auto csv = imu_log::read_gici_imu_csv(dir + "/imu.csv");
  ASSERT_TRUE(csv.ok()) << csv.error().message();
  auto cam = pos::read_camera_yaml(dir + "/scenario.yaml");
  ASSERT_TRUE(cam.ok()) << cam.error().message();
  auto frames = pos::read_feature_frames(dir + "/features.csv", cam->pixel_sigma_px);
  ASSERT_TRUE(frames.ok()) << frames.error().message();

  vision::VisualWindowConfig vc;
  vc.focal_px = std::sqrt(cam->fx_px * cam->fy_px);
  vc.p_b_c = cam->p_b_c_m;
  vc.r_b_c = cam->r_b_c;
  vc.td_initial_s = -cam->td_s;  // the window's td: exposed at stamp - td
  vc.keyframe_interval_s = 1.0;  // the GNSS interval: one keyframe per epoch state
  vc.max_landmarks = 100;
  vc.max_features_per_frame = 50;
  const ins::LcConfig lc;
  ins::RtkInsConfig ic;
  ic.preintegration.noise = lc.preintegration.noise;
  ic.lever_arm_body_m = sc.lever_arm_b_m;
  ic.alignment = lc.alignment;
  ic.static_alignment_s = lc.static_alignment_s;
  ic.heading_min_speed_m_s = lc.heading_min_speed_m_s;
  ic.non_holonomic = true;
  ic.augment_blocks = vision::VisualWindow::required_blocks(vc);
  ic.augment_residuals = vision::VisualWindow::required_residuals(vc);
  auto created = ins::RtkInsMotion::create(ic);
  ASSERT_TRUE(created.ok()) << created.error().message();
  ins::RtkInsMotion& motion = **created;

  pos::PosOptions rtk = testing::simulated_rtk_options(dir);
  rtk.output = dir + "/rrr.pos";
  rtk.rtk.max_solver_time_s = 1e3;  // iterations alone (see above)
  rtk.rtk_motion = &motion;
  std::unique_ptr<vision::VisualWindow> window;
  std::string window_error;
  std::size_t next_imu = 0, next_frame = 0;
  int frame_errors = 0;
  const Duration exposure = Duration::from_seconds(cam->td_s);
  rtk.before_rtk_epoch = [&](GpsTime t) -> Status {
    if (window == nullptr && window_error.empty()) {  // the solver exists from here on
      auto w = vision::VisualWindow::create(vc, motion);
      if (w.ok())
        window = std::move(*w);
      else
        window_error = std::string(w.error().message());
    }
    for (; next_imu < csv->samples.size() && board(csv->samples[next_imu].time) <= board(t);
         ++next_imu) {
      ImuSample s;
      s.t = board(csv->samples[next_imu].time);
      s.accel_m_s2 = csv->samples[next_imu].accel_m_s2;
      s.gyro_rad_s = csv->samples[next_imu].gyro_rad_s;
      (void)motion.add_imu(s);
    }
    return Status::success();
  };
  rtk.after_rtk_epoch = [&](const gnss::RtkSolution& r) {
    if (window == nullptr)
      return;
    for (; next_frame < frames->size() &&
           board(frames->stamps[next_frame]) + exposure <= board(r.time);
         ++next_frame) {
      const auto from = frames->features.begin() + frames->begin[next_frame];
      const auto to = frames->features.begin() + frames->begin[next_frame + 1];
      frame_errors += !window
                           ->add_frame(board(frames->stamps[next_frame]),
                                       std::span<const vision::FrameFeature>(&*from, to - from))
                           .ok();
    }
  };
  // RTK-TC alone on the same drive.
  auto alone_motion = ins::RtkInsMotion::create(ic);
  ASSERT_TRUE(alone_motion.ok()) << alone_motion.error().message();
  pos::PosOptions alone = testing::simulated_rtk_options(dir);
  alone.output = dir + "/rtk_tc.pos";
  alone.rtk.max_solver_time_s = 1e3;
  alone.rtk_motion = alone_motion->get();
  std::size_t next_alone = 0;
  alone.before_rtk_epoch = [&](GpsTime t) -> Status {
    for (; next_alone < csv->samples.size() && board(csv->samples[next_alone].time) <= board(t);
         ++next_alone) {
      ImuSample s;
      s.t = board(csv->samples[next_alone].time);
      s.accel_m_s2 = csv->samples[next_alone].accel_m_s2;
      s.gyro_rad_s = csv->samples[next_alone].gyro_rad_s;
      (void)(*alone_motion)->add_imu(s);
    }
    return Status::success();
  };
  auto alone_ran = pos::run(alone);
  ASSERT_TRUE(alone_ran.ok()) << alone_ran.error().message();
  const testing::PositionErrors a =
      testing::position_errors(alone.output, testing::simulated_truth_positions(dir));
  std::printf(
      "RTK-TC alone on the camera drive: %d epochs, %d fixed (%d wrong), horizontal RMS "
      "%.3f m\n",
      a.epochs, a.fixed, a.wrong_fixes, a.horizontal_rms);

  auto ran = pos::run(rtk);
  ASSERT_TRUE(ran.ok()) << ran.error().message();
  ASSERT_TRUE(window_error.empty()) << window_error;
  ASSERT_NE(window, nullptr);
  const vision::VisualWindowCounters v = window->counters();  // a copy: the window goes first
  const ins::RtkInsCounters& c = motion.counters();
  const testing::PositionErrors e =
      testing::position_errors(rtk.output, testing::simulated_truth_positions(dir));
  std::printf(
      "RRR on RTK-TC: %llu frames, %llu keyframes (%llu refused, %llu before attitude), %llu "
      "landmarks triangulated, %llu reprojection factors, %llu outliers; host: %llu states "
      "given, %llu refused, %llu augment errors, %llu re-solves; %d epochs, %d fixed (%d wrong), "
      "horizontal RMS %.3f m\n",
      static_cast<unsigned long long>(v.frames), static_cast<unsigned long long>(v.keyframes),
      static_cast<unsigned long long>(v.keyframes_refused),
      static_cast<unsigned long long>(v.frames_before_states),
      static_cast<unsigned long long>(v.landmarks_triangulated),
      static_cast<unsigned long long>(v.observations_added),
      static_cast<unsigned long long>(v.outliers_removed),
      static_cast<unsigned long long>(c.augment_states),
      static_cast<unsigned long long>(c.augment_refused),
      static_cast<unsigned long long>(c.augment_errors),
      static_cast<unsigned long long>(c.augment_solves), e.epochs, e.fixed, e.wrong_fixes,
      e.horizontal_rms);
  window.reset();  // before the motion (the solver is gone already)
  // Measured: 1960 frames, 173 keyframes (10 refused, before the first
  // joined state), 1752 landmarks triangulated, 10024 reprojection factors;
  // RTK-TC alone 198 fixed, none wrong, 2.6 cm; RRR 192 fixed, none wrong,
  // 8.8 cm. Known limit: the camera costs RTK-TC accuracy on this drive
  // (with augment_solve_now 182 fixed, 2 wrong, 18.5 cm); until that is
  // understood only the mechanics and the absence of wrong fixes are asserted.
  EXPECT_EQ(frame_errors, 0);
  EXPECT_GT(v.keyframes, 150u);
  EXPECT_EQ(c.augment_states, v.keyframes);
  EXPECT_LT(v.keyframes_refused, v.keyframes / 10);
  EXPECT_GT(v.landmarks_triangulated, 100u);
  EXPECT_GT(v.observations_added, 500u);
  EXPECT_EQ(c.augment_errors, 0u);
  EXPECT_EQ(e.epochs, a.epochs);
  EXPECT_EQ(e.wrong_fixes, 0);
  EXPECT_EQ(a.wrong_fixes, 0);
}

TEST(RtkInsAugmentConfig, GivenANegativeGapOrRoomThenCreateNamesTheFields) {
  ins::RtkInsConfig ic;
  ic.max_augment_gap_s = -0.01;
  auto bad = ins::RtkInsMotion::create(ic);
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message().find("max_augment_gap_s"), std::string_view::npos);
  ic.max_augment_gap_s = 0.06;
  ic.augment_residuals = -1;
  auto bad_room = ins::RtkInsMotion::create(ic);
  ASSERT_FALSE(bad_room.ok());
  EXPECT_NE(bad_room.error().message().find("augment_residuals -1"), std::string_view::npos);
}

}  // namespace
}  // namespace gici
