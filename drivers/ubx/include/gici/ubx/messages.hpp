// UBX message identifiers, the u-blox signal identifiers and the small
// records of messages that have no home in the shared data model.
#pragma once

#include <cstdint>
#include <optional>

#include "gici/core/ids.hpp"
#include "gici/core/time.hpp"

namespace gici::ubx {

// (class, id) as one number: class << 8 | id.
constexpr std::uint16_t message_key(std::uint8_t msg_class, std::uint8_t msg_id) noexcept {
  return static_cast<std::uint16_t>((msg_class << 8) | msg_id);
}
inline constexpr std::uint16_t kNavPvt = message_key(0x01, 0x07);
inline constexpr std::uint16_t kRxmRaw = message_key(0x02, 0x10);
inline constexpr std::uint16_t kRxmSfrb = message_key(0x02, 0x11);
inline constexpr std::uint16_t kRxmSfrbx = message_key(0x02, 0x13);
inline constexpr std::uint16_t kRxmRawx = message_key(0x02, 0x15);
inline constexpr std::uint16_t kTimTp = message_key(0x0D, 0x01);

// UBX gnssId values.
enum class UbxGnss : std::uint8_t {
  kGps = 0,
  kSbas = 1,
  kGalileo = 2,
  kBeidou = 3,
  kImes = 4,
  kQzss = 5,
  kGlonass = 6,
  kNavic = 7,
};

// The satellite of a UBX (gnssId, svId) pair; nullopt for IMES, unknown
// systems and svIds outside the system's range (GLONASS 255: slot unknown).
// QZSS svId 1..10 is PRN 193..202; SBAS svId is the PRN (120..158).
std::optional<SatId> satellite(std::uint8_t gnss_id, std::uint8_t sv_id) noexcept;

// The RINEX 3.04 signal of a RAWX (gnssId, sigId) pair, from the signal
// identifier table of the u-blox F9/X20 interface descriptions:
//   GPS     0 L1C/A 1C, 3 L2 CL 2L, 4 L2 CM 2S, 6 L5 I 5I, 7 L5 Q 5Q
//   SBAS    0 L1C/A 1C
//   Galileo 0 E1 C 1C, 1 E1 B 1B, 3 E5a I 5I, 4 E5a Q 5Q, 5 E5b I 7I, 6 E5b Q 7Q,
//           8 E6 B 6B, 9 E6 C 6C, 10 E6 A 6A
//   BeiDou  0 B1I D1 2I, 1 B1I D2 2I, 2 B2I D1 7I, 3 B2I D2 7I, 4 B3I D1 6I,
//           5 B1C P 1P, 6 B1C D 1D, 7 B2a P 5P, 8 B2a D 5D, 10 B3I D2 6I
//   QZSS    0 L1C/A 1C, 1 L1S 1Z, 4 L2 CM 2S, 5 L2 CL 2L, 8 L5 I 5I, 9 L5 Q 5Q
//   GLONASS 0 L1 OF 1C, 2 L2 OF 2C
//   NavIC   0 L5 A 5A
// nullopt for identifiers not in the table.
std::optional<SignalCode> rinex_signal(std::uint8_t gnss_id, std::uint8_t sig_id) noexcept;

// UBX-TIM-TP: the time of the next time pulse (for the PPS discipline).
struct TimePulse {
  std::uint32_t tow_ms = 0;    // time pulse time of week, whole ms
  double tow_sub_ms = 0.0;     // fraction of a ms (towSubMS * 2^-32)
  std::int32_t qerr_ps = 0;    // quantisation error of the pulse, picoseconds
  bool qerr_valid = false;     // flags bit 4 clear
  std::uint16_t week = 0;      // week of the time base
  std::uint8_t time_base = 0;  // flags bit 0: 0 GNSS, 1 UTC
  bool utc_available = false;  // flags bit 1
  std::uint8_t raim = 0;       // flags bits 2-3
  std::uint8_t ref_info = 0;   // refInfo (GNSS reference bits 0-3, UTC standard 4-7)
  // The pulse instant when the time base is GNSS and the reference is GPS
  // (refInfo bits 0-3 = 0); otherwise absent.
  std::optional<GpsTime> gps_time;
};

// UBX-NAV-PVT fields that NavSolution does not carry.
struct PvtInfo {
  std::uint32_t itow_ms = 0;
  std::uint8_t fix_type = 0;  // 0 none, 1 DR, 2 2D, 3 3D, 4 GNSS+DR, 5 time only
  std::uint8_t flags = 0;     // gnssFixOK bit 0, diffSoln bit 1, carrSoln bits 6-7
  std::uint8_t valid = 0;     // validDate bit 0, validTime bit 1, fullyResolved bit 2
  double height_msl_m = 0.0;
  double h_acc_m = 0.0;
  double v_acc_m = 0.0;
  double t_acc_s = 0.0;
  double p_dop = 0.0;
};

}  // namespace gici::ubx
