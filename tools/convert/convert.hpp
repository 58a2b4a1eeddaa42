// gici-convert: receiver streams and RINEX files into RINEX 3.04, and RINEX
// observations into an RTCM 3 MSM stream, with a count of everything read.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "gici/core/result.hpp"
#include "gici/core/time.hpp"

namespace gici::convert {

enum class Format : std::uint8_t { kAuto, kRtcm3, kOem4, kUbx, kRinex };

[[nodiscard]] std::string_view format_name(Format format) noexcept;
[[nodiscard]] Result<Format> parse_format(std::string_view name);

// The format of a file from its first bytes: RTCM 3 preamble D3 with zero
// reserved bits, OEM4 sync AA 44 12, UBX sync B5 62, a RINEX header line
// ("RINEX VERSION / TYPE" in columns 61-80; CRINEX and gzip too). The first
// of these found within the first 4 KiB wins; kAuto when none.
[[nodiscard]] Format detect_format(std::span<const std::uint8_t> head);

struct Options {
  std::string input;
  Format format = Format::kAuto;
  // RINEX outputs (any input): observation and navigation file; empty: not written.
  std::string obs_out;
  std::string nav_out;
  // RTCM 3 output (RINEX observation input only): MSM4 or MSM7, the station ID,
  // 1005 every `arp_every` epochs from the header position, and the
  // ephemerides of `nav_in` (RINEX navigation) ahead of the first epoch.
  std::string rtcm_out;
  int msm = 7;
  std::uint16_t station_id = 0;
  std::string nav_in;
  int arp_every = 10;
  // RTCM 3 input: a GPS time near the data (MSM and legacy messages carry
  // only the time of week). Required for RTCM input.
  std::optional<GpsTime> reference;
};

struct Summary {
  Format format = Format::kAuto;
  std::uint64_t bytes = 0;
  std::uint64_t frames = 0;
  std::uint64_t checksum_failures = 0;  // CRC-24Q / CRC-32 / Fletcher failures
  std::uint64_t garbage_bytes = 0;      // bytes outside any frame
  std::uint64_t truncated = 0;          // a frame cut by the end of the file
  std::uint64_t decode_errors = 0;      // frames whose content was rejected
  std::uint64_t unsupported = 0;        // frames of types not decoded
  std::map<std::string, std::uint64_t>
      messages;                           // per message type: "1077", "RANGECMPB(140)", "RXM-RAWX"
  std::vector<std::string> first_errors;  // at most 10, in order
  std::uint64_t epochs = 0;
  std::uint64_t kepler_ephemerides = 0;   // distinct (satellite, toe, issue)
  std::uint64_t glonass_ephemerides = 0;  // distinct (satellite, toe)
  // RTCM output.
  std::uint64_t rtcm_messages = 0;
  std::uint64_t rtcm_bytes = 0;
  std::map<std::string, std::uint64_t> rtcm_written;  // per message number
};

// Runs the conversion. Errors name the file and the reason (unreadable input,
// unknown format, RTCM input without a reference time, RTCM output from a
// non-RINEX input, output not writable).
[[nodiscard]] Result<Summary> run(const Options& options);

// Human-readable and JSON forms of the summary.
[[nodiscard]] std::string summary_text(const Summary& summary);
[[nodiscard]] std::string summary_json(const Summary& summary);

}  // namespace gici::convert
