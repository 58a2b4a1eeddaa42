#include "gici/sim/sim_pps_timeline.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "gici/sim/sim_pps.hpp"

namespace gici::sim {
namespace {

constexpr std::uint64_t kWalkSeedMix = 0x9E3779B97F4A7C15ULL;

// Uniform in (0, 1) from the top 53 bits; own transform, so the draws do not
// depend on the standard library's distributions.
double uniform_open(std::mt19937_64& rng) {
  return (static_cast<double>(rng() >> 11) + 0.5) * 0x1.0p-53;
}

double standard_normal(std::mt19937_64& rng) {
  const double u1 = uniform_open(rng);
  const double u2 = uniform_open(rng);
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
}

}  // namespace

Status validate_pps_config(std::string_view name, const SimPpsConfig& config) {
  if (config.period_ns <= 0) {
    return make_error(Errc::kInvalidArgument, "{}: pps period {} ns is not positive", name,
                      config.period_ns);
  }
  if (config.jitter_ns < 0 || config.jitter_ns >= config.period_ns / 2) {
    return make_error(Errc::kInvalidArgument, "{}: pps jitter {} ns outside [0, period/2)", name,
                      config.jitter_ns);
  }
  if (!std::isfinite(config.drift_ppm) || std::abs(config.drift_ppm) > 1e4) {
    return make_error(Errc::kInvalidArgument, "{}: pps drift {} ppm outside +-1e4 ppm", name,
                      config.drift_ppm);
  }
  if (!std::isfinite(config.drift_rate_ppm_per_s) || std::abs(config.drift_rate_ppm_per_s) > 1.0) {
    return make_error(Errc::kInvalidArgument, "{}: pps drift rate {} ppm/s outside +-1 ppm/s", name,
                      config.drift_rate_ppm_per_s);
  }
  if (!std::isfinite(config.random_walk_ns_per_s) || config.random_walk_ns_per_s < 0.0 ||
      config.random_walk_ns_per_s > 1e4) {
    return make_error(Errc::kInvalidArgument, "{}: pps random walk {} ns/s outside [0, 1e4]", name,
                      config.random_walk_ns_per_s);
  }
  if (config.step_ns <= -config.period_ns / 2) {
    return make_error(Errc::kInvalidArgument, "{}: pps clock step {} ns not above -period/2", name,
                      config.step_ns);
  }
  return Status::success();
}

SimPpsTimeline::SimPpsTimeline(const SimPpsConfig& config)
    : period_ns_(config.period_ns),
      offset_ns_(config.offset_ns),
      jitter_ns_(config.jitter_ns),
      drift_ns_per_s_(config.drift_ppm * 1e3),
      drift_rate_ns_per_s2_(config.drift_rate_ppm_per_s * 1e3),
      random_walk_ns_per_s_(config.random_walk_ns_per_s),
      step_at_ns_(config.step_at_ns),
      step_ns_(config.step_ns),
      jitter_rng_(config.seed),
      walk_rng_(config.seed ^ kWalkSeedMix) {}

SimPpsEdgeTruth SimPpsTimeline::next() {
  SimPpsEdgeTruth edge;
  edge.k = k_;
  const double period_s = static_cast<double>(period_ns_) * 1e-9;
  const std::int64_t stepless_whole_ns = offset_ns_ + k_ * period_ns_;
  const double stepless_ns = static_cast<double>(stepless_whole_ns) + deviation_ns_;
  edge.stepped = step_ns_ != 0 && stepless_ns >= static_cast<double>(step_at_ns_);
  edge.nominal_ns = stepless_ns + (edge.stepped ? static_cast<double>(step_ns_) : 0.0);
  std::int64_t jitter_ns = 0;
  if (jitter_ns_ > 0) {
    // Modulo keeps the draw independent of the standard library's distributions.
    const auto span = static_cast<std::uint64_t>(2 * jitter_ns_ + 1);
    jitter_ns = static_cast<std::int64_t>(jitter_rng_() % span) - jitter_ns_;
  }
  edge.edge_ns = std::llround(edge.nominal_ns) + jitter_ns;
  // The frequency over the second that follows, then the step to edge k + 1.
  edge.frequency_ns_per_s =
      drift_ns_per_s_ + drift_rate_ns_per_s2_ * static_cast<double>(k_) * period_s + walk_ns_per_s_;
  deviation_ns_ += period_s * edge.frequency_ns_per_s;
  if (random_walk_ns_per_s_ > 0.0)
    walk_ns_per_s_ += random_walk_ns_per_s_ * std::sqrt(period_s) * standard_normal(walk_rng_);
  ++k_;
  return edge;
}

Result<SimReceiverTime> SimReceiverTime::create(const SimReceiverTimeConfig& config) {
  if (config.latency_min_ns < 0 || config.latency_max_ns < config.latency_min_ns) {
    return make_error(Errc::kInvalidArgument,
                      "sim receiver time: latency [{}, {}] ns is not an interval from 0",
                      config.latency_min_ns, config.latency_max_ns);
  }
  if (!(config.loss_probability >= 0.0 && config.loss_probability <= 1.0)) {
    return make_error(Errc::kInvalidArgument,
                      "sim receiver time: loss probability {} outside [0, 1]",
                      config.loss_probability);
  }
  if (config.first_second_gps_ns % 1'000'000'000 != 0) {
    return make_error(Errc::kInvalidArgument,
                      "sim receiver time: first second {} ns is not a whole second",
                      config.first_second_gps_ns);
  }
  return SimReceiverTime(config);
}

SimReceiverTimeMessage SimReceiverTime::message_for(const SimPpsEdgeTruth& edge) {
  // Two draws per message whatever the outcome, so a loss does not shift later latencies.
  const auto span = static_cast<std::uint64_t>(config_.latency_max_ns - config_.latency_min_ns + 1);
  const std::int64_t latency_ns = config_.latency_min_ns + static_cast<std::int64_t>(rng_() % span);
  const bool lost = uniform_open(rng_) < config_.loss_probability;
  SimReceiverTimeMessage m;
  m.arrival_ns = std::llround(edge.nominal_ns) + latency_ns;
  m.gps_ns = config_.first_second_gps_ns + edge.k * 1'000'000'000;
  m.time_status = config_.time_status;
  m.lost = lost;
  return m;
}

double SimPpsTruth::gps_error_ns(std::int64_t board_ns, std::int64_t estimated_gps_ns) const {
  // The last edge at or before board_ns (edges are increasing in nominal time).
  const double b = static_cast<double>(board_ns);
  std::size_t lo = 0;
  std::size_t hi = edges_.size();
  while (hi - lo > 1) {
    const std::size_t mid = (lo + hi) / 2;
    if (edges_[mid].nominal_ns <= b)
      lo = mid;
    else
      hi = mid;
  }
  const SimPpsEdgeTruth& e = edges_[lo];
  const double into_ns = (b - e.nominal_ns) / (1.0 + e.frequency_ns_per_s * 1e-9);
  const std::int64_t second_ns = first_second_gps_ns_ + e.k * 1'000'000'000;
  return static_cast<double>(estimated_gps_ns - second_ns) - into_ns;
}

double SimPpsTruth::board_error_ns(std::int64_t gps_ns, std::int64_t estimated_board_ns) const {
  const std::int64_t since_ns = gps_ns - first_second_gps_ns_;
  const auto k = static_cast<std::size_t>(since_ns / 1'000'000'000);
  const SimPpsEdgeTruth& e = edges_[std::min(k, edges_.size() - 1)];
  const double into_ns = static_cast<double>(since_ns - e.k * 1'000'000'000);
  const double true_board_ns = e.nominal_ns + into_ns * (1.0 + e.frequency_ns_per_s * 1e-9);
  return static_cast<double>(estimated_board_ns) - true_board_ns;
}

}  // namespace gici::sim
