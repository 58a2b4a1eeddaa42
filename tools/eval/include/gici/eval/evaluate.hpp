// Accuracy and availability of a navigation solution against a truth: a
// fixed ECEF point (static receiver) or a reference trajectory matched by
// time. What gici-eval computes and prints.
//
// Definitions (all errors in the local east/north/up frame at the truth point):
// - Window: solutions from (first solution epoch + skip_first) on. Lines with
//   quality kNone are not solutions.
// - Availability: solutions in the window / expected epochs, expected =
//   round((last - first) / interval) + 1 over the window, interval = the
//   given one or the median spacing of the solution epochs.
// - Fix rate: fixed (Q=1) solutions / solutions. Time to first fix: first
//   fixed epoch minus the first epoch of the window.
// - Matching (reference trajectory): a solution matches the reference epoch
//   nearest in time when |dt| <= match tolerance (1 ms by default);
//   solutions without one are counted and left out of the error figures, as
//   are reference epochs inside the window that no solution matched.
// - Error figures: over matched solutions whose quality passes the filter
//   (all qualities when the filter is empty): mean (bias) and RMS of E, N, U;
//   RMS, maximum and 95th percentile (nearest rank: the smallest error that
//   at least 95 % of the epochs do not exceed) of horizontal, vertical (|U|)
//   and 3D errors.
// - Wrong fixes: fixed solutions (whatever the filter) with 3D error above
//   the threshold (0.2 m by default).
// - Convergence (PPP): for 0.10 m and 0.05 m, the time from the first epoch
//   of the window to the first epoch after which the horizontal error of
//   every error-figure epoch stays below the limit to the end (0 when it
//   never exceeds it; none when the last epoch exceeds it).
// - Reached (PPP, the usual "converged" of the PPP literature): for 0.10 m
//   and 0.05 m, the time from the first epoch of the window to the first
//   error-figure epoch from which the horizontal error stays below the limit
//   for at least convergence_hold (10 min by default: 20 epochs at 30 s);
//   with it, the share of the error-figure epochs from there to the end that
//   are below the limit (a weak geometry later in the day may lose it again).
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstddef>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "gici/core/result.hpp"
#include "gici/core/solution.hpp"
#include "gici/core/time.hpp"

namespace gici::eval {

struct EvalOptions {
  std::optional<Eigen::Vector3d> truth_ecef_m;  // static truth, or
  std::span<const NavSolution> reference;       // a reference trajectory (sorted or not)
  std::vector<SolutionQuality> quality_filter;  // empty: every quality
  Duration skip_first = Duration::from_ns(0);
  Duration match_tolerance = Duration::from_ms(1);
  double wrong_fix_threshold_m = 0.2;
  std::optional<Duration> interval;  // expected spacing; the median spacing when unset
  Duration convergence_hold = Duration::from_whole_seconds(600);
};

struct EpochError {
  GpsTime time;
  SolutionQuality quality = SolutionQuality::kNone;
  Eigen::Vector3d enu_m = Eigen::Vector3d::Zero();
  bool in_statistics = false;  // passed the quality filter
};

struct ErrorStatistics {
  std::size_t count = 0;
  Eigen::Vector3d mean_enu_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d rms_enu_m = Eigen::Vector3d::Zero();
  double rms_h_m = 0, rms_v_m = 0, rms_3d_m = 0;
  double max_h_m = 0, max_v_m = 0, max_3d_m = 0;
  double p95_h_m = 0, p95_v_m = 0, p95_3d_m = 0;
};

struct Evaluation {
  std::size_t skipped = 0;    // solutions before the window
  std::size_t solutions = 0;  // in the window
  std::size_t expected_epochs = 0;
  double interval_s = 0;
  double availability = 0;
  std::array<std::size_t, 8> quality_counts{};  // by Q number 0..7, in the window
  double fix_rate = 0;
  std::optional<double> time_to_first_fix_s;
  std::optional<double> convergence_10cm_s;
  std::optional<double> convergence_5cm_s;
  std::optional<double> reached_10cm_s;
  std::optional<double> reached_5cm_s;
  double below_after_reached_10cm = 0;  // share of the epochs from reached_10cm_s on
  double below_after_reached_5cm = 0;
  std::size_t wrong_fixes = 0;
  bool reference_mode = false;
  std::size_t matched = 0;
  std::size_t unmatched_solutions = 0;
  std::size_t reference_epochs_in_window = 0;
  std::size_t reference_without_solution = 0;
  std::size_t filtered_out = 0;  // matched, but left out by the quality filter
  ErrorStatistics errors;
  std::vector<EpochError> epochs;  // every matched solution, for plots
};

// Errors: neither or both truths given, no solution in the window.
Result<Evaluation> evaluate(std::span<const NavSolution> solutions, const EvalOptions& options);

// Report texts. `title` names the inputs ("SOL.pos against REF.pos").
std::string format_table(const Evaluation& e, const EvalOptions& options, const std::string& title);
std::string format_json(const Evaluation& e, const EvalOptions& options,
                        const std::string& solution_name, const std::string& truth_name);
// time_s (since the first epoch of the window), e, n, u, quality, in_statistics.
std::string format_error_csv(const Evaluation& e);

// "1,2" -> {kFix, kFloat}; numbers 0..7.
Result<std::vector<SolutionQuality>> parse_quality_list(std::string_view text);
// "X,Y,Z" in metres.
Result<Eigen::Vector3d> parse_xyz(std::string_view text);

}  // namespace gici::eval
