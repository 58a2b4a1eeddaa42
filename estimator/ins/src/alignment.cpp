#include "gici/estimator/ins/alignment.hpp"

#include <Eigen/Geometry>
#include <cmath>

#include "gici/core/constants.hpp"

namespace gici::ins {

Result<StaticAlignment> align_static(std::span<const ImuSample> samples, double latitude_rad,
                                     std::optional<double> yaw_rad,
                                     const StaticAlignmentConfig& config) {
  if (static_cast<int>(samples.size()) < config.min_samples)
    return make_error(Errc::kInvalidArgument, "static alignment: {} samples, at least {} needed",
                      samples.size(), config.min_samples);
  StaticAlignment out;
  out.samples = static_cast<int>(samples.size());
  Eigen::Vector3d sum_a = Eigen::Vector3d::Zero(), sum_g = Eigen::Vector3d::Zero();
  Eigen::Vector3d sum_a2 = Eigen::Vector3d::Zero(), sum_g2 = Eigen::Vector3d::Zero();
  for (const ImuSample& s : samples) {
    const Eigen::Vector3d a(s.accel_m_s2[0], s.accel_m_s2[1], s.accel_m_s2[2]);
    const Eigen::Vector3d g(s.gyro_rad_s[0], s.gyro_rad_s[1], s.gyro_rad_s[2]);
    if (!a.allFinite() || !g.allFinite())
      return make_error(Errc::kInvalidArgument, "static alignment: a non-finite sample");
    sum_a += a;
    sum_g += g;
    sum_a2 += a.cwiseProduct(a);
    sum_g2 += g.cwiseProduct(g);
  }
  const double n = static_cast<double>(samples.size());
  out.mean_accel_m_s2 = sum_a / n;
  out.mean_gyro_rad_s = sum_g / n;
  const Eigen::Vector3d var_a =
      (sum_a2 / n - out.mean_accel_m_s2.cwiseProduct(out.mean_accel_m_s2)).cwiseMax(0.0);
  out.accel_std_m_s2 = std::sqrt(var_a.maxCoeff());
  const Eigen::Vector3d var_g =
      (sum_g2 / n - out.mean_gyro_rad_s.cwiseProduct(out.mean_gyro_rad_s)).cwiseMax(0.0);
  out.gyro_std_rad_s = std::sqrt(var_g.maxCoeff());
  if (out.accel_std_m_s2 > config.max_accel_std_m_s2)
    return make_error(Errc::kInvalidArgument,
                      "static alignment: the IMU moved (accelerometer std {:.3f} m/s^2 > {:.3f})",
                      out.accel_std_m_s2, config.max_accel_std_m_s2);
  if (out.gyro_std_rad_s > config.max_gyro_std_rad_s)
    return make_error(Errc::kInvalidArgument,
                      "static alignment: the IMU turned (gyro std {:.4f} rad/s > {:.4f})",
                      out.gyro_std_rad_s, config.max_gyro_std_rad_s);
  if (out.mean_gyro_rad_s.norm() > config.max_gyro_mean_rad_s)
    return make_error(Errc::kInvalidArgument,
                      "static alignment: the IMU is turning (mean rate {:.2f} deg/s > {:.2f}, "
                      "no gyro bias is that large)",
                      out.mean_gyro_rad_s.norm() * 180.0 / kPi,
                      config.max_gyro_mean_rad_s * 180.0 / kPi);

  const Eigen::Vector3d& f = out.mean_accel_m_s2;
  out.gravity_m_s2 = f.norm();
  out.roll_rad = std::atan2(f.y(), f.z());
  out.pitch_rad = std::atan2(-f.x(), std::hypot(f.y(), f.z()));
  out.yaw_rad = yaw_rad;
  out.r_nb = (Eigen::AngleAxisd(yaw_rad.value_or(0.0), Eigen::Vector3d::UnitZ()) *
              Eigen::AngleAxisd(out.pitch_rad, Eigen::Vector3d::UnitY()) *
              Eigen::AngleAxisd(out.roll_rad, Eigen::Vector3d::UnitX()))
                 .toRotationMatrix();
  const double w = wgs84::kEarthRotation_rad_s;
  const Eigen::Vector3d up_b = out.r_nb.transpose() * Eigen::Vector3d::UnitZ();
  if (yaw_rad) {
    const Eigen::Vector3d w_n(0.0, w * std::cos(latitude_rad), w * std::sin(latitude_rad));
    out.gyro_bias_rad_s = out.mean_gyro_rad_s - out.r_nb.transpose() * w_n;
    out.gyro_bias_uncertainty_rad_s = 0.0;
  } else {
    out.gyro_bias_rad_s = out.mean_gyro_rad_s - w * std::sin(latitude_rad) * up_b;
    out.gyro_bias_uncertainty_rad_s = w * std::abs(std::cos(latitude_rad));
  }
  return out;
}

std::optional<Eigen::Matrix3d> heading_from_velocity(const Eigen::Matrix3d& r_eb,
                                                     const Eigen::Vector3d& velocity_ecef_m_s,
                                                     const Geodetic& geo,
                                                     double min_speed_m_s) noexcept {
  const Eigen::Matrix3d c_ne = rotation_ecef_to_enu(geo);  // ECEF -> ENU
  const Eigen::Vector3d v_enu = c_ne * velocity_ecef_m_s;
  const Eigen::Vector2d vh(v_enu.x(), v_enu.y());
  if (vh.norm() < min_speed_m_s)
    return std::nullopt;
  const Eigen::Vector3d forward = c_ne * r_eb.col(0);
  const Eigen::Vector2d fh(forward.x(), forward.y());
  if (fh.norm() < 0.3)
    return std::nullopt;  // forward axis near vertical: not a vehicle's
  const double delta = std::atan2(fh.x() * vh.y() - fh.y() * vh.x(), fh.dot(vh));
  return Eigen::Matrix3d(c_ne.transpose() *
                         Eigen::AngleAxisd(delta, Eigen::Vector3d::UnitZ()).toRotationMatrix() *
                         c_ne * r_eb);
}

}  // namespace gici::ins
