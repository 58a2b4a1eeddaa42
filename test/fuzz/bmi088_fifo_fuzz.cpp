// libFuzzer target: the BMI088 FIFO frame parsers on arbitrary bursts (the
// first byte picks the accelerometer or the gyroscope parser). Seeds:
// bmi088_seeds.py turns the real IMU log of gins-walk into FIFO bursts.
#include <cstddef>
#include <cstdint>
#include <span>

#include "gici/bmi088/fifo.hpp"

namespace {
gici::bmi088::AccelFifoBatch g_accel;
gici::bmi088::GyroFifoBatch g_gyro;
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0)
    return 0;
  const std::uint8_t mode = data[0];
  const std::span<const std::uint8_t> burst(data + 1, size - 1);
  if ((mode & 1) == 0) {
    const gici::Status st = gici::bmi088::parse_accel_fifo(burst, g_accel, "fuzz");
    if (g_accel.bytes_used > burst.size() || g_accel.sample_count > g_accel.samples.size())
      __builtin_trap();
    // Every decoded sample took 7 bytes of what was used.
    if (g_accel.sample_count * gici::bmi088::kAccFrameBytes > g_accel.bytes_used)
      __builtin_trap();
    if (!st.ok() &&
        (g_accel.error_offset >= burst.size() || g_accel.error_offset != g_accel.bytes_used))
      __builtin_trap();
    if (g_accel.truncated_frames > 1 && burst.size() <= gici::bmi088::kAccBurstBytes)
      __builtin_trap();
    return 0;
  }
  const gici::Status st = gici::bmi088::parse_gyro_fifo(burst, g_gyro, "fuzz");
  const std::size_t frames = burst.size() / gici::bmi088::kGyroFrameBytes;
  const std::size_t kept = frames < g_gyro.samples.size() ? frames : g_gyro.samples.size();
  if (g_gyro.sample_count != kept || st.ok() != (frames <= g_gyro.samples.size()))
    __builtin_trap();
  return 0;
}
