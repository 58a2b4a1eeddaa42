// A BMI088 on the simulated bus: the register model behind two SimSpi
// chip-selects and its interrupt lines, on a max-speed SimClock (every wait
// jumps time forward, so a test runs at once and repeats bit-exactly).
#pragma once

#include <gtest/gtest.h>

#include <array>
#include <memory>
#include <vector>

#include "gici/bmi088/bmi088.hpp"
#include "gici/sim/sim_bmi088.hpp"
#include "gici/sim/sim_clock.hpp"
#include "gici/sim/sim_spi.hpp"

namespace gici::bmi088::testing {

inline constexpr std::int64_t kStartNs = 1'000'000'000;
inline constexpr std::int64_t kTimeoutNs = 200'000'000;

// Truth used by most tests: a tilted, slowly turning board with realistic
// white noise on both dies (so that no axis repeats a raw value for long).
inline sim::ImuTruth static_truth(std::int64_t) {
  sim::ImuTruth t;
  t.specific_force_m_s2 = {0.5, -1.2, 9.7};
  t.angular_rate_rad_s = {0.01, -0.02, 0.03};
  t.temperature_c = 31.5;
  return t;
}

inline sim::SimBmi088Config noisy() {
  sim::SimBmi088Config c;
  c.accel_noise_m_s2 = 0.02;
  c.gyro_noise_rad_s = 0.002;
  c.seed = 7;
  return c;
}

struct Rig {
  explicit Rig(sim::ImuTruthSource truth = static_truth,
               const sim::SimBmi088Config& model_config = noisy())
      : clock(sim::ClockMode::kMaxSpeed, kStartNs),
        model(clock, std::move(truth), model_config),
        accel("imu_accel", model.accel_model()),
        gyro("imu_gyro", model.gyro_model()) {}

  Result<std::unique_ptr<Bmi088>> probe(const Bmi088Config& config = {}) {
    return Bmi088::probe(accel, gyro, model.accel_int1(), model.gyro_int3(), clock, config);
  }

  sim::SimClock clock;
  sim::SimBmi088 model;
  sim::SimSpi accel;
  sim::SimSpi gyro;
  std::array<ImuSample, Bmi088::kMaxSamplesPerRead> out{};
};

// Reads until `count` samples arrived or `max_reads` calls were made.
inline std::vector<ImuSample> read_samples(Bmi088& imu, Rig& rig, std::size_t count,
                                           std::size_t max_reads = 1000) {
  std::vector<ImuSample> samples;
  for (std::size_t i = 0; i < max_reads && samples.size() < count; ++i) {
    auto n = imu.read(rig.out, kTimeoutNs);
    if (!n.ok())
      continue;
    samples.insert(samples.end(), rig.out.begin(), rig.out.begin() + *n);
  }
  return samples;
}

}  // namespace gici::bmi088::testing
