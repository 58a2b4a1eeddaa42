#include "gici/estimator/gnss/ssr_generator.hpp"

#include <cmath>

#include "gici/core/constants.hpp"
#include "gici/estimator/gnss/broadcast_orbit.hpp"
#include "gici/estimator/gnss/ssr_states.hpp"

namespace gici::gnss {
namespace {

struct SystemMessage {
  GnssSystem system;
  std::uint16_t number;
  int max_prn;
};
constexpr SystemMessage kCombined[] = {{GnssSystem::kGps, 1060, 32},
                                       {GnssSystem::kGalileo, 1243, 36},
                                       {GnssSystem::kQzss, 1249, 202},
                                       {GnssSystem::kBeidou, 1261, 63}};

// Field limits of the combined message (decode_ssr.cpp): half ranges.
constexpr double kOrbitLimit_m[3] = {2097151 * 0.1e-3, 524287 * 0.4e-3, 524287 * 0.4e-3};
constexpr double kRateLimit_m_s[3] = {1048575 * 0.001e-3, 262143 * 0.004e-3, 262143 * 0.004e-3};
constexpr double kClockLimit_m = 2097151 * 0.1e-3;
constexpr double kClockRateLimit_m_s = 1048575 * 0.001e-3;

}  // namespace

SsrGenerator::SsrGenerator(const EphemerisStore& broadcast, const PreciseStates& precise,
                           SsrGeneratorOptions options) noexcept
    : broadcast_(&broadcast), precise_(&precise), options_(options) {}

Status SsrGenerator::difference(SatId sat, const KeplerEphemeris& eph, GpsTime t, double rac[3],
                                double& clock_m) const noexcept {
  auto b = satellite_state(eph, t);
  if (!b.ok())
    return b.error();
  const auto bands = ssr_if_bands(sat.system);
  auto p = precise_->antenna_state(sat, t, bands[0], bands[1]);
  if (!p.ok())
    return p.error();
  const Eigen::Vector3d d =
      ssr_ecef_to_rac(b->position_m, b->velocity_m_s, b->position_m - p->position_m);
  for (int k = 0; k < 3; ++k)
    rac[k] = d(k);
  clock_m = kSpeedOfLight_m_s * (p->clock_s - b->clock_s);
  return Status::success();
}

Status SsrGenerator::combined(GnssSystem system, GpsTime t, SsrMessage& out) noexcept {
  const SystemMessage* sys = nullptr;
  for (const SystemMessage& s : kCombined) {
    if (s.system == system)
      sys = &s;
  }
  if (sys == nullptr)
    return make_error(Errc::kUnsupported, "ssr generator: no combined message for {}", system);
  out = SsrMessage{};
  SsrHeader& h = out.header;
  h.message_number = sys->number;
  h.kind = SsrKind::kCombined;
  h.system = system;
  h.epoch = t;
  h.epoch_s = static_cast<std::uint32_t>(t.tow_ns() / kNsPerSecond);
  h.update_interval_s = options_.interval_s;
  h.iod_ssr = options_.iod_ssr;
  h.provider_id = options_.provider_id;
  h.solution_id = options_.solution_id;
  const int min_prn = system == GnssSystem::kQzss ? 193 : 1;
  const Duration step = Duration::from_seconds(options_.rate_step_s);
  for (int prn = min_prn; prn <= sys->max_prn && out.num_sats < kSsrMaxSats; ++prn) {
    auto id = make_sat_id(system, prn);
    if (!id.ok())
      continue;
    const SatId sat = *id;
    const KeplerEphemeris* eph = broadcast_->select_kepler(sat, t, options_.galileo);
    if (eph == nullptr) {
      if (precise_->centre_of_mass_state(sat, t).ok())
        ++counts_.no_broadcast;
      continue;
    }
    double d0[3], dm[3], dp[3], c0 = 0.0, cm = 0.0, cp = 0.0;
    if (!difference(sat, *eph, t, d0, c0).ok() || !difference(sat, *eph, t - step, dm, cm).ok() ||
        !difference(sat, *eph, t + step, dp, cp).ok()) {
      ++counts_.no_precise;
      continue;
    }
    SsrSatellite& s = out.sats[out.num_sats];
    s = SsrSatellite{};
    s.sat = sat;
    s.iod = static_cast<std::uint32_t>(eph->iode);
    bool fits = true;
    for (int k = 0; k < 3; ++k) {
      s.orbit_m[static_cast<std::size_t>(k)] = d0[k];
      s.orbit_rate_m_s[static_cast<std::size_t>(k)] =
          (dp[k] - dm[k]) / (2.0 * options_.rate_step_s);
      fits = fits && std::abs(d0[k]) <= kOrbitLimit_m[k] &&
             std::abs(s.orbit_rate_m_s[static_cast<std::size_t>(k)]) <= kRateLimit_m_s[k];
    }
    s.clock = {c0, (cp - cm) / (2.0 * options_.rate_step_s), 0.0};
    fits = fits && std::abs(s.clock[0]) <= kClockLimit_m &&
           std::abs(s.clock[1]) <= kClockRateLimit_m_s;
    if (!fits) {
      ++counts_.out_of_range;
      continue;
    }
    ++out.num_sats;
    ++counts_.satellites;
  }
  ++counts_.messages;
  return Status::success();
}

}  // namespace gici::gnss
