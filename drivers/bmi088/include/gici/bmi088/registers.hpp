// Bosch BMI088 register map, as far as this driver uses it.
//
// Source: BMI088 data sheet BST-BMI088-DS001 (rev. 1.x), section numbers in
// the table; FIFO frame formats from section 4.9 of the data sheet and the
// BMI08x FIFO application note BST-MIS-AN005.
//
// Accelerometer die (own chip-select; SPI reads return one dummy byte first;
// the die starts in I2C mode and switches to SPI on the first rising CSB1
// edge, so the first transfer after power-up or soft reset is a dummy read):
//
//   addr  name               meaning (reset value)                                   DS section
//   0x00  ACC_CHIP_ID        0x1E                                                   5.3.1
//   0x02  ACC_ERR_REG        [0] fatal_err, [4:2] error_code (1: bad ACC_CONF)      5.3.2
//   0x03  ACC_STATUS         [7] acc_drdy                                           5.3.3
//   0x12  ACC_X_LSB..0x17    x, y, z int16 little endian                            5.3.4
//   0x18  SENSORTIME_0..0x1A 24-bit counter, 39.0625 us per LSB                     5.3.5
//   0x1D  ACC_INT_STAT_1     [7] acc_drdy_int, cleared on read                      5.3.6
//   0x22  TEMP_MSB, 0x23 TEMP_LSB  int11 = MSB*8 + LSB/32, 0.125 K/LSB, +23 degC;
//                            updated every 1.28 s; MSB 0x80 = invalid              5.3.7
//   0x24  FIFO_LENGTH_0/_1   byte count, 14 bits (0x25 [5:0] high bits)             5.3
//   0x26  FIFO_DATA          burst read port (no auto-increment)                    5.3
//   0x40  ACC_CONF           [7:4] acc_bwp 0x8 OSR4 / 0x9 OSR2 / 0xA normal,
//                            [3:0] acc_odr 0x5 12.5 Hz .. 0xC 1600 Hz (0xA8)       5.3
//   0x41  ACC_RANGE          0 +-3 g, 1 +-6 g, 2 +-12 g, 3 +-24 g (0x01)            5.3
//                            mg = raw / 32768 * 1000 * 2^(range+1) * 1.5
//   0x45  FIFO_DOWNS         [6:4] downsampling, [7] must be 1 (0x80)               5.3
//   0x46  FIFO_WTM_0/_1      watermark in bytes, 13 bits (0x0200)                   5.3
//   0x48  FIFO_CONFIG_0      [0] 1 stream / 0 FIFO (stop at full), [1] must be 1    5.3
//   0x49  FIFO_CONFIG_1      [6] acc_en, [4] must be 1, [3] int1 input (0x10)       5.3
//   0x53  INT1_IO_CTRL       [3] int1_out, [2] open drain, [1] active high          5.3
//   0x58  INT1_INT2_MAP_DATA [0] int1_fwm, [1] int1_ffull, [2] int1_drdy            5.3
//   0x7C  ACC_PWR_CONF       0x03 suspend (reset), 0x00 active                      5.3
//   0x7D  ACC_PWR_CTRL       0x00 off (reset), 0x04 on (needed before any data)     5.3
//   0x7E  ACC_SOFTRESET      0xB6 soft reset (wait 1 ms), 0xB0 FIFO flush          5.3
//
// Gyroscope die (own chip-select, no dummy byte, SPI from the start):
//
//   0x00  GYRO_CHIP_ID       0x0F                                                   5.5.1
//   0x02  RATE_X_LSB..0x07   x, y, z int16 little endian                            5.5.2
//   0x0A  GYRO_INT_STAT_1    [7] drdy, [4] fifo interrupt                           5.5.3
//   0x0E  FIFO_STATUS        [7] overrun, [6:0] frame count (6-byte frames)         5.5
//   0x0F  GYRO_RANGE         0 2000, 1 1000, 2 500, 3 250, 4 125 deg/s (0x00);
//                            16.384 LSB per deg/s at 2000, doubling per step        5.5
//   0x10  GYRO_BANDWIDTH     ODR/filter: 0 2000/532, 1 2000/230, 2 1000/116,
//                            3 400/47, 4 200/23, 5 100/12, 6 200/64, 7 100/32 Hz;
//                            bit 7 reads as 1 (0x80)                               5.5
//   0x11  GYRO_LPM1          0x00 normal, 0x80 suspend, 0x20 deep suspend           5.5
//   0x14  GYRO_SOFTRESET     0xB6 soft reset (wait 30 ms)                           5.5
//   0x15  GYRO_INT_CTRL      [7] data-ready interrupt, [6] FIFO interrupt            5.5
//   0x16  INT3_INT4_IO_CONF  [0] int3 active high, [1] int3 open drain (0x0F)       5.5
//   0x18  INT3_INT4_IO_MAP   [0] int3 data ready, [2] int3 FIFO                     5.5
//   0x1E  FIFO_WM_ENABLE     0x88 watermark interrupt on, 0x08 off (0x08)           5.5
//   0x3D  FIFO_CONFIG_0      [6:0] watermark level in frames                        5.5
//   0x3E  FIFO_CONFIG_1      0x40 FIFO mode, 0x80 stream mode; a write clears the
//                            FIFO and its overrun flag                             5.5
//   0x3F  FIFO_DATA          burst read port                                        5.5
//
// Accelerometer FIFO frames (header mode; header [7:6] fh_mode, [5:2] fh_parm,
// [1:0] interrupt tags):
//   0x84..0x87  acceleration frame: 6 bytes x, y, z int16 little endian
//   0x40        skip frame: 1 byte, number of frames lost (FIFO overflow)
//   0x44        sensortime frame: 3 bytes, sensor time when the read passed the
//               last frame (appended on the fly, not stored)
//   0x48        FIFO input config frame: 1 byte, a configuration change took effect
//   0x50        sample drop frame: 1 byte
//   0x80        over-read: no more frames
// The gyroscope FIFO has no headers: 6-byte frames x, y, z.
#pragma once

#include <cstddef>
#include <cstdint>

namespace gici::bmi088 {

enum class AccReg : std::uint8_t {
  kChipId = 0x00,
  kErrReg = 0x02,
  kStatus = 0x03,
  kDataX = 0x12,
  kSensortime0 = 0x18,
  kIntStat1 = 0x1D,
  kTempMsb = 0x22,
  kTempLsb = 0x23,
  kFifoLength0 = 0x24,
  kFifoLength1 = 0x25,
  kFifoData = 0x26,
  kConf = 0x40,
  kRange = 0x41,
  kFifoDowns = 0x45,
  kFifoWtm0 = 0x46,
  kFifoWtm1 = 0x47,
  kFifoConfig0 = 0x48,
  kFifoConfig1 = 0x49,
  kInt1IoCtrl = 0x53,
  kIntMapData = 0x58,
  kPwrConf = 0x7C,
  kPwrCtrl = 0x7D,
  kSoftreset = 0x7E,
};

enum class GyroReg : std::uint8_t {
  kChipId = 0x00,
  kRateX = 0x02,
  kIntStat1 = 0x0A,
  kFifoStatus = 0x0E,
  kRange = 0x0F,
  kBandwidth = 0x10,
  kLpm1 = 0x11,
  kSoftreset = 0x14,
  kIntCtrl = 0x15,
  kInt34IoConf = 0x16,
  kInt34IoMap = 0x18,
  kFifoWmEnable = 0x1E,
  kFifoConfig0 = 0x3D,
  kFifoConfig1 = 0x3E,
  kFifoData = 0x3F,
};

[[nodiscard]] constexpr std::uint8_t reg(AccReg r) noexcept {
  return static_cast<std::uint8_t>(r);
}
[[nodiscard]] constexpr std::uint8_t reg(GyroReg r) noexcept {
  return static_cast<std::uint8_t>(r);
}

inline constexpr std::uint8_t kAccChipId = 0x1E;
inline constexpr std::uint8_t kGyroChipId = 0x0F;
inline constexpr std::uint8_t kSoftResetCommand = 0xB6;
inline constexpr std::uint8_t kAccFifoFlushCommand = 0xB0;
inline constexpr std::uint8_t kAccPwrCtrlOn = 0x04;
inline constexpr std::uint8_t kAccPwrConfActive = 0x00;
inline constexpr std::uint8_t kGyroLpm1Normal = 0x00;
inline constexpr std::uint8_t kGyroFifoModeFifo = 0x40;
inline constexpr std::uint8_t kGyroFifoModeStream = 0x80;
inline constexpr std::uint8_t kGyroFifoOverrunBit = 0x80;
inline constexpr std::uint8_t kGyroFifoCountMask = 0x7F;

// Dummy bytes before the data of an accelerometer read (5.1, SPI protocol).
inline constexpr std::size_t kAccDummyBytes = 1;

// Waits (DS 4.1 power modes, 4.8 soft reset; the waits after a power register
// write are longer than the data sheet's minimum on purpose).
inline constexpr std::int64_t kAccBootNs = 1'000'000;       // after power-up or soft reset
inline constexpr std::int64_t kGyroBootNs = 30'000'000;     // after power-up or soft reset
inline constexpr std::int64_t kAccPowerModeNs = 5'000'000;  // after ACC_PWR_CONF / _CTRL
inline constexpr std::int64_t kAccWriteGapNs = 2'000;       // between two writes (2 us)

// FIFO capacities.
inline constexpr std::size_t kAccFifoBytes = 1024;
inline constexpr std::size_t kGyroFifoFrames = 100;
inline constexpr std::size_t kGyroFrameBytes = 6;
inline constexpr std::size_t kAccFrameBytes = 7;  // header + 6

// Accelerometer FIFO frame headers (interrupt tag bits cleared).
inline constexpr std::uint8_t kFrameAccel = 0x84;
inline constexpr std::uint8_t kFrameSkip = 0x40;
inline constexpr std::uint8_t kFrameSensortime = 0x44;
inline constexpr std::uint8_t kFrameConfigChange = 0x48;
inline constexpr std::uint8_t kFrameDrop = 0x50;
inline constexpr std::uint8_t kFrameOverread = 0x80;

// Sensor time: 24-bit counter of 39.0625 us.
inline constexpr double kSensortimeLsbS = 39.0625e-6;

// Temperature (5.3.7).
inline constexpr double kTempLsbC = 0.125;
inline constexpr double kTempOffsetC = 23.0;

}  // namespace gici::bmi088
