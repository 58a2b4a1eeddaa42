// The MT9V034 register model on the simulated I2C bus, programmed with raw
// register writes (no driver), and the frames it feeds into a SimCamera.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <memory>
#include <vector>

#include "gici/hal/board.hpp"
#include "gici/sim/sim_camera.hpp"
#include "gici/sim/sim_clock.hpp"
#include "gici/sim/sim_i2c.hpp"
#include "gici/sim/sim_mt9v034.hpp"

namespace gici::sim {
namespace {

constexpr std::int64_t kStartNs = 2'000'000'000;

struct Rig {
  explicit Rig(const SimMt9v034Config& config = {})
      : clock(ClockMode::kStepped, kStartNs),
        model(std::make_shared<SimMt9v034>(clock, config)),
        i2c("camera_i2c", 0x48, model) {}
  void write(std::uint8_t reg, std::uint16_t value) {
    ASSERT_TRUE(i2c.write_register16(reg, value).ok());
  }
  std::uint16_t read(std::uint8_t reg) {
    auto v = i2c.read_register16(reg);
    EXPECT_TRUE(v.ok());
    return v.ok() ? *v : 0;
  }
  // Pushes the next frame at its stamp, takes it from the camera and gives it back.
  SimFrameRecord next(SimCamera& camera, std::vector<std::uint8_t>* pixels = nullptr) {
    const std::int64_t t = model->next_stamp_ns();
    EXPECT_NE(t, hal::kWaitForever);
    if (t > clock.now()) {
      EXPECT_TRUE(clock.advance_to(t).ok());
    }
    SimFrameRecord rec;
    auto fed = model->feed(camera, t, &rec);
    EXPECT_TRUE(fed.ok() && *fed == 1u);
    auto frame = camera.next_frame(0);
    EXPECT_TRUE(frame.ok());
    if (frame.ok()) {
      EXPECT_EQ(frame->t_ns, rec.stamp_ns);
      if (pixels != nullptr)
        pixels->assign(frame->pixels.begin(), frame->pixels.end());
      EXPECT_TRUE(camera.release(*frame).ok());
    }
    return rec;
  }
  SimClock clock;
  std::shared_ptr<SimMt9v034> model;
  SimI2c i2c;
};

hal::CameraConfig camera_config(std::uint32_t width = 752, std::uint32_t height = 480) {
  hal::CameraConfig c;
  c.width_px = width;
  c.height_px = height;
  c.buffer_count = 4;
  return c;
}

TEST(SimMt9v034, GivenPowerUp_WhenRegistersAreRead_ThenTheyHoldTheDataSheetResetValues) {
  Rig rig;
  EXPECT_EQ(rig.read(0x00), 0x1324);
  EXPECT_EQ(rig.read(0x01), 1);
  EXPECT_EQ(rig.read(0x02), 4);
  EXPECT_EQ(rig.read(0x03), 480);
  EXPECT_EQ(rig.read(0x04), 752);
  EXPECT_EQ(rig.read(0x05), 94);
  EXPECT_EQ(rig.read(0x06), 45);
  EXPECT_EQ(rig.read(0x07), 0x0388);
  EXPECT_EQ(rig.read(0x0B), 480);
  EXPECT_EQ(rig.read(0x0C), 0);
  EXPECT_EQ(rig.read(0x35), 16);
  EXPECT_EQ(rig.read(0xAF), 0x0003);
  EXPECT_EQ(rig.read(0xD5), 0);
}

TEST(SimMt9v034, GivenTheBus_WhenRegistersAreAccessed_ThenValuesAreBigEndianAndAutoIncrement) {
  Rig rig;
  const std::array<std::uint8_t, 1> addr{0x03};
  std::array<std::uint8_t, 4> rx{};
  ASSERT_TRUE(rig.i2c.transfer(addr, rx).ok());
  EXPECT_EQ(rx, (std::array<std::uint8_t, 4>{0x01, 0xE0, 0x02, 0xF0}));   // 480, 752
  const std::array<std::uint8_t, 5> burst{0x05, 0x00, 0x80, 0x00, 0x10};  // hblank 128, vblank 16
  ASSERT_TRUE(rig.i2c.transfer(burst, {}).ok());
  EXPECT_EQ(rig.read(0x05), 128);
  EXPECT_EQ(rig.read(0x06), 16);
  const std::array<std::uint8_t, 2> half{0x05, 0x01};
  EXPECT_EQ(rig.i2c.transfer(half, {}).error().code(), Errc::kInvalidArgument);
}

TEST(SimMt9v034, GivenReadOnlyAndUnknownRegisters_WhenWritten_ThenTheWritesAreIgnored) {
  Rig rig;
  rig.write(0x00, 0x1111);
  EXPECT_EQ(rig.read(0x00), 0x1324);
  rig.write(0x60, 0xBEEF);
  EXPECT_EQ(rig.read(0x60), 0);
  rig.write(0x35, 0xFFFF);  // only the implemented bits are kept
  EXPECT_EQ(rig.read(0x35), 0x007F);
}

TEST(SimMt9v034, GivenModifiedRegisters_WhenSoftReset_ThenDefaultsReturnAndWritesWaitForRelease) {
  Rig rig;
  rig.write(0x06, 1092);
  rig.write(0x0C, 0x0001);
  EXPECT_EQ(rig.read(0x06), 45);
  rig.write(0x06, 500);  // held in reset: lost
  EXPECT_EQ(rig.read(0x06), 45);
  rig.write(0x0C, 0x0000);
  rig.write(0x06, 500);
  EXPECT_EQ(rig.read(0x06), 500);
  EXPECT_EQ(rig.model->soft_resets(), 1u);
}

TEST(SimMt9v034, GivenInjectedFaults_WhenTransferring_ThenNackWrongIdAndBitFlipsAppear) {
  Rig rig;
  rig.model->fail_transfers(2);
  EXPECT_EQ(rig.i2c.read_register16(0x00).error().code(), Errc::kIo);
  EXPECT_EQ(rig.i2c.read_register16(0x00).error().code(), Errc::kIo);
  EXPECT_EQ(rig.read(0x00), 0x1324);
  rig.model->set_chip_version(0x1313);
  EXPECT_EQ(rig.read(0x00), 0x1313);
  rig.model->restore_chip_version();
  rig.model->corrupt_reads(0x04, 0x0001, 1);
  EXPECT_EQ(rig.read(0x03), 480);  // another register: untouched
  EXPECT_EQ(rig.read(0x04), 753);
  EXPECT_EQ(rig.read(0x04), 752);  // once
  rig.model->set_answering(false);
  auto nack = rig.i2c.read_register16(0x00);
  ASSERT_FALSE(nack.ok());
  EXPECT_NE(nack.error().message().find("camera_i2c"), std::string_view::npos);
}

// 20 Hz at the configured blanking: vblank 1092 rows, (480 + 1092) x 846 + 4 =
// 1,329,916 pixel clocks at 26.6 MHz = 49,996,842.1 ns (20.0013 Hz).
TEST(SimMt9v034, GivenVerticalBlanking1092_WhenStreamingTenSeconds_ThenFramesCome20PerSecond) {
  Rig rig;
  rig.write(0x06, 1092);
  rig.write(0x0B, 315);
  const std::int64_t configured_ns = rig.clock.now();
  const SimFrameTiming t = rig.model->timing();
  EXPECT_EQ(t.frame_px, 1'329'916);
  EXPECT_EQ(t.frame_period_ns, 49'996'842);
  SimCamera camera("camera", rig.clock, camera_config());
  ASSERT_TRUE(camera.start().ok());
  std::vector<SimFrameRecord> frames;
  for (int k = 0; k < 200; ++k)
    frames.push_back(rig.next(camera));
  // 200 exposures end within the 10 s after the configuration: 200 x 1,329,916 px
  // = 265,983,200 px / 26.6 MHz = 9,999,368,421.05 ns.
  EXPECT_EQ(frames.back().exposure_end_ns - configured_ns, 9'999'368'421);
  EXPECT_EQ(frames.back().stamp_ns - frames.front().stamp_ns, 9'949'371'578);
  for (std::size_t k = 1; k < frames.size(); ++k) {
    const std::int64_t dt = frames[k].stamp_ns - frames[k - 1].stamp_ns;
    EXPECT_NEAR(static_cast<double>(dt), 49'996'842.1, 1.0) << k;
    EXPECT_EQ(frames[k].index, frames[k - 1].index + 1);
  }
  const double rate_hz =
      199.0 / (1e-9 * static_cast<double>(frames.back().stamp_ns - frames.front().stamp_ns));
  EXPECT_NEAR(rate_hz, 20.0013, 1e-4);
  // End-of-frame stamps: the exposure (315 x 846 px = 10.018 ms) ends where the
  // readout (480 x 846 px = 15.266 ms) starts, and the first frame ends one
  // frame period plus its readout after the last timing write.
  // (times are rounded to the ns at absolute grid positions: +-1 ns on differences)
  EXPECT_NEAR(static_cast<double>(frames[0].readout_end_ns - frames[0].exposure_end_ns),
              15'266'165.4, 1.0);
  EXPECT_NEAR(static_cast<double>(frames[0].exposure_end_ns - frames[0].exposure_start_ns),
              10'018'421.1, 1.0);
  EXPECT_EQ(frames[0].exposure_end_ns, configured_ns + 49'996'842);
  EXPECT_EQ(camera.dropped_frames(), 0u);
}

TEST(SimMt9v034, GivenSnapshotMode_WhenTriggered_ThenOneFrameExposesFromThePulse) {
  SimMt9v034Config mc;
  mc.timestamp_kind = hal::FrameTimestamp::kStartOfExposure;
  Rig rig(mc);
  rig.write(0x07, 0x0398);  // operating mode 3: snapshot
  rig.write(0x0B, 100);
  EXPECT_EQ(rig.model->next_stamp_ns(), hal::kWaitForever);
  SimCamera camera("camera", rig.clock, camera_config(), hal::FrameTimestamp::kStartOfExposure);
  ASSERT_TRUE(camera.start().ok());
  const std::int64_t pulse = rig.clock.now() + 3'000'000;
  rig.model->trigger(pulse);
  const SimFrameRecord rec = rig.next(camera);
  EXPECT_EQ(rec.exposure_start_ns, pulse);
  EXPECT_EQ(rec.stamp_ns, pulse);
  EXPECT_EQ(rec.exposure_end_ns - pulse, 3'180'451);  // 100 x 846 px / 26.6 MHz
  EXPECT_EQ(rig.model->next_stamp_ns(), hal::kWaitForever);
  rig.write(0x07, 0x0388);  // master: triggers are ignored
  rig.model->trigger(pulse + 100'000'000);
  EXPECT_NE(rig.model->next_stamp_ns(), pulse + 100'000'000);
}

TEST(SimMt9v034, GivenTheTestPattern_WhenFramesAreRendered_ThenTheyAreDeterministicAndCounted) {
  const auto first_two = [](std::uint64_t seed, std::uint16_t gain) {
    SimMt9v034Config mc;
    mc.pattern_seed = seed;
    Rig rig(mc);
    rig.write(0x0B, 315);
    rig.write(0x35, gain);
    SimCamera camera("camera", rig.clock, camera_config());
    EXPECT_TRUE(camera.start().ok());
    std::vector<std::uint8_t> a;
    std::vector<std::uint8_t> b;
    rig.next(camera, &a);
    rig.next(camera, &b);
    return std::pair(a, b);
  };
  const auto [a1, b1] = first_two(5, 16);
  const auto [a2, b2] = first_two(5, 16);
  const auto [a3, b3] = first_two(6, 16);
  const auto [a4, b4] = first_two(5, 32);
  ASSERT_EQ(a1.size(), 752u * 480u);
  EXPECT_EQ(a1, a2);    // same seed, same pixels
  EXPECT_NE(a1, a3);    // another seed
  EXPECT_NE(a1, b1);    // the pattern moves
  EXPECT_EQ(a1[0], 0);  // frame counter, little endian, in row 0
  EXPECT_EQ(b1[0], 1);
  // Exposure 10.018 ms at gain 1: squares at 40 and 200 scaled by 1.0018; gain 2 doubles (clamped).
  const auto count = [](const std::vector<std::uint8_t>& img, std::uint8_t v) {
    return std::count(img.begin() + 8, img.end(), v);
  };
  EXPECT_GT(count(a1, 40), 100'000);
  EXPECT_GT(count(a1, 200), 100'000);
  EXPECT_GT(count(a4, 80), 100'000);
  EXPECT_GT(count(a4, 255), 100'000);
}

// A scene standing in for the renderer: each frame a grey level from its
// exposure mid, and the calls recorded.
class StampScene final : public SceneImageSource {
 public:
  void render(std::int64_t exposure_mid_ns, std::span<std::uint8_t> image, std::uint32_t width,
              std::uint32_t height, std::uint32_t stride_bytes) noexcept override {
    mids.push_back(exposure_mid_ns);
    const auto level = static_cast<std::uint8_t>((exposure_mid_ns / 1'000'000) % 251);
    for (std::uint32_t y = 0; y < height; ++y)
      std::fill_n(image.data() + static_cast<std::size_t>(y) * stride_bytes, width, level);
  }
  std::vector<std::int64_t> mids;
};

TEST(SimMt9v034, GivenAScene_WhenTriggered_ThenEachFrameIsTheScenesImageAtItsExposureMid) {
  auto scene = std::make_shared<StampScene>();
  scene->mids.reserve(4);
  SimMt9v034Config mc;
  mc.scene = scene;
  Rig rig(mc);
  rig.write(0x07, 0x0398);  // snapshot
  rig.write(0x0B, 100);     // 3.180 ms exposure
  SimCamera camera("camera", rig.clock, camera_config());
  ASSERT_TRUE(camera.start().ok());
  const std::int64_t pulse = rig.clock.now() + 7'000'000;
  rig.model->trigger(pulse);
  std::vector<std::uint8_t> pixels;
  const SimFrameRecord rec = rig.next(camera, &pixels);
  ASSERT_EQ(scene->mids.size(), 1u);
  EXPECT_EQ(scene->mids[0], rec.exposure_mid_ns());
  EXPECT_EQ(scene->mids[0], pulse + 3'180'451 / 2);
  ASSERT_EQ(pixels.size(), 752u * 480u);
  const auto level = static_cast<std::uint8_t>((rec.exposure_mid_ns() / 1'000'000) % 251);
  // The scene's pixels (not scaled by gain or exposure), the counter in the first 8.
  EXPECT_EQ(std::count(pixels.begin() + 8, pixels.end(), level),
            static_cast<std::ptrdiff_t>(pixels.size() - 8));
  EXPECT_EQ(pixels[0], 0);
}

TEST(SimMt9v034, GivenAWindowOtherThanTheCamera_WhenFed_ThenThePushErrorNamesTheSizes) {
  Rig rig;
  rig.write(0x04, 640);
  SimCamera camera("camera", rig.clock, camera_config());
  ASSERT_TRUE(camera.start().ok());
  ASSERT_TRUE(rig.clock.advance_to(rig.model->next_stamp_ns()).ok());
  auto fed = rig.model->feed(camera, rig.clock.now());
  ASSERT_FALSE(fed.ok());
  EXPECT_NE(fed.error().message().find("752x480"), std::string_view::npos) << fed.error().message();
}

}  // namespace
}  // namespace gici::sim
