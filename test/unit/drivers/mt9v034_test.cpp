// MT9V034 driver against the register-level model on the simulated I2C bus.
#include <gtest/gtest.h>

#include <memory>
#include <string>

#include "gici/hal/board.hpp"
#include "gici/mt9v034/mt9v034.hpp"
#include "gici/mt9v034/registers.hpp"
#include "gici/mt9v034/timing.hpp"
#include "gici/sim/sim_camera.hpp"
#include "gici/sim/sim_clock.hpp"
#include "gici/sim/sim_i2c.hpp"
#include "gici/sim/sim_mt9v034.hpp"

namespace gici::mt9v034 {
namespace {

constexpr std::int64_t kStartNs = 1'000'000'000;

struct Rig {
  Rig()
      : clock(sim::ClockMode::kMaxSpeed, kStartNs),
        model(std::make_shared<sim::SimMt9v034>(clock)),
        i2c("camera_i2c", 0x48, model) {}
  Result<std::unique_ptr<Mt9v034>> probe(const Mt9v034Config& config = {}) {
    return Mt9v034::probe(i2c, clock, config);
  }
  sim::SimClock clock;
  std::shared_ptr<sim::SimMt9v034> model;
  sim::SimI2c i2c;
};

Mt9v034Config checked_every_call() {
  Mt9v034Config c;
  c.verify_period_ns = 0;
  return c;
}

bool contains(std::string_view text, std::string_view part) {
  return text.find(part) != std::string_view::npos;
}

TEST(Mt9v034Driver, GivenTheModel_WhenProbed_ThenEveryWrittenRegisterHoldsTheConfiguredValue) {
  Rig rig;
  auto sensor = rig.probe();
  ASSERT_TRUE(sensor.ok()) << sensor.error().message();
  const Mt9v034& s = **sensor;
  EXPECT_EQ(s.state(), DriverState::kRunning);
  EXPECT_EQ(rig.model->soft_resets(), 1u);
  EXPECT_EQ(s.counters().resets, 1u);
  EXPECT_EQ(s.table().size(), Mt9v034::kTableSize);
  EXPECT_EQ(rig.model->peek(reg(Reg::kWindowWidth)), 752);
  EXPECT_EQ(rig.model->peek(reg(Reg::kWindowHeight)), 480);
  EXPECT_EQ(rig.model->peek(reg(Reg::kHorizontalBlanking)), 94);
  EXPECT_EQ(rig.model->peek(reg(Reg::kVerticalBlanking)), 1092);
  EXPECT_EQ(rig.model->peek(reg(Reg::kCoarseShutterWidth)), 315);
  EXPECT_EQ(rig.model->peek(reg(Reg::kAnalogGain)), 16);
  EXPECT_EQ(rig.model->peek(reg(Reg::kAecAgcEnable)) & 0x3, 0);  // AEC/AGC off
  EXPECT_EQ(rig.model->peek(reg(Reg::kChipControl)) & kChipControlModeMask,
            kChipControlMaster << kChipControlModeShift);
  EXPECT_EQ(rig.model->peek(reg(Reg::kReset)), 0);  // released
  for (const auto& e : s.table()) {
    EXPECT_EQ(rig.model->peek(e.reg) & e.mask, e.value & e.mask) << "register " << int(e.reg);
  }
}

TEST(Mt9v034Driver, GivenAWrongChipVersion_WhenProbed_ThenTheErrorNamesTheDeviceAndTheValueRead) {
  Rig rig;
  rig.model->set_chip_version(0x1313);  // an MT9V032
  auto sensor = rig.probe();
  ASSERT_FALSE(sensor.ok());
  EXPECT_EQ(sensor.error().code(), Errc::kDeviceFault);
  const std::string_view m = sensor.error().message();
  EXPECT_TRUE(contains(m, "camera_i2c")) << m;
  EXPECT_TRUE(contains(m, "0x1313")) << m;
  EXPECT_TRUE(contains(m, "0x1324")) << m;
  EXPECT_EQ(rig.model->soft_resets(), 0u);  // nothing written to a chip it does not know
}

TEST(Mt9v034Driver, GivenNoAcknowledge_WhenProbed_ThenABusErrorNamesTheDevice) {
  Rig rig;
  rig.model->set_answering(false);
  auto sensor = rig.probe();
  ASSERT_FALSE(sensor.ok());
  EXPECT_EQ(sensor.error().code(), Errc::kIo);
  EXPECT_TRUE(contains(sensor.error().message(), "camera_i2c")) << sensor.error().message();
  EXPECT_TRUE(contains(sensor.error().message(), "no acknowledge")) << sensor.error().message();
}

TEST(Mt9v034Driver, GivenAnInvalidConfiguration_WhenProbed_ThenTheErrorNamesTheField) {
  Rig rig;
  Mt9v034Config c;
  c.hblank_px = 10;
  auto sensor = rig.probe(c);
  ASSERT_FALSE(sensor.ok());
  EXPECT_EQ(sensor.error().code(), Errc::kInvalidArgument);
  EXPECT_TRUE(contains(sensor.error().message(), "hblank_px = 10")) << sensor.error().message();
  c = Mt9v034Config{};
  c.analog_gain_x16 = 65;
  auto gain = rig.probe(c);
  ASSERT_FALSE(gain.ok());
  EXPECT_TRUE(contains(gain.error().message(), "analog_gain_x16")) << gain.error().message();
}

TEST(Mt9v034Driver, GivenAWindowPastTheArrayEdge_WhenProbed_ThenTheErrorNamesTheEdge) {
  Rig rig;
  Mt9v034Config c;
  c.column_start = 2;  // columns 2..753: one past the 752 active columns
  auto sensor = rig.probe(c);
  ASSERT_FALSE(sensor.ok());
  EXPECT_TRUE(contains(sensor.error().message(), "column_start 2 + width_px 752"))
      << sensor.error().message();
  c = Mt9v034Config{};
  c.row_start = 5;  // rows 5..484: one past row 483
  auto rows = rig.probe(c);
  ASSERT_FALSE(rows.ok());
  EXPECT_TRUE(contains(rows.error().message(), "row_start 5 + height_px 480"))
      << rows.error().message();
  c.height_px = 479;
  EXPECT_TRUE(rig.probe(c).ok());
}

TEST(Mt9v034Driver,
     GivenANackOnTheFineShutterWrite_WhenSettingExposure_ThenTimingFollowsTheSensor) {
  Rig rig;
  auto sensor = rig.probe();
  ASSERT_TRUE(sensor.ok()) << sensor.error().message();
  Mt9v034& s = **sensor;
  // Coarse: write + read-back (2 transfers) succeed, then the fine write fails.
  rig.model->fail_transfers(1, 2);
  const Status failed = s.set_exposure(200, 30);
  ASSERT_FALSE(failed.ok());
  EXPECT_EQ(failed.error().code(), Errc::kIo);
  EXPECT_EQ(rig.model->peek(reg(Reg::kCoarseShutterWidth)), 200);
  EXPECT_EQ(rig.model->peek(reg(Reg::kFineShutterWidth)), 0);
  EXPECT_EQ(s.frame_timing().exposure_px, 200 * 846);  // what the sensor holds
  EXPECT_EQ(s.counters().exposure_changes, 0u);
  // The table expects the sensor's values: a full check finds nothing to fix.
  auto checked = s.verify_all();
  ASSERT_TRUE(checked.ok());
  EXPECT_EQ(*checked, 0u);
}

TEST(Mt9v034Driver, GivenABitFlipOnARegisterReadBack_WhenProbed_ThenVerificationNamesTheRegister) {
  Rig rig;
  // 315 = 0x013b written to COARSE_SHUTTER_WIDTH; its read-back answers bit 4 flipped.
  rig.model->corrupt_reads(reg(Reg::kCoarseShutterWidth), 0x0010, 1);
  auto sensor = rig.probe();
  ASSERT_FALSE(sensor.ok());
  EXPECT_EQ(sensor.error().code(), Errc::kDeviceFault);
  const std::string_view m = sensor.error().message();
  EXPECT_TRUE(contains(m, "register 0x0b reads back 0x012b after writing 0x013b")) << m;
  EXPECT_TRUE(contains(m, "camera_i2c")) << m;
}

TEST(Mt9v034Driver, GivenABitFlipWhileRunning_WhenVerified_ThenItIsCountedRewrittenAndThenClean) {
  Rig rig;
  auto sensor = rig.probe();
  ASSERT_TRUE(sensor.ok()) << sensor.error().message();
  Mt9v034& s = **sensor;
  rig.model->corrupt_reads(reg(Reg::kHorizontalBlanking), 0x0004, 1);
  auto first = s.verify_all();
  ASSERT_TRUE(first.ok());
  EXPECT_EQ(*first, 1u);
  EXPECT_EQ(s.counters().config_mismatches, 1u);
  auto second = s.verify_all();
  ASSERT_TRUE(second.ok());
  EXPECT_EQ(*second, 0u);
  EXPECT_EQ(s.state(), DriverState::kRunning);
  EXPECT_EQ(rig.model->peek(reg(Reg::kHorizontalBlanking)), 94);
}

TEST(Mt9v034Driver, GivenARegisterUpset_WhenTheHealthCheckReachesIt_ThenTheValueIsRestored) {
  Rig rig;
  auto sensor = rig.probe(checked_every_call());
  ASSERT_TRUE(sensor.ok()) << sensor.error().message();
  Mt9v034& s = **sensor;
  rig.model->poke(reg(Reg::kAnalogGain), 0x0030);
  for (std::size_t i = 0; i < Mt9v034::kTableSize; ++i)
    ASSERT_TRUE(s.service().ok());
  EXPECT_EQ(s.counters().config_mismatches, 1u);
  EXPECT_EQ(rig.model->peek(reg(Reg::kAnalogGain)), 16);
  EXPECT_EQ(s.state(), DriverState::kRunning);
  EXPECT_EQ(s.counters().resets, 1u);  // one fault is not a reason to reset
}

TEST(Mt9v034Driver, GivenThreeNackedChecksInARow_WhenServiced_ThenTheDriverResetsAndRecovers) {
  Rig rig;
  auto sensor = rig.probe(checked_every_call());
  ASSERT_TRUE(sensor.ok()) << sensor.error().message();
  Mt9v034& s = **sensor;
  rig.model->fail_transfers(3);
  for (int i = 0; i < 3; ++i)
    ASSERT_TRUE(s.service().ok());
  EXPECT_EQ(s.counters().bus_errors, 3u);
  EXPECT_EQ(s.state(), DriverState::kReset);
  ASSERT_TRUE(s.service().ok());  // the recovery step: the whole bring-up
  EXPECT_EQ(s.state(), DriverState::kRunning);
  EXPECT_EQ(s.counters().resets, 2u);
  EXPECT_EQ(rig.model->soft_resets(), 2u);
  EXPECT_EQ(s.consecutive_faults(), 0u);
}

TEST(Mt9v034Driver, GivenTwoNackedChecksThenAGoodOne_WhenServiced_ThenNoResetHappens) {
  Rig rig;
  auto sensor = rig.probe(checked_every_call());
  ASSERT_TRUE(sensor.ok()) << sensor.error().message();
  Mt9v034& s = **sensor;
  rig.model->fail_transfers(2);
  for (int i = 0; i < 3; ++i)
    ASSERT_TRUE(s.service().ok());
  EXPECT_EQ(s.counters().bus_errors, 2u);
  EXPECT_EQ(s.counters().faulty_checks, 2u);
  EXPECT_EQ(s.consecutive_faults(), 0u);
  EXPECT_EQ(s.state(), DriverState::kRunning);
  EXPECT_EQ(s.counters().resets, 1u);
}

TEST(Mt9v034Driver, GivenTheChipVersionChangesWhileRunning_WhenChecked_ThenResetBackoffAndRecover) {
  Rig rig;
  Mt9v034Config c = checked_every_call();
  c.reset_backoff_ns = 50'000'000;
  auto sensor = rig.probe(c);
  ASSERT_TRUE(sensor.ok()) << sensor.error().message();
  Mt9v034& s = **sensor;
  rig.model->set_chip_version(0x0000);
  ASSERT_TRUE(s.service().ok());  // table entry 0 is the chip version: reset at once
  EXPECT_EQ(s.state(), DriverState::kReset);
  EXPECT_EQ(s.counters().chip_id_faults, 1u);
  const Status failed = s.service();  // bring-up sees the wrong id
  ASSERT_FALSE(failed.ok());
  EXPECT_TRUE(contains(failed.error().message(), "chip version 0x0000"))
      << failed.error().message();
  EXPECT_EQ(s.state(), DriverState::kBackoff);
  rig.model->restore_chip_version();
  ASSERT_TRUE(s.service().ok());  // still backing off
  EXPECT_EQ(s.state(), DriverState::kBackoff);
  ASSERT_TRUE(rig.clock.advance_by(50'000'000).ok());
  ASSERT_TRUE(s.service().ok());
  EXPECT_EQ(s.state(), DriverState::kRunning);
  EXPECT_EQ(s.counters().resets, 3u);
  EXPECT_EQ(s.counters().reset_failures, 1u);
}

TEST(Mt9v034Driver,
     GivenABitFlipOnTheChipVersionCheck_WhenServiced_ThenTheDriverResetsAndRecovers) {
  Rig rig;
  auto sensor = rig.probe(checked_every_call());
  ASSERT_TRUE(sensor.ok()) << sensor.error().message();
  Mt9v034& s = **sensor;
  rig.model->corrupt_reads(-1, 0x0100, 1);  // the next read of any register
  ASSERT_TRUE(s.service().ok());
  EXPECT_EQ(s.state(), DriverState::kReset);
  ASSERT_TRUE(s.service().ok());
  EXPECT_EQ(s.state(), DriverState::kRunning);
  EXPECT_EQ(s.counters().resets, 2u);
}

TEST(Mt9v034Driver, GivenTheVerifyPeriod_WhenServicedOftenerThanIt_ThenOneReadPerPeriod) {
  Rig rig;
  auto sensor = rig.probe();  // 200 ms
  ASSERT_TRUE(sensor.ok()) << sensor.error().message();
  Mt9v034& s = **sensor;
  const std::uint64_t reads = s.counters().register_reads;
  for (int i = 0; i < 10; ++i) {  // 10 frames of 50 ms: 500 ms
    ASSERT_TRUE(rig.clock.advance_by(50'000'000).ok());
    ASSERT_TRUE(s.service().ok());
  }
  EXPECT_EQ(s.counters().register_reads - reads, 2u);  // at 200 and 400 ms
}

TEST(Mt9v034Driver, GivenExposureGainAndMode_WhenSet_ThenRegistersAndTimingFollow) {
  Rig rig;
  auto sensor = rig.probe(checked_every_call());
  ASSERT_TRUE(sensor.ok()) << sensor.error().message();
  Mt9v034& s = **sensor;
  ASSERT_TRUE(s.set_exposure(100, 20).ok());
  EXPECT_EQ(rig.model->peek(reg(Reg::kCoarseShutterWidth)), 100);
  EXPECT_EQ(rig.model->peek(reg(Reg::kFineShutterWidth)), 20);
  EXPECT_EQ(s.frame_timing().exposure_px, 100 * 846 + 20);
  ASSERT_TRUE(s.set_analog_gain(32).ok());
  EXPECT_EQ(rig.model->peek(reg(Reg::kAnalogGain)), 32);
  ASSERT_TRUE(s.set_mode(OperatingMode::kSnapshot).ok());
  EXPECT_EQ(rig.model->peek(reg(Reg::kChipControl)) & kChipControlModeMask, 0x0018);
  EXPECT_EQ(s.counters().exposure_changes, 1u);
  // The health checks expect the new values: a full pass finds nothing.
  auto checked = s.verify_all();
  ASSERT_TRUE(checked.ok());
  EXPECT_EQ(*checked, 0u);
  const Status bad = s.set_analog_gain(80);
  ASSERT_FALSE(bad.ok());
  EXPECT_TRUE(contains(bad.error().message(), "analog_gain_x16 = 80")) << bad.error().message();
  EXPECT_EQ(rig.model->peek(reg(Reg::kAnalogGain)), 32);
}

// Frame time, data sheet "Frame Time" table: the default registers (752 x 480,
// hblank 94, vblank 45) give 846 px rows and 444,154 pixel clocks = 16.66 ms
// at 26.66 MHz (60 fps).
TEST(Mt9v034Timing, GivenTheDataSheetDefaults_WhenTimed_ThenTheFrameIs444154PixelClocks) {
  const FrameTiming t = frame_timing(752, 480, 94, 45, 480, 0, 26.66e6);
  EXPECT_EQ(t.row_px, 846);
  EXPECT_EQ(t.readout_px, 406'080);
  EXPECT_EQ(t.frame_px, 444'154);
  EXPECT_NEAR(static_cast<double>(t.frame_period_ns), 16.66e6, 1e3);
  EXPECT_FALSE(t.long_integration);
}

// 20 Hz: (480 + 1092) rows x 846 px + 4 = 1,329,916 px; / 26.6 MHz = 49,996,842.1 ns.
TEST(Mt9v034Timing, GivenTheDefaultConfig_WhenTimed_ThenTheFramePeriodIs20Hz) {
  const FrameTiming t = frame_timing(Mt9v034Config{});
  EXPECT_EQ(t.frame_px, 1'329'916);
  EXPECT_EQ(t.frame_period_ns, 49'996'842);
  EXPECT_EQ(vblank_rows_for_rate(752, 480, 94, 20.0, 26.6e6), 1092);
}

TEST(Mt9v034Timing, GivenAnExposureLongerThanTheFrame_WhenTimed_ThenBlankingStretches) {
  // (R0x0B + 2) rows x 846 + R0xD5 + 4 when R0x0B + 2 > R0x03 + R0x06.
  const FrameTiming t = frame_timing(752, 480, 94, 45, 2000, 10, 26.6e6);
  EXPECT_TRUE(t.long_integration);
  EXPECT_EQ(t.frame_px, 2002 * 846 + 10 + 4);
  EXPECT_EQ(t.exposure_px, 2000 * 846 + 10);
}

TEST(Mt9v034Timing, GivenAutoExposure_WhenTimed_ThenTheExposureIsMarkedNotExact) {
  Mt9v034Config c;
  EXPECT_TRUE(frame_timing(c).exposure_exact);
  c.auto_exposure = true;
  EXPECT_FALSE(frame_timing(c).exposure_exact);
}

// Exposure-mid by hand for the default config: exposure 315 rows x 846 px =
// 266,490 px = 10,018,421.05 ns -> 10,018,421 ns; readout 480 x 846 = 406,080 px
// = 15,266,165.4 ns -> 15,266,165 ns.
TEST(Mt9v034Timing, GivenAnEndOfFrameStamp_WhenConverted_ThenExposureMidMatchesTheHandValue) {
  const FrameTiming t = frame_timing(Mt9v034Config{});
  EXPECT_EQ(t.exposure_ns, 10'018'421);
  EXPECT_EQ(t.readout_ns, 15'266'165);
  // 1,000,000,000 - 15,266,165 - 10,018,421 / 2 (= 5,009,210)
  EXPECT_EQ(exposure_mid_ns(1'000'000'000, hal::FrameTimestamp::kEndOfFrame, t), 979'724'625);
  EXPECT_EQ(exposure_mid_ns(1'000'000'000, hal::FrameTimestamp::kStartOfExposure, t),
            1'005'009'210);
}

// The driver's formula against the model's own account of when each frame
// was exposed (the model integrates from its registers independently).
TEST(Mt9v034Timing, GivenModelFrames_WhenStampsAreConverted_ThenExposureMidMatchesTheModel) {
  for (const auto kind :
       {hal::FrameTimestamp::kEndOfFrame, hal::FrameTimestamp::kStartOfExposure}) {
    sim::SimClock clock(sim::ClockMode::kMaxSpeed, kStartNs);
    sim::SimMt9v034Config mc;
    mc.timestamp_kind = kind;
    auto model = std::make_shared<sim::SimMt9v034>(clock, mc);
    sim::SimI2c i2c("camera_i2c", 0x48, model);
    Mt9v034Config c;
    c.coarse_shutter_rows = 900;  // longer than the readout
    auto sensor = Mt9v034::probe(i2c, clock, c);
    ASSERT_TRUE(sensor.ok()) << sensor.error().message();
    hal::CameraConfig cc;
    cc.buffer_count = 2;
    sim::SimCamera camera("camera", clock, cc, kind);
    ASSERT_TRUE(camera.start().ok());
    for (int k = 0; k < 5; ++k) {
      const std::int64_t t = model->next_stamp_ns();
      ASSERT_TRUE(clock.advance_to(std::max(t, clock.now())).ok());
      sim::SimFrameRecord rec;
      auto fed = model->feed(camera, t, &rec);
      ASSERT_TRUE(fed.ok()) << fed.error().message();
      ASSERT_EQ(*fed, 1u);
      auto frame = camera.next_frame(0);
      ASSERT_TRUE(frame.ok()) << frame.error().message();
      EXPECT_EQ(frame->timestamp_kind, kind);
      const std::int64_t mid =
          exposure_mid_ns(frame->t_ns, frame->timestamp_kind, (*sensor)->frame_timing());
      EXPECT_NEAR(static_cast<double>(mid), static_cast<double>(rec.exposure_mid_ns()), 1.0);
      ASSERT_TRUE(camera.release(*frame).ok());
    }
  }
}

}  // namespace
}  // namespace gici::mt9v034
