// gici-eval figures (see evaluate.hpp).
#include "gici/eval/evaluate.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <tuple>
#include <utility>
#include <vector>

#include "gici/core/geodesy.hpp"

namespace gici::eval {
namespace {

std::string_view quality_name(int q) {
  constexpr std::array<std::string_view, 8> kNames = {"none", "fix",    "float", "sbas",
                                                      "dgps", "single", "ppp",   "dr"};
  return q >= 0 && q < 8 ? kNames[static_cast<std::size_t>(q)] : "?";
}

// Nearest rank: the smallest value with at least p of the sample at or below it.
double percentile(std::vector<double> values, double p) {
  if (values.empty())
    return 0.0;
  std::sort(values.begin(), values.end());
  const auto rank = static_cast<std::size_t>(std::ceil(p * static_cast<double>(values.size())));
  return values[std::clamp<std::size_t>(rank, 1, values.size()) - 1];
}

ErrorStatistics statistics(const std::vector<EpochError>& epochs) {
  ErrorStatistics s;
  std::vector<double> h, v, d3;
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  Eigen::Vector3d sum2 = Eigen::Vector3d::Zero();
  for (const EpochError& e : epochs) {
    if (!e.in_statistics)
      continue;
    ++s.count;
    sum += e.enu_m;
    sum2 += e.enu_m.cwiseProduct(e.enu_m);
    h.push_back(e.enu_m.head<2>().norm());
    v.push_back(std::abs(e.enu_m.z()));
    d3.push_back(e.enu_m.norm());
  }
  if (s.count == 0)
    return s;
  const double n = static_cast<double>(s.count);
  s.mean_enu_m = sum / n;
  s.rms_enu_m = (sum2 / n).cwiseSqrt();
  s.rms_h_m = std::sqrt((sum2.x() + sum2.y()) / n);
  s.rms_v_m = std::sqrt(sum2.z() / n);
  s.rms_3d_m = std::sqrt(sum2.sum() / n);
  s.max_h_m = *std::max_element(h.begin(), h.end());
  s.max_v_m = *std::max_element(v.begin(), v.end());
  s.max_3d_m = *std::max_element(d3.begin(), d3.end());
  s.p95_h_m = percentile(h, 0.95);
  s.p95_v_m = percentile(v, 0.95);
  s.p95_3d_m = percentile(d3, 0.95);
  return s;
}

// JSON number: finite values with 17 significant digits round-trip; 0 for NaN.
std::string num(double v) {
  return std::isfinite(v) ? fmt::format("{}", v) : "null";
}

std::string json_string(std::string_view s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (static_cast<unsigned char>(c) < 0x20) {
      out += fmt::format("\\u{:04x}", static_cast<unsigned>(c));
    } else {
      out += c;
    }
  }
  return out + "\"";
}

}  // namespace

Result<Evaluation> evaluate(std::span<const NavSolution> input, const EvalOptions& options) {
  const bool has_truth = options.truth_ecef_m.has_value();
  const bool has_reference = !options.reference.empty();
  if (has_truth == has_reference)
    return make_error(Errc::kInvalidArgument,
                      "evaluation needs exactly one truth: a fixed point or a reference "
                      "trajectory");
  std::vector<NavSolution> solutions;
  for (const NavSolution& s : input) {
    if (s.quality != SolutionQuality::kNone)
      solutions.push_back(s);
  }
  std::stable_sort(solutions.begin(), solutions.end(),
                   [](const NavSolution& a, const NavSolution& b) { return a.time < b.time; });
  Evaluation e;
  if (solutions.empty())
    return make_error(Errc::kNotFound, "no solution epochs to evaluate");
  const GpsTime window_start = solutions.front().time + options.skip_first;
  const auto first_in =
      std::lower_bound(solutions.begin(), solutions.end(), window_start,
                       [](const NavSolution& s, GpsTime t) { return s.time < t; });
  e.skipped = static_cast<std::size_t>(first_in - solutions.begin());
  solutions.erase(solutions.begin(), first_in);
  if (solutions.empty())
    return make_error(Errc::kNotFound, "no solution epochs after skipping the first {} s",
                      options.skip_first.to_seconds());
  e.solutions = solutions.size();

  // Interval and availability.
  std::vector<std::int64_t> gaps;
  for (std::size_t i = 1; i < solutions.size(); ++i) {
    const std::int64_t dt = (solutions[i].time - solutions[i - 1].time).ns();
    if (dt > 0)
      gaps.push_back(dt);
  }
  std::int64_t interval_ns = 0;
  if (options.interval) {
    interval_ns = options.interval->ns();
  } else if (!gaps.empty()) {
    std::nth_element(gaps.begin(), gaps.begin() + static_cast<std::ptrdiff_t>(gaps.size() / 2),
                     gaps.end());
    interval_ns = gaps[gaps.size() / 2];
  }
  const GpsTime first = solutions.front().time;
  const GpsTime last = solutions.back().time;
  if (interval_ns > 0) {
    e.interval_s = static_cast<double>(interval_ns) * 1e-9;
    e.expected_epochs =
        static_cast<std::size_t>(std::llround(static_cast<double>((last - first).ns()) /
                                              static_cast<double>(interval_ns))) +
        1;
  } else {
    e.expected_epochs = solutions.size();
  }
  e.availability = static_cast<double>(e.solutions) / static_cast<double>(e.expected_epochs);

  for (const NavSolution& s : solutions)
    ++e.quality_counts[static_cast<std::size_t>(s.quality)];
  const std::size_t fixed = e.quality_counts[static_cast<std::size_t>(SolutionQuality::kFix)];
  e.fix_rate = static_cast<double>(fixed) / static_cast<double>(e.solutions);
  for (const NavSolution& s : solutions) {
    if (s.quality == SolutionQuality::kFix) {
      e.time_to_first_fix_s = (s.time - first).to_seconds();
      break;
    }
  }

  // Truth per solution.
  std::vector<NavSolution> reference(options.reference.begin(), options.reference.end());
  std::stable_sort(reference.begin(), reference.end(),
                   [](const NavSolution& a, const NavSolution& b) { return a.time < b.time; });
  std::vector<bool> reference_used(reference.size(), false);
  e.reference_mode = has_reference;
  const std::int64_t tolerance_ns = options.match_tolerance.ns();
  for (const NavSolution& s : solutions) {
    Eigen::Vector3d truth;
    if (has_truth) {
      truth = *options.truth_ecef_m;
    } else {
      const auto it = std::lower_bound(reference.begin(), reference.end(), s.time,
                                       [](const NavSolution& r, GpsTime t) { return r.time < t; });
      std::ptrdiff_t best = -1;
      std::int64_t best_dt = 0;
      for (auto c : {it - 1, it}) {
        if (c < reference.begin() || c >= reference.end())
          continue;
        const std::int64_t dt = std::abs((c->time - s.time).ns());
        if (dt <= tolerance_ns && (best < 0 || dt < best_dt)) {
          best = c - reference.begin();
          best_dt = dt;
        }
      }
      if (best < 0) {
        ++e.unmatched_solutions;
        continue;
      }
      reference_used[static_cast<std::size_t>(best)] = true;
      truth = reference[static_cast<std::size_t>(best)].position_ecef_m;
    }
    ++e.matched;
    EpochError err;
    err.time = s.time;
    err.quality = s.quality;
    err.enu_m = ecef_to_enu_vector(s.position_ecef_m - truth, ecef_to_geodetic(truth));
    err.in_statistics = options.quality_filter.empty() ||
                        std::find(options.quality_filter.begin(), options.quality_filter.end(),
                                  s.quality) != options.quality_filter.end();
    if (!err.in_statistics)
      ++e.filtered_out;
    if (s.quality == SolutionQuality::kFix && err.enu_m.norm() > options.wrong_fix_threshold_m)
      ++e.wrong_fixes;
    e.epochs.push_back(err);
  }
  for (std::size_t i = 0; i < reference.size(); ++i) {
    const GpsTime t = reference[i].time;
    if (t < first - options.match_tolerance || t > last + options.match_tolerance)
      continue;
    ++e.reference_epochs_in_window;
    if (!reference_used[i])
      ++e.reference_without_solution;
  }
  e.errors = statistics(e.epochs);
  const auto converged = [&](double limit) -> std::optional<double> {
    std::optional<GpsTime> last_bad;
    for (const EpochError& x : e.epochs) {
      if (x.in_statistics && x.enu_m.head<2>().norm() >= limit && (!last_bad || x.time > *last_bad))
        last_bad = x.time;
    }
    std::optional<GpsTime> start;
    for (const EpochError& x : e.epochs) {
      if (x.in_statistics && (!last_bad || x.time > *last_bad) && (!start || x.time < *start))
        start = x.time;
    }
    if (!start)
      return std::nullopt;
    return (*start - first).to_seconds();
  };
  e.convergence_10cm_s = converged(0.10);
  e.convergence_5cm_s = converged(0.05);
  std::vector<std::pair<GpsTime, double>> horizontal;
  for (const EpochError& x : e.epochs) {
    if (x.in_statistics)
      horizontal.emplace_back(x.time, x.enu_m.head<2>().norm());
  }
  std::sort(horizontal.begin(), horizontal.end(),
            [](const auto& a, const auto& b) { return a.first < b.first; });
  const auto reached = [&](double limit, double& below_after) -> std::optional<double> {
    std::size_t run = 0;  // first epoch of the current run below the limit
    for (std::size_t i = 0; i < horizontal.size(); ++i) {
      if (horizontal[i].second >= limit) {
        run = i + 1;
        continue;
      }
      if (horizontal[i].first - horizontal[run].first < options.convergence_hold)
        continue;
      std::size_t below = 0;
      for (std::size_t k = run; k < horizontal.size(); ++k)
        below += horizontal[k].second < limit ? 1 : 0;
      below_after = static_cast<double>(below) / static_cast<double>(horizontal.size() - run);
      return (horizontal[run].first - first).to_seconds();
    }
    return std::nullopt;
  };
  e.reached_10cm_s = reached(0.10, e.below_after_reached_10cm);
  e.reached_5cm_s = reached(0.05, e.below_after_reached_5cm);
  return e;
}

std::string format_table(const Evaluation& e, const EvalOptions& options,
                         const std::string& title) {
  std::string s;
  auto out = std::back_inserter(s);
  fmt::format_to(out, "{}\n", title);
  if (e.skipped > 0)
    fmt::format_to(out, "skipped            {} epochs (first {:.3f} s)\n", e.skipped,
                   options.skip_first.to_seconds());
  fmt::format_to(out,
                 "epochs             {} solutions / {} expected at {:.3f} s: availability "
                 "{:.2f} %\n",
                 e.solutions, e.expected_epochs, e.interval_s, 100.0 * e.availability);
  s += "quality           ";
  for (int q = 0; q < 8; ++q) {
    if (e.quality_counts[static_cast<std::size_t>(q)] > 0)
      fmt::format_to(out, " {} {} ({:.2f} %)", quality_name(q),
                     e.quality_counts[static_cast<std::size_t>(q)],
                     100.0 * static_cast<double>(e.quality_counts[static_cast<std::size_t>(q)]) /
                         static_cast<double>(e.solutions));
  }
  s += '\n';
  fmt::format_to(out, "fix rate           {:.2f} %\n", 100.0 * e.fix_rate);
  if (e.time_to_first_fix_s)
    fmt::format_to(out, "time to first fix  {:.3f} s\n", *e.time_to_first_fix_s);
  else
    s += "time to first fix  none (no fixed epoch)\n";
  for (const auto& [label, value] :
       {std::pair{"10 cm", e.convergence_10cm_s}, std::pair{"5 cm", e.convergence_5cm_s}}) {
    if (value)
      fmt::format_to(out, "convergence {:<5}  {:.1f} s (horizontal below {} to the end)\n", label,
                     *value, label);
    else
      fmt::format_to(out, "convergence {:<5}  none (the last epoch is above it)\n", label);
  }
  for (const auto& [label, value, below] :
       {std::tuple{"10 cm", e.reached_10cm_s, e.below_after_reached_10cm},
        std::tuple{"5 cm", e.reached_5cm_s, e.below_after_reached_5cm}}) {
    if (value)
      fmt::format_to(out,
                     "reached {:<5}      {:.1f} s (horizontal below {} for {:.0f} s; {:.2f} % of "
                     "the epochs after it below)\n",
                     label, *value, label, options.convergence_hold.to_seconds(), 100.0 * below);
    else
      fmt::format_to(out, "reached {:<5}      none (never below {} for {:.0f} s)\n", label, label,
                     options.convergence_hold.to_seconds());
  }
  if (e.reference_mode)
    fmt::format_to(out,
                   "matching           {} matched (tolerance {:.3f} ms), {} solutions without a "
                   "reference epoch, {} of {} reference epochs without a solution\n",
                   e.matched, options.match_tolerance.to_ms(), e.unmatched_solutions,
                   e.reference_without_solution, e.reference_epochs_in_window);
  std::string filter = "all";
  if (!options.quality_filter.empty()) {
    filter.clear();
    for (SolutionQuality q : options.quality_filter)
      filter += fmt::format("{}{}", filter.empty() ? "" : ",", static_cast<int>(q));
  }
  fmt::format_to(out, "errors (m)         {} epochs, quality filter: {}\n", e.errors.count, filter);
  const ErrorStatistics& x = e.errors;
  fmt::format_to(out, "  {:<6}{:>10}{:>10}{:>10}{:>10}{:>10}{:>10}\n", "", "E", "N", "U", "H", "V",
                 "3D");
  fmt::format_to(out, "  {:<6}{:>10.4f}{:>10.4f}{:>10.4f}\n", "mean", x.mean_enu_m.x(),
                 x.mean_enu_m.y(), x.mean_enu_m.z());
  fmt::format_to(out, "  {:<6}{:>10.4f}{:>10.4f}{:>10.4f}{:>10.4f}{:>10.4f}{:>10.4f}\n", "rms",
                 x.rms_enu_m.x(), x.rms_enu_m.y(), x.rms_enu_m.z(), x.rms_h_m, x.rms_v_m,
                 x.rms_3d_m);
  fmt::format_to(out, "  {:<6}{:>10}{:>10}{:>10}{:>10.4f}{:>10.4f}{:>10.4f}\n", "p95", "", "", "",
                 x.p95_h_m, x.p95_v_m, x.p95_3d_m);
  fmt::format_to(out, "  {:<6}{:>10}{:>10}{:>10}{:>10.4f}{:>10.4f}{:>10.4f}\n", "max", "", "", "",
                 x.max_h_m, x.max_v_m, x.max_3d_m);
  fmt::format_to(out, "wrong fixes        {} (fixed epochs with 3D error > {:.3f} m)\n",
                 e.wrong_fixes, options.wrong_fix_threshold_m);
  return s;
}

std::string format_json(const Evaluation& e, const EvalOptions& options,
                        const std::string& solution_name, const std::string& truth_name) {
  std::string s;
  auto out = std::back_inserter(s);
  fmt::format_to(out, "{{\n  \"solution\": {},\n  \"truth\": {},\n", json_string(solution_name),
                 json_string(truth_name));
  fmt::format_to(out, "  \"truth_kind\": \"{}\",\n", e.reference_mode ? "reference" : "point");
  std::string filter;
  for (SolutionQuality q : options.quality_filter)
    filter += fmt::format("{}{}", filter.empty() ? "" : ", ", static_cast<int>(q));
  fmt::format_to(out, "  \"quality_filter\": [{}],\n  \"skip_first_s\": {},\n", filter,
                 num(options.skip_first.to_seconds()));
  fmt::format_to(out,
                 "  \"epochs\": {{\"skipped\": {}, \"solutions\": {}, \"expected\": {}, "
                 "\"interval_s\": {}, \"availability\": {}}},\n",
                 e.skipped, e.solutions, e.expected_epochs, num(e.interval_s), num(e.availability));
  s += "  \"quality_counts\": {";
  for (int q = 0; q < 8; ++q)
    fmt::format_to(out, "{}\"{}\": {}", q == 0 ? "" : ", ", quality_name(q),
                   e.quality_counts[static_cast<std::size_t>(q)]);
  s += "},\n";
  fmt::format_to(out, "  \"fix_rate\": {},\n  \"time_to_first_fix_s\": {},\n", num(e.fix_rate),
                 e.time_to_first_fix_s ? num(*e.time_to_first_fix_s) : "null");
  fmt::format_to(out, "  \"convergence_10cm_s\": {},\n  \"convergence_5cm_s\": {},\n",
                 e.convergence_10cm_s ? num(*e.convergence_10cm_s) : "null",
                 e.convergence_5cm_s ? num(*e.convergence_5cm_s) : "null");
  fmt::format_to(out,
                 "  \"convergence_hold_s\": {},\n  \"reached_10cm_s\": {},\n"
                 "  \"below_after_reached_10cm\": {},\n  \"reached_5cm_s\": {},\n"
                 "  \"below_after_reached_5cm\": {},\n",
                 num(options.convergence_hold.to_seconds()),
                 e.reached_10cm_s ? num(*e.reached_10cm_s) : "null",
                 e.reached_10cm_s ? num(e.below_after_reached_10cm) : "null",
                 e.reached_5cm_s ? num(*e.reached_5cm_s) : "null",
                 e.reached_5cm_s ? num(e.below_after_reached_5cm) : "null");
  fmt::format_to(out,
                 "  \"matching\": {{\"tolerance_s\": {}, \"matched\": {}, "
                 "\"unmatched_solutions\": {}, \"reference_epochs_in_window\": {}, "
                 "\"reference_without_solution\": {}, \"filtered_out\": {}}},\n",
                 num(options.match_tolerance.to_seconds()), e.matched, e.unmatched_solutions,
                 e.reference_epochs_in_window, e.reference_without_solution, e.filtered_out);
  const ErrorStatistics& x = e.errors;
  fmt::format_to(out,
                 "  \"errors_m\": {{\n    \"count\": {},\n"
                 "    \"mean\": {{\"e\": {}, \"n\": {}, \"u\": {}}},\n"
                 "    \"rms\": {{\"e\": {}, \"n\": {}, \"u\": {}, \"h\": {}, \"v\": {}, "
                 "\"3d\": {}}},\n"
                 "    \"p95\": {{\"h\": {}, \"v\": {}, \"3d\": {}}},\n"
                 "    \"max\": {{\"h\": {}, \"v\": {}, \"3d\": {}}}\n  }},\n",
                 x.count, num(x.mean_enu_m.x()), num(x.mean_enu_m.y()), num(x.mean_enu_m.z()),
                 num(x.rms_enu_m.x()), num(x.rms_enu_m.y()), num(x.rms_enu_m.z()), num(x.rms_h_m),
                 num(x.rms_v_m), num(x.rms_3d_m), num(x.p95_h_m), num(x.p95_v_m), num(x.p95_3d_m),
                 num(x.max_h_m), num(x.max_v_m), num(x.max_3d_m));
  fmt::format_to(out, "  \"wrong_fixes\": {},\n  \"wrong_fix_threshold_m\": {}\n}}\n",
                 e.wrong_fixes, num(options.wrong_fix_threshold_m));
  return s;
}

std::string format_error_csv(const Evaluation& e) {
  std::string s = "time_s,e_m,n_m,u_m,quality,in_statistics\n";
  if (e.epochs.empty())
    return s;
  const GpsTime t0 = e.epochs.front().time;
  for (const EpochError& x : e.epochs)
    fmt::format_to(std::back_inserter(s), "{:.3f},{:.4f},{:.4f},{:.4f},{},{}\n",
                   (x.time - t0).to_seconds(), x.enu_m.x(), x.enu_m.y(), x.enu_m.z(),
                   static_cast<int>(x.quality), x.in_statistics ? 1 : 0);
  return s;
}

Result<std::vector<SolutionQuality>> parse_quality_list(std::string_view text) {
  std::vector<SolutionQuality> out;
  while (true) {
    const std::size_t comma = text.find(',');
    const std::string_view item = text.substr(0, comma);
    int q = -1;
    const auto [ptr, ec] = std::from_chars(item.data(), item.data() + item.size(), q);
    if (item.empty() || ec != std::errc() || ptr != item.data() + item.size() || q < 0 || q > 7)
      return make_error(Errc::kInvalidArgument,
                        "quality '{}' is not a number 0..7 (1 fix, 2 float, 3 sbas, 4 dgps, "
                        "5 single, 6 ppp, 7 dead reckoning)",
                        item);
    out.push_back(static_cast<SolutionQuality>(q));
    if (comma == std::string_view::npos)
      break;
    text = text.substr(comma + 1);
  }
  return out;
}

Result<Eigen::Vector3d> parse_xyz(std::string_view text) {
  Eigen::Vector3d v;
  for (int i = 0; i < 3; ++i) {
    const std::size_t comma = text.find(',');
    if ((i < 2) != (comma != std::string_view::npos))
      return make_error(Errc::kInvalidArgument, "truth '{}' is not X,Y,Z", text);
    const std::string_view item = text.substr(0, comma);
    const char* first = item.data();
    if (!item.empty() && *first == '+')
      ++first;
    double x = 0;
    const auto [ptr, ec] = std::from_chars(first, item.data() + item.size(), x);
    if (item.empty() || ec != std::errc() || ptr != item.data() + item.size() || !std::isfinite(x))
      return make_error(Errc::kInvalidArgument, "truth coordinate '{}' is not a number", item);
    v[i] = x;
    if (comma != std::string_view::npos)
      text = text.substr(comma + 1);
  }
  if (v.norm() < 1e5)
    return make_error(Errc::kInvalidArgument,
                      "truth {:.3f},{:.3f},{:.3f} is not an ECEF position in metres", v.x(), v.y(),
                      v.z());
  return v;
}

}  // namespace gici::eval
