// The IMU-to-GNSS time offset from a vehicle's turns (time_offset.hpp).
// Simulated: a car at 5 m/s whose course follows two sines; the IMU's
// down-axis gyro reads the course rate (plus a constant bias) at 100 Hz on
// stamps that are late or early by a known offset; GNSS course at 4 Hz.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "gici/estimator/ins/time_offset.hpp"

namespace gici::ins {
namespace {

double course(double t) {
  return 0.5 * std::sin(0.3 * t) + 0.3 * std::sin(0.7 * t);
}
double course_rate(double t) {
  return 0.15 * std::cos(0.3 * t) + 0.21 * std::cos(0.7 * t);
}

BoardTime at(double t) {
  return BoardTime::from_ns(static_cast<std::int64_t>(std::llround(t * 1e9)));
}

struct Log {
  std::vector<ImuSample> imu;
  std::vector<CourseSample> gnss;
};

// true time = stamp + offset: the sample taken at true time t carries stamp t - offset.
Log simulate(double offset_s, bool turning) {
  Log log;
  for (int k = 0; k < 100 * 200; ++k) {
    const double t = 0.01 * k;
    ImuSample s;
    s.t = at(t - offset_s);
    const double moving = t > 10.0 ? 1.0 : 0.0;  // parked for 10 s (bias window)
    s.gyro_rad_s = {0.0, 0.0, 0.003 + (turning ? moving * course_rate(t) : 0.0)};
    log.imu.push_back(s);
  }
  for (int k = 0; k < 4 * 200; ++k) {
    const double t = 0.25 * k;
    const double psi = turning ? course(t) : 0.7;
    const double speed = t > 10.0 ? 5.0 : 0.0;
    log.gnss.push_back({at(t), Eigen::Vector3d(speed * std::cos(psi), speed * std::sin(psi), 0.0)});
  }
  return log;
}

TEST(ImuTimeOffset, GivenAKnownOffsetThenTheTurnsRecoverItWithinTwoMilliseconds) {
  for (const double offset : {-0.25, 0.0, 0.137}) {
    const Log log = simulate(offset, true);
    auto est = estimate_imu_time_offset(log.imu, log.gnss);
    ASSERT_TRUE(est.ok()) << est.error().message();
    EXPECT_NEAR(est->offset_s, offset, 0.002);
    EXPECT_GT(est->epochs_used, 500);
    EXPECT_LT(est->rms_at_best_rad_s, 0.01);
    if (offset != 0.0) {
      EXPECT_GT(est->rms_at_zero_rad_s, 5.0 * est->rms_at_best_rad_s);
    }
  }
}

TEST(ImuTimeOffset, GivenAStraightDriveThenNoOffsetIsClaimed) {
  const Log log = simulate(-0.25, false);
  auto est = estimate_imu_time_offset(log.imu, log.gnss);
  ASSERT_FALSE(est.ok());
  EXPECT_NE(est.error().message().find("boundary"), std::string::npos) << est.error().message();
}

TEST(ImuTimeOffset, GivenTooLittleDataThenItSaysSo) {
  Log log = simulate(0.0, true);
  log.gnss.resize(30);  // 7.5 s, all parked
  auto est = estimate_imu_time_offset(log.imu, log.gnss);
  ASSERT_FALSE(est.ok());
  EXPECT_NE(est.error().message().find("need 20"), std::string::npos) << est.error().message();
}

}  // namespace
}  // namespace gici::ins
