// Simulated GNSS observations of the real satellites of a navigation file.
//
// For one receiver (rover or base) and one epoch with receiver time tag t
// (GPST, whole epochs of the interval), per satellite and signal:
//   true reception time   t_r = t - dt_r                 (receiver clock bias)
//   light time            t_s = t_r - rho / c, iterated, satellite state at t_s
//                         from its broadcast ephemeris (estimator/gnss)
//   geometric range       rho = |Rz(-w rho/c) x_s(t_s) - x_r(t_r)|  (Sagnac by rotation)
//   code   P = rho + c (dt_r - dt_s) + c gd + T + I_f + m_P + e_P (+ NLOS excess)
//   phase  L = (rho + c (dt_r - dt_s) + T - I_f + m_L + e_L (+ NLOS excess)) / lambda + N
//   Doppler D = -(d/dt [rho - c dt_s + T - I_f] + c d(dt_r)/dt) / lambda + e_D
// with dt_s the broadcast clock with its relativistic term, gd the broadcast
// group delay of the band (broadcast_group_delay_s: GPS/QZSS TGD, Galileo
// I/NAV BGD E1/E5b; 0 for E5a), T the Saastamoinen delay with Niell mapping
// (atmosphere.hpp tropo_delay_m), I_f the GPS Klobuchar delay scaled by
// (f_L1 / f)^2 (one ionosphere for every system), m a first-order Gauss-Markov
// multipath per satellite and signal, e white noise. Noise and multipath
// scale with the signal: sigma = sigma_45 * 10^((45 - C/N0) / 20), and
// C/N0 = 30 + 20 sin(el) dB-Hz (+ band offset: band 2 -3 dB, bands 5 and 7
// +2 dB) minus the scene's attenuation, with 0.5 dB noise. Signals below the
// tracking threshold, below the elevation mask, behind a wall (not NLOS) or
// in an outage are not tracked; a signal tracked again starts with a new
// random integer ambiguity and its LLI set. Cycle slips: at
// `slip_rate_per_hour` per signal, a jump of 1..20 cycles, LLI set with
// probability `slip_lli_probability` (else silent).
//
// Receiver clock: a TCXO two-state model, bias and drift driven by white
// frequency noise q1 = h0 / 2 and random-walk frequency noise
// q2 = 2 pi^2 h_-2 (Allan coefficients; defaults h0 = 2e-19, h_-2 = 2e-20,
// a typical TCXO). No millisecond clock jumps (a steered clock).
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "gici/core/geodesy.hpp"
#include "gici/core/gnss_nav.hpp"
#include "gici/core/gnss_obs.hpp"
#include "gici/core/ids.hpp"
#include "gici/estimator/gnss/ephemeris_store.hpp"
#include "gici/scenario/random.hpp"
#include "gici/scenario/scene.hpp"

namespace gici::scenario {

struct ClockConfig {
  double initial_bias_s = -3.0e-4;
  double initial_drift_s_s = 4.0e-8;
  double h0 = 2e-19;
  double h_minus2 = 2e-20;
};

struct GnssErrorConfig {
  bool troposphere = true;  // the delays present in the observations
  bool ionosphere = true;
  bool noise = true;  // white noise on code, phase, Doppler and C/N0
  bool multipath = true;
  double code_sigma_m = 0.30;  // at 45 dB-Hz (bands 5 and 7: x 0.4; GPS 2W: x 1.5)
  double phase_sigma_m = 0.0015;
  double doppler_sigma_hz = 0.05;
  double cn0_sigma_db = 0.5;
  double multipath_code_m = 1.0;  // sigma = value * exp(-el / 20 deg)
  double multipath_phase_m = 0.01;
  double multipath_time_s = 30.0;  // correlation time
  double slip_rate_per_hour = 0.5;
  double slip_lli_probability = 0.9;
  double elevation_mask_deg = 5.0;
  double tracking_threshold_dbhz = 26.0;
};

// Signals per system (RINEX codes), e.g. GPS {1C, 2W, 5Q}.
struct SignalSet {
  GnssSystem system = GnssSystem::kGps;
  std::vector<SignalCode> signals;
};
std::vector<SignalSet> default_signal_sets();

// Where the receiver antenna is at a true time.
struct AntennaState {
  Eigen::Vector3d p_ecef_m = Eigen::Vector3d::Zero();
  double heading_rad = 0.0;  // for the canyon geometry
  double distance_m = 0.0;   // driven (canyon blocks)
  double t_s = 0.0;          // since the scenario start (outages)
};
using AntennaAt = std::function<AntennaState(GpsTime)>;

// What happened to the satellites of one epoch.
struct EpochCounts {
  int above_mask = 0;  // above the elevation mask
  int line_of_sight = 0;
  int nlos = 0;            // received by reflection
  int blocked = 0;         // behind a wall, not received
  int attenuated_out = 0;  // every signal below the tracking threshold
  int tracked = 0;         // satellites in the epoch
  bool outage = false;
};

class GnssReceiverSim {
 public:
  // `sats`: the satellites to simulate (those with ephemerides); iono: GPS
  // Klobuchar coefficients (nullptr: no ionosphere in the data).
  GnssReceiverSim(std::string name, const gnss::EphemerisStore& store,
                  std::optional<KlobucharParams> iono, std::vector<SatId> sats,
                  std::vector<SignalSet> signals, GnssErrorConfig errors, ClockConfig clock,
                  SceneProfile scene, std::uint64_t seed);

  // One epoch at receiver time `tag`; epochs must come in time order. An
  // epoch with no satellite (outage) comes back empty.
  Status simulate(GpsTime tag, const AntennaAt& antenna, ObsEpoch& out, EpochCounts* counts);

  // The receiver clock bias (s) at the last epoch.
  [[nodiscard]] double clock_bias_s() const noexcept { return clock_bias_s_; }
  [[nodiscard]] double clock_drift_s_s() const noexcept { return clock_drift_s_s_; }
  // The integer ambiguity (cycles) of a tracked signal at the last epoch
  // (nullopt: not simulated or not tracked): the truth for tests of
  // ambiguity resolution.
  [[nodiscard]] std::optional<std::int64_t> ambiguity_cycles(SatId sat,
                                                             SignalCode code) const noexcept;
  // The ephemerides used so far (for the navigation file written with the data).
  [[nodiscard]] const std::vector<const KeplerEphemeris*>& used_ephemerides() const noexcept {
    return used_;
  }

 private:
  struct Track {
    bool tracking = false;
    std::int64_t ambiguity = 0;
    bool pending_lli = false;
    double multipath_code = 0.0;
    double multipath_phase = 0.0;
    bool mp_started = false;
  };
  struct SatTrack {
    std::array<Track, kMaxSignalsPerSat> signals{};
    bool blocked = false;
    bool nlos = false;
    double nlos_bias_m = 0.0;
    double foliage_factor = 1.0;
  };
  void step_clock(GpsTime tag);

  std::string name_;
  const gnss::EphemerisStore* store_;
  std::optional<KlobucharParams> iono_;
  std::vector<SatId> sats_;
  std::vector<SignalSet> signals_;
  GnssErrorConfig errors_;
  ClockConfig clock_config_;
  SceneProfile scene_;
  std::vector<SatTrack> tracks_;  // aligned with sats_
  Rng noise_rng_, mp_rng_, amb_rng_, slip_rng_, clock_rng_, scene_rng_;
  std::optional<GpsTime> last_tag_;
  double clock_bias_s_ = 0.0;
  double clock_drift_s_s_ = 0.0;
  std::vector<const KeplerEphemeris*> used_;
};

}  // namespace gici::scenario
