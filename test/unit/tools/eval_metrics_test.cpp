// gici-eval figures: the RTKLIB kamakura reference against itself (all
// errors zero), and solutions built from it with known offsets, gaps, time
// shifts and qualities, whose figures are worked out by hand here.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <vector>

#include "gici/core/geodesy.hpp"
#include "gici/eval/evaluate.hpp"
#include "gici/solution/pos_file.hpp"

namespace {

namespace fs = std::filesystem;
using gici::Duration;
using gici::NavSolution;
using gici::Result;
using gici::SolutionQuality;
using gici::eval::EvalOptions;
using gici::eval::Evaluation;

const fs::path kReference =
    fs::path(GICI_SHARED_DATA_DIR) / "rtk-kamakura" / "reference_rtklib_fwdbwd_fixhold.pos";

std::vector<NavSolution> reference_or_skip() {
  Result<gici::solution::PosFile> f = gici::solution::read_pos_file(kReference.string());
  EXPECT_TRUE(f.ok()) << f.error().message();
  return f.ok() ? f->solutions : std::vector<NavSolution>{};
}

TEST(EvalMetrics, GivenReferenceAgainstItselfThenZeroErrorsAndItsQualityFigures) {
  if (!fs::exists(kReference))
    GTEST_SKIP() << "real data folder " << kReference.parent_path() << " is absent";
  const std::vector<NavSolution> ref = reference_or_skip();
  ASSERT_EQ(ref.size(), 360u);
  EvalOptions o;
  o.reference = ref;
  Result<Evaluation> e = gici::eval::evaluate(ref, o);
  ASSERT_TRUE(e.ok()) << e.error().message();
  EXPECT_EQ(e->solutions, 360u);
  EXPECT_EQ(e->expected_epochs, 360u);
  EXPECT_DOUBLE_EQ(e->interval_s, 1.0);
  EXPECT_DOUBLE_EQ(e->availability, 1.0);
  EXPECT_EQ(e->quality_counts[1], 348u);
  EXPECT_EQ(e->quality_counts[2], 12u);
  EXPECT_DOUBLE_EQ(e->fix_rate, 348.0 / 360.0);
  ASSERT_TRUE(e->time_to_first_fix_s);
  EXPECT_DOUBLE_EQ(*e->time_to_first_fix_s, 0.0);  // the combined solution starts fixed
  EXPECT_EQ(e->matched, 360u);
  EXPECT_EQ(e->unmatched_solutions, 0u);
  EXPECT_EQ(e->reference_without_solution, 0u);
  EXPECT_EQ(e->errors.count, 360u);
  EXPECT_EQ(e->errors.rms_3d_m, 0.0);
  EXPECT_EQ(e->errors.max_3d_m, 0.0);
  EXPECT_EQ(e->errors.mean_enu_m, Eigen::Vector3d::Zero());
  EXPECT_EQ(e->wrong_fixes, 0u);
}

// Solution i: the reference epoch i moved by offset(i) in the local ENU frame.
struct Built {
  std::vector<NavSolution> solutions;
};

TEST(EvalMetrics, GivenKnownOffsetsGapsAndShiftsThenFiguresWorkedOutByHand) {
  if (!fs::exists(kReference))
    GTEST_SKIP() << "real data folder " << kReference.parent_path() << " is absent";
  const std::vector<NavSolution> ref = reference_or_skip();
  ASSERT_EQ(ref.size(), 360u);
  // Epochs 0..99: east error (i+1) cm, north and up 0; quality float for i < 12,
  // fixed after. Epochs 100..359: constant (E, N, U) = (0.03, -0.04, 0.12) m, fixed.
  // Removed: epochs 200..209 (a 10 s gap). Shifted by 2 ms (unmatched): 300..304.
  std::vector<NavSolution> sol;
  for (std::size_t i = 0; i < ref.size(); ++i) {
    if (i >= 200 && i < 210)
      continue;
    NavSolution s = ref[i];
    const gici::Geodetic g = gici::ecef_to_geodetic(ref[i].position_ecef_m);
    const Eigen::Vector3d enu = i < 100 ? Eigen::Vector3d(0.01 * static_cast<double>(i + 1), 0, 0)
                                        : Eigen::Vector3d(0.03, -0.04, 0.12);
    s.position_ecef_m += gici::enu_to_ecef_vector(enu, g);
    s.quality = i < 12 ? SolutionQuality::kFloat : SolutionQuality::kFix;
    if (i >= 300 && i < 305)
      s.time += Duration::from_ms(2);
    sol.push_back(s);
  }
  EvalOptions o;
  o.reference = ref;
  Result<Evaluation> e = gici::eval::evaluate(sol, o);
  ASSERT_TRUE(e.ok()) << e.error().message();
  EXPECT_EQ(e->solutions, 350u);
  EXPECT_EQ(e->expected_epochs, 360u);
  EXPECT_NEAR(e->availability, 350.0 / 360.0, 1e-15);
  EXPECT_EQ(e->quality_counts[2], 12u);
  EXPECT_EQ(e->quality_counts[1], 338u);
  EXPECT_NEAR(e->fix_rate, 338.0 / 350.0, 1e-15);
  EXPECT_DOUBLE_EQ(*e->time_to_first_fix_s, 12.0);
  EXPECT_EQ(e->matched, 345u);
  EXPECT_EQ(e->unmatched_solutions, 5u);
  EXPECT_EQ(e->reference_epochs_in_window, 360u);
  EXPECT_EQ(e->reference_without_solution, 15u);  // the gap and the shifted epochs
  // Error sample: 100 epochs with E = 0.01..1.00, 245 epochs with (0.03, -0.04, 0.12).
  const double n = 345.0;
  const double sum_e = 0.01 * 5050 + 245 * 0.03;
  const double sum_e2 = 1e-4 * 338350 + 245 * 0.03 * 0.03;
  ASSERT_EQ(e->errors.count, 345u);
  EXPECT_NEAR(e->errors.mean_enu_m.x(), sum_e / n, 1e-9);
  EXPECT_NEAR(e->errors.mean_enu_m.y(), 245 * -0.04 / n, 1e-9);
  EXPECT_NEAR(e->errors.mean_enu_m.z(), 245 * 0.12 / n, 1e-9);
  EXPECT_NEAR(e->errors.rms_enu_m.x(), std::sqrt(sum_e2 / n), 1e-9);
  EXPECT_NEAR(e->errors.rms_h_m, std::sqrt((sum_e2 + 245 * 0.0016) / n), 1e-9);
  EXPECT_NEAR(e->errors.rms_v_m, std::sqrt(245 * 0.0144 / n), 1e-9);
  EXPECT_NEAR(e->errors.rms_3d_m, std::sqrt((sum_e2 + 245 * (0.0016 + 0.0144)) / n), 1e-9);
  EXPECT_NEAR(e->errors.max_h_m, 1.0, 1e-9);
  EXPECT_NEAR(e->errors.max_v_m, 0.12, 1e-9);
  EXPECT_NEAR(e->errors.max_3d_m, 1.0, 1e-9);
  // Nearest rank 95 %: rank ceil(0.95 * 345) = 328 of the sorted sample. Horizontal:
  // 245 values 0.05 and E values 0.01..1.00 -> sorted: 0.01..0.04 (4), 0.05 x 246
  // (245 + the E = 0.05 epoch), 0.06.. -> rank 328 is E = 0.06 + (328 - 251) * 0.01 = 0.83.
  EXPECT_NEAR(e->errors.p95_h_m, 0.83, 1e-9);
  EXPECT_NEAR(e->errors.p95_v_m, 0.12, 1e-9);
  // 3D: 245 values 0.13 (|(0.03,-0.04,0.12)| = 0.13) and E values: 0.01..0.13 (13 values,
  // with 0.13 tied), so 258 values <= 0.13; rank 328 -> 0.13 + (328 - 258) * 0.01 = 0.83.
  EXPECT_NEAR(e->errors.p95_3d_m, 0.83, 1e-9);
  // Wrong fixes: fixed epochs with 3D error > 0.2 m: i = 20..99 (E = 0.21..1.00).
  EXPECT_EQ(e->wrong_fixes, 80u);

  // Quality filter (fixed only): the 12 float epochs leave the error sample.
  o.quality_filter = {SolutionQuality::kFix};
  e = gici::eval::evaluate(sol, o);
  ASSERT_TRUE(e.ok());
  EXPECT_EQ(e->errors.count, 333u);
  EXPECT_EQ(e->filtered_out, 12u);
  EXPECT_NEAR(e->errors.mean_enu_m.x(), (sum_e - 0.01 * 78) / 333.0, 1e-9);
  EXPECT_EQ(e->wrong_fixes, 80u);
  EXPECT_EQ(e->solutions, 350u);  // availability figures count every solution

  // Skip the first 100 s: only the constant offset remains (245 matched epochs).
  o.quality_filter.clear();
  o.skip_first = Duration::from_whole_seconds(100);
  e = gici::eval::evaluate(sol, o);
  ASSERT_TRUE(e.ok());
  EXPECT_EQ(e->skipped, 100u);
  EXPECT_EQ(e->solutions, 250u);
  EXPECT_EQ(e->expected_epochs, 260u);
  EXPECT_DOUBLE_EQ(*e->time_to_first_fix_s, 0.0);
  EXPECT_EQ(e->errors.count, 245u);
  EXPECT_NEAR(e->errors.rms_3d_m, 0.13, 1e-9);
  EXPECT_NEAR(e->errors.p95_h_m, 0.05, 1e-9);
  EXPECT_NEAR(e->errors.mean_enu_m.y(), -0.04, 1e-9);
  EXPECT_EQ(e->wrong_fixes, 0u);
}

TEST(EvalMetrics, GivenStaticTruthThenErrorsInEnuAtTheTruthPoint) {
  const gici::Geodetic truth_geo{0.61685, 2.43551, 46.5};
  const Eigen::Vector3d truth = gici::geodetic_to_ecef(truth_geo);
  std::vector<NavSolution> sol;
  for (int i = 0; i < 4; ++i) {
    NavSolution s;
    s.time = gici::GpsTime::from_week_tow(2176, 282600.0 + 30.0 * i);
    s.quality = SolutionQuality::kSingle;
    s.position_ecef_m = truth + gici::enu_to_ecef_vector(Eigen::Vector3d(i, 0, -2.0), truth_geo);
    sol.push_back(s);
  }
  EvalOptions o;
  o.truth_ecef_m = truth;
  Result<Evaluation> e = gici::eval::evaluate(sol, o);
  ASSERT_TRUE(e.ok());
  EXPECT_DOUBLE_EQ(e->interval_s, 30.0);
  EXPECT_EQ(e->expected_epochs, 4u);
  EXPECT_FALSE(e->time_to_first_fix_s);
  EXPECT_NEAR(e->errors.mean_enu_m.x(), 1.5, 1e-9);
  EXPECT_NEAR(e->errors.mean_enu_m.z(), -2.0, 1e-9);
  EXPECT_NEAR(e->errors.rms_h_m, std::sqrt(14.0 / 4), 1e-9);
  EXPECT_NEAR(e->errors.p95_h_m, 3.0, 1e-9);
  // Exactly one truth.
  o.reference = sol;
  EXPECT_FALSE(gici::eval::evaluate(sol, o).ok());
  EXPECT_FALSE(gici::eval::evaluate({}, EvalOptions{}).ok());
}

TEST(EvalMetrics, GivenOptionTextsThenParsedOrRejected) {
  Result<std::vector<SolutionQuality>> q = gici::eval::parse_quality_list("1,2");
  ASSERT_TRUE(q.ok());
  EXPECT_EQ(*q, (std::vector<SolutionQuality>{SolutionQuality::kFix, SolutionQuality::kFloat}));
  EXPECT_FALSE(gici::eval::parse_quality_list("1,9").ok());
  EXPECT_FALSE(gici::eval::parse_quality_list("").ok());
  EXPECT_FALSE(gici::eval::parse_quality_list("fix").ok());
  Result<Eigen::Vector3d> x = gici::eval::parse_xyz("-3959400.631,3385704.533,+3667523.111");
  ASSERT_TRUE(x.ok());
  EXPECT_DOUBLE_EQ(x->z(), 3667523.111);
  EXPECT_FALSE(gici::eval::parse_xyz("1,2").ok());
  EXPECT_FALSE(gici::eval::parse_xyz("1,2,3,4").ok());
  EXPECT_FALSE(gici::eval::parse_xyz("1,2,3").ok());  // not an ECEF position
  EXPECT_FALSE(gici::eval::parse_xyz("-3959400.631,x,3667523.111").ok());
}

}  // namespace

// Convergence: a static truth, horizontal errors 0.5 m, 0.08 m, 0.12 m, then
// 0.04 m and 0.06 m alternating, then 0.03 m to the end (30 s epochs).
TEST(EvalMetrics, GivenDecayingErrorsWhenEvaluatedThenConvergenceIsTheLastCrossingOfEachLimit) {
  const Eigen::Vector3d truth(3582104.7297, 532590.1589, 5232755.0686);
  const gici::Geodetic g = gici::ecef_to_geodetic(truth);
  const std::vector<double> east = {0.5, 0.08, 0.12, 0.04, 0.06, 0.04, 0.06, 0.03, 0.03, 0.03};
  std::vector<NavSolution> sols;
  const gici::GpsTime t0 = gici::GpsTime::from_ns(1'277'000'000'000'000'000);
  for (std::size_t i = 0; i < east.size(); ++i) {
    NavSolution s;
    s.time = t0 + Duration::from_whole_seconds(static_cast<std::int64_t>(30 * i));
    s.quality = SolutionQuality::kPpp;
    // 1 m up as well: the vertical does not count.
    s.position_ecef_m = truth + gici::enu_to_ecef_vector(Eigen::Vector3d(east[i], 0.0, 1.0), g);
    sols.push_back(s);
  }
  EvalOptions o;
  o.truth_ecef_m = truth;
  Result<Evaluation> e = gici::eval::evaluate(sols, o);
  ASSERT_TRUE(e.ok()) << e.error().message();
  ASSERT_TRUE(e->convergence_10cm_s);
  EXPECT_DOUBLE_EQ(*e->convergence_10cm_s, 90.0);  // after the 0.12 m at 60 s
  ASSERT_TRUE(e->convergence_5cm_s);
  EXPECT_DOUBLE_EQ(*e->convergence_5cm_s, 210.0);  // after the 0.06 m at 180 s
  EXPECT_NE(gici::eval::format_table(*e, o, "t").find("convergence 10 cm  90.0 s"),
            std::string::npos);
  EXPECT_NE(gici::eval::format_json(*e, o, "s", "t").find("\"convergence_5cm_s\": 210"),
            std::string::npos);
  // The last epoch above the limit: never converged.
  sols.back().position_ecef_m = truth + gici::enu_to_ecef_vector(Eigen::Vector3d(0.2, 0.0, 0.0), g);
  e = gici::eval::evaluate(sols, o);
  ASSERT_TRUE(e.ok());
  EXPECT_FALSE(e->convergence_10cm_s);
  EXPECT_FALSE(e->convergence_5cm_s);
}

// Reached: horizontal errors at 30 s epochs 0.5 m, then 0.08 m for 5 min,
// 0.2 m once, 0.06 m for 12 min, then 0.3 m for the last 10 epochs (a weak
// geometry losing it again): below 10 cm for 10 min first from the epoch
// after the 0.2 m; below 5 cm never.
TEST(EvalMetrics, GivenAConvergenceLostAgainWhenEvaluatedThenReachedIsTheFirstHeldRun) {
  const Eigen::Vector3d truth(3582104.7297, 532590.1589, 5232755.0686);
  const gici::Geodetic g = gici::ecef_to_geodetic(truth);
  std::vector<double> north = {0.5};
  north.insert(north.end(), 10, 0.08);  // 30 .. 300 s: 270 s, too short
  north.push_back(0.2);                 // 330 s
  north.insert(north.end(), 24, 0.06);  // 360 .. 1050 s: 690 s
  north.insert(north.end(), 10, 0.3);   // 1080 .. 1350 s
  std::vector<NavSolution> sols;
  const gici::GpsTime t0 = gici::GpsTime::from_ns(1'277'000'000'000'000'000);
  for (std::size_t i = 0; i < north.size(); ++i) {
    NavSolution s;
    s.time = t0 + Duration::from_whole_seconds(static_cast<std::int64_t>(30 * i));
    s.quality = SolutionQuality::kPpp;
    s.position_ecef_m = truth + gici::enu_to_ecef_vector(Eigen::Vector3d(0.0, north[i], 0.0), g);
    sols.push_back(s);
  }
  EvalOptions o;
  o.truth_ecef_m = truth;
  Result<Evaluation> e = gici::eval::evaluate(sols, o);
  ASSERT_TRUE(e.ok()) << e.error().message();
  EXPECT_FALSE(e->convergence_10cm_s);  // the last epoch is above it
  ASSERT_TRUE(e->reached_10cm_s);
  EXPECT_DOUBLE_EQ(*e->reached_10cm_s, 360.0);
  EXPECT_DOUBLE_EQ(e->below_after_reached_10cm, 24.0 / 34.0);
  EXPECT_FALSE(e->reached_5cm_s);
  EXPECT_NE(gici::eval::format_table(*e, o, "t").find("reached 10 cm      360.0 s"),
            std::string::npos);
  EXPECT_NE(gici::eval::format_json(*e, o, "s", "t").find("\"reached_10cm_s\": 360"),
            std::string::npos);
  EXPECT_NE(gici::eval::format_json(*e, o, "s", "t").find("\"reached_5cm_s\": null"),
            std::string::npos);
  // A hold of 4 min: the first run (270 s) is long enough.
  o.convergence_hold = Duration::from_whole_seconds(240);
  e = gici::eval::evaluate(sols, o);
  ASSERT_TRUE(e.ok());
  ASSERT_TRUE(e->reached_10cm_s);
  EXPECT_DOUBLE_EQ(*e->reached_10cm_s, 30.0);
}
