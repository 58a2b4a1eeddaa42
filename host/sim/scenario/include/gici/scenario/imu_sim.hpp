// Simulated IMU samples from a truth trajectory.
//
// Each sample is the truth specific force and angular rate (body FRD,
// trajectory.hpp) at its sampling instant, with a BMI088-class error model:
//   y = (1 + s) * truth + b_on + b_rw(t) + n
// where s is a scale-factor error per axis (drawn once, sigma in ppm, off by
// default), b_on the turn-on bias (drawn once), b_rw a random walk from the
// bias random walk density (ins::ImuNoise, per step sigma = q sqrt(dt)) and n
// white noise from the noise density (per sample sigma = d sqrt(rate)).
// Optional sample-time jitter: the sample is taken at t_k + e_k (e_k normal,
// sigma jitter_s) but stamped t_k. Deterministic for a seed (random.hpp).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "gici/core/time.hpp"
#include "gici/estimator/ins/imu_model.hpp"
#include "gici/scenario/trajectory.hpp"

namespace gici::scenario {

struct ImuErrorConfig {
  bool enabled = true;  // false: the exact truth
  ins::ImuNoise noise;  // BMI088-class densities and bias random walks
  // Turn-on bias spread (1 sigma, per axis): what is left of the data sheet's
  // zero-rate offset (+-1 deg/s) and zero-g offset (+-20 mg typical) after a
  // board's own calibration.
  double gyro_turn_on_bias_deg_s = 0.1;
  double accel_turn_on_bias_mg = 5.0;
  double gyro_scale_ppm = 0.0;  // 1 sigma per axis; 0 = no scale-factor error
  double accel_scale_ppm = 0.0;
  double jitter_s = 0.0;  // sample-time jitter, 1 sigma
};

struct SimImuSample {
  GpsTime time;
  Eigen::Vector3d accel_m_s2 = Eigen::Vector3d::Zero();
  Eigen::Vector3d gyro_rad_s = Eigen::Vector3d::Zero();
};

// What was drawn (for the scenario record and for tests).
struct ImuDraws {
  ins::ImuBias turn_on_bias;
  Eigen::Vector3d gyro_scale = Eigen::Vector3d::Zero();  // s per axis (not ppm)
  Eigen::Vector3d accel_scale = Eigen::Vector3d::Zero();
  ins::ImuBias final_bias;  // turn-on plus random walk at the last sample
};

struct ImuSimOutput {
  std::vector<SimImuSample> samples;  // one per trajectory grid point
  ImuDraws draws;
};

// Samples at every grid point of `trajectory`, stamped start + k * step.
ImuSimOutput simulate_imu(const Trajectory& trajectory, GpsTime start, const ImuErrorConfig& config,
                          std::uint64_t seed);

}  // namespace gici::scenario
