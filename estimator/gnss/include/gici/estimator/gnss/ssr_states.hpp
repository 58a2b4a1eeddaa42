// Satellite states from broadcast ephemerides corrected by state-space
// representation (SSR) corrections (gici/core/ssr.hpp): RTCM 10403.3
// section 3.5.13 messages 1057-1068 / 1240-1263 and IGS SSR (4076).
//
// Store: per satellite the latest orbit, clock and high-rate clock
// correction, code biases and (IGS SSR) phase biases, each with its epoch t0, update interval, IOD
// SSR, provider and solution (and the orbit's ephemeris IOD). Fixed size
// (kMaxSatellites records): add() allocates nothing. A message of another
// provider/solution than the first one seen is dropped and counted (mixing
// two solutions' orbits and clocks is wrong); an older epoch than the one
// held is dropped and counted.
//
// Application at a time t (GPST, the signal's transmission time):
//   ephemeris: the broadcast ephemeris whose issue of data equals the orbit
//     correction's IOD (GPS/QZSS IODE, Galileo IODnav, BeiDou IOD) -
//     EphemerisStore::select_kepler_iod(), not the newest one; none:
//     kNotFound, counted (no_iod_match).
//   orbit: dO(t) = dO + dO_dot (t - t0) in the radial / along-track /
//     cross-track frame of the broadcast position r and velocity v (ECEF):
//       e_along = v / |v|,  e_cross = r x v / |r x v|,  e_radial = e_along x e_cross
//       dX = e_radial dO_r + e_along dO_a + e_cross dO_c,   X = X_broadcast - dX
//     (a positive radial correction moves the satellite towards the Earth).
//   clock: dC(t) = C0 + C1 (t - t0) + C2 (t - t0)^2 (+ the high-rate clock,
//     when its IOD SSR matches), dt_sat = dt_broadcast + dC / c, i.e.
//     t_satellite = t_broadcast - dC / c of 10403.3 with a positive dt_sat
//     meaning the satellite clock ahead. The broadcast clock's relativistic
//     term stays in.
//   t0: the message epoch (DF385/DF386/IDF003). 10403.3 defines t0 as the
//     epoch plus half the update interval; this store and the generator
//     (ssr_generator.hpp) both use the epoch itself, as the common decoders
//     do. Against a stream that follows the half-interval text the difference
//     is dO_dot x interval / 2 (mm at 5 s).
//   code biases: "to be added to the pseudorange" (10403.3 DF383): the
//     corrected code is P + b; states() reports them as group delays -b / c
//     (SatelliteStateSource convention P - c gd), for the first bias of the
//     requested band; a band without a bias takes the broadcast TGD/BGD of
//     the ephemeris select_kepler() picks for the request's Galileo message
//     (as PreciseStates does).
// Reference point: RTCM SSR corrections give the ionosphere-free antenna
// phase centre of the broadcast orbit (taken here as GPS/QZSS L1/L2,
// Galileo E1/E5a, BeiDou B1I/B3I: ssr_if_bands()); IGS SSR corrections
// give the centre of mass (igs_ssr_v1, 4.1). corrected_state() returns the
// point the corrections define; centre_of_mass_state() removes the ANTEX
// ionosphere-free offset from an APC state (or none for IGS), and
// antenna_state() adds the requested bands' offset to a CoM.
// Ages: a correction is used while |t - t0| <= max_age_intervals x its
// update interval + age_margin_s; older: kNotFound, counted (stale_orbit,
// stale_clock); orbit and clock of different IOD SSR: kNotFound, counted
// (iod_ssr_mismatch).
// Only the Kepler systems (GPS, Galileo, QZSS, BeiDou) are applied: GLONASS
// and SBAS corrections are stored but states are kNotFound (counted
// unsupported_system).
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <optional>

#include "gici/core/antenna_model.hpp"
#include "gici/core/ids.hpp"
#include "gici/core/result.hpp"
#include "gici/core/ssr.hpp"
#include "gici/core/time.hpp"
#include "gici/estimator/gnss/ephemeris_store.hpp"
#include "gici/estimator/gnss/precise_orbit.hpp"
#include "gici/estimator/gnss/satellite_states.hpp"

namespace gici::gnss {

enum class SsrReference : std::uint8_t {
  kAntennaPhaseCentre,  // RTCM SSR: ionosphere-free APC, as the broadcast orbit
  kCentreOfMass,        // IGS SSR
};

struct SsrStatesOptions {
  double max_age_intervals = 2.0;
  double age_margin_s = 5.0;
  // Which broadcast record a Galileo correction refers to.
  GalileoNav galileo = GalileoNav::kInav;
  MissingAntenna missing_antenna = MissingAntenna::kReject;
  // Orbit and clock variance reported with each state (m^2): 0.1 m.
  double variance_m2 = 0.01;
};

struct SsrCounts {
  // add()
  std::uint64_t messages = 0;
  std::uint64_t satellites = 0;
  std::uint64_t other_solution = 0;    // messages of another provider/solution: dropped
  std::uint64_t older_epoch = 0;       // satellite records older than the one held
  std::uint64_t unsupported_kind = 0;  // URA: not applied (messages)
  // Lookups that gave kNotFound, by reason.
  std::uint64_t no_orbit = 0;
  std::uint64_t no_clock = 0;
  std::uint64_t stale_orbit = 0;
  std::uint64_t stale_clock = 0;
  std::uint64_t iod_ssr_mismatch = 0;
  std::uint64_t no_iod_match = 0;
  std::uint64_t unsupported_system = 0;
  std::uint64_t no_antenna = 0;
};

// The correction of one satellite at t (for tests and the statistics).
struct SsrCorrection {
  int iod = 0;                   // the ephemeris' issue it refers to
  Eigen::Vector3d orbit_rac_m;   // dO(t): radial, along, cross
  Eigen::Vector3d orbit_ecef_m;  // dX (subtracted from the broadcast position)
  double clock_m = 0.0;          // dC(t)
  SsrReference reference = SsrReference::kAntennaPhaseCentre;
};

// dX of a radial/along/cross correction for a satellite at r with velocity v.
Eigen::Vector3d ssr_rac_to_ecef(const Eigen::Vector3d& r_ecef_m, const Eigen::Vector3d& v_ecef_m_s,
                                const Eigen::Vector3d& rac_m) noexcept;
// The bands of the ionosphere-free pair whose antenna phase centre RTCM SSR
// corrections of a system refer to (here: GPS/QZSS 1/2, Galileo 1/5,
// BeiDou 2/6).
std::array<int, 2> ssr_if_bands(GnssSystem system) noexcept;
// The inverse: the radial/along/cross components of an ECEF vector.
Eigen::Vector3d ssr_ecef_to_rac(const Eigen::Vector3d& r_ecef_m, const Eigen::Vector3d& v_ecef_m_s,
                                const Eigen::Vector3d& ecef_m) noexcept;

class SsrStates final : public CentreOfMassSource {
 public:
  // broadcast and antennas must outlive this; antennas may be null (then
  // centre_of_mass_state() follows options.missing_antenna).
  SsrStates(const EphemerisStore& broadcast, const AntennaSet* antennas,
            SsrStatesOptions options = {}) noexcept;

  // One decoded message; allocates nothing.
  void add(const SsrMessage& message) noexcept;

  // The broadcast ephemeris + correction at t, at the reference point of the
  // corrections; `correction` (optional) receives what was applied.
  [[nodiscard]] Result<SatState> corrected_state(
      SatId sat, GpsTime t, SsrCorrection* correction = nullptr) const noexcept;
  [[nodiscard]] Result<SatState> centre_of_mass_state(SatId sat, GpsTime t) const noexcept override;
  [[nodiscard]] Result<Eigen::Vector3d> antenna_offset_ecef_m(SatId sat, GpsTime t,
                                                              const Eigen::Vector3d& com_ecef_m,
                                                              int band1,
                                                              int band2) const noexcept override;
  [[nodiscard]] Result<SatState> antenna_state(SatId sat, GpsTime t, int band1,
                                               int band2) const noexcept;

  Status states(const StateRequest& request, StateResult& out) const noexcept override;
  [[nodiscard]] std::optional<int> glonass_channel(SatId sat) const noexcept override {
    return broadcast_->glonass_channel(sat);
  }

  // The code bias of `code` in the satellite's fresh code-bias record at t
  // (m, "to be added to the pseudorange"): kFound, kNoSignal (a fresh record
  // without this signal) or kNoRecord (none, or too old).
  enum class BiasLookup : std::uint8_t { kFound, kNoSignal, kNoRecord };
  BiasLookup code_bias_m(SatId sat, SignalCode code, GpsTime t, double* bias_m) const noexcept;
  // True once a code-bias message of `system` has been added.
  [[nodiscard]] bool has_code_biases(GnssSystem system) const noexcept {
    return code_bias_systems_[static_cast<std::size_t>(system)];
  }
  // The same for the phase biases (IGS SSR; m, "to be added to the phase").
  BiasLookup phase_bias_m(SatId sat, SignalCode code, GpsTime t, double* bias_m) const noexcept;
  [[nodiscard]] bool has_phase_biases(GnssSystem system) const noexcept {
    return phase_bias_systems_[static_cast<std::size_t>(system)];
  }

  [[nodiscard]] const SsrCounts& counts() const noexcept { return counts_; }
  [[nodiscard]] const SsrStatesOptions& options() const noexcept { return options_; }

 private:
  struct Stamp {
    bool valid = false;
    GpsTime t0;
    double interval_s = 0.0;
    std::uint8_t iod_ssr = 0;
  };
  struct Record {
    Stamp orbit;
    SsrReference reference = SsrReference::kAntennaPhaseCentre;
    int iod = 0;
    std::array<double, 3> orbit_m{};
    std::array<double, 3> orbit_rate_m_s{};
    Stamp clock;
    std::array<double, 3> clock_c{};
    Stamp high_rate;
    double high_rate_m = 0.0;
    Stamp bias;
    std::uint8_t num_biases = 0;
    std::array<SsrCodeBias, kSsrMaxBiases> biases{};
    Stamp phase_bias;
    std::uint8_t num_phase_biases = 0;
    std::array<SsrPhaseBias, kSsrMaxBiases> phase_biases{};
  };
  bool fresh(const Stamp& s, GpsTime t) const noexcept;
  const Record* record(SatId sat) const noexcept;

  const EphemerisStore* broadcast_;
  const AntennaSet* antennas_;
  SsrStatesOptions options_;
  bool has_solution_ = false;
  std::uint16_t provider_ = 0;
  std::uint8_t solution_ = 0;
  std::array<Record, kMaxSatellites> records_{};
  std::array<bool, kNumSystems> code_bias_systems_{};
  std::array<bool, kNumSystems> phase_bias_systems_{};
  mutable SsrCounts counts_;
};

}  // namespace gici::gnss
