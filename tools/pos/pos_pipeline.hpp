// gici-pos: post-processing of observation and navigation files with the
// estimators of the project (the same objects the firmware runs).
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "gici/core/ids.hpp"
#include "gici/core/result.hpp"
#include "gici/estimator/gnss/ppp.hpp"
#include "gici/estimator/gnss/precise_orbit.hpp"
#include "gici/estimator/gnss/rtk.hpp"
#include "gici/estimator/gnss/spp.hpp"
#include "gici/solution/pos_file.hpp"

namespace gici::pos {

enum class Mode : std::uint8_t { kSpp, kRtd, kRtk, kPpp };

// pos: RTKLIB .pos; nmea: GGA, RMC and GST per solution; tum: TUM trajectory
// (GPST seconds, ENU about the base position in rtd mode, else about the
// first solution).
enum class OutputFormat : std::uint8_t { kPos, kNmea, kTum };

struct PosOptions {
  Mode mode = Mode::kSpp;
  std::vector<std::string> inputs;  // any order; types detected from content
  std::string output;
  gnss::SppConfig spp;
  // RTK (--mode rtk): systems, mask and frequencies follow spp's; kinematic
  // unless --static.
  gnss::RtkConfig rtk;
  // RTK: an ANTEX file with the rover's and the base's antennas (by the
  // headers' ANT # / TYPE): their phase-centre offsets are applied.
  std::string receiver_antex;
  // PPP (--mode ppp): one observation file, SP3 and clock files; the ANTEX
  // files (--antex, and --rcv-antex) give the satellite antennas and the
  // receiver antenna (by the header's ANT # / TYPE; its PCO and PCV); the
  // header's ANTENNA: DELTA H/E/N is applied. Mask, systems (GPS, Galileo)
  // and static/kinematic follow the options above.
  gnss::PppConfig ppp;
  double smoothing_s = 300.0;  // carrier smoothing window, 0 = off
  std::vector<SatId> excluded;
  // RTD: the base's position; absent = the base file's APPROX POSITION XYZ.
  std::optional<Eigen::Vector3d> base_position;
  double max_base_age_s = 30.0;
  // Precise products: with SP3 files, satellite states come from them (and
  // the clock files; the SP3 clocks for satellites the clock files lack),
  // with the satellite antenna offsets of the ANTEX files; the broadcast
  // ephemerides give only group delays and GLONASS channels.
  std::vector<std::string> sp3;
  std::vector<std::string> clock;
  std::vector<std::string> antex;
  // SSR (--ssr, --mode ppp): RTCM 3 SSR files; satellite states from the
  // broadcast ephemerides + these corrections (gnss::SsrStates) instead of
  // SP3/clock; the ANTEX files still give the receiver antenna and the
  // satellite offsets between the ionosphere-free phase centre the
  // corrections give and the centre of mass PPP models.
  std::vector<std::string> ssr;
  // Bias-SINEX files (--bias, --mode ppp / ppp-tc, with --sp3/--clk): the
  // satellite code and phase biases taken off the observations
  // (gnss::SignalBiasCorrection: OSB, or DSB to the clocks' reference
  // signals). With --ssr the stream's own code biases are applied instead.
  std::vector<std::string> bias;
  gnss::MissingAntenna missing_antenna = gnss::MissingAntenna::kReject;
  solution::PosFormat format;
  OutputFormat output_format = OutputFormat::kPos;
  // A progress bar on stderr (the caller decides: a terminal and no -q). The
  // rover file is read once ahead to count its epochs.
  bool progress = false;
  // spp: called after every epoch's solution (solved or not) with the epoch
  // as the solver saw it (smoothed, exclusions applied), the solver and the
  // satellite states -- the tight-coupling pipeline takes its measurements
  // here.
  std::function<void(const ObsEpoch& epoch, const gnss::SppSolution& solution,
                     const gnss::SppSolver& solver, const gnss::SatelliteStateSource& states,
                     const IonoUtcParams& iono)>
      on_spp_epoch;
  // rtk: a motion model for the RTK solver (tight coupling with an INS,
  // estimator/ins rtk_ins.hpp; null: constant velocity), a call before each
  // rover epoch's update (to feed the model the IMU up to that time) and one
  // after it with its solution (solved or not).
  gnss::RtkMotion* rtk_motion = nullptr;
  // ppp: a motion model for the PPP filter (tight coupling with an INS,
  // estimator/ins ppp_ins.hpp; null: kinematic white noise) and a call
  // before each epoch's update with the epoch's SPP solution (to feed the
  // model the IMU up to that time).
  gnss::PppMotion* ppp_motion = nullptr;
  std::function<Status(GpsTime t, const gnss::SppSolution& spp)> before_ppp_epoch;
  // Right after the PPP filter's update (nothing else between the two hooks).
  std::function<void(const gnss::PppSolution& solution)> after_ppp_epoch;
  std::function<Status(GpsTime t)> before_rtk_epoch;
  std::function<void(const gnss::RtkSolution& solution)> after_rtk_epoch;
};

enum class InputKind : std::uint8_t { kObservation, kNavigation };

struct RunSummary {
  std::string rover;
  std::string ssr_line;   // --ssr: files, messages and refused lookups (empty without)
  std::string bias_line;  // --bias: files and entries (empty without)
  std::string base;
  Eigen::Vector3d base_position = Eigen::Vector3d::Zero();
  bool base_position_from_header = false;
  std::uint64_t no_base_epoch = 0;  // rover epochs without a base epoch young enough
  std::vector<std::string> navigation;
  std::uint64_t epochs = 0;
  std::uint64_t solutions = 0;
  std::array<std::uint64_t, 5> by_status{};  // SppStatus
  std::array<std::uint64_t, gnss::kNumSppRejects> rejects{};
  // Epochs in which each reason left out at least one satellite.
  std::array<std::uint64_t, gnss::kNumSppRejects> epochs_with_reject{};
  // The first epochs without a solution (every one is counted in by_status
  // or no_base_epoch), with the reason, as the summary lists them.
  struct Unsolved {
    GpsTime time;
    std::string reason;
  };
  static constexpr std::size_t kMaxListedUnsolved = 5;
  std::vector<Unsolved> first_unsolved;
  std::uint64_t excluded_by_fde = 0;
  std::uint64_t ephemerides = 0;
  std::uint64_t precise_satellites = 0;  // satellites with SP3 positions (0: broadcast states)
  std::uint64_t precise_antennas = 0;    // satellite antennas in the ANTEX files
  // RTK: solver counters, fixed / float epochs and per-epoch wall time of
  // the estimator (RtkSolver::update, including the SPP seed).
  gnss::RtkCounters rtk;
  graph::GraphCounters rtk_graph;         // the RTK graph's solves (budget stops, solve times)
  graph::SolveTimeStats rtk_solve_times;  // their median / p99 / max wall time
  gnss::PppCounters ppp;
  std::string receiver_antenna;  // ppp: the ANTEX entry used ("" none)
  std::uint64_t fixed = 0;
  std::uint64_t floated = 0;
  std::optional<GpsTime> first_fix;
  std::optional<GpsTime> first_epoch;
  double epoch_median_s = 0.0;
  double epoch_p99_s = 0.0;
  double epoch_max_s = 0.0;
  double read_s = 0.0;   // wall time reading observations
  double solve_s = 0.0;  // wall time in the estimator (incl. smoothing)
  double total_s = 0.0;
};

// The kind of a file from its first line (RINEX/CRINEX, gzip or not).
Result<InputKind> detect_input(const std::string& path);

// Runs the whole job; errors name the file and the reason.
Result<RunSummary> run(const PosOptions& options);

// The summary as the text gici-pos prints at the end.
std::string format_summary(const RunSummary& summary, const PosOptions& options);

}  // namespace gici::pos
