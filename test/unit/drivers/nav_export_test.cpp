// The IMU-rate export's encoders (drivers/nav_export): binary record, CAN
// frames held against docs/gici_nav.dbc (parsed here), NMEA GGA/RMC/HDT
// read back by the solution driver's parser, and the ECEF -> NED/Euler
// conversion.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <map>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "gici/core/constants.hpp"
#include "gici/core/geodesy.hpp"
#include "gici/nav_export/nav_can.hpp"
#include "gici/nav_export/nav_nmea.hpp"
#include "gici/nav_export/nav_record.hpp"
#include "gici/solution/nmea.hpp"

namespace gici::nav_export {
namespace {

NavExportState random_state(std::mt19937_64& rng, bool gps_valid, bool sigma_valid) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  NavExportState s;
  s.sequence = static_cast<std::uint32_t>(rng());
  s.board_time_ns = static_cast<std::int64_t>(rng() >> 2);
  s.gps_time_valid = gps_valid;
  if (gps_valid)
    s.gps_time = GpsTime::from_week_tow_ns(2300 + static_cast<int>(rng() % 100),
                                           static_cast<std::int64_t>(rng() % 604'800'000'000'000));
  s.status = static_cast<NavStatus>(rng() % 5);
  s.sigma_valid = sigma_valid;
  s.lat_deg = 89.9 * u(rng);
  s.lon_deg = 179.9 * u(rng);
  s.height_m = 2000.0 * u(rng);
  for (std::size_t i = 0; i < 3; ++i) {
    s.vel_ned_m_s[i] = 40.0 * u(rng);
    if (sigma_valid) {
      s.pos_sigma_ned_m[i] = 5.0 * (1.0 + u(rng));
      s.vel_sigma_ned_m_s[i] = 0.5 * (1.0 + u(rng));
      s.att_sigma_deg[i] = 2.0 * (1.0 + u(rng));
    }
  }
  s.roll_deg = 179.0 * u(rng);
  s.pitch_deg = 89.0 * u(rng);
  s.yaw_deg = 180.0 * (1.0 + u(rng)) * 0.9999;
  s.since_gnss_s = 10.0 * (1.0 + u(rng));
  return s;
}

float f32(double v) {
  return static_cast<float>(v);
}

// --- Binary record -------------------------------------------------------------

TEST(NavRecord, GivenRandomStatesWhenEncodedThenTheyDecodeBackFieldByField) {
  std::mt19937_64 rng(7);
  for (int n = 0; n < 2000; ++n) {
    const NavExportState s = random_state(rng, n % 3 != 0, n % 2 == 0);
    std::array<std::uint8_t, kRecordBytes> buf{};
    auto len = encode_record(s, buf);
    ASSERT_TRUE(len.ok()) << len.error().message();
    ASSERT_EQ(*len, kRecordBytes);
    auto d = decode_record(buf);
    ASSERT_TRUE(d.ok()) << d.error().message();
    const NavExportState& r = d->state;
    EXPECT_EQ(d->bytes, kRecordBytes);
    EXPECT_EQ(r.sequence, s.sequence);
    EXPECT_EQ(r.board_time_ns, s.board_time_ns);
    EXPECT_EQ(r.gps_time_valid, s.gps_time_valid);
    if (s.gps_time_valid) {
      EXPECT_EQ(r.gps_time.ns(), s.gps_time.ns());
    }
    EXPECT_EQ(r.status, s.status);
    EXPECT_EQ(r.sigma_valid, s.sigma_valid);
    EXPECT_EQ(r.lat_deg, s.lat_deg);
    EXPECT_EQ(r.lon_deg, s.lon_deg);
    EXPECT_EQ(r.height_m, s.height_m);
    for (std::size_t i = 0; i < 3; ++i) {
      EXPECT_EQ(f32(r.vel_ned_m_s[i]), f32(s.vel_ned_m_s[i]));
      EXPECT_EQ(f32(r.pos_sigma_ned_m[i]), f32(s.pos_sigma_ned_m[i]));
      EXPECT_EQ(f32(r.vel_sigma_ned_m_s[i]), f32(s.vel_sigma_ned_m_s[i]));
      EXPECT_EQ(f32(r.att_sigma_deg[i]), f32(s.att_sigma_deg[i]));
    }
    EXPECT_EQ(f32(r.roll_deg), f32(s.roll_deg));
    EXPECT_EQ(f32(r.pitch_deg), f32(s.pitch_deg));
    EXPECT_EQ(f32(r.yaw_deg), f32(s.yaw_deg));
    EXPECT_EQ(f32(r.since_gnss_s), f32(s.since_gnss_s));
    // Encoding the decoded state gives the same bytes.
    std::array<std::uint8_t, kRecordBytes> again{};
    ASSERT_TRUE(encode_record(r, again).ok());
    EXPECT_EQ(again, buf);
  }
}

TEST(NavRecord, GivenTheLayoutThenFieldsSitAtTheDocumentedOffsets) {
  NavExportState s;
  s.sequence = 0x04030201;
  s.board_time_ns = 0x0102030405060708;
  s.gps_time_valid = true;
  s.gps_time = GpsTime::from_week_tow_ns(2345, 345'600'000'000'000);  // 4 days
  s.status = NavStatus::kNavigating;
  s.lat_deg = 35.5;
  std::array<std::uint8_t, kRecordBytes> b{};
  ASSERT_TRUE(encode_record(s, b).ok());
  EXPECT_EQ(b[0], 0xAA);
  EXPECT_EQ(b[1], 0x4E);
  EXPECT_EQ(b[2], 1);
  EXPECT_EQ(b[3], 124);
  EXPECT_EQ(b[4], 0x01);  // sequence, little-endian
  EXPECT_EQ(b[7], 0x04);
  EXPECT_EQ(b[8], 0x08);  // board time
  EXPECT_EQ(b[15], 0x01);
  EXPECT_EQ(b[16] | (b[17] << 8), 2345);
  EXPECT_EQ(b[18], 0x01);  // GPS time valid, no sigmas
  double tow = 0.0, lat = 0.0;
  std::uint64_t bits = 0;
  for (int i = 0; i < 8; ++i)
    bits |= static_cast<std::uint64_t>(b[20 + static_cast<std::size_t>(i)]) << (8 * i);
  std::memcpy(&tow, &bits, 8);
  EXPECT_EQ(tow, 345600.0);
  EXPECT_EQ(b[28], 3);
  bits = 0;
  for (int i = 0; i < 8; ++i)
    bits |= static_cast<std::uint64_t>(b[32 + static_cast<std::size_t>(i)]) << (8 * i);
  std::memcpy(&lat, &bits, 8);
  EXPECT_EQ(lat, 35.5);
}

// Re-seals a record after an edit, so that the decoder looks past the CRC.
void reseal(std::array<std::uint8_t, kRecordBytes>& b) {
  // The CRC of the record is the OEM4 CRC-32; recompute by encoding the
  // edited bytes through a known-good record is not possible, so compute it
  // with the same polynomial here (reflected 0xEDB88320, init 0, no xor).
  std::uint32_t crc = 0;
  for (std::size_t i = 0; i < 120; ++i) {
    crc ^= b[i];
    for (int k = 0; k < 8; ++k)
      crc = (crc & 1U) != 0 ? (crc >> 1) ^ 0xEDB88320U : crc >> 1;
  }
  for (int i = 0; i < 4; ++i)
    b[120 + static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(crc >> (8 * i));
}

TEST(NavRecord, GivenCorruptOrShortBytesThenEachFaultHasItsOwnError) {
  std::mt19937_64 rng(3);
  const NavExportState s = random_state(rng, true, true);
  std::array<std::uint8_t, kRecordBytes> good{};
  ASSERT_TRUE(encode_record(s, good).ok());
  auto expect = [](std::span<const std::uint8_t> bytes, Errc code, const char* words) {
    auto d = decode_record(bytes);
    ASSERT_FALSE(d.ok());
    EXPECT_EQ(d.error().code(), code) << d.error().message();
    EXPECT_NE(d.error().message().find(words), std::string::npos) << d.error().message();
  };
  expect(std::span(good).first(3), Errc::kTruncated, "shorter than the 4-byte header");
  expect(std::span(good).first(100), Errc::kTruncated, "100 of 124 bytes");
  auto b = good;
  b[1] = 0x44;
  expect(b, Errc::kParse, "sync");
  b = good;
  b[2] = 2;
  expect(b, Errc::kUnsupported, "version 2");
  b = good;
  b[3] = 100;
  expect(b, Errc::kParse, "length field 100");
  // Every single-bit flip of the body or CRC is caught by the CRC.
  int caught = 0;
  for (std::size_t byte = 4; byte < kRecordBytes; ++byte) {
    for (int bit = 0; bit < 8; ++bit) {
      b = good;
      b[byte] = static_cast<std::uint8_t>(b[byte] ^ (1U << bit));
      auto d = decode_record(b);
      caught += (!d.ok() && d.error().code() == Errc::kChecksum) ? 1 : 0;
    }
  }
  EXPECT_EQ(caught, 120 * 8);
  b = good;
  b[28] = 5;
  reseal(b);
  expect(b, Errc::kOutOfRange, "status 5");
  b = good;
  b[30] = 1;
  reseal(b);
  expect(b, Errc::kParse, "reserved bytes");
  b = good;
  b[19] = 0x80;
  reseal(b);
  expect(b, Errc::kParse, "unknown flag bits");
  b = good;
  b[18] = 0;  // GPS time not valid, but week and seconds set
  reseal(b);
  expect(b, Errc::kParse, "without its valid flag");
  // Found by nav_export_fuzz: a week past 15250 overflowed the nanoseconds of GpsTime.
  b = good;
  b[16] = 0x40;
  b[17] = 0x9c;  // week 40000
  reseal(b);
  expect(b, Errc::kOutOfRange, "GPS week 40000");
  b = good;
  for (std::size_t i = 32; i < 40; ++i)
    b[i] = 0xff;  // latitude NaN
  reseal(b);
  expect(b, Errc::kParse, "not finite");
  // The encoder refuses what the decoder would.
  NavExportState bad = s;
  bad.lat_deg = 91.0;
  EXPECT_FALSE(encode_record(bad, good).ok());
  bad = s;
  bad.vel_ned_m_s[1] = 1e39;  // beyond float
  EXPECT_FALSE(encode_record(bad, good).ok());
  std::array<std::uint8_t, 50> small{};
  EXPECT_EQ(encode_record(s, small).error().code(), Errc::kOverflow);
}

// --- CAN ---------------------------------------------------------------------------

TEST(NavCan, GivenRandomStatesThenTheFramesDecodeToWithinHalfAStep) {
  std::mt19937_64 rng(11);
  const CanLayout layout;
  for (int n = 0; n < 2000; ++n) {
    const NavExportState s = random_state(rng, true, true);
    std::array<hal::CanFrame, kNavCanFrameCount> frames{};
    auto count = encode_can_frames(s, layout, frames);
    ASSERT_TRUE(count.ok()) << count.error().message();
    NavCanValues v;
    for (const hal::CanFrame& f : frames) {
      ASSERT_TRUE(hal::validate(f).ok());
      ASSERT_TRUE(decode_can_frame(f, layout, &v).ok());
    }
    EXPECT_EQ(v.seen, 0x3f);
    EXPECT_EQ(v.gps_week, s.gps_time.week());
    EXPECT_NEAR(v.gps_tow_s, s.gps_time.tow_s(), 1e-3);
    EXPECT_LE(v.gps_tow_s, s.gps_time.tow_s());  // truncated to the millisecond
    EXPECT_EQ(v.sequence, s.sequence & 0xffff);
    EXPECT_NEAR(v.lat_deg, s.lat_deg, 0.5e-7 + 1e-12);
    EXPECT_NEAR(v.lon_deg, s.lon_deg, 0.5e-7 + 1e-12);
    EXPECT_NEAR(v.height_m, s.height_m, 0.5e-3 + 1e-9);
    EXPECT_EQ(v.status, static_cast<double>(s.status));
    EXPECT_EQ(v.gps_time_valid, 1.0);
    EXPECT_EQ(v.sigma_valid, 1.0);
    EXPECT_NEAR(v.since_gnss_s, s.since_gnss_s, 0.005 + 1e-9);
    EXPECT_NEAR(v.vel_north_m_s, s.vel_ned_m_s[0], 0.005 + 1e-9);
    EXPECT_NEAR(v.vel_east_m_s, s.vel_ned_m_s[1], 0.005 + 1e-9);
    EXPECT_NEAR(v.vel_down_m_s, s.vel_ned_m_s[2], 0.005 + 1e-9);
    EXPECT_NEAR(v.roll_deg, s.roll_deg, 0.005 + 1e-9);
    EXPECT_NEAR(v.pitch_deg, s.pitch_deg, 0.005 + 1e-9);
    const double dyaw = std::remainder(v.yaw_deg - s.yaw_deg, 360.0);
    EXPECT_LE(std::abs(dyaw), 0.005 + 1e-9);
    EXPECT_NEAR(v.sigma_north_m, s.pos_sigma_ned_m[0], 0.5e-3 + 1e-9);
    EXPECT_NEAR(v.sigma_east_m, s.pos_sigma_ned_m[1], 0.5e-3 + 1e-9);
    EXPECT_NEAR(v.sigma_down_m, s.pos_sigma_ned_m[2], 0.5e-3 + 1e-9);
    EXPECT_NEAR(v.sigma_yaw_deg, s.att_sigma_deg[2], 0.005 + 1e-9);
  }
}

TEST(NavCan, GivenValuesBeyondTheSignalRangesThenTheyAreSaturated) {
  NavExportState s;
  s.vel_ned_m_s = {400.0, -400.0, 1.0};
  s.sigma_valid = true;
  s.pos_sigma_ned_m = {100.0, 0.0, 1.0};
  s.att_sigma_deg = {0.0, 0.0, 1000.0};
  s.since_gnss_s = 1e6;
  s.yaw_deg = 359.999;
  std::array<hal::CanFrame, kNavCanFrameCount> frames{};
  ASSERT_TRUE(encode_can_frames(s, CanLayout{}, frames).ok());
  NavCanValues v;
  for (const hal::CanFrame& f : frames)
    ASSERT_TRUE(decode_can_frame(f, CanLayout{}, &v).ok());
  EXPECT_NEAR(v.vel_north_m_s, 327.67, 1e-9);
  EXPECT_NEAR(v.vel_east_m_s, -327.68, 1e-9);
  EXPECT_NEAR(v.sigma_north_m, 65.535, 1e-9);
  EXPECT_NEAR(v.sigma_yaw_deg, 655.35, 1e-9);
  EXPECT_NEAR(v.since_gnss_s, 655.35, 1e-9);
  EXPECT_EQ(v.yaw_deg, 0.0);  // 359.999 rounds to 360 = 0
}

TEST(NavCan, GivenForeignOrDamagedFramesThenTheyAreRefusedWithTheReason) {
  const CanLayout layout;
  NavExportState s;
  s.status = NavStatus::kNavigating;
  std::array<hal::CanFrame, kNavCanFrameCount> frames{};
  ASSERT_TRUE(encode_can_frames(s, layout, frames).ok());
  NavCanValues v;
  auto expect = [&](const hal::CanFrame& f, Errc code, const char* words) {
    auto d = decode_can_frame(f, layout, &v);
    ASSERT_FALSE(d.ok());
    EXPECT_EQ(d.error().code(), code) << d.error().message();
    EXPECT_NE(d.error().message().find(words), std::string::npos) << d.error().message();
  };
  hal::CanFrame f = frames[0];
  f.id = 0x306;
  expect(f, Errc::kNotFound, "0x306 is not a navigation frame");
  f = frames[0];
  f.extended = true;
  expect(f, Errc::kNotFound, "extended");
  f = frames[3];
  f.dlc = 8;
  expect(f, Errc::kParse, "NAV_VELOCITY with 8 data bytes (expected 6)");
  f = frames[1];
  f.remote = true;
  expect(f, Errc::kParse, "remote");
  f = frames[2];
  f.data[4] = 9;
  expect(f, Errc::kOutOfRange, "status 9");
  f = frames[2];
  f.data[5] = 0x80;
  expect(f, Errc::kParse, "reserved bits");
  f = frames[4];
  f.data[4] = 0xff;
  f.data[5] = 0xff;
  expect(f, Errc::kOutOfRange, "yaw 65535");
  f = frames[0];
  f.data[5] = 0xff;
  expect(f, Errc::kOutOfRange, "time of week");
  // Found by nav_export_fuzz: week 40000 does not fit GpsTime.
  f = frames[0];
  f.data[0] = 0x40;
  f.data[1] = 0x9c;
  expect(f, Errc::kOutOfRange, "GPS week 40000");
  EXPECT_EQ(v.seen, 0u);
  CanLayout high;
  high.id_base = 0x7fc;
  EXPECT_FALSE(encode_can_frames(s, high, frames).ok());
}

// --- The DBC file against the decoder -------------------------------------------

struct DbcSignal {
  std::string name;
  int start = 0, length = 0;
  bool intel = true, is_signed = false;
  double factor = 1.0, offset = 0.0, min = 0.0, max = 0.0;
};
struct DbcMessage {
  std::uint32_t id = 0;
  std::string name;
  int dlc = 0;
  std::vector<DbcSignal> signals;
};

std::vector<DbcMessage> read_dbc(const std::string& path) {
  std::ifstream in(path);
  std::vector<DbcMessage> messages;
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream ls(line);
    std::string tag;
    ls >> tag;
    if (tag == "BO_") {
      DbcMessage m;
      std::string name, sender;
      ls >> m.id >> name >> m.dlc >> sender;
      m.name = name.substr(0, name.size() - 1);  // "NAME:"
      messages.push_back(m);
    } else if (tag == "SG_" && !messages.empty()) {
      // SG_ Name : start|length@1+ (factor,offset) [min|max] "unit" receiver
      DbcSignal s;
      std::string colon, layout, scale, range;
      ls >> s.name >> colon >> layout >> scale >> range;
      char bar = 0, at = 0, sign = 0, order = 0;
      std::istringstream lo(layout);
      lo >> s.start >> bar >> s.length >> at >> order >> sign;
      s.intel = order == '1';
      s.is_signed = sign == '-';
      std::sscanf(scale.c_str(), "(%lf,%lf)", &s.factor, &s.offset);
      std::sscanf(range.c_str(), "[%lf|%lf]", &s.min, &s.max);
      messages.back().signals.push_back(s);
    }
  }
  return messages;
}

// The decoder's value of a DBC signal, by name.
const std::map<std::string, double NavCanValues::*>& signal_fields() {
  static const std::map<std::string, double NavCanValues::*> m = {
      {"GpsWeek", &NavCanValues::gps_week},
      {"GpsTimeOfWeek", &NavCanValues::gps_tow_s},
      {"Sequence", &NavCanValues::sequence},
      {"Latitude", &NavCanValues::lat_deg},
      {"Longitude", &NavCanValues::lon_deg},
      {"Height", &NavCanValues::height_m},
      {"Status", &NavCanValues::status},
      {"GpsTimeValid", &NavCanValues::gps_time_valid},
      {"SigmaValid", &NavCanValues::sigma_valid},
      {"SinceGnss", &NavCanValues::since_gnss_s},
      {"VelNorth", &NavCanValues::vel_north_m_s},
      {"VelEast", &NavCanValues::vel_east_m_s},
      {"VelDown", &NavCanValues::vel_down_m_s},
      {"Roll", &NavCanValues::roll_deg},
      {"Pitch", &NavCanValues::pitch_deg},
      {"Yaw", &NavCanValues::yaw_deg},
      {"SigmaNorth", &NavCanValues::sigma_north_m},
      {"SigmaEast", &NavCanValues::sigma_east_m},
      {"SigmaDown", &NavCanValues::sigma_down_m},
      {"SigmaYaw", &NavCanValues::sigma_yaw_deg},
  };
  return m;
}

// Value of a signal from the frame bytes, by the DBC's definition alone.
double dbc_value(const DbcSignal& s, const hal::CanFrame& f) {
  std::uint64_t raw = 0;
  for (int i = 0; i < s.length; ++i) {
    const int bit = s.start + i;  // Intel: start is the LSB, bits ascend
    if (((f.data[static_cast<std::size_t>(bit / 8)] >> (bit % 8)) & 1U) != 0)
      raw |= std::uint64_t{1} << i;
  }
  double value = static_cast<double>(raw);
  if (s.is_signed && ((raw >> (s.length - 1)) & 1U) != 0)
    value -= std::ldexp(1.0, s.length);
  return value * s.factor + s.offset;
}

TEST(NavCanDbc, GivenTheDbcFileThenItsSignalsDecodeTheFramesAsTheDecoderDoes) {
  const std::string path = std::string(GICI_SOURCE_DIR) + "/docs/gici_nav.dbc";
  const std::vector<DbcMessage> dbc = read_dbc(path);
  ASSERT_EQ(dbc.size(), kNavCanFrameCount) << path;
  std::size_t signal_count = 0;
  const CanLayout layout;
  for (std::size_t k = 0; k < dbc.size(); ++k) {
    EXPECT_EQ(dbc[k].id, layout.id_base + k);
    EXPECT_EQ(dbc[k].name, to_string(static_cast<NavCanFrame>(k)));
    signal_count += dbc[k].signals.size();
    for (const DbcSignal& s : dbc[k].signals) {
      EXPECT_TRUE(s.intel) << s.name;
      EXPECT_LE(s.start + s.length, dbc[k].dlc * 8) << s.name;
      EXPECT_EQ(signal_fields().count(s.name), 1u) << s.name << " has no decoder field";
    }
  }
  EXPECT_EQ(signal_count, signal_fields().size());  // every decoder field is in the file
  std::mt19937_64 rng(5);
  int compared = 0;
  for (int n = 0; n < 1000; ++n) {
    NavExportState st = random_state(rng, n % 4 != 0, n % 3 != 0);
    std::array<hal::CanFrame, kNavCanFrameCount> frames{};
    ASSERT_TRUE(encode_can_frames(st, layout, frames).ok());
    for (std::size_t k = 0; k < kNavCanFrameCount; ++k) {
      EXPECT_EQ(frames[k].dlc, dbc[k].dlc);
      NavCanValues v;
      ASSERT_TRUE(decode_can_frame(frames[k], layout, &v).ok());
      for (const DbcSignal& s : dbc[k].signals) {
        const double by_dbc = dbc_value(s, frames[k]);
        const double by_decoder = v.*(signal_fields().at(s.name));
        EXPECT_NEAR(by_dbc, by_decoder, 1e-12 * std::max(1.0, std::abs(by_decoder))) << s.name;
        EXPECT_GE(by_dbc, s.min - 1e-9) << s.name;
        EXPECT_LE(by_dbc, s.max + 1e-9) << s.name;
        ++compared;
      }
    }
  }
  EXPECT_EQ(compared, 1000 * 20);
}

// --- NMEA ----------------------------------------------------------------------------

TEST(NavNmea, GivenAStateThenGgaRmcAndHdtParseBackWithTheSameFigures) {
  NavExportState s;
  s.gps_time_valid = true;
  s.gps_time = GpsTime::from_week_tow_ns(2345, 200'000'500'000'000);
  s.status = NavStatus::kNavigating;
  s.lat_deg = 35.712345678;
  s.lon_deg = 139.498765432;
  s.height_m = 61.25;
  s.vel_ned_m_s = {3.0, 4.0, 0.1};
  s.yaw_deg = 53.1301;
  NmeaExportOptions options;
  options.quality = SolutionQuality::kFix;
  std::array<char, 400> buf{};
  auto n = encode_nmea(s, options, buf);
  ASSERT_TRUE(n.ok()) << n.error().message();
  const std::string text(buf.data(), *n);
  std::vector<std::string> lines;
  std::size_t from = 0;
  while (from < text.size()) {
    const std::size_t end = text.find("\r\n", from);
    ASSERT_NE(end, std::string::npos);
    lines.push_back(text.substr(from, end + 2 - from));
    from = end + 2;
  }
  ASSERT_EQ(lines.size(), 3u) << text;
  auto gga = solution::nmea::parse_sentence(lines[0]);
  ASSERT_TRUE(gga.ok()) << gga.error().message();
  auto g = solution::nmea::decode_gga(*gga);
  ASSERT_TRUE(g.ok());
  EXPECT_NEAR(*g->lat_deg, s.lat_deg, 1e-7);
  EXPECT_NEAR(*g->lon_deg, s.lon_deg, 1e-7);
  EXPECT_EQ(g->quality, 4);
  EXPECT_NEAR(*g->altitude_msl_m, 61.25, 0.01);
  auto rmc = solution::nmea::parse_sentence(lines[1]);
  ASSERT_TRUE(rmc.ok()) << rmc.error().message();
  auto r = solution::nmea::decode_rmc(*rmc);
  ASSERT_TRUE(r.ok());
  EXPECT_NEAR(*r->speed_knots, 5.0 * 3600.0 / 1852.0, 0.01);
  EXPECT_NEAR(*r->course_deg, std::atan2(4.0, 3.0) * kRadToDeg, 0.1);
  auto hdt = solution::nmea::parse_sentence(lines[2]);
  ASSERT_TRUE(hdt.ok()) << hdt.error().message();  // checksum checked by the parser
  EXPECT_EQ(hdt->formatter, "HDT");
  EXPECT_EQ(hdt->talker, "GP");
  ASSERT_EQ(hdt->field_count, 2u);
  EXPECT_EQ(hdt->fields[0], "53.13");
  EXPECT_EQ(hdt->fields[1], "T");
  // Dead reckoning: quality 6.
  s.status = NavStatus::kDeadReckoning;
  n = encode_nmea(s, options, buf);
  ASSERT_TRUE(n.ok());
  auto dr = solution::nmea::decode_gga(*solution::nmea::parse_sentence(
      std::string_view(buf.data(), std::string_view(buf.data(), *n).find('\n') + 1)));
  ASSERT_TRUE(dr.ok());
  EXPECT_EQ(dr->quality, 6);
}

TEST(NavNmea, GivenHeadingsAtTheWrapOrNoGpsTimeThenHdtWrapsAndNmeaRefuses) {
  std::array<char, 40> buf{};
  auto n = encode_hdt(359.999, "GN", buf);
  ASSERT_TRUE(n.ok());
  EXPECT_EQ(std::string(buf.data(), *n).substr(0, 13), "$GNHDT,0.00,T");
  n = encode_hdt(-90.0, "GN", buf);
  ASSERT_TRUE(n.ok());
  EXPECT_EQ(std::string(buf.data(), *n).substr(0, 15), "$GNHDT,270.00,T");
  EXPECT_FALSE(encode_hdt(std::nan(""), "GN", buf).ok());
  std::array<char, 10> tiny{};
  EXPECT_EQ(encode_hdt(10.0, "GN", tiny).error().code(), Errc::kOverflow);
  NavExportState s;
  auto none = encode_nmea(s, NmeaExportOptions{}, buf);
  ASSERT_FALSE(none.ok());
  EXPECT_EQ(none.error().code(), Errc::kUnsupported);
}

// --- ECEF -> NED and Euler angles ----------------------------------------------

TEST(NavState, GivenAKnownAttitudeAndVelocityThenTheNedFiguresComeBack) {
  const Geodetic geo{35.3 * kDegToRad, 139.5 * kDegToRad, 60.0};
  const Eigen::Vector3d p = geodetic_to_ecef(geo);
  const Eigen::Matrix3d r_enu_e = rotation_ecef_to_enu(geo);
  Eigen::Matrix3d r_ned_enu;
  r_ned_enu << 0, 1, 0, 1, 0, 0, 0, 0, -1;
  const Eigen::Matrix3d r_ned_e = r_ned_enu * r_enu_e;
  const double roll = 5.0, pitch = -3.0, yaw = 250.0;
  const Eigen::Matrix3d r_nb = (Eigen::AngleAxisd(yaw * kDegToRad, Eigen::Vector3d::UnitZ()) *
                                Eigen::AngleAxisd(pitch * kDegToRad, Eigen::Vector3d::UnitY()) *
                                Eigen::AngleAxisd(roll * kDegToRad, Eigen::Vector3d::UnitX()))
                                   .toRotationMatrix();
  const Eigen::Vector3d v_ned(1.0, -2.0, 0.5);
  NavExportState s;
  set_from_ecef(p, r_ned_e.transpose() * v_ned, r_ned_e.transpose() * r_nb, &s);
  EXPECT_NEAR(s.lat_deg, 35.3, 1e-9);
  EXPECT_NEAR(s.lon_deg, 139.5, 1e-9);
  EXPECT_NEAR(s.height_m, 60.0, 1e-4);
  EXPECT_NEAR(s.vel_ned_m_s[0], 1.0, 1e-12);
  EXPECT_NEAR(s.vel_ned_m_s[1], -2.0, 1e-12);
  EXPECT_NEAR(s.vel_ned_m_s[2], 0.5, 1e-12);
  EXPECT_NEAR(s.roll_deg, roll, 1e-9);
  EXPECT_NEAR(s.pitch_deg, pitch, 1e-9);
  EXPECT_NEAR(s.yaw_deg, yaw, 1e-9);
}

}  // namespace
}  // namespace gici::nav_export
