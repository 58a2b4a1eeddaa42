// BMI088 failure modes injected into the register model: each is detected,
// counted and recovered from (state machine transitions and counters).
#include <gtest/gtest.h>

#include "bmi088_test_util.hpp"

namespace gici::bmi088 {
namespace {

using sim::Bmi088Die;
using testing::kTimeoutNs;
using testing::Rig;

// Reads until pred() holds or max_reads calls were made; returns the samples.
template <typename Pred>
std::size_t read_until(Bmi088& imu, Rig& rig, Pred pred, std::size_t max_reads = 2000) {
  std::size_t samples = 0;
  for (std::size_t i = 0; i < max_reads && !pred(); ++i) {
    auto n = imu.read(rig.out, kTimeoutNs);
    if (n.ok())
      samples += *n;
  }
  return samples;
}

void expect_spaced(const Rig& rig, std::size_t n, std::int64_t period) {
  for (std::size_t i = 1; i < n; ++i)
    EXPECT_EQ(rig.out[i].t.ns() - rig.out[i - 1].t.ns(), period) << "sample " << i;
}

TEST(Bmi088Faults, GivenAWrongAccelChipIdWhenProbedThenProbeFailsNamingTheDeviceAndId) {
  Rig rig;
  rig.model.set_chip_id(Bmi088Die::kAccel, 0x1F);
  auto imu = rig.probe();
  ASSERT_FALSE(imu.ok());
  EXPECT_EQ(imu.error().code(), Errc::kDeviceFault);
  EXPECT_NE(imu.error().message().find("imu_accel: chip id 0x1f, expected 0x1e"),
            std::string_view::npos)
      << imu.error().message();
}

TEST(Bmi088Faults, GivenAGyroThatDoesNotAnswerWhenProbedThenProbeFails) {
  Rig rig;
  rig.model.set_answering(Bmi088Die::kGyro, false);
  auto imu = rig.probe();
  ASSERT_FALSE(imu.ok());
  EXPECT_NE(imu.error().message().find("imu_gyro: chip id 0xff, expected 0x0f"),
            std::string_view::npos)
      << imu.error().message();
}

TEST(Bmi088Faults, GivenAChipIdThatTurnsWrongWhileRunningThenTheDriverResetsBacksOffAndRecovers) {
  Rig rig;
  auto probed = rig.probe();
  ASSERT_TRUE(probed.ok());
  Bmi088& imu = **probed;
  (void)testing::read_samples(imu, rig, 80);
  rig.model.set_chip_id(Bmi088Die::kGyro, 0x00);
  // The periodic read-back reaches the gyro chip id within one table cycle.
  read_until(
      imu, rig, [&] { return imu.state() != DriverState::kRunning; }, 400);
  EXPECT_EQ(imu.state(), DriverState::kReset);
  EXPECT_EQ(imu.counters().chip_id_faults, 1u);
  // The reset sequence meets the wrong id again and backs off.
  auto r = imu.read(rig.out, kTimeoutNs);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message().find("chip id 0x00, expected 0x0f"), std::string_view::npos);
  EXPECT_EQ(imu.state(), DriverState::kBackoff);
  EXPECT_EQ(imu.counters().reset_failures, 1u);
  EXPECT_EQ(imu.counters().chip_id_faults, 2u);
  rig.model.restore_chip_id(Bmi088Die::kGyro);
  const std::uint64_t before = imu.counters().samples;
  const std::size_t samples = read_until(
      imu, rig, [&] { return imu.counters().samples > before + 200; }, 400);
  EXPECT_GT(samples, 100u);
  EXPECT_EQ(imu.state(), DriverState::kRunning);
  EXPECT_EQ(imu.counters().resets, 3u);  // probe, failed attempt, successful attempt
  EXPECT_EQ(imu.counters().reset_failures, 1u);
  EXPECT_EQ(rig.model.soft_resets(Bmi088Die::kGyro), 3u);
}

TEST(Bmi088Faults, GivenAStuckGyroAxisThenItIsDetectedAndRepeatedFaultsResetTheImu) {
  Rig rig;
  auto probed = rig.probe();
  ASSERT_TRUE(probed.ok());
  Bmi088& imu = **probed;
  (void)testing::read_samples(imu, rig, 40);
  ASSERT_EQ(imu.counters().stuck_faults, 0u);
  rig.model.set_stuck_axis(Bmi088Die::kGyro, 1);
  read_until(
      imu, rig, [&] { return imu.counters().resets == 2; }, 200);
  ASSERT_EQ(imu.counters().resets, 2u);
  // 200 identical samples (25 batches), then three faulty reads in a row.
  EXPECT_EQ(imu.counters().stuck_faults, 3u);
  EXPECT_EQ(imu.state(), DriverState::kRunning);
  rig.model.set_stuck_axis(Bmi088Die::kGyro, -1);
  const std::uint64_t before = imu.counters().samples;
  read_until(imu, rig, [&] { return imu.counters().samples > before + 400; });
  EXPECT_EQ(imu.state(), DriverState::kRunning);
  EXPECT_EQ(imu.consecutive_faults(), 0u);
  EXPECT_EQ(imu.counters().stuck_faults, 3u);  // the reset cleared the repeat counts
}

TEST(Bmi088Faults, GivenALateReaderThenTheFifoOverflowIsCountedFlushedAndTimingRestarts) {
  Rig rig;
  auto probed = rig.probe();
  ASSERT_TRUE(probed.ok());
  Bmi088& imu = **probed;
  (void)testing::read_samples(imu, rig, 40);
  ASSERT_TRUE(rig.clock.advance_by(1'000'000'000).ok());  // 400 frames: both FIFOs overflow
  EXPECT_GT(rig.model.frames_lost(Bmi088Die::kGyro), 250u);
  EXPECT_GT(rig.model.frames_lost(Bmi088Die::kAccel), 200u);
  auto n = imu.read(rig.out, kTimeoutNs);
  ASSERT_TRUE(n.ok());
  EXPECT_EQ(*n, 0u);                             // the overflowed batch is dropped
  EXPECT_EQ(imu.counters().fifo_overflows, 2u);  // accel skip frame and gyro overrun
  EXPECT_EQ(imu.counters().skip_frames, 1u);
  EXPECT_GT(imu.counters().dropped_frames, 100u);
  EXPECT_EQ(imu.consecutive_faults(), 1u);
  EXPECT_EQ(imu.state(), DriverState::kRunning);
  // The next batch is whole and evenly spaced again.
  n = imu.read(rig.out, kTimeoutNs);
  ASSERT_TRUE(n.ok());
  ASSERT_EQ(*n, 8u);
  expect_spaced(rig, *n, 2'500'000);
  EXPECT_EQ(imu.consecutive_faults(), 0u);
  EXPECT_EQ(imu.counters().resets, 1u);

  // Three overflows in a row: reset, then running again.
  for (int i = 0; i < 3; ++i) {
    ASSERT_TRUE(rig.clock.advance_by(1'000'000'000).ok());
    ASSERT_TRUE(imu.read(rig.out, kTimeoutNs).ok());
  }
  EXPECT_EQ(imu.state(), DriverState::kReset);
  const std::uint64_t transitions = imu.counters().transitions;
  read_until(imu, rig, [&] { return imu.counters().samples > 200; });
  EXPECT_EQ(imu.state(), DriverState::kRunning);
  EXPECT_EQ(imu.counters().resets, 2u);
  // reset -> wait-for-reset -> configure -> fifo-reset -> running.
  EXPECT_EQ(imu.counters().transitions, transitions + 4);
}

TEST(Bmi088Faults, GivenDroppedSpiTransfersThenBusErrorsAreCountedAndReadsResume) {
  Rig rig;
  auto probed = rig.probe();
  ASSERT_TRUE(probed.ok());
  Bmi088& imu = **probed;
  (void)testing::read_samples(imu, rig, 40);
  rig.model.fail_transfers(Bmi088Die::kGyro, 1);  // the FIFO_STATUS read is lost
  auto n = imu.read(rig.out, kTimeoutNs);
  ASSERT_TRUE(n.ok());
  EXPECT_EQ(*n, 0u);
  EXPECT_EQ(imu.counters().bus_errors, 1u);
  EXPECT_EQ(imu.consecutive_faults(), 1u);
  // The frames stayed in the FIFO above the watermark (no new edge): the next
  // read polls and takes them.
  n = imu.read(rig.out, kTimeoutNs);
  ASSERT_TRUE(n.ok());
  EXPECT_EQ(*n, 8u);
  expect_spaced(rig, *n, 2'500'000);
  EXPECT_EQ(imu.consecutive_faults(), 0u);

  // A bus that stays down: repeated faults, a reset that fails, backoff, recovery.
  rig.model.fail_transfers(Bmi088Die::kAccel, 40);
  read_until(
      imu, rig, [&] { return imu.state() == DriverState::kBackoff; }, 50);
  EXPECT_EQ(imu.state(), DriverState::kBackoff);
  EXPECT_GE(imu.counters().reset_failures, 1u);
  const std::uint64_t before = imu.counters().samples;
  read_until(imu, rig, [&] { return imu.counters().samples > before + 200; });
  EXPECT_EQ(imu.state(), DriverState::kRunning);
  EXPECT_GT(imu.counters().bus_errors, 3u);
}

TEST(Bmi088Faults, GivenCorruptedFifoBytesThenTheBatchIsDroppedAsMalformedAndReadsResume) {
  Rig rig;
  auto probed = rig.probe();
  ASSERT_TRUE(probed.ok());
  Bmi088& imu = **probed;
  (void)testing::read_samples(imu, rig, 40);
  // The next accel read (FIFO_LENGTH) comes back XOR 0x5A: 0x1Axx bytes.
  rig.model.corrupt_transfers(Bmi088Die::kAccel, 1, 0x5A);
  auto n = imu.read(rig.out, kTimeoutNs);
  ASSERT_TRUE(n.ok());
  EXPECT_EQ(*n, 0u);
  EXPECT_EQ(imu.counters().fifo_data_faults, 1u);
  read_until(imu, rig, [&] { return imu.counters().samples > 200; });
  EXPECT_EQ(imu.state(), DriverState::kRunning);
  EXPECT_EQ(imu.consecutive_faults(), 0u);
  EXPECT_EQ(imu.counters().resets, 1u);
}

TEST(Bmi088Faults, GivenAGyroThatStopsAnsweringThenTimeoutsResetAndItRecoversWhenBack) {
  Rig rig;
  auto probed = rig.probe();
  ASSERT_TRUE(probed.ok());
  Bmi088& imu = **probed;
  (void)testing::read_samples(imu, rig, 40);
  rig.model.set_answering(Bmi088Die::kGyro, false);
  auto n = imu.read(rig.out, kTimeoutNs);
  ASSERT_TRUE(n.ok());
  EXPECT_EQ(*n, 0u);
  EXPECT_EQ(imu.counters().interrupt_timeouts, 1u);
  // The read-back after the timeout finds the chip id 0xFF: reset at once.
  EXPECT_EQ(imu.state(), DriverState::kReset);
  EXPECT_EQ(imu.counters().chip_id_faults, 1u);
  for (int i = 0; i < 5; ++i)
    (void)imu.read(rig.out, kTimeoutNs);
  EXPECT_EQ(imu.state(), DriverState::kBackoff);
  EXPECT_GE(imu.counters().reset_failures, 2u);
  rig.model.set_answering(Bmi088Die::kGyro, true);
  read_until(imu, rig, [&] { return imu.counters().samples > 200; });
  EXPECT_EQ(imu.state(), DriverState::kRunning);
  EXPECT_EQ(imu.consecutive_faults(), 0u);
}

TEST(Bmi088Faults, GivenAnAccelThatStopsAnsweringThenItIsDetectedAndRecovered) {
  Rig rig;
  auto probed = rig.probe();
  ASSERT_TRUE(probed.ok());
  Bmi088& imu = **probed;
  (void)testing::read_samples(imu, rig, 40);
  rig.model.set_answering(Bmi088Die::kAccel, false);
  (void)imu.read(rig.out, kTimeoutNs);
  EXPECT_EQ(imu.counters().fifo_data_faults, 1u);  // FIFO_LENGTH reads 0x3FFF
  EXPECT_EQ(imu.state(), DriverState::kReset);     // and the chip id 0xFF
  rig.model.set_answering(Bmi088Die::kAccel, true);
  read_until(imu, rig, [&] { return imu.counters().samples > 200; });
  EXPECT_EQ(imu.state(), DriverState::kRunning);
  EXPECT_EQ(imu.counters().resets, 2u);
}

TEST(Bmi088Faults, GivenARegisterUpsetThenThePeriodicReadBackCountsAndRewritesIt) {
  Rig rig;
  auto probed = rig.probe();
  ASSERT_TRUE(probed.ok());
  Bmi088& imu = **probed;
  (void)testing::read_samples(imu, rig, 40);
  rig.model.poke(Bmi088Die::kAccel, 0x41, 0x00);  // ACC_RANGE 24 g -> 3 g behind our back
  read_until(
      imu, rig, [&] { return imu.counters().config_mismatches > 0; }, 400);
  EXPECT_EQ(imu.counters().config_mismatches, 1u);
  EXPECT_EQ(rig.model.peek(Bmi088Die::kAccel, 0x41), 0x03);
  EXPECT_EQ(imu.state(), DriverState::kRunning);
  EXPECT_EQ(imu.counters().resets, 1u);
  auto mismatches = imu.verify_all();
  ASSERT_TRUE(mismatches.ok());
  EXPECT_EQ(*mismatches, 0u);
}

}  // namespace
}  // namespace gici::bmi088
