// The replay's camera source on one thread: the MT9V034 model in snapshot
// mode (programmed by the driver), triggered on a 20 Hz schedule with a few
// frames lost on the link, read by the CameraReader and taken by the sink.
// What is simulated: the board's trigger pulses at 50 ms on the SimClock
// (max speed: each wait jumps to the next pulse or readout).
#include <gtest/gtest.h>

#include <memory>
#include <vector>

#include "gici/core/alloc_counter.hpp"
#include "gici/fw/camera_stage.hpp"
#include "gici/hal/board.hpp"
#include "gici/mt9v034/mt9v034.hpp"
#include "gici/sim/sim_camera.hpp"
#include "gici/sim/sim_clock.hpp"
#include "gici/sim/sim_i2c.hpp"
#include "gici/sim/sim_mt9v034.hpp"
#include "gici/sim/sim_triggered_camera.hpp"

namespace gici::fw {
namespace {

TEST(SimTriggeredCamera,
     GivenATriggeredScheduleWithLostFramesThenEachFrameIsAtItsTriggerAndGapsAreCounted) {
  sim::SimClock clock(sim::ClockMode::kMaxSpeed, 0);
  auto model = std::make_shared<sim::SimMt9v034>(clock);
  sim::SimI2c i2c("camera_i2c", 0x48, model);
  hal::CameraConfig cc;
  cc.buffer_count = 4;
  auto capture = std::make_shared<sim::SimCamera>("camera", clock, cc);
  mt9v034::Mt9v034Config config;
  config.mode = mt9v034::OperatingMode::kSnapshot;
  config.coarse_shutter_rows = 126;  // 4.007 ms
  auto sensor = mt9v034::Mt9v034::probe(i2c, clock, config);
  ASSERT_TRUE(sensor.ok()) << sensor.error().message();
  const mt9v034::FrameTiming timing = (*sensor)->frame_timing();
  constexpr int kFrames = 201;
  std::vector<std::int64_t> triggers;
  std::vector<bool> lost(kFrames, false);
  for (int k = 0; k < kFrames; ++k)
    triggers.push_back(100'000'000 + std::int64_t{k} * 50'000'000);
  for (int k : {20, 21, 22, 100, 150})
    lost[static_cast<std::size_t>(k)] = true;
  sim::SimTriggeredCamera camera(clock, model, capture, triggers, lost, /*lossless=*/true);
  ASSERT_TRUE(camera.start().ok());
  CameraRing ring(8);
  WakeSignal data_ready, released;
  CameraReader reader(camera, ring, data_ready, released, timing, sensor->get());
  CameraFrameSink sink(ring, camera, released, 8);
  std::vector<CameraFrame> taken;
  taken.reserve(kFrames);
  const auto step = [&] {
    const Status s = reader.step(200'000'000);
    CameraFrame f;
    while (sink.take(f)) {
      taken.push_back(f);
      EXPECT_TRUE(sink.release(f).ok());
    }
    return s;
  };
  while (taken.empty())
    ASSERT_TRUE(step().ok());  // the first frame sizes the model's image once
  alloc::Mark mark;
  for (;;) {
    const Status s = step();
    if (!s.ok()) {
      EXPECT_EQ(s.error().code(), Errc::kEndOfStream) << s.error().message();
      break;
    }
  }
  EXPECT_EQ(mark.thread_allocations(), 0u);
  ASSERT_TRUE(alloc::hook_installed());
  EXPECT_TRUE(camera.done());
  ASSERT_EQ(taken.size(), static_cast<std::size_t>(kFrames - 5));
  for (const CameraFrame& f : taken) {
    ASSERT_LT(f.sequence, triggers.size());
    EXPECT_FALSE(lost[f.sequence]);
    EXPECT_NEAR(static_cast<double>(f.exposure_mid_ns),
                static_cast<double>(triggers[f.sequence] + timing.exposure_ns / 2), 2.0);
  }
  EXPECT_EQ(camera.lost(), 5u);
  EXPECT_EQ(camera.triggered(), static_cast<std::uint64_t>(kFrames - 5));
  EXPECT_EQ(reader.stats().dropped_sensor, 5u);
  EXPECT_EQ(camera.capture_dropped(), 0u);
  EXPECT_EQ(sink.counts().dropped_late, 0u);
  EXPECT_EQ(sink.counts().non_increasing, 0u);
}

}  // namespace
}  // namespace gici::fw
