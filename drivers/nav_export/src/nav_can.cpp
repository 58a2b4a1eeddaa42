#include "gici/nav_export/nav_can.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace gici::nav_export {
namespace {

constexpr std::array<std::uint8_t, kNavCanFrameCount> kDlc = {8, 8, 8, 6, 6, 8};

void put_bits(std::array<std::uint8_t, hal::kCanMaxDlc>& d, int start, int length,
              std::uint64_t raw) noexcept {
  for (int i = 0; i < length; ++i) {
    const int bit = start + i;
    const auto byte = static_cast<std::size_t>(bit / 8);
    const auto mask = static_cast<std::uint8_t>(1U << (bit % 8));
    if (((raw >> i) & 1U) != 0)
      d[byte] = static_cast<std::uint8_t>(d[byte] | mask);
    else
      d[byte] = static_cast<std::uint8_t>(d[byte] & ~mask);
  }
}
std::uint64_t get_bits(const std::array<std::uint8_t, hal::kCanMaxDlc>& d, int start,
                       int length) noexcept {
  std::uint64_t raw = 0;
  for (int i = 0; i < length; ++i) {
    const int bit = start + i;
    if (((d[static_cast<std::size_t>(bit / 8)] >> (bit % 8)) & 1U) != 0)
      raw |= std::uint64_t{1} << i;
  }
  return raw;
}
std::int64_t get_signed(const std::array<std::uint8_t, hal::kCanMaxDlc>& d, int start,
                        int length) noexcept {
  const std::uint64_t raw = get_bits(d, start, length);
  const std::uint64_t sign = std::uint64_t{1} << (length - 1);
  return static_cast<std::int64_t>(raw ^ sign) - static_cast<std::int64_t>(sign);
}

// Rounds value / factor to the nearest integer, saturated to [lo, hi].
std::int64_t quantise(double value, double factor, std::int64_t lo, std::int64_t hi) noexcept {
  const double q = std::round(value / factor);
  if (!(q > static_cast<double>(lo)))
    return lo;
  if (!(q < static_cast<double>(hi)))
    return hi;
  return static_cast<std::int64_t>(q);
}
void put_signed(std::array<std::uint8_t, hal::kCanMaxDlc>& d, int start, int length, double value,
                double factor) noexcept {
  const std::int64_t hi = (std::int64_t{1} << (length - 1)) - 1;
  const std::int64_t raw = quantise(value, factor, -hi - 1, hi);
  put_bits(d, start, length, static_cast<std::uint64_t>(raw));
}
void put_unsigned(std::array<std::uint8_t, hal::kCanMaxDlc>& d, int start, int length, double value,
                  double factor) noexcept {
  const std::int64_t hi = (std::int64_t{1} << length) - 1;
  put_bits(d, start, length, static_cast<std::uint64_t>(quantise(value, factor, 0, hi)));
}

bool finite_state(const NavExportState& s) noexcept {
  const double v[] = {s.lat_deg,
                      s.lon_deg,
                      s.height_m,
                      s.vel_ned_m_s[0],
                      s.vel_ned_m_s[1],
                      s.vel_ned_m_s[2],
                      s.roll_deg,
                      s.pitch_deg,
                      s.yaw_deg,
                      s.pos_sigma_ned_m[0],
                      s.pos_sigma_ned_m[1],
                      s.pos_sigma_ned_m[2],
                      s.att_sigma_deg[2],
                      s.since_gnss_s};
  return std::all_of(std::begin(v), std::end(v), [](double x) { return std::isfinite(x); });
}

}  // namespace

const char* to_string(NavCanFrame frame) noexcept {
  switch (frame) {
    case NavCanFrame::kTime:
      return "NAV_TIME";
    case NavCanFrame::kPosition:
      return "NAV_POSITION";
    case NavCanFrame::kHeightStatus:
      return "NAV_HEIGHT_STATUS";
    case NavCanFrame::kVelocity:
      return "NAV_VELOCITY";
    case NavCanFrame::kAttitude:
      return "NAV_ATTITUDE";
    case NavCanFrame::kSigma:
      return "NAV_SIGMA";
  }
  return "unknown";
}

Result<std::size_t> encode_can_frames(const NavExportState& s, const CanLayout& layout,
                                      std::span<hal::CanFrame> out) noexcept {
  if (out.size() < kNavCanFrameCount)
    return make_error(Errc::kOverflow, "nav CAN: room for {} frames (needs {})", out.size(),
                      kNavCanFrameCount);
  const std::uint32_t id_max = layout.extended ? hal::kCanExtendedIdMax : hal::kCanStandardIdMax;
  if (layout.id_base > id_max - (kNavCanFrameCount - 1))
    return make_error(Errc::kInvalidArgument, "nav CAN: id base 0x{:x} leaves no room for 6 ids",
                      layout.id_base);
  if (!finite_state(s))
    return make_error(Errc::kInvalidArgument, "nav CAN: state {} has a non-finite value",
                      s.sequence);
  for (std::size_t k = 0; k < kNavCanFrameCount; ++k) {
    hal::CanFrame& f = out[k];
    f = hal::CanFrame{};
    f.id = layout.id_base + static_cast<std::uint32_t>(k);
    f.extended = layout.extended;
    f.dlc = kDlc[k];
  }
  auto& time = out[0].data;
  if (s.gps_time_valid) {
    put_unsigned(time, 0, 16, s.gps_time.week(), 1.0);
    put_bits(time, 16, 32, static_cast<std::uint64_t>(s.gps_time.tow_ns() / 1'000'000));
  }
  put_bits(time, 48, 16, s.sequence & 0xffffU);
  auto& pos = out[1].data;
  put_signed(pos, 0, 32, s.lat_deg, 1e-7);
  put_signed(pos, 32, 32, s.lon_deg, 1e-7);
  auto& hs = out[2].data;
  put_signed(hs, 0, 32, s.height_m, 1e-3);
  put_bits(hs, 32, 8, static_cast<std::uint8_t>(s.status));
  put_bits(hs, 40, 1, s.gps_time_valid ? 1 : 0);
  put_bits(hs, 41, 1, s.sigma_valid ? 1 : 0);
  put_unsigned(hs, 48, 16, s.since_gnss_s, 0.01);
  auto& vel = out[3].data;
  for (int i = 0; i < 3; ++i)
    put_signed(vel, 16 * i, 16, s.vel_ned_m_s[static_cast<std::size_t>(i)], 0.01);
  auto& att = out[4].data;
  put_signed(att, 0, 16, s.roll_deg, 0.01);
  put_signed(att, 16, 16, s.pitch_deg, 0.01);
  // Yaw in [0, 360): 359.996 rounds to 36000, which is 0.
  std::int64_t yaw = quantise(s.yaw_deg, 0.01, 0, 36000);
  if (yaw >= 36000)
    yaw = 0;
  put_bits(att, 32, 16, static_cast<std::uint64_t>(yaw));
  auto& sig = out[5].data;
  if (s.sigma_valid) {
    for (int i = 0; i < 3; ++i)
      put_unsigned(sig, 16 * i, 16, s.pos_sigma_ned_m[static_cast<std::size_t>(i)], 1e-3);
    put_unsigned(sig, 48, 16, s.att_sigma_deg[2], 0.01);
  }
  return kNavCanFrameCount;
}

Result<NavCanFrame> decode_can_frame(const hal::CanFrame& f, const CanLayout& layout,
                                     NavCanValues* v) noexcept {
  if (f.extended != layout.extended || f.id < layout.id_base ||
      f.id >= layout.id_base + kNavCanFrameCount)
    return make_error(Errc::kNotFound, "nav CAN: id 0x{:x}{} is not a navigation frame", f.id,
                      f.extended ? " (extended)" : "");
  const auto k = static_cast<std::size_t>(f.id - layout.id_base);
  const auto kind = static_cast<NavCanFrame>(k);
  if (f.remote)
    return make_error(Errc::kParse, "nav CAN: {} as a remote frame", to_string(kind));
  if (f.dlc != kDlc[k])
    return make_error(Errc::kParse, "nav CAN: {} with {} data bytes (expected {})", to_string(kind),
                      f.dlc, kDlc[k]);
  const auto& d = f.data;
  switch (kind) {
    case NavCanFrame::kTime: {
      const std::uint64_t tow_ms = get_bits(d, 16, 32);
      if (tow_ms >= 604'800'000U)
        return make_error(Errc::kOutOfRange, "nav CAN: NAV_TIME time of week {} ms", tow_ms);
      if (get_bits(d, 0, 16) > static_cast<std::uint64_t>(kMaxGpsWeek))
        return make_error(Errc::kOutOfRange, "nav CAN: NAV_TIME GPS week {} (at most {})",
                          get_bits(d, 0, 16), kMaxGpsWeek);
      v->gps_week = static_cast<double>(get_bits(d, 0, 16));
      v->gps_tow_s = static_cast<double>(tow_ms) * 0.001;
      v->sequence = static_cast<double>(get_bits(d, 48, 16));
      break;
    }
    case NavCanFrame::kPosition: {
      const std::int64_t lat = get_signed(d, 0, 32);
      const std::int64_t lon = get_signed(d, 32, 32);
      if (lat < -900'000'000 || lat > 900'000'000 || lon < -1'800'000'000 || lon > 1'800'000'000)
        return make_error(Errc::kOutOfRange, "nav CAN: NAV_POSITION latitude {} / longitude {}",
                          lat, lon);
      v->lat_deg = static_cast<double>(lat) * 1e-7;
      v->lon_deg = static_cast<double>(lon) * 1e-7;
      break;
    }
    case NavCanFrame::kHeightStatus: {
      const std::uint64_t status = get_bits(d, 32, 8);
      if (status > kNavStatusMax)
        return make_error(Errc::kOutOfRange, "nav CAN: NAV_HEIGHT_STATUS status {}", status);
      if (get_bits(d, 42, 6) != 0)
        return make_error(Errc::kParse, "nav CAN: NAV_HEIGHT_STATUS reserved bits 42-47 set");
      v->height_m = static_cast<double>(get_signed(d, 0, 32)) * 1e-3;
      v->status = static_cast<double>(status);
      v->gps_time_valid = static_cast<double>(get_bits(d, 40, 1));
      v->sigma_valid = static_cast<double>(get_bits(d, 41, 1));
      v->since_gnss_s = static_cast<double>(get_bits(d, 48, 16)) * 0.01;
      break;
    }
    case NavCanFrame::kVelocity:
      v->vel_north_m_s = static_cast<double>(get_signed(d, 0, 16)) * 0.01;
      v->vel_east_m_s = static_cast<double>(get_signed(d, 16, 16)) * 0.01;
      v->vel_down_m_s = static_cast<double>(get_signed(d, 32, 16)) * 0.01;
      break;
    case NavCanFrame::kAttitude: {
      const std::uint64_t yaw = get_bits(d, 32, 16);
      if (yaw >= 36000)
        return make_error(Errc::kOutOfRange, "nav CAN: NAV_ATTITUDE yaw {} (0.01 deg)", yaw);
      v->roll_deg = static_cast<double>(get_signed(d, 0, 16)) * 0.01;
      v->pitch_deg = static_cast<double>(get_signed(d, 16, 16)) * 0.01;
      v->yaw_deg = static_cast<double>(yaw) * 0.01;
      break;
    }
    case NavCanFrame::kSigma:
      v->sigma_north_m = static_cast<double>(get_bits(d, 0, 16)) * 1e-3;
      v->sigma_east_m = static_cast<double>(get_bits(d, 16, 16)) * 1e-3;
      v->sigma_down_m = static_cast<double>(get_bits(d, 32, 16)) * 1e-3;
      v->sigma_yaw_deg = static_cast<double>(get_bits(d, 48, 16)) * 0.01;
      break;
  }
  v->seen = static_cast<std::uint8_t>(v->seen | (1U << k));
  return kind;
}

}  // namespace gici::nav_export
