// Deterministic random numbers for the scenario simulator.
//
// Uniforms come from std::mt19937_64, whose output sequence the C++ standard
// fixes, and normals from our own Marsaglia polar method on those uniforms
// (std::normal_distribution is implementation-defined and differs between
// standard libraries). Every error source draws from its own stream, seeded
// from the scenario seed and a stream name (SplitMix64 of their hash), so
// switching one source on or off leaves the numbers of the others unchanged.
#pragma once

#include <cstdint>
#include <random>
#include <string_view>

namespace gici::scenario {

class Rng {
 public:
  Rng(std::uint64_t seed, std::string_view stream) noexcept;

  // Uniform in [0, 1) with 53 random bits.
  double uniform() noexcept;
  // Standard normal (mean 0, variance 1).
  double normal() noexcept;
  double normal(double sigma) noexcept { return sigma * normal(); }
  // Integer uniform in [lo, hi].
  std::int64_t integer(std::int64_t lo, std::int64_t hi) noexcept;

 private:
  std::mt19937_64 engine_;
  double spare_ = 0.0;
  bool has_spare_ = false;
};

// SplitMix64 finaliser (Steele, Lea, Flood 2014): the stream seeds.
std::uint64_t splitmix64(std::uint64_t x) noexcept;

}  // namespace gici::scenario
