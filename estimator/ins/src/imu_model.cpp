#include "gici/estimator/ins/imu_model.hpp"

#include <cmath>

namespace gici::ins {

Status check_imu_sample(const ImuSample& sample, const ImuSample* previous,
                        std::string_view who) noexcept {
  for (int i = 0; i < 3; ++i) {
    if (!std::isfinite(sample.accel_m_s2[static_cast<std::size_t>(i)]) ||
        !std::isfinite(sample.gyro_rad_s[static_cast<std::size_t>(i)]))
      return make_error(Errc::kInvalidArgument, "{}: IMU sample at {:.6f} s is not finite", who,
                        sample.t.since_epoch().to_seconds());
  }
  if (previous != nullptr && !(sample.t > previous->t))
    return make_error(Errc::kInvalidArgument,
                      "{}: IMU sample at {:.6f} s is not after the previous one ({:.6f} s)", who,
                      sample.t.since_epoch().to_seconds(), previous->t.since_epoch().to_seconds());
  return Status::success();
}

}  // namespace gici::ins
