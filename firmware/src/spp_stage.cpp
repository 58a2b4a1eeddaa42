#include "gici/fw/spp_stage.hpp"

#include <chrono>

namespace gici::fw {

gnss::SppConfig firmware_spp_config() {
  gnss::SppConfig c;
  c.systems.fill(false);
  for (GnssSystem s :
       {GnssSystem::kGps, GnssSystem::kGlonass, GnssSystem::kGalileo, GnssSystem::kBeidou}) {
    c.systems[static_cast<std::size_t>(s)] = true;
  }
  c.elevation_mask_rad = 15.0 * 3.14159265358979323846 / 180.0;
  c.frequencies = gnss::SppFrequencies::kSingle;
  return c;
}

SppStage::SppStage(const gnss::SppConfig& config, std::size_t ephemerides_per_satellite,
                   std::size_t history, std::int64_t budget_ns)
    : store_(ephemerides_per_satellite),
      states_(store_),
      solver_(config),
      budget_ns_(budget_ns),
      history_capacity_(history) {
  history_.reserve(history);
}

void SppStage::on_observations(const ObsEpoch& epoch, const drivers::tersus::Oem4Frame& frame) {
  (void)frame;
  ++counts_.epochs;
  const auto t0 = std::chrono::steady_clock::now();
  last_solution_ = solver_.solve(epoch, states_, iono_);
  const gnss::SppSolution& sol = last_solution_;
  const std::int64_t ns =
      std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now() - t0)
          .count();
  counts_.solve_ns_total += ns;
  counts_.solve_ns_max = std::max(counts_.solve_ns_max, ns);
  if (ns > budget_ns_)
    ++counts_.over_budget;
  const auto status = static_cast<std::size_t>(sol.status);
  if (status < kSppStatusCount)
    ++counts_.by_status[status];
  if (sol.ok()) {
    ++counts_.solved;
  } else {
    ++counts_.failed;
  }
  EpochSolution out;
  out.time = epoch.time;
  out.status = sol.status;
  out.position_ecef_m = sol.position_ecef_m;
  out.num_satellites = sol.num_satellites;
  out.num_excluded = sol.num_excluded;
  if (sol.num_excluded > 0) {
    out.first_excluded = sol.excluded[0];
    ++counts_.epochs_with_exclusion;
    counts_.satellites_excluded += static_cast<std::uint64_t>(sol.num_excluded);
  }
  counts_.last = out;
  counts_.has_last = true;
  if (history_.size() < history_capacity_) {
    history_.push_back(out);  // within the reserved capacity: no allocation
  } else if (history_capacity_ > 0) {
    ++counts_.history_full;
  }
}

void SppStage::on_kepler_ephemeris(const KeplerEphemeris& eph,
                                   const drivers::tersus::Oem4Frame& frame) {
  (void)frame;
  if (store_.add(eph).ok()) {
    ++counts_.kepler_ephemerides;
  } else {
    ++counts_.ephemerides_refused;
  }
}

void SppStage::on_glonass_ephemeris(const GlonassEphemeris& eph,
                                    const drivers::tersus::Oem4Frame& frame) {
  (void)frame;
  if (store_.add(eph).ok()) {
    ++counts_.glonass_ephemerides;
  } else {
    ++counts_.ephemerides_refused;
  }
}

void SppStage::on_iono_utc(const IonoUtcParams& params, const drivers::tersus::Oem4Frame& frame) {
  (void)frame;
  ++counts_.iono_updates;
  if (params.gps_klobuchar)
    iono_.gps_klobuchar = params.gps_klobuchar;
  if (params.gps_utc)
    iono_.gps_utc = params.gps_utc;
  if (params.leap_seconds)
    iono_.leap_seconds = params.leap_seconds;
}

}  // namespace gici::fw
