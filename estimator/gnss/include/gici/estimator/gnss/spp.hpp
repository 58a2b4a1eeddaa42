// Single point positioning: weighted least squares on pseudoranges from
// broadcast ephemerides, with one receiver clock per system (inter-system
// biases), Doppler velocity and clock drift, DOPs, fault detection and
// exclusion, and protection levels.
//
// Measurement model for satellite s of system k (all in metres):
//   P_s - c*b_s = |r_s(t_tx) - r| + sagnac + c*dt_k - c*dt_s + T_s + I_s + e
// with b_s the group delay of the signal relative to the broadcast clock's
// reference (GPS/QZSS TGD scaled by (f_L1/f)^2; Galileo BGD of the E1/E5a or
// E1/E5b pair; BeiDou TGD1 on B1I, TGD2 on B2I, none on B3I), T_s the Niell-
// mapped Saastamoinen troposphere, I_s the broadcast ionosphere on single
// frequency (GPS Klobuchar for GPS, QZSS, Galileo and GLONASS, BeiDou's own
// for BeiDou, scaled by (f_ref/f)^2) or removed by the ionosphere-free
// combination on two frequencies. QZSS and SBAS share the GPS clock.
//
// Weights: sigma^2 = F_sys * (a^2 + b^2 / sin^2(el)) (x 9 for the
// ionosphere-free combination) + the broadcast orbit/clock variance + the
// model variances of the ionosphere (a fraction of its delay) and troposphere.
//
// Fault detection: the weighted sum of squared residuals is compared with the
// chi-square quantile at 1 - p_fa for n - m degrees of freedom; on failure the
// measurement with the largest standardised residual is excluded and the
// epoch solved again, up to max_exclusions times while redundancy remains.
// Protection levels (weighted RAIM, Walter & Enge 1995): for each
// measurement i the slope |S_ui| sigma_i / sqrt(1 - (HS)_ii); PL = max slope *
// sqrt(threshold) + K_md * sigma_axis, with K_md the normal quantile of
// 1 - p_md.
//
// Everything is sized at compile time (kMaxSatsPerEpoch rows): solve()
// allocates nothing.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>

#include "gici/core/gnss_nav.hpp"
#include "gici/core/gnss_obs.hpp"
#include "gici/core/ids.hpp"
#include "gici/estimator/gnss/ephemeris_store.hpp"
#include "gici/estimator/gnss/satellite_states.hpp"

namespace gici::gnss {

enum class SppFrequencies : std::uint8_t { kSingle, kIonosphereFree };

struct SppConfig {
  std::array<bool, kNumSystems> systems{true, true, true, true, true, false, false};
  double elevation_mask_rad = 15.0 * 3.14159265358979323846 / 180.0;
  double cn0_mask_dbhz = 0.0;
  SppFrequencies frequencies = SppFrequencies::kSingle;
  // Code noise model sigma^2 = a^2 + b^2 / sin^2(el) (m).
  double code_sigma_a_m = 0.3;
  double code_sigma_b_m = 0.3;
  // Per-system factor on the variance (GPS, GLONASS, Galileo, BeiDou, QZSS, SBAS, NavIC).
  std::array<double, kNumSystems> system_variance_factor{1.0, 2.25, 1.0, 1.0, 1.0, 9.0, 1.0};
  // Model error of the broadcast ionosphere, as a fraction of its delay, and
  // of the troposphere at the zenith (grows as 1 / (sin(el) + 0.1)).
  double iono_model_fraction = 0.3;
  double tropo_model_sigma_m = 0.1;
  int max_iterations = 10;
  double convergence_m = 1e-4;
  bool fault_exclusion = true;
  int max_exclusions = 4;
  double probability_false_alarm = 1e-3;
  double probability_missed_detection = 1e-3;
  double max_gdop = 30.0;
  bool doppler_velocity = true;
};

// Why a satellite of the epoch did not enter the solution (counted per epoch
// and over a run).
enum class SppReject : std::uint8_t {
  kSystemDisabled,
  kNoSignal,      // no pseudorange on the configured band(s)
  kNoEphemeris,   // no valid, healthy ephemeris at the epoch
  kBadOrbit,      // the orbit computation failed
  kLowElevation,  // below the elevation mask (after the first iteration)
  kLowCn0,
  kExcluded,      // removed by fault detection and exclusion
  kNoBaseSignal,  // differential: the base has no pseudorange on the same signal
  kCount,
};
inline constexpr std::size_t kNumSppRejects = static_cast<std::size_t>(SppReject::kCount);
std::string_view to_string(SppReject reason) noexcept;

enum class SppStatus : std::uint8_t {
  kOk,
  kTooFewSatellites,  // fewer measurements than unknowns
  kNotConverged,
  kHighDop,
  kFaultNotExcluded,  // the chi-square test still fails after the allowed exclusions
};
std::string_view to_string(SppStatus status) noexcept;

struct Dops {
  double gdop = 0.0, pdop = 0.0, hdop = 0.0, vdop = 0.0, tdop = 0.0;
};

struct SppSolution {
  GpsTime time;
  SppStatus status = SppStatus::kTooFewSatellites;
  Eigen::Vector3d position_ecef_m = Eigen::Vector3d::Zero();
  Eigen::Matrix3d position_cov_ecef_m2 = Eigen::Matrix3d::Zero();
  bool has_velocity = false;
  Eigen::Vector3d velocity_ecef_m_s = Eigen::Vector3d::Zero();
  double clock_drift_m_s = 0.0;
  // Receiver clock per system (m); systems without measurements are absent.
  std::array<double, kNumSystems> clock_m{};
  std::array<bool, kNumSystems> has_clock{};
  Dops dops;
  int num_satellites = 0;  // used in the final solution
  int iterations = 0;
  double chi_square = 0.0;  // weighted sum of squared residuals
  double chi_square_threshold = 0.0;
  double residual_rms_m = 0.0;
  double hpl_m = 0.0;
  double vpl_m = 0.0;
  std::array<std::uint16_t, kNumSppRejects> rejects{};
  // Satellites removed by fault exclusion, in order.
  std::array<SatId, 8> excluded{};
  int num_excluded = 0;

  [[nodiscard]] bool ok() const noexcept { return status == SppStatus::kOk; }
};

// Receiver clock groups of the measurements below: 0 GPS (with QZSS and
// SBAS), 1 GLONASS, 2 Galileo, 3 BeiDou, 4 NavIC.
inline constexpr int kSppClockGroups = 5;

// One satellite's corrected code and Doppler measurement, for estimators
// that carry the receiver position themselves (tight coupling):
//   pseudorange_m  = P - c b_s + c dt_s - T - I
//                  = |r_s - r| + sagnac + c dt_r[clock] + e
//   range_rate_m_s = -lambda D + c ddt_s = u . (v_s - v_r) + c ddt_r + e
// with the troposphere T and the broadcast ionosphere I (single frequency)
// modelled at the given position, as the SPP solver models them.
struct CodeMeasurement {
  SatId sat;
  int clock = 0;
  Eigen::Vector3d sat_position_m = Eigen::Vector3d::Zero();  // at transmission, ECEF at reception
  Eigen::Vector3d sat_velocity_m_s = Eigen::Vector3d::Zero();
  double pseudorange_m = 0.0;
  double variance_m2 = 0.0;  // the SPP weight model (noise, orbit, atmosphere)
  bool has_range_rate = false;
  double range_rate_m_s = 0.0;
  double elevation_rad = 0.0;
  double cn0_dbhz = 0.0;
};

struct CodeMeasurements {
  GpsTime time;
  int count = 0;
  std::array<CodeMeasurement, kMaxSatsPerEpoch> items{};
  std::array<std::uint16_t, kNumSppRejects> rejects{};  // left out, by reason
};

class SppSolver {
 public:
  explicit SppSolver(const SppConfig& config = {});

  // Solves one epoch. `iono` gives the broadcast ionosphere coefficients.
  // The previous solution (if ok) seeds the iteration.
  SppSolution solve(const ObsEpoch& epoch, const EphemerisStore& nav,
                    const IonoUtcParams& iono) noexcept;
  // The same with the satellite states of any source (broadcast, precise).
  SppSolution solve(const ObsEpoch& epoch, const SatelliteStateSource& states,
                    const IonoUtcParams& iono) noexcept;

  // Code differential positioning (RTD/DGNSS) against a base at a known
  // position: for every satellite with the same signal at both receivers,
  //   P_r - P_b + rho_b = rho_r + c (dt_r - dt_b) + (T_r - T_b) + noise,
  // i.e. satellite orbit and clock, ionosphere and most of the troposphere
  // cancel; the per-system receiver clocks absorb the base clock, so this is
  // the double difference in an undifferenced parameterisation. The base
  // epoch may be older than the rover's (its age is the caller's business).
  SppSolution solve_differential(const ObsEpoch& rover, const ObsEpoch& base,
                                 const Eigen::Vector3d& base_position_ecef_m,
                                 const EphemerisStore& nav, const IonoUtcParams& iono) noexcept;
  SppSolution solve_differential(const ObsEpoch& rover, const ObsEpoch& base,
                                 const Eigen::Vector3d& base_position_ecef_m,
                                 const SatelliteStateSource& states,
                                 const IonoUtcParams& iono) noexcept;

  // The epoch's measurements (the configured systems, signals and masks)
  // corrected at `position` (ECEF, m; it sets the elevations and the
  // atmosphere: a few metres off changes nothing). Allocates nothing.
  void measurements(const ObsEpoch& epoch, const SatelliteStateSource& states,
                    const IonoUtcParams& iono, const Eigen::Vector3d& position,
                    CodeMeasurements* out) const noexcept;

  [[nodiscard]] const SppConfig& config() const noexcept { return config_; }

 private:
  SppConfig config_;
  SppSolution solve_impl(const ObsEpoch& epoch, const ObsEpoch* base,
                         const Eigen::Vector3d* base_position, const SatelliteStateSource& nav,
                         const IonoUtcParams& iono) noexcept;
  bool have_previous_ = false;
  Eigen::Vector3d previous_position_ = Eigen::Vector3d::Zero();
};

}  // namespace gici::gnss
