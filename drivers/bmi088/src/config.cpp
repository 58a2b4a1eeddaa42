#include "gici/bmi088/config.hpp"

#include <cmath>
#include <limits>
#include <numbers>

#include "gici/bmi088/registers.hpp"

namespace gici::bmi088 {
namespace {

constexpr double kStandardGravity = 9.80665;  // the g of the data sheet's mg

struct AccOdr {
  double hz;
  std::uint8_t code;
  std::int64_t period_ns;
};
constexpr std::array<AccOdr, 8> kAccOdrs{{{12.5, 0x05, 80'000'000},
                                          {25.0, 0x06, 40'000'000},
                                          {50.0, 0x07, 20'000'000},
                                          {100.0, 0x08, 10'000'000},
                                          {200.0, 0x09, 5'000'000},
                                          {400.0, 0x0A, 2'500'000},
                                          {800.0, 0x0B, 1'250'000},
                                          {1600.0, 0x0C, 625'000}}};

struct GyroOdrBw {
  double odr_hz;
  double bw_hz;
  std::uint8_t code;
  std::int64_t period_ns;
};
constexpr std::array<GyroOdrBw, 8> kGyroOdrBw{{{2000.0, 532.0, 0x00, 500'000},
                                               {2000.0, 230.0, 0x01, 500'000},
                                               {1000.0, 116.0, 0x02, 1'000'000},
                                               {400.0, 47.0, 0x03, 2'500'000},
                                               {200.0, 23.0, 0x04, 5'000'000},
                                               {100.0, 12.0, 0x05, 10'000'000},
                                               {200.0, 64.0, 0x06, 5'000'000},
                                               {100.0, 32.0, 0x07, 10'000'000}}};

bool same(double a, double b) {
  return std::fabs(a - b) <= 1e-9 * std::max(1.0, std::fabs(b));
}

// Most gyro frames per batch: a batch must leave room in the 100-frame FIFO
// for the frames that arrive while it is read and for a late reader.
constexpr std::uint32_t kMaxGyroWatermarkFrames = 80;

}  // namespace

double accel_m_s2_per_lsb(AccelRange range) noexcept {
  const double full_scale_g = 1.5 * std::ldexp(1.0, static_cast<int>(range) + 1);
  return full_scale_g * kStandardGravity / 32768.0;
}

double gyro_rad_s_per_lsb(GyroRange range) noexcept {
  const double lsb_per_dps = 16.384 * std::ldexp(1.0, static_cast<int>(range));
  return (std::numbers::pi / 180.0) / lsb_per_dps;
}

float temperature_c(std::uint8_t msb, std::uint8_t lsb) noexcept {
  if (msb == 0x80 && (lsb & 0xE0u) == 0)
    return std::numeric_limits<float>::quiet_NaN();
  int raw = static_cast<int>(msb) * 8 + static_cast<int>(lsb >> 5);
  if (raw > 1023)
    raw -= 2048;
  return static_cast<float>(raw * kTempLsbC + kTempOffsetC);
}

Result<RegisterValues> validate(const Bmi088Config& c) {
  RegisterValues v;
  const AccOdr* acc = nullptr;
  for (const AccOdr& o : kAccOdrs)
    if (same(c.accel_odr_hz, o.hz))
      acc = &o;
  if (acc == nullptr) {
    return make_error(Errc::kInvalidArgument,
                      "bmi088: accel ODR {} Hz is not one of 12.5, 25, 50, 100, 200, 400, 800, "
                      "1600 Hz",
                      c.accel_odr_hz);
  }
  const auto filter = static_cast<std::uint8_t>(c.accel_filter);
  if (filter < 0x08 || filter > 0x0A) {
    return make_error(Errc::kInvalidArgument,
                      "bmi088: accel filter code 0x{:x} is not OSR4, OSR2 or normal", filter);
  }
  if (static_cast<std::uint8_t>(c.accel_range) > 3) {
    return make_error(Errc::kInvalidArgument, "bmi088: accel range code {} is not 0..3 (3..24 g)",
                      static_cast<unsigned>(c.accel_range));
  }
  if (static_cast<std::uint8_t>(c.gyro_range) > 4) {
    return make_error(Errc::kInvalidArgument,
                      "bmi088: gyro range code {} is not 0..4 (2000..125 deg/s)",
                      static_cast<unsigned>(c.gyro_range));
  }
  const GyroOdrBw* gyro = nullptr;
  for (const GyroOdrBw& g : kGyroOdrBw)
    if (same(c.gyro_odr_hz, g.odr_hz) && same(c.gyro_bandwidth_hz, g.bw_hz))
      gyro = &g;
  if (gyro == nullptr) {
    return make_error(Errc::kInvalidArgument,
                      "bmi088: gyro ODR {} Hz with bandwidth {} Hz is not a GYRO_BANDWIDTH "
                      "setting (2000/532, 2000/230, 1000/116, 400/47, 200/23, 200/64, 100/12, "
                      "100/32)",
                      c.gyro_odr_hz, c.gyro_bandwidth_hz);
  }
  if (c.gyro_watermark_frames < 1 || c.gyro_watermark_frames > kMaxGyroWatermarkFrames) {
    return make_error(Errc::kInvalidArgument, "bmi088: gyro watermark {} frames is not 1..{}",
                      c.gyro_watermark_frames, kMaxGyroWatermarkFrames);
  }
  // Accelerometer frames arriving during one gyro batch; the accelerometer
  // watermark is half of them so that it is crossed once per batch.
  const double acc_per_batch =
      static_cast<double>(c.gyro_watermark_frames) * acc->hz / gyro->odr_hz;
  const std::size_t acc_fifo_frames = kAccFifoBytes / kAccFrameBytes;
  if (acc_per_batch * 2.0 > static_cast<double>(acc_fifo_frames)) {
    return make_error(Errc::kInvalidArgument,
                      "bmi088: {} accel frames arrive per gyro batch of {} frames; the accel FIFO "
                      "holds {} (lower the gyro watermark or the accel ODR)",
                      acc_per_batch, c.gyro_watermark_frames, acc_fifo_frames);
  }
  if (c.max_consecutive_faults < 1) {
    return make_error(Errc::kInvalidArgument, "bmi088: max_consecutive_faults must be >= 1");
  }
  if (c.verify_period_ns <= 0 || c.reset_backoff_ns <= 0 || c.temperature_period_ns <= 0) {
    return make_error(Errc::kInvalidArgument,
                      "bmi088: verify, backoff and temperature periods must be positive");
  }
  if (!(c.anchor_tolerance_periods > 0.0 && c.anchor_tolerance_periods < 1.0)) {
    return make_error(Errc::kInvalidArgument,
                      "bmi088: anchor tolerance {} periods is not in (0, 1)",
                      c.anchor_tolerance_periods);
  }
  v.acc_conf = static_cast<std::uint8_t>((filter << 4) | acc->code);
  v.acc_range = static_cast<std::uint8_t>(c.accel_range);
  v.acc_watermark_frames =
      std::max<std::uint32_t>(1, static_cast<std::uint32_t>(acc_per_batch / 2.0));
  v.acc_fifo_watermark_bytes = static_cast<std::uint16_t>(v.acc_watermark_frames * kAccFrameBytes);
  v.gyro_range = static_cast<std::uint8_t>(c.gyro_range);
  v.gyro_bandwidth = gyro->code;
  v.accel_period_ns = acc->period_ns;
  v.gyro_period_ns = gyro->period_ns;
  v.accel_m_s2_per_lsb = accel_m_s2_per_lsb(c.accel_range);
  v.gyro_rad_s_per_lsb = gyro_rad_s_per_lsb(c.gyro_range);
  return v;
}

}  // namespace gici::bmi088
