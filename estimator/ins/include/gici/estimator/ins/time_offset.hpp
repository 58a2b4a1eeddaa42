// The IMU-to-GNSS time offset of a land vehicle's log, from its turns.
//
// A car's course over ground (from GNSS velocity) turns at the rate its body
// turns about the vertical, which a level-mounted IMU's down-axis gyro reads
// (body forward-right-down; course clockwise from north). With the IMU stamps
// off by delta (true time = stamp + delta), the mean gyro over the true
// interval [a, b] is the mean over stamps [a - delta, b - delta]. The offset
// is the delta that minimises the squared difference between the GNSS course
// rate, (course(k+1) - course(k-1)) / (t(k+1) - t(k-1)) at epochs where the
// speed is above min_speed, and that gyro mean; searched on a grid of `step_s`
// over [-max_offset_s, max_offset_s], refined by a parabola through the best
// three. The gyro bias is removed as the mean of the first `bias_window_s`
// (the vehicle parked). Valid when the vehicle turns (a straight drive gives
// no information: the result then says so through its curvature).
#pragma once

#include <Eigen/Core>
#include <span>

#include "gici/core/imu.hpp"
#include "gici/core/result.hpp"
#include "gici/core/time.hpp"

namespace gici::ins {

struct CourseSample {
  BoardTime t;  // on the IMU's clock (stamps before the offset)
  Eigen::Vector3d velocity_ned_m_s = Eigen::Vector3d::Zero();
};

struct TimeOffsetConfig {
  double max_offset_s = 1.0;
  double step_s = 0.005;
  double min_speed_m_s = 2.0;
  double bias_window_s = 5.0;
};

struct TimeOffsetEstimate {
  double offset_s = 0.0;  // true time = IMU stamp + offset
  int epochs_used = 0;
  double rms_at_best_rad_s = 0.0;
  double rms_at_zero_rad_s = 0.0;
  // Second difference of the mean squared residual at the minimum, per s^2:
  // small when the data hold no turns.
  double curvature = 0.0;
};

// Samples in time order, body forward-right-down. Errors: fewer than 20
// usable epochs, no IMU coverage, or the best offset on the search boundary.
Result<TimeOffsetEstimate> estimate_imu_time_offset(std::span<const ImuSample> imu,
                                                    std::span<const CourseSample> gnss,
                                                    const TimeOffsetConfig& config = {});

}  // namespace gici::ins
