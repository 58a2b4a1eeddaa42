// Replay of RINEX 3 observations and broadcast navigation as the Tersus
// receiver's OEM4 byte stream (hardware-in-loop replay of raw GNSS data).
//
// Each observation epoch becomes one burst on the receiver UART, scheduled at
//   t_ns = start_ns + latency_ns + (epoch time - origin)
// holding, in this order: the IONUTC log (first burst only, when the files
// carry GPS Klobuchar coefficients), one ephemeris log for every broadcast
// ephemeris that has become due since the previous epoch, and the epoch's
// RANGE log (43). An ephemeris is due at epoch t once its reference time toe
// is no later than t + lookahead_s[system] (the RINEX file holds what a
// receiver would decode only later; this is the look-ahead a post-processor
// gives itself, so the firmware sees the same ephemerides gici-pos does).
// Logs: GPSEPHEM (GPS), GALEPHEMERIS (Galileo I/NAV and F/NAV), BDSEPHEMERIS
// (BeiDou), GLOEPHEMERIS (GLONASS); QZSS, SBAS and NavIC have no log the
// encoders write and are counted in ephemerides_not_encoded. Header times:
// the epoch time (FINESTEERING).
//
// RANGE carries pseudorange and carrier phase as doubles (exact), Doppler,
// C/N0 and lock time as floats, so a decoded epoch equals the RINEX epoch
// exactly in code and phase and to float precision (24 bits) in Doppler and
// C/N0. Signals without a NovAtel signal type are left out (counted).
// RINEX has no lock time: 0 is sent (as a receiver that just locked).
//
// Planning reads the files and builds the whole byte stream in memory (the
// ReplayPlan of receiver_replay.hpp): it allocates; replay itself does not.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "gici/core/gnss_nav.hpp"
#include "gici/core/ids.hpp"
#include "gici/core/result.hpp"
#include "gici/core/time.hpp"
#include "gici/replay/receiver_replay.hpp"

namespace gici::replay {

// Faults the plan injects (fault-injection replays; see replay_manifest.hpp).
struct ReplayOutage {
  GpsTime begin;  // epochs in [begin, end) carry a RANGE log with no observations
  GpsTime end;
};
struct ReplayPseudorangeBias {
  SatId sat;
  double metres = 0.0;  // added to every pseudorange of the satellite
  GpsTime begin;        // in [begin, end)
  GpsTime end;
};

// Late messages: each epoch in [begin, end) reaches the UART late by a delay
// drawn uniformly from [min_delay_ns, max_delay_ns] (std::mt19937_64 seeded
// with `seed`, one draw per epoch of the window, so a plan repeats exactly).
// The whole epoch is late: its TIME log with its RANGE log and ephemerides.
// Delays beyond the epoch interval make an epoch arrive after newer ones.
struct ReplayLateEpochs {
  GpsTime begin;
  GpsTime end;
  std::int64_t min_delay_ns = 0;
  std::int64_t max_delay_ns = 0;
  std::uint64_t seed = 1;
};

// The rover's antenna displaced (position_jump): from `begin` on the
// observations are those of an antenna moved by `enu_m` (east, north, up,
// at the observation file's APPROX POSITION XYZ r): each satellite's
// pseudoranges and carrier phases change by |r_s - (r + d)| - |r_s - r| (in
// cycles: over the signal's wavelength), d the displacement in ECEF and r_s
// the satellite's position at the signal's transmit time, from
// RinexReplayOptions::satellite_position. Doppler is left as it is (a step,
// not a motion). Later jumps add to earlier ones.
struct ReplayAntennaJump {
  GpsTime begin;
  std::array<double, 3> enu_m{};
};
// A satellite's position (ECEF, m) at a GPS time; nullopt: not known.
using SatellitePositionFn = std::function<std::optional<Eigen::Vector3d>(SatId, GpsTime)>;

struct RinexReplayOptions {
  std::int64_t start_ns = 1'000'000'000;
  std::int64_t latency_ns = 20'000'000;
  // GPS time mapped to start_ns; nullopt: the first epoch of the file.
  std::optional<GpsTime> origin;
  // Ephemeris look-ahead by GnssSystem (s); the defaults are the broadcast
  // validity windows the estimator selects with (estimator/gnss
  // ephemeris_validity_s; the firmware passes those).
  std::array<double, kNumSystems> lookahead_s{7200.0, 1800.0, 14400.0, 7200.0,
                                              7200.0, 360.0,  7200.0};
  std::size_t max_epochs = 0;  // 0: all
  // A TIME log (ONTIME 1, FINESTEERING, clock offset 0 VALID) for every whole
  // GPS second from the first epoch to the last, sent time_log_latency_ns
  // after that second (before the epoch's own logs): what the receiver sends
  // with its PPS, and what the firmware's PPS clock model pairs the edges with.
  bool time_logs = false;
  std::int64_t time_log_latency_ns = 10'000'000;
  // A GNSS outage: the receiver keeps its clock (TIME logs, PPS) but tracks
  // nothing; its RANGE log has no observations.
  std::vector<ReplayOutage> outages;
  std::vector<ReplayPseudorangeBias> biases;
  std::vector<ReplayLateEpochs> late;
  std::vector<ReplayAntennaJump> jumps;
  SatellitePositionFn satellite_position;  // required with jumps (the caller's orbit code)
};

struct RinexReplayStats {
  std::uint64_t epochs = 0;
  std::uint64_t signals = 0;           // RANGE records sent
  std::uint64_t signals_left_out = 0;  // signals without a NovAtel signal type
  std::uint64_t epochs_left_out = 0;   // epochs with no signal left (no RANGE log)
  std::uint64_t ephemerides = 0;       // ephemeris logs sent
  std::uint64_t ephemerides_not_encoded = 0;
  std::uint64_t ephemerides_after_end = 0;  // never due before the last epoch
  bool ionutc = false;
  std::uint64_t time_logs = 0;          // TIME logs sent (RinexReplayOptions::time_logs)
  std::uint64_t outage_epochs = 0;      // epochs sent without observations (outages)
  std::uint64_t biased_signals = 0;     // pseudoranges biased (biases)
  std::uint64_t late_epochs = 0;        // epochs sent late (late)
  std::uint64_t overtaken_epochs = 0;   // epochs sent after a newer one
  std::int64_t max_delay_ns = 0;        // largest delay drawn
  std::uint64_t jumped_signals = 0;     // signals of the displaced antenna (jumps)
  std::uint64_t jump_sats_unknown = 0;  // satellites left as they were: no position for them
  GpsTime first_epoch;
  GpsTime last_epoch;
};

// `obs_path`: RINEX 2/3 or CRINEX, gzip or not; `nav_paths`: RINEX navigation
// files. Errors name the file and the reason (unreadable file, a bad record,
// epochs going backwards, a value the RANGE log cannot hold; jumps without
// satellite_position or without the file's APPROX POSITION XYZ).
Result<ReplayPlan> plan_rinex_replay(const std::string& obs_path,
                                     const std::vector<std::string>& nav_paths,
                                     const RinexReplayOptions& options,
                                     RinexReplayStats* stats = nullptr);

// IONUTC (8) frame of GPS Klobuchar coefficients and the GPS-UTC parameters
// (zeros where the files lack them). Returns the frame length.
Result<std::size_t> encode_ionutc(const IonoUtcParams& params, GpsTime time,
                                  std::span<std::uint8_t> out) noexcept;

}  // namespace gici::replay
