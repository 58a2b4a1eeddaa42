#include "gici/scenario/random.hpp"

#include <cmath>

namespace gici::scenario {

std::uint64_t splitmix64(std::uint64_t x) noexcept {
  x += 0x9E3779B97F4A7C15ULL;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ULL;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBULL;
  return x ^ (x >> 31);
}

namespace {
// FNV-1a of the stream name: fixed, unlike std::hash.
std::uint64_t fnv1a(std::string_view text) noexcept {
  std::uint64_t h = 0xCBF29CE484222325ULL;
  for (const char c : text) {
    h ^= static_cast<unsigned char>(c);
    h *= 0x100000001B3ULL;
  }
  return h;
}
}  // namespace

Rng::Rng(std::uint64_t seed, std::string_view stream) noexcept
    : engine_(splitmix64(splitmix64(seed) ^ fnv1a(stream))) {}

double Rng::uniform() noexcept {
  return static_cast<double>(engine_() >> 11) * 0x1.0p-53;
}

double Rng::normal() noexcept {
  if (has_spare_) {
    has_spare_ = false;
    return spare_;
  }
  double u = 0.0;
  double v = 0.0;
  double s = 0.0;
  do {
    u = 2.0 * uniform() - 1.0;
    v = 2.0 * uniform() - 1.0;
    s = u * u + v * v;
  } while (s >= 1.0 || s == 0.0);
  const double k = std::sqrt(-2.0 * std::log(s) / s);
  spare_ = v * k;
  has_spare_ = true;
  return u * k;
}

std::int64_t Rng::integer(std::int64_t lo, std::int64_t hi) noexcept {
  if (hi <= lo)
    return lo;
  const auto span = static_cast<std::uint64_t>(hi - lo) + 1U;
  // Rejection keeps it unbiased.
  const std::uint64_t limit = span == 0 ? 0 : (~std::uint64_t{0} / span) * span;
  std::uint64_t x = engine_();
  while (limit != 0 && x >= limit)
    x = engine_();
  return lo + static_cast<std::int64_t>(span == 0 ? x : x % span);
}

}  // namespace gici::scenario
