// SSR corrections computed from precise products, as a correction server
// computes them: the inverse of ssr_states.hpp.
//
// For an epoch t and each satellite of a system that has both a broadcast
// ephemeris and a precise state:
//   ephemeris: the one EphemerisStore::select_kepler() picks at t (Galileo:
//     options.galileo first); its issue of data goes into the correction.
//   orbit: dX = X_broadcast - X_precise, with X_precise the SP3 centre of
//     mass plus the ANTEX ionosphere-free offset (ssr_if_bands(): the
//     reference point of RTCM SSR), in the radial/along/cross frame of the
//     broadcast position and velocity; its rate from the central difference
//     of that over t +- options.rate_step_s (the frame's rotation included).
//   clock: C0 = c (dt_precise - dt_broadcast) (the precise clock with the
//     periodic relativistic term, as the broadcast clock carries it), C1 its
//     central difference, C2 = 0.
// Satellites without a state on either side are left out and counted.
// Values beyond the message fields (e.g. a broadcast orbit off by more than
// 209 m) are left out and counted too, so that the encoder never sees them.
#pragma once

#include <cstdint>

#include "gici/core/result.hpp"
#include "gici/core/ssr.hpp"
#include "gici/core/time.hpp"
#include "gici/estimator/gnss/ephemeris_store.hpp"
#include "gici/estimator/gnss/precise_orbit.hpp"

namespace gici::gnss {

struct SsrGeneratorOptions {
  double interval_s = 5.0;  // the update interval written into the header
  std::uint8_t iod_ssr = 1;
  std::uint16_t provider_id = 0;
  std::uint8_t solution_id = 0;
  GalileoNav galileo = GalileoNav::kInav;
  double rate_step_s = 1.0;
};

struct SsrGeneratorCounts {
  std::uint64_t messages = 0;
  std::uint64_t satellites = 0;
  std::uint64_t no_broadcast = 0;
  std::uint64_t no_precise = 0;
  std::uint64_t out_of_range = 0;
};

class SsrGenerator {
 public:
  // broadcast and precise (with its antenna set) must outlive this.
  SsrGenerator(const EphemerisStore& broadcast, const PreciseStates& precise,
               SsrGeneratorOptions options = {}) noexcept;

  // The combined orbit and clock message (1060 GPS, 1243 Galileo, 1261
  // BeiDou, 1249 QZSS) of `system` at t (a whole second). Allocates nothing.
  Status combined(GnssSystem system, GpsTime t, SsrMessage& out) noexcept;

  [[nodiscard]] const SsrGeneratorCounts& counts() const noexcept { return counts_; }

 private:
  // Broadcast - precise at t: RAC orbit (m) in the broadcast frame, clock (m).
  Status difference(SatId sat, const KeplerEphemeris& eph, GpsTime t, double rac[3],
                    double& clock_m) const noexcept;

  const EphemerisStore* broadcast_;
  const PreciseStates* precise_;
  SsrGeneratorOptions options_;
  SsrGeneratorCounts counts_;
};

}  // namespace gici::gnss
