// The BMI088 model and its interrupt line across threads on a stepped clock:
// a reader thread blocks on the gyro FIFO watermark edge and drains the FIFO
// over SimSpi while the test thread moves time; cancel() wakes a blocked wait.
#include <gtest/gtest.h>

#include <array>
#include <atomic>
#include <chrono>
#include <thread>

#include "gici/sim/sim_bmi088.hpp"
#include "gici/sim/sim_clock.hpp"
#include "gici/sim/sim_spi.hpp"

namespace gici::sim {
namespace {

void wait_for_sleeper(const SimClock& clock) {
  for (int i = 0; i < 20000 && clock.sleepers() == 0; ++i)
    std::this_thread::sleep_for(std::chrono::microseconds(50));
}

TEST(SimBmi088Threads, GivenAReaderBlockedOnTheWatermarkThenEachStepOfTimeReleasesOneBatch) {
  SimClock clock(ClockMode::kStepped, 0);
  SimBmi088 model(clock, [](std::int64_t) { return ImuTruth{}; });
  SimSpi gyro("imu_gyro", model.gyro_model());
  ASSERT_TRUE(clock.advance_to(30'000'000).ok());     // gyro boot
  ASSERT_TRUE(gyro.write_register(0x10, 0x03).ok());  // 400 Hz
  ASSERT_TRUE(gyro.write_register(0x15, 0x40).ok());  // FIFO interrupt
  ASSERT_TRUE(gyro.write_register(0x16, 0x01).ok());  // INT3 active high
  ASSERT_TRUE(gyro.write_register(0x18, 0x04).ok());  // INT3: FIFO
  ASSERT_TRUE(gyro.write_register(0x1E, 0x88).ok());  // watermark on
  ASSERT_TRUE(gyro.write_register(0x3D, 4).ok());     // 4 frames = 10 ms
  ASSERT_TRUE(gyro.write_register(0x3E, 0x80).ok());  // stream mode
  const std::int64_t t0 = clock.now();

  constexpr int kBatches = 20;
  std::array<std::int64_t, kBatches> edge_ns{};
  std::array<std::size_t, kBatches> frames{};
  std::atomic<int> done{0};
  std::thread reader([&] {
    for (int i = 0; i < kBatches; ++i) {
      auto edge = model.gyro_int3().wait_edge(hal::kWaitForever);
      if (!edge.ok())
        return;
      auto status = gyro.read_register(0x0E);
      if (!status.ok())
        return;
      std::array<std::uint8_t, 600> burst{};
      const std::size_t n = *status & 0x7Fu;
      if (!gyro.read_registers(0x3F, std::span<std::uint8_t>(burst.data(), n * 6)).ok())
        return;
      edge_ns[static_cast<std::size_t>(i)] = edge->t_ns;
      frames[static_cast<std::size_t>(i)] = n;
      done.store(i + 1);
    }
  });
  for (int i = 0; i < kBatches; ++i) {
    wait_for_sleeper(clock);
    ASSERT_TRUE(clock.advance_by(10'000'000).ok());
    for (int k = 0; k < 20000 && done.load() <= i; ++k)
      std::this_thread::sleep_for(std::chrono::microseconds(50));
  }
  reader.join();
  ASSERT_EQ(done.load(), kBatches);
  for (int i = 0; i < kBatches; ++i) {
    EXPECT_EQ(edge_ns[static_cast<std::size_t>(i)], t0 + (i + 1) * 10'000'000) << i;
    EXPECT_EQ(frames[static_cast<std::size_t>(i)], 4u) << i;
  }
}

TEST(SimBmi088Threads, GivenABlockedWaitThenCancelWakesItWithEndOfStream) {
  SimClock clock(ClockMode::kStepped, 0);
  SimBmi088 model(clock, [](std::int64_t) { return ImuTruth{}; });
  Status result = Status::success();
  std::thread waiter([&] {
    auto edge = model.accel_int1().wait_edge(hal::kWaitForever);
    result = edge.ok() ? Status::success() : Status(edge.error());
  });
  wait_for_sleeper(clock);
  model.accel_int1().cancel();
  waiter.join();
  ASSERT_FALSE(result.ok());
  EXPECT_EQ(result.error().code(), Errc::kEndOfStream);
}

}  // namespace
}  // namespace gici::sim
