#include "gici/nav_export/nav_record.hpp"

#include <bit>
#include <cmath>
#include <cstring>

#include "gici/drivers/tersus/oem4_crc.hpp"

namespace gici::nav_export {
namespace {

// Byte offsets (docs/formats.md).
constexpr std::size_t kOffSequence = 4;
constexpr std::size_t kOffBoardTime = 8;
constexpr std::size_t kOffWeek = 16;
constexpr std::size_t kOffFlags = 18;
constexpr std::size_t kOffTow = 20;
constexpr std::size_t kOffStatus = 28;
constexpr std::size_t kOffReserved = 29;  // 3 bytes, zero
constexpr std::size_t kOffLat = 32;
constexpr std::size_t kOffLon = 40;
constexpr std::size_t kOffHeight = 48;
constexpr std::size_t kOffVel = 56;
constexpr std::size_t kOffAtt = 68;
constexpr std::size_t kOffPosSigma = 80;
constexpr std::size_t kOffVelSigma = 92;
constexpr std::size_t kOffAttSigma = 104;
constexpr std::size_t kOffSinceGnss = 116;
constexpr std::size_t kOffCrc = 120;
static_assert(kOffCrc + 4 == kRecordBytes);
constexpr std::uint16_t kKnownFlags = kFlagGpsTimeValid | kFlagSigmaValid;
constexpr double kSecondsPerWeek = 604800.0;

template <typename U>
void put(std::uint8_t* p, U v) noexcept {
  for (std::size_t i = 0; i < sizeof(U); ++i)
    p[i] = static_cast<std::uint8_t>(static_cast<std::uint64_t>(v) >> (8 * i));
}
template <typename U>
U get(const std::uint8_t* p) noexcept {
  std::uint64_t v = 0;
  for (std::size_t i = 0; i < sizeof(U); ++i)
    v |= static_cast<std::uint64_t>(p[i]) << (8 * i);
  return static_cast<U>(v);
}
void put_f64(std::uint8_t* p, double v) noexcept {
  put<std::uint64_t>(p, std::bit_cast<std::uint64_t>(v));
}
void put_f32(std::uint8_t* p, double v) noexcept {
  put<std::uint32_t>(p, std::bit_cast<std::uint32_t>(static_cast<float>(v)));
}
double get_f64(const std::uint8_t* p) noexcept {
  return std::bit_cast<double>(get<std::uint64_t>(p));
}
double get_f32(const std::uint8_t* p) noexcept {
  return static_cast<double>(std::bit_cast<float>(get<std::uint32_t>(p)));
}

bool finite3(const std::array<double, 3>& a) noexcept {
  return std::isfinite(a[0]) && std::isfinite(a[1]) && std::isfinite(a[2]);
}
// Finite also once narrowed to float.
bool float_finite(double v) noexcept {
  return std::isfinite(static_cast<float>(v));
}
bool float_finite3(const std::array<double, 3>& a) noexcept {
  return float_finite(a[0]) && float_finite(a[1]) && float_finite(a[2]);
}

}  // namespace

Result<std::size_t> encode_record(const NavExportState& s, std::span<std::uint8_t> out) noexcept {
  if (out.size() < kRecordBytes)
    return make_error(Errc::kOverflow, "nav record: buffer of {} bytes (needs {})", out.size(),
                      kRecordBytes);
  if (!std::isfinite(s.lat_deg) || !std::isfinite(s.lon_deg) || !std::isfinite(s.height_m) ||
      !finite3(s.vel_ned_m_s) || !float_finite3(s.vel_ned_m_s) || !float_finite(s.roll_deg) ||
      !float_finite(s.pitch_deg) || !float_finite(s.yaw_deg) || !float_finite3(s.pos_sigma_ned_m) ||
      !float_finite3(s.vel_sigma_ned_m_s) || !float_finite3(s.att_sigma_deg) ||
      !float_finite(s.since_gnss_s))
    return make_error(Errc::kInvalidArgument, "nav record {}: a value is not finite", s.sequence);
  if (std::abs(s.lat_deg) > 90.0 || s.lon_deg <= -180.0 || s.lon_deg > 180.0)
    return make_error(Errc::kInvalidArgument, "nav record {}: latitude {} / longitude {} deg",
                      s.sequence, s.lat_deg, s.lon_deg);
  if (static_cast<std::uint8_t>(s.status) > kNavStatusMax)
    return make_error(Errc::kInvalidArgument, "nav record {}: status {}", s.sequence,
                      static_cast<int>(s.status));
  std::int32_t week = 0;
  double tow = 0.0;
  if (s.gps_time_valid) {
    week = s.gps_time.week();
    tow = s.gps_time.tow_s();
    if (week < 0 || week > kMaxGpsWeek)
      return make_error(Errc::kInvalidArgument, "nav record {}: GPS week {}", s.sequence, week);
  }
  std::uint8_t* p = out.data();
  std::memset(p, 0, kRecordBytes);
  p[0] = kRecordSync0;
  p[1] = kRecordSync1;
  p[2] = kRecordVersion;
  p[3] = static_cast<std::uint8_t>(kRecordBytes);
  put<std::uint32_t>(p + kOffSequence, s.sequence);
  put<std::uint64_t>(p + kOffBoardTime, static_cast<std::uint64_t>(s.board_time_ns));
  put<std::uint16_t>(p + kOffWeek, static_cast<std::uint16_t>(week));
  const std::uint16_t flags = static_cast<std::uint16_t>(
      (s.gps_time_valid ? kFlagGpsTimeValid : 0) | (s.sigma_valid ? kFlagSigmaValid : 0));
  put<std::uint16_t>(p + kOffFlags, flags);
  put_f64(p + kOffTow, tow);
  p[kOffStatus] = static_cast<std::uint8_t>(s.status);
  put_f64(p + kOffLat, s.lat_deg);
  put_f64(p + kOffLon, s.lon_deg);
  put_f64(p + kOffHeight, s.height_m);
  for (std::size_t i = 0; i < 3; ++i) {
    put_f32(p + kOffVel + 4 * i, s.vel_ned_m_s[i]);
    put_f32(p + kOffPosSigma + 4 * i, s.pos_sigma_ned_m[i]);
    put_f32(p + kOffVelSigma + 4 * i, s.vel_sigma_ned_m_s[i]);
    put_f32(p + kOffAttSigma + 4 * i, s.att_sigma_deg[i]);
  }
  put_f32(p + kOffAtt, s.roll_deg);
  put_f32(p + kOffAtt + 4, s.pitch_deg);
  put_f32(p + kOffAtt + 8, s.yaw_deg);
  put_f32(p + kOffSinceGnss, s.since_gnss_s);
  const std::uint32_t crc = drivers::tersus::oem4_crc32(std::span<const std::uint8_t>(p, kOffCrc));
  put<std::uint32_t>(p + kOffCrc, crc);
  return kRecordBytes;
}

Result<DecodedRecord> decode_record(std::span<const std::uint8_t> in) noexcept {
  if (in.size() < 4)
    return make_error(Errc::kTruncated, "nav record: {} bytes, shorter than the 4-byte header",
                      in.size());
  const std::uint8_t* p = in.data();
  if (p[0] != kRecordSync0 || p[1] != kRecordSync1)
    return make_error(Errc::kParse, "nav record: sync 0x{:02x} 0x{:02x} (expected 0xaa 0x4e)", p[0],
                      p[1]);
  if (p[2] != kRecordVersion)
    return make_error(Errc::kUnsupported, "nav record: version {} (this decoder reads {})", p[2],
                      kRecordVersion);
  if (p[3] != kRecordBytes)
    return make_error(Errc::kParse, "nav record: length field {} (version 1 records are {})", p[3],
                      kRecordBytes);
  if (in.size() < kRecordBytes)
    return make_error(Errc::kTruncated, "nav record: {} of {} bytes", in.size(), kRecordBytes);
  const std::uint32_t crc = drivers::tersus::oem4_crc32(std::span<const std::uint8_t>(p, kOffCrc));
  const std::uint32_t stored = get<std::uint32_t>(p + kOffCrc);
  if (crc != stored)
    return make_error(Errc::kChecksum, "nav record: CRC 0x{:08x}, computed 0x{:08x}", stored, crc);
  DecodedRecord r;
  NavExportState& s = r.state;
  s.sequence = get<std::uint32_t>(p + kOffSequence);
  s.board_time_ns = static_cast<std::int64_t>(get<std::uint64_t>(p + kOffBoardTime));
  const std::uint16_t flags = get<std::uint16_t>(p + kOffFlags);
  if ((flags & ~kKnownFlags) != 0)
    return make_error(Errc::kParse, "nav record {}: unknown flag bits 0x{:04x}", s.sequence,
                      flags & ~kKnownFlags);
  if (p[kOffReserved] != 0 || p[kOffReserved + 1] != 0 || p[kOffReserved + 2] != 0)
    return make_error(Errc::kParse, "nav record {}: reserved bytes 29-31 not zero", s.sequence);
  s.gps_time_valid = (flags & kFlagGpsTimeValid) != 0;
  s.sigma_valid = (flags & kFlagSigmaValid) != 0;
  const std::uint16_t week = get<std::uint16_t>(p + kOffWeek);
  const double tow = get_f64(p + kOffTow);
  // Seconds of week to the nanosecond; 604799.9999999999 rounds to a full week.
  const std::int64_t tow_ns =
      std::isfinite(tow) && tow >= 0.0 && tow < kSecondsPerWeek ? std::llround(tow * 1e9) : -1;
  if (tow_ns < 0 || tow_ns >= static_cast<std::int64_t>(kSecondsPerWeek) * kNsPerSecond)
    return make_error(Errc::kOutOfRange, "nav record {}: GPS seconds of week {}", s.sequence, tow);
  if (s.gps_time_valid) {
    if (week > kMaxGpsWeek)
      return make_error(Errc::kOutOfRange, "nav record {}: GPS week {} (at most {})", s.sequence,
                        week, kMaxGpsWeek);
    s.gps_time = GpsTime::from_week_tow_ns(week, tow_ns);
  } else if (week != 0 || tow != 0.0) {
    return make_error(Errc::kParse, "nav record {}: GPS time without its valid flag", s.sequence);
  }
  if (p[kOffStatus] > kNavStatusMax)
    return make_error(Errc::kOutOfRange, "nav record {}: status {} (0..{})", s.sequence,
                      p[kOffStatus], kNavStatusMax);
  s.status = static_cast<NavStatus>(p[kOffStatus]);
  s.lat_deg = get_f64(p + kOffLat);
  s.lon_deg = get_f64(p + kOffLon);
  s.height_m = get_f64(p + kOffHeight);
  for (std::size_t i = 0; i < 3; ++i) {
    s.vel_ned_m_s[i] = get_f32(p + kOffVel + 4 * i);
    s.pos_sigma_ned_m[i] = get_f32(p + kOffPosSigma + 4 * i);
    s.vel_sigma_ned_m_s[i] = get_f32(p + kOffVelSigma + 4 * i);
    s.att_sigma_deg[i] = get_f32(p + kOffAttSigma + 4 * i);
  }
  s.roll_deg = get_f32(p + kOffAtt);
  s.pitch_deg = get_f32(p + kOffAtt + 4);
  s.yaw_deg = get_f32(p + kOffAtt + 8);
  s.since_gnss_s = get_f32(p + kOffSinceGnss);
  if (!std::isfinite(s.lat_deg) || !std::isfinite(s.lon_deg) || !std::isfinite(s.height_m) ||
      !finite3(s.vel_ned_m_s) || !finite3(s.pos_sigma_ned_m) || !finite3(s.vel_sigma_ned_m_s) ||
      !finite3(s.att_sigma_deg) || !std::isfinite(s.roll_deg) || !std::isfinite(s.pitch_deg) ||
      !std::isfinite(s.yaw_deg) || !std::isfinite(s.since_gnss_s))
    return make_error(Errc::kParse, "nav record {}: a value is not finite", s.sequence);
  if (std::abs(s.lat_deg) > 90.0 || s.lon_deg <= -180.0 || s.lon_deg > 180.0)
    return make_error(Errc::kOutOfRange, "nav record {}: latitude {} / longitude {} deg",
                      s.sequence, s.lat_deg, s.lon_deg);
  r.bytes = kRecordBytes;
  return r;
}

}  // namespace gici::nav_export
