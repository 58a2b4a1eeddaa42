// The camera stage on the simulated camera: the MT9V034 model (programmed by
// the driver) feeds SimCamera, the CameraReader converts stamps to
// exposure-mid times into the ring, the CameraFrameSink takes and releases.
#include <gtest/gtest.h>

#include <chrono>
#include <memory>
#include <thread>
#include <vector>

#include "gici/core/alloc_counter.hpp"
#include "gici/fw/camera_stage.hpp"
#include "gici/hal/board.hpp"
#include "gici/mt9v034/mt9v034.hpp"
#include "gici/sim/sim_camera.hpp"
#include "gici/sim/sim_clock.hpp"
#include "gici/sim/sim_i2c.hpp"
#include "gici/sim/sim_mt9v034.hpp"

namespace gici::fw {
namespace {

constexpr std::int64_t kStartNs = 1'000'000'000;

hal::CameraConfig camera_config(std::uint32_t buffers) {
  hal::CameraConfig c;
  c.buffer_count = buffers;
  return c;
}

// One thread plays every part in turn, so the run is exact: each tick the
// clock goes to the next frame's stamp, the model pushes it into the camera,
// the consumer acts (when `consume` says so), then the reader steps.
struct Rig {
  // kMaxSpeed: the driver brings the sensor up (20 Hz, 10 ms exposure) and is
  // serviced by the reader. kStepped (threaded tests): nobody advances the
  // clock during a bring-up, so the model keeps its reset registers (60 fps,
  // 480-row exposure) and the reader converts with their timing.
  explicit Rig(std::size_t ring_capacity = 8, std::uint32_t buffers = 4,
               sim::ClockMode mode = sim::ClockMode::kMaxSpeed)
      : clock(mode, kStartNs),
        model(std::make_shared<sim::SimMt9v034>(clock)),
        i2c("camera_i2c", 0x48, model),
        camera("camera", clock, camera_config(buffers)),
        ring(ring_capacity) {
    mt9v034::FrameTiming timing = mt9v034::frame_timing(752, 480, 94, 45, 480, 0, 26.6e6);
    if (mode == sim::ClockMode::kMaxSpeed) {
      auto probed = mt9v034::Mt9v034::probe(i2c, clock, mt9v034::Mt9v034Config{});
      EXPECT_TRUE(probed.ok()) << probed.error().message();
      sensor = std::move(probed).value();
      timing = sensor->frame_timing();
    }
    EXPECT_TRUE(camera.start().ok());
    reader =
        std::make_unique<CameraReader>(camera, ring, data_ready, released, timing, sensor.get());
  }
  // Pushes the next frame; returns its model record.
  sim::SimFrameRecord produce() {
    const std::int64_t t = model->next_stamp_ns();
    EXPECT_TRUE(clock.advance_to(std::max(t, clock.now())).ok());
    sim::SimFrameRecord rec;
    auto fed = model->feed(camera, t, &rec);
    EXPECT_TRUE(fed.ok() && *fed == 1u);
    return rec;
  }

  sim::SimClock clock;
  std::shared_ptr<sim::SimMt9v034> model;
  sim::SimI2c i2c;
  sim::SimCamera camera;
  std::unique_ptr<mt9v034::Mt9v034> sensor;
  CameraRing ring;
  WakeSignal data_ready;
  WakeSignal released;
  std::unique_ptr<CameraReader> reader;
};

TEST(
    CameraStage,
    GivenA20HzStreamForTenSeconds_WhenTheConsumerKeepsUp_ThenEveryFrameArrivesInOrderAtExposureMid) {
  Rig rig;
  CameraFrameSink sink(rig.ring, rig.camera, rig.released, 4);
  const mt9v034::FrameTiming timing = rig.sensor->frame_timing();
  // Warm-up frame: the model sizes its image buffer once.
  rig.produce();
  ASSERT_TRUE(rig.reader->step(0).ok());
  ASSERT_EQ(sink.drain(), 1u);

  std::vector<sim::SimFrameRecord> produced;
  produced.reserve(200);
  std::vector<CameraFrame> taken;
  taken.reserve(200);
  alloc::Mark mark;
  for (int k = 0; k < 200; ++k) {  // 200 frames x 49.997 ms = 10 s
    produced.push_back(rig.produce());
    ASSERT_TRUE(rig.reader->step(0).ok());
    CameraFrame frame;
    ASSERT_TRUE(sink.take(frame));
    // The model's frame counter in the first pixels (the buffer is reused after the release).
    EXPECT_EQ(frame.view.pixels[0], static_cast<std::uint8_t>(k + 1));
    taken.push_back(frame);
    ASSERT_TRUE(sink.release(frame).ok());
  }
  const std::uint64_t allocations = mark.thread_allocations();
  ASSERT_TRUE(alloc::hook_installed());
  EXPECT_EQ(allocations, 0u);  // model, capture, reader, driver checks and sink together

  ASSERT_EQ(taken.size(), 200u);
  for (std::size_t k = 0; k < taken.size(); ++k) {
    const CameraFrame& f = taken[k];
    EXPECT_EQ(f.sequence, k + 1);  // frame 0 was the warm-up
    EXPECT_EQ(f.stamp_ns, produced[k].stamp_ns);
    // t_mid = t_eof - readout - exposure / 2, against the model's own exposure
    // interval (both sides round to the ns: up to 2 ns apart).
    EXPECT_EQ(f.exposure_mid_ns, f.stamp_ns - timing.readout_ns - timing.exposure_ns / 2);
    EXPECT_NEAR(static_cast<double>(f.exposure_mid_ns),
                static_cast<double>(produced[k].exposure_mid_ns()), 2.0);
    EXPECT_EQ(f.view.width_px, 752u);
    if (k > 0) {
      EXPECT_NEAR(static_cast<double>(f.exposure_mid_ns - taken[k - 1].exposure_mid_ns),
                  49'996'842.1, 1.0);
    }
  }
  const CameraReaderStats s = rig.reader->stats();
  EXPECT_EQ(s.frames, 201u);
  EXPECT_EQ(s.pushed, 201u);
  EXPECT_EQ(s.dropped_sensor + s.dropped_ring_full + s.timeouts + s.starved, 0u);
  EXPECT_EQ(sink.counts().dropped_late, 0u);
  EXPECT_EQ(sink.counts().non_increasing, 0u);
  EXPECT_EQ(sink.counts().released, 201u);
  EXPECT_EQ(rig.camera.dropped_frames(), 0u);
  // The driver's health check ran every 5th frame: 4 frames (199.99 ms) are
  // less than the 200 ms verify period. 13 reads were the bring-up's.
  EXPECT_EQ(rig.sensor->counters().verify_reads - 13u, 40u);
  EXPECT_EQ(rig.sensor->counters().config_mismatches, 0u);
  EXPECT_EQ(rig.ring.high_water(), 1u);
}

// Consumer every 4th frame (200 ms), backlog 1, 4 camera buffers. Frames 0..3
// fill the pool (the consumer's turn at frame 0 finds the ring empty); frame 4
// finds no free buffer and the capture drops it; the consumer releases frames
// 0..2 unseen (dropped_late) and takes 3. From then on each cycle of four
// frames: the consumer holds one buffer, three frames fill the ring, the
// fourth is dropped at the capture (the reader counts the sequence gap), the
// consumer releases its frame and the two oldest queued ones and takes the
// newest: 1 taken, 2 dropped late, 1 dropped by the capture.
TEST(CameraStage, GivenASlowConsumer_WhenFramesPileUp_ThenTheOldestAreDroppedByTheStatedRule) {
  Rig rig;
  CameraFrameSink sink(rig.ring, rig.camera, rig.released, 1);
  CameraFrame held;
  bool holding = false;
  constexpr int kFrames = 200;
  for (int k = 0; k < kFrames; ++k) {
    rig.produce();
    if (k % 4 == 0) {  // the consumer's turn comes before the reader's
      if (holding) {
        ASSERT_TRUE(sink.release(held).ok());
      }
      holding = sink.take(held);
    }
    ASSERT_TRUE(rig.reader->step(0).ok());
  }
  const CameraReaderStats s = rig.reader->stats();
  const CameraSinkCounts& c = sink.counts();
  // Turns at frames 4, 8, ..., 196: 49 capture drops, 3 + 48 x 2 late drops.
  EXPECT_EQ(rig.camera.dropped_frames(), 49u);
  EXPECT_EQ(s.dropped_sensor, 49u);
  EXPECT_EQ(c.dropped_late, 3u + 2u * 48u);
  EXPECT_EQ(c.taken, 49u);  // the first turn (frame 0) found the ring empty
  EXPECT_EQ(s.dropped_ring_full, 0u);
  // Every frame is accounted for once: taken, dropped (late or at the capture), or still queued.
  EXPECT_EQ(c.taken + c.dropped_late + s.dropped_sensor + rig.ring.size_approx(),
            static_cast<std::uint64_t>(kFrames));
  // The rule gives the newest frame: a taken frame is 1 behind the frame being captured.
  EXPECT_EQ(held.sequence, 195u);
  EXPECT_EQ(c.non_increasing, 0u);
  EXPECT_GT(s.timeouts, 0u);  // ticks where the dropped frame left nothing to read
}

TEST(CameraStage, GivenARingSmallerThanThePool_WhenTheConsumerNeverTakes_ThenNewFramesAreReleased) {
  Rig rig(/*ring_capacity=*/2, /*buffers=*/4);
  for (int k = 0; k < 10; ++k) {
    rig.produce();
    ASSERT_TRUE(rig.reader->step(0).ok());
  }
  const CameraReaderStats s = rig.reader->stats();
  EXPECT_EQ(s.pushed, 2u);
  EXPECT_EQ(s.dropped_ring_full, 8u);
  EXPECT_EQ(s.dropped_sensor, 0u);  // the released buffers kept the capture going
  EXPECT_EQ(rig.camera.dropped_frames(), 0u);
  EXPECT_EQ(rig.ring.overflow_count(), 8u);
}

// An exposure change on the camera thread (the driver writes COARSE_SHUTTER_WIDTH;
// the model restarts its frame grid at the write): the frames after it are
// converted with the new exposure and still match the model's exposure interval.
TEST(CameraStage, GivenAnExposureChangeMidStream_WhenFramesFollow_ThenTheirExposureMidUsesIt) {
  Rig rig;
  CameraFrameSink sink(rig.ring, rig.camera, rig.released, 4);
  const auto run_frames = [&](int n, std::int64_t expected_exposure_ns) {
    for (int k = 0; k < n; ++k) {
      const sim::SimFrameRecord rec = rig.produce();
      ASSERT_TRUE(rig.reader->step(0).ok());
      CameraFrame f;
      ASSERT_TRUE(sink.take(f));
      EXPECT_EQ(f.exposure_ns, expected_exposure_ns);
      EXPECT_TRUE(f.exposure_exact);
      EXPECT_NEAR(static_cast<double>(f.exposure_mid_ns),
                  static_cast<double>(rec.exposure_mid_ns()), 2.0);
      ASSERT_TRUE(sink.release(f).ok());
    }
  };
  run_frames(5, 10'018'421);  // 315 rows x 846 px / 26.6 MHz
  ASSERT_TRUE(rig.sensor->set_exposure(100).ok());
  run_frames(5, 3'180'451);  // 100 rows x 846 px / 26.6 MHz
  EXPECT_EQ(rig.reader->stats().dropped_sensor, 0u);
}

// Threads: the reader sleeps in next_frame() (no polling) and, when the
// consumer holds every buffer, on the release signal; stop() ends both waits.
TEST(CameraStage, GivenAReaderThread_WhenTheConsumerHoldsEveryBufferThenReleases_ThenItResumes) {
  Rig rig(/*ring_capacity=*/8, /*buffers=*/2, sim::ClockMode::kStepped);
  CameraFrameSink sink(rig.ring, rig.camera, rig.released, 8);
  Status run_status = Status::success();
  std::thread reader([&] { run_status = rig.reader->run(hal::kWaitForever); });
  rig.produce();
  rig.produce();
  // Both frames reach the ring; then every buffer is lent out.
  CameraFrame a;
  CameraFrame b;
  while (!sink.take(a)) {
    const WakeSignal::Ticket t = rig.data_ready.prepare_wait();
    if (rig.ring.size_approx() > 0) {
      rig.data_ready.cancel_wait();
      continue;
    }
    rig.data_ready.wait(t);
  }
  while (!sink.take(b)) {
    const WakeSignal::Ticket t = rig.data_ready.prepare_wait();
    if (rig.ring.size_approx() > 0) {
      rig.data_ready.cancel_wait();
      continue;
    }
    rig.data_ready.wait(t);
  }
  EXPECT_EQ(b.sequence, a.sequence + 1);
  // The reader now finds every buffer held: it sleeps on `released`.
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  while (rig.reader->stats().starved == 0 && std::chrono::steady_clock::now() < give_up)
    std::this_thread::yield();
  ASSERT_EQ(rig.reader->stats().starved, 1u);
  ASSERT_TRUE(sink.release(a).ok());
  ASSERT_TRUE(sink.release(b).ok());
  rig.produce();
  CameraFrame c;
  while (!sink.take(c)) {
    const WakeSignal::Ticket t = rig.data_ready.prepare_wait();
    if (rig.ring.size_approx() > 0) {
      rig.data_ready.cancel_wait();
      continue;
    }
    rig.data_ready.wait(t);
  }
  EXPECT_EQ(c.sequence, b.sequence + 1);
  ASSERT_TRUE(sink.release(c).ok());
  rig.reader->stop();
  reader.join();
  EXPECT_TRUE(run_status.ok());
  EXPECT_EQ(rig.reader->stats().dropped_sensor, 0u);
}

}  // namespace
}  // namespace gici::fw
