#include "gici/estimator/gnss/signal_bias_correction.hpp"

#include "gici/core/constants.hpp"
#include "gici/estimator/gnss/ssr_states.hpp"

namespace gici::gnss {
namespace {

constexpr std::size_t index_of(GnssSystem s) noexcept {
  return static_cast<std::size_t>(s);
}

ObservationType code_of(SignalCode s) noexcept {
  return ObservationType{ObservationKind::kCode, s};
}

}  // namespace

SignalCode clock_reference_signal(GnssSystem system, int band) noexcept {
  const auto b = static_cast<std::uint8_t>(band);
  switch (system) {
    case GnssSystem::kGps:
      return SignalCode{b, band == 5 ? 'Q' : 'W'};
    case GnssSystem::kGalileo:
      return SignalCode{b, band == 1 ? 'C' : 'Q'};
    case GnssSystem::kBeidou:
      return SignalCode{b, 'I'};
    default:
      return SignalCode{b, 'C'};
  }
}

SignalBiasCorrection::SignalBiasCorrection(const SignalBiasSet& biases) : set_(&biases) {
  for (const SignalBias& b : biases.entries()) {
    if (!b.sat || !b.station.empty() || b.kind == BiasKind::kIsb)
      continue;
    if (b.obs1.kind == ObservationKind::kCode)
      code_systems_[index_of(b.system)] = true;
    else if (b.obs1.kind == ObservationKind::kPhase && b.kind == BiasKind::kOsb)
      phase_systems_[index_of(b.system)] = true;
  }
}

SignalBiasCorrection::SignalBiasCorrection(const SsrStates& ssr) noexcept : ssr_(&ssr) {}

namespace {

// An SSR bias lookup's outcome: found; the record has other signals but not
// this one (missing); no record, which is missing when the stream has biases
// of this kind for the system at all, else none.
BiasApplied ssr_outcome(SsrStates::BiasLookup lookup, bool system_has_biases) noexcept {
  switch (lookup) {
    case SsrStates::BiasLookup::kFound:
      return BiasApplied::kSsr;
    case SsrStates::BiasLookup::kNoSignal:
      return BiasApplied::kMissing;
    case SsrStates::BiasLookup::kNoRecord:
      break;
  }
  return system_has_biases ? BiasApplied::kMissing : BiasApplied::kNone;
}

}  // namespace

BiasApplied SignalBiasCorrection::code_bias_m(SatId sat, SignalCode code, GpsTime t,
                                              double* bias_m) const noexcept {
  *bias_m = 0.0;
  if (ssr_ != nullptr) {
    double b = 0.0;
    const BiasApplied o =
        ssr_outcome(ssr_->code_bias_m(sat, code, t, &b), ssr_->has_code_biases(sat.system));
    if (o == BiasApplied::kSsr)
      *bias_m = -b;  // "to be added to the pseudorange"
    return o;
  }
  if (set_ == nullptr || !code_systems_[index_of(sat.system)])
    return BiasApplied::kNone;
  if (const SignalBias* osb = set_->satellite_osb(sat, code_of(code), t)) {
    *bias_m = kSpeedOfLight_m_s * osb->value_s();
    return BiasApplied::kOsb;
  }
  const SignalCode ref = clock_reference_signal(sat.system, code.band);
  if (code == ref)
    return BiasApplied::kReference;
  if (const SignalBias* dsb = set_->satellite_dsb(sat, code_of(code), code_of(ref), t)) {
    *bias_m = kSpeedOfLight_m_s * dsb->value_s();
    return BiasApplied::kDsb;
  }
  if (const SignalBias* dsb = set_->satellite_dsb(sat, code_of(ref), code_of(code), t)) {
    *bias_m = -kSpeedOfLight_m_s * dsb->value_s();
    return BiasApplied::kDsb;
  }
  return BiasApplied::kMissing;
}

BiasApplied SignalBiasCorrection::phase_bias_cycles(SatId sat, SignalCode code, GpsTime t,
                                                    double wavelength_m,
                                                    double* bias_cycles) const noexcept {
  *bias_cycles = 0.0;
  if (ssr_ != nullptr) {
    double b = 0.0;
    const BiasApplied o =
        ssr_outcome(ssr_->phase_bias_m(sat, code, t, &b), ssr_->has_phase_biases(sat.system));
    if (o == BiasApplied::kSsr)
      *bias_cycles = -b / wavelength_m;  // "to be added to the phase"
    return o;
  }
  if (set_ == nullptr || !phase_systems_[index_of(sat.system)])
    return BiasApplied::kNone;
  const SignalBias* osb =
      set_->satellite_osb(sat, ObservationType{ObservationKind::kPhase, code}, t);
  if (osb == nullptr)
    return BiasApplied::kMissing;
  *bias_cycles = osb->unit == BiasUnit::kCycles ? osb->value
                                                : kSpeedOfLight_m_s * osb->value_s() / wavelength_m;
  return BiasApplied::kOsb;
}

bool SignalBiasCorrection::has_phase_biases() const noexcept {
  if (ssr_ != nullptr) {
    for (GnssSystem s : kAllSystems) {
      if (ssr_->has_phase_biases(s))
        return true;
    }
    return false;
  }
  for (bool b : phase_systems_) {
    if (b)
      return true;
  }
  return false;
}

}  // namespace gici::gnss
