// libFuzzer target for the IMU-rate export decoders (drivers/nav_export).
//
// The first byte selects the decoder:
//   even: the rest is a binary navigation record. A record that decodes is
//         encoded again from its state; that encoding decodes to the same
//         state and encodes to the same bytes again (one round fixes the
//         only lossy field, the seconds of week rounded to the nanosecond).
//   odd:  the rest is a list of CAN frames, 11 bytes each: id (2 bytes,
//         little-endian, 11 bits used), a byte of flags (bit 0 extended,
//         bit 1 remote, bits 4-7 the data length) and 8 data bytes. A frame
//         that decodes gives back its data bytes when its values are
//         encoded again.
// A broken check ends the run with a trap.
#include <array>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <span>

#include "gici/nav_export/nav_can.hpp"
#include "gici/nav_export/nav_record.hpp"

namespace {

using namespace gici::nav_export;

void check(bool condition) {
  if (!condition)
    __builtin_trap();
}

bool same(const NavExportState& a, const NavExportState& b) {
  auto eq3 = [](const std::array<double, 3>& x, const std::array<double, 3>& y) {
    return std::memcmp(x.data(), y.data(), sizeof(double) * 3) == 0;
  };
  return a.sequence == b.sequence && a.board_time_ns == b.board_time_ns &&
         a.gps_time_valid == b.gps_time_valid && a.gps_time.ns() == b.gps_time.ns() &&
         a.status == b.status && a.sigma_valid == b.sigma_valid && a.lat_deg == b.lat_deg &&
         a.lon_deg == b.lon_deg && a.height_m == b.height_m && eq3(a.vel_ned_m_s, b.vel_ned_m_s) &&
         a.roll_deg == b.roll_deg && a.pitch_deg == b.pitch_deg && a.yaw_deg == b.yaw_deg &&
         eq3(a.pos_sigma_ned_m, b.pos_sigma_ned_m) &&
         eq3(a.vel_sigma_ned_m_s, b.vel_sigma_ned_m_s) && eq3(a.att_sigma_deg, b.att_sigma_deg) &&
         a.since_gnss_s == b.since_gnss_s;
}

void fuzz_record(std::span<const std::uint8_t> in) {
  auto d = decode_record(in);
  if (!d.ok())
    return;
  check(d->bytes == kRecordBytes && in.size() >= kRecordBytes);
  std::array<std::uint8_t, kRecordBytes> once{}, twice{};
  check(encode_record(d->state, once).ok());
  auto again = decode_record(once);
  check(again.ok());
  check(encode_record(again->state, twice).ok());
  check(once == twice);
  auto third = decode_record(twice);
  check(third.ok() && same(third->state, again->state));
}

void fuzz_can(std::span<const std::uint8_t> in) {
  const CanLayout layout;
  NavCanValues v;
  for (std::size_t off = 0; off + 11 <= in.size(); off += 11) {
    gici::hal::CanFrame f;
    f.id = static_cast<std::uint32_t>(in[off] | (in[off + 1] << 8)) & 0x7ffU;
    f.extended = (in[off + 2] & 1U) != 0;
    f.remote = (in[off + 2] & 2U) != 0;
    f.dlc = static_cast<std::uint8_t>(in[off + 2] >> 4);
    if (f.dlc > 8)
      continue;
    std::memcpy(f.data.data(), in.data() + off + 3, 8);
    auto kind = decode_can_frame(f, layout, &v);
    if (!kind.ok())
      continue;
    const auto k = static_cast<std::size_t>(*kind);
    check((v.seen & (1U << k)) != 0);
    // Encode the values of every frame again and compare this one's bytes.
    NavExportState s;
    s.gps_time_valid = true;
    s.gps_time = gici::GpsTime::from_week_tow_ns(
        static_cast<std::int32_t>(v.gps_week),
        static_cast<std::int64_t>(v.gps_tow_s * 1000.0 + 0.5) * 1'000'000);
    s.sequence = static_cast<std::uint32_t>(v.sequence);
    s.lat_deg = v.lat_deg;
    s.lon_deg = v.lon_deg;
    s.height_m = v.height_m;
    s.status = static_cast<NavStatus>(static_cast<int>(v.status));
    s.gps_time_valid = true;
    s.sigma_valid = true;
    s.since_gnss_s = v.since_gnss_s;
    s.vel_ned_m_s = {v.vel_north_m_s, v.vel_east_m_s, v.vel_down_m_s};
    s.roll_deg = v.roll_deg;
    s.pitch_deg = v.pitch_deg;
    s.yaw_deg = v.yaw_deg;
    s.pos_sigma_ned_m = {v.sigma_north_m, v.sigma_east_m, v.sigma_down_m};
    s.att_sigma_deg = {0.0, 0.0, v.sigma_yaw_deg};
    std::array<gici::hal::CanFrame, kNavCanFrameCount> out{};
    check(encode_can_frames(s, layout, out).ok());
    const gici::hal::CanFrame& e = out[k];
    check(e.id == f.id && e.dlc == f.dlc);
    if (*kind == NavCanFrame::kHeightStatus) {
      // The flag bits come from the frame itself.
      check(v.gps_time_valid == ((f.data[5] & 1U) != 0 ? 1.0 : 0.0));
      check(v.sigma_valid == ((f.data[5] & 2U) != 0 ? 1.0 : 0.0));
      std::array<std::uint8_t, 8> want = f.data;
      want[5] = static_cast<std::uint8_t>(want[5] | 3U);
      check(std::memcmp(e.data.data(), want.data(), f.dlc) == 0);
    } else {
      check(std::memcmp(e.data.data(), f.data.data(), f.dlc) == 0);
    }
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1)
    return 0;
  const std::span<const std::uint8_t> rest(data + 1, size - 1);
  if ((data[0] & 1U) == 0)
    fuzz_record(rest);
  else
    fuzz_can(rest);
  return 0;
}
