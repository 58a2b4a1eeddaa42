// State-space corrections (SSR) of RTCM 3 (RTCM 10403.3 section 3.5.13:
// messages 1057-1068 GPS/GLONASS, 1240-1263 Galileo/QZSS/SBAS/BeiDou) and of
// the IGS SSR format carried in message 4076 (igs_ssr_v1: orbit, clock,
// combined, high-rate clock, code bias, phase bias, URA).
//
// The message types are the core's (gici/core/ssr.hpp), so that the
// estimator applies them without depending on this driver.
#pragma once

#include "gici/core/ssr.hpp"

namespace gici::rtcm3 {

using gici::kSsrMaxBiases;
using gici::kSsrMaxSats;
using gici::SsrCodeBias;
using gici::SsrHeader;
using gici::SsrKind;
using gici::SsrMessage;
using gici::SsrPhaseBias;
using gici::SsrSatellite;

// DF391 / IDF004 update interval in s.
[[nodiscard]] double ssr_update_interval_s(unsigned index) noexcept;
// DF389 / IDF034: URA in m (class/value coding); 0 for the undefined index 0,
// -1 for index 63 (over 5.4665 m).
[[nodiscard]] double ssr_ura_m(unsigned index) noexcept;

}  // namespace gici::rtcm3
