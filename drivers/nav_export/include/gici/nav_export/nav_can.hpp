// CAN frames of the IMU-rate export: six classic frames (standard 11-bit
// ids base+0 .. base+5, default base 0x300) carrying one NavExportState.
// Every signal is Intel (little-endian) byte order, its start bit the least
// significant bit, bits numbered byte 0 bit 0 = 0 upwards; signedness,
// scaling and ids are in docs/gici_nav.dbc, which the unit tests parse and
// hold against this code. Values beyond a signal's range are saturated
// (sigmas: 0xffff means "this much or more"). Nothing allocates.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "gici/core/result.hpp"
#include "gici/hal/can.hpp"
#include "gici/nav_export/nav_state.hpp"

namespace gici::nav_export {

struct CanLayout {
  std::uint32_t id_base = 0x300;  // ids base .. base + 5
  bool extended = false;          // 29-bit ids
};

enum class NavCanFrame : std::uint8_t {
  kTime = 0,          // GPS week, time of week (ms), sequence (low 16 bits)
  kPosition = 1,      // latitude, longitude (1e-7 deg)
  kHeightStatus = 2,  // height (mm), status, flags, time since GNSS (10 ms)
  kVelocity = 3,      // north, east, down (0.01 m/s)
  kAttitude = 4,      // roll, pitch (signed), yaw (0.01 deg)
  kSigma = 5,         // position sigmas north, east, down (mm), yaw sigma (0.01 deg)
};
inline constexpr std::size_t kNavCanFrameCount = 6;
const char* to_string(NavCanFrame frame) noexcept;

// Errors: `out` shorter than kNavCanFrameCount (kOverflow), ids past the id
// range (kInvalidArgument), non-finite values (kInvalidArgument).
Result<std::size_t> encode_can_frames(const NavExportState& state, const CanLayout& layout,
                                      std::span<hal::CanFrame> out) noexcept;

// Physical values of the signals, as the DBC file defines them.
struct NavCanValues {
  std::uint8_t seen = 0;  // bit k: frame NavCanFrame(k) decoded
  double gps_week = 0, gps_tow_s = 0, sequence = 0;
  double lat_deg = 0, lon_deg = 0;
  double height_m = 0, status = 0, gps_time_valid = 0, sigma_valid = 0, since_gnss_s = 0;
  double vel_north_m_s = 0, vel_east_m_s = 0, vel_down_m_s = 0;
  double roll_deg = 0, pitch_deg = 0, yaw_deg = 0;
  double sigma_north_m = 0, sigma_east_m = 0, sigma_down_m = 0, sigma_yaw_deg = 0;
};

// Decodes one frame into `values` (only that frame's signals change).
// Errors: not one of ours (kNotFound: id or id format), a remote frame or a
// wrong data length (kParse), values out of range or reserved bits set
// (kOutOfRange, kParse).
Result<NavCanFrame> decode_can_frame(const hal::CanFrame& frame, const CanLayout& layout,
                                     NavCanValues* values) noexcept;

}  // namespace gici::nav_export
