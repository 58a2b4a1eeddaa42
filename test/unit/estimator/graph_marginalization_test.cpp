// Marginalisation: a sliding window with priors against the full batch.
//
// Linear-Gaussian case: a 3-D random walk x_k with a constant stateless offset
// c (an ambiguity-like block living across states): z_k = x_k - c every epoch,
// absolute positions every third epoch, a weak absolute on c, random-walk
// steps between consecutive states. Marginalisation is exact for a linear
// model, so at every epoch the window (10 states, oldest marginalised into a
// prior) must give the states of the batch least-squares solution of all
// measurements up to that epoch (solved here independently with a dense QR).
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cstdio>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "gici/estimator/graph/graph.hpp"
#include "graph_test_util.hpp"

namespace gici::graph {
namespace {

using testing::quaternion_from_rotation_vector;

constexpr int kEpochs = 50;
constexpr int kWindow = 10;
constexpr std::int64_t kStepNs = 1'000'000'000;

struct LinearFactor {  // one measurement: sum_i A_i * v_i = z with sigma
  int kind;            // 0: x_k - c = z, 1: x_k = z, 2: c = z, 3: x_k - x_{k-1} = z
  int k;
  Eigen::Vector3d z;
  double sigma;
};

std::vector<LinearFactor> make_linear_factors(std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  std::vector<LinearFactor> factors;
  Eigen::Vector3d x(100.0, -250.0, 30.0);
  const Eigen::Vector3d c(3.0, -1.0, 2.0);
  factors.push_back({2, 0, c + Eigen::Vector3d(n(rng), n(rng), n(rng)) * 5.0, 5.0});
  for (int k = 0; k < kEpochs; ++k) {
    if (k > 0) {
      const Eigen::Vector3d step(n(rng) * 0.5, n(rng) * 0.5, n(rng) * 0.5);
      x += step;
      factors.push_back({3, k, Eigen::Vector3d(0.1, 0.0, -0.1), 0.5});
    }
    factors.push_back({0, k, x - c + Eigen::Vector3d(n(rng), n(rng), n(rng)) * 0.2, 0.2});
    if (k % 3 == 0) {
      factors.push_back({1, k, x + Eigen::Vector3d(n(rng), n(rng), n(rng)) * 1.5, 1.5});
    }
  }
  return factors;
}

// Batch: unknowns [c, x_0 .. x_last], all factors with k <= last.
Eigen::VectorXd solve_batch(const std::vector<LinearFactor>& factors, int last) {
  const int n = 3 * (last + 2);
  int rows = 0;
  for (const auto& f : factors) {
    rows += f.k <= last ? 3 : 0;
  }
  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(rows, n);
  Eigen::VectorXd b = Eigen::VectorXd::Zero(rows);
  int r = 0;
  const Eigen::Matrix3d i3 = Eigen::Matrix3d::Identity();
  for (const auto& f : factors) {
    if (f.k > last) {
      continue;
    }
    const double w = 1.0 / f.sigma;
    const int xk = 3 * (f.k + 1);
    switch (f.kind) {
      case 0:
        a.block(r, xk, 3, 3) = w * i3;
        a.block(r, 0, 3, 3) = -w * i3;
        break;
      case 1:
        a.block(r, xk, 3, 3) = w * i3;
        break;
      case 2:
        a.block(r, 0, 3, 3) = w * i3;
        break;
      default:
        a.block(r, xk, 3, 3) = w * i3;
        a.block(r, xk - 3, 3, 3) = -w * i3;
        break;
    }
    b.segment(r, 3) = w * f.z;
    r += 3;
  }
  return a.colPivHouseholderQr().solve(b);
}

GraphConfig exact_config() {
  GraphConfig c;
  c.window_size = kWindow;
  c.max_satellites = 4;
  c.max_frequencies = 1;
  c.max_blocks_per_state = 2;
  c.max_iterations = 50;
  c.max_solver_time_s = 10.0;
  c.function_tolerance = 1e-16;
  c.gradient_tolerance = 1e-16;
  c.parameter_tolerance = 1e-16;
  c.initial_trust_region_radius = 1e16;  // Gauss-Newton in effect
  return c;
}

SqrtInformation isotropic(double sigma, int n) {
  SqrtInformation w = SqrtInformation::Zero();
  w.topLeftCorner(n, n).setIdentity();
  w.topLeftCorner(n, n) /= sigma;
  return w;
}

// Adds measurement f of epoch k (x: the epoch's block, c: the offset, x_prev:
// the previous epoch's block) to g; returns the residual's id and its factor.
Result<ResidualId> add_linear_factor(Graph& g, FactorPool<PseudoMeasurementFactor>& absolutes,
                                     FactorPool<BetweenFactor>& betweens, const LinearFactor& f,
                                     BlockId x, BlockId c, BlockId x_prev,
                                     ceres::CostFunction** factor) {
  const std::vector<double> z = {f.z.x(), f.z.y(), f.z.z()};
  if (f.kind == 1 || f.kind == 2) {
    auto* p = absolutes.acquire();
    if (p == nullptr)
      return make_error(Errc::kOverflow, "absolute factors exhausted");
    GICI_RETURN_IF_ERROR(p->set(BlockKind::kVector, 3, z, isotropic(f.sigma, 3)));
    *factor = p;
    const BlockId target = f.kind == 1 ? x : c;
    return g.add_residual(p, nullptr, {&target, 1}, &absolutes);
  }
  auto* b = betweens.acquire();
  if (b == nullptr)
    return make_error(Errc::kOverflow, "between factors exhausted");
  GICI_RETURN_IF_ERROR(b->set(BlockKind::kVector, 3, z, isotropic(f.sigma, 3)));
  *factor = b;
  const BlockId pair[2] = {f.kind == 0 ? c : x_prev, x};
  return g.add_residual(b, nullptr, pair, &betweens);
}

TEST(GraphMarginalization, GivenLinearRandomWalkWhenWindowSlidesThenEveryEpochEqualsFullBatch) {
  std::mt19937 rng(2024);
  const auto factors = make_linear_factors(rng);
  auto created = Graph::create(exact_config());
  ASSERT_TRUE(created.ok()) << created.error().message();
  Graph& g = **created;
  FactorPool<PseudoMeasurementFactor> absolutes(64);
  FactorPool<BetweenFactor> betweens(128);

  const std::vector<double> zero = {0.0, 0.0, 0.0};
  auto c_block = g.add_block({}, BlockKind::kVector, zero);
  ASSERT_TRUE(c_block.ok());
  std::vector<BlockId> x_blocks(kEpochs);
  double worst_relative = 0.0;
  std::size_t next_factor = 0;
  for (int k = 0; k < kEpochs; ++k) {
    if (g.full()) {
      ASSERT_TRUE(g.marginalize_oldest().ok());
    }
    auto s = g.append_state(BoardTime::from_ns(k * kStepNs));
    ASSERT_TRUE(s.ok()) << s.error().message();
    auto x = g.add_block(*s, BlockKind::kVector, zero);
    ASSERT_TRUE(x.ok());
    x_blocks[static_cast<std::size_t>(k)] = *x;
    for (; next_factor < factors.size() && factors[next_factor].k == k; ++next_factor) {
      const BlockId prev = k > 0 ? x_blocks[static_cast<std::size_t>(k - 1)] : BlockId{};
      ceres::CostFunction* factor = nullptr;
      const Result<ResidualId> added = add_linear_factor(
          g, absolutes, betweens, factors[next_factor], *x, *c_block, prev, &factor);
      ASSERT_TRUE(added.ok()) << added.error().message();
    }
    const auto report = g.solve();
    ASSERT_EQ(report.stop, SolveStop::kConverged) << "epoch " << k;
    const Eigen::VectorXd batch = solve_batch(factors, k);
    // Every state in the window and the offset c.
    for (int i = 0; i < g.num_states(); ++i) {
      const auto t = g.state_time(g.state_at(i));
      ASSERT_TRUE(t.ok());
      const int epoch = static_cast<int>(t->ns() / kStepNs);
      const double* v = g.values(g.state_blocks(g.state_at(i))[0]);
      const Eigen::Vector3d window(v[0], v[1], v[2]);
      const Eigen::Vector3d truth = batch.segment(3 * (epoch + 1), 3);
      const double rel = (window - truth).norm() / std::max(1.0, truth.norm());
      worst_relative = std::max(worst_relative, rel);
      EXPECT_LT(rel, 1e-9) << "epoch " << k << " state " << epoch;
    }
    const double* c = g.values(*c_block);
    const Eigen::Vector3d c_window(c[0], c[1], c[2]);
    EXPECT_LT((c_window - batch.head<3>()).norm() / std::max(1.0, batch.head<3>().norm()), 1e-9)
        << "epoch " << k;
  }
  EXPECT_EQ(g.counters().marginalizations, static_cast<std::uint64_t>(kEpochs - kWindow));
  EXPECT_EQ(g.num_priors(), 1);
  EXPECT_EQ(g.num_states(), kWindow);
  std::printf("window vs batch, worst relative difference over %d epochs: %.3g\n", kEpochs,
              worst_relative);
}

// Any chosen state or block: marginalising a middle state, then the oldest,
// then the stateless offset c leaves the other states at the batch solution.
TEST(GraphMarginalization,
     GivenLinearChainWhenMarginalisingMiddleStateAndStatelessBlockThenBatchKept) {
  std::mt19937 rng(7);
  const auto factors = make_linear_factors(rng);
  constexpr int kLast = 9;
  auto created = Graph::create(exact_config());
  ASSERT_TRUE(created.ok());
  Graph& g = **created;
  FactorPool<PseudoMeasurementFactor> absolutes(64);
  FactorPool<BetweenFactor> betweens(128);
  const std::vector<double> zero = {0.0, 0.0, 0.0};
  const BlockId c_block = g.add_block({}, BlockKind::kVector, zero).value();
  std::vector<BlockId> x(kLast + 1);
  std::vector<StateId> states(kLast + 1);
  for (int k = 0; k <= kLast; ++k) {
    states[static_cast<std::size_t>(k)] = g.append_state(BoardTime::from_ns(k * kStepNs)).value();
    x[static_cast<std::size_t>(k)] =
        g.add_block(states[static_cast<std::size_t>(k)], BlockKind::kVector, zero).value();
  }
  for (const auto& f : factors) {
    if (f.k > kLast) {
      continue;
    }
    const std::vector<double> z = {f.z.x(), f.z.y(), f.z.z()};
    const BlockId xk = x[static_cast<std::size_t>(f.k)];
    if (f.kind == 1 || f.kind == 2) {
      auto* p = absolutes.acquire();
      ASSERT_TRUE(p->set(BlockKind::kVector, 3, z, isotropic(f.sigma, 3)).ok());
      const BlockId target = f.kind == 1 ? xk : c_block;
      ASSERT_TRUE(g.add_residual(p, nullptr, {&target, 1}, &absolutes).ok());
    } else {
      auto* b = betweens.acquire();
      ASSERT_TRUE(b->set(BlockKind::kVector, 3, z, isotropic(f.sigma, 3)).ok());
      const BlockId pair[2] = {f.kind == 0 ? c_block : x[static_cast<std::size_t>(f.k - 1)], xk};
      ASSERT_TRUE(g.add_residual(b, nullptr, pair, &betweens).ok());
    }
  }
  ASSERT_EQ(g.solve().stop, SolveStop::kConverged);
  ASSERT_TRUE(g.marginalize_state(states[5]).ok());
  ASSERT_TRUE(g.marginalize_state(states[0]).ok());
  ASSERT_TRUE(g.marginalize_blocks({&c_block, 1}).ok());
  EXPECT_FALSE(g.alive(c_block));
  EXPECT_EQ(g.num_states(), kLast - 1);
  EXPECT_GE(g.num_priors(), 1);
  // Move the estimate away, then solve again from there.
  for (int k = 1; k <= kLast; ++k) {
    if (k != 5) {
      g.values(x[static_cast<std::size_t>(k)])[0] += 3.0;
    }
  }
  ASSERT_EQ(g.solve().stop, SolveStop::kConverged);
  const Eigen::VectorXd batch = solve_batch(factors, kLast);
  for (int k = 1; k <= kLast; ++k) {
    if (k == 5) {
      continue;
    }
    const double* v = g.values(x[static_cast<std::size_t>(k)]);
    const Eigen::Vector3d truth = batch.segment(3 * (k + 1), 3);
    EXPECT_LT((Eigen::Vector3d(v[0], v[1], v[2]) - truth).norm() / truth.norm(), 1e-9) << k;
  }
}

// Nonlinear: attitude random walk on the quaternion manifold with attitude
// measurements and relative rotations. The window keeps the linearisation of
// its prior fixed, so it is close to (not equal to) the batch.
TEST(GraphMarginalization, GivenRotationRandomWalkWhenWindowSlidesThenCloseToBatch) {
  std::mt19937 rng(99);
  std::normal_distribution<double> n(0.0, 1.0);
  const double step_sigma = 0.05;  // rad
  const double meas_sigma = 0.02;  // rad
  std::vector<std::vector<double>> truth;
  std::vector<std::vector<double>> measured;
  std::vector<std::vector<double>> deltas;  // q_k = d_k * q_{k-1}
  truth.push_back(quaternion_from_rotation_vector(0.3, -0.5, 1.2));
  for (int k = 0; k < kEpochs; ++k) {
    if (k > 0) {
      const double tangent[3] = {0.5 * step_sigma * n(rng), 0.5 * step_sigma * n(rng),
                                 0.5 * step_sigma * n(rng)};
      std::vector<double> q(4);
      block_plus(BlockKind::kQuaternion, 4, truth.back().data(), tangent, q.data());
      const auto d =
          quaternion_from_rotation_vector(0.02, -0.01, 0.03);  // "odometry" bias-free part
      std::vector<double> qd(4);
      quaternion_product(d.data(), q.data(), qd.data());
      deltas.push_back(d);
      truth.push_back(qd);
    }
    const double noise[3] = {0.5 * meas_sigma * n(rng), 0.5 * meas_sigma * n(rng),
                             0.5 * meas_sigma * n(rng)};
    std::vector<double> z(4);
    block_plus(BlockKind::kQuaternion, 4, truth[static_cast<std::size_t>(k)].data(), noise,
               z.data());
    measured.push_back(z);
  }
  // Half-angle tangents: sigma in tangent units is half the angle sigma.
  const auto w_meas = isotropic(0.5 * meas_sigma, 3);
  const auto w_step = isotropic(0.5 * step_sigma, 3);

  auto config = exact_config();
  config.max_blocks_per_state = 1;
  auto window_graph = Graph::create(config);
  config.window_size = kEpochs;
  auto batch_graph = Graph::create(config);
  ASSERT_TRUE(window_graph.ok() && batch_graph.ok());
  Graph& w = **window_graph;
  Graph& b = **batch_graph;
  FactorPool<PseudoMeasurementFactor> absolutes(2 * kEpochs);
  FactorPool<BetweenFactor> betweens(2 * kEpochs);
  std::vector<BlockId> wq(kEpochs), bq(kEpochs);
  double worst = 0.0;
  for (int k = 0; k < kEpochs; ++k) {
    if (w.full()) {
      ASSERT_TRUE(w.marginalize_oldest().ok());
    }
    const auto t = BoardTime::from_ns(k * kStepNs);
    // Start each new state from the measurement.
    const auto& z = measured[static_cast<std::size_t>(k)];
    for (Graph* g : {&w, &b}) {
      auto s = g->append_state(t);
      ASSERT_TRUE(s.ok());
      auto q = g->add_block(*s, BlockKind::kQuaternion, z);
      ASSERT_TRUE(q.ok());
      (g == &w ? wq : bq)[static_cast<std::size_t>(k)] = *q;
      auto* p = absolutes.acquire();
      ASSERT_TRUE(p->set(BlockKind::kQuaternion, 4, z, w_meas).ok());
      ASSERT_TRUE(g->add_residual(p, nullptr, {&*q, 1}, &absolutes).ok());
      if (k > 0) {
        auto* f = betweens.acquire();
        ASSERT_TRUE(
            f->set(BlockKind::kQuaternion, 4, deltas[static_cast<std::size_t>(k - 1)], w_step)
                .ok());
        const BlockId pair[2] = {(g == &w ? wq : bq)[static_cast<std::size_t>(k - 1)], *q};
        ASSERT_TRUE(g->add_residual(f, nullptr, pair, &betweens).ok());
      }
    }
    ASSERT_NE(w.solve().stop, SolveStop::kFailed);
    ASSERT_NE(b.solve().stop, SolveStop::kFailed);
    for (int i = 0; i < w.num_states(); ++i) {
      const int epoch = k - w.num_states() + 1 + i;
      const double* qw = w.values(w.state_blocks(w.state_at(i))[0]);
      const double* qb = b.values(bq[static_cast<std::size_t>(epoch)]);
      double d[3];
      block_minus(BlockKind::kQuaternion, 4, qw, qb, d);
      const double angle = 2.0 * Eigen::Map<const Eigen::Vector3d>(d).norm();
      worst = std::max(worst, angle);
    }
  }
  std::printf("rotation window vs batch, worst angle difference: %.3g rad (noise %.3g rad)\n",
              worst, meas_sigma);
  // Linearisation error of a fixed prior: second order in the estimate's
  // correction after marginalisation (a fraction of the noise squared).
  EXPECT_LT(worst, 1e-6);
  EXPECT_EQ(w.counters().marginalizations, static_cast<std::uint64_t>(kEpochs - kWindow));
}

// Translation (translate_blocks): the linear random walk above, window slid
// to the end (priors on the oldest state and c). Moving every position block
// x_k by d, together with the measurements that see x_k absolutely (x_k = z,
// x_k - c = z: z += d), leaves every residual, priors included, as it was:
// the cost is unchanged and the solution is the old one moved by d, which a
// solve confirms without a step. c (not moved) keeps its value.
TEST(GraphMarginalization,
     GivenASlidWindowWhenAllPositionsAndTheirMeasurementsMoveThenTheCostIsUnchanged) {
  std::mt19937 rng(7);
  const auto factors = make_linear_factors(rng);
  // The graph's default tolerances (exact_config's 1e-16 make Ceres iterate
  // on rounding noise, so an iteration count would say nothing there).
  GraphConfig config = exact_config();
  const GraphConfig defaults;
  config.function_tolerance = defaults.function_tolerance;
  config.gradient_tolerance = defaults.gradient_tolerance;
  config.parameter_tolerance = defaults.parameter_tolerance;
  auto created = Graph::create(config);
  ASSERT_TRUE(created.ok()) << created.error().message();
  Graph& g = **created;
  FactorPool<PseudoMeasurementFactor> absolutes(64);
  FactorPool<BetweenFactor> betweens(128);
  struct Placed {
    ceres::CostFunction* factor;
    LinearFactor f;
  };
  std::vector<Placed> placed;
  const std::vector<double> zero = {0.0, 0.0, 0.0};
  auto c_block = g.add_block({}, BlockKind::kVector, zero);
  ASSERT_TRUE(c_block.ok());
  std::vector<BlockId> x_blocks(kEpochs);
  std::size_t next_factor = 0;
  for (int k = 0; k < kEpochs; ++k) {
    if (g.full()) {
      ASSERT_TRUE(g.marginalize_oldest().ok());
    }
    auto s = g.append_state(BoardTime::from_ns(k * kStepNs));
    ASSERT_TRUE(s.ok());
    auto x = g.add_block(*s, BlockKind::kVector, zero);
    ASSERT_TRUE(x.ok());
    x_blocks[static_cast<std::size_t>(k)] = *x;
    for (; next_factor < factors.size() && factors[next_factor].k == k; ++next_factor) {
      const BlockId prev = k > 0 ? x_blocks[static_cast<std::size_t>(k - 1)] : BlockId{};
      ceres::CostFunction* factor = nullptr;
      const Result<ResidualId> added = add_linear_factor(
          g, absolutes, betweens, factors[next_factor], *x, *c_block, prev, &factor);
      ASSERT_TRUE(added.ok()) << added.error().message();
      placed.push_back({factor, factors[next_factor]});
    }
    ASSERT_EQ(g.solve().stop, SolveStop::kConverged) << "epoch " << k;
  }
  ASSERT_EQ(g.num_priors(), 1);
  auto total_cost = [&] {
    double cost = 0.0;
    EXPECT_TRUE(
        g.problem().Evaluate(ceres::Problem::EvaluateOptions(), &cost, nullptr, nullptr, nullptr));
    return cost;
  };
  const double before = total_cost();
  std::vector<BlockId> positions;
  std::vector<Eigen::Vector3d> solved;
  for (int i = 0; i < g.num_states(); ++i) {
    const BlockId b = g.state_blocks(g.state_at(i))[0];
    positions.push_back(b);
    solved.emplace_back(Eigen::Map<const Eigen::Vector3d>(g.values(b)));
  }
  const Eigen::Vector3d c_before = Eigen::Map<const Eigen::Vector3d>(g.values(*c_block));
  const int oldest = static_cast<int>(g.state_time(g.state_at(0))->ns() / kStepNs);

  const Eigen::Vector3d d(12.5, -7.25, 3.0);
  ASSERT_TRUE(g.translate_blocks(positions, d).ok());
  for (const Placed& p : placed) {
    if ((p.f.kind != 0 && p.f.kind != 1) || p.f.k < oldest)
      continue;  // not seeing x absolutely, or marginalised
    const Eigen::Vector3d z = p.f.z + d;
    const std::vector<double> zv = {z.x(), z.y(), z.z()};
    if (p.f.kind == 1) {
      ASSERT_TRUE(static_cast<PseudoMeasurementFactor*>(p.factor)
                      ->set(BlockKind::kVector, 3, zv, isotropic(p.f.sigma, 3))
                      .ok());
    } else {
      ASSERT_TRUE(static_cast<BetweenFactor*>(p.factor)
                      ->set(BlockKind::kVector, 3, zv, isotropic(p.f.sigma, 3))
                      .ok());
    }
  }
  const double after = total_cost();
  EXPECT_GT(before, 1.0);
  EXPECT_NEAR(after, before, 1e-9 * before);
  const SolveReport report = g.solve();
  EXPECT_EQ(report.stop, SolveStop::kConverged);
  EXPECT_LE(report.iterations, 1);
  for (std::size_t i = 0; i < positions.size(); ++i) {
    const Eigen::Vector3d x = Eigen::Map<const Eigen::Vector3d>(g.values(positions[i]));
    EXPECT_LT((x - (solved[i] + d)).norm(), 1e-9) << "state " << i;
  }
  EXPECT_LT((Eigen::Map<const Eigen::Vector3d>(g.values(*c_block)) - c_before).norm(), 1e-9);
  std::printf(
      "translation by %.2f m: cost %.9g before, %.9g after; solve after it: %d iterations\n",
      d.norm(), before, after, report.iterations);
}

TEST(GraphMarginalization, GivenABlockThatIsNotAPositionWhenTranslatedThenNothingMoves) {
  auto created = Graph::create(exact_config());
  ASSERT_TRUE(created.ok());
  Graph& g = **created;
  auto s = g.append_state(BoardTime::from_ns(0));
  ASSERT_TRUE(s.ok());
  const std::vector<double> p = {1.0, 2.0, 3.0};
  const std::vector<double> q = {1.0, 0.0, 0.0, 0.0};
  auto bp = g.add_block(*s, BlockKind::kVector, p);
  auto bq = g.add_block(*s, BlockKind::kQuaternion, q);
  ASSERT_TRUE(bp.ok() && bq.ok());
  const BlockId both[2] = {*bp, *bq};
  const Status st = g.translate_blocks(both, Eigen::Vector3d(1.0, 1.0, 1.0));
  ASSERT_FALSE(st.ok());
  EXPECT_NE(st.error().message().find("not a 3-value vector block"), std::string::npos)
      << st.error().message();
  EXPECT_EQ(g.values(*bp)[0], 1.0) << "nothing moved";
  ASSERT_TRUE(g.remove_block(*bp).ok());
  const BlockId gone[1] = {*bp};
  EXPECT_FALSE(g.translate_blocks(gone, Eigen::Vector3d(1.0, 1.0, 1.0)).ok());
}

}  // namespace
}  // namespace gici::graph
