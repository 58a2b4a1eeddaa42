// The binary navigation record of the IMU-rate export (docs/formats.md,
// "IMU-rate export"): 124 bytes, little-endian, sync 0xAA 0x4E, version 1,
// a CRC-32 (the OEM4 CRC-32 of drivers/tersus: reflected polynomial
// 0xEDB88320, initial 0, no final xor) over everything before it.
// Encoder into a caller buffer, decoder with one error per fault; neither
// allocates.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>

#include "gici/core/result.hpp"
#include "gici/nav_export/nav_state.hpp"

namespace gici::nav_export {

inline constexpr std::uint8_t kRecordSync0 = 0xAA;
inline constexpr std::uint8_t kRecordSync1 = 0x4E;
inline constexpr std::uint8_t kRecordVersion = 1;
inline constexpr std::size_t kRecordBytes = 124;

// Flag bits (bytes 18-19).
inline constexpr std::uint16_t kFlagGpsTimeValid = 1U << 0;
inline constexpr std::uint16_t kFlagSigmaValid = 1U << 1;

// Writes kRecordBytes into out. Velocities, angles and sigmas are written
// as 32-bit floats. Errors: out too small (kOverflow), a non-finite value or
// latitude/longitude/GPS time outside their ranges (kInvalidArgument).
Result<std::size_t> encode_record(const NavExportState& state,
                                  std::span<std::uint8_t> out) noexcept;

struct DecodedRecord {
  NavExportState state;
  std::size_t bytes = 0;  // consumed (kRecordBytes)
};
// Decodes the record at the start of `in`. Errors (each names the fault):
// kTruncated (shorter than the header or than its length), kParse (sync,
// length field, reserved bits, non-finite values), kUnsupported (version),
// kChecksum (CRC), kOutOfRange (status, latitude, longitude, week, seconds).
Result<DecodedRecord> decode_record(std::span<const std::uint8_t> in) noexcept;

}  // namespace gici::nav_export
