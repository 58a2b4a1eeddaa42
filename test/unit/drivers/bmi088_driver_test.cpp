// BMI088 driver against the register-level model: power-up sequence and
// configuration (register writes checked), scaling to SI, time stamps and
// allocation-free steady-state reads.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numbers>

#include "bmi088_test_util.hpp"
#include "gici/bmi088/registers.hpp"
#include "gici/core/alloc_counter.hpp"

namespace gici::bmi088 {
namespace {

using sim::Bmi088Die;
using testing::Rig;

std::vector<sim::SimRegisterWrite> writes_of(const std::vector<sim::SimRegisterWrite>& all,
                                             Bmi088Die die) {
  std::vector<sim::SimRegisterWrite> out;
  for (const auto& w : all)
    if (w.die == die)
      out.push_back(w);
  return out;
}

TEST(Bmi088PowerUp, GivenAFreshChipWhenProbedThenBothDiesAreResetPoweredAndConfigured) {
  Rig rig;
  EXPECT_FALSE(rig.model.accel_in_spi_mode());  // the accelerometer starts in I2C mode
  auto imu = rig.probe();
  ASSERT_TRUE(imu.ok()) << imu.error().message();
  EXPECT_TRUE(rig.model.accel_in_spi_mode());
  EXPECT_EQ((*imu)->state(), DriverState::kRunning);
  EXPECT_EQ(rig.model.soft_resets(Bmi088Die::kAccel), 1u);
  EXPECT_EQ(rig.model.soft_resets(Bmi088Die::kGyro), 1u);

  const auto all = rig.model.writes();
  const auto acc = writes_of(all, Bmi088Die::kAccel);
  const auto gyr = writes_of(all, Bmi088Die::kGyro);
  // The accelerometer's writes in order: soft reset, power (active, then on),
  // ODR 400 Hz normal filter, +-24 g, FIFO: no downsampling, watermark 28 bytes
  // (4 frames), stream mode, accel enabled, INT1 push-pull active high on the
  // FIFO watermark, then the FIFO flush.
  const std::vector<std::pair<std::uint8_t, std::uint8_t>> expected_acc{
      {0x7E, 0xB6}, {0x7C, 0x00}, {0x7D, 0x04}, {0x40, 0xAA}, {0x41, 0x03},
      {0x45, 0x80}, {0x46, 0x1C}, {0x47, 0x00}, {0x48, 0x03}, {0x49, 0x50},
      {0x53, 0x0A}, {0x58, 0x01}, {0x7E, 0xB0}};
  ASSERT_EQ(acc.size(), expected_acc.size());
  for (std::size_t i = 0; i < acc.size(); ++i) {
    EXPECT_EQ(acc[i].reg, expected_acc[i].first) << "accel write " << i;
    EXPECT_EQ(acc[i].value, expected_acc[i].second) << "accel write " << i;
  }
  // The gyroscope: soft reset, normal mode, +-2000 deg/s, ODR 400 Hz / 47 Hz,
  // FIFO interrupt on INT3 (active high), watermark 8 frames, stream mode, flush.
  const std::vector<std::pair<std::uint8_t, std::uint8_t>> expected_gyr{
      {0x14, 0xB6}, {0x11, 0x00}, {0x0F, 0x00}, {0x10, 0x03}, {0x15, 0x40}, {0x16, 0x01},
      {0x18, 0x04}, {0x1E, 0x88}, {0x3D, 0x08}, {0x3E, 0x80}, {0x3E, 0x80}};
  ASSERT_EQ(gyr.size(), expected_gyr.size());
  for (std::size_t i = 0; i < gyr.size(); ++i) {
    EXPECT_EQ(gyr[i].reg, expected_gyr[i].first) << "gyro write " << i;
    EXPECT_EQ(gyr[i].value, expected_gyr[i].second) << "gyro write " << i;
  }
  // Waits: nothing is written during the gyro's 30 ms boot after the reset,
  // and ACC_PWR_CTRL follows ACC_PWR_CONF by the power-mode wait.
  EXPECT_GE(acc[1].t_ns - acc[0].t_ns, kGyroBootNs);
  EXPECT_GE(gyr[1].t_ns - gyr[0].t_ns, kGyroBootNs);
  EXPECT_GE(acc[2].t_ns - acc[1].t_ns, kAccPowerModeNs);
  // The model holds what was written.
  EXPECT_EQ(rig.model.peek(Bmi088Die::kAccel, 0x7D), 0x04);
  EXPECT_EQ(rig.model.peek(Bmi088Die::kGyro, 0x10), 0x83);  // bit 7 reads 1
  auto mismatches = (*imu)->verify_all();
  ASSERT_TRUE(mismatches.ok());
  EXPECT_EQ(*mismatches, 0u);
}

TEST(Bmi088PowerUp, GivenOtherRangesAndRatesWhenProbedThenTheRegistersFollowTheConfig) {
  Rig rig;
  Bmi088Config c;
  c.accel_range = AccelRange::k6g;
  c.accel_odr_hz = 1600;
  c.accel_filter = AccelFilter::kOsr4;
  c.gyro_range = GyroRange::k500dps;
  c.gyro_odr_hz = 2000;
  c.gyro_bandwidth_hz = 230;
  c.gyro_watermark_frames = 20;
  auto imu = rig.probe(c);
  ASSERT_TRUE(imu.ok()) << imu.error().message();
  EXPECT_EQ(rig.model.peek(Bmi088Die::kAccel, 0x40), 0x8C);
  EXPECT_EQ(rig.model.peek(Bmi088Die::kAccel, 0x41), 0x01);
  EXPECT_EQ(rig.model.peek(Bmi088Die::kGyro, 0x0F), 0x02);
  EXPECT_EQ(rig.model.peek(Bmi088Die::kGyro, 0x10) & 0x0F, 0x01);
  EXPECT_EQ(rig.model.peek(Bmi088Die::kGyro, 0x3D), 20);
  // 20 gyro frames at 2 kHz = 10 ms = 16 accel frames; watermark half: 8 frames, 56 bytes.
  EXPECT_EQ((*imu)->register_values().acc_watermark_frames, 8u);
  EXPECT_EQ(rig.model.peek(Bmi088Die::kAccel, 0x46), 56);
}

TEST(Bmi088Config, GivenInvalidCombinationsWhenValidatedThenEachIsRejectedWithItsReason) {
  Bmi088Config c;
  c.accel_odr_hz = 300;
  auto r = validate(c);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message().find("accel ODR 300"), std::string_view::npos);

  c = {};
  c.gyro_odr_hz = 400;
  c.gyro_bandwidth_hz = 116;  // 116 Hz belongs to 1000 Hz
  r = validate(c);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message().find("GYRO_BANDWIDTH"), std::string_view::npos);

  c = {};
  c.gyro_watermark_frames = 0;
  EXPECT_FALSE(validate(c).ok());
  c.gyro_watermark_frames = 81;
  EXPECT_FALSE(validate(c).ok());

  c = {};
  c.gyro_odr_hz = 100;
  c.gyro_bandwidth_hz = 12;
  c.accel_odr_hz = 1600;
  c.gyro_watermark_frames = 10;  // 160 accel frames per batch: more than the FIFO holds
  r = validate(c);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message().find("accel FIFO"), std::string_view::npos);

  c = {};
  c.accel_range = static_cast<AccelRange>(7);
  EXPECT_FALSE(validate(c).ok());
  c = {};
  c.gyro_range = static_cast<GyroRange>(5);
  EXPECT_FALSE(validate(c).ok());

  Rig rig;
  c = {};
  c.gyro_bandwidth_hz = 64;
  auto imu = rig.probe(c);
  ASSERT_FALSE(imu.ok());
  EXPECT_EQ(imu.error().code(), Errc::kInvalidArgument);
  EXPECT_TRUE(rig.model.writes().empty());  // rejected before touching the bus
}

TEST(Bmi088Config, GivenTheDatasheetScaleFactorsThenTheSiFactorsMatch) {
  // +-24 g: 32768 LSB = 24 g; +-3 g: 10922.67 LSB/g.
  EXPECT_NEAR(accel_m_s2_per_lsb(AccelRange::k24g) * 32768.0, 24.0 * 9.80665, 1e-9);
  EXPECT_NEAR(1.0 / (accel_m_s2_per_lsb(AccelRange::k3g) / 9.80665), 10922.6667, 1e-3);
  // 2000 deg/s: 16.384 LSB/(deg/s); 125 deg/s: 262.144 LSB/(deg/s).
  EXPECT_NEAR(gyro_rad_s_per_lsb(GyroRange::k2000dps), std::numbers::pi / 180.0 / 16.384, 1e-15);
  EXPECT_NEAR(gyro_rad_s_per_lsb(GyroRange::k125dps), std::numbers::pi / 180.0 / 262.144, 1e-15);
  // The data sheet's temperature examples (5.3.7).
  EXPECT_FLOAT_EQ(temperature_c(0x3E, 0x00), 85.0F);
  EXPECT_FLOAT_EQ(temperature_c(0x00, 0x60), 23.375F);
  EXPECT_FLOAT_EQ(temperature_c(0x00, 0x20), 23.125F);
  EXPECT_FLOAT_EQ(temperature_c(0xC1, 0x00), -40.0F);
  EXPECT_TRUE(std::isnan(temperature_c(0x80, 0x00)));
}

TEST(Bmi088Scaling, GivenAKnownSpecificForceAndRateThenTheSamplesComeBackWithinOneLsb) {
  // No noise: what comes back is the truth quantised by the model.
  const sim::ImuTruth truth{{3.2, -7.7, 9.80665}, {0.5, -1.25, 2.0}, 27.25};
  for (const AccelRange range :
       {AccelRange::k3g, AccelRange::k6g, AccelRange::k12g, AccelRange::k24g}) {
    for (const GyroRange grange : {GyroRange::k2000dps, GyroRange::k250dps, GyroRange::k125dps}) {
      Rig rig([&](std::int64_t) { return truth; }, sim::SimBmi088Config{});
      Bmi088Config c;
      c.accel_range = range;
      c.gyro_range = grange;
      c.stuck_sample_limit = 0;  // a noiseless constant input repeats by design
      auto imu = rig.probe(c);
      ASSERT_TRUE(imu.ok()) << imu.error().message();
      const auto samples = testing::read_samples(**imu, rig, 40);
      ASSERT_GE(samples.size(), 40u);
      const double acc_lsb = accel_m_s2_per_lsb(range);
      const double gyro_lsb = gyro_rad_s_per_lsb(grange);
      const double full_rate = 32767 * gyro_lsb;
      for (const ImuSample& s : samples) {
        for (std::size_t i = 0; i < 3; ++i) {
          const double a =
              std::clamp(truth.specific_force_m_s2[i], -32768 * acc_lsb, 32767 * acc_lsb);
          EXPECT_LE(std::fabs(s.accel_m_s2[i] - a), acc_lsb) << "axis " << i;
          const double w =
              std::clamp(truth.angular_rate_rad_s[i], -full_rate - gyro_lsb, full_rate);
          EXPECT_LE(std::fabs(s.gyro_rad_s[i] - w), gyro_lsb) << "axis " << i;
        }
        EXPECT_FLOAT_EQ(s.temperature_c, 27.25F);
      }
      if (range == AccelRange::k3g) {
        // 3.2 and -7.7 m/s^2 are inside +-3 g; 9.80665 too (3 g = 29.4 m/s^2).
        EXPECT_EQ((*imu)->counters().saturated_samples, 0u);
      }
    }
  }
}

TEST(Bmi088Scaling, GivenAForceBeyondTheRangeThenSamplesSaturateAndAreCounted) {
  const sim::ImuTruth truth{{40.0, 0.0, 9.8}, {0.0, 0.0, 40.0}, 25.0};  // 4 g, 2292 deg/s
  Rig rig([&](std::int64_t) { return truth; }, sim::SimBmi088Config{});
  Bmi088Config c;
  c.accel_range = AccelRange::k3g;
  c.stuck_sample_limit = 0;
  auto imu = rig.probe(c);
  ASSERT_TRUE(imu.ok());
  const auto samples = testing::read_samples(**imu, rig, 16);
  ASSERT_GE(samples.size(), 16u);
  EXPECT_NEAR(samples.back().accel_m_s2[0], 32767 * accel_m_s2_per_lsb(AccelRange::k3g), 1e-9);
  EXPECT_NEAR(samples.back().gyro_rad_s[2], 32767 * gyro_rad_s_per_lsb(GyroRange::k2000dps), 1e-9);
  // Accel (held at 3 g) and gyro saturate: every accel and every gyro frame counts.
  EXPECT_GE((*imu)->counters().saturated_samples, samples.size());
}

TEST(Bmi088Timestamps, GivenSteadyReadsThenSamplesAreOneOverOdrApartAndEdgeAligned) {
  Rig rig;
  auto imu = rig.probe();
  ASSERT_TRUE(imu.ok());
  const auto samples = testing::read_samples(**imu, rig, 400);
  ASSERT_GE(samples.size(), 400u);
  const std::int64_t period = 2'500'000;  // 400 Hz
  for (std::size_t i = 1; i < samples.size(); ++i)
    ASSERT_EQ(samples[i].t.ns() - samples[i - 1].t.ns(), period) << "sample " << i;
  // The model samples the gyro on a grid one period after the GYRO_BANDWIDTH
  // write (the die had booted by then): every time stamp must be a grid time,
  // i.e. the watermark frame got its edge's time and the others follow at 1/ODR.
  std::int64_t bandwidth_write_ns = -1;
  for (const auto& w : rig.model.writes())
    if (w.die == Bmi088Die::kGyro && w.reg == 0x10)
      bandwidth_write_ns = w.t_ns;
  ASSERT_GE(bandwidth_write_ns, 0);
  for (const ImuSample& s : samples) {
    ASSERT_GT(s.t.ns(), bandwidth_write_ns);
    ASSERT_EQ((s.t.ns() - bandwidth_write_ns) % period, 0) << s.t.ns();
  }
  const auto& c = (*imu)->counters();
  EXPECT_EQ(c.unanchored_batches, 0u);
  EXPECT_EQ(c.anchor_rejects, 0u);
  EXPECT_EQ(c.gyro_frames, samples.size());
  EXPECT_GT(c.anchored_batches, 2 * samples.size() / 8 - 5);  // gyro + most accel batches
  // The last read returned at its edge (a max-speed clock stops there): the
  // newest sample is the watermark frame, stamped with the edge time itself.
  EXPECT_EQ(samples.back().t.ns(), rig.clock.now());
}

TEST(Bmi088Timestamps, GivenEveryGyroRowAndAccelOdrThenSamplesAreEvenAndFaultFree) {
  struct GyroRow {
    double odr_hz;
    double bw_hz;
  };
  const std::array<GyroRow, 8> rows{{{2000, 532},
                                     {2000, 230},
                                     {1000, 116},
                                     {400, 47},
                                     {200, 23},
                                     {100, 12},
                                     {200, 64},
                                     {100, 32}}};
  for (const GyroRow& row : rows) {
    for (const double acc_hz : {12.5, 100.0, 400.0, 1600.0}) {
      Bmi088Config c;
      c.gyro_odr_hz = row.odr_hz;
      c.gyro_bandwidth_hz = row.bw_hz;
      c.accel_odr_hz = acc_hz;
      c.gyro_watermark_frames = 4;
      if (!validate(c).ok())
        continue;  // e.g. 1600 Hz accel for a 100 Hz gyro batch: rejected (tested above)
      Rig rig;
      auto imu = rig.probe(c);
      ASSERT_TRUE(imu.ok()) << imu.error().message();
      // At least two accel periods: accel values are NaN before the first accel frame.
      const auto want =
          std::max<std::size_t>(120, static_cast<std::size_t>(2 * row.odr_hz / acc_hz) + 16);
      const auto samples = testing::read_samples(**imu, rig, want);
      ASSERT_GE(samples.size(), want) << row.odr_hz << " " << acc_hz;
      const auto period = static_cast<std::int64_t>(std::llround(1e9 / row.odr_hz));
      for (std::size_t i = 1; i < samples.size(); ++i)
        ASSERT_EQ(samples[i].t.ns() - samples[i - 1].t.ns(), period)
            << row.odr_hz << " Hz gyro, " << acc_hz << " Hz accel, sample " << i;
      const auto& k = (*imu)->counters();
      EXPECT_EQ(k.faulty_reads, 0u) << row.odr_hz << " " << acc_hz;
      EXPECT_EQ(k.anchor_rejects, 0u) << row.odr_hz << " " << acc_hz;
      // Accel values exist from the first accel frame on and are near the truth.
      EXPECT_NEAR(samples.back().accel_m_s2[2], 9.7, 0.2) << row.odr_hz << " " << acc_hz;
    }
  }
}

TEST(Bmi088Timestamps, GivenAWatermarkOfOneFrameThenEveryReadIsOneSampleStampedWithItsEdge) {
  Rig rig;
  Bmi088Config c;
  c.gyro_watermark_frames = 1;  // the FIFO interrupt acts as a data-ready line
  auto imu = rig.probe(c);
  ASSERT_TRUE(imu.ok());
  std::int64_t last = 0;
  for (int i = 0; i < 200; ++i) {
    auto n = (*imu)->read(rig.out, testing::kTimeoutNs);
    ASSERT_TRUE(n.ok());
    ASSERT_EQ(*n, 1u);
    EXPECT_EQ(rig.out[0].t.ns(), rig.clock.now());  // the edge time: the read returned there
    if (i > 0) {
      EXPECT_EQ(rig.out[0].t.ns() - last, 2'500'000);
    }
    last = rig.out[0].t.ns();
  }
  EXPECT_EQ((*imu)->counters().faulty_reads, 0u);
}

TEST(Bmi088Replay, GivenTheSameScenarioTwiceThenTheSamplesAreBitIdentical) {
  const auto run = [] {
    Rig rig;
    auto imu = rig.probe();
    EXPECT_TRUE(imu.ok());
    return testing::read_samples(**imu, rig, 800);
  };
  const auto a = run();
  const auto b = run();
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    ASSERT_EQ(a[i].t.ns(), b[i].t.ns());
    ASSERT_EQ(std::memcmp(a[i].accel_m_s2.data(), b[i].accel_m_s2.data(), 24), 0) << i;
    ASSERT_EQ(std::memcmp(a[i].gyro_rad_s.data(), b[i].gyro_rad_s.data(), 24), 0) << i;
  }
}

TEST(Bmi088Timestamps, GivenAFastAccelerometerThenItsSamplesAreInterpolatedToGyroTimes) {
  // A ramp in x of 20 m/s^2 per second (14 LSB per accel period at +-3 g); the
  // accelerometer at 1600 Hz, the gyro at 400 Hz: accel values interpolated to
  // the gyro times follow the ramp. Two samples quantised to +-0.5 LSB combined
  // with a weight in [0, 1] (or extrapolated by less than one period) stay
  // within 1.5 LSB; a time stamp one accel period off would be 14 LSB off.
  constexpr double kSlope = 20.0;
  const auto ramp = [](std::int64_t t_ns) {
    sim::ImuTruth t;
    t.specific_force_m_s2 = {kSlope * static_cast<double>(t_ns - testing::kStartNs) * 1e-9 - 8.0,
                             0.3, 9.8};
    t.angular_rate_rad_s = {0.1, 0.2, 0.3};
    return t;
  };
  Rig rig(ramp, sim::SimBmi088Config{.accel_noise_m_s2 = 0.0, .gyro_noise_rad_s = 0.002});
  Bmi088Config c;
  c.accel_odr_hz = 1600;
  c.accel_range = AccelRange::k3g;
  c.stuck_sample_limit = 0;
  auto imu = rig.probe(c);
  ASSERT_TRUE(imu.ok());
  const auto samples = testing::read_samples(**imu, rig, 200);
  ASSERT_GE(samples.size(), 200u);
  const double lsb = accel_m_s2_per_lsb(AccelRange::k3g);
  for (std::size_t i = 8; i < samples.size(); ++i) {
    const double expected =
        kSlope * static_cast<double>(samples[i].t.ns() - testing::kStartNs) * 1e-9 - 8.0;
    EXPECT_NEAR(samples[i].accel_m_s2[0], expected, 1.5 * lsb) << "sample " << i;
  }
}

TEST(Bmi088Temperature, GivenADieTemperatureThenSamplesCarryItInQuarterKelvinSteps) {
  Rig rig;
  auto imu = rig.probe();
  ASSERT_TRUE(imu.ok());
  const auto samples = testing::read_samples(**imu, rig, 16);
  ASSERT_FALSE(samples.empty());
  EXPECT_FLOAT_EQ(samples.back().temperature_c, 31.5F);  // 0.125 K/LSB: exact
  EXPECT_GE((*imu)->counters().temperature_reads, 1u);
}

TEST(Bmi088Fifo, GivenSteadyReadsThenEveryBurstEndsWithASensortimeFrame) {
  Rig rig;
  auto imu = rig.probe();
  ASSERT_TRUE(imu.ok());
  (void)testing::read_samples(**imu, rig, 80);
  const auto& c = (*imu)->counters();
  EXPECT_EQ(c.sensortime_frames, c.reads);
  EXPECT_EQ(c.skip_frames, 0u);
  EXPECT_EQ(c.truncated_frames, 0u);
  EXPECT_GT((*imu)->last_sensortime(), 0u);
  // 400 Hz on both dies: as many accel frames as gyro frames (within a batch).
  EXPECT_NEAR(static_cast<double>(c.accel_frames), static_cast<double>(c.gyro_frames), 8.0);
}

TEST(Bmi088Memory, GivenARunningDriverThenSteadyStateReadsAllocateNothing) {
  ASSERT_TRUE(alloc::hook_installed());
  Rig rig;
  auto imu = rig.probe();
  ASSERT_TRUE(imu.ok());
  (void)testing::read_samples(**imu, rig, 100);  // warm up (temperature, verification)
  std::uint64_t allocations = 0;
  std::size_t samples = 0;
  for (int i = 0; i < 500; ++i) {
    const alloc::Mark mark;
    auto n = (*imu)->read(rig.out, testing::kTimeoutNs);
    allocations += mark.thread_allocations();
    ASSERT_TRUE(n.ok());
    samples += *n;
  }
  EXPECT_EQ(allocations, 0u);
  EXPECT_EQ(samples, 500u * 8u);
  EXPECT_EQ((*imu)->counters().faulty_reads, 0u);
  EXPECT_GT((*imu)->counters().verify_reads, 22u + 22u + 5u);  // periodic read-back ran
}

}  // namespace
}  // namespace gici::bmi088
