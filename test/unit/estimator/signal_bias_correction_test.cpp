// Satellite signal biases taken off PPP's observables (signal_bias_correction.hpp):
// hand-made Bias-SINEX sets (DSB, OSB) and SSR code biases on known observations.
#include "gici/estimator/gnss/signal_bias_correction.hpp"

#include <gtest/gtest.h>

#include "gici/core/constants.hpp"
#include "gici/core/ssr.hpp"
#include "gici/estimator/gnss/ephemeris_store.hpp"
#include "gici/estimator/gnss/ssr_states.hpp"

namespace gici::gnss {
namespace {

const GpsTime kT0 = GpsTime::from_civil_unchecked(CivilTime{2021, 9, 22, 0, 0, 0});
const SatId kG01{GnssSystem::kGps, 1};
const SatId kG02{GnssSystem::kGps, 2};
const SatId kE05{GnssSystem::kGalileo, 5};

ObservationType code(char band, char attribute) {
  return ObservationType{ObservationKind::kCode,
                         SignalCode{static_cast<std::uint8_t>(band - '0'), attribute}};
}
ObservationType phase(char band, char attribute) {
  return ObservationType{ObservationKind::kPhase,
                         SignalCode{static_cast<std::uint8_t>(band - '0'), attribute}};
}

SignalBias sat_bias(BiasKind kind, SatId sat, ObservationType o1, std::optional<ObservationType> o2,
                    double value, BiasUnit unit = BiasUnit::kNanoseconds) {
  SignalBias b;
  b.kind = kind;
  b.system = sat.system;
  b.sat = sat;
  b.obs1 = o1;
  b.obs2 = o2;
  b.start = kT0;
  b.end = kT0 + Duration::from_days(1);
  b.unit = unit;
  b.value = value;
  return b;
}

TEST(SignalBiasCorrection,
     GivenADsbC1cC1wWhenAC1cPseudorangeIsCorrectedThenItIsReferredToTheC1wOfTheClocks) {
  SignalBiasSet set;
  // DSB(C1C, C1W) = B(C1C) - B(C1W) = -0.9914 ns for G01; C1W-C2W-only for G02.
  set.add(sat_bias(BiasKind::kDsb, kG01, code('1', 'C'), code('1', 'W'), -0.9914));
  set.add(sat_bias(BiasKind::kDsb, kG02, code('1', 'W'), code('1', 'C'), 2.0));
  set.finalize();
  const SignalBiasCorrection c(set);
  const GpsTime t = kT0 + Duration::from_hours(6);
  // A C1C pseudorange of 21,000,000.000 m observed: C1W-equivalent is
  // P - c DSB = 21,000,000.000 + 0.9914e-9 c = 21,000,000.2972 m.
  const double observed_m = 21'000'000.0;
  double b = 0.0;
  ASSERT_EQ(c.code_bias_m(kG01, SignalCode{1, 'C'}, t, &b), BiasApplied::kDsb);
  EXPECT_NEAR(observed_m - b, 21'000'000.0 + 0.9914e-9 * kSpeedOfLight_m_s, 1e-9);
  EXPECT_NEAR(observed_m - b, 21'000'000.2972, 1e-4);
  // Only DSB(C1W, C1C) given: P - c B(C1C) + c B(C1W) = P + c DSB(C1W, C1C).
  ASSERT_EQ(c.code_bias_m(kG02, SignalCode{1, 'C'}, t, &b), BiasApplied::kDsb);
  EXPECT_NEAR(b, -2.0e-9 * kSpeedOfLight_m_s, 1e-12);
  // The clock's own reference signal needs nothing.
  ASSERT_EQ(c.code_bias_m(kG01, SignalCode{1, 'W'}, t, &b), BiasApplied::kReference);
  EXPECT_EQ(b, 0.0);
  // C2L with no DSB to C2W while the set has GPS code biases: missing.
  EXPECT_EQ(c.code_bias_m(kG01, SignalCode{2, 'L'}, t, &b), BiasApplied::kMissing);
  // Outside the window: missing too.
  EXPECT_EQ(c.code_bias_m(kG01, SignalCode{1, 'C'}, kT0 + Duration::from_days(2), &b),
            BiasApplied::kMissing);
  // Galileo: the set has nothing for the system.
  EXPECT_EQ(c.code_bias_m(kE05, SignalCode{1, 'C'}, t, &b), BiasApplied::kNone);
  // No phase biases in the set: the phase is used as observed.
  EXPECT_EQ(c.phase_bias_cycles(kG01, SignalCode{1, 'C'}, t, 0.19, &b), BiasApplied::kNone);
  EXPECT_FALSE(c.has_phase_biases());
  EXPECT_EQ(clock_reference_signal(GnssSystem::kGps, 2), (SignalCode{2, 'W'}));
  EXPECT_EQ(clock_reference_signal(GnssSystem::kGalileo, 5), (SignalCode{5, 'Q'}));
}

TEST(SignalBiasCorrection, GivenCodeAndPhaseOsbsWhenCorrectedThenEachIsSubtractedInItsUnit) {
  SignalBiasSet set;
  set.add(sat_bias(BiasKind::kOsb, kG01, code('1', 'C'), std::nullopt, 3.0));
  set.add(sat_bias(BiasKind::kDsb, kG01, code('1', 'C'), code('1', 'W'), -0.9914));
  set.add(sat_bias(BiasKind::kOsb, kG01, phase('1', 'C'), std::nullopt, 0.25, BiasUnit::kCycles));
  set.add(sat_bias(BiasKind::kOsb, kG01, phase('2', 'W'), std::nullopt, 0.5));  // ns
  set.finalize();
  const SignalBiasCorrection c(set);
  const GpsTime t = kT0 + Duration::from_hours(1);
  double b = 0.0;
  // The OSB wins over the DSB.
  ASSERT_EQ(c.code_bias_m(kG01, SignalCode{1, 'C'}, t, &b), BiasApplied::kOsb);
  EXPECT_NEAR(b, 3.0e-9 * kSpeedOfLight_m_s, 1e-12);
  ASSERT_EQ(c.phase_bias_cycles(kG01, SignalCode{1, 'C'}, t, 0.19, &b), BiasApplied::kOsb);
  EXPECT_DOUBLE_EQ(b, 0.25);
  const double lambda2 = kSpeedOfLight_m_s / 1227.60e6;
  ASSERT_EQ(c.phase_bias_cycles(kG01, SignalCode{2, 'W'}, t, lambda2, &b), BiasApplied::kOsb);
  EXPECT_NEAR(b, 0.5e-9 * 1227.60e6, 1e-9);  // 0.6138 cycles
  // G02 has no phase OSB while G01 has: missing, not used as observed.
  EXPECT_EQ(c.phase_bias_cycles(kG02, SignalCode{1, 'C'}, t, 0.19, &b), BiasApplied::kMissing);
  EXPECT_TRUE(c.has_phase_biases());
}

TEST(SignalBiasCorrection,
     GivenSsrCodeAndPhaseBiasesWhenCorrectedThenTheyAreAddedAndOthersAreMissing) {
  const EphemerisStore store;
  SsrStates ssr(store, nullptr);
  const SignalBiasCorrection c(ssr);
  double b = 0.0;
  // Before any code-bias message: nothing to apply.
  EXPECT_EQ(c.code_bias_m(kG01, SignalCode{1, 'C'}, kT0, &b), BiasApplied::kNone);
  SsrMessage m;
  m.header.message_number = 1059;
  m.header.kind = SsrKind::kCodeBias;
  m.header.system = GnssSystem::kGps;
  m.header.epoch = kT0;
  m.header.update_interval_s = 5.0;
  m.num_sats = 1;
  m.sats[0].sat = kG01;
  m.sats[0].num_code_biases = 1;
  m.sats[0].code_biases[0] = SsrCodeBias{SignalCode{1, 'C'}, 1.25};
  ssr.add(m);
  // "To be added to the pseudorange": P + 1.25 m, i.e. a bias of -1.25 m.
  ASSERT_EQ(c.code_bias_m(kG01, SignalCode{1, 'C'}, kT0 + Duration::from_seconds(2), &b),
            BiasApplied::kSsr);
  EXPECT_DOUBLE_EQ(b, -1.25);
  EXPECT_EQ(c.code_bias_m(kG01, SignalCode{2, 'W'}, kT0, &b), BiasApplied::kMissing);
  EXPECT_EQ(c.code_bias_m(kG02, SignalCode{1, 'C'}, kT0, &b), BiasApplied::kMissing);
  // Too old (beyond 2 intervals + 5 s): missing.
  EXPECT_EQ(c.code_bias_m(kG01, SignalCode{1, 'C'}, kT0 + Duration::from_seconds(60), &b),
            BiasApplied::kMissing);
  EXPECT_EQ(c.code_bias_m(kE05, SignalCode{1, 'C'}, kT0, &b), BiasApplied::kNone);
  // No phase-bias message yet: the phase is used as observed.
  EXPECT_EQ(c.phase_bias_cycles(kG01, SignalCode{1, 'C'}, kT0, 0.19, &b), BiasApplied::kNone);
  EXPECT_FALSE(c.has_phase_biases());
  // An IGS SSR phase-bias message (4076): 0.05 m on L1C, "to be added to
  // the phase", i.e. a bias of -0.05 m / lambda cycles.
  m.header.message_number = 4076;
  m.header.kind = SsrKind::kPhaseBias;
  m.sats[0].num_code_biases = 0;
  m.sats[0].num_phase_biases = 1;
  m.sats[0].phase_biases[0].code = SignalCode{1, 'C'};
  m.sats[0].phase_biases[0].bias_m = 0.05;
  ssr.add(m);
  const double lambda1 = kSpeedOfLight_m_s / 1575.42e6;
  ASSERT_EQ(c.phase_bias_cycles(kG01, SignalCode{1, 'C'}, kT0, lambda1, &b), BiasApplied::kSsr);
  EXPECT_NEAR(b, -0.05 / lambda1, 1e-12);
  EXPECT_EQ(c.phase_bias_cycles(kG01, SignalCode{2, 'W'}, kT0, 0.24, &b), BiasApplied::kMissing);
  EXPECT_TRUE(c.has_phase_biases());
  // The code biases stay as they were.
  ASSERT_EQ(c.code_bias_m(kG01, SignalCode{1, 'C'}, kT0, &b), BiasApplied::kSsr);
  EXPECT_DOUBLE_EQ(b, -1.25);
}

}  // namespace
}  // namespace gici::gnss
