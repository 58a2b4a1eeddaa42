// BMI088 FIFO frame parsers on hand-built bursts: every accelerometer frame
// type (acceleration with and without interrupt tags, skip, sensortime, input
// config, drop, over-read), a frame cut by the end of the burst, an unknown
// header; gyroscope 6-byte frames.
#include <gtest/gtest.h>

#include <vector>

#include "gici/bmi088/fifo.hpp"

namespace gici::bmi088 {
namespace {

void push_accel(std::vector<std::uint8_t>& b, std::uint8_t header, std::int16_t x, std::int16_t y,
                std::int16_t z) {
  b.push_back(header);
  for (const std::int16_t v : {x, y, z}) {
    const auto u = static_cast<std::uint16_t>(v);
    b.push_back(static_cast<std::uint8_t>(u & 0xFF));
    b.push_back(static_cast<std::uint8_t>(u >> 8));
  }
}

TEST(Bmi088AccelFifo, GivenEveryFrameTypeThenEachIsDecodedAndCounted) {
  std::vector<std::uint8_t> b;
  b.insert(b.end(), {0x40, 0x05});  // skip frame: 5 frames lost
  push_accel(b, 0x84, 1000, -2000, 4096);
  push_accel(b, 0x85, -1, 32767, -32768);       // INT1 tag set
  b.insert(b.end(), {0x48, 0x01});              // FIFO input config changed
  push_accel(b, 0x86, 7, 8, 9);                 // INT2 tag set
  b.insert(b.end(), {0x50, 0x01});              // sample drop frame
  b.insert(b.end(), {0x44, 0x56, 0x34, 0x12});  // sensortime 0x123456
  b.insert(b.end(), {0x80, 0x00, 0x80, 0x00});  // over-read
  AccelFifoBatch batch;
  ASSERT_TRUE(parse_accel_fifo(b, batch).ok());
  ASSERT_EQ(batch.sample_count, 3u);
  EXPECT_EQ(batch.samples[0].x, 1000);
  EXPECT_EQ(batch.samples[0].y, -2000);
  EXPECT_EQ(batch.samples[0].z, 4096);
  EXPECT_EQ(batch.samples[1].x, -1);
  EXPECT_EQ(batch.samples[1].y, 32767);
  EXPECT_EQ(batch.samples[1].z, -32768);
  EXPECT_EQ(batch.samples[2].z, 9);
  EXPECT_EQ(batch.skip_frames, 1u);
  EXPECT_EQ(batch.skipped_frames, 5u);
  EXPECT_EQ(batch.config_change_frames, 1u);
  EXPECT_EQ(batch.drop_frames, 1u);
  EXPECT_EQ(batch.sensortime_frames, 1u);
  EXPECT_EQ(batch.sensortime, 0x123456u);
  EXPECT_EQ(batch.truncated_frames, 0u);
  EXPECT_EQ(batch.bytes_used, b.size() - 4);  // stopped at the over-read header
}

TEST(Bmi088AccelFifo, GivenAFrameCutByTheEndOfTheBurstThenItIsCountedNotDecoded) {
  std::vector<std::uint8_t> b;
  push_accel(b, 0x84, 1, 2, 3);
  push_accel(b, 0x84, 4, 5, 6);
  b.resize(b.size() - 2);  // the second frame lost its last two bytes
  AccelFifoBatch batch;
  ASSERT_TRUE(parse_accel_fifo(b, batch).ok());
  EXPECT_EQ(batch.sample_count, 1u);
  EXPECT_EQ(batch.truncated_frames, 1u);
  EXPECT_EQ(batch.bytes_used, b.size());

  // A cut sensortime frame and a lone header byte behave the same way.
  for (std::size_t cut = 1; cut < 4; ++cut) {
    std::vector<std::uint8_t> s{0x44, 0x01, 0x02, 0x03};
    s.resize(cut);
    ASSERT_TRUE(parse_accel_fifo(s, batch).ok());
    EXPECT_EQ(batch.sensortime_frames, 0u);
    EXPECT_EQ(batch.truncated_frames, 1u) << "cut " << cut;
  }
}

TEST(Bmi088AccelFifo, GivenAnUnknownHeaderThenTheParseStopsWithItsOffsetAndKeepsWhatCameBefore) {
  std::vector<std::uint8_t> b;
  push_accel(b, 0x84, 1, 2, 3);
  b.push_back(0xDE);  // 0x84 ^ 0x5A: a corrupted header
  push_accel(b, 0x84, 4, 5, 6);
  AccelFifoBatch batch;
  const Status st = parse_accel_fifo(b, batch, "imu_accel");
  ASSERT_FALSE(st.ok());
  EXPECT_EQ(st.error().code(), Errc::kParse);
  EXPECT_NE(st.error().message().find("imu_accel"), std::string_view::npos);
  EXPECT_NE(st.error().message().find("0xde at offset 7"), std::string_view::npos);
  EXPECT_EQ(batch.sample_count, 1u);
  EXPECT_EQ(batch.error_offset, 7u);
}

TEST(Bmi088AccelFifo, GivenAnEmptyOrOverreadOnlyBurstThenNothingIsDecoded) {
  AccelFifoBatch batch;
  ASSERT_TRUE(parse_accel_fifo({}, batch).ok());
  EXPECT_EQ(batch.sample_count, 0u);
  const std::vector<std::uint8_t> b{0x80, 0x80, 0x80};
  ASSERT_TRUE(parse_accel_fifo(b, batch).ok());
  EXPECT_EQ(batch.sample_count, 0u);
  EXPECT_EQ(batch.bytes_used, 0u);
}

TEST(Bmi088AccelFifo, GivenAFullFifoOfFramesThenAllFitTheBatch) {
  std::vector<std::uint8_t> b;
  for (int i = 0; i < 146; ++i)
    push_accel(b, 0x84, static_cast<std::int16_t>(i), 0, 0);
  b.insert(b.end(), {0x44, 0, 0, 1});
  ASSERT_LE(b.size(), kAccBurstBytes);
  AccelFifoBatch batch;
  ASSERT_TRUE(parse_accel_fifo(b, batch).ok());
  EXPECT_EQ(batch.sample_count, 146u);
  EXPECT_EQ(batch.samples[145].x, 145);
  EXPECT_EQ(batch.sensortime, 0x010000u);
}

TEST(Bmi088GyroFifo, GivenSixByteFramesThenEachIsDecodedAndATailIsCounted) {
  const std::vector<std::uint8_t> b{0x01, 0x00, 0xFF, 0xFF, 0x00, 0x80,  // 1, -1, -32768
                                    0xFF, 0x7F, 0x02, 0x00, 0x03, 0x00,  // 32767, 2, 3
                                    0x11, 0x22};                         // cut frame
  GyroFifoBatch batch;
  ASSERT_TRUE(parse_gyro_fifo(b, batch).ok());
  ASSERT_EQ(batch.sample_count, 2u);
  EXPECT_EQ(batch.samples[0].x, 1);
  EXPECT_EQ(batch.samples[0].y, -1);
  EXPECT_EQ(batch.samples[0].z, -32768);
  EXPECT_EQ(batch.samples[1].x, 32767);
  EXPECT_EQ(batch.truncated_frames, 1u);
}

TEST(Bmi088GyroFifo, GivenMoreFramesThanTheFifoHoldsThenItIsAnOverflowKeepingTheFirst) {
  const std::vector<std::uint8_t> b(101 * 6, 0x01);
  GyroFifoBatch batch;
  const Status st = parse_gyro_fifo(b, batch, "imu_gyro");
  ASSERT_FALSE(st.ok());
  EXPECT_EQ(st.error().code(), Errc::kOverflow);
  EXPECT_EQ(batch.sample_count, 100u);
}

}  // namespace
}  // namespace gici::bmi088
