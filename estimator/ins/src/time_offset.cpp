#include "gici/estimator/ins/time_offset.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

namespace gici::ins {
namespace {

constexpr double kPi = 3.14159265358979323846;

double wrap(double a) {
  while (a > kPi)
    a -= 2.0 * kPi;
  while (a < -kPi)
    a += 2.0 * kPi;
  return a;
}

}  // namespace

Result<TimeOffsetEstimate> estimate_imu_time_offset(std::span<const ImuSample> imu,
                                                    std::span<const CourseSample> gnss,
                                                    const TimeOffsetConfig& config) {
  if (imu.size() < 100)
    return make_error(Errc::kInvalidArgument, "time offset: {} IMU samples (need 100)", imu.size());
  if (!(config.step_s > 0.0) || !(config.max_offset_s > config.step_s))
    return make_error(Errc::kInvalidArgument, "time offset: bad search grid");
  // Prefix integral of the down-axis rate (trapezoid), for interval means.
  const std::int64_t t0 = imu.front().t.ns();
  std::vector<double> time(imu.size()), integral(imu.size());
  double bias_sum = 0.0;
  int bias_n = 0;
  for (std::size_t i = 0; i < imu.size(); ++i) {
    time[i] = static_cast<double>(imu[i].t.ns() - t0) * 1e-9;
    if (time[i] <= config.bias_window_s) {
      bias_sum += imu[i].gyro_rad_s[2];
      ++bias_n;
    }
  }
  const double bias = bias_n > 0 ? bias_sum / bias_n : 0.0;
  integral[0] = 0.0;
  for (std::size_t i = 1; i < imu.size(); ++i) {
    integral[i] =
        integral[i - 1] + 0.5 * (imu[i - 1].gyro_rad_s[2] + imu[i].gyro_rad_s[2] - 2.0 * bias) *
                              (time[i] - time[i - 1]);
  }
  auto integral_at = [&](double t) {
    const auto it = std::upper_bound(time.begin(), time.end(), t);
    if (it == time.begin() || it == time.end())
      return std::nan("");
    const std::size_t j = static_cast<std::size_t>(it - time.begin());
    const double f = (t - time[j - 1]) / (time[j] - time[j - 1]);
    return integral[j - 1] + f * (integral[j] - integral[j - 1]);
  };
  // GNSS course rates.
  struct Rate {
    double a, b, rate;
  };
  std::vector<Rate> rates;
  for (std::size_t k = 1; k + 1 < gnss.size(); ++k) {
    const Eigen::Vector3d& v0 = gnss[k - 1].velocity_ned_m_s;
    const Eigen::Vector3d& v1 = gnss[k + 1].velocity_ned_m_s;
    if (std::hypot(v0.x(), v0.y()) < config.min_speed_m_s ||
        std::hypot(v1.x(), v1.y()) < config.min_speed_m_s)
      continue;
    const double a = static_cast<double>(gnss[k - 1].t.ns() - t0) * 1e-9;
    const double b = static_cast<double>(gnss[k + 1].t.ns() - t0) * 1e-9;
    if (!(b > a) || b - a > 2.0)
      continue;
    const double dpsi = wrap(std::atan2(v1.y(), v1.x()) - std::atan2(v0.y(), v0.x()));
    rates.push_back({a, b, dpsi / (b - a)});
  }
  const int steps = static_cast<int>(std::lround(config.max_offset_s / config.step_s));
  auto cost = [&](double delta, int* used) {
    double sum = 0.0;
    int n = 0;
    for (const Rate& r : rates) {
      const double ia = integral_at(r.a - delta);
      const double ib = integral_at(r.b - delta);
      if (!std::isfinite(ia) || !std::isfinite(ib))
        continue;
      const double e = r.rate - (ib - ia) / (r.b - r.a);
      sum += e * e;
      ++n;
    }
    if (used != nullptr)
      *used = n;
    return n > 0 ? sum / n : std::nan("");
  };
  // Only epochs usable at every candidate offset, so costs compare.
  std::vector<Rate> common;
  for (const Rate& r : rates) {
    if (std::isfinite(integral_at(r.a - config.max_offset_s)) &&
        std::isfinite(integral_at(r.b + config.max_offset_s)) &&
        std::isfinite(integral_at(r.a + config.max_offset_s)) &&
        std::isfinite(integral_at(r.b - config.max_offset_s)))
      common.push_back(r);
  }
  rates.swap(common);
  if (rates.size() < 20)
    return make_error(Errc::kInvalidArgument,
                      "time offset: {} GNSS epochs in motion inside the IMU log (need 20)",
                      rates.size());
  std::vector<double> costs(static_cast<std::size_t>(2 * steps + 1));
  int best = 0;
  for (int i = -steps; i <= steps; ++i) {
    costs[static_cast<std::size_t>(i + steps)] = cost(i * config.step_s, nullptr);
    if (costs[static_cast<std::size_t>(i + steps)] < costs[static_cast<std::size_t>(best)])
      best = i + steps;
  }
  if (best == 0 || best == 2 * steps)
    return make_error(Errc::kOutOfRange,
                      "time offset: the best offset lies on the search boundary ({:+.3f} s)",
                      (best - steps) * config.step_s);
  const double cm = costs[static_cast<std::size_t>(best - 1)];
  const double c0 = costs[static_cast<std::size_t>(best)];
  const double cp = costs[static_cast<std::size_t>(best + 1)];
  const double denom = cm - 2.0 * c0 + cp;
  const double shift = denom > 0.0 ? 0.5 * (cm - cp) / denom : 0.0;
  TimeOffsetEstimate out;
  out.offset_s = (best - steps + shift) * config.step_s;
  out.curvature = denom / (config.step_s * config.step_s);
  out.rms_at_best_rad_s = std::sqrt(cost(out.offset_s, &out.epochs_used));
  out.rms_at_zero_rad_s = std::sqrt(cost(0.0, nullptr));
  return out;
}

}  // namespace gici::ins
