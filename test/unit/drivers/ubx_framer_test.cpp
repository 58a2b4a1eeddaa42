// UBX framer and decoder on bad input: garbage, corrupt checksums, cut
// frames, oversize lengths, unknown and malformed messages; chunking
// invariance and a steady-state no-allocation check on the real capture.
#include <gtest/gtest.h>

#include <algorithm>

#include "gici/core/alloc_counter.hpp"
#include "ubx_test_util.hpp"

namespace gici::ubx::test {
namespace {

Bytes frame(std::uint8_t cls, std::uint8_t id, const Bytes& payload) {
  Bytes f(kHeaderBytes + payload.size() + kChecksumBytes, 0);
  f[0] = kSync1;
  f[1] = kSync2;
  f[2] = cls;
  f[3] = id;
  f[4] = static_cast<std::uint8_t>(payload.size() & 0xFF);
  f[5] = static_cast<std::uint8_t>(payload.size() >> 8);
  std::copy(payload.begin(), payload.end(), f.begin() + kHeaderBytes);
  const std::uint16_t ck = checksum(std::span(f).subspan(2, 4 + payload.size()));
  f[kHeaderBytes + payload.size()] = static_cast<std::uint8_t>(ck & 0xFF);
  f[kHeaderBytes + payload.size() + 1] = static_cast<std::uint8_t>(ck >> 8);
  return f;
}

class Recorder : public FrameSink {
 public:
  void on_frame(const Frame& f) override { frames.push_back(f.offset); }
  void on_drop(const DropEvent& e) override { drops.push_back(e); }
  std::vector<std::uint64_t> frames;
  std::vector<DropEvent> drops;
};

TEST(UbxFramer, GivenGarbageBadChecksumAndACutFrameThenEachIsCountedAndGoodFramesSurvive) {
  const Bytes good = frame(0x0D, 0x01, Bytes(16, 0));
  Bytes stream(3 + good.size());
  stream[0] = 'x';  // garbage, including a lone sync byte
  stream[1] = 'y';
  stream[2] = kSync1;
  std::copy(good.begin(), good.end(), stream.begin() + 3);
  Bytes bad = good;
  bad[10] ^= 0xFF;  // corrupt payload
  stream.insert(stream.end(), bad.begin(), bad.end());
  stream.insert(stream.end(), good.begin(), good.end());
  stream.insert(stream.end(), good.begin(), good.begin() + 12);  // cut at the end
  Framer framer;
  Recorder rec;
  framer.feed(stream, rec);
  framer.finish(rec);
  const FramerStats& s = framer.stats();
  EXPECT_EQ(s.frames, 2u);
  EXPECT_EQ(rec.frames, (std::vector<std::uint64_t>{3, 3 + 2 * good.size()}));
  EXPECT_EQ(s.checksum_failures, 1u);
  EXPECT_EQ(s.truncated, 1u);
  EXPECT_EQ(s.garbage_bytes + 2, s.dropped_bytes);  // the two failures drop one sync byte each
  EXPECT_EQ(s.bytes_fed, s.frame_bytes + s.dropped_bytes + framer.buffered_bytes());
  EXPECT_EQ(framer.buffered_bytes(), 0u);
  bool saw_checksum = false;
  for (const DropEvent& e : rec.drops) {
    if (e.reason == DropReason::kChecksum) {
      saw_checksum = true;
      EXPECT_EQ(e.offset, 3 + good.size());
      const Error err = describe(e, "uart0");
      EXPECT_EQ(err.code(), Errc::kChecksum);
      EXPECT_NE(err.message().find("uart0: offset"), std::string_view::npos) << err.message();
    }
  }
  EXPECT_TRUE(saw_checksum);
}

TEST(UbxFramer, GivenALengthAboveTheLimitThenItIsCountedAsOversizeAndScanningResumes) {
  const Bytes good = frame(0x0D, 0x01, Bytes(16, 0));
  Bytes stream(6 + good.size());
  const std::uint8_t header[6] = {kSync1, kSync2, 0x02, 0x15, 0xFF, 0xFF};
  std::copy(header, header + 6, stream.begin());
  std::copy(good.begin(), good.end(), stream.begin() + 6);
  Framer framer;
  Recorder rec;
  framer.feed(stream, rec);
  framer.finish(rec);
  EXPECT_EQ(framer.stats().oversize, 1u);
  EXPECT_EQ(framer.stats().frames, 1u);
  EXPECT_EQ(framer.stats().bytes_fed, framer.stats().frame_bytes + framer.stats().dropped_bytes);
}

TEST(UbxFramer, GivenTheRealCaptureFedByteByByteThenFramesAndStatsAreTheSame) {
  if (!fs::exists(kLea4t)) {
    GTEST_SKIP() << "real data folder missing: " << kStreamsDir;
  }
  const Bytes bytes = read_bytes(kLea4t);
  Framer whole;
  Framer single;
  Recorder a;
  Recorder b;
  whole.feed(bytes, a);
  whole.finish(a);
  for (std::uint8_t byte : bytes) {
    single.feed(std::span(&byte, 1), b);
  }
  single.finish(b);
  EXPECT_EQ(whole.stats(), single.stats());
  EXPECT_EQ(a.frames, b.frames);
  EXPECT_EQ(whole.stats().frames, 1084u);
}

TEST(UbxDecoder, GivenUnknownAndMalformedMessagesThenTheyAreCountedNotFatal) {
  Collector out;
  Decoder decoder(out, DecoderConfig{"test", std::nullopt});
  Framer framer;
  Bytes stream = frame(0x0A, 0x04, Bytes(40, 0));                 // MON-VER: not decoded
  const Bytes rawx_short = frame(0x02, 0x15, Bytes(16 + 31, 0));  // wrong length
  Bytes rawx_count(16, 0);
  rawx_count[11] = 200;  // claims 200 measurements, carries none
  const Bytes rawx_bad = frame(0x02, 0x15, rawx_count);
  const Bytes pvt = frame(0x01, 0x07, Bytes(92, 0));           // no week known yet
  const Bytes sfrbx = frame(0x02, 0x13, Bytes(8 + 4 * 3, 0));  // says 0 words, carries 3
  for (const Bytes* b : {&rawx_short, &rawx_bad, &pvt, &sfrbx}) {
    stream.insert(stream.end(), b->begin(), b->end());
  }
  framer.feed(stream, decoder);
  framer.finish(decoder);
  const DecoderStats& s = decoder.stats();
  EXPECT_EQ(s.frames, 5u);
  EXPECT_EQ(s.unknown_messages, 1u);
  EXPECT_EQ(s.failures_of(DecodeFailure::kWrongLength), 3u);
  EXPECT_EQ(s.failures_of(DecodeFailure::kNoTime), 1u);
  EXPECT_TRUE(out.epochs.empty());
  ASSERT_TRUE(decoder.last_error().has_value());
  EXPECT_NE(decoder.last_error()->message().find("test: RXM-SFRBX"), std::string_view::npos)
      << decoder.last_error()->message();
}

TEST(UbxDecoder, GivenTheGinsWalkCaptureInSteadyStateThenNothingIsAllocated) {
  if (!fs::exists(kWalk)) {
    GTEST_SKIP() << "real data folder missing: " << kGinsWalkDir;
  }
  const Bytes bytes = read_bytes(kWalk);
  Handler ignore;
  Framer framer;
  Decoder decoder(ignore);
  framer.feed(std::span(bytes).first(65536), decoder);  // warm-up
  ASSERT_TRUE(alloc::hook_installed());
  alloc::Mark mark;
  framer.feed(std::span(bytes).subspan(65536), decoder);
  framer.finish(decoder);
  EXPECT_EQ(mark.thread_allocations(), 0u);
  EXPECT_EQ(decoder.stats().rawx_epochs, 536u);
  EXPECT_GT(decoder.stats().ephemerides, 10u);
}

TEST(UbxDecoder, GivenTheGinsWalkCaptureThenNavPvtCarriesTheFixNearTheRecordedPosition) {
  if (!fs::exists(kWalk)) {
    GTEST_SKIP() << "real data folder missing: " << kGinsWalkDir;
  }
  const auto d = decode_bytes(read_bytes(kWalk));
  ASSERT_EQ(d->out.pvt.size(), 536u);
  // convbin's APPROX POSITION for this file (its own single point solution).
  const Eigen::Vector3d approx(-1276965.2487, -4717231.7278, 4087230.1460);
  EXPECT_LT((d->out.pvt.front().position_ecef_m - approx).norm(), 50.0);
  // NAV-PVT follows the RAWX of the same epoch: the week comes from it.
  EXPECT_LT(std::abs((d->out.pvt.front().time - d->out.epochs.front()->time).ns()),
            std::int64_t{1} * kNsPerSecond);
  EXPECT_EQ(d->out.pvt.front().quality != SolutionQuality::kNone, true);
}

}  // namespace
}  // namespace gici::ubx::test

namespace gici::ubx::test {
namespace {

// Found by ubx_decoder_fuzz: week numbers far beyond any real one (RXM-RAW's
// int16 32767, TIM-TP's uint16 65535) overflowed the nanosecond time scale.
TEST(UbxDecoder, GivenWeekNumbersBeyondAnyRealOneThenTheMessagesAreRejectedNotOverflowed) {
  Collector out;
  Decoder decoder(out, DecoderConfig{"test", std::nullopt});
  Framer framer;
  Bytes raw(8, 0);  // iTOW 0, week 32767, numSV 0
  raw[4] = 0xFF;
  raw[5] = 0x7F;
  Bytes tp(16, 0);  // towMS 0, week 65535, GPS time base
  tp[12] = 0xFF;
  tp[13] = 0xFF;
  Bytes stream = frame(0x02, 0x10, raw);
  const Bytes tp_frame = frame(0x0D, 0x01, tp);
  stream.insert(stream.end(), tp_frame.begin(), tp_frame.end());
  framer.feed(stream, decoder);
  framer.finish(decoder);
  EXPECT_EQ(decoder.stats().frames, 2u);
  EXPECT_EQ(decoder.stats().failures_of(DecodeFailure::kInvalidValue), 2u);
  EXPECT_TRUE(out.epochs.empty());
  ASSERT_TRUE(decoder.last_error().has_value());
  EXPECT_NE(decoder.last_error()->message().find("TIM-TP: week 65535"), std::string_view::npos)
      << decoder.last_error()->message();
}

}  // namespace
}  // namespace gici::ubx::test
