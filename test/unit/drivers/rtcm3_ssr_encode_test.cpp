// SSR encoder: decode_ssr(encode_ssr(m)) gives back m within each field's
// resolution (decode_ssr itself is checked against bit-by-bit messages in
// rtcm3_decoder_test.cpp), and values that do not fit are refused.
#include <gtest/gtest.h>

#include <random>

#include "gici/rtcm3/decode.hpp"
#include "gici/rtcm3/decoder.hpp"
#include "gici/rtcm3/encode.hpp"
#include "gici/rtcm3/framer.hpp"

namespace gici::rtcm3 {
namespace {

const GpsTime kEpoch = GpsTime::from_civil_unchecked(CivilTime{2020, 6, 25, 10, 30, 5'000'000'000});

SatId sat(GnssSystem system, int prn) {
  return make_sat_id(system, prn).value();
}

// A message of `number` with `nsat` satellites of random values spanning
// most of each field's range.
SsrMessage random_message(std::uint16_t number, SsrKind kind, GnssSystem system, int nsat,
                          std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  SsrMessage m;
  m.header.message_number = number;
  m.header.kind = kind;
  m.header.system = system;
  m.header.epoch = kEpoch;
  m.header.update_interval_s = 5.0;
  m.header.iod_ssr = 11;
  m.header.provider_id = 4321;
  m.header.solution_id = 3;
  m.header.regional_datum = kind == SsrKind::kOrbit;
  m.header.multiple_message = true;
  m.num_sats = static_cast<std::uint8_t>(nsat);
  for (int i = 0; i < nsat; ++i) {
    SsrSatellite& s = m.sats[static_cast<std::size_t>(i)];
    s.sat = sat(system, i + 1);
    s.iod = static_cast<std::uint32_t>(system == GnssSystem::kGalileo ? 1000 - i : 200 - i);
    s.orbit_m = {u(rng) * 200.0, u(rng) * 200.0, u(rng) * 200.0};
    s.orbit_rate_m_s = {u(rng) * 1.0, u(rng) * 1.0, u(rng) * 1.0};
    s.clock = {u(rng) * 200.0, u(rng) * 1.0, u(rng) * 1.3e-3};
    s.high_rate_clock_m = u(rng) * 200.0;
    s.num_code_biases = 3;
    const char* codes = system == GnssSystem::kGalileo ? "1C5Q7Q" : "1C1W2W";
    for (int b = 0; b < 3; ++b) {
      s.code_biases[static_cast<std::size_t>(b)] = {
          SignalCode{static_cast<std::uint8_t>(codes[2 * b] - '0'), codes[2 * b + 1]},
          u(rng) * 80.0};
    }
  }
  return m;
}

void expect_equal_within_resolution(const SsrMessage& in, const SsrMessage& out) {
  EXPECT_EQ(out.header.message_number, in.header.message_number);
  EXPECT_EQ(out.header.kind, in.header.kind);
  EXPECT_EQ(out.header.system, in.header.system);
  EXPECT_EQ(out.header.epoch, in.header.epoch);
  EXPECT_EQ(out.header.update_interval_s, in.header.update_interval_s);
  EXPECT_EQ(out.header.iod_ssr, in.header.iod_ssr);
  EXPECT_EQ(out.header.provider_id, in.header.provider_id);
  EXPECT_EQ(out.header.solution_id, in.header.solution_id);
  EXPECT_EQ(out.header.multiple_message, in.header.multiple_message);
  ASSERT_EQ(out.num_sats, in.num_sats);
  const SsrKind k = in.header.kind;
  const bool orbit = k == SsrKind::kOrbit || k == SsrKind::kCombined;
  const bool clock = k == SsrKind::kClock || k == SsrKind::kCombined;
  if (orbit) {
    EXPECT_EQ(out.header.regional_datum, in.header.regional_datum);
  }
  for (std::size_t i = 0; i < in.num_sats; ++i) {
    const SsrSatellite& a = in.sats[i];
    const SsrSatellite& b = out.sats[i];
    EXPECT_EQ(b.sat, a.sat);
    if (orbit) {
      EXPECT_EQ(b.iod, a.iod);
      const double res[3] = {0.1e-3, 0.4e-3, 0.4e-3};
      const double rate_res[3] = {0.001e-3, 0.004e-3, 0.004e-3};
      for (int j = 0; j < 3; ++j) {
        EXPECT_NEAR(b.orbit_m[j], a.orbit_m[j], res[j] / 2 * 1.0001);
        EXPECT_NEAR(b.orbit_rate_m_s[j], a.orbit_rate_m_s[j], rate_res[j] / 2 * 1.0001);
      }
    }
    if (clock) {
      EXPECT_NEAR(b.clock[0], a.clock[0], 0.05e-3 * 1.0001);
      EXPECT_NEAR(b.clock[1], a.clock[1], 0.0005e-3 * 1.0001);
      EXPECT_NEAR(b.clock[2], a.clock[2], 0.00001e-3 * 1.0001);
    }
    if (k == SsrKind::kHighRateClock) {
      EXPECT_NEAR(b.high_rate_clock_m, a.high_rate_clock_m, 0.05e-3 * 1.0001);
    }
    if (k == SsrKind::kCodeBias) {
      ASSERT_EQ(b.num_code_biases, a.num_code_biases);
      for (std::size_t j = 0; j < a.num_code_biases; ++j) {
        EXPECT_EQ(b.code_biases[j].code, a.code_biases[j].code);
        EXPECT_NEAR(b.code_biases[j].bias_m, a.code_biases[j].bias_m, 0.005 * 1.0001);
      }
    }
  }
}

struct Case {
  std::uint16_t number;
  std::uint8_t igs;
  SsrKind kind;
  GnssSystem system;
};

TEST(Rtcm3SsrEncode, GivenGpsAndGalileoMessagesWhenEncodedAndDecodedThenEqualWithinResolution) {
  const Case cases[] = {
      {1057, 0, SsrKind::kOrbit, GnssSystem::kGps},
      {1058, 0, SsrKind::kClock, GnssSystem::kGps},
      {1059, 0, SsrKind::kCodeBias, GnssSystem::kGps},
      {1060, 0, SsrKind::kCombined, GnssSystem::kGps},
      {1062, 0, SsrKind::kHighRateClock, GnssSystem::kGps},
      {1240, 0, SsrKind::kOrbit, GnssSystem::kGalileo},
      {1241, 0, SsrKind::kClock, GnssSystem::kGalileo},
      {1242, 0, SsrKind::kCodeBias, GnssSystem::kGalileo},
      {1243, 0, SsrKind::kCombined, GnssSystem::kGalileo},
      {4076, 21, SsrKind::kOrbit, GnssSystem::kGps},
      {4076, 23, SsrKind::kCombined, GnssSystem::kGps},
      {4076, 63, SsrKind::kCombined, GnssSystem::kGalileo},
  };
  std::mt19937 rng(7);
  for (const Case& c : cases) {
    SCOPED_TRACE(::testing::Message() << c.number << "/" << int(c.igs));
    for (int trial = 0; trial < 20; ++trial) {
      SsrMessage in = random_message(c.number, c.kind, c.system, 1 + trial % 30, rng);
      in.header.igs_message_number = c.igs;
      if (c.igs != 0) {
        for (auto& s : in.sats)
          s.iod &= 0xffu;  // IDF011: 8 bits for every system
      }
      EncodedMessage enc;
      const Status s = encode_ssr(in, enc);
      ASSERT_TRUE(s.ok()) << s.error().message();
      SsrMessage out;
      const Status d = decode_ssr(enc.payload(), kEpoch, out);
      ASSERT_TRUE(d.ok()) << d.error().message();
      expect_equal_within_resolution(in, out);
    }
  }
}

TEST(Rtcm3SsrEncode, GivenAFramedMessageWhenFedToTheDecoderThenOnSsrDeliversIt) {
  std::mt19937 rng(3);
  const SsrMessage in = random_message(1060, SsrKind::kCombined, GnssSystem::kGps, 20, rng);
  EncodedMessage enc;
  ASSERT_TRUE(encode_ssr(in, enc).ok());
  std::array<std::uint8_t, kMaxFrameBytes> frame{};
  auto n = frame_message(enc.payload(), frame);
  ASSERT_TRUE(n.ok());
  struct Sink : DecoderHandler, FrameSink {
    Decoder decoder{DecoderConfig{kEpoch, "test"}};
    int count = 0;
    SsrMessage last;
    void on_frame(const Frame& f) override {
      const Status s = decoder.decode(f.payload, *this);
      EXPECT_TRUE(s.ok()) << s.error().message();
    }
    void on_ssr(const SsrMessage& m) override {
      ++count;
      last = m;
    }
  } sink;
  Framer framer;
  framer.feed(std::span<const std::uint8_t>(frame.data(), *n), sink);
  framer.finish(sink);
  ASSERT_EQ(sink.count, 1);
  expect_equal_within_resolution(in, sink.last);
}

TEST(Rtcm3SsrEncode, GivenValuesOutsideTheirFieldsWhenEncodedThenRefusedNamingTheField) {
  std::mt19937 rng(5);
  const SsrMessage base = random_message(1060, SsrKind::kCombined, GnssSystem::kGps, 2, rng);
  EncodedMessage enc;
  const auto refused = [&](const SsrMessage& m, const char* field) {
    const Status s = encode_ssr(m, enc);
    ASSERT_FALSE(s.ok()) << field;
    EXPECT_EQ(s.error().code(), Errc::kOutOfRange) << s.error().message();
    EXPECT_NE(s.error().message().find(field), std::string::npos) << s.error().message();
  };
  SsrMessage m = base;
  m.sats[1].orbit_m[0] = 209.7152;  // 2^21 x 0.1 mm: one past the largest
  refused(m, "delta radial");
  m = base;
  m.sats[0].orbit_m[2] = -209.7156;
  refused(m, "delta cross-track");
  m = base;
  m.sats[0].clock[0] = -209.72;
  refused(m, "delta clock C0");
  m = base;
  m.sats[0].orbit_rate_m_s[1] = 1.05;
  refused(m, "dot delta along-track");
  m = base;
  m.sats[0].iod = 256;
  refused(m, "IODE");
  m = base;
  m.header.iod_ssr = 16;
  refused(m, "IOD SSR");
  // The largest values that fit are accepted.
  m = base;
  m.sats[0].orbit_m[0] = 209.7151;
  m.sats[0].orbit_m[1] = -209.7152;  // -2^19 x 0.4 mm
  EXPECT_TRUE(encode_ssr(m, enc).ok());

  SsrMessage bias = random_message(1059, SsrKind::kCodeBias, GnssSystem::kGps, 1, rng);
  bias.sats[0].code_biases[0].bias_m = 81.92;
  refused(bias, "code bias");
  bias = random_message(1059, SsrKind::kCodeBias, GnssSystem::kGps, 1, rng);
  bias.sats[0].code_biases[1].code = SignalCode{5, 'Z'};  // no SSR signal ID
  refused(bias, "code bias signal identifier");

  m = base;
  m.header.update_interval_s = 4.0;
  refused(m, "update interval");
  m = base;
  m.header.epoch = kEpoch + Duration::from_seconds(0.5);
  refused(m, "whole second");
}

TEST(Rtcm3SsrEncode, GivenAHeaderThatContradictsItsNumberWhenEncodedThenRefused) {
  std::mt19937 rng(9);
  SsrMessage m = random_message(1060, SsrKind::kCombined, GnssSystem::kGps, 2, rng);
  EncodedMessage enc;
  m.header.system = GnssSystem::kGalileo;
  EXPECT_EQ(encode_ssr(m, enc).error().code(), Errc::kInvalidArgument);
  m = random_message(1060, SsrKind::kCombined, GnssSystem::kGps, 2, rng);
  m.sats[1].sat = sat(GnssSystem::kGalileo, 3);
  EXPECT_EQ(encode_ssr(m, enc).error().code(), Errc::kInvalidArgument);
  m.header.message_number = 1100;
  EXPECT_EQ(encode_ssr(m, enc).error().code(), Errc::kInvalidArgument);
}

}  // namespace
}  // namespace gici::rtcm3
