// libFuzzer target: the gici IMU CSV reader on arbitrary bytes. Accepted
// files must hold increasing times and bounded, finite values.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "gici/imu_log/gici_csv.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  const auto csv = gici::imu_log::parse_gici_imu_csv(text, "fuzz");
  if (!csv.ok())
    return 0;
  if (csv->samples.empty())
    __builtin_trap();
  for (std::size_t i = 0; i < csv->samples.size(); ++i) {
    const auto& s = csv->samples[i];
    for (int k = 0; k < 3; ++k)
      if (!std::isfinite(s.accel_m_s2[k]) || !std::isfinite(s.gyro_rad_s[k]) ||
          std::abs(s.accel_m_s2[k]) > 2000.0 || std::abs(s.gyro_rad_s[k]) > 100.0)
        __builtin_trap();
    if (i > 0 && !(csv->samples[i - 1].time < s.time))
      __builtin_trap();
  }
  return 0;
}
