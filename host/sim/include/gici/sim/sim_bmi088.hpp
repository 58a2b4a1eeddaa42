// Register-level model of the Bosch BMI088 (accelerometer and gyroscope dies)
// behind two SimSpi chip-selects, driven by the SimClock.
//
// What is modelled (facts from the BMI088 data sheet BST-BMI088-DS001; the
// register table is in drivers/bmi088/include/gici/bmi088/registers.hpp):
//  - chip ids 0x1E / 0x0F, reset values of the configuration registers, soft
//    reset (0xB6) with boot times 1 ms (accel) / 30 ms (gyro) during which the
//    die does not answer (every byte reads 0xFF, writes are lost);
//  - the accelerometer starts in I2C mode: the first transfer after power-up
//    or soft reset is not understood and switches it to SPI; its reads answer
//    one dummy byte before the data;
//  - power: the accelerometer produces data only with ACC_PWR_CTRL = 0x04 and
//    ACC_PWR_CONF = 0x00; the gyroscope with GYRO_LPM1 = 0x00;
//  - ACC_CONF / ACC_RANGE / GYRO_BANDWIDTH / GYRO_RANGE set the sample period
//    and scale; samples happen on a grid of the ODR period started when the
//    die became active or its ODR was written; data registers hold the newest
//    sample, rounded to the LSB and clamped to the int16 range (saturation);
//    an invalid ACC_CONF sets ACC_ERR_REG error_code 1;
//  - accelerometer FIFO (1024 bytes, header mode): 7-byte acceleration frames,
//    a FIFO input config frame (0x48, payload 0x01) when ACC_CONF / ACC_RANGE
//    is written while the FIFO records, on overflow in stream mode the oldest
//    frames are dropped (stop-at-full mode: the newest) and a skip frame (0x40,
//    count up to 255) leads the next read; a read past the stored frames gets
//    a sensortime frame (0x44) and then 0x80 bytes; FIFO_LENGTH counts the
//    stored bytes (plus a pending skip frame); 0xB0 to ACC_SOFTRESET flushes;
//  - gyroscope FIFO (100 six-byte frames, FIFO or stream mode by FIFO_CONFIG_1,
//    a write to which clears it), FIFO_STATUS frame count and overrun flag;
//  - interrupt lines: accel INT1 (INT1_IO_CTRL int1_out, map fwm/drdy) and
//    gyro INT3 (INT3_INT4_IO_MAP fifo/drdy with GYRO_INT_CTRL enables, FIFO
//    watermark via FIFO_WM_ENABLE 0x88): an edge at the sample time when the
//    FIFO fill reaches the watermark, or at every sample for data ready;
//  - temperature registers (0.125 K/LSB, +23 degC) updated every 1.28 s;
//    sensor time (39.0625 us counter since power-up).
// Left out: FIFO downsampling, interrupt tags in frames, self test, I2C,
// INT2/INT4, data synchronisation, the filter's group delay and noise shape
// (white noise of a configured standard deviation is added when asked).
//
// Faults to inject: a wrong chip id, a stuck axis, transfers that fail on the
// bus, corrupted answer bytes, a die that does not answer, a register upset.
// Saturation and FIFO overflow happen by themselves (large input, late reads).
//
// The dies' SpiRegisterModels and interrupt lines refer to this object: keep
// it alive while they are in use. Thread-safe (one lock for both dies); no
// allocation per transfer or sample.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <random>
#include <vector>

#include "gici/sim/sim_clock.hpp"
#include "gici/sim/sim_gpio.hpp"
#include "gici/sim/sim_spi.hpp"

namespace gici::sim {

// What the IMU experiences at a board time (body frame of the BMI088).
struct ImuTruth {
  std::array<double, 3> specific_force_m_s2{0.0, 0.0, 9.80665};
  std::array<double, 3> angular_rate_rad_s{0.0, 0.0, 0.0};
  double temperature_c = 25.0;
};
using ImuTruthSource = std::function<ImuTruth(std::int64_t t_ns)>;

struct SimBmi088Config {
  double accel_noise_m_s2 = 0.0;  // white noise, standard deviation per sample
  double gyro_noise_rad_s = 0.0;
  std::uint64_t seed = 1;
};

enum class Bmi088Die : std::uint8_t { kAccel = 0, kGyro = 1 };

struct SimRegisterWrite {
  Bmi088Die die = Bmi088Die::kAccel;
  std::uint8_t reg = 0;
  std::uint8_t value = 0;
  std::int64_t t_ns = 0;
};

class SimBmi088 {
 public:
  SimBmi088(SimClock& clock, ImuTruthSource truth, const SimBmi088Config& config = {});
  ~SimBmi088();
  SimBmi088(const SimBmi088&) = delete;
  SimBmi088& operator=(const SimBmi088&) = delete;

  [[nodiscard]] std::shared_ptr<SpiRegisterModel> accel_model() const;
  [[nodiscard]] std::shared_ptr<SpiRegisterModel> gyro_model() const;
  [[nodiscard]] SimInterruptLine& accel_int1() noexcept { return *accel_int1_; }
  [[nodiscard]] SimInterruptLine& gyro_int3() noexcept { return *gyro_int3_; }

  // Replaces the truth source (between runs; not while a transfer is running).
  void set_truth(ImuTruthSource truth);

  // Fault injection.
  void set_chip_id(Bmi088Die die, std::uint8_t chip_id);  // what CHIP_ID answers
  void restore_chip_id(Bmi088Die die);
  void set_stuck_axis(Bmi088Die die, int axis);  // 0..2 holds that axis; -1 releases
  // Holds `axis` (0..2) at its last value for the samples taken in [begin_ns,
  // end_ns) of board time, released after (one window per die; set up before use).
  void set_stuck_axis_window(Bmi088Die die, int axis, std::int64_t begin_ns, std::int64_t end_ns);
  void fail_transfers(Bmi088Die die, std::uint32_t count);  // next transfers: Errc::kIo
  void corrupt_transfers(Bmi088Die die, std::uint32_t count, std::uint8_t xor_mask);
  void set_answering(Bmi088Die die, bool answering);  // false: MISO reads 0xFF, writes lost
  void poke(Bmi088Die die, std::uint8_t reg, std::uint8_t value);  // upset, no side effects
  // Power-on reset of both dies at now.
  void power_cycle();

  // Introspection for tests.
  [[nodiscard]] std::uint8_t peek(Bmi088Die die, std::uint8_t reg);
  [[nodiscard]] std::size_t accel_fifo_bytes();
  [[nodiscard]] std::size_t gyro_fifo_frames();
  [[nodiscard]] std::uint64_t samples_produced(Bmi088Die die);
  [[nodiscard]] std::uint64_t frames_lost(Bmi088Die die);  // FIFO overflow losses
  [[nodiscard]] std::uint64_t soft_resets(Bmi088Die die);
  [[nodiscard]] bool accel_in_spi_mode();
  // The register writes the dies accepted, oldest first (the last 1024).
  [[nodiscard]] std::vector<SimRegisterWrite> writes();
  void clear_writes();

 private:
  class DieModel;
  struct DieState;

  Status on_transfer(Bmi088Die die, std::span<const std::uint8_t> tx, std::span<std::uint8_t> rx);
  // Brings both dies to now_ns; returns the next sample time of `die` (or
  // kWaitForever when it is not sampling).
  std::int64_t catch_up(Bmi088Die die, std::int64_t now_ns);
  void catch_up_locked(std::int64_t now_ns);
  void reset_die_locked(DieState& d, std::int64_t now_ns);
  void sample_accel_locked(std::int64_t t_ns);
  void sample_gyro_locked(std::int64_t t_ns);
  void write_locked(DieState& d, std::uint8_t reg, std::uint8_t value, std::int64_t now_ns);
  std::uint8_t read_locked(DieState& d, std::uint8_t reg, std::int64_t now_ns);
  std::uint8_t next_fifo_byte_locked(DieState& d, std::int64_t now_ns);
  void finish_fifo_read_locked(DieState& d);
  void push_accel_frame_locked(const std::uint8_t* frame, std::size_t size, std::int64_t t_ns);
  void regrid_locked(DieState& d, std::int64_t now_ns);
  [[nodiscard]] bool sampling_locked(const DieState& d) const;
  [[nodiscard]] std::int64_t period_locked(const DieState& d) const;

  SimClock& clock_;
  ImuTruthSource truth_;
  const SimBmi088Config config_;
  std::mutex mutex_;
  std::unique_ptr<DieState> acc_;
  std::unique_ptr<DieState> gyro_;
  std::shared_ptr<DieModel> acc_model_;
  std::shared_ptr<DieModel> gyro_model_;
  std::unique_ptr<SimInterruptLine> accel_int1_;
  std::unique_ptr<SimInterruptLine> gyro_int3_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
  std::array<SimRegisterWrite, 1024> write_log_{};
  std::size_t write_count_ = 0;
};

}  // namespace gici::sim
