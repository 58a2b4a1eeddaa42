#include "gici/scenario/imu_sim.hpp"

#include <cmath>

#include "gici/core/constants.hpp"
#include "gici/scenario/random.hpp"

namespace gici::scenario {
namespace {
Eigen::Vector3d normal3(Rng& rng, double sigma) {
  const double x = rng.normal(sigma);
  const double y = rng.normal(sigma);
  const double z = rng.normal(sigma);
  return {x, y, z};
}
}  // namespace

ImuSimOutput simulate_imu(const Trajectory& trajectory, GpsTime start, const ImuErrorConfig& config,
                          std::uint64_t seed) {
  ImuSimOutput out;
  const std::size_t n = trajectory.grid_size();
  out.samples.reserve(n);
  Rng draws(seed, "imu.draws");
  Rng white(seed, "imu.white");
  Rng walk(seed, "imu.walk");
  Rng jitter(seed, "imu.jitter");
  const double g0 = ins::kStandardGravity_m_s2;
  if (config.enabled) {
    out.draws.turn_on_bias.gyro_rad_s = normal3(draws, config.gyro_turn_on_bias_deg_s * kDegToRad);
    out.draws.turn_on_bias.accel_m_s2 = normal3(draws, config.accel_turn_on_bias_mg * 1e-3 * g0);
    out.draws.gyro_scale = normal3(draws, config.gyro_scale_ppm * 1e-6);
    out.draws.accel_scale = normal3(draws, config.accel_scale_ppm * 1e-6);
  }
  const double dt = trajectory.step_s();
  const double rate = 1.0 / dt;
  const double gyro_white = config.noise.gyro_noise_density * std::sqrt(rate);
  const double accel_white = config.noise.accel_noise_density * std::sqrt(rate);
  const double gyro_step = config.noise.gyro_bias_random_walk * std::sqrt(dt);
  const double accel_step = config.noise.accel_bias_random_walk * std::sqrt(dt);
  Eigen::Vector3d bg_rw = Eigen::Vector3d::Zero();
  Eigen::Vector3d ba_rw = Eigen::Vector3d::Zero();
  const std::int64_t step_ns = Duration::from_seconds(dt).ns();
  for (std::size_t k = 0; k < n; ++k) {
    SimImuSample s;
    s.time = start + Duration::from_ns(static_cast<std::int64_t>(k) * step_ns);
    if (!config.enabled) {
      const TruthState t = trajectory.grid(k);
      s.accel_m_s2 = t.accel_m_s2;
      s.gyro_rad_s = t.gyro_rad_s;
      out.samples.push_back(s);
      continue;
    }
    const double e = config.jitter_s > 0.0 ? jitter.normal(config.jitter_s) : 0.0;
    const TruthState t =
        e == 0.0 ? trajectory.grid(k) : trajectory.at(static_cast<double>(k) * dt + e);
    if (k > 0) {
      bg_rw += normal3(walk, gyro_step);
      ba_rw += normal3(walk, accel_step);
    }
    const Eigen::Vector3d ng = normal3(white, gyro_white);
    const Eigen::Vector3d na = normal3(white, accel_white);
    s.gyro_rad_s = t.gyro_rad_s.cwiseProduct(Eigen::Vector3d::Ones() + out.draws.gyro_scale) +
                   out.draws.turn_on_bias.gyro_rad_s + bg_rw + ng;
    s.accel_m_s2 = t.accel_m_s2.cwiseProduct(Eigen::Vector3d::Ones() + out.draws.accel_scale) +
                   out.draws.turn_on_bias.accel_m_s2 + ba_rw + na;
    out.samples.push_back(s);
  }
  out.draws.final_bias.gyro_rad_s = out.draws.turn_on_bias.gyro_rad_s + bg_rw;
  out.draws.final_bias.accel_m_s2 = out.draws.turn_on_bias.accel_m_s2 + ba_rw;
  return out;
}

}  // namespace gici::scenario
