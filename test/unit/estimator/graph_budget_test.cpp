// Factor-graph solver budget (time and iterations) and publication of the
// latest state to a reader thread while the solver runs.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <random>
#include <thread>
#include <vector>

#include "gici/estimator/graph/graph.hpp"
#include "graph_test_util.hpp"

namespace gici::graph {
namespace {

using testing::quaternion_from_rotation_vector;

SqrtInformation isotropic(double sigma, int n) {
  SqrtInformation w = SqrtInformation::Zero();
  w.topLeftCorner(n, n).setIdentity();
  w.topLeftCorner(n, n) /= sigma;
  return w;
}

// A chain of `states` attitudes started far from their measurements: many
// Levenberg-Marquardt iterations of a dense 3n problem.
struct Chain {
  std::unique_ptr<Graph> g;
  FactorPool<PseudoMeasurementFactor> fixes;
  FactorPool<BetweenFactor> steps;

  Chain(const GraphConfig& config, int states)
      : g(std::move(Graph::create(config).value())), fixes(states), steps(states) {
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    const auto w = isotropic(0.01, 3);
    BlockId prev;
    for (int k = 0; k < states; ++k) {
      auto s = g->append_state(BoardTime::from_ns(k * 100'000'000LL));
      const auto start = quaternion_from_rotation_vector(2 * u(rng), 2 * u(rng), 2 * u(rng));
      auto q = g->add_block(*s, BlockKind::kQuaternion, start);
      auto* f = fixes.acquire();
      const auto z = quaternion_from_rotation_vector(0.01 * k, 0.3, -0.2);
      EXPECT_TRUE(f->set(BlockKind::kQuaternion, 4, z, w).ok());
      EXPECT_TRUE(g->add_residual(f, nullptr, {&*q, 1}, &fixes).ok());
      if (prev.valid()) {
        auto* b = steps.acquire();
        const auto d = quaternion_from_rotation_vector(0.01, 0.0, 0.0);
        EXPECT_TRUE(b->set(BlockKind::kQuaternion, 4, d, w).ok());
        const BlockId pair[2] = {prev, *q};
        EXPECT_TRUE(g->add_residual(b, nullptr, pair, &steps).ok());
      }
      prev = *q;
    }
  }
};

GraphConfig chain_config(int states) {
  GraphConfig c;
  c.window_size = states;
  c.max_satellites = 0;
  c.max_frequencies = 0;
  c.max_blocks_per_state = 1;
  return c;
}

TEST(GraphBudget, GivenTinySolverTimeWhenSolvingThenItStopsNearTheBudgetAndCountsIt) {
  auto config = chain_config(80);
  config.max_iterations = 1000;
  config.max_solver_time_s = 0.002;
  Chain chain(config, 80);
  const auto report = chain.g->solve();
  std::printf("time-limited solve: %.4f s for a %.3f s budget, %d iterations, cost %.3g -> %.3g\n",
              report.solve_time_s, config.max_solver_time_s, report.iterations, report.initial_cost,
              report.final_cost);
  EXPECT_EQ(report.stop, SolveStop::kTimeLimit);
  // Ceres checks the clock between iterations: the budget plus one iteration
  // and the preprocessing, here a generous 0.5 s (this is not a timing benchmark).
  EXPECT_LT(report.solve_time_s, config.max_solver_time_s + 0.5);
  // The values left are the best iterate (trust region: accepted steps only lower the cost).
  EXPECT_LE(report.final_cost, report.initial_cost);
  const auto& counters = chain.g->counters();
  EXPECT_EQ(counters.solves, 1u);
  EXPECT_EQ(counters.solves_over_time, 1u);
  EXPECT_EQ(counters.solves_at_iteration_limit, 0u);
  EXPECT_DOUBLE_EQ(counters.last_solve_time_s, report.solve_time_s);
}

TEST(GraphBudget, GivenIterationLimitWhenSolvingThenItStopsAtTheLimitAndTheNextSolveContinues) {
  auto config = chain_config(20);
  config.max_iterations = 2;
  config.max_solver_time_s = 100.0;
  Chain chain(config, 20);
  const auto first = chain.g->solve();
  EXPECT_EQ(first.stop, SolveStop::kIterationLimit);
  EXPECT_EQ(first.iterations, 2);
  EXPECT_LT(first.final_cost, first.initial_cost);
  // The next solve starts from the values the first one left.
  const auto second = chain.g->solve();
  EXPECT_DOUBLE_EQ(second.initial_cost, first.final_cost);
  EXPECT_EQ(chain.g->counters().solves_at_iteration_limit, 2u);
  EXPECT_EQ(chain.g->counters().solves, 2u);
  EXPECT_GE(chain.g->counters().max_solve_time_s, first.solve_time_s);
  const auto stats = chain.g->solve_time_stats();
  EXPECT_EQ(stats.samples, 2);
  EXPECT_DOUBLE_EQ(stats.max_s, std::max(first.solve_time_s, second.solve_time_s));
  EXPECT_DOUBLE_EQ(stats.median_s, std::min(first.solve_time_s, second.solve_time_s));
}

TEST(GraphBudget, GivenManySolvesWhenStatsThenNearestRankPercentilesOverTheRecentHistory) {
  auto config = chain_config(3);
  config.max_iterations = 1;
  config.solve_time_history = 100;
  Chain chain(config, 3);
  std::vector<double> times;
  for (int i = 0; i < 250; ++i) {
    times.push_back(chain.g->solve().solve_time_s);
  }
  std::vector<double> recent(times.end() - 100, times.end());
  std::sort(recent.begin(), recent.end());
  const auto stats = chain.g->solve_time_stats();
  EXPECT_EQ(stats.samples, 100);
  EXPECT_DOUBLE_EQ(stats.median_s, recent[49]);
  EXPECT_DOUBLE_EQ(stats.p99_s, recent[98]);
  EXPECT_DOUBLE_EQ(stats.max_s, recent[99]);
  EXPECT_EQ(chain.g->counters().solves, 250u);
}

// The estimator thread slides a window (marginalise, add, solve) and publishes
// the newest state after each solve; a reader thread copies the latest state
// out as fast as it can. Every copy the reader got must be exactly what was
// published under that sequence number (no torn read), and under TSan no read
// may race with the solver: the reader only ever touches the publisher.
TEST(GraphLatestState, GivenReaderThreadWhenSolverRunsThenEveryReadIsAWholePublishedState) {
  constexpr int kEpochs = 150;
  GraphConfig config = chain_config(10);
  config.max_blocks_per_state = 1;
  config.max_iterations = 20;
  auto created = Graph::create(config);
  ASSERT_TRUE(created.ok());
  Graph& g = **created;
  FactorPool<PseudoMeasurementFactor> fixes(32);
  FactorPool<BetweenFactor> steps(32);
  LatestStatePublisher publisher;
  std::vector<LatestState> published(kEpochs + 1);  // by sequence, written before publishing

  std::atomic<bool> done{false};
  std::vector<LatestState> seen;
  seen.reserve(1 << 16);
  std::thread reader([&] {
    std::uint64_t last = 0;
    for (;;) {
      const bool stop = done.load(std::memory_order_acquire);
      const LatestState s = publisher.read();  // once more after the last publication
      if (s.sequence != last && seen.size() < seen.capacity()) {
        seen.push_back(s);
        last = s.sequence;
      }
      if (stop) {
        break;
      }
      std::this_thread::yield();
    }
  });

  std::mt19937 rng(17);
  std::normal_distribution<double> n(0.0, 1.0);
  BlockId prev;
  const auto w = isotropic(0.5, 3);
  const std::vector<double> step = {1.0, 0.0, 0.0};
  for (int k = 0; k < kEpochs; ++k) {
    if (g.full()) {
      ASSERT_TRUE(g.marginalize_oldest().ok());
    }
    auto s = g.append_state(BoardTime::from_ns(k * 1'000'000'000LL));
    ASSERT_TRUE(s.ok());
    const std::vector<double> z = {1.0 * k + n(rng), n(rng), n(rng)};
    auto p = g.add_block(*s, BlockKind::kVector, z);
    ASSERT_TRUE(p.ok());
    auto* f = fixes.acquire();
    ASSERT_TRUE(f->set(BlockKind::kVector, 3, z, w).ok());
    ASSERT_TRUE(g.add_residual(f, nullptr, {&*p, 1}, &fixes).ok());
    if (prev.valid()) {
      auto* b = steps.acquire();
      ASSERT_TRUE(b->set(BlockKind::kVector, 3, step, w).ok());
      const BlockId pair[2] = {prev, *p};
      ASSERT_TRUE(g.add_residual(b, nullptr, pair, &steps).ok());
    }
    prev = *p;
    const auto report = g.solve();
    ASSERT_NE(report.stop, SolveStop::kFailed);
    LatestState snap;
    g.snapshot_newest(snap);
    snap.budget_exceeded = report.stop == SolveStop::kTimeLimit;
    snap.sequence = static_cast<std::uint64_t>(k + 1);
    published[static_cast<std::size_t>(k + 1)] = snap;
    publisher.publish(snap);
  }
  done.store(true, std::memory_order_release);
  reader.join();

  ASSERT_FALSE(seen.empty());
  EXPECT_EQ(seen.back().sequence, static_cast<std::uint64_t>(kEpochs));
  std::uint64_t previous = 0;
  for (const LatestState& s : seen) {
    ASSERT_GT(s.sequence, previous);
    ASSERT_LE(s.sequence, static_cast<std::uint64_t>(kEpochs));
    previous = s.sequence;
    const LatestState& truth = published[static_cast<std::size_t>(s.sequence)];
    EXPECT_EQ(s.t_ns, truth.t_ns);
    EXPECT_EQ(s.t_ns, static_cast<std::int64_t>(s.sequence - 1) * 1'000'000'000LL);
    ASSERT_EQ(s.num_blocks, 1);
    for (int i = 0; i < 3; ++i) {
      EXPECT_EQ(s.values[0][static_cast<std::size_t>(i)],
                truth.values[0][static_cast<std::size_t>(i)]);
    }
  }
  const LatestState last = publisher.read();
  EXPECT_EQ(last.sequence, static_cast<std::uint64_t>(kEpochs));
  std::printf("reader saw %zu of %d publications\n", seen.size(), kEpochs);
}

}  // namespace
}  // namespace gici::graph
