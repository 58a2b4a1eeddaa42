// Static alignment on exact readings of a motionless IMU (simulated: the
// strapdown equations at rest give the readings; see ins_test_util.hpp),
// with known tilt, heading and biases.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <vector>

#include "gici/core/constants.hpp"
#include "gici/core/geodesy.hpp"
#include "gici/estimator/ins/alignment.hpp"
#include "gici/estimator/ins/earth.hpp"

namespace gici::ins {
namespace {

std::vector<ImuSample> at_rest(double roll, double pitch, double yaw, double lat,
                               const Eigen::Vector3d& gyro_bias, int n) {
  const Eigen::Matrix3d r_nb = (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                                Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
                                Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
                                   .toRotationMatrix();
  const double g = normal_gravity_m_s2(lat, 0.0);
  const double w = 7.292115e-5;
  const Eigen::Vector3d f = r_nb.transpose() * Eigen::Vector3d(0, 0, g);
  const Eigen::Vector3d rate =
      r_nb.transpose() * Eigen::Vector3d(0, w * std::cos(lat), w * std::sin(lat)) + gyro_bias;
  std::vector<ImuSample> out(static_cast<std::size_t>(n));
  for (int k = 0; k < n; ++k) {
    out[static_cast<std::size_t>(k)].t = BoardTime::from_ns(k * 5'000'000LL);
    for (int i = 0; i < 3; ++i) {
      out[static_cast<std::size_t>(k)].accel_m_s2[static_cast<std::size_t>(i)] = f[i];
      out[static_cast<std::size_t>(k)].gyro_rad_s[static_cast<std::size_t>(i)] = rate[i];
    }
  }
  return out;
}

TEST(StaticAlignment, RecoversTiltAndWithAHeadingTheWholeGyroBias) {
  const double lat = 35.3 * kDegToRad;
  const Eigen::Vector3d bias(2e-4, -5e-4, 3e-4);
  const auto samples = at_rest(0.05, -0.12, 1.1, lat, bias, 400);
  const auto with_yaw = align_static(samples, lat, 1.1);
  ASSERT_TRUE(with_yaw.ok()) << with_yaw.error().message();
  EXPECT_NEAR(with_yaw->roll_rad, 0.05, 1e-12);
  EXPECT_NEAR(with_yaw->pitch_rad, -0.12, 1e-12);
  EXPECT_LT((with_yaw->gyro_bias_rad_s - bias).norm(), 1e-15);
  EXPECT_EQ(with_yaw->gyro_bias_uncertainty_rad_s, 0.0);
  // Without the heading, what is left is the horizontal earth rate at most.
  const auto no_yaw = align_static(samples, lat);
  ASSERT_TRUE(no_yaw.ok());
  const double left = (no_yaw->gyro_bias_rad_s - bias).norm();
  EXPECT_LE(left, no_yaw->gyro_bias_uncertainty_rad_s * (1 + 1e-9));
  EXPECT_NEAR(no_yaw->gyro_bias_uncertainty_rad_s, 7.292115e-5 * std::cos(lat), 1e-15);
}

TEST(StaticAlignment, RefusesTooFewSamplesMotionAndBadValues) {
  const double lat = 0.6;
  auto samples = at_rest(0, 0, 0, lat, Eigen::Vector3d::Zero(), 50);
  EXPECT_FALSE(align_static(samples, lat).ok());
  samples = at_rest(0, 0, 0, lat, Eigen::Vector3d::Zero(), 200);
  for (std::size_t k = 0; k < samples.size(); k += 2)
    samples[k].accel_m_s2[0] += 1.0;  // shaking
  const auto moved = align_static(samples, lat);
  ASSERT_FALSE(moved.ok());
  EXPECT_NE(moved.error().message().find("moved"), std::string_view::npos);
  // A steady turn (simulated: the rate of a 90 deg corner on a 40 m radius
  // at 8 m/s, 0.2 rad/s about the vertical, with its centripetal force):
  // both standard deviations are zero, the mean rate gives it away.
  samples = at_rest(0, 0, 0, lat, Eigen::Vector3d(0.0, 0.0, 0.2), 200);
  for (ImuSample& s : samples)
    s.accel_m_s2[1] += 1.6;
  const auto turning = align_static(samples, lat);
  ASSERT_FALSE(turning.ok());
  EXPECT_NE(turning.error().message().find("turning"), std::string_view::npos);
  // A bias of 4 deg/s (beyond a BMI088's, within the limit) still aligns.
  samples = at_rest(0, 0, 0, lat, Eigen::Vector3d(0.0, 4.0 * kDegToRad, 0.0), 200);
  EXPECT_TRUE(align_static(samples, lat).ok());
  samples = at_rest(0, 0, 0, lat, Eigen::Vector3d::Zero(), 200);
  samples[7].gyro_rad_s[2] = NAN;
  EXPECT_FALSE(align_static(samples, lat).ok());
}

}  // namespace
}  // namespace gici::ins
