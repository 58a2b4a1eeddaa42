// The PPS clock model (estimator/timing) against the simulator's exact
// oscillator model: sim::SimPpsTimeline gives every edge's board time for the
// GPS second it marks and the board frequency over the following second
// (board time is piecewise linear in GPS time between edges), and
// sim::SimPpsTruth turns that into the true GPS time of any board time. The
// receiver time messages come from sim::SimReceiverTime (20..200 ms latency).
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <vector>

#include "gici/core/alloc_counter.hpp"
#include "gici/estimator/timing/pps_clock.hpp"
#include "gici/sim/sim_pps.hpp"
#include "gici/sim/sim_pps_timeline.hpp"

namespace gici::timing {
namespace {

constexpr std::int64_t kS = kNsPerSecond;
// GPS week 2400, 100000 s into the week: the second edge 0 marks.
const std::int64_t kFirstSecondNs = GpsTime::from_week_tow_ns(2400, 100'000 * kS).ns();

sim::SimPpsConfig oscillator(double drift_ppm, std::int64_t jitter_ns, double walk = 0.0) {
  sim::SimPpsConfig c;
  c.offset_ns = 5 * kS + 123'456;  // board time of the first edge
  c.jitter_ns = jitter_ns;
  c.drift_ppm = drift_ppm;
  c.random_walk_ns_per_s = walk;
  c.seed = 11;
  return c;
}

sim::SimReceiverTimeConfig receiver(double loss = 0.0) {
  sim::SimReceiverTimeConfig c;
  c.first_second_gps_ns = kFirstSecondNs;
  c.loss_probability = loss;
  return c;
}

std::int64_t nearest(std::mt19937_64& rng, std::int64_t board_ns) {
  return kFirstSecondNs + (board_ns / kS + static_cast<std::int64_t>(rng() % 3)) * kS;
}

ReceiverTime to_receiver_time(const sim::SimReceiverTimeMessage& m) {
  ReceiverTime r;
  r.arrival_ns = m.arrival_ns;
  r.gps = GpsTime::from_ns(m.gps_ns);
  r.grade = grade_of_novatel_time_status(m.time_status);
  return r;
}

// Runs the model on simulated seconds and measures it against the truth.
class Bench {
 public:
  explicit Bench(const sim::SimPpsConfig& pps, const sim::SimReceiverTimeConfig& rx = receiver(),
                 const PpsClockConfig& config = {})
      : clock(config),
        timeline(pps),
        truth(rx.first_second_gps_ns),
        messages(*sim::SimReceiverTime::create(rx)) {}

  // One second: edge k (when pps), then its message (when message and not lost).
  sim::SimPpsEdgeTruth second(bool pps = true, bool message = true) {
    const sim::SimPpsEdgeTruth e = timeline.next();
    truth.record(e);
    const sim::SimReceiverTimeMessage m = messages.message_for(e);
    if (pps)
      clock.on_edge(e.edge_ns, ++sequence);
    if (message && !m.lost)
      clock.on_receiver_time(to_receiver_time(m));
    last_message = m;
    return e;
  }
  // Error of to_gps() half a second after the edge (the model told the time).
  struct Probe {
    double error_ns;
    double sigma_ns;
    ClockQuality quality;
  };
  Probe probe_mid(const sim::SimPpsEdgeTruth& e) {
    const std::int64_t b = std::llround(e.nominal_ns) + kS / 2;
    clock.advance(b);
    const GpsConversion c = clock.to_gps(b);
    return Probe{truth.gps_error_ns(b, c.gps.ns()), c.sigma_ns, c.quality};
  }

  PpsClock clock;
  sim::SimPpsTimeline timeline;
  sim::SimPpsTruth truth;
  sim::SimReceiverTime messages;
  sim::SimReceiverTimeMessage last_message;
  std::uint64_t sequence = 0;
};

TEST(PpsClockGrade, GivenNovatelTimeStatusesThenFineCoarseAndUnusableFollowTheManual) {
  namespace s = novatel_time_status;
  EXPECT_EQ(grade_of_novatel_time_status(s::kFineSteering), ReceiverTimeGrade::kFine);
  EXPECT_EQ(grade_of_novatel_time_status(s::kFine), ReceiverTimeGrade::kFine);
  EXPECT_EQ(grade_of_novatel_time_status(s::kFineBackupSteering), ReceiverTimeGrade::kFine);
  EXPECT_EQ(grade_of_novatel_time_status(s::kFineAdjusting), ReceiverTimeGrade::kCoarse);
  EXPECT_EQ(grade_of_novatel_time_status(s::kCoarseSteering), ReceiverTimeGrade::kCoarse);
  EXPECT_EQ(grade_of_novatel_time_status(s::kFreewheeling), ReceiverTimeGrade::kCoarse);
  EXPECT_EQ(grade_of_novatel_time_status(s::kUnknown), ReceiverTimeGrade::kUnusable);
  EXPECT_EQ(grade_of_novatel_time_status(s::kApproximate), ReceiverTimeGrade::kUnusable);
  EXPECT_EQ(grade_of_novatel_time_status(s::kSatTime), ReceiverTimeGrade::kUnusable);
  EXPECT_EQ(grade_of_novatel_time_status(0), ReceiverTimeGrade::kUnusable);
}

TEST(PpsClock, GivenNothingYetThenUnsynchronisedWithInfiniteSigma) {
  PpsClock clock;
  EXPECT_EQ(clock.quality(), ClockQuality::kUnsynchronised);
  const GpsConversion c = clock.to_gps(123);
  EXPECT_EQ(c.quality, ClockQuality::kUnsynchronised);
  EXPECT_TRUE(std::isinf(c.sigma_ns));
}

// Convergence: 20 ppm, 100 ns jitter. The model locks after lock_edges (10)
// accepted edges; from then on every probe is within 1 us of the truth and
// within 3 sigma of the model's own uncertainty.
TEST(PpsClock, GivenTwentyPpmAndHundredNsJitterWhenConvergedThenErrorBelowOneMicrosecond) {
  Bench bench(oscillator(20.0, 100));
  std::int64_t locked_at_k = -1;
  double max_error_ns = 0.0;
  int beyond_3_sigma = 0;
  int probes = 0;
  for (int k = 0; k < 900; ++k) {
    const sim::SimPpsEdgeTruth e = bench.second();
    const Bench::Probe p = bench.probe_mid(e);
    if (locked_at_k < 0 && p.quality == ClockQuality::kLocked)
      locked_at_k = k;
    if (locked_at_k >= 0) {
      EXPECT_EQ(p.quality, ClockQuality::kLocked) << "k " << k;
      max_error_ns = std::max(max_error_ns, std::abs(p.error_ns));
      beyond_3_sigma += std::abs(p.error_ns) > 3.0 * p.sigma_ns ? 1 : 0;
      ++probes;
    }
  }
  // Edge 0 initialises; edges 1..9 are the rest of the 10; edge 9 is decided
  // when edge 10 arrives.
  EXPECT_GE(locked_at_k, 9);
  EXPECT_LE(locked_at_k, 12) << "convergence time ~10 s";
  EXPECT_LT(max_error_ns, 1000.0);
  EXPECT_LE(beyond_3_sigma, probes / 100);
  // The drift estimate is the simulated 20 ppm to better than 0.01 ppm.
  EXPECT_NEAR(bench.clock.snapshot().drift_ns_per_s, 20'000.0, 10.0);
  EXPECT_EQ(bench.clock.counters().accepted_edges, 900u - 1u);  // the last edge is pending
  EXPECT_EQ(bench.clock.counters().outlier_edges, 0u);
  EXPECT_EQ(bench.clock.counters().ambiguous_pairs, 0u);
  EXPECT_EQ(bench.clock.counters().steps_detected, 0u);
  std::printf("converged (kLocked) at edge %lld, max |error| after %.0f ns over %d probes\n",
              static_cast<long long>(locked_at_k), max_error_ns, probes);
}

TEST(PpsClock, GivenLockWhenConvertingBackAndForthThenRoundTripWithinOneNanosecond) {
  Bench bench(oscillator(-35.0, 50));
  for (int k = 0; k < 60; ++k)
    bench.second();
  const std::int64_t b = std::llround(bench.truth.size() > 0 ? 0.0 : 0.0) + 40 * kS + 777;
  const GpsConversion g = bench.clock.to_gps(b);
  const BoardConversion back = bench.clock.to_board(g.gps);
  EXPECT_NEAR(static_cast<double>(back.board_ns - b), 0.0, 1.0);
  EXPECT_EQ(back.quality, ClockQuality::kLocked);
  EXPECT_NEAR(back.sigma_ns, g.sigma_ns, 1e-3 * g.sigma_ns + 1.0);
  // to_board of a GPS second inside the run against the truth.
  const std::int64_t second = kFirstSecondNs + 30 * kS;
  EXPECT_LT(std::abs(bench.truth.board_error_ns(
                second, bench.clock.to_board(GpsTime::from_ns(second)).board_ns)),
            1000.0);
}

// Holdover: the PPS line is lost (receiver messages still arrive) for 10 s,
// 60 s and 600 s after 300 s of lock.
//
// (1) The oscillator of the brief: 20 ppm, 100 ns jitter, no frequency noise.
// The true error stays within 3 sigma at every second of the loss.
TEST(PpsClockHoldover, GivenConstantTwentyPpmWhenPpsLostThenErrorWithinThreeSigmaAndRelocks) {
  for (const int loss_s : {10, 60, 600}) {
    Bench bench(oscillator(20.0, 100));
    for (int k = 0; k < 300; ++k)
      bench.second();
    ASSERT_EQ(bench.clock.quality(), ClockQuality::kLocked);
    Bench::Probe last{};
    for (int k = 0; k < loss_s; ++k) {
      last = bench.probe_mid(bench.second(/*pps=*/false));
      EXPECT_LE(std::abs(last.error_ns), 3.0 * last.sigma_ns) << loss_s << " s loss, second " << k;
      if (k >= 3) {
        EXPECT_EQ(last.quality, ClockQuality::kHoldover) << "second " << k << " of the loss";
      }
    }
    std::printf("constant 20 ppm, PPS lost %d s: error %.0f ns, stated sigma %.0f ns\n", loss_s,
                last.error_ns, last.sigma_ns);
    // PPS back: the first edge is accepted (no step) and the model is locked again.
    for (int k = 0; k < 5; ++k)
      bench.second();
    const Bench::Probe p = bench.probe_mid(bench.second());
    EXPECT_EQ(p.quality, ClockQuality::kLocked);
    EXPECT_LT(std::abs(p.error_ns), 1000.0);
    EXPECT_EQ(bench.clock.counters().steps_detected, 0u);
    EXPECT_EQ(bench.clock.counters().outlier_edges, 0u);
    EXPECT_EQ(bench.clock.counters().missed_seconds, static_cast<std::uint64_t>(loss_s));
  }
}

// (2) The oscillator has a frequency random walk equal to the model's q2
// (3 (ns/s)^2/s: 1.732 ns/s per sqrt(s)) on top of 20 ppm, so the stated
// sigma is a claim about a random error, checked over 50 seeds per loss
// length: the RMS of error/sigma at the end of the loss lies in [0.7, 1.3]
// (50 samples of a unit Gaussian: 1 +- 0.1 at 1 sigma), at most two of the 50
// end-of-loss errors are beyond 3 sigma (0.135 expected), and at most 10 % of
// the paths ever leave 3 sigma during the loss (the maximum over a path
// exceeds 3 sigma more often than one sample does). The stated sigma at 600 s
// is sqrt(q2 tau^3 / 3) ~ 14.7 us plus the drift uncertainty at the start.
TEST(PpsClockHoldover, GivenFrequencyRandomWalkWhenPpsLostThenStatedSigmaHoldsOverSeeds) {
  for (const int loss_s : {10, 60, 600}) {
    int probes = 0;
    int beyond = 0;
    int paths_beyond = 0;
    int end_beyond = 0;
    double end_z2 = 0.0;
    double end_abs_error = 0.0;
    double end_sigma = 0.0;
    constexpr int kSeeds = 50;
    for (int seed = 1; seed <= kSeeds; ++seed) {
      sim::SimPpsConfig pps = oscillator(20.0, 100, std::sqrt(3.0));
      pps.seed = static_cast<std::uint64_t>(seed);
      Bench bench(pps);
      for (int k = 0; k < 300; ++k)
        bench.second();
      Bench::Probe last{};
      bool left = false;
      for (int k = 0; k < loss_s; ++k) {
        last = bench.probe_mid(bench.second(/*pps=*/false));
        ++probes;
        const bool out = std::abs(last.error_ns) > 3.0 * last.sigma_ns;
        beyond += out ? 1 : 0;
        left = left || out;
      }
      paths_beyond += left ? 1 : 0;
      const double z = last.error_ns / last.sigma_ns;
      end_z2 += z * z;
      end_beyond += std::abs(z) > 3.0 ? 1 : 0;
      end_abs_error += std::abs(last.error_ns) / kSeeds;
      end_sigma = last.sigma_ns;
      bench.second();
      bench.second();
      EXPECT_EQ(bench.probe_mid(bench.second()).quality, ClockQuality::kLocked);
      EXPECT_EQ(bench.clock.counters().steps_detected, 0u);
    }
    const double rms_z = std::sqrt(end_z2 / kSeeds);
    std::printf(
        "random walk, PPS lost %d s: mean |error| %.0f ns, stated sigma %.0f ns, RMS z %.2f, "
        "%d/%d probes and %d/%d paths beyond 3 sigma\n",
        loss_s, end_abs_error, end_sigma, rms_z, beyond, probes, paths_beyond, kSeeds);
    EXPECT_GE(rms_z, 0.7) << loss_s << " s";
    EXPECT_LE(rms_z, 1.3) << loss_s << " s";
    EXPECT_LE(end_beyond, 2) << loss_s << " s";
    EXPECT_LE(paths_beyond, kSeeds / 10) << loss_s << " s";
    if (loss_s == 600) {
      EXPECT_GT(end_sigma, 14'000.0);
      EXPECT_LT(end_sigma, 17'000.0);
    }
  }
}

// A board clock step of +250 us: refused for step_edges (3) edges, then the
// offset is re-initialised (frequency kept), the step is counted and the
// model locks again.
TEST(PpsClock, GivenLockWhenBoardClockStepsThenStepDetectedCountedAndRecovered) {
  sim::SimPpsConfig pps = oscillator(20.0, 100);
  pps.step_at_ns = pps.offset_ns + 200 * kS;
  pps.step_ns = 250'000;
  Bench bench(pps);
  bool saw_step_quality = false;
  std::int64_t step_k = -1;
  for (int k = 0; k < 400; ++k) {
    const sim::SimPpsEdgeTruth e = bench.second();
    if (e.stepped && step_k < 0)
      step_k = k;
    const Bench::Probe p = bench.probe_mid(e);
    saw_step_quality = saw_step_quality || p.quality == ClockQuality::kStepDetected;
    if (k > step_k + 20 && step_k >= 0) {
      EXPECT_EQ(p.quality, ClockQuality::kLocked) << "k " << k;
      EXPECT_LT(std::abs(p.error_ns), 1000.0) << "k " << k;
    }
  }
  ASSERT_EQ(step_k, 200);
  EXPECT_TRUE(saw_step_quality);
  EXPECT_EQ(bench.clock.counters().steps_detected, 1u);
  EXPECT_EQ(bench.clock.counters().outlier_edges, 3u);
  EXPECT_NEAR(bench.clock.last_step().step_ns, 250'000.0, 1'000.0);
  EXPECT_NEAR(bench.clock.snapshot().drift_ns_per_s, 20'000.0, 10.0);
}

// GPS time jumps by +1 s (the receiver names every second one too late):
// three refused pairs (whole-second residuals) then re-initialised on the new
// labels.
TEST(PpsClock, GivenLockWhenReceiverTimeJumpsThenStepDetectedAndModelFollows) {
  Bench bench(oscillator(20.0, 100));
  for (int k = 0; k < 100; ++k)
    bench.second();
  for (int k = 0; k < 50; ++k) {
    const sim::SimPpsEdgeTruth e = bench.timeline.next();
    bench.truth.record(e);
    sim::SimReceiverTimeMessage m = bench.messages.message_for(e);
    m.gps_ns += kS;
    bench.clock.on_edge(e.edge_ns, ++bench.sequence);
    bench.clock.on_receiver_time(to_receiver_time(m));
  }
  EXPECT_EQ(bench.clock.counters().steps_detected, 1u);
  EXPECT_EQ(bench.clock.counters().wrong_second_pairs, 3u);
  // One GPS second is 1 s + 20 us of board time.
  EXPECT_NEAR(bench.clock.last_step().step_ns, -1e9 - 20'000.0, 1e3);
  // The model now follows the receiver's labels: one second ahead of the truth.
  const std::int64_t b = std::llround(bench.timeline.next().nominal_ns) - kS / 2;
  EXPECT_NEAR(bench.truth.gps_error_ns(b, bench.clock.to_gps(b).gps.ns()), 1e9, 1e3);
}

// Missed edges: two edges missing (a 3 s gap between accepted edges) are two
// missed seconds, not a frequency change.
TEST(PpsClock, GivenMissedEdgesThenGapIsMissedSecondsNotAFrequencyChange) {
  Bench bench(oscillator(20.0, 100));
  for (int k = 0; k < 120; ++k)
    bench.second();
  const double drift_before = bench.clock.snapshot().drift_ns_per_s;
  bench.second(/*pps=*/false);
  bench.second(/*pps=*/false);
  for (int k = 0; k < 10; ++k) {
    const Bench::Probe p = bench.probe_mid(bench.second());
    EXPECT_LT(std::abs(p.error_ns), 1000.0);
    // The first probe is 3.5 s after the last accepted edge (holdover_after 3 s).
    EXPECT_EQ(p.quality, k == 0 ? ClockQuality::kHoldover : ClockQuality::kLocked) << k;
  }
  EXPECT_EQ(bench.clock.counters().missed_seconds, 2u);
  EXPECT_NEAR(bench.clock.snapshot().drift_ns_per_s, drift_before, 5.0);
  EXPECT_EQ(bench.clock.counters().outlier_edges, 0u);
  EXPECT_EQ(bench.clock.counters().unpaired_edges, 0u);
}

// Edges whose message was lost get their second from the prediction once
// the model is good to 1 ms.
TEST(PpsClock, GivenLostMessagesWhenLockedThenEdgesInferTheirSecond) {
  Bench bench(oscillator(20.0, 100), receiver(0.3));
  double max_error_ns = 0.0;
  for (int k = 0; k < 600; ++k) {
    const Bench::Probe p = bench.probe_mid(bench.second());
    if (k > 60)
      max_error_ns = std::max(max_error_ns, std::abs(p.error_ns));
  }
  const PpsClockCounters& c = bench.clock.counters();
  EXPECT_GT(c.inferred_edges, 100u);
  EXPECT_EQ(c.spurious_edges, 0u);
  EXPECT_EQ(c.inferred_edges + c.paired_edges + c.unpaired_edges, 599u);
  EXPECT_LT(max_error_ns, 1000.0);
}

// Every message delivered twice, and every fifth one before its edge: the
// copies are counted, nothing is refused, the accuracy is unchanged.
TEST(PpsClock, GivenDuplicatedAndReorderedMessagesThenCountedAndAccuracyKept) {
  Bench bench(oscillator(20.0, 100));
  double max_error_ns = 0.0;
  for (int k = 0; k < 300; ++k) {
    const sim::SimPpsEdgeTruth e = bench.timeline.next();
    bench.truth.record(e);
    const ReceiverTime m = to_receiver_time(bench.messages.message_for(e));
    if (k % 5 == 0) {
      bench.clock.on_receiver_time(m);  // delivered before the edge call
      bench.clock.on_edge(e.edge_ns, ++bench.sequence);
    } else {
      bench.clock.on_edge(e.edge_ns, ++bench.sequence);
      bench.clock.on_receiver_time(m);
    }
    bench.clock.on_receiver_time(m);
    const Bench::Probe p = bench.probe_mid(e);
    if (k > 20)
      max_error_ns = std::max(max_error_ns, std::abs(p.error_ns));
  }
  const PpsClockCounters& c = bench.clock.counters();
  EXPECT_EQ(c.duplicate_messages, 299u);  // the last edge is still pending
  EXPECT_EQ(c.paired_edges, 299u);
  EXPECT_EQ(c.ambiguous_pairs, 0u);
  EXPECT_EQ(c.outlier_edges + c.wrong_second_pairs + c.stale_pairs, 0u);
  EXPECT_LT(max_error_ns, 1000.0);
}

// A message delivered only after the next edge was processed arrives for an
// edge already decided: counted late (the edge inferred its second).
TEST(PpsClock, GivenMessageDeliveredAfterTheNextEdgeThenCountedLate) {
  Bench bench(oscillator(20.0, 100));
  for (int k = 0; k < 60; ++k)
    bench.second();
  const sim::SimPpsEdgeTruth e = bench.timeline.next();
  bench.truth.record(e);
  const ReceiverTime late = to_receiver_time(bench.messages.message_for(e));
  bench.clock.on_edge(e.edge_ns, ++bench.sequence);
  bench.second();  // edge k + 1 and its message
  bench.clock.on_receiver_time(late);
  EXPECT_EQ(bench.clock.counters().late_messages, 1u);
  EXPECT_EQ(bench.clock.counters().inferred_edges, 1u);
  EXPECT_EQ(bench.clock.counters().outlier_edges, 0u);
}

// Wrong pairings: (a) a message naming second k arriving 1.1 s after edge k
// falls into the window of edge k + 1: refused (edge k took second k from the
// prediction, so the pair is stale);
// (b) two messages naming different seconds in one window: refused as
// ambiguous; (c) a glitch edge 300 ms after a real one: refused as spurious.
TEST(PpsClock, GivenWrongPairingsThenRefusedAndCounted) {
  Bench bench(oscillator(20.0, 100));
  for (int k = 0; k < 100; ++k)
    bench.second();
  // (a)
  {
    const sim::SimPpsEdgeTruth e = bench.timeline.next();
    bench.truth.record(e);
    ReceiverTime m = to_receiver_time(bench.messages.message_for(e));
    bench.clock.on_edge(e.edge_ns, ++bench.sequence);
    const sim::SimPpsEdgeTruth e2 = bench.timeline.next();
    bench.truth.record(e2);
    bench.messages.message_for(e2);  // lost
    bench.clock.on_edge(e2.edge_ns, ++bench.sequence);
    m.arrival_ns = e.edge_ns + 1'100 * kNsPerMs;
    bench.clock.on_receiver_time(m);
  }
  bench.second();
  // Edge k had already taken second k from the prediction: the pair is stale.
  EXPECT_EQ(bench.clock.counters().stale_pairs, 1u);
  EXPECT_EQ(bench.clock.counters().inferred_edges, 1u);
  // (b)
  {
    const sim::SimPpsEdgeTruth e = bench.timeline.next();
    bench.truth.record(e);
    ReceiverTime m = to_receiver_time(bench.messages.message_for(e));
    bench.clock.on_edge(e.edge_ns, ++bench.sequence);
    bench.clock.on_receiver_time(m);
    m.gps += Duration::from_whole_seconds(7);
    m.arrival_ns += 5 * kNsPerMs;
    bench.clock.on_receiver_time(m);
  }
  bench.second();
  EXPECT_EQ(bench.clock.counters().ambiguous_pairs, 1u);
  // (c)
  {
    const sim::SimPpsEdgeTruth e = bench.second();
    bench.clock.on_edge(e.edge_ns + 300 * kNsPerMs, ++bench.sequence);
  }
  for (int k = 0; k < 5; ++k) {
    const Bench::Probe p = bench.probe_mid(bench.second());
    EXPECT_LT(std::abs(p.error_ns), 1000.0);
    EXPECT_EQ(p.quality, ClockQuality::kLocked);
  }
  EXPECT_EQ(bench.clock.counters().spurious_edges, 1u);
  EXPECT_EQ(bench.clock.counters().steps_detected, 0u);
  EXPECT_EQ(bench.clock.counters().outlier_edges, 0u);
}

TEST(PpsClock, GivenDuplicateAndLateEdgesThenCountedAndIgnored) {
  Bench bench(oscillator(20.0, 100));
  for (int k = 0; k < 30; ++k)
    bench.second();
  const sim::SimPpsEdgeTruth e = bench.second();
  bench.clock.on_edge(e.edge_ns, bench.sequence);               // the same edge again
  bench.clock.on_edge(e.edge_ns - 5 * kS, bench.sequence - 5);  // long decided
  EXPECT_EQ(bench.clock.counters().duplicate_edges, 1u);
  EXPECT_EQ(bench.clock.counters().late_edges, 1u);
  const Bench::Probe p = bench.probe_mid(bench.second());
  EXPECT_LT(std::abs(p.error_ns), 1000.0);
}

// Receiver time without any PPS: kCoarse, good to the latency spread.
TEST(PpsClock, GivenReceiverTimeWithoutPpsThenCoarse) {
  Bench bench(oscillator(20.0, 100));
  double max_error_ns = 0.0;
  for (int k = 0; k < 100; ++k) {
    const Bench::Probe p = bench.probe_mid(bench.second(/*pps=*/false));
    EXPECT_EQ(p.quality, ClockQuality::kCoarse);
    EXPECT_DOUBLE_EQ(std::round(p.sigma_ns / 1e6), 60.0);
    max_error_ns = std::max(max_error_ns, std::abs(p.error_ns));
  }
  // Latency 20..200 ms against the configured 110 ms: |error| <= 90 ms + drift.
  EXPECT_LT(max_error_ns, 91e6);
  EXPECT_GT(max_error_ns, 30e6);
  EXPECT_FALSE(bench.clock.snapshot().has_fine);
  EXPECT_EQ(bench.clock.counters().accepted_edges, 0u);
  // Every message but the newest two (still pending) went unmatched, counted.
  EXPECT_EQ(bench.clock.counters().unmatched_messages, 98u);
}

// A coarse-grade receiver (COARSESTEERING) with PPS: never paired.
TEST(PpsClock, GivenCoarseGradeMessagesWithPpsThenNotPairedAndCoarse) {
  sim::SimReceiverTimeConfig rx = receiver();
  rx.time_status = novatel_time_status::kCoarseSteering;
  Bench bench(oscillator(20.0, 100), rx);
  Bench::Probe p{};
  for (int k = 0; k < 30; ++k)
    p = bench.probe_mid(bench.second());
  EXPECT_EQ(p.quality, ClockQuality::kCoarse);
  EXPECT_EQ(bench.clock.counters().coarse_messages, 30u);
  EXPECT_EQ(bench.clock.counters().paired_edges, 0u);
  EXPECT_EQ(bench.clock.counters().unpaired_edges, 29u);
}

TEST(PpsClock, GivenSteadyStateThenNoAllocationPerEdgeMessageOrQuery) {
  ASSERT_TRUE(alloc::hook_installed());
  sim::SimPpsConfig pps = oscillator(20.0, 100);
  sim::SimPpsTimeline timeline(pps);
  sim::SimReceiverTime rx = *sim::SimReceiverTime::create(receiver(0.1));
  // Precompute the inputs so that only the model runs under the mark.
  std::vector<sim::SimPpsEdgeTruth> edges;
  std::vector<sim::SimReceiverTimeMessage> messages;
  for (int k = 0; k < 600; ++k) {
    edges.push_back(timeline.next());
    messages.push_back(rx.message_for(edges.back()));
  }
  PpsClock clock;
  double sum_ns = 0.0;
  alloc::Mark mark;
  for (std::size_t k = 0; k < edges.size(); ++k) {
    if (k < 300 || k > 320)  // a PPS loss too
      clock.on_edge(edges[k].edge_ns, k + 1);
    if (!messages[k].lost)
      clock.on_receiver_time(to_receiver_time(messages[k]));
    const GpsConversion g = clock.to_gps(edges[k].edge_ns + 400 * kNsPerMs);
    sum_ns += g.sigma_ns + static_cast<double>(clock.to_board(g.gps).board_ns % 7);
  }
  EXPECT_EQ(mark.thread_allocations(), 0u);
  EXPECT_GT(sum_ns, 0.0);
  EXPECT_EQ(clock.quality(), ClockQuality::kLocked);
}

// Arbitrary inputs (extreme board and GPS times, garbage sequences, every
// grade, calls in any order): never a crash or undefined behaviour (the
// sanitizer builds run this), sigma never NaN, the quality always one of the
// six.
TEST(PpsClock, GivenArbitraryInputsThenOutputsStayDefined) {
  std::mt19937_64 rng(42);
  constexpr std::int64_t kMin = std::numeric_limits<std::int64_t>::min();
  constexpr std::int64_t kMax = std::numeric_limits<std::int64_t>::max();
  const std::array<std::int64_t, 8> extremes = {kMin, kMin + 1, -1,   0,
                                                1,    kMax - 1, kMax, kFirstSecondNs};
  auto value = [&](std::int64_t base) {
    if (rng() % 4 == 0)
      return extremes[rng() % extremes.size()];
    std::int64_t v = 0;
    if (__builtin_add_overflow(base, static_cast<std::int64_t>(rng() % (20 * kS)) - 10 * kS, &v))
      return base > 0 ? kMax : kMin;
    return v;
  };
  PpsClock clock;
  std::int64_t board = 50 * kS;
  for (int i = 0; i < 50'000; ++i) {
    board += static_cast<std::int64_t>(rng() % kS);
    const std::int64_t b = value(board);
    switch (rng() % 5) {
      case 0:
        clock.on_edge(b, rng() % 8);
        break;
      case 1: {
        ReceiverTime m;
        m.arrival_ns = b;
        m.gps = GpsTime::from_ns(rng() % 2 ? value(kFirstSecondNs + board) : nearest(rng, board));
        m.grade = static_cast<ReceiverTimeGrade>(rng() % 3);
        m.receiver_clock_offset_ns = rng() % 8 == 0 ? value(0) : 0;
        clock.on_receiver_time(m);
        break;
      }
      case 2:
        clock.advance(b);
        break;
      default: {
        const GpsConversion g = clock.to_gps(b);
        ASSERT_FALSE(std::isnan(g.sigma_ns));
        ASSERT_LE(static_cast<int>(g.quality), static_cast<int>(ClockQuality::kStepDetected));
        const BoardConversion back = clock.to_board(GpsTime::from_ns(value(g.gps.ns())));
        ASSERT_FALSE(std::isnan(back.sigma_ns));
      }
    }
  }
  const PpsClockCounters& c = clock.counters();
  EXPECT_GT(c.edges + c.messages, 10'000u);
}

}  // namespace
}  // namespace gici::timing
