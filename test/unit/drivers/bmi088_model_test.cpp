// The BMI088 register model on its own, byte by byte over the simulated bus:
// boot times, the accelerometer's I2C -> SPI switch and dummy byte, reset
// values, power gating, scaling of the data registers, the FIFOs (overflow,
// skip and sensortime frames), interrupt edges and temperature.
#include <gtest/gtest.h>

#include <array>

#include "gici/sim/sim_bmi088.hpp"
#include "gici/sim/sim_clock.hpp"
#include "gici/sim/sim_spi.hpp"

namespace gici::sim {
namespace {

constexpr std::int64_t kMs = 1'000'000;

struct Bench {
  explicit Bench(ImuTruth truth = {})
      : clock(ClockMode::kStepped, 0),
        model(clock, [truth](std::int64_t) { return truth; }),
        accel("imu_accel", model.accel_model()),
        gyro("imu_gyro", model.gyro_model()) {}
  std::uint8_t acc(std::uint8_t reg) {
    auto v = accel.read_register(reg, 1);
    EXPECT_TRUE(v.ok());
    return v.ok() ? *v : 0;
  }
  std::uint8_t gyr(std::uint8_t reg) {
    auto v = gyro.read_register(reg, 0);
    EXPECT_TRUE(v.ok());
    return v.ok() ? *v : 0;
  }
  void advance_ms(std::int64_t ms) { ASSERT_TRUE(clock.advance_by(ms * kMs).ok()); }
  // Boots both dies and switches the accelerometer to SPI.
  void boot() {
    advance_ms(30);
    (void)acc(0x00);
  }
  void accel_on() {
    ASSERT_TRUE(accel.write_register(0x7C, 0x00).ok());
    ASSERT_TRUE(accel.write_register(0x7D, 0x04).ok());
  }
  SimClock clock;
  SimBmi088 model;
  SimSpi accel;
  SimSpi gyro;
};

TEST(SimBmi088, GivenPowerUpThenDiesAnswerOnlyAfterBootAndTheAccelNeedsARisingCsEdge) {
  Bench b;
  EXPECT_EQ(b.acc(0x00), 0xFF);  // accel boot (1 ms) not over
  EXPECT_EQ(b.gyr(0x00), 0xFF);  // gyro boot (30 ms) not over
  b.advance_ms(2);
  EXPECT_EQ(b.acc(0x00), 0xFF);  // still in I2C mode: this transfer switches it
  EXPECT_TRUE(b.model.accel_in_spi_mode());
  EXPECT_EQ(b.acc(0x00), 0x1E);
  EXPECT_EQ(b.gyr(0x00), 0xFF);
  b.advance_ms(28);
  EXPECT_EQ(b.gyr(0x00), 0x0F);
  // Without the dummy byte the accelerometer's first answer byte is the filler.
  std::array<std::uint8_t, 2> raw{};
  ASSERT_TRUE(b.accel.read_registers(0x00, raw, 0).ok());
  EXPECT_EQ(raw[0], 0xFF);
  EXPECT_EQ(raw[1], 0x1E);
}

TEST(SimBmi088, GivenResetThenRegistersHoldTheDatasheetResetValues) {
  Bench b;
  b.boot();
  EXPECT_EQ(b.acc(0x40), 0xA8);  // ACC_CONF: normal filter, 100 Hz
  EXPECT_EQ(b.acc(0x41), 0x01);  // ACC_RANGE: +-6 g
  EXPECT_EQ(b.acc(0x7C), 0x03);  // ACC_PWR_CONF: suspend
  EXPECT_EQ(b.acc(0x7D), 0x00);  // ACC_PWR_CTRL: off
  EXPECT_EQ(b.acc(0x47), 0x02);  // FIFO_WTM_1
  EXPECT_EQ(b.acc(0x48), 0x02);  // FIFO_CONFIG_0
  EXPECT_EQ(b.acc(0x49), 0x10);  // FIFO_CONFIG_1
  EXPECT_EQ(b.gyr(0x0F), 0x00);  // GYRO_RANGE: 2000 deg/s
  EXPECT_EQ(b.gyr(0x10), 0x80);  // GYRO_BANDWIDTH: 2000 Hz / 532 Hz, bit 7 set
  EXPECT_EQ(b.gyr(0x11), 0x00);  // GYRO_LPM1: normal
  EXPECT_EQ(b.gyr(0x16), 0x0F);  // INT3_INT4_IO_CONF
  // A soft reset restores them and sends the accelerometer back to I2C mode.
  ASSERT_TRUE(b.accel.write_register(0x41, 0x03).ok());
  ASSERT_TRUE(b.accel.write_register(0x7E, 0xB6).ok());
  EXPECT_FALSE(b.model.accel_in_spi_mode());
  b.advance_ms(1);
  EXPECT_EQ(b.acc(0x41), 0xFF);  // the switching transfer
  EXPECT_EQ(b.acc(0x41), 0x01);
  // An invalid ACC_CONF (ODR code 0x3) sets error_code 1 in ACC_ERR_REG.
  ASSERT_TRUE(b.accel.write_register(0x40, 0xA3).ok());
  EXPECT_EQ(b.acc(0x02), 0x04);
}

TEST(SimBmi088, GivenTheAccelIsOffThenNoDataUntilPwrCtrlIsFour) {
  ImuTruth truth;
  truth.specific_force_m_s2 = {0.0, 0.0, 9.80665};
  truth.angular_rate_rad_s = {1.0, 0.0, -0.5};
  Bench b(truth);
  b.boot();
  b.advance_ms(100);
  EXPECT_EQ(b.model.samples_produced(Bmi088Die::kAccel), 0u);
  EXPECT_GT(b.model.samples_produced(Bmi088Die::kGyro), 100u);  // gyro runs from boot at 2 kHz
  ASSERT_TRUE(b.accel.write_register(0x7C, 0x00).ok());
  b.advance_ms(50);
  EXPECT_EQ(b.model.samples_produced(Bmi088Die::kAccel), 0u);  // active but not enabled
  ASSERT_TRUE(b.accel.write_register(0x7D, 0x04).ok());
  b.advance_ms(100);
  EXPECT_EQ(b.model.samples_produced(Bmi088Die::kAccel), 10u);  // 100 Hz
  // 1 g at +-6 g: 32768 / 6 = 5461 LSB.
  std::array<std::uint8_t, 6> a{};
  ASSERT_TRUE(b.accel.read_registers(0x12, a, 1).ok());
  EXPECT_EQ(static_cast<std::int16_t>(a[4] | (a[5] << 8)), 5461);
  EXPECT_EQ(static_cast<std::int16_t>(a[0] | (a[1] << 8)), 0);
  // 1 rad/s = 57.296 deg/s at 16.384 LSB/(deg/s) = 939 LSB; -0.5 rad/s = -469.
  std::array<std::uint8_t, 6> g{};
  ASSERT_TRUE(b.gyro.read_registers(0x02, g, 0).ok());
  EXPECT_EQ(static_cast<std::int16_t>(g[0] | (g[1] << 8)), 939);
  EXPECT_EQ(static_cast<std::int16_t>(g[4] | (g[5] << 8)), -469);
}

TEST(SimBmi088, GivenAStreamFifoThatOverflowsThenASkipFrameLeadsAndASensortimeFrameEnds) {
  Bench b;
  b.boot();
  b.accel_on();
  ASSERT_TRUE(b.accel.write_register(0x48, 0x03).ok());  // stream mode
  ASSERT_TRUE(b.accel.write_register(0x49, 0x50).ok());  // accel into the FIFO
  b.advance_ms(2000);                                    // 200 frames at 100 Hz > 146
  std::array<std::uint8_t, 2> len{};
  ASSERT_TRUE(b.accel.read_registers(0x24, len, 1).ok());
  const std::size_t fill = len[0] | (len[1] << 8);
  EXPECT_EQ(fill, 146u * 7u + 2u);  // whole frames that fit 1024 bytes, plus the skip frame
  std::vector<std::uint8_t> burst(fill + 6);
  ASSERT_TRUE(b.accel.read_registers(0x26, burst, 1).ok());
  EXPECT_EQ(burst[0], 0x40);
  EXPECT_EQ(burst[1], 54);  // 200 - 146 frames lost
  EXPECT_EQ(burst[2], 0x84);
  EXPECT_EQ(burst[fill], 0x44);  // sensortime after the last frame
  EXPECT_EQ(burst[fill + 4], 0x80);
  EXPECT_EQ(b.model.accel_fifo_bytes(), 0u);
  EXPECT_EQ(b.model.frames_lost(Bmi088Die::kAccel), 54u);
}

TEST(SimBmi088, GivenTheGyroFifoThenFramesAreCountedOverrunFlaggedAndAWriteClearsIt) {
  Bench b;
  b.boot();
  ASSERT_TRUE(b.gyro.write_register(0x10, 0x05).ok());  // 100 Hz
  ASSERT_TRUE(b.gyro.write_register(0x3E, 0x80).ok());  // stream mode
  b.advance_ms(500);
  EXPECT_EQ(b.gyr(0x0E), 50);
  b.advance_ms(600);
  EXPECT_EQ(b.gyr(0x0E), 0x80 | 100);  // full, overrun
  std::array<std::uint8_t, 12> two{};
  ASSERT_TRUE(b.gyro.read_registers(0x3F, two, 0).ok());
  EXPECT_EQ(b.gyr(0x0E), 98);  // two frames taken, overrun cleared by the read
  ASSERT_TRUE(b.gyro.write_register(0x3E, 0x80).ok());
  EXPECT_EQ(b.gyr(0x0E), 0);
}

TEST(SimBmi088, GivenAWatermarkThenTheInterruptEdgeIsStampedWithTheSampleTime) {
  Bench b;
  b.boot();
  const std::int64_t t0 = b.clock.now();
  ASSERT_TRUE(b.gyro.write_register(0x10, 0x03).ok());  // 400 Hz: the grid restarts at t0
  ASSERT_TRUE(b.gyro.write_register(0x15, 0x40).ok());  // FIFO interrupt
  ASSERT_TRUE(b.gyro.write_register(0x16, 0x01).ok());  // INT3 active high
  ASSERT_TRUE(b.gyro.write_register(0x18, 0x04).ok());  // INT3: FIFO
  ASSERT_TRUE(b.gyro.write_register(0x1E, 0x88).ok());  // watermark interrupt on
  ASSERT_TRUE(b.gyro.write_register(0x3D, 5).ok());     // 5 frames
  ASSERT_TRUE(b.gyro.write_register(0x3E, 0x80).ok());
  b.advance_ms(20);
  auto edge = b.model.gyro_int3().wait_edge(0);
  ASSERT_TRUE(edge.ok());
  EXPECT_EQ(edge->t_ns, t0 + 5 * 2'500'000);  // the fifth frame's sample time
  EXPECT_EQ(edge->sequence, 1u);
  EXPECT_FALSE(b.model.gyro_int3().wait_edge(0).ok());  // level stays above: no new edge
}

TEST(SimBmi088, GivenADieTemperatureThenTheRegistersCarryItAtAQuarterKelvin) {
  ImuTruth truth;
  truth.temperature_c = -12.375;
  Bench b(truth);
  b.boot();
  EXPECT_EQ(b.acc(0x22), 0x80);  // invalid while the accelerometer is off
  b.accel_on();
  std::array<std::uint8_t, 2> t{};
  ASSERT_TRUE(b.accel.read_registers(0x22, t, 1).ok());
  // (-12.375 - 23) / 0.125 = -283 -> 11-bit 0x6E5: MSB 0xDC, LSB 0xA0.
  EXPECT_EQ(t[0], 0xDC);
  EXPECT_EQ(t[1], 0xA0);
}

TEST(SimBmi088, GivenInjectedFaultsThenTheBusShowsThem) {
  Bench b;
  b.boot();
  b.model.set_chip_id(Bmi088Die::kGyro, 0x42);
  EXPECT_EQ(b.gyr(0x00), 0x42);
  b.model.restore_chip_id(Bmi088Die::kGyro);
  b.model.fail_transfers(Bmi088Die::kAccel, 1);
  auto lost = b.accel.read_register(0x00, 1);
  ASSERT_FALSE(lost.ok());
  EXPECT_EQ(lost.error().code(), Errc::kIo);
  EXPECT_EQ(b.acc(0x00), 0x1E);
  b.model.corrupt_transfers(Bmi088Die::kAccel, 1, 0xFF);
  EXPECT_EQ(b.acc(0x00), 0xE1);
  b.model.set_answering(Bmi088Die::kGyro, false);
  EXPECT_EQ(b.gyr(0x00), 0xFF);
}

}  // namespace
}  // namespace gici::sim
