// Precise point positioning (PPP), undifferenced and uncombined, float, with
// optional integer ambiguity resolution (PPP-AR, below).
//
// A sequential extended Kalman filter, not the sliding-window graph of RTK
// (rtk.hpp): a PPP ambiguity lives for hours (a whole pass), so a window of a
// few epochs would hold nothing but marginalisation priors, and a window long
// enough to converge on would cost seconds per epoch; the filter keeps the
// same information in one covariance matrix at a few tens of microseconds per
// epoch. The filter is sized once (create()) and allocates nothing per epoch.
//
// States (metres): receiver position (ECEF, of the marker), one receiver
// clock per system (GPS, Galileo; white noise: re-initialised every epoch
// around the mean code residual), the zenith wet delay (random walk), and
// per satellite a slant ionospheric delay on the first frequency (random
// walk) and one float ambiguity per frequency (constant; reset on a slip).
// Static mode: the position is constant; kinematic: white noise (the
// position is re-initialised with kinematic_position_sigma_m every epoch).
//
// Observations per satellite, frequency f (GPS L1/L2: code C1W|C1C, C2W|C2L;
// phase L1C|L1W, L2W|L2L. Galileo E1/E5a: C1C/L1C, C5Q/L5Q):
//   P_f     = rho_f + c dt_r - c dT^s + m_h ZHD + m_w ZWD + g_f I + e
//   L_f l_f = rho_f + c dt_r - c dT^s + m_h ZHD + m_w ZWD - g_f I + B_f + l_f w + e
// with g_f = (f_1 / f_f)^2, l_f the wavelength, w the phase wind-up (cycles),
// B_f the float ambiguity (m). The satellite code biases of the precise
// clocks (referred to the ionosphere-free code pair) follow g_f and enter the
// slant ionosphere; the receiver's enter the clock and the ionosphere; their
// phase counterparts enter the ambiguities. rho_f is the range between the
// satellite antenna phase centre of frequency f (SP3 centre of mass + ANTEX
// offset in the nominal yaw attitude, precise_orbit.hpp; plus the satellite
// PCV at the nadir angle) and the receiver phase centre (marker + solid
// earth tide + ARP offset (RINEX ANTENNA: DELTA H/E/N) + receiver ANTEX PCO,
// plus the receiver PCV at zenith and azimuth), with the Sagnac and Shapiro
// terms. Clocks: RINEX clock with the relativistic -2 r.v / c^2.
// Troposphere: Saastamoinen hydrostatic zenith delay of a standard
// atmosphere, Niell hydrostatic and wet mapping (atmosphere.hpp). Weights:
// sigma^2 = s^2 (1 + 1 / sin^2 el) (code_sigma_m, phase_sigma_m).
//
// Satellite signal biases (PppConfig::signal_biases, off by default): before
// anything else the satellite code OSB of each pseudorange's signal (or its
// DSB to the clock's reference signal: C1C - DSB(C1C, C1W)) and the phase OSB
// of each phase are subtracted (observed - bias, the Bias-SINEX convention;
// SSR code biases are added, RTCM's convention: signal_bias_correction.hpp).
// With code OSBs on both signals no satellite code bias is left, and the AR
// below takes c gd_f = 0 instead of the broadcast TGD.
//
// Excluded (counted): satellites without an ANTEX satellite entry (the
// PreciseStates option decides), in the Earth's shadow or less than
// eclipse_exclusion after it (yaw manoeuvres), below the mask, without both
// frequencies' code and phase, with a signal whose bias the bias source
// lacks while it has others of the system (kMissing).
//
// Motion model (PPP-TC, set_motion()): an INS (estimator/ins ppp_ins.hpp)
// replaces the kinematic position's white noise. Once the model has
// started, the position state is the IMU's, and the filter carries the
// INS's error states [attitude (left, ECEF), velocity, gyro bias,
// accelerometer bias] next to its own: each epoch the model's prediction
// gives the position and the transition Phi and noise Q of the 15 states
// [p, theta, v, bg, ba] since the last epoch (P_ins <- Phi P_ins Phi^T + Q,
// the cross-covariances with the GNSS states <- Phi P_cross), the
// observations see the antenna at p + R l (d/dtheta = (R l) x d/dp), and
// after the update the correction goes back to the model and the error
// states return to zero. The innovation test then screens each satellite's
// raw code and phase against the INS prediction; when it leaves fewer than
// four codes for motion_max_rejected_epochs epochs in a row, the INS states
// are dropped (counted) and the model starts again later.
//
// Slips: CycleSlipDetector (cycle_slip.hpp: LLI, gap, geometry-free,
// Melbourne-Wuebbena) on the epoch; a flagged satellite's ambiguities are
// reset. A satellite unseen for longer than max_gap_s loses all its states.
// Outliers: innovation test per measurement (innovation above outlier_sigma
// times its predicted standard deviation and above code_outlier_min_m /
// phase_outlier_min_m): the measurement is left out, and a phase outlier's
// ambiguity is reset.
//
// Ambiguity resolution (PppConfig::ambiguity_resolution, off by default).
// Precondition: the satellites' phase biases are known and removed from the
// phase, so that between-satellite single differences of the ambiguities are
// integers (gici-sim: none; Bias-SINEX phase OSBs, PppConfig::signal_biases,
// are subtracted from the phase before the model sees it, which makes it
// hold). Ordinary clock products (e.g. the GRG clocks of the ppp-esbc data,
// without wide-lane or phase biases) do not meet it: AR stays off there.
// The float ambiguity of the model above absorbs the satellite code bias
// c gd_f of its signal as well (the slant ionosphere takes the code
// biases, its phase counterpart goes into B_f), so each epoch, after the
// update: per system the reference is the highest satellite above
// ar_min_elevation_rad whose L1 ambiguity's standard deviation is within
// 1.5 times the system's smallest; the SDs (B_f - c gd_f) / l_f of the
// others (cycles; gd_f the broadcast TGD/BGD of the source) and their
// covariance from the filter form [p, WL_i = N1_i - N2_i, N1_i]. The wide
// lanes are fixed first (AmbiguityResolver: LAMBDA, ratio test 3 and
// bootstrapped success rate, partial fixing dropping the least precise
// first; at least wide_lane_ar.min_fixed), the vector is conditioned on them
// (GaussianConditioner), then the L1 SDs of the fixed wide lanes (ar), and
// conditioned again: the fixed position. It is refused when it lies beyond
// ar_guard_sigma of the float position (Mahalanobis with the float
// covariance). Fix and hold (ar_hold, on): each fixed SD pair becomes an L1
// and an L2 constraint (ar_hold_sigma_cycles) of the filter once, until
// either ambiguity is reset; the motion model gets the filter's own update.
// Status kFixed (gici-pos Q=1). The work space is sized at construction.
// Simulated open-sky city drive (docs/benchmarks.md): below 10 cm / 5 cm
// after 436 / 436 s instead of 804 / 1601 s; after 30 s outages PPP-TC-AR
// re-converges sooner than PPP-AR (179 / 228 s against 315 / 256 s).
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <memory>

#include "gici/core/antenna_model.hpp"
#include "gici/core/gnss_obs.hpp"
#include "gici/core/ids.hpp"
#include "gici/core/result.hpp"
#include "gici/core/time.hpp"
#include "gici/estimator/gnss/ambiguity.hpp"
#include "gici/estimator/gnss/precise_orbit.hpp"
#include "gici/estimator/gnss/signal_bias_correction.hpp"

namespace gici::gnss {

// Satellite slots of the filter: GPS PRN 1-32, then Galileo 1-36.
inline constexpr int kPppMaxSatellites = 68;
inline constexpr int kPppNumClocks = 2;  // GPS, Galileo
inline constexpr int kPppBaseStates = 3 + kPppNumClocks + 1;
inline constexpr int kPppMaxStates = kPppBaseStates + 3 * kPppMaxSatellites;

struct PppConfig {
  // GPS and Galileo are supported; other systems are ignored.
  bool use_gps = true;
  bool use_galileo = false;
  double elevation_mask_rad = 10.0 * 3.14159265358979323846 / 180.0;
  bool kinematic = true;
  // 1 m (not the 0.3 m of RTK): the undifferenced code keeps its multipath
  // and the receiver's code biases; on ppp-esbc kinematic 0.3 m gives a 3D
  // RMS of 0.38 m, 1 m 0.35 m (docs/benchmarks.md).
  double code_sigma_m = 1.0;
  double phase_sigma_m = 0.003;
  double initial_position_sigma_m = 100.0;
  double kinematic_position_sigma_m = 100.0;
  double clock_sigma_m = 300.0;  // about the epoch's mean code residual
  double zwd_initial_sigma_m = 0.3;
  double zwd_psd_m2_s = 1e-8;  // random walk (0.1 mm / sqrt(s))
  double iono_initial_sigma_m = 10.0;
  // Random walk on the first frequency: 1 cm / sqrt(s), 5.5 cm per 30 s
  // epoch, loose enough for low satellites in a disturbed ionosphere (4e-6
  // gave 0.48 m kinematic 3D RMS on ppp-esbc, 1e-4 0.38 m).
  double iono_psd_m2_s = 1e-4;
  double ambiguity_initial_sigma_m = 30.0;
  double max_gap_s = 120.0;
  double outlier_sigma = 5.0;
  double code_outlier_min_m = 3.0;
  double phase_outlier_min_m = 0.05;
  // Satellites sunlit for less than this after the Earth's shadow are left out.
  double eclipse_exclusion_s = 1800.0;
  bool solid_tide = true;
  bool windup = true;
  // Motion model: after this many consecutive epochs whose code the
  // screening left below four measurements against the model's prediction,
  // the filter drops the model's states and returns to its kinematic model.
  int motion_max_rejected_epochs = 3;
  // Ambiguity resolution (PPP-AR; header comment). Precondition: the
  // satellites' phase biases are known and already removed from the phase
  // (in the simulation they are zero; Bias-SINEX phase OSBs given as
  // signal_biases remove them); with clocks that absorb them (e.g.
  // ordinary IGS/GRG clocks without wide-lane and phase biases) the
  // between-satellite ambiguities are not integers and it must stay off.
  bool ambiguity_resolution = false;
  double ar_min_elevation_rad = 15.0 * 3.14159265358979323846 / 180.0;  // as RTK
  AmbiguityConfig wide_lane_ar;  // ratio 3 as RTK, at least 4 SD
  AmbiguityConfig ar;            // the first frequency given the wide lanes
  // Wrong-fix guard: a fixed position further than this from the float one,
  // in the float's standard deviations (Mahalanobis, 3D), is refused.
  double ar_guard_sigma = 4.0;
  // Fix and hold: each validated fixed SD (L1 and L2 of a satellite against
  // its reference) becomes a constraint of the filter (sigma
  // ar_hold_sigma_cycles), once per pair until one of the two is reset.
  bool ar_hold = true;
  double ar_hold_sigma_cycles = 0.01;
  // Receiver antenna: ARP above the marker (east, north, up, m) and the
  // ANTEX entry (PCO and PCV; null: none). Satellite PCV: the ANTEX set
  // (null: none). Both must outlive the solver.
  Eigen::Vector3d arp_enu_m = Eigen::Vector3d::Zero();
  const Antenna* receiver_antenna = nullptr;
  const AntennaSet* satellite_antennas = nullptr;
  // Satellite code and phase biases taken off the observations before
  // anything else (signal_bias_correction.hpp: Bias-SINEX OSB/DSB or SSR code
  // biases; null: none). A satellite with a kMissing signal is left out of
  // the epoch (counted). Must outlive the solver.
  const SignalBiasCorrection* signal_biases = nullptr;
};

// The INS error states the filter carries with a motion model.
inline constexpr int kPppMotionStates = 12;  // theta, v, bg, ba
using PppMatrix15 = Eigen::Matrix<double, 15, 15>;
using PppVector15 = Eigen::Matrix<double, 15, 1>;

// The model's prediction to an epoch.
struct PppMotionStep {
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();    // IMU, ECEF
  Eigen::Vector3d lever_ecef_m = Eigen::Vector3d::Zero();  // R l: antenna - IMU
  PppMatrix15 phi = PppMatrix15::Identity();               // order p, theta, v, bg, ba
  PppMatrix15 q = PppMatrix15::Zero();
};
// The model's start: its error states' standard deviations (theta, v, bg,
// ba) and the lever arm in ECEF at the epoch it starts at.
struct PppMotionStart {
  Eigen::Matrix<double, kPppMotionStates, 1> sigma =
      Eigen::Matrix<double, kPppMotionStates, 1>::Ones();
  Eigen::Vector3d lever_ecef_m = Eigen::Vector3d::Zero();
};

struct PppSolution;

class PppMotion {
 public:
  virtual ~PppMotion() = default;
  // Before the epoch at t: true with the prediction once the model has
  // started (false: the filter's own kinematic position).
  virtual bool predict(GpsTime t, PppMotionStep* step) = 0;
  // After the epoch: with a prediction, dx is the correction of the 15
  // states (p, theta, v, bg, ba) for the model to apply. Without one, the
  // model may start at this epoch from the solution (antenna position): it
  // returns true and fills *start.
  virtual bool corrected(GpsTime t, bool predicted, const PppSolution& solution,
                         const PppVector15& dx, PppMotionStart* start) = 0;
  // The filter dropped the model's states (its prediction was screened out):
  // the model may start again later (corrected() without a prediction).
  virtual void lost() = 0;
};

enum class PppStatus : std::uint8_t { kNone, kFloat, kFixed };

// One fixed between-satellite single difference: the satellite minus its
// system's reference, integer cycles on the first and second frequency.
struct PppFixedSd {
  SatId sat;
  SatId reference;
  double n1 = 0.0;
  double n2 = 0.0;
};

struct PppSolution {
  GpsTime time;
  PppStatus status = PppStatus::kNone;
  Eigen::Vector3d position_ecef_m = Eigen::Vector3d::Zero();  // marker
  Eigen::Matrix3d position_cov_ecef_m2 = Eigen::Matrix3d::Zero();
  double zwd_m = 0.0;
  double clock_m = 0.0;  // GPS receiver clock (or Galileo's without GPS)
  int num_satellites = 0;
  int num_code = 0;
  int num_phase = 0;
  double epoch_time_s = 0.0;  // wall time of update()
  // Ambiguity resolution: with status kFixed the position is the float one
  // conditioned on the fixed SDs; float_position_ecef_m is the float one.
  Eigen::Vector3d float_position_ecef_m = Eigen::Vector3d::Zero();
  int num_wide_fixed = 0;
  int num_fixed = 0;   // SDs with both frequencies fixed
  double ratio = 0.0;  // of the first-frequency stage (0: not attempted)
  std::array<PppFixedSd, kMaxAmbiguities> fixed{};
  [[nodiscard]] bool ok() const noexcept { return status != PppStatus::kNone; }
};

struct PppCounters {
  std::uint64_t epochs = 0;
  std::uint64_t solved = 0;
  std::uint64_t too_few = 0;
  std::uint64_t no_state = 0;         // satellite-epochs: no orbit/clock at the time
  std::uint64_t no_antenna = 0;       // satellite-epochs: no satellite antenna offset
  std::uint64_t eclipse = 0;          // satellite-epochs in or just after the shadow
  std::uint64_t below_mask = 0;       // satellite-epochs
  std::uint64_t missing_signals = 0;  // satellite-epochs without both code and phase pairs
  std::uint64_t code_outliers = 0;
  std::uint64_t phase_outliers = 0;
  std::uint64_t slip_resets = 0;  // satellites whose ambiguities the detector reset
  std::uint64_t gap_resets = 0;   // satellites that lost their states (unseen)
  std::uint64_t ambiguities_added = 0;
  std::uint64_t motion_predicted = 0;  // epochs with the motion model's prediction
  std::uint64_t motion_starts = 0;
  std::uint64_t motion_losses = 0;  // the model's states dropped (prediction screened out)
  // Ambiguity resolution (epochs).
  std::uint64_t ar_attempts = 0;       // at least ar.min_fixed SD candidates
  std::uint64_t ar_fixed = 0;          // solution kFixed
  std::uint64_t ar_wide_refused = 0;   // the wide-lane stage validated no fix
  std::uint64_t ar_ratio_refused = 0;  // the first-frequency stage validated no fix
  std::uint64_t ar_guard_refused = 0;  // fixed position beyond ar_guard_sigma of the float
  std::uint64_t ar_too_few = 0;        // solved epochs with fewer SD candidates
  std::uint64_t ar_holds = 0;          // SD pairs held (constraints added)
  SignalBiasCounts biases;             // PppConfig::signal_biases
};

// One row of the observation model: the modelled value at the linearisation
// point and its partial derivatives (also used by the tests of the model).
struct PppModelInput {
  Eigen::Vector3d sat_pco_ecef_m = Eigen::Vector3d::Zero();  // phase centre (ECEF)
  Eigen::Vector3d receiver_marker_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d receiver_offset_ecef_m = Eigen::Vector3d::Zero();  // tide + ARP + PCO
  double clock_m = 0.0;
  double sat_clock_m = 0.0;
  double zhd_m = 0.0;
  double zwd_m = 0.0;
  double map_h = 1.0;
  double map_w = 1.0;
  double iono_m = 0.0;  // slant, first frequency
  double gamma = 1.0;   // (f1 / f)^2
  double ambiguity_m = 0.0;
  double windup_m = 0.0;
  double pcv_m = 0.0;  // receiver + satellite PCV
  bool phase = false;
};
struct PppModelRow {
  double value_m = 0.0;
  Eigen::Vector3d d_position = Eigen::Vector3d::Zero();
  double d_clock = 0.0;
  double d_zwd = 0.0;
  double d_iono = 0.0;
  double d_ambiguity = 0.0;
};
// The observation model above (geometric range + Sagnac + Shapiro + the
// terms of the input) and its Jacobian with respect to the marker position,
// clock, ZWD, slant ionosphere and ambiguity (mapping functions held fixed).
PppModelRow ppp_observation_model(const PppModelInput& in) noexcept;

class PppSolver {
 public:
  // `states` (PreciseStates, or SsrStates for broadcast + SSR) must outlive the solver.
  static Result<std::unique_ptr<PppSolver>> create(const PppConfig& config,
                                                   const CentreOfMassSource& states);
  ~PppSolver();
  PppSolver(const PppSolver&) = delete;
  PppSolver& operator=(const PppSolver&) = delete;

  // One epoch. approx: a position within some tens of metres (SPP) for the
  // first epoch (later epochs use the filter's own). Errors only for broken
  // input (a non-finite approximate position); too few satellites is a
  // solution with status kNone.
  Result<PppSolution> update(const ObsEpoch& epoch, const Eigen::Vector3d& approx_position_ecef_m);

  // The motion model (null: none); it must outlive the solver. Set before
  // the first update.
  void set_motion(PppMotion* motion) noexcept { motion_ = motion; }

  [[nodiscard]] const PppCounters& counters() const noexcept { return counters_; }
  [[nodiscard]] const PppConfig& config() const noexcept { return config_; }

 private:
  struct Impl;
  PppSolver(const PppConfig& config, const CentreOfMassSource& states);
  void finish_motion(GpsTime t, bool predicted, const PppMotionStep& step,
                     const PppSolution& sol) noexcept;
  // Ambiguity resolution on the updated filter; fills the fixed fields of
  // *sol (position, status) when a fix is validated.
  void resolve_ambiguities(const Eigen::Vector3d& lever, PppSolution* sol) noexcept;
  // Fix and hold: the SD of `slot` against `ref` constrained to n1, n2.
  void hold(int slot, int ref, double n1, double n2) noexcept;
  PppConfig config_;
  PppCounters counters_;
  PppMotion* motion_ = nullptr;
  std::unique_ptr<Impl> impl_;
};

}  // namespace gici::gnss
