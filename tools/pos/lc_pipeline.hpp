// gici-pos --mode lc: loosely coupled GNSS/INS post-processing, and
// --mode spp-tc: SPP tight coupling of the same IMU with raw observations.
//
// Inputs: an IMU text log (the gins-* CSV: "ax,ay,az,gx,gy,gz,t" in g, deg/s
// and a millisecond counter) with its RTKLIB .tag file (the counter's GPS
// time), and a GNSS solution file (RTKLIB .pos, with velocities when it has
// them). The IMU's raw axes are turned into the vehicle body frame
// (forward-right-down) by the mounting rotation, body = C raw with
// C = Rz(yaw) Ry(pitch) Rx(roll). The IMU stamps are shifted by a time offset,
// given or estimated from the turns of the drive (time_offset.hpp).
//
// GNSS outages can be simulated: epochs inside the given windows (seconds
// after the first GNSS epoch) are withheld from the estimator; the output
// there is dead reckoning, and the summary compares it with the withheld
// epochs (the horizontal error at the end of each window, where the withheld
// epoch is fixed, Q=1).
//
// spp-tc: the GNSS input is RINEX observation and navigation files run
// through the SPP pipeline (pos_pipeline.hpp, whose .pos is written beside
// the output as OUT.spp.pos: SPP alone on the same epochs). Each epoch's
// corrected pseudoranges and Dopplers (SppSolver::measurements at the SPP
// position, or the last one when the SPP failed) become per-satellite
// factors on the INS states (LcConfig::tight_coupling); the SPP position
// and velocity serve the alignment and the heading only.
//
// Camera (--features, --camera; camera_input.hpp): with lc and spp-tc the
// frames go to a visual window (estimator/vision visual_window.hpp) on the
// LC estimator: SRR (and the SPP tight coupling with the camera). A frame
// is fed once the IMU has passed its exposure (stamp + td); frames before
// the estimator has attitude are counted by the window, frames after the
// last IMU sample are counted as not reached.
//
// Output: one solution per GNSS epoch (the antenna; Q = the GNSS epoch's
// quality where it was used, 7 dead reckoning), as RTKLIB .pos with
// velocities, and optionally a TUM file with the attitude.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "gici/core/result.hpp"
#include "gici/estimator/ins/loose_coupling.hpp"
#include "gici/estimator/ins/ppp_ins.hpp"
#include "gici/estimator/ins/rtk_ins.hpp"
#include "gici/estimator/ins/time_offset.hpp"
#include "gici/estimator/vision/visual_window.hpp"
#include "gici/solution/pos_file.hpp"
#include "pos_pipeline.hpp"

namespace gici::pos {

// kRtkTight: --mode rtk-tc. The RTK pipeline (rover, base, navigation
// files in options.spp.inputs; options.spp.rtk its settings) with the INS as
// the RTK solver's motion model (estimator/ins rtk_ins.hpp): its .pos is the
// output; --tum adds the INS attitude of every joined epoch.
// kPppTight: --mode ppp-tc. The PPP pipeline (rover and navigation files,
// options.spp.sp3 / clock; options.spp.ppp its settings) with the INS as the
// PPP filter's motion model (estimator/ins ppp_ins.hpp): its .pos (the
// antenna) is the output; --tum adds the INS attitude of every epoch.
enum class Coupling : std::uint8_t { kLoose, kSppTight, kRtkTight, kPppTight };

// The estimators' wall-time bound per solve in post-processing: in effect none
// (their iteration bounds remain), so a run repeats exactly on any load.
inline constexpr double kPostProcessingSolveTimeS = 3600.0;

struct LcOptions {
  Coupling coupling = Coupling::kLoose;
  // spp-tc: the SPP pipeline's options (inputs: observation + navigation
  // files; its output is set to OUT.spp.pos).
  PosOptions spp;
  // spp-tc: range-rate standard deviation at the zenith (m/s), / sin(el).
  double range_rate_sigma_m_s = 0.1;
  std::string imu;      // gins CSV
  std::string imu_tag;  // its .tag; empty: imu + ".tag"
  std::string gnss;     // RTKLIB .pos
  std::string output;   // .pos
  std::string tum;      // optional TUM with attitude
  Eigen::Vector3d mounting_rpy_deg = Eigen::Vector3d::Zero();
  std::optional<double> imu_time_offset_s;         // absent: estimated
  std::vector<std::pair<double, double>> outages;  // [from, to) s after the first GNSS epoch
  ins::LcConfig lc;
  ins::TimeOffsetConfig time_offset;
  solution::PosFormat format;
  bool progress = false;
  // Camera: the feature list and the camera's YAML, both or neither. The
  // camera's keys set visual's focal_px, p_b_c, r_b_c and td_initial_s; its
  // max_keyframes is raised to the LC window + 2 when below it.
  std::string features;
  std::string camera;
  vision::VisualWindowConfig visual;
};

struct OutageResult {
  double from_s = 0.0, to_s = 0.0;
  bool evaluated = false;   // a fixed withheld epoch at the end and a solution there
  double end_time_s = 0.0;  // of the epoch evaluated, s after the first GNSS epoch
  double horizontal_error_m = 0.0;
  double vertical_error_m = 0.0;
};

struct LcSummary {
  std::uint64_t imu_samples = 0;
  std::uint64_t imu_dropped_lines = 0;
  std::uint64_t gnss_epochs = 0;
  std::uint64_t gnss_withheld = 0;
  std::uint64_t solutions = 0;
  std::uint64_t dead_reckoning = 0;
  double time_offset_s = 0.0;
  bool time_offset_estimated = false;
  ins::TimeOffsetEstimate offset_estimate;
  std::vector<OutageResult> outages;
  // Solutions with GNSS against the GNSS input there (fixed epochs): how
  // closely the fused track follows the fixes.
  double aided_horizontal_rms_m = 0.0;
  std::uint64_t aided_compared = 0;
  ins::LcCounters counters;
  // spp-tc: the SPP run and how many epochs came without an SPP solution.
  RunSummary spp;
  std::string spp_output;
  std::uint64_t epochs_without_spp = 0;
  // rtk-tc: the RTK run, the INS motion model's counters and the attitude of
  // every joined epoch (GPST, body -> local ENU as w, x, y, z).
  RunSummary rtk;
  ins::RtkInsCounters rtk_ins;
  ins::PppInsCounters ppp_ins;  // ppp-tc (the PPP run is in `rtk`)
  std::vector<std::pair<GpsTime, Eigen::Vector4d>> attitude;
  graph::GraphCounters graph;
  // Camera: frames read, fed to the window, after the last IMU sample; the
  // window's counters and time offset at the end (as the camera file gives
  // it: exposure mid = stamp + td_s).
  bool camera = false;
  std::uint64_t frames_read = 0, frames_fed = 0, frames_not_reached = 0;
  vision::VisualWindowCounters visual;
  double td_s = 0.0;
  double read_s = 0.0, solve_s = 0.0, total_s = 0.0;
};

// Outage windows from "from:to,from:to" (seconds).
Result<std::vector<std::pair<double, double>>> parse_outages(const std::string& text);

Result<LcSummary> run_lc(const LcOptions& options);

std::string format_lc_summary(const LcSummary& summary, const LcOptions& options);

}  // namespace gici::pos
