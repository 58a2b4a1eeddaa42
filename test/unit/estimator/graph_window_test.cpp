// Factor-graph window: state bookkeeping (append, insert, prepend, full),
// late measurements giving the in-order estimate, blocks that lose all their
// residuals, and what allocates.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cstdio>
#include <random>
#include <vector>

#include "gici/core/alloc_counter.hpp"
#include "gici/estimator/graph/graph.hpp"

namespace gici::graph {
namespace {

constexpr std::int64_t kSecond = 1'000'000'000;

GraphConfig small_config(int window) {
  GraphConfig c;
  c.window_size = window;
  c.max_satellites = 4;
  c.max_frequencies = 2;
  c.max_blocks_per_state = 2;
  c.max_iterations = 50;
  c.max_solver_time_s = 10.0;
  c.function_tolerance = 1e-16;
  c.gradient_tolerance = 1e-16;
  c.parameter_tolerance = 1e-16;
  c.initial_trust_region_radius = 1e16;
  return c;
}

SqrtInformation isotropic(double sigma, int n) {
  SqrtInformation w = SqrtInformation::Zero();
  w.topLeftCorner(n, n).setIdentity();
  w.topLeftCorner(n, n) /= sigma;
  return w;
}

std::int64_t time_of(const Graph& g, int i) {
  return g.state_time(g.state_at(i))->ns();
}

TEST(GraphWindow, GivenFullWindowWhenAddingThenOverflowUntilOldestIsMarginalised) {
  auto created = Graph::create(small_config(4));
  ASSERT_TRUE(created.ok());
  Graph& g = **created;
  for (int k = 0; k < 4; ++k) {
    ASSERT_TRUE(g.append_state(BoardTime::from_ns(10 * k * kSecond)).ok());
  }
  EXPECT_TRUE(g.full());
  const auto overflow = g.append_state(BoardTime::from_ns(100 * kSecond));
  ASSERT_FALSE(overflow.ok());
  EXPECT_EQ(overflow.error().code(), Errc::kOverflow);
  EXPECT_NE(overflow.error().message().find("window full"), std::string_view::npos);
  EXPECT_FALSE(g.insert_state(BoardTime::from_ns(5 * kSecond)).ok());
  EXPECT_FALSE(g.prepend_state(BoardTime::from_ns(-kSecond)).ok());
  EXPECT_EQ(g.num_states(), 4);

  const StateId oldest = g.state_at(0);
  ASSERT_TRUE(g.marginalize_oldest().ok());
  EXPECT_EQ(g.num_states(), 3);
  EXPECT_EQ(time_of(g, 0), 10 * kSecond);
  // The marginalised state's id is stale now.
  EXPECT_FALSE(g.state_time(oldest).ok());
  EXPECT_FALSE(g.marginalize_state(oldest).ok());
  // Its slot is reused by the next state; the window stays in time order.
  ASSERT_TRUE(g.insert_state(BoardTime::from_ns(15 * kSecond)).ok());
  EXPECT_EQ(time_of(g, 0), 10 * kSecond);
  EXPECT_EQ(time_of(g, 1), 15 * kSecond);
  EXPECT_EQ(time_of(g, 2), 20 * kSecond);
  EXPECT_EQ(time_of(g, 3), 30 * kSecond);
  EXPECT_FALSE(g.state_at(4).valid());
  EXPECT_EQ(g.counters().states_appended, 4u);
  EXPECT_EQ(g.counters().states_inserted, 1u);
}

TEST(GraphWindow, GivenStatesWhenInsertingAndPrependingThenOrderAndErrorsAreRight) {
  auto created = Graph::create(small_config(6));
  ASSERT_TRUE(created.ok());
  Graph& g = **created;
  // Inserting needs two states; prepending into an empty window is fine.
  EXPECT_FALSE(g.insert_state(BoardTime::from_ns(kSecond)).ok());
  ASSERT_TRUE(g.prepend_state(BoardTime::from_ns(10 * kSecond)).ok());
  ASSERT_TRUE(g.append_state(BoardTime::from_ns(20 * kSecond)).ok());
  ASSERT_TRUE(g.append_state(BoardTime::from_ns(40 * kSecond)).ok());
  ASSERT_TRUE(g.insert_state(BoardTime::from_ns(30 * kSecond)).ok());
  ASSERT_TRUE(g.insert_state(BoardTime::from_ns(11 * kSecond)).ok());
  ASSERT_TRUE(g.prepend_state(BoardTime::from_ns(5 * kSecond)).ok());
  const std::int64_t expected[] = {5, 10, 11, 20, 30, 40};
  for (int i = 0; i < 6; ++i) {
    EXPECT_EQ(time_of(g, i), expected[i] * kSecond) << i;
  }
  // Equal times and wrong sides are errors that name the reason.
  auto dup = g.insert_state(BoardTime::from_ns(20 * kSecond));
  ASSERT_FALSE(dup.ok());
  ASSERT_TRUE(g.marginalize_state(g.find_state(BoardTime::from_ns(11 * kSecond))).ok());
  dup = g.insert_state(BoardTime::from_ns(20 * kSecond));
  ASSERT_FALSE(dup.ok());
  EXPECT_NE(dup.error().message().find("strictly between"), std::string_view::npos);
  const auto late_append = g.append_state(BoardTime::from_ns(40 * kSecond));
  ASSERT_FALSE(late_append.ok());
  EXPECT_NE(late_append.error().message().find("not after"), std::string_view::npos);
  const auto bad_prepend = g.prepend_state(BoardTime::from_ns(5 * kSecond));
  ASSERT_FALSE(bad_prepend.ok());
  EXPECT_NE(bad_prepend.error().message().find("not before"), std::string_view::npos);
  // Marginalising a middle state keeps the others in order.
  ASSERT_TRUE(g.marginalize_state(g.find_state(BoardTime::from_ns(20 * kSecond))).ok());
  const std::int64_t after[] = {5, 10, 30, 40};
  ASSERT_EQ(g.num_states(), 4);
  for (int i = 0; i < 4; ++i) {
    EXPECT_EQ(time_of(g, i), after[i] * kSecond) << i;
  }
  EXPECT_EQ(g.counters().states_prepended, 2u);
}

// A 3-D random walk over t = -1 .. 9 s with position fixes. The in-order
// graph appends every state. The late graph receives t = 3 s after t = 4 s
// (inserted: the 2->4 step is replaced by 2->3 and 3->4) and t = -1 s last
// (prepended before the oldest).
struct Walk {
  std::vector<Eigen::Vector3d> fix;   // per epoch index 0..10 (t = index - 1)
  std::vector<Eigen::Vector3d> step;  // step[i]: from epoch i to i+1
};

Walk make_walk() {
  std::mt19937 rng(5);
  std::normal_distribution<double> n(0.0, 1.0);
  Walk w;
  Eigen::Vector3d x(10, 20, 30);
  for (int i = 0; i <= 10; ++i) {
    w.fix.push_back(x + Eigen::Vector3d(n(rng), n(rng), n(rng)));
    const Eigen::Vector3d s(0.3 * n(rng), 0.3 * n(rng), 0.3 * n(rng));
    w.step.push_back(s + Eigen::Vector3d(0.1 * n(rng), 0.1 * n(rng), 0.1 * n(rng)));
    x += s;
  }
  return w;
}

struct WalkGraph {
  std::unique_ptr<Graph> g;
  FactorPool<PseudoMeasurementFactor> fixes{32};
  FactorPool<BetweenFactor> steps{32};
  std::vector<BlockId> x = std::vector<BlockId>(11);

  explicit WalkGraph(const GraphConfig& c) : g(std::move(Graph::create(c).value())) {}

  void add_state(const Walk& w, int i, int how) {  // how: 0 append, 1 insert, 2 prepend
    const auto t = BoardTime::from_ns((i - 1) * kSecond);
    auto s = how == 0 ? g->append_state(t) : how == 1 ? g->insert_state(t) : g->prepend_state(t);
    ASSERT_TRUE(s.ok()) << s.error().message();
    const std::vector<double> zero = {0, 0, 0};
    auto b = g->add_block(*s, BlockKind::kVector, zero);
    ASSERT_TRUE(b.ok());
    x[static_cast<std::size_t>(i)] = *b;
    auto* f = fixes.acquire();
    const auto& z = w.fix[static_cast<std::size_t>(i)];
    ASSERT_TRUE(
        f->set(BlockKind::kVector, 3, std::vector<double>{z.x(), z.y(), z.z()}, isotropic(1.0, 3))
            .ok());
    ASSERT_TRUE(g->add_residual(f, nullptr, {&*b, 1}, &fixes).ok());
  }
  ResidualId add_step(const Eigen::Vector3d& d, double sigma, int from, int to) {
    auto* f = steps.acquire();
    EXPECT_TRUE(
        f->set(BlockKind::kVector, 3, std::vector<double>{d.x(), d.y(), d.z()}, isotropic(sigma, 3))
            .ok());
    const BlockId pair[2] = {x[static_cast<std::size_t>(from)], x[static_cast<std::size_t>(to)]};
    auto r = g->add_residual(f, nullptr, pair, &steps);
    EXPECT_TRUE(r.ok());
    return r.value_or(ResidualId{});
  }
};

TEST(GraphWindow, GivenLateMeasurementsWhenInsertedAndPrependedThenEstimateEqualsInOrder) {
  const Walk w = make_walk();
  WalkGraph in_order(small_config(12));
  for (int i = 0; i <= 10; ++i) {
    in_order.add_state(w, i, 0);
    if (i > 0) {
      in_order.add_step(w.step[static_cast<std::size_t>(i - 1)], 0.1, i - 1, i);
    }
  }
  ASSERT_EQ(in_order.g->solve().stop, SolveStop::kConverged);

  WalkGraph late(small_config(12));
  ResidualId two_to_four;
  for (int i = 1; i <= 10; ++i) {
    if (i == 4) {
      continue;  // t = 3 s arrives late
    }
    late.add_state(w, i, 0);
    if (i == 5) {
      // Known so far: the 2 s -> 4 s step (the sum of the two steps, variance doubled).
      two_to_four = late.add_step(w.step[3] + w.step[4], 0.1 * std::sqrt(2.0), 3, 5);
    } else if (i > 1) {
      late.add_step(w.step[static_cast<std::size_t>(i - 1)], 0.1, i - 1, i);
    }
  }
  ASSERT_NE(late.g->solve().stop, SolveStop::kFailed);
  // t = 3 s: insert it, split the step.
  late.add_state(w, 4, 1);
  ASSERT_TRUE(late.g->remove_residual(two_to_four).ok());
  late.add_step(w.step[3], 0.1, 3, 4);
  late.add_step(w.step[4], 0.1, 4, 5);
  ASSERT_NE(late.g->solve().stop, SolveStop::kFailed);
  // t = -1 s: before the oldest.
  late.add_state(w, 0, 2);
  late.add_step(w.step[0], 0.1, 0, 1);
  ASSERT_EQ(late.g->solve().stop, SolveStop::kConverged);

  ASSERT_EQ(late.g->num_states(), 11);
  double worst = 0.0;
  for (int i = 0; i <= 10; ++i) {
    EXPECT_EQ(time_of(*late.g, i), (i - 1) * kSecond);
    const double* a = in_order.g->values(in_order.x[static_cast<std::size_t>(i)]);
    const double* b = late.g->values(late.x[static_cast<std::size_t>(i)]);
    for (int k = 0; k < 3; ++k) {
      worst = std::max(worst, std::abs(a[k] - b[k]));
      EXPECT_NEAR(a[k], b[k], 1e-9 * std::max(1.0, std::abs(a[k]))) << "epoch " << i;
    }
  }
  std::printf("late vs in-order, worst difference: %.3g m\n", worst);
  EXPECT_EQ(late.g->counters().states_inserted, 1u);
  EXPECT_EQ(late.g->counters().states_prepended, 1u);
}

TEST(GraphWindow, GivenBlocksWithoutResidualsWhenMarginalisedThenDroppedCleanly) {
  auto created = Graph::create(small_config(4));
  ASSERT_TRUE(created.ok());
  Graph& g = **created;
  FactorPool<PseudoMeasurementFactor> fixes(16);
  FactorPool<BetweenFactor> links(16);
  const std::vector<double> one = {1.0};
  const std::vector<double> three = {1.0, 2.0, 3.0};
  auto arm_fix = [&](const std::vector<double>& z) {
    auto* f = fixes.acquire();
    EXPECT_TRUE(f->set(BlockKind::kVector, static_cast<int>(z.size()), z,
                       isotropic(1.0, static_cast<int>(z.size())))
                    .ok());
    return f;
  };
  auto s0 = g.append_state(BoardTime::from_ns(0));
  auto s1 = g.append_state(BoardTime::from_ns(kSecond));
  ASSERT_TRUE(s0.ok() && s1.ok());
  auto p0 = g.add_block(*s0, BlockKind::kVector, three);
  auto lonely = g.add_block(*s0, BlockKind::kVector, one);  // a state block that loses its residual
  auto p1 = g.add_block(*s1, BlockKind::kVector, three);
  auto amb_a = g.add_block({}, BlockKind::kVector, one);  // its satellite is gone
  auto amb_b =
      g.add_block({}, BlockKind::kVector, one);  // joined to s0 by a factor with no information
  ASSERT_TRUE(p0.ok() && lonely.ok() && p1.ok() && amb_a.ok() && amb_b.ok());
  ASSERT_TRUE(g.add_residual(arm_fix(three), nullptr, {&*p0, 1}, &fixes).ok());
  ASSERT_TRUE(g.add_residual(arm_fix(three), nullptr, {&*p1, 1}, &fixes).ok());
  auto lonely_fix = g.add_residual(arm_fix(one), nullptr, {&*lonely, 1}, &fixes);
  auto amb_a_fix = g.add_residual(arm_fix(one), nullptr, {&*amb_a, 1}, &fixes);
  ASSERT_TRUE(lonely_fix.ok() && amb_a_fix.ok());
  {
    auto* link = links.acquire();
    ASSERT_TRUE(link->set(BlockKind::kVector, 1, one, SqrtInformation::Zero()).ok());
    const BlockId pair[2] = {*lonely, *amb_b};
    ASSERT_TRUE(g.add_residual(link, nullptr, pair, &links).ok());
    auto* step = links.acquire();
    ASSERT_TRUE(step->set(BlockKind::kVector, 3, three, isotropic(1.0, 3)).ok());
    const BlockId steps[2] = {*p0, *p1};
    ASSERT_TRUE(g.add_residual(step, nullptr, steps, &links).ok());
  }
  ASSERT_NE(g.solve().stop, SolveStop::kFailed);
  ASSERT_TRUE(g.remove_residual(*lonely_fix).ok());
  ASSERT_TRUE(g.remove_residual(*amb_a_fix).ok());
  EXPECT_EQ(g.residual_count(*amb_a), 0);

  // A block with no residual at all: removed, counted, no error.
  ASSERT_TRUE(g.marginalize_blocks({&*amb_a, 1}).ok());
  EXPECT_FALSE(g.alive(*amb_a));
  EXPECT_EQ(g.counters().blocks_dropped_unconnected, 1u);

  // The oldest state: p0 goes into a prior on p1; `lonely` only has the
  // zero-information link, so amb_b is left with nothing and is dropped.
  ASSERT_TRUE(g.marginalize_state(*s0).ok());
  EXPECT_FALSE(g.alive(*p0));
  EXPECT_FALSE(g.alive(*lonely));
  EXPECT_FALSE(g.alive(*amb_b));
  EXPECT_TRUE(g.alive(*p1));
  EXPECT_EQ(g.counters().blocks_dropped_unconnected, 2u);
  EXPECT_EQ(g.num_priors(), 1);
  EXPECT_EQ(g.num_blocks(), 1);
  EXPECT_EQ(g.residual_count(*p1), 2);  // its fix and the prior
  EXPECT_EQ(links.available(), 16);     // both links came back to their pool
  const auto report = g.solve();
  EXPECT_EQ(report.stop, SolveStop::kConverged);
  // Per axis, with fixes z on p0 and p1 and the step p1 - p0 = z (all unit
  // weight), the least-squares p1 is 4/3 z: the prior carries p0's fix.
  const double* v = g.values(*p1);
  EXPECT_NEAR(v[0], 4.0 / 3.0, 1e-9);
  EXPECT_NEAR(v[1], 8.0 / 3.0, 1e-9);
  EXPECT_NEAR(v[2], 4.0, 1e-9);
  // Marginalising the last state leaves an empty graph, still usable.
  ASSERT_TRUE(g.marginalize_state(*s1).ok());
  EXPECT_EQ(g.num_blocks(), 0);
  EXPECT_EQ(g.num_residuals(), 0);
  EXPECT_EQ(g.solve().stop, SolveStop::kEmpty);
}

TEST(GraphWindow, GivenBadHandlesAndSizesWhenUsedThenClearErrorsAndGraphUnchanged) {
  auto created = Graph::create(small_config(2));
  ASSERT_TRUE(created.ok());
  Graph& g = **created;
  auto s = g.append_state(BoardTime::from_ns(0));
  ASSERT_TRUE(s.ok());
  const std::vector<double> three = {1, 2, 3};
  EXPECT_FALSE(g.add_block(*s, BlockKind::kQuaternion, three).ok());
  EXPECT_FALSE(g.add_block(StateId{7, 1}, BlockKind::kVector, three).ok());
  auto b = g.add_block(*s, BlockKind::kVector, three);
  ASSERT_TRUE(b.ok());
  ASSERT_TRUE(g.add_block(*s, BlockKind::kVector, three).ok());
  const auto third = g.add_block(*s, BlockKind::kVector, three);
  ASSERT_FALSE(third.ok());
  EXPECT_EQ(third.error().code(), Errc::kOverflow);
  PseudoMeasurementFactor f;
  ASSERT_TRUE(f.set(BlockKind::kVector, 2, std::vector<double>{1, 2}, isotropic(1, 2)).ok());
  const auto wrong = g.add_residual(&f, nullptr, {&*b, 1});
  ASSERT_FALSE(wrong.ok());
  EXPECT_NE(wrong.error().message().find("expects 2"), std::string_view::npos);
  EXPECT_FALSE(g.remove_residual(ResidualId{3, 9}).ok());
  EXPECT_FALSE(g.marginalize_blocks(std::vector<BlockId>{BlockId{40, 1}}).ok());
  EXPECT_EQ(g.num_residuals(), 0);
  EXPECT_EQ(g.num_blocks(), 2);
  GraphConfig bad = small_config(0);
  const auto refused = Graph::create(bad);
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.error().message().find("window_size"), std::string_view::npos);
}

// Steady state of a sliding window: per epoch one state, two blocks
// (position, clock), fixes, a step, and marginalisation of the oldest state.
// Graph bookkeeping and factor arming allocate nothing; ceres::Problem
// allocates its nodes in AddParameterBlock/AddResidualBlock; Solve()
// allocates inside Ceres. The counts per epoch are printed and must not grow.
TEST(GraphWindow, GivenSteadyStateWhenSlidingThenOurPathsAllocateNothingAndCeresCountsAreFlat) {
  ASSERT_TRUE(alloc::hook_installed());
  auto config = small_config(10);
  config.max_iterations = 5;
  auto created = Graph::create(config);
  ASSERT_TRUE(created.ok());
  Graph& g = **created;
  FactorPool<PseudoMeasurementFactor> fixes(64);
  FactorPool<BetweenFactor> steps(64);
  const auto w3 = isotropic(1.0, 3);
  const auto w1 = isotropic(1.0, 1);
  std::vector<double> z3 = {1, 2, 3};
  std::vector<double> z1 = {0.5};
  const std::vector<double> step = {0.1, 0.0, 0.0};
  BlockId prev;
  std::vector<std::uint64_t> ours, ceres_add, marg, solve;
  for (int k = 0; k < 60; ++k) {
    alloc::Mark mark;
    if (g.full()) {
      ASSERT_TRUE(g.marginalize_oldest().ok());
    }
    const std::uint64_t after_marg = mark.thread_allocations();
    mark.reset();
    auto s = g.append_state(BoardTime::from_ns(k * kSecond));
    auto* f3 = fixes.acquire();
    auto* f1 = fixes.acquire();
    auto* st = steps.acquire();
    ASSERT_TRUE(s.ok() && f3 && f1 && st);
    z3[0] = 1.0 + 0.1 * k;
    ASSERT_TRUE(f3->set(BlockKind::kVector, 3, z3, w3).ok());
    ASSERT_TRUE(f1->set(BlockKind::kVector, 1, z1, w1).ok());
    ASSERT_TRUE(st->set(BlockKind::kVector, 3, step, w3).ok());
    LatestState snap;
    g.snapshot_newest(snap);
    const std::uint64_t our_allocations = mark.thread_allocations();
    mark.reset();
    auto p = g.add_block(*s, BlockKind::kVector, z3);
    auto c = g.add_block(*s, BlockKind::kVector, z1);
    ASSERT_TRUE(p.ok() && c.ok());
    ASSERT_TRUE(g.add_residual(f3, nullptr, {&*p, 1}, &fixes).ok());
    ASSERT_TRUE(g.add_residual(f1, nullptr, {&*c, 1}, &fixes).ok());
    if (prev.valid()) {
      const BlockId pair[2] = {prev, *p};
      ASSERT_TRUE(g.add_residual(st, nullptr, pair, &steps).ok());
    } else {
      steps.release(st);
    }
    const std::uint64_t add_allocations = mark.thread_allocations();
    mark.reset();
    ASSERT_NE(g.solve().stop, SolveStop::kFailed);
    const std::uint64_t solve_allocations = mark.thread_allocations();
    prev = *p;
    ours.push_back(our_allocations);
    ceres_add.push_back(add_allocations);
    marg.push_back(after_marg);
    solve.push_back(solve_allocations);
  }
  for (int k = 20; k < 60; ++k) {
    EXPECT_EQ(ours[static_cast<std::size_t>(k)], 0u) << k;
    EXPECT_EQ(ceres_add[static_cast<std::size_t>(k)], ceres_add[20]) << k;
    EXPECT_EQ(marg[static_cast<std::size_t>(k)], marg[20]) << k;
  }
  std::printf(
      "allocations per steady-state epoch: ours %llu, AddParameterBlock/AddResidualBlock %llu "
      "(5 blocks+residuals), marginalisation %llu (Ceres prior node and removals), Solve %llu\n",
      static_cast<unsigned long long>(ours[30]), static_cast<unsigned long long>(ceres_add[30]),
      static_cast<unsigned long long>(marg[30]), static_cast<unsigned long long>(solve[30]));
  EXPECT_EQ(fixes.available(), 64 - 2 * 10);
}

}  // namespace
}  // namespace gici::graph
