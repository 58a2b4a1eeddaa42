// State-space corrections (SSR) as decoded from a correction stream: the
// messages of RTCM 10403.3 section 3.5.13 (1057-1068 GPS/GLONASS, 1240-1263
// Galileo/QZSS/SBAS/BeiDou) and of the IGS SSR format (igs_ssr_v1, carried in
// RTCM message 4076). The decoder and encoder are drivers/rtcm3 (ssr.hpp
// there); the estimator applies them (estimator/gnss/ssr_states.hpp).
//
// One SsrMessage holds one message: a header and up to 63 satellite records
// (DF387 is 6 bits), each with the parts that message type carries.
// Units: m, m/s, m/s^2 (RTCM transmits mm / mm/s / mm/s^2 for orbit and
// clock); orbit corrections in the radial / along-track / cross-track frame.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "gici/core/ids.hpp"
#include "gici/core/time.hpp"

namespace gici {

enum class SsrKind : std::uint8_t {
  kOrbit,
  kClock,
  kCodeBias,
  kCombined,  // orbit and clock
  kUra,
  kHighRateClock,
  kPhaseBias,  // IGS SSR only
};

inline constexpr std::size_t kSsrMaxSats = 63;    // DF387 / IDF010: 6 bits
inline constexpr std::size_t kSsrMaxBiases = 31;  // DF379 / IDF023: 5 bits

struct SsrHeader {
  std::uint16_t message_number = 0;     // 1057..1263, or 4076
  std::uint8_t igs_message_number = 0;  // IDF002 (4076 only)
  SsrKind kind = SsrKind::kOrbit;
  GnssSystem system = GnssSystem::kGps;
  GpsTime epoch;              // the epoch converted to GPST (needs a reference time)
  std::uint32_t epoch_s = 0;  // as transmitted (time of week; GLONASS: of day)
  std::uint8_t update_interval_index = 0;
  double update_interval_s = 0.0;
  bool multiple_message = false;
  bool regional_datum = false;  // DF375 / IDF006 (orbit and combined)
  std::uint8_t iod_ssr = 0;
  std::uint16_t provider_id = 0;
  std::uint8_t solution_id = 0;
  // Phase bias (IGS) header flags.
  bool dispersive_bias_consistent = false;
  bool mw_consistent = false;
};

struct SsrCodeBias {
  SignalCode code;
  double bias_m = 0.0;
};

struct SsrPhaseBias {
  SignalCode code;
  bool integer = false;
  std::uint8_t wide_lane_integer = 0;
  std::uint8_t discontinuity_counter = 0;
  double bias_m = 0.0;
};

struct SsrSatellite {
  SatId sat;
  // Orbit: issue of data of the ephemeris it refers to (GPS/QZSS IODE,
  // GLONASS IOD, Galileo IODnav, BeiDou toe-modulo (in toe_modulo) and IOD,
  // SBAS IODCRC).
  std::uint32_t iod = 0;
  std::uint32_t toe_modulo = 0;            // BeiDou DF470 (8 s) / SBAS DF468 (16 s), raw
  std::array<double, 3> orbit_m{};         // radial, along, cross
  std::array<double, 3> orbit_rate_m_s{};  // their rates
  std::array<double, 3> clock{};           // C0 m, C1 m/s, C2 m/s^2
  double high_rate_clock_m = 0.0;
  std::uint8_t ura_index = 0;
  double ura_m = 0.0;  // 0: undefined; negative: over 5.4665 m
  double yaw_rad = 0.0;
  double yaw_rate_rad_s = 0.0;
  std::uint8_t num_code_biases = 0;
  std::array<SsrCodeBias, kSsrMaxBiases> code_biases{};
  std::uint8_t num_phase_biases = 0;
  std::array<SsrPhaseBias, kSsrMaxBiases> phase_biases{};
  // Bias entries whose signal identifier no table knows: skipped, counted.
  std::uint8_t unknown_signals = 0;
};

struct SsrMessage {
  SsrHeader header;
  std::uint8_t num_sats = 0;
  // Satellites whose ID is outside the system's range: skipped, counted.
  std::uint8_t invalid_sats = 0;
  std::array<SsrSatellite, kSsrMaxSats> sats{};
};

}  // namespace gici
