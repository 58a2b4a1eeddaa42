// NMEA 0183 output of the IMU-rate export: GGA and RMC through the writer of
// drivers/solution (nmea.hpp), plus HDT (heading, true), which that writer
// lacks. HDT, NMEA 0183 "HDT - Heading - True": $--HDT,x.x,T*hh<CR><LF>,
// heading in degrees from true north, then the letter T; here with two
// decimals in [0, 360). The talker is the one of the other sentences
// (nmea::talker_for). Nothing allocates.
#pragma once

#include <cstddef>
#include <span>
#include <string_view>

#include "gici/core/result.hpp"
#include "gici/core/solution.hpp"
#include "gici/nav_export/nav_state.hpp"
#include "gici/solution/nmea.hpp"

namespace gici::nav_export {

struct NmeaExportOptions {
  solution::nmea::EncodeOptions encode;  // talker systems, decimals, geoid separation
  // GGA quality / RMC mode while converging or navigating: what the GNSS
  // solution feeding the estimator is (single by default; RTK fix for RTK-LC).
  SolutionQuality quality = SolutionQuality::kSingle;
  bool gga = true;
  bool rmc = true;
  bool hdt = true;
};

// One HDT sentence. Errors: heading not finite (kInvalidArgument), `out`
// too small (kOverflow).
Result<std::size_t> encode_hdt(double heading_deg, std::string_view talker,
                               std::span<char> out) noexcept;

// The NavSolution the solution writer takes: quality from the status
// (aligning and heading-pending: none; dead reckoning: dead reckoning; else
// `quality`), ECEF position and velocity, the position sigmas (when valid)
// as a diagonal NED covariance turned into ECEF.
NavSolution to_nav_solution(const NavExportState& state, SolutionQuality quality) noexcept;

// GGA, RMC and HDT as configured, one after the other into `out`; the
// total length. Errors: no GPS time (kUnsupported: NMEA carries UTC),
// `out` too small (kOverflow), an encoder's error.
Result<std::size_t> encode_nmea(const NavExportState& state, const NmeaExportOptions& options,
                                std::span<char> out) noexcept;

}  // namespace gici::nav_export
