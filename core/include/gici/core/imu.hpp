// One inertial sample as the IMU driver delivers it and the estimators read
// it: specific force and angular rate in the IMU body frame, stamped on the
// board clock. Trivially copyable, so it travels through the SPSC rings.
#pragma once

#include <array>

#include "gici/core/time.hpp"

namespace gici {

struct ImuSample {
  BoardTime t;                         // data-ready edge (middle of the sample)
  std::array<double, 3> accel_m_s2{};  // specific force, body frame
  std::array<double, 3> gyro_rad_s{};  // angular rate against inertial space, body frame
  float temperature_c = 0.0F;          // die temperature (NaN when unknown)
  // An axis of that die was at its full-scale code: the input was beyond the
  // range and the value is clipped (the IMU stage bridges such samples).
  bool accel_clipped = false;
  bool gyro_clipped = false;
};

}  // namespace gici
