#include "gici/estimator/gnss/ppp.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <span>

#include "gici/core/constants.hpp"
#include "gici/core/geodesy.hpp"
#include "gici/estimator/gnss/atmosphere.hpp"
#include "gici/estimator/gnss/cycle_slip.hpp"
#include "gici/estimator/gnss/ppp_models.hpp"
#include "gici/estimator/gnss/wide_lane.hpp"

namespace gici::gnss {
namespace {

constexpr int kPos = 0;
constexpr int kClock = 3;  // + system index (0 GPS, 1 Galileo)
constexpr int kZwd = 3 + kPppNumClocks;
// The motion model's error states (theta, v, bg, ba) after the GNSS states.
constexpr int kIns = kPppMaxStates;
constexpr int kTotalStates = kPppMaxStates + kPppMotionStates;

int sat_slot(SatId sat) noexcept {
  if (sat.system == GnssSystem::kGps && sat.prn >= 1 && sat.prn <= 32)
    return sat.prn - 1;
  if (sat.system == GnssSystem::kGalileo && sat.prn >= 1 && sat.prn <= 36)
    return 32 + sat.prn - 1;
  return -1;
}
int clock_index(GnssSystem s) noexcept {
  return s == GnssSystem::kGps ? 0 : 1;
}
constexpr int iono_state(int slot) noexcept {
  return kPppBaseStates + 3 * slot;
}
constexpr int amb_state(int slot, int f) noexcept {
  return kPppBaseStates + 3 * slot + 1 + f;
}

struct Bands {
  int band[2];
  SignalCode code[2][2];   // [frequency][preference]
  SignalCode phase[2][2];  // [frequency][preference]
};
const Bands& bands_of(GnssSystem s) noexcept {
  static const Bands kGps{{1, 2},
                          {{{1, 'W'}, {1, 'C'}}, {{2, 'W'}, {2, 'L'}}},
                          {{{1, 'C'}, {1, 'W'}}, {{2, 'W'}, {2, 'L'}}}};
  static const Bands kGalileo{{1, 5},
                              {{{1, 'C'}, {1, 'X'}}, {{5, 'Q'}, {5, 'X'}}},
                              {{{1, 'C'}, {1, 'X'}}, {{5, 'Q'}, {5, 'X'}}}};
  return s == GnssSystem::kGps ? kGps : kGalileo;
}

const SignalObs* pick(const SatObs& obs, const SignalCode (&prefs)[2],
                      SignalObs::Flag flag) noexcept {
  for (const SignalCode c : prefs) {
    const SignalObs* s = obs.find(c);
    if (s != nullptr && s->has(flag))
      return s;
  }
  return nullptr;
}

// One scalar measurement: sparse row (at most 10 entries: position,
// attitude, clock, ZWD, ionosphere, ambiguity).
struct Measurement {
  std::array<int, 10> index{};
  std::array<double, 10> value{};
  int n = 0;
  double residual_m = 0.0;  // observed - modelled at the prediction
  double variance_m2 = 0.0;
  int slot = -1;
  int frequency = 0;
  bool phase = false;
  void add(int i, double v) noexcept {
    index[static_cast<std::size_t>(n)] = i;
    value[static_cast<std::size_t>(n)] = v;
    ++n;
  }
};

constexpr int kMaxMeasurements = 4 * kPppMaxSatellites;

// Ambiguity resolution: the vector [p (3), wide lanes (n), first-frequency
// SDs (n)], each entry a combination of at most four filter states.
// The satellite code biases c gd_f of the two signals relative to the clock's
// reference (broadcast TGD/BGD; 0 when the source has none).
std::array<double, 2> satellite_code_biases_m(const CentreOfMassSource& states, SatId sat,
                                              GpsTime t, double pseudorange_m, int band1,
                                              int band2) noexcept {
  const Reception rx{t, pseudorange_m};
  std::array<SatState, 1> st{};
  StateRequest req;
  req.sat = sat;
  req.receptions = std::span<const Reception>(&rx, 1);
  req.band1 = band1;
  req.band2 = band2;
  req.galileo = GalileoNav::kFnav;  // E1/E5a
  StateResult res;
  res.states = std::span<SatState>(st);
  if (!states.states(req, res).ok())
    return {0.0, 0.0};
  return {kSpeedOfLight_m_s * res.group_delay1_s, kSpeedOfLight_m_s * res.group_delay2_s};
}

// Takes the satellite signal biases off the two codes (p, m) and phases (l,
// cycles); false when one of them is kMissing (the satellite is left out of
// the epoch, counted). *code_referred: both codes now refer to the clock
// product (OSB or SSR bias), without a satellite code bias left.
bool take_off_biases(const SignalBiasCorrection& c, SatId sat, GpsTime t,
                     const SignalObs* const (&code)[2], const SignalObs* const (&phase)[2],
                     const double (&lambda)[2], double (&p)[2], double (&l)[2], bool* code_referred,
                     SignalBiasCounts& counts) noexcept {
  bool ok = true;
  int referred = 0;
  for (int f = 0; f < 2; ++f) {
    double b = 0.0;
    const BiasApplied ca = c.code_bias_m(sat, code[f]->code, t, &b);
    ++counts.code[static_cast<std::size_t>(ca)];
    p[f] -= b;
    referred += (ca == BiasApplied::kOsb || ca == BiasApplied::kSsr) ? 1 : 0;
    const BiasApplied pa = c.phase_bias_cycles(sat, phase[f]->code, t, lambda[f], &b);
    ++counts.phase[static_cast<std::size_t>(pa)];
    l[f] -= b;
    ok = ok && ca != BiasApplied::kMissing && pa != BiasApplied::kMissing;
  }
  if (!ok)
    ++counts.satellites_left_out;
  *code_referred = referred == 2;
  return ok;
}

constexpr int kArMaxDim = 3 + 2 * kMaxAmbiguities;
static_assert(kArMaxDim <= kMaxCascadeDim);
struct ArRow {
  std::array<int, 4> index{};
  std::array<double, 4> coef{};
  double offset = 0.0;  // known bias (cycles) taken off
  int n = 0;
  void add(int i, double c) noexcept {
    index[static_cast<std::size_t>(n)] = i;
    coef[static_cast<std::size_t>(n)] = c;
    ++n;
  }
};

}  // namespace

PppModelRow ppp_observation_model(const PppModelInput& in) noexcept {
  PppModelRow row;
  const Eigen::Vector3d rx = in.receiver_marker_m + in.receiver_offset_ecef_m;
  const Eigen::Vector3d d = in.sat_pco_ecef_m - rx;
  const double range = d.norm();
  const Eigen::Vector3d e = d / range;
  const double iono_sign = in.phase ? -1.0 : 1.0;
  row.value_m = range + sagnac_correction_m(in.sat_pco_ecef_m, rx) +
                shapiro_delay_m(in.sat_pco_ecef_m, rx) + in.clock_m - in.sat_clock_m +
                in.map_h * in.zhd_m + in.map_w * in.zwd_m + iono_sign * in.gamma * in.iono_m +
                in.pcv_m;
  if (in.phase)
    row.value_m += in.ambiguity_m + in.windup_m;
  // d(range)/d(rx) = -e; the Sagnac term w/c (xs yr - ys xr) adds w/c (-ys, xs, 0).
  const double w_c = wgs84::kEarthRotation_rad_s / kSpeedOfLight_m_s;
  row.d_position = -e + w_c * Eigen::Vector3d(-in.sat_pco_ecef_m.y(), in.sat_pco_ecef_m.x(), 0.0);
  row.d_clock = 1.0;
  row.d_zwd = in.map_w;
  row.d_iono = iono_sign * in.gamma;
  row.d_ambiguity = in.phase ? 1.0 : 0.0;
  return row;
}

struct PppSolver::Impl {
  const CentreOfMassSource* states = nullptr;
  Eigen::VectorXd x;
  Eigen::MatrixXd p;
  std::array<bool, kTotalStates> active{};
  std::array<int, kTotalStates> active_list{};
  int num_active = 0;
  std::array<GpsTime, kPppMaxSatellites> last_seen{};
  std::array<bool, kPppMaxSatellites> seen{};
  std::array<WindUpState, kPppMaxSatellites> windup{};
  std::array<EclipseState, kPppMaxSatellites> eclipse{};
  std::unique_ptr<CycleSlipDetector> slips;
  SlipFlags flags;
  std::array<Measurement, kMaxMeasurements> meas{};
  std::array<double, kTotalStates> h{};
  std::array<double, kTotalStates> dx{};
  bool initialized = false;
  bool ins_active = false;  // the motion model's states are in the filter
  int ins_rejected = 0;     // consecutive epochs screened out against the prediction
  GpsTime last_time{};
  bool have_solution = false;
  // Ambiguity resolution: the epoch's satellites, their elevations and
  // wavelengths, and the work space (sized at construction).
  std::array<bool, kPppMaxSatellites> in_epoch{};
  std::array<double, kPppMaxSatellites> elevation{};
  std::array<std::array<double, 2>, kPppMaxSatellites> wavelength{};
  std::array<std::array<double, 2>, kPppMaxSatellites> code_bias_m{};
  std::unique_ptr<AmbiguityResolver> wide_resolver;
  std::unique_ptr<AmbiguityResolver> resolver;
  std::unique_ptr<GaussianConditioner> conditioner;
  std::array<ArRow, kArMaxDim> rows{};
  std::array<int, kMaxAmbiguities> sd_sat{};
  std::array<int, kMaxAmbiguities> sd_ref{};
  std::array<int, kMaxAmbiguities> sd_of{};  // second stage entry -> SD
  std::array<int, kMaxAmbiguities> fix_index{};
  std::array<double, kMaxAmbiguities> fix_value{};
  std::array<double, kMaxAmbiguities> wide_value{};
  std::array<bool, kMaxAmbiguities> wide_fixed{};
  std::array<double, kMaxAmbiguities> a{};
  std::array<double, kMaxAmbiguities> priority{};
  std::vector<double> q;   // kMaxAmbiguities^2, row-major
  std::vector<double> jx;  // kArMaxDim
  std::vector<double> jp;  // kArMaxDim^2, row-major

  // Fix and hold: slot s is held against held_ref[s] until either is reset.
  std::array<bool, kPppMaxSatellites> held{};
  std::array<int, kPppMaxSatellites> held_ref{};
  void release_hold(int i) noexcept {
    if (i < kPppBaseStates || i >= kPppMaxStates || (i - kPppBaseStates) % 3 == 0)
      return;  // not an ambiguity
    const int slot = (i - kPppBaseStates) / 3;
    held[static_cast<std::size_t>(slot)] = false;
    for (int s = 0; s < kPppMaxSatellites; ++s) {
      if (held[static_cast<std::size_t>(s)] && held_ref[static_cast<std::size_t>(s)] == slot)
        held[static_cast<std::size_t>(s)] = false;
    }
  }
  // One scalar measurement z = row . x + row.offset (variance r) on the
  // active states.
  void scalar_update(const ArRow& row, double z, double r) noexcept {
    double predicted = row.offset;
    for (int k = 0; k < row.n; ++k)
      predicted +=
          row.coef[static_cast<std::size_t>(k)] * x(row.index[static_cast<std::size_t>(k)]);
    for (int a = 0; a < num_active; ++a) {
      const int i = active_list[static_cast<std::size_t>(a)];
      double v = 0.0;
      for (int k = 0; k < row.n; ++k)
        v += p(i, row.index[static_cast<std::size_t>(k)]) * row.coef[static_cast<std::size_t>(k)];
      h[static_cast<std::size_t>(i)] = v;
    }
    double s = r;
    for (int k = 0; k < row.n; ++k)
      s += row.coef[static_cast<std::size_t>(k)] *
           h[static_cast<std::size_t>(row.index[static_cast<std::size_t>(k)])];
    const double innovation = z - predicted;
    for (int a = 0; a < num_active; ++a) {
      const int i = active_list[static_cast<std::size_t>(a)];
      const double hi = h[static_cast<std::size_t>(i)] / s;
      x(i) += hi * innovation;
      for (int c = 0; c < num_active; ++c) {
        const int j = active_list[static_cast<std::size_t>(c)];
        p(i, j) -= hi * h[static_cast<std::size_t>(j)];
      }
    }
  }
  void deactivate(int i) {
    release_hold(i);
    p.row(i).setZero();
    p.col(i).setZero();
    x(i) = 0.0;
    active[static_cast<std::size_t>(i)] = false;
  }
  void activate(int i, double value, double sigma) {
    release_hold(i);
    p.row(i).setZero();
    p.col(i).setZero();
    x(i) = value;
    p(i, i) = sigma * sigma;
    active[static_cast<std::size_t>(i)] = true;
  }
  // The 15 INS states (p, theta, v, bg, ba) in the filter.
  static int ins_index(int k) noexcept { return k < 3 ? kPos + k : kIns + (k - 3); }
  // P <- Phi P Phi^T + Q on the INS states and Phi P on their cross terms.
  void propagate_ins(const PppMotionStep& step) noexcept {
    for (int c = 0; c < kTotalStates; ++c) {
      if (!active[static_cast<std::size_t>(c)] || c == kPos || c == kPos + 1 || c == kPos + 2 ||
          c >= kIns)
        continue;
      PppVector15 v;
      for (int k = 0; k < 15; ++k)
        v(k) = p(ins_index(k), c);
      const PppVector15 w = step.phi * v;
      for (int k = 0; k < 15; ++k) {
        p(ins_index(k), c) = w(k);
        p(c, ins_index(k)) = w(k);
      }
    }
    PppMatrix15 pii;
    for (int r = 0; r < 15; ++r)
      for (int c = 0; c < 15; ++c)
        pii(r, c) = p(ins_index(r), ins_index(c));
    pii = step.phi * pii * step.phi.transpose() + step.q;
    for (int r = 0; r < 15; ++r)
      for (int c = 0; c < 15; ++c)
        p(ins_index(r), ins_index(c)) = 0.5 * (pii(r, c) + pii(c, r));
    x.segment<3>(kPos) = step.position_m;
    for (int k = 0; k < kPppMotionStates; ++k)
      x(kIns + k) = 0.0;
  }
  void rebuild_active() {
    num_active = 0;
    for (int i = 0; i < kTotalStates; ++i) {
      if (active[static_cast<std::size_t>(i)])
        active_list[static_cast<std::size_t>(num_active++)] = i;
    }
  }
};

PppSolver::PppSolver(const PppConfig& config, const CentreOfMassSource& states)
    : config_(config), impl_(std::make_unique<Impl>()) {
  impl_->states = &states;
  impl_->x = Eigen::VectorXd::Zero(kTotalStates);
  impl_->p = Eigen::MatrixXd::Zero(kTotalStates, kTotalStates);
  CycleSlipConfig slip;
  slip.max_gap_s = config.max_gap_s;
  // 30 s data: the geometry-free combination moves by the ionosphere's
  // change; 0.1 m + 4 mm/s leaves room for a disturbed ionosphere.
  slip.gf_rate_m_s = 0.004;
  // The Doppler test integrates the Doppler over the interval; over 30 s the
  // receiver's Doppler noise and the satellite's acceleration make that
  // cycles off: it is not used (the geometry-free and Melbourne-Wuebbena
  // tests and the LLI remain).
  slip.doppler_tol_cycles = 1e12;
  impl_->slips = std::make_unique<CycleSlipDetector>(slip);
  if (config.ambiguity_resolution) {
    impl_->wide_resolver = std::make_unique<AmbiguityResolver>(config.wide_lane_ar);
    impl_->resolver = std::make_unique<AmbiguityResolver>(config.ar);
    impl_->conditioner = std::make_unique<GaussianConditioner>();
    impl_->q.assign(static_cast<std::size_t>(kMaxAmbiguities) * kMaxAmbiguities, 0.0);
    impl_->jx.assign(kArMaxDim, 0.0);
    impl_->jp.assign(static_cast<std::size_t>(kArMaxDim) * kArMaxDim, 0.0);
  }
}

PppSolver::~PppSolver() = default;

Result<std::unique_ptr<PppSolver>> PppSolver::create(const PppConfig& config,
                                                     const CentreOfMassSource& states) {
  if (!config.use_gps && !config.use_galileo)
    return make_error(Errc::kInvalidArgument, "ppp: no system (GPS or Galileo) enabled");
  if (!(config.code_sigma_m > 0.0) || !(config.phase_sigma_m > 0.0))
    return make_error(Errc::kInvalidArgument, "ppp: code and phase sigmas must be positive");
  if (!(config.max_gap_s > 0.0))
    return make_error(Errc::kInvalidArgument, "ppp: max_gap_s must be positive");
  if (config.ambiguity_resolution &&
      (config.ar.min_fixed < 1 || config.wide_lane_ar.min_fixed < 1 ||
       !(config.ar.ratio_threshold >= 1.0) || !(config.wide_lane_ar.ratio_threshold >= 1.0) ||
       !(config.ar_guard_sigma > 0.0) || !(config.ar_hold_sigma_cycles > 0.0)))
    return make_error(Errc::kInvalidArgument,
                      "ppp: ambiguity resolution needs min_fixed >= 1, ratio thresholds >= 1 and "
                      "positive ar_guard_sigma and ar_hold_sigma_cycles");
  return std::unique_ptr<PppSolver>(new PppSolver(config, states));
}

Result<PppSolution> PppSolver::update(const ObsEpoch& epoch,
                                      const Eigen::Vector3d& approx_position_ecef_m) {
  const auto wall_start = std::chrono::steady_clock::now();
  Impl& m = *impl_;
  ++counters_.epochs;
  PppSolution sol;
  sol.time = epoch.time;
  if (!approx_position_ecef_m.allFinite())
    return make_error(Errc::kInvalidArgument, "ppp: approximate position is not finite");

  // ---- Prediction.
  const double dt = m.initialized ? (epoch.time - m.last_time).to_seconds() : 0.0;
  bool predicted = false;
  PppMotionStep motion_step;
  if (!m.initialized) {
    if (approx_position_ecef_m.norm() < 6.0e6) {
      ++counters_.too_few;
      return sol;  // no seed yet
    }
    for (int k = 0; k < 3; ++k)
      m.activate(kPos + k, approx_position_ecef_m(k), config_.initial_position_sigma_m);
    const Geodetic g = ecef_to_geodetic(approx_position_ecef_m);
    const ZenithDelays z = saastamoinen_zenith(g.lat_rad, g.h_m, standard_atmosphere(g.h_m));
    m.activate(kZwd, z.wet_m, config_.zwd_initial_sigma_m);
    m.initialized = true;
  } else {
    predicted = m.ins_active && motion_->predict(epoch.time, &motion_step);
    if (m.ins_active && !predicted) {  // the model lost its state: the kinematic model again
      for (int k = 0; k < kPppMotionStates; ++k)
        m.deactivate(kIns + k);
      m.ins_active = false;
    }
    if (predicted) {
      m.propagate_ins(motion_step);
      ++counters_.motion_predicted;
    } else if (config_.kinematic) {
      const Eigen::Vector3d seed =
          m.have_solution ? Eigen::Vector3d(m.x.segment<3>(kPos)) : approx_position_ecef_m;
      for (int k = 0; k < 3; ++k)
        m.activate(kPos + k, seed(k), config_.kinematic_position_sigma_m);
    }
    const double step = std::max(dt, 0.0);
    m.p(kZwd, kZwd) += config_.zwd_psd_m2_s * step;
    for (int s = 0; s < kPppMaxSatellites; ++s) {
      const int io = iono_state(s);
      if (m.active[static_cast<std::size_t>(io)])
        m.p(io, io) += config_.iono_psd_m2_s * step;
    }
  }
  m.last_time = epoch.time;

  // Satellites unseen for too long lose their states.
  for (int s = 0; s < kPppMaxSatellites; ++s) {
    if (m.seen[static_cast<std::size_t>(s)] &&
        (epoch.time - m.last_seen[static_cast<std::size_t>(s)]).to_seconds() > config_.max_gap_s) {
      m.deactivate(iono_state(s));
      m.deactivate(amb_state(s, 0));
      m.deactivate(amb_state(s, 1));
      m.seen[static_cast<std::size_t>(s)] = false;
      m.windup[static_cast<std::size_t>(s)] = WindUpState{};
      ++counters_.gap_resets;
    }
  }

  m.slips->update(epoch, &m.flags);

  // ---- Models at the prediction.
  const Eigen::Vector3d lever =
      predicted ? motion_step.lever_ecef_m : Eigen::Vector3d(Eigen::Vector3d::Zero());
  const Eigen::Vector3d marker = m.x.segment<3>(kPos) + lever;
  const Geodetic geo = ecef_to_geodetic(marker);
  const SunMoon sun_moon = sun_moon_ecef(epoch.time);
  Eigen::Vector3d rx_offset = enu_to_ecef_vector(config_.arp_enu_m, geo);
  if (config_.solid_tide)
    rx_offset += solid_tide_displacement_m(marker, sun_moon.sun_m, sun_moon.moon_m);
  const ZenithDelays zenith =
      saastamoinen_zenith(geo.lat_rad, geo.h_m, standard_atmosphere(geo.h_m));
  const Eigen::Matrix3d r_enu_ecef = rotation_ecef_to_enu(geo);

  int nm = 0;
  // Code residuals without the receiver clock, per system, for the clock seed.
  std::array<std::array<double, kPppMaxSatellites>, kPppNumClocks> clock_samples{};
  std::array<int, kPppNumClocks> num_clock_samples{};
  std::array<bool, kPppMaxSatellites> used{};
  for (const SatObs& obs : epoch.view()) {
    const SatId sat = obs.sat;
    const bool wanted = (sat.system == GnssSystem::kGps && config_.use_gps) ||
                        (sat.system == GnssSystem::kGalileo && config_.use_galileo);
    const int slot = sat_slot(sat);
    if (!wanted || slot < 0)
      continue;
    const auto su = static_cast<std::size_t>(slot);
    const Bands& b = bands_of(sat.system);
    const SignalObs* code[2];
    const SignalObs* phase[2];
    for (int f = 0; f < 2; ++f) {
      code[f] = pick(obs, b.code[f], SignalObs::kHasCode);
      phase[f] = pick(obs, b.phase[f], SignalObs::kHasPhase);
    }
    if (code[0] == nullptr || code[1] == nullptr || phase[0] == nullptr || phase[1] == nullptr) {
      ++counters_.missing_signals;
      continue;
    }
    double freq[2], lambda[2], gamma[2];
    bool freq_ok = true;
    for (int f = 0; f < 2; ++f) {
      auto hz = carrier_frequency_hz(sat.system, b.band[f], 0);
      freq_ok = freq_ok && hz.ok();
      freq[f] = hz.ok() ? *hz : 1.0;
      lambda[f] = kSpeedOfLight_m_s / freq[f];
    }
    if (!freq_ok)
      continue;
    gamma[0] = 1.0;
    gamma[1] = (freq[0] / freq[1]) * (freq[0] / freq[1]);
    // The observables with the satellite signal biases taken off (p: m, l: cycles).
    double p_obs[2] = {code[0]->pseudorange_m, code[1]->pseudorange_m};
    double l_cyc[2] = {phase[0]->carrier_cycles, phase[1]->carrier_cycles};
    bool code_referred = false;
    if (config_.signal_biases != nullptr &&
        !take_off_biases(*config_.signal_biases, sat, epoch.time, code, phase, lambda, p_obs, l_cyc,
                         &code_referred, counters_.biases))
      continue;

    // Transmission time and satellite state.
    GpsTime t_tx = epoch.time - Duration::from_seconds(p_obs[0] / kSpeedOfLight_m_s);
    auto first = m.states->centre_of_mass_state(sat, t_tx);
    if (!first.ok()) {
      ++counters_.no_state;
      continue;
    }
    t_tx = t_tx - Duration::from_seconds(first->clock_s);
    auto com = m.states->centre_of_mass_state(sat, t_tx);
    if (!com.ok()) {
      ++counters_.no_state;
      continue;
    }
    Eigen::Vector3d pc[2];
    bool antenna_ok = true;
    for (int f = 0; f < 2; ++f) {
      auto off = m.states->antenna_offset_ecef_m(sat, t_tx, com->position_m, b.band[f], 0);
      antenna_ok = antenna_ok && off.ok();
      pc[f] = com->position_m + (off.ok() ? *off : Eigen::Vector3d(Eigen::Vector3d::Zero()));
    }
    if (!antenna_ok) {
      ++counters_.no_antenna;
      continue;
    }
    const EclipsePhase ecl =
        eclipse_phase(com->position_m, sun_moon.sun_m, epoch.time, m.eclipse[su],
                      Duration::from_seconds(config_.eclipse_exclusion_s));
    if (ecl != EclipsePhase::kSunlit) {
      ++counters_.eclipse;
      continue;
    }
    const Eigen::Vector3d rx_arp = marker + rx_offset;
    const AzEl azel = azimuth_elevation(pc[0], rx_arp, geo);
    if (azel.elevation_rad < config_.elevation_mask_rad) {
      ++counters_.below_mask;
      continue;
    }
    const double sin_el = std::sin(azel.elevation_rad);
    const MappingFactors map = niell_mapping(geo, azel.elevation_rad, epoch.time);
    // Nadir angle at the satellite: between the direction to the Earth's
    // centre and the direction to the receiver.
    const double nadir = std::acos(std::clamp(
        (-com->position_m.normalized()).dot((rx_arp - com->position_m).normalized()), -1.0, 1.0));
    const Antenna* sat_antenna = config_.satellite_antennas != nullptr
                                     ? config_.satellite_antennas->satellite(sat, t_tx)
                                     : nullptr;
    double windup_cycles = 0.0;
    if (config_.windup)
      windup_cycles = phase_windup_cycles(com->position_m, sun_moon.sun_m, rx_arp, m.windup[su]);

    // Slips: a flagged phase resets both ambiguities of the satellite.
    const std::uint8_t slip0 = m.flags.of(epoch, sat, phase[0]->code);
    const std::uint8_t slip1 = m.flags.of(epoch, sat, phase[1]->code);
    if ((slip0 | slip1) != 0 && (m.active[static_cast<std::size_t>(amb_state(slot, 0))] ||
                                 m.active[static_cast<std::size_t>(amb_state(slot, 1))])) {
      m.deactivate(amb_state(slot, 0));
      m.deactivate(amb_state(slot, 1));
      ++counters_.slip_resets;
    }
    // Ionosphere and ambiguities of a new satellite.
    const int io = iono_state(slot);
    if (!m.active[static_cast<std::size_t>(io)]) {
      const double i0 = (p_obs[1] - p_obs[0]) / (gamma[1] - 1.0);
      m.activate(io, i0, config_.iono_initial_sigma_m);
    }
    for (int f = 0; f < 2; ++f) {
      const int a = amb_state(slot, f);
      if (!m.active[static_cast<std::size_t>(a)]) {
        const double b0 =
            l_cyc[f] * lambda[f] - p_obs[f] + 2.0 * gamma[f] * m.x(io) - lambda[f] * windup_cycles;
        m.activate(a, b0, config_.ambiguity_initial_sigma_m);
        ++counters_.ambiguities_added;
      }
    }
    m.last_seen[su] = epoch.time;
    m.seen[su] = true;
    used[su] = true;
    m.elevation[su] = azel.elevation_rad;
    m.wavelength[su] = {lambda[0], lambda[1]};
    if (config_.ambiguity_resolution && code_referred)
      m.code_bias_m[su] = {0.0, 0.0};
    else if (config_.ambiguity_resolution)
      m.code_bias_m[su] =
          satellite_code_biases_m(*m.states, sat, epoch.time, p_obs[0], b.band[0], b.band[1]);

    const int ci = clock_index(sat.system);
    const int clock_state = kClock + ci;
    for (int f = 0; f < 2; ++f) {
      // Receiver phase centre: ANTEX PCO (north, east, up) and PCV.
      Eigen::Vector3d pco_ecef = Eigen::Vector3d::Zero();
      double pcv = 0.0;
      if (config_.receiver_antenna != nullptr) {
        AntennaFrequency af{sat.system, static_cast<std::uint8_t>(b.band[f])};
        auto pco = config_.receiver_antenna->pco_m(af);
        if (!pco.ok()) {  // no entry for the system: GPS's of the same slot
          af = AntennaFrequency{GnssSystem::kGps, static_cast<std::uint8_t>(f == 0 ? 1 : 2)};
          pco = config_.receiver_antenna->pco_m(af);
        }
        if (pco.ok()) {
          pco_ecef = r_enu_ecef.transpose() * Eigen::Vector3d(pco->y(), pco->x(), pco->z());
          auto v = config_.receiver_antenna->pcv_m(af, kPi / 2.0 - azel.elevation_rad,
                                                   azel.azimuth_rad, ZenithOutsideGrid::kClamp);
          pcv += v.ok() ? *v : 0.0;
        }
      }
      if (sat_antenna != nullptr) {
        auto v =
            sat_antenna->pcv_m(AntennaFrequency{sat.system, static_cast<std::uint8_t>(b.band[f])},
                               nadir, 0.0, ZenithOutsideGrid::kClamp);
        pcv += v.ok() ? *v : 0.0;
      }
      PppModelInput in;
      in.sat_pco_ecef_m = pc[f];
      in.receiver_marker_m = marker;
      in.receiver_offset_ecef_m = rx_offset + pco_ecef;
      in.clock_m = m.x(clock_state);
      in.sat_clock_m = kSpeedOfLight_m_s * com->clock_s;
      in.zhd_m = zenith.hydrostatic_m;
      in.zwd_m = m.x(kZwd);
      in.map_h = map.hydrostatic;
      in.map_w = map.wet;
      in.iono_m = m.x(io);
      in.gamma = gamma[f];
      in.pcv_m = pcv;
      for (int kind = 0; kind < 2; ++kind) {
        in.phase = kind == 1;
        in.ambiguity_m = m.x(amb_state(slot, f));
        in.windup_m = lambda[f] * windup_cycles;
        const PppModelRow row = ppp_observation_model(in);
        Measurement& mm = m.meas[static_cast<std::size_t>(nm)];
        mm = Measurement{};
        const double observed = in.phase ? l_cyc[f] * lambda[f] : p_obs[f];
        mm.residual_m = observed - row.value_m;
        const double s = in.phase ? config_.phase_sigma_m : config_.code_sigma_m;
        mm.variance_m2 = s * s * (1.0 + 1.0 / (sin_el * sin_el));
        for (int k = 0; k < 3; ++k)
          mm.add(kPos + k, row.d_position(k));
        if (predicted) {  // antenna = p + Exp(theta) R l
          const Eigen::Vector3d d_theta = lever.cross(row.d_position);
          for (int k = 0; k < 3; ++k)
            mm.add(kIns + k, d_theta(k));
        }
        mm.add(clock_state, row.d_clock);
        mm.add(kZwd, row.d_zwd);
        mm.add(io, row.d_iono);
        if (in.phase)
          mm.add(amb_state(slot, f), row.d_ambiguity);
        mm.slot = slot;
        mm.frequency = f;
        mm.phase = in.phase;
        ++nm;
        if (!in.phase && f == 0) {
          auto& samples = clock_samples[static_cast<std::size_t>(ci)];
          auto& n = num_clock_samples[static_cast<std::size_t>(ci)];
          // The ionosphere-free code residual without the clock.
          const double p_if = (gamma[1] * p_obs[0] - p_obs[1]) / (gamma[1] - 1.0);
          samples[static_cast<std::size_t>(n++)] =
              p_if - (row.value_m - in.clock_m - in.gamma * in.iono_m);
        }
      }
    }
  }

  m.in_epoch = used;
  // Receiver clocks: white noise about the median code residual.
  int sats = 0;
  for (bool u : used)
    sats += u ? 1 : 0;
  for (int ci = 0; ci < kPppNumClocks; ++ci) {
    const int n = num_clock_samples[static_cast<std::size_t>(ci)];
    const int cs = kClock + ci;
    if (n == 0) {
      m.deactivate(cs);
      continue;
    }
    auto& samples = clock_samples[static_cast<std::size_t>(ci)];
    std::nth_element(samples.begin(), samples.begin() + n / 2, samples.begin() + n);
    const double seed = samples[static_cast<std::size_t>(n / 2)];
    // The measurements were modelled with the old clock value: move them.
    const double shift = seed - m.x(cs);
    m.activate(cs, seed, config_.clock_sigma_m);
    for (int i = 0; i < nm; ++i) {
      Measurement& mm = m.meas[static_cast<std::size_t>(i)];
      for (int k = 0; k < mm.n; ++k) {
        if (mm.index[static_cast<std::size_t>(k)] == cs)
          mm.residual_m -= shift;
      }
    }
  }
  // Satellites not in this epoch keep their states until the gap limit.
  m.rebuild_active();

  if (sats < 4) {
    ++counters_.too_few;
    finish_motion(epoch.time, predicted, motion_step, sol);
    sol.epoch_time_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
    return sol;
  }

  // ---- Sequential scalar updates: code first, then phase.
  for (int i = 0; i < m.num_active; ++i)
    m.dx[static_cast<std::size_t>(m.active_list[static_cast<std::size_t>(i)])] = 0.0;
  int num_code = 0;
  int num_phase = 0;
  for (int pass = 0; pass < 2; ++pass) {
    for (int i = 0; i < nm; ++i) {
      const Measurement& mm = m.meas[static_cast<std::size_t>(i)];
      if (mm.phase != (pass == 1))
        continue;
      if (mm.phase && !m.active[static_cast<std::size_t>(amb_state(mm.slot, mm.frequency))])
        continue;  // reset by an outlier of this epoch
      // h = P H^T over the active states; S = H P H^T + R.
      double innovation = mm.residual_m;
      for (int k = 0; k < mm.n; ++k)
        innovation -= mm.value[static_cast<std::size_t>(k)] *
                      m.dx[static_cast<std::size_t>(mm.index[static_cast<std::size_t>(k)])];
      double hph = 0.0;
      for (int a = 0; a < m.num_active; ++a) {
        const int r = m.active_list[static_cast<std::size_t>(a)];
        double v = 0.0;
        for (int k = 0; k < mm.n; ++k)
          v +=
              m.p(r, mm.index[static_cast<std::size_t>(k)]) * mm.value[static_cast<std::size_t>(k)];
        m.h[static_cast<std::size_t>(r)] = v;
      }
      for (int k = 0; k < mm.n; ++k)
        hph += mm.value[static_cast<std::size_t>(k)] *
               m.h[static_cast<std::size_t>(mm.index[static_cast<std::size_t>(k)])];
      const double s = hph + mm.variance_m2;
      const double limit = mm.phase ? config_.phase_outlier_min_m : config_.code_outlier_min_m;
      if (std::abs(innovation) > config_.outlier_sigma * std::sqrt(s) &&
          std::abs(innovation) > limit) {
        if (mm.phase) {
          ++counters_.phase_outliers;
          const int a = amb_state(mm.slot, mm.frequency);
          // The ambiguity starts again next epoch from its code.
          m.deactivate(a);
          m.dx[static_cast<std::size_t>(a)] = 0.0;
          m.rebuild_active();
        } else {
          ++counters_.code_outliers;
        }
        continue;
      }
      for (int a = 0; a < m.num_active; ++a) {
        const int r = m.active_list[static_cast<std::size_t>(a)];
        m.dx[static_cast<std::size_t>(r)] += m.h[static_cast<std::size_t>(r)] * innovation / s;
      }
      for (int a = 0; a < m.num_active; ++a) {
        const int r = m.active_list[static_cast<std::size_t>(a)];
        const double hr = m.h[static_cast<std::size_t>(r)] / s;
        for (int c = 0; c < m.num_active; ++c) {
          const int col = m.active_list[static_cast<std::size_t>(c)];
          m.p(r, col) -= hr * m.h[static_cast<std::size_t>(col)];
        }
      }
      if (mm.phase)
        ++num_phase;
      else
        ++num_code;
    }
  }
  for (int a = 0; a < m.num_active; ++a) {
    const int r = m.active_list[static_cast<std::size_t>(a)];
    m.x(r) += m.dx[static_cast<std::size_t>(r)];
  }
  // Keep P symmetric.
  for (int a = 0; a < m.num_active; ++a) {
    const int r = m.active_list[static_cast<std::size_t>(a)];
    for (int c = a + 1; c < m.num_active; ++c) {
      const int col = m.active_list[static_cast<std::size_t>(c)];
      const double v = 0.5 * (m.p(r, col) + m.p(col, r));
      m.p(r, col) = v;
      m.p(col, r) = v;
    }
  }

  if (num_code < 4) {
    ++counters_.too_few;
    finish_motion(epoch.time, predicted, motion_step, sol);
    if (predicted && ++m.ins_rejected >= config_.motion_max_rejected_epochs) {
      for (int k = 0; k < kPppMotionStates; ++k)
        m.deactivate(kIns + k);
      m.ins_active = false;
      m.ins_rejected = 0;
      m.have_solution = false;  // the kinematic model starts again from the SPP
      motion_->lost();
      ++counters_.motion_losses;
    }
    sol.epoch_time_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
    return sol;
  }
  ++counters_.solved;
  m.have_solution = true;
  m.ins_rejected = 0;
  sol.status = PppStatus::kFloat;
  sol.position_ecef_m = m.x.segment<3>(kPos) + lever;  // the antenna (marker)
  sol.position_cov_ecef_m2 = m.p.block<3, 3>(kPos, kPos);
  sol.zwd_m = m.x(kZwd);
  sol.clock_m = m.active[kClock] ? m.x(kClock) : m.x(kClock + 1);
  sol.num_satellites = sats;
  sol.num_code = num_code;
  sol.num_phase = num_phase;
  sol.float_position_ecef_m = sol.position_ecef_m;
  if (config_.ambiguity_resolution) {
    resolve_ambiguities(lever, &sol);
    // The motion model takes the filter's (float) solution.
    const Eigen::Vector3d fixed_position = sol.position_ecef_m;
    const Eigen::Matrix3d fixed_cov = sol.position_cov_ecef_m2;
    sol.position_ecef_m = sol.float_position_ecef_m;
    sol.position_cov_ecef_m2 = m.p.block<3, 3>(kPos, kPos);
    finish_motion(epoch.time, predicted, motion_step, sol);
    sol.position_ecef_m = fixed_position;
    sol.position_cov_ecef_m2 = fixed_cov;
  } else {
    finish_motion(epoch.time, predicted, motion_step, sol);
  }
  sol.epoch_time_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  return sol;
}

void PppSolver::finish_motion(GpsTime t, bool predicted, const PppMotionStep& step,
                              const PppSolution& sol) noexcept {
  if (motion_ == nullptr)
    return;
  Impl& m = *impl_;
  PppVector15 dx = PppVector15::Zero();
  if (predicted) {
    dx.head<3>() = m.x.segment<3>(kPos) - step.position_m;
    for (int k = 0; k < kPppMotionStates; ++k) {
      dx(3 + k) = m.x(kIns + k);
      m.x(kIns + k) = 0.0;
    }
    (void)motion_->corrected(t, true, sol, dx, nullptr);
    return;
  }
  PppMotionStart start;
  if (!motion_->corrected(t, false, sol, dx, &start))
    return;
  // The model starts here: the position state becomes the IMU's (its
  // covariance and correlations stay), the INS error states join.
  m.x.segment<3>(kPos) -= start.lever_ecef_m;
  for (int k = 0; k < kPppMotionStates; ++k)
    m.activate(kIns + k, 0.0, start.sigma(k));
  m.ins_active = true;
  ++counters_.motion_starts;
}

// ---- Ambiguity resolution ---------------------------------------------------
//
// Per system a reference satellite: the highest above ar_min_elevation_rad
// whose first-frequency ambiguity is converged (its standard deviation within
// 1.5 times the system's smallest). Between-satellite SDs (cycles) of the
// others: wide lane N1 - N2 first (AmbiguityResolver: ratio test, success
// rate, partial fixing), the joint vector conditioned on the fixed wide
// lanes (GaussianConditioner), then the first frequency of the SDs whose
// wide lane is fixed, conditioned again. The filter is not changed (no hold).
void PppSolver::resolve_ambiguities(const Eigen::Vector3d& lever, PppSolution* sol) noexcept {
  Impl& m = *impl_;
  const auto var_cycles = [&](int slot, int f) {
    const int a = amb_state(slot, f);
    const double l = m.wavelength[static_cast<std::size_t>(slot)][static_cast<std::size_t>(f)];
    return m.p(a, a) / (l * l);
  };
  const auto eligible = [&](int s) {
    const auto su = static_cast<std::size_t>(s);
    return m.in_epoch[su] && m.active[static_cast<std::size_t>(amb_state(s, 0))] &&
           m.active[static_cast<std::size_t>(amb_state(s, 1))] &&
           m.elevation[su] >= config_.ar_min_elevation_rad;
  };
  int n = 0;
  for (int sys = 0; sys < kPppNumClocks; ++sys) {
    const int lo = sys == 0 ? 0 : 32;
    const int hi = sys == 0 ? 32 : kPppMaxSatellites;
    double min_var = std::numeric_limits<double>::infinity();
    for (int s = lo; s < hi; ++s) {
      if (eligible(s))
        min_var = std::min(min_var, var_cycles(s, 0));
    }
    int ref = -1;
    for (int s = lo; s < hi; ++s) {
      if (eligible(s) && var_cycles(s, 0) <= 2.25 * min_var &&
          (ref < 0 ||
           m.elevation[static_cast<std::size_t>(s)] > m.elevation[static_cast<std::size_t>(ref)]))
        ref = s;
    }
    if (ref < 0)
      continue;
    for (int s = lo; s < hi && n < kMaxAmbiguities; ++s) {
      if (s == ref || !eligible(s))
        continue;
      m.sd_sat[static_cast<std::size_t>(n)] = s;
      m.sd_ref[static_cast<std::size_t>(n)] = ref;
      ++n;
    }
  }
  if (n < std::min(config_.ar.min_fixed, config_.wide_lane_ar.min_fixed)) {
    ++counters_.ar_too_few;
    return;
  }
  ++counters_.ar_attempts;

  // The joint vector and its covariance from the filter.
  const int dim = 3 + 2 * n;
  for (int k = 0; k < 3; ++k) {
    m.rows[static_cast<std::size_t>(k)] = ArRow{};
    m.rows[static_cast<std::size_t>(k)].add(kPos + k, 1.0);
  }
  for (int i = 0; i < n; ++i) {
    const int s = m.sd_sat[static_cast<std::size_t>(i)];
    const int r = m.sd_ref[static_cast<std::size_t>(i)];
    const auto& ls = m.wavelength[static_cast<std::size_t>(s)];
    const auto& lr = m.wavelength[static_cast<std::size_t>(r)];
    ArRow& wl = m.rows[static_cast<std::size_t>(3 + i)];
    wl = ArRow{};
    wl.add(amb_state(s, 0), 1.0 / ls[0]);
    wl.add(amb_state(r, 0), -1.0 / lr[0]);
    wl.add(amb_state(s, 1), -1.0 / ls[1]);
    wl.add(amb_state(r, 1), 1.0 / lr[1]);
    const auto& ds = m.code_bias_m[static_cast<std::size_t>(s)];
    const auto& dr = m.code_bias_m[static_cast<std::size_t>(r)];
    wl.offset = -(ds[0] / ls[0] - dr[0] / lr[0]) + (ds[1] / ls[1] - dr[1] / lr[1]);
    ArRow& n1 = m.rows[static_cast<std::size_t>(3 + n + i)];
    n1 = ArRow{};
    n1.add(amb_state(s, 0), 1.0 / ls[0]);
    n1.add(amb_state(r, 0), -1.0 / lr[0]);
    n1.offset = -(ds[0] / ls[0] - dr[0] / lr[0]);
  }
  for (int i = 0; i < dim; ++i) {
    const ArRow& ri = m.rows[static_cast<std::size_t>(i)];
    double v = ri.offset;
    for (int a = 0; a < ri.n; ++a)
      v += ri.coef[static_cast<std::size_t>(a)] * m.x(ri.index[static_cast<std::size_t>(a)]);
    m.jx[static_cast<std::size_t>(i)] = v;
    for (int j = 0; j <= i; ++j) {
      const ArRow& rj = m.rows[static_cast<std::size_t>(j)];
      double c = 0.0;
      for (int a = 0; a < ri.n; ++a)
        for (int b = 0; b < rj.n; ++b)
          c += ri.coef[static_cast<std::size_t>(a)] * rj.coef[static_cast<std::size_t>(b)] *
               m.p(ri.index[static_cast<std::size_t>(a)], rj.index[static_cast<std::size_t>(b)]);
      m.jp[static_cast<std::size_t>(i * dim + j)] = c;
      m.jp[static_cast<std::size_t>(j * dim + i)] = c;
    }
  }
  const std::span<double> jx(m.jx.data(), static_cast<std::size_t>(dim));
  const std::span<double> jp(m.jp.data(), static_cast<std::size_t>(dim) * dim);

  // Resolves the entries first..first+count of the joint vector whose
  // `take` flag is set; conditions the joint vector on the fix. Returns the
  // number fixed (0: none validated).
  const auto stage = [&](AmbiguityResolver& resolver, int first, const bool* take,
                         double* ratio) -> int {
    int c = 0;
    for (int i = 0; i < n; ++i) {
      if (take != nullptr && !take[i])
        continue;
      m.sd_of[static_cast<std::size_t>(c++)] = i;
    }
    if (c < resolver.config().min_fixed)
      return 0;
    for (int u = 0; u < c; ++u) {
      const int iu = first + m.sd_of[static_cast<std::size_t>(u)];
      m.a[static_cast<std::size_t>(u)] = m.jx[static_cast<std::size_t>(iu)];
      // Partial fixing drops the least precise first.
      m.priority[static_cast<std::size_t>(u)] = -m.jp[static_cast<std::size_t>(iu * dim + iu)];
      for (int v = 0; v < c; ++v) {
        const int iv = first + m.sd_of[static_cast<std::size_t>(v)];
        m.q[static_cast<std::size_t>(u * c + v)] = m.jp[static_cast<std::size_t>(iu * dim + iv)];
      }
    }
    AmbiguityFix fix;
    const Status resolved = resolver.resolve(
        std::span<const double>(m.a.data(), static_cast<std::size_t>(c)), m.q.data(), c,
        std::span<const double>(m.priority.data(), static_cast<std::size_t>(c)), &fix);
    *ratio = fix.ratio;
    if (!resolved.ok() || !fix.fixed)
      return 0;
    int f = 0;
    for (int u = 0; u < c; ++u) {
      if (!fix.used[static_cast<std::size_t>(u)])
        continue;
      m.fix_index[static_cast<std::size_t>(f)] = first + m.sd_of[static_cast<std::size_t>(u)];
      m.fix_value[static_cast<std::size_t>(f)] = fix.value[static_cast<std::size_t>(u)];
      ++f;
    }
    const Status conditioned = m.conditioner->condition(
        jx, jp, dim, std::span<const int>(m.fix_index.data(), static_cast<std::size_t>(f)),
        std::span<const double>(m.fix_value.data(), static_cast<std::size_t>(f)));
    return conditioned.ok() ? f : 0;
  };

  double wide_ratio = 0.0;
  const int num_wide = stage(*m.wide_resolver, 3, nullptr, &wide_ratio);
  sol->num_wide_fixed = num_wide;
  if (num_wide == 0) {
    ++counters_.ar_wide_refused;
    return;
  }
  bool take[kMaxAmbiguities] = {};
  for (int i = 0; i < n; ++i)
    m.wide_fixed[static_cast<std::size_t>(i)] = false;
  for (int k = 0; k < num_wide; ++k) {
    const int i = m.fix_index[static_cast<std::size_t>(k)] - 3;
    take[i] = true;
    m.wide_fixed[static_cast<std::size_t>(i)] = true;
    m.wide_value[static_cast<std::size_t>(i)] = m.fix_value[static_cast<std::size_t>(k)];
  }
  double ratio = 0.0;
  const int num_fixed = stage(*m.resolver, 3 + n, take, &ratio);
  sol->ratio = ratio;
  if (num_fixed == 0) {
    ++counters_.ar_ratio_refused;
    return;
  }

  // Wrong-fix guard: the fixed position against the float one.
  const Eigen::Vector3d p_fix(m.jx[0], m.jx[1], m.jx[2]);
  const Eigen::Vector3d dp = p_fix - m.x.segment<3>(kPos);
  const Eigen::Matrix3d p_float = m.p.block<3, 3>(kPos, kPos);
  const Eigen::LDLT<Eigen::Matrix3d> ldlt(p_float);
  const double d2 = ldlt.info() == Eigen::Success ? dp.dot(ldlt.solve(dp))
                                                  : std::numeric_limits<double>::infinity();
  if (!(d2 <= config_.ar_guard_sigma * config_.ar_guard_sigma)) {
    ++counters_.ar_guard_refused;
    return;
  }
  ++counters_.ar_fixed;
  sol->status = PppStatus::kFixed;
  sol->position_ecef_m = p_fix + lever;
  Eigen::Matrix3d cov;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c)
      cov(r, c) = m.jp[static_cast<std::size_t>(r * dim + c)];
  sol->position_cov_ecef_m2 = cov;
  sol->num_fixed = num_fixed;
  for (int k = 0; k < num_fixed; ++k) {
    const int i = m.fix_index[static_cast<std::size_t>(k)] - 3 - n;
    const auto iu = static_cast<std::size_t>(i);
    PppFixedSd& out = sol->fixed[static_cast<std::size_t>(k)];
    const int s = m.sd_sat[iu];
    const int r = m.sd_ref[iu];
    out.sat = s < 32 ? SatId{GnssSystem::kGps, static_cast<std::uint8_t>(s + 1)}
                     : SatId{GnssSystem::kGalileo, static_cast<std::uint8_t>(s - 32 + 1)};
    out.reference = r < 32 ? SatId{GnssSystem::kGps, static_cast<std::uint8_t>(r + 1)}
                           : SatId{GnssSystem::kGalileo, static_cast<std::uint8_t>(r - 32 + 1)};
    out.n1 = m.fix_value[static_cast<std::size_t>(k)];
    out.n2 = out.n1 - m.wide_value[iu];
    if (config_.ar_hold && !m.held[static_cast<std::size_t>(s)])
      hold(s, r, out.n1, out.n2);
  }
}

void PppSolver::hold(int slot, int ref, double n1, double n2) noexcept {
  Impl& m = *impl_;
  const auto& ls = m.wavelength[static_cast<std::size_t>(slot)];
  const auto& lr = m.wavelength[static_cast<std::size_t>(ref)];
  const auto& ds = m.code_bias_m[static_cast<std::size_t>(slot)];
  const auto& dr = m.code_bias_m[static_cast<std::size_t>(ref)];
  const double r = config_.ar_hold_sigma_cycles * config_.ar_hold_sigma_cycles;
  const double n[2] = {n1, n2};
  for (int f = 0; f < 2; ++f) {
    ArRow row;
    row.add(amb_state(slot, f), 1.0 / ls[static_cast<std::size_t>(f)]);
    row.add(amb_state(ref, f), -1.0 / lr[static_cast<std::size_t>(f)]);
    row.offset = -(ds[static_cast<std::size_t>(f)] / ls[static_cast<std::size_t>(f)] -
                   dr[static_cast<std::size_t>(f)] / lr[static_cast<std::size_t>(f)]);
    m.scalar_update(row, n[f], r);
  }
  m.held[static_cast<std::size_t>(slot)] = true;
  m.held_ref[static_cast<std::size_t>(slot)] = ref;
  ++counters_.ar_holds;
}

}  // namespace gici::gnss
