// gici_pps_clock: the PPS clock model (estimator/timing) over a simulated
// hour, measured against the simulator's exact oscillator model
// (sim::SimPpsTimeline / SimPpsTruth). Prints the time error after
// convergence (p50/p99/max over 10 probes per second while locked) and the
// holdover error growth during two PPS losses. tools/bench/pps-clock runs it.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "gici/estimator/timing/pps_clock.hpp"
#include "gici/sim/sim_pps.hpp"
#include "gici/sim/sim_pps_timeline.hpp"

namespace {

using gici::GpsTime;
using gici::kNsPerSecond;
namespace timing = gici::timing;
namespace sim = gici::sim;

struct Options {
  int seconds = 3600;
  double drift_ppm = 20.0;
  std::int64_t jitter_ns = 100;
  double walk_ns_per_s = 0.0;
  double message_loss = 0.01;
  std::uint64_t seed = 1;
};

struct Loss {
  int from_s;
  int to_s;  // exclusive
};

double percentile(std::vector<double> v, double p) {
  if (v.empty())
    return 0.0;
  std::sort(v.begin(), v.end());
  const auto i = static_cast<std::size_t>(std::min<double>(
      static_cast<double>(v.size() - 1), std::floor(p * static_cast<double>(v.size() - 1) + 0.5)));
  return v[i];
}

bool parse(int argc, char** argv, Options& o) {
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const char* v = i + 1 < argc ? argv[i + 1] : nullptr;
    if (a == "--help") {
      std::printf(
          "usage: gici_pps_clock [--seconds N] [--drift-ppm X] [--jitter-ns N] "
          "[--walk-ns-per-s X] [--message-loss P] [--seed N]\n");
      std::exit(0);
    }
    if (v == nullptr) {
      std::fprintf(stderr, "gici_pps_clock: %s needs a value\n", a.c_str());
      return false;
    }
    ++i;
    if (a == "--seconds")
      o.seconds = std::atoi(v);
    else if (a == "--drift-ppm")
      o.drift_ppm = std::atof(v);
    else if (a == "--jitter-ns")
      o.jitter_ns = std::atoll(v);
    else if (a == "--walk-ns-per-s")
      o.walk_ns_per_s = std::atof(v);
    else if (a == "--message-loss")
      o.message_loss = std::atof(v);
    else if (a == "--seed")
      o.seed = std::strtoull(v, nullptr, 10);
    else {
      std::fprintf(stderr, "gici_pps_clock: unknown option %s\n", a.c_str());
      return false;
    }
  }
  return o.seconds > 0;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  if (!parse(argc, argv, o))
    return 2;
  sim::SimPpsConfig pps;
  pps.offset_ns = 7 * kNsPerSecond + 4321;
  pps.jitter_ns = o.jitter_ns;
  pps.drift_ppm = o.drift_ppm;
  pps.random_walk_ns_per_s = o.walk_ns_per_s;
  pps.seed = o.seed;
  if (auto s = sim::validate_pps_config("pps", pps); !s.ok()) {
    std::fprintf(stderr, "gici_pps_clock: %s\n", std::string(s.error().message()).c_str());
    return 2;
  }
  sim::SimReceiverTimeConfig rx_config;
  rx_config.first_second_gps_ns = GpsTime::from_week_tow_ns(2400, 200'000 * kNsPerSecond).ns();
  rx_config.loss_probability = o.message_loss;
  rx_config.seed = o.seed + 100;
  auto rx = sim::SimReceiverTime::create(rx_config);
  if (!rx.ok()) {
    std::fprintf(stderr, "gici_pps_clock: %s\n", std::string(rx.error().message()).c_str());
    return 2;
  }
  const std::vector<Loss> losses = {{1200, 1260}, {2400, 3000}};
  auto lost_at = [&](int k) {
    return std::any_of(losses.begin(), losses.end(),
                       [&](const Loss& l) { return k >= l.from_s && k < l.to_s; });
  };

  sim::SimPpsTimeline timeline(pps);
  sim::SimPpsTruth truth(rx_config.first_second_gps_ns);
  timing::PpsClock clock;
  std::vector<double> locked_errors;
  struct HoldoverRow {
    int loss_s;
    int into_s;
    double error_ns;
    double sigma_ns;
  };
  std::vector<HoldoverRow> holdover;
  double worst_holdover_z = 0.0;
  int locked_at = -1;
  std::uint64_t sequence = 0;
  double model_ns = 0.0;
  std::uint64_t model_calls = 0;
  for (int k = 0; k < o.seconds; ++k) {
    const sim::SimPpsEdgeTruth e = timeline.next();
    truth.record(e);
    const sim::SimReceiverTimeMessage m = rx->message_for(e);
    const auto t0 = std::chrono::steady_clock::now();
    if (!lost_at(k))
      clock.on_edge(e.edge_ns, ++sequence);
    if (!m.lost) {
      timing::ReceiverTime r;
      r.arrival_ns = m.arrival_ns;
      r.gps = GpsTime::from_ns(m.gps_ns);
      r.grade = timing::grade_of_novatel_time_status(m.time_status);
      clock.on_receiver_time(r);
    }
    model_ns +=
        std::chrono::duration<double, std::nano>(std::chrono::steady_clock::now() - t0).count();
    model_calls += 2;
    for (int probe = 0; probe < 10; ++probe) {
      const std::int64_t b = std::llround(e.nominal_ns) + 50'000'000 + probe * 100'000'000;
      clock.advance(b);
      const timing::GpsConversion g = clock.to_gps(b);
      const double err = truth.gps_error_ns(b, g.gps.ns());
      if (g.quality == timing::ClockQuality::kLocked) {
        if (locked_at < 0)
          locked_at = k;
        locked_errors.push_back(std::abs(err));
      } else if (g.quality == timing::ClockQuality::kHoldover) {
        worst_holdover_z = std::max(worst_holdover_z, std::abs(err) / g.sigma_ns);
      }
      if (probe == 5) {
        for (const Loss& l : losses) {
          const int into = k - l.from_s + 1;
          if (k >= l.from_s && k < l.to_s &&
              (into == 10 || into == 60 || into == 300 || into == 600))
            holdover.push_back(HoldoverRow{l.to_s - l.from_s, into, err, g.sigma_ns});
        }
      }
    }
  }
  const timing::PpsClockCounters& c = clock.counters();
  std::printf(
      "PPS clock model, %d s simulated: %.1f ppm, jitter +-%lld ns, random walk %.3f ns/s/sqrt(s), "
      "message loss %.1f %%, latency 20..200 ms, seed %llu\n",
      o.seconds, o.drift_ppm, static_cast<long long>(o.jitter_ns), o.walk_ns_per_s,
      100.0 * o.message_loss, static_cast<unsigned long long>(o.seed));
  std::printf("PPS lost at [1200, 1260) s and [2400, 3000) s\n");
  std::printf("locked after %d s (edge %d)\n", locked_at, locked_at);
  std::printf(
      "time error while locked (%zu probes, 10 per second): p50 %.0f ns, p99 %.0f ns, max %.0f "
      "ns\n",
      locked_errors.size(), percentile(locked_errors, 0.5), percentile(locked_errors, 0.99),
      locked_errors.empty() ? 0.0 : *std::max_element(locked_errors.begin(), locked_errors.end()));
  std::printf("holdover error growth (probe 0.55 s after the lost edge):\n");
  std::printf("  %-8s %-10s %14s %16s\n", "loss s", "into s", "error ns", "stated sigma ns");
  for (const HoldoverRow& r : holdover)
    std::printf("  %-8d %-10d %14.0f %16.0f\n", r.loss_s, r.into_s, r.error_ns, r.sigma_ns);
  std::printf("worst |error| / sigma in holdover: %.2f\n", worst_holdover_z);
  std::printf(
      "counters: accepted %llu, paired %llu, inferred %llu, missed seconds %llu, outliers %llu, "
      "steps %llu, ambiguous %llu\n",
      static_cast<unsigned long long>(c.accepted_edges),
      static_cast<unsigned long long>(c.paired_edges),
      static_cast<unsigned long long>(c.inferred_edges),
      static_cast<unsigned long long>(c.missed_seconds),
      static_cast<unsigned long long>(c.outlier_edges),
      static_cast<unsigned long long>(c.steps_detected),
      static_cast<unsigned long long>(c.ambiguous_pairs));
  std::printf("model cost: %.0f ns per on_edge/on_receiver_time call\n",
              model_ns / static_cast<double>(std::max<std::uint64_t>(model_calls, 1)));
  return 0;
}
