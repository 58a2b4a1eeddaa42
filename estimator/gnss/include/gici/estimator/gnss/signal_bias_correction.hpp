// Satellite signal biases taken off PPP's observations: Bias-SINEX code and
// phase biases (a core SignalBiasSet, drivers/products bias_sinex.hpp) or the
// code and (IGS SSR) phase biases of an SSR stream (SsrStates).
//
// Sign conventions (Bias-SINEX 1.00): the bias is what the satellite adds to
// the observable, so the corrected observable is observed - bias; a DSB
// (OBS1, OBS2) is B(OBS1) - B(OBS2). RTCM SSR code biases (10403.3 DF383) are
// "to be added to the pseudorange": here bias = -b_ssr, subtracted like an OSB;
// IGS SSR phase biases (m) likewise "to be added to the phase": -b_ssr / lambda.
//
// Per satellite and signal, in this order:
//   kOsb: the satellite OSB of the signal (code: ns; phase: cycles or ns);
//     after it the code and phase refer to the clock product itself (no
//     satellite code or phase bias left; with phase OSBs the between-satellite
//     ambiguities are integers: the precondition of PPP-AR holds).
//   kDsb: code only, no OSB: the pseudorange converted to the clock's
//     reference signal of its band (IGS convention: GPS clocks refer to the
//     ionosphere-free C1W/C2W, Galileo's to C1C/C5Q): P - c DSB(obs, ref), or
//     P + c DSB(ref, obs) when only that one is given.
//   kReference: code only, the signal is the clock's reference and the set has
//     no OSB for it: nothing to take off (its satellite code bias stays, as
//     with no biases at all: the broadcast TGD/BGD of the clock's convention).
//   kSsr: the SSR code / phase bias of the signal (a fresh bias record).
//   kNone: the source has no bias of this kind (code or phase) for the
//     satellite's system at all: the observable is used as observed.
//   kMissing: the source has biases of this kind for the system, not for this
//     satellite and signal: PPP leaves the satellite out of the epoch
//     (counted), rather than mix corrected and uncorrected observables.
// Lookups allocate nothing; the source must outlive the object.
#pragma once

#include <array>
#include <cstdint>

#include "gici/core/ids.hpp"
#include "gici/core/signal_biases.hpp"
#include "gici/core/time.hpp"

namespace gici::gnss {

class SsrStates;

enum class BiasApplied : std::uint8_t { kOsb, kDsb, kReference, kSsr, kNone, kMissing };
inline constexpr std::size_t kNumBiasApplied = 6;

// Signal-epochs by outcome (index: BiasApplied), code and phase apart, and
// the satellite-epochs PPP left out for a kMissing signal.
struct SignalBiasCounts {
  std::array<std::uint64_t, kNumBiasApplied> code{};
  std::array<std::uint64_t, kNumBiasApplied> phase{};
  std::uint64_t satellites_left_out = 0;
};

// The band's reference signal of the clock products (IGS convention).
SignalCode clock_reference_signal(GnssSystem system, int band) noexcept;

class SignalBiasCorrection {
 public:
  explicit SignalBiasCorrection(const SignalBiasSet& biases);
  explicit SignalBiasCorrection(const SsrStates& ssr) noexcept;

  // The code bias of `code` at t (m, subtracted from the pseudorange).
  BiasApplied code_bias_m(SatId sat, SignalCode code, GpsTime t, double* bias_m) const noexcept;
  // The phase bias of `code` at t (cycles of wavelength_m, subtracted from the phase).
  BiasApplied phase_bias_cycles(SatId sat, SignalCode code, GpsTime t, double wavelength_m,
                                double* bias_cycles) const noexcept;
  // True when phase biases of some system are there (PPP-AR's precondition).
  [[nodiscard]] bool has_phase_biases() const noexcept;

 private:
  const SignalBiasSet* set_ = nullptr;
  const SsrStates* ssr_ = nullptr;
  // Systems the set has satellite code (OSB or DSB) / phase biases for.
  std::array<bool, kNumSystems> code_systems_{};
  std::array<bool, kNumSystems> phase_systems_{};
};

}  // namespace gici::gnss
