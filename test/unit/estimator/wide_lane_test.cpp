// The pieces of the three-frequency cascade (wide_lane.hpp): the lane
// transform is integer and unimodular and maps back exactly; the conditional
// update equals the information-form answer and is the same done at once or
// stage by stage; on a simulated geometry-free three-frequency problem
// (GPS L1/L2/L5, one epoch) rounding the extra-wide lane, then the wide
// lane, then L1, each conditioned on the previous, is integer bootstrapping:
// its empirical success rate matches the closed form, where rounding L1 from
// the float directly almost never succeeds.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <random>
#include <vector>

#include "gici/core/alloc_counter.hpp"
#include "gici/core/constants.hpp"
#include "gici/estimator/gnss/wide_lane.hpp"

namespace gici::gnss {
namespace {

using RowMat = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

Eigen::Matrix3d lane_matrix(const std::array<LaneRow, kLaneSlots>& rows, int n) {
  Eigen::Matrix3d t = Eigen::Matrix3d::Zero();
  for (int r = 0; r < n; ++r)
    for (int f = 0; f < kLaneSlots; ++f)
      t(r, f) = rows[static_cast<std::size_t>(r)].coef[static_cast<std::size_t>(f)];
  return t;
}

TEST(LaneTransform, GivenEachSlotPatternThenTheRowsAreUnimodularAndMapBackExactly) {
  std::mt19937_64 rng(7);
  std::uniform_int_distribution<int> amb(-100000, 100000);
  for (int mask = 0; mask < 8; ++mask) {
    const std::array<bool, kLaneSlots> has{(mask & 1) != 0, (mask & 2) != 0, (mask & 4) != 0};
    std::array<LaneRow, kLaneSlots> rows{};
    const int n = lane_rows(has, rows);
    const int present = has[0] + has[1] + has[2];
    if (!has[0]) {
      EXPECT_EQ(n, 0) << mask;
      continue;
    }
    ASSERT_EQ(n, present) << mask;
    // The sub-matrix on the present slots is square with |det| = 1.
    const Eigen::Matrix3d t = lane_matrix(rows, n);
    Eigen::MatrixXd sub(n, n);
    int c = 0;
    for (int f = 0; f < kLaneSlots; ++f) {
      if (!has[static_cast<std::size_t>(f)])
        continue;
      for (int r = 0; r < n; ++r)
        sub(r, c) = t(r, f);
      ++c;
    }
    EXPECT_NEAR(std::abs(sub.determinant()), 1.0, 1e-12) << mask;
    if (has[1] && has[2]) {
      EXPECT_EQ(rows[0].kind, LaneKind::kExtraWide);
      EXPECT_EQ(rows[0].coef, (std::array<int, 3>{0, 1, -1}));
    }
    EXPECT_EQ(rows[static_cast<std::size_t>(n - 1)].kind, LaneKind::kNarrow);
    for (int trial = 0; trial < 50; ++trial) {
      std::array<double, kLaneSlots> a{};
      for (int f = 0; f < kLaneSlots; ++f)
        a[static_cast<std::size_t>(f)] = has[static_cast<std::size_t>(f)] ? amb(rng) : 0.0;
      std::array<double, kLaneSlots> lanes{};
      for (int r = 0; r < n; ++r)
        for (int f = 0; f < kLaneSlots; ++f)
          lanes[static_cast<std::size_t>(r)] += t(r, f) * a[static_cast<std::size_t>(f)];
      std::array<bool, kLaneSlots> known{true, true, true};
      std::array<double, kLaneSlots> back{};
      std::array<bool, kLaneSlots> back_known{};
      lanes_to_slots(has, rows, n, lanes, known, back, back_known);
      for (int f = 0; f < kLaneSlots; ++f) {
        const auto fs = static_cast<std::size_t>(f);
        EXPECT_EQ(back_known[fs], has[fs]) << mask << " slot " << f;
        if (has[fs]) {
          EXPECT_EQ(back[fs], a[fs]) << mask << " slot " << f;
        }
      }
    }
  }
}

TEST(LaneTransform, GivenTheFirstFrequencyUnfixedThenNoSlotIsKnown) {
  std::array<LaneRow, kLaneSlots> rows{};
  const std::array<bool, kLaneSlots> has{true, true, true};
  const int n = lane_rows(has, rows);
  ASSERT_EQ(n, 3);
  std::array<double, kLaneSlots> back{};
  std::array<bool, kLaneSlots> known_out{};
  // EWL and WL fixed, N1 not: no slot integer follows.
  lanes_to_slots(has, rows, n, {3.0, -2.0, 0.0}, {true, true, false}, back, known_out);
  EXPECT_FALSE(known_out[0] || known_out[1] || known_out[2]);
  // N1 and WL fixed, EWL not: slots 0 and 1 only.
  lanes_to_slots(has, rows, n, {3.0, -2.0, 10.0}, {false, true, true}, back, known_out);
  EXPECT_TRUE(known_out[0] && known_out[1]);
  EXPECT_FALSE(known_out[2]);
  EXPECT_EQ(back[0], 10.0);
  EXPECT_EQ(back[1], 12.0);
}

RowMat random_spd(int n, std::mt19937_64& rng) {
  std::normal_distribution<double> g(0.0, 1.0);
  Eigen::MatrixXd a(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      a(i, j) = g(rng);
  Eigen::MatrixXd p = a * a.transpose() + 0.5 * Eigen::MatrixXd::Identity(n, n);
  return p;
}

TEST(GaussianConditionerTest, GivenARandomGaussianThenTheUpdateEqualsTheInformationForm) {
  std::mt19937_64 rng(11);
  std::normal_distribution<double> g(0.0, 1.0);
  GaussianConditioner conditioner;
  for (int trial = 0; trial < 100; ++trial) {
    const int n = 3 + trial % 12;
    const int s = 1 + trial % (n - 1);
    const RowMat p = random_spd(n, rng);
    Eigen::VectorXd x(n);
    for (int i = 0; i < n; ++i)
      x(i) = g(rng);
    // Fixed set: every other entry from the end.
    std::vector<int> idx;
    std::vector<double> val;
    for (int i = n - 1; static_cast<int>(idx.size()) < s; i -= 1) {
      idx.push_back(i);
      val.push_back(std::round(x(i) + g(rng)));
    }
    std::vector<bool> is_fixed(static_cast<std::size_t>(n), false);
    for (int i : idx)
      is_fixed[static_cast<std::size_t>(i)] = true;
    // Information form: Lambda = P^-1; x_A | x_B = mu_A - Lambda_AA^-1 Lambda_AB (x_B - mu_B),
    // covariance Lambda_AA^-1.
    const Eigen::MatrixXd lambda = Eigen::MatrixXd(p).inverse();
    std::vector<int> free_idx;
    for (int i = 0; i < n; ++i)
      if (!is_fixed[static_cast<std::size_t>(i)])
        free_idx.push_back(i);
    const int a = static_cast<int>(free_idx.size());
    Eigen::MatrixXd laa(a, a), lab(a, s);
    Eigen::VectorXd db(s);
    for (int i = 0; i < a; ++i) {
      for (int j = 0; j < a; ++j)
        laa(i, j) =
            lambda(free_idx[static_cast<std::size_t>(i)], free_idx[static_cast<std::size_t>(j)]);
      for (int j = 0; j < s; ++j)
        lab(i, j) = lambda(free_idx[static_cast<std::size_t>(i)], idx[static_cast<std::size_t>(j)]);
    }
    for (int j = 0; j < s; ++j)
      db(j) = val[static_cast<std::size_t>(j)] - x(idx[static_cast<std::size_t>(j)]);
    const Eigen::MatrixXd cov_a = laa.inverse();
    const Eigen::VectorXd mean_a = [&] {
      Eigen::VectorXd m(a);
      for (int i = 0; i < a; ++i)
        m(i) = x(free_idx[static_cast<std::size_t>(i)]);
      return Eigen::VectorXd(m - cov_a * lab * db);  // db = x_B - mu_B
    }();

    std::vector<double> xv(x.data(), x.data() + n);
    std::vector<double> pv(p.data(), p.data() + n * n);
    ASSERT_TRUE(conditioner.condition(xv, pv, n, idx, val).ok());
    for (int i = 0; i < a; ++i) {
      const int fi = free_idx[static_cast<std::size_t>(i)];
      EXPECT_NEAR(xv[static_cast<std::size_t>(fi)], mean_a(i), 1e-8 * (1.0 + std::abs(mean_a(i))));
      for (int j = 0; j < a; ++j) {
        const int fj = free_idx[static_cast<std::size_t>(j)];
        EXPECT_NEAR(pv[static_cast<std::size_t>(fi * n + fj)], cov_a(i, j), 1e-8);
      }
    }
    for (int j = 0; j < s; ++j) {
      const int fj = idx[static_cast<std::size_t>(j)];
      EXPECT_EQ(xv[static_cast<std::size_t>(fj)], val[static_cast<std::size_t>(j)]);
      for (int k = 0; k < n; ++k) {
        EXPECT_EQ(pv[static_cast<std::size_t>(fj * n + k)], 0.0);
        EXPECT_EQ(pv[static_cast<std::size_t>(k * n + fj)], 0.0);
      }
    }
  }
}

TEST(GaussianConditionerTest, GivenStagesThenConditioningInTurnEqualsConditioningAtOnce) {
  std::mt19937_64 rng(12);
  std::normal_distribution<double> g(0.0, 1.0);
  GaussianConditioner conditioner;
  const int n = 12;
  const RowMat p = random_spd(n, rng);
  std::vector<double> x(n);
  for (double& v : x)
    v = g(rng);
  const std::vector<int> stage1{9, 10, 11}, stage2{5, 6}, all{9, 10, 11, 5, 6};
  const std::vector<double> v1{1.0, -2.0, 0.0}, v2{3.0, 1.0}, vall{1.0, -2.0, 0.0, 3.0, 1.0};
  std::vector<double> xa = x, pa(p.data(), p.data() + n * n);
  std::vector<double> xb = x, pb = pa;
  ASSERT_TRUE(conditioner.condition(xa, pa, n, stage1, v1).ok());
  ASSERT_TRUE(conditioner.condition(xa, pa, n, stage2, v2).ok());
  ASSERT_TRUE(conditioner.condition(xb, pb, n, all, vall).ok());
  for (int i = 0; i < n; ++i) {
    EXPECT_NEAR(xa[static_cast<std::size_t>(i)], xb[static_cast<std::size_t>(i)], 1e-9);
    for (int j = 0; j < n; ++j)
      EXPECT_NEAR(pa[static_cast<std::size_t>(i * n + j)], pb[static_cast<std::size_t>(i * n + j)],
                  1e-9);
  }
}

TEST(GaussianConditionerTest, GivenBadArgumentsThenErrorsNotCrashes) {
  GaussianConditioner conditioner;
  std::vector<double> x{1.0, 2.0}, p{1.0, 0.0, 0.0, 1.0};
  const std::vector<int> dup{0, 0}, out{2}, one{1};
  const std::vector<double> v2{0.0, 0.0}, v1{0.0};
  EXPECT_FALSE(conditioner.condition(x, p, 0, one, v1).ok());
  EXPECT_FALSE(conditioner.condition(x, p, 2, dup, v2).ok());
  EXPECT_FALSE(conditioner.condition(x, p, 2, out, v1).ok());
  EXPECT_FALSE(conditioner.condition(x, p, 3, one, v1).ok());  // buffers too short
  EXPECT_FALSE(conditioner.condition(x, p, 2, {}, {}).ok());
  std::vector<double> singular{1.0, 0.0, 0.0, 0.0};
  EXPECT_FALSE(conditioner.condition(x, singular, 2, one, v1).ok());
}

TEST(GaussianConditionerTest, GivenACascadeSizedProblemThenNoHeapAllocation) {
  ASSERT_TRUE(alloc::hook_installed());
  std::mt19937_64 rng(13);
  // The largest problem the cascade can hand it: every lane of 64 DDs, 64 fixed at once.
  const int n = kMaxCascadeDim;
  const RowMat p0 = random_spd(n, rng);
  std::vector<double> x(n, 0.3), p(p0.data(), p0.data() + n * n);
  std::vector<int> idx;
  std::vector<double> val;
  for (int i = n - kMaxAmbiguities; i < n; ++i) {
    idx.push_back(i);
    val.push_back(0.0);
  }
  auto conditioner = std::make_unique<GaussianConditioner>();
  alloc::Mark mark;
  const Status s = conditioner->condition(x, p, n, idx, val);
  EXPECT_EQ(mark.thread_allocations(), 0U);
  EXPECT_TRUE(s.ok());
}

// One epoch, geometry-free, per satellite: code P_f = rho + e (1.2 m) and
// phase L_f = rho + lambda_f a_f + e (6 mm) on GPS L1, L2, L5, unknowns
// [rho, a_0, a_1, a_2]. Least squares gives the float and its covariance;
// the lanes are rounded stage by stage with the conditional update between.
TEST(CascadeBootstrapping, GivenAGeometryFreeThreeFrequencyEpochThenTheCascadeSucceedsAsPredicted) {
  constexpr int kSats = 6;
  constexpr int kDraws = 2000;
  const double lambda[3] = {kSpeedOfLight_m_s / 1575.42e6, kSpeedOfLight_m_s / 1227.60e6,
                            kSpeedOfLight_m_s / 1176.45e6};
  // Noisy on purpose (a weak code model, a low satellite): the success rate
  // is then well below one and the comparison with the closed form says
  // something.
  const double sigma_code = 1.2, sigma_phase = 0.006;
  // Design per satellite: rows P0 P1 P2 L0 L1 L2, columns rho a0 a1 a2.
  Eigen::Matrix<double, 6, 4> h = Eigen::Matrix<double, 6, 4>::Zero();
  Eigen::Matrix<double, 6, 1> w;
  for (int f = 0; f < 3; ++f) {
    h(f, 0) = 1.0;
    h(3 + f, 0) = 1.0;
    h(3 + f, 1 + f) = lambda[f];
    w(f) = 1.0 / (sigma_code * sigma_code);
    w(3 + f) = 1.0 / (sigma_phase * sigma_phase);
  }
  const Eigen::Matrix4d q_theta = (h.transpose() * w.asDiagonal() * h).inverse();
  // State per satellite: [rho, EWL, WL, N1] = M theta.
  std::array<LaneRow, kLaneSlots> rows{};
  ASSERT_EQ(lane_rows({true, true, true}, rows), 3);
  Eigen::Matrix4d m = Eigen::Matrix4d::Zero();
  m(0, 0) = 1.0;
  m.bottomRightCorner<3, 3>() = lane_matrix(rows, 3);
  const Eigen::Matrix4d q_sat = m * q_theta * m.transpose();
  // Predicted success of bootstrapping in this order: per stage the
  // conditional sigma of the lane (satellites are independent here).
  const auto p_round = [](double sigma) { return std::erf(0.5 / (sigma * std::sqrt(2.0))); };
  const double s_ewl = std::sqrt(q_sat(1, 1));
  const double s_wl = std::sqrt(q_sat(2, 2) - q_sat(2, 1) * q_sat(2, 1) / q_sat(1, 1));
  const Eigen::Matrix2d q12 = q_sat.block<2, 2>(1, 1);
  const Eigen::Vector2d q3 = q_sat.block<1, 2>(3, 1).transpose();
  const double s_n1 = std::sqrt(q_sat(3, 3) - q3.dot(q12.inverse() * q3));
  const double s_n1_float = std::sqrt(q_sat(3, 3));
  const double predicted =
      std::pow(p_round(s_ewl) * p_round(s_wl) * p_round(s_n1), static_cast<double>(kSats));
  const double predicted_direct = std::pow(p_round(s_n1_float), static_cast<double>(kSats));
  std::printf(
      "geometry-free L1/L2/L5: sigma EWL %.3f, WL|EWL %.3f, N1|EWL,WL %.3f, N1 float %.3f cycles; "
      "predicted cascade success %.4f, direct L1 rounding %.2e\n",
      s_ewl, s_wl, s_n1, s_n1_float, predicted, predicted_direct);

  const int dim = 4 * kSats;
  std::mt19937_64 rng(2026);
  std::normal_distribution<double> g(0.0, 1.0);
  std::uniform_int_distribution<int> amb(-5000, 5000);
  GaussianConditioner conditioner;
  int success = 0, direct_success = 0, ewl_ok = 0;
  std::vector<double> x(static_cast<std::size_t>(dim)), p(static_cast<std::size_t>(dim * dim));
  for (int draw = 0; draw < kDraws; ++draw) {
    std::array<std::array<double, 3>, kSats> truth{};
    std::fill(p.begin(), p.end(), 0.0);
    for (int s = 0; s < kSats; ++s) {
      const double rho = 2.2e7 + 1e5 * s;
      Eigen::Matrix<double, 6, 1> z;
      for (int f = 0; f < 3; ++f) {
        truth[static_cast<std::size_t>(s)][static_cast<std::size_t>(f)] = amb(rng);
        z(f) = rho + sigma_code * g(rng);
        z(3 + f) = rho +
                   lambda[f] * truth[static_cast<std::size_t>(s)][static_cast<std::size_t>(f)] +
                   sigma_phase * g(rng);
      }
      const Eigen::Vector4d theta = q_theta * h.transpose() * w.asDiagonal() * z;
      const Eigen::Vector4d state = m * theta;
      for (int i = 0; i < 4; ++i) {
        x[static_cast<std::size_t>(4 * s + i)] = state(i);
        for (int j = 0; j < 4; ++j)
          p[static_cast<std::size_t>((4 * s + i) * dim + 4 * s + j)] = q_sat(i, j);
      }
    }
    bool all_direct = true;
    for (int s = 0; s < kSats; ++s)
      all_direct = all_direct && std::round(x[static_cast<std::size_t>(4 * s + 3)]) ==
                                     truth[static_cast<std::size_t>(s)][0];
    direct_success += all_direct ? 1 : 0;
    // The stages: EWL (entry 1 of each satellite), WL (2), N1 (3).
    for (int stage = 1; stage <= 3; ++stage) {
      std::array<int, kSats> idx{};
      std::array<double, kSats> val{};
      for (int s = 0; s < kSats; ++s) {
        idx[static_cast<std::size_t>(s)] = 4 * s + stage;
        val[static_cast<std::size_t>(s)] = std::round(x[static_cast<std::size_t>(4 * s + stage)]);
      }
      ASSERT_TRUE(conditioner.condition(x, p, dim, idx, val).ok());
    }
    bool all = true, all_ewl = true;
    for (int s = 0; s < kSats; ++s) {
      std::array<double, 3> lanes{x[static_cast<std::size_t>(4 * s + 1)],
                                  x[static_cast<std::size_t>(4 * s + 2)],
                                  x[static_cast<std::size_t>(4 * s + 3)]};
      std::array<double, 3> slot{};
      std::array<bool, 3> known{};
      lanes_to_slots({true, true, true}, rows, 3, lanes, {true, true, true}, slot, known);
      const auto& t = truth[static_cast<std::size_t>(s)];
      all = all && known[0] && known[1] && known[2] && slot[0] == t[0] && slot[1] == t[1] &&
            slot[2] == t[2];
      all_ewl = all_ewl && lanes[0] == t[1] - t[2];
    }
    success += all ? 1 : 0;
    ewl_ok += all_ewl ? 1 : 0;
  }
  const double rate = static_cast<double>(success) / kDraws;
  const double sd = std::sqrt(predicted * (1.0 - predicted) / kDraws);
  std::printf("cascade: %d/%d draws all integers right (EWL %d), direct L1 rounding %d\n", success,
              kDraws, ewl_ok, direct_success);
  EXPECT_NEAR(rate, predicted, 4.0 * sd + 1.0 / kDraws);
  EXPECT_GT(predicted, 0.3);
  EXPECT_LT(predicted, 0.95);
  EXPECT_LT(predicted_direct, 1e-3);
  EXPECT_LE(direct_success, static_cast<int>(kDraws * predicted_direct +
                                             4.0 * std::sqrt(kDraws * predicted_direct) + 1));
  EXPECT_GE(ewl_ok, success);
}

}  // namespace
}  // namespace gici::gnss
