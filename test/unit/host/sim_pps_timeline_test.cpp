// The board oscillator model of the simulated PPS line (sim_pps_timeline.hpp)
// and the receiver time messages that go with it.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <vector>

#include "gici/sim/sim_clock.hpp"
#include "gici/sim/sim_pps.hpp"
#include "gici/sim/sim_pps_timeline.hpp"

namespace gici::sim {
namespace {

constexpr std::int64_t kS = 1'000'000'000;

TEST(SimPpsTimeline, GivenNoOscillatorErrorThenEdgesAreOffsetPlusKPeriodWithTheOldJitterDraws) {
  SimPpsConfig config{kS, 250'000'000, 20, 9};
  SimPpsTimeline timeline(config);
  // The jitter draw SimPps has always made: rng() % (2 j + 1) - j from mt19937_64(seed).
  std::mt19937_64 rng(9);
  for (std::int64_t k = 0; k < 1000; ++k) {
    const SimPpsEdgeTruth e = timeline.next();
    EXPECT_EQ(e.k, k);
    EXPECT_EQ(e.nominal_ns, static_cast<double>(250'000'000 + k * kS));
    EXPECT_EQ(e.edge_ns, 250'000'000 + k * kS + static_cast<std::int64_t>(rng() % 41) - 20);
    EXPECT_EQ(e.frequency_ns_per_s, 0.0);
    EXPECT_FALSE(e.stepped);
  }
}

TEST(SimPpsTimeline, GivenTwentyPpmThenEachSecondLastsOneSecondPlusTwentyMicroseconds) {
  SimPpsConfig config;
  config.offset_ns = 3 * kS;
  config.drift_ppm = 20.0;
  SimPpsTimeline timeline(config);
  SimPpsEdgeTruth e;
  for (int k = 0; k <= 3600; ++k)
    e = timeline.next();
  // After 3600 GPS seconds the board clock has run 3600 s + 72 ms.
  EXPECT_NEAR(e.nominal_ns, 3.0e9 + 3600.0e9 + 72.0e6, 1e-3);
  EXPECT_EQ(e.edge_ns, std::llround(e.nominal_ns));
  EXPECT_DOUBLE_EQ(e.frequency_ns_per_s, 20'000.0);
}

TEST(SimPpsTimeline, GivenDriftRateThenBoardTimeDeviationIsQuadratic) {
  SimPpsConfig config;
  config.drift_ppm = -10.0;
  config.drift_rate_ppm_per_s = 0.001;
  SimPpsTimeline timeline(config);
  SimPpsEdgeTruth e;
  const int n = 1000;
  for (int k = 0; k <= n; ++k)
    e = timeline.next();
  // sum_{i<n} 1e3 (drift + rate i) = 1e3 (drift n + rate n (n - 1) / 2)
  const double expected = 1e3 * (-10.0 * n + 0.001 * n * (n - 1) / 2.0);
  EXPECT_NEAR(e.nominal_ns - n * 1e9, expected, 1e-3);
  EXPECT_NEAR(e.frequency_ns_per_s, 1e3 * (-10.0 + 0.001 * n), 1e-9);
}

TEST(SimPpsTimeline, GivenRandomWalkThenFrequencyIncrementsHaveTheConfiguredSigma) {
  SimPpsConfig config;
  config.random_walk_ns_per_s = 2.0;
  config.seed = 5;
  SimPpsTimeline timeline(config);
  double previous = timeline.next().frequency_ns_per_s;
  double sum = 0.0;
  double sum2 = 0.0;
  const int n = 20000;
  for (int k = 0; k < n; ++k) {
    const double f = timeline.next().frequency_ns_per_s;
    sum += f - previous;
    sum2 += (f - previous) * (f - previous);
    previous = f;
  }
  const double mean = sum / n;
  const double sigma = std::sqrt(sum2 / n - mean * mean);
  EXPECT_NEAR(sigma, 2.0, 0.05);  // 1/sqrt(2n) relative: 0.5 % at 1 sigma
  EXPECT_NEAR(mean, 0.0, 0.05);
  // The same seed gives the same walk; another seed another.
  SimPpsTimeline again(config);
  config.seed = 6;
  SimPpsTimeline other(config);
  double a = 0.0;
  double b = 0.0;
  double c = 0.0;
  for (int k = 0; k < 100; ++k) {
    a = again.next().nominal_ns;
    b = other.next().nominal_ns;
  }
  SimPpsTimeline first(SimPpsConfig{kS, 0, 0, 5, 0.0, 0.0, 2.0});
  for (int k = 0; k < 100; ++k)
    c = first.next().nominal_ns;
  EXPECT_EQ(a, c);
  EXPECT_NE(a, b);
}

TEST(SimPpsTimeline, GivenBoardClockStepThenEdgesFromTheStepOnAreShifted) {
  SimPpsConfig config;
  config.drift_ppm = 5.0;
  config.step_at_ns = 10 * kS + kS / 2;
  config.step_ns = -300'000;
  SimPpsTimeline timeline(config);
  for (int k = 0; k < 20; ++k) {
    const SimPpsEdgeTruth e = timeline.next();
    const double stepless = k * 1e9 + k * 5'000.0;
    EXPECT_EQ(e.stepped, k >= 11) << k;
    EXPECT_NEAR(e.nominal_ns, stepless + (k >= 11 ? -300'000.0 : 0.0), 1e-3) << k;
  }
}

TEST(SimPpsTimeline, GivenBadOscillatorFieldsThenCreateRefusesThem) {
  SimClock clock(ClockMode::kStepped, 0);
  SimPpsConfig c;
  c.drift_ppm = std::nan("");
  EXPECT_FALSE(SimPps::create("pps", clock, c).ok());
  c = SimPpsConfig{};
  c.random_walk_ns_per_s = -1.0;
  EXPECT_FALSE(SimPps::create("pps", clock, c).ok());
  c = SimPpsConfig{};
  c.step_ns = -kS / 2;
  EXPECT_FALSE(SimPps::create("pps", clock, c).ok());
  c = SimPpsConfig{};
  c.drift_ppm = 50.0;
  c.drift_rate_ppm_per_s = 0.01;
  c.random_walk_ns_per_s = 1.0;
  c.step_ns = 1000;
  EXPECT_TRUE(SimPps::create("pps", clock, c).ok());
}

// SimPps on the simulated clock gives exactly the timeline's edges.
TEST(SimPps, GivenDriftJitterAndStepThenEdgesAreTheTimelines) {
  SimPpsConfig config{kS, kS / 4, 100, 3};
  config.drift_ppm = 20.0;
  config.random_walk_ns_per_s = 1.0;
  config.step_at_ns = 30 * kS;
  config.step_ns = 250'000;
  SimClock clock(ClockMode::kStepped, 0);
  auto pps = SimPps::create("pps", clock, config);
  ASSERT_TRUE(pps.ok()) << pps.error().message();
  SimPpsTimeline timeline(config);
  for (std::uint64_t k = 0; k < 60; ++k) {
    const SimPpsEdgeTruth e = timeline.next();
    ASSERT_TRUE(clock.advance_to(e.edge_ns + 1).ok());
    auto edge = (*pps)->wait_edge(0);
    ASSERT_TRUE(edge.ok()) << edge.error().message();
    EXPECT_EQ(edge->t_ns, e.edge_ns);
    EXPECT_EQ(edge->sequence, k + 1);
  }
}

TEST(SimReceiverTime, GivenEdgesThenMessagesNameTheirSecondAfterTheConfiguredLatency) {
  SimPpsConfig pps;
  pps.drift_ppm = 20.0;
  SimPpsTimeline timeline(pps);
  SimReceiverTimeConfig config;
  config.first_second_gps_ns = 1'000'000 * kS;
  config.loss_probability = 0.1;
  auto rx = SimReceiverTime::create(config);
  ASSERT_TRUE(rx.ok()) << rx.error().message();
  int lost = 0;
  std::int64_t min_latency = kS;
  std::int64_t max_latency = 0;
  const int n = 5000;
  for (int k = 0; k < n; ++k) {
    const SimPpsEdgeTruth e = timeline.next();
    const SimReceiverTimeMessage m = rx->message_for(e);
    EXPECT_EQ(m.gps_ns, config.first_second_gps_ns + k * kS);
    EXPECT_EQ(m.time_status, 180);
    const std::int64_t latency = m.arrival_ns - std::llround(e.nominal_ns);
    min_latency = std::min(min_latency, latency);
    max_latency = std::max(max_latency, latency);
    lost += m.lost ? 1 : 0;
  }
  EXPECT_GE(min_latency, 20'000'000);
  EXPECT_LT(min_latency, 21'000'000);
  EXPECT_LE(max_latency, 200'000'000);
  EXPECT_GT(max_latency, 199'000'000);
  EXPECT_NEAR(lost, n / 10, 75);  // binomial sigma 21
}

TEST(SimReceiverTime, GivenBadConfigThenCreateRefusesIt) {
  SimReceiverTimeConfig c;
  c.latency_max_ns = c.latency_min_ns - 1;
  EXPECT_FALSE(SimReceiverTime::create(c).ok());
  c = SimReceiverTimeConfig{};
  c.loss_probability = 1.5;
  EXPECT_FALSE(SimReceiverTime::create(c).ok());
  c = SimReceiverTimeConfig{};
  c.first_second_gps_ns = 123;
  EXPECT_FALSE(SimReceiverTime::create(c).ok());
}

}  // namespace
}  // namespace gici::sim
