// The estimator thread's first step: what the OEM4 decoder decodes (RANGE /
// RANGECMP epochs, ephemerides, IONUTC) goes into an ephemeris store and a
// single point positioning solver, one solve per epoch.
//
// Budget: the solver's iterations are bounded (SppConfig::max_iterations,
// fault exclusions by max_exclusions); every solve's wall time is measured
// and a solve longer than budget_ns is counted (the epoch is not redone; the
// next epoch starts from the solver's last good solution).
//
// Memory: the store (capacity per satellite fixed at construction), the
// solver and the solution history are allocated by the constructor;
// on_observations() and the ephemeris handlers allocate nothing.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "gici/core/gnss_nav.hpp"
#include "gici/core/gnss_obs.hpp"
#include "gici/drivers/tersus/oem4_decoder.hpp"
#include "gici/estimator/gnss/ephemeris_store.hpp"
#include "gici/estimator/gnss/spp.hpp"

namespace gici::fw {

inline constexpr std::size_t kSppStatusCount = 5;  // gnss::SppStatus values

// One epoch's solution as the firmware keeps it.
struct EpochSolution {
  GpsTime time;
  gnss::SppStatus status = gnss::SppStatus::kTooFewSatellites;
  Eigen::Vector3d position_ecef_m = Eigen::Vector3d::Zero();
  int num_satellites = 0;
  int num_excluded = 0;  // satellites removed by fault exclusion
  SatId first_excluded;  // the first of them
};

struct SppStageCounts {
  std::uint64_t epochs = 0;
  std::uint64_t solved = 0;
  std::uint64_t failed = 0;
  std::array<std::uint64_t, kSppStatusCount> by_status{};
  std::uint64_t kepler_ephemerides = 0;
  std::uint64_t glonass_ephemerides = 0;
  std::uint64_t ephemerides_refused = 0;  // invalid satellite (the store's reject)
  std::uint64_t iono_updates = 0;
  std::uint64_t over_budget = 0;
  std::int64_t solve_ns_max = 0;
  std::int64_t solve_ns_total = 0;
  std::uint64_t history_full = 0;  // solutions not kept (history capacity reached)
  // Fault detection and exclusion (the solver's chi-square test).
  std::uint64_t epochs_with_exclusion = 0;
  std::uint64_t satellites_excluded = 0;
  EpochSolution last;
  bool has_last = false;
};

class SppStage final : public drivers::tersus::Oem4LogHandler {
 public:
  // ephemerides_per_satellite: store capacity (gici-pos uses 128: Galileo
  // I/NAV and F/NAV every 10 min over its 4 h look-ahead). history: how many
  // epoch solutions are kept for the report and tests (0: none).
  SppStage(const gnss::SppConfig& config, std::size_t ephemerides_per_satellite,
           std::size_t history, std::int64_t budget_ns);

  void on_observations(const ObsEpoch& epoch, const drivers::tersus::Oem4Frame& frame) override;
  void on_kepler_ephemeris(const KeplerEphemeris& eph,
                           const drivers::tersus::Oem4Frame& frame) override;
  void on_glonass_ephemeris(const GlonassEphemeris& eph,
                            const drivers::tersus::Oem4Frame& frame) override;
  void on_iono_utc(const IonoUtcParams& params, const drivers::tersus::Oem4Frame& frame) override;

  [[nodiscard]] const SppStageCounts& counts() const noexcept { return counts_; }
  [[nodiscard]] const std::vector<EpochSolution>& history() const noexcept { return history_; }
  // The newest epoch's whole solution (velocity, covariance ...).
  [[nodiscard]] const gnss::SppSolution& last_solution() const noexcept { return last_solution_; }

 private:
  gnss::EphemerisStore store_;
  gnss::BroadcastStates states_;
  gnss::SppSolver solver_;
  IonoUtcParams iono_;
  std::int64_t budget_ns_;
  std::size_t history_capacity_;
  std::vector<EpochSolution> history_;
  gnss::SppSolution last_solution_;
  SppStageCounts counts_;
};

// The SPP configuration the firmware runs: gici-pos's defaults (GPS, GLONASS,
// Galileo, BeiDou; 15 degree mask; single frequency; fault exclusion on).
gnss::SppConfig firmware_spp_config();

}  // namespace gici::fw
