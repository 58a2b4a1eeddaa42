#include "gici/estimator/gnss/spp.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <string_view>

#include "gici/core/constants.hpp"
#include "gici/core/geodesy.hpp"
#include "gici/estimator/gnss/atmosphere.hpp"
#include "gici/estimator/gnss/broadcast_orbit.hpp"
#include "gici/estimator/gnss/statistics.hpp"

namespace gici::gnss {
namespace {

// GPS (+ QZSS and SBAS in single point mode), GLONASS, Galileo, BeiDou, NavIC,
// and QZSS on its own in differential mode: there the clock column holds the
// difference of two receivers' biases, which differ between QZSS and GPS
// when the receivers are of different makes.
constexpr int kNumClocks = 6;
constexpr int kQzssDifferentialClock = 5;
constexpr int kMaxUnknowns = 3 + kNumClocks;
constexpr int kMaxRows = static_cast<int>(kMaxSatsPerEpoch);
using MatH = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxRows, kMaxUnknowns>;
using VecR = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxRows, 1>;
using MatN = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxUnknowns, kMaxUnknowns>;
using VecN = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxUnknowns, 1>;

int clock_of(GnssSystem system) noexcept {
  switch (system) {
    case GnssSystem::kGps:
    case GnssSystem::kQzss:
    case GnssSystem::kSbas:
      return 0;
    case GnssSystem::kGlonass:
      return 1;
    case GnssSystem::kGalileo:
      return 2;
    case GnssSystem::kBeidou:
      return 3;
    case GnssSystem::kNavic:
      return 4;
  }
  return 0;
}

GnssSystem system_of_clock(int clock) noexcept {
  constexpr GnssSystem kSystems[kNumClocks] = {GnssSystem::kGps,     GnssSystem::kGlonass,
                                               GnssSystem::kGalileo, GnssSystem::kBeidou,
                                               GnssSystem::kNavic,   GnssSystem::kQzss};
  return kSystems[clock];
}

// Bands used by each system: single frequency, then the second band of the
// ionosphere-free pair.
struct BandPlan {
  int single;
  int second;
};
BandPlan bands_of(GnssSystem system) noexcept {
  switch (system) {
    case GnssSystem::kGps:
    case GnssSystem::kQzss:
    case GnssSystem::kGlonass:
      return {1, 2};
    case GnssSystem::kGalileo:
      return {1, 5};
    case GnssSystem::kBeidou:
      return {2, 6};
    case GnssSystem::kSbas:
      return {1, 5};
    case GnssSystem::kNavic:
      return {5, 9};
  }
  return {1, 2};
}

// Tracking attributes in order of preference for a system's band.
std::string_view attribute_priority(GnssSystem system, int band) noexcept {
  switch (system) {
    case GnssSystem::kGps:
      return band == 1 ? "CWPYXSLM" : band == 2 ? "WPYXLSCD" : "QXI";
    case GnssSystem::kGlonass:
      return "CP";
    case GnssSystem::kGalileo:
      return band == 1 ? "CXB" : "QXI";
    case GnssSystem::kBeidou:
      return band == 1 || band == 5 ? "PXD" : "IXQ";
    case GnssSystem::kQzss:
      return band == 1 ? "CXSLZ" : band == 2 ? "LXS" : "QXI";
    case GnssSystem::kSbas:
      return band == 1 ? "C" : "QXI";
    case GnssSystem::kNavic:
      return "AX";
  }
  return "";
}

const SignalObs* pick_code(const SatObs& sat, int band) noexcept {
  for (char attribute : attribute_priority(sat.sat.system, band)) {
    const SignalObs* s = sat.find(SignalCode{static_cast<std::uint8_t>(band), attribute});
    if (s != nullptr && s->has(SignalObs::kHasCode) && s->pseudorange_m > 1e6 &&
        s->pseudorange_m < 1e8)
      return s;
  }
  return nullptr;
}

struct Meas {
  SatId sat;
  int clock = 0;
  double code_m = 0.0;      // pseudorange (or combination) corrected for group delay
  double iono_scale = 0.0;  // (f_ref / f)^2 of the single-frequency signal, 0 = none
  bool beidou_iono = false;
  double noise_factor = 0.0;  // system factor (x 9 for the ionosphere-free combination)
  double eph_variance = 0.0;  // broadcast orbit and clock variance
  Eigen::Vector3d sat_pos = Eigen::Vector3d::Zero();
  Eigen::Vector3d sat_vel = Eigen::Vector3d::Zero();
  double sat_clock_m = 0.0;
  double sat_drift_m_s = 0.0;
  bool has_doppler = false;
  double range_rate_m_s = 0.0;  // -lambda * D
  double cn0 = 0.0;
  bool excluded = false;
  bool differential = false;
  double base_tropo_m = 0.0;  // differential: the base's modelled troposphere
  // Per iteration.
  bool active = false;
  double elevation = 0.0;
  double variance = 0.0;
  double residual = 0.0;
  Eigen::Vector3d los = Eigen::Vector3d::Zero();  // unit vector receiver -> satellite
};

struct Work {
  std::array<Meas, kMaxSatsPerEpoch> meas;
  int count = 0;
};

}  // namespace

std::string_view to_string(SppReject reason) noexcept {
  switch (reason) {
    case SppReject::kSystemDisabled:
      return "system disabled";
    case SppReject::kNoSignal:
      return "no pseudorange on the configured bands";
    case SppReject::kNoEphemeris:
      return "no valid ephemeris";
    case SppReject::kBadOrbit:
      return "orbit computation failed";
    case SppReject::kLowElevation:
      return "below the elevation mask";
    case SppReject::kLowCn0:
      return "below the C/N0 mask";
    case SppReject::kExcluded:
      return "excluded by fault detection";
    case SppReject::kNoBaseSignal:
      return "no base pseudorange on the same signal";
    case SppReject::kCount:
      break;
  }
  return "unknown";
}

std::string_view to_string(SppStatus status) noexcept {
  switch (status) {
    case SppStatus::kOk:
      return "ok";
    case SppStatus::kTooFewSatellites:
      return "too few satellites";
    case SppStatus::kNotConverged:
      return "not converged";
    case SppStatus::kHighDop:
      return "dilution of precision too high";
    case SppStatus::kFaultNotExcluded:
      return "fault detected and not excluded";
  }
  return "unknown";
}

SppSolver::SppSolver(const SppConfig& config) : config_(config) {}

namespace {

void reject(SppSolution& sol, SppReject reason) noexcept {
  ++sol.rejects[static_cast<std::size_t>(reason)];
}

// Builds the measurement list: signals, satellite states.
void prepare(const SppConfig& cfg, const ObsEpoch& epoch, const SatelliteStateSource& nav, Work& w,
             SppSolution& sol, const ObsEpoch* base,
             const Eigen::Vector3d* base_position) noexcept {
  w.count = 0;
  const bool dual = cfg.frequencies == SppFrequencies::kIonosphereFree;
  for (const SatObs& so : epoch.view()) {
    const GnssSystem system = so.sat.system;
    if (!cfg.systems[static_cast<std::size_t>(system)]) {
      reject(sol, SppReject::kSystemDisabled);
      continue;
    }
    const BandPlan plan = bands_of(system);
    const SignalObs* s1 = pick_code(so, plan.single);
    const SignalObs* s2 = dual ? pick_code(so, plan.second) : nullptr;
    if (s1 == nullptr || (dual && s2 == nullptr)) {
      reject(sol, SppReject::kNoSignal);
      continue;
    }
    if (cfg.cn0_mask_dbhz > 0.0 && s1->has(SignalObs::kHasCn0) &&
        s1->cn0_dbhz < cfg.cn0_mask_dbhz) {
      reject(sol, SppReject::kLowCn0);
      continue;
    }
    std::optional<int> channel;
    if (system == GnssSystem::kGlonass) {
      channel = so.glonass_channel != SatObs::kNoChannel ? std::optional<int>(so.glonass_channel)
                                                         : nav.glonass_channel(so.sat);
      if (!channel) {
        reject(sol, SppReject::kNoEphemeris);
        continue;
      }
    }
    const double f1 = carrier_frequency_hz(system, plan.single, channel).value_or(0.0);
    const double f2 = dual ? carrier_frequency_hz(system, plan.second, channel).value_or(0.0) : 0.0;
    if (f1 <= 0.0 || (dual && f2 <= 0.0)) {
      reject(sol, SppReject::kNoSignal);
      continue;
    }

    // Transmission time from the pseudorange, then the state there.
    const double p1_raw = s1->pseudorange_m;
    const SatObs* base_sat = base != nullptr ? base->find(so.sat) : nullptr;
    const SignalObs* b1 = base_sat != nullptr ? base_sat->find(s1->code) : nullptr;
    const SignalObs* b2 = base_sat != nullptr && s2 != nullptr ? base_sat->find(s2->code) : nullptr;
    if (base != nullptr) {
      const auto usable = [](const SignalObs* b) {
        return b != nullptr && b->has(SignalObs::kHasCode) && b->pseudorange_m > 1e6 &&
               b->pseudorange_m < 1e8;
      };
      if (!usable(b1) || (dual && !usable(b2))) {
        reject(sol, SppReject::kNoBaseSignal);
        continue;
      }
    }
    std::array<Reception, 2> receptions{};
    receptions[0] = Reception{epoch.time, p1_raw};
    if (base != nullptr)
      receptions[1] = Reception{base->time, b1->pseudorange_m};
    std::array<SatState, 2> sat_states{};
    StateRequest request;
    request.sat = so.sat;
    request.receptions = std::span<const Reception>(receptions.data(), base != nullptr ? 2 : 1);
    request.band1 = plan.single;
    request.band2 = dual ? plan.second : 0;
    request.galileo = dual ? GalileoNav::kFnav : GalileoNav::kInav;
    StateResult result;
    result.states = std::span<SatState>(sat_states.data(), 2);
    const Status got = nav.states(request, result);
    if (!got.ok()) {
      reject(sol, got.error().code() == Errc::kNotFound ? SppReject::kNoEphemeris
                                                        : SppReject::kBadOrbit);
      continue;
    }
    const SatState* state = &sat_states[0];
    const SatState* base_state = &sat_states[1];
    const double gd1 = result.group_delay1_s;
    const double gd2 = result.group_delay2_s;

    Meas& m = w.meas[static_cast<std::size_t>(w.count++)];
    m = Meas{};
    m.sat = so.sat;
    m.clock =
        base != nullptr && system == GnssSystem::kQzss ? kQzssDifferentialClock : clock_of(system);
    const double p1 = p1_raw - kSpeedOfLight_m_s * gd1;
    const double sys_factor = cfg.system_variance_factor[static_cast<std::size_t>(system)];
    const double g = dual ? (f1 * f1) / (f1 * f1 - f2 * f2) : 1.0;
    if (dual) {
      const double p2 = s2->pseudorange_m - kSpeedOfLight_m_s * gd2;
      m.code_m = g * p1 - (g - 1.0) * p2;
      m.iono_scale = 0.0;
      m.noise_factor = sys_factor * 9.0;
    } else {
      m.code_m = p1;
      const double f_ref = system == GnssSystem::kBeidou ? kBeidouB1I_hz : kGpsL1_hz;
      m.iono_scale = (f_ref / f1) * (f_ref / f1);
      m.beidou_iono = system == GnssSystem::kBeidou;
      m.noise_factor = sys_factor;
    }
    if (base != nullptr) {
      // Replace the rover pseudorange by P_r - P_b + rho_b (same group delays
      // on both sides: they cancel).
      const double pb1 = b1->pseudorange_m - kSpeedOfLight_m_s * gd1;
      const double pb =
          dual ? g * pb1 - (g - 1.0) * (b2->pseudorange_m - kSpeedOfLight_m_s * gd2) : pb1;
      const Eigen::Vector3d& rb = *base_position;
      const double rho_b =
          (base_state->position_m - rb).norm() + sagnac_correction_m(base_state->position_m, rb);
      m.code_m = m.code_m - pb + rho_b;
      m.differential = true;
      m.iono_scale = 0.0;
      m.noise_factor *= 2.0;  // two receivers' noise
      const Geodetic base_geo = ecef_to_geodetic(rb);
      const AzEl base_azel = azimuth_elevation(base_state->position_m, rb, base_geo);
      m.base_tropo_m = tropo_delay_m(base_geo, base_azel.elevation_rad, base->time);
    }
    m.sat_pos = state->position_m;
    m.sat_vel = state->velocity_m_s;
    // Differential: only the (tiny) change of the satellite clock between the
    // two transmission times remains.
    m.sat_clock_m = kSpeedOfLight_m_s *
                    (base != nullptr ? state->clock_s - base_state->clock_s : state->clock_s);
    m.sat_drift_m_s = kSpeedOfLight_m_s * state->clock_drift_s_s;
    m.cn0 = s1->has(SignalObs::kHasCn0) ? s1->cn0_dbhz : 0.0;
    if (s1->has(SignalObs::kHasDoppler)) {
      m.has_doppler = true;
      m.range_rate_m_s = -s1->doppler_hz * kSpeedOfLight_m_s / f1;
    }
    // Differential: orbit and clock errors cancel over short baselines.
    m.eph_variance = base != nullptr ? 0.0 : state->variance_m2;
  }
}

// Troposphere and ionosphere of measurement m at r (geo its geodetic
// coordinates), and their model variance.
void model_delays(const SppConfig& cfg, const GpsTime& t, const KlobucharParams* gps_iono,
                  const KlobucharParams* bds_iono, const Meas& m, const Eigen::Vector3d& r,
                  const Geodetic& geo, double* tropo, double* iono, double* model_var) noexcept {
  const AzEl azel = azimuth_elevation(m.sat_pos, r, geo);
  *tropo = tropo_delay_m(geo, azel.elevation_rad, t) - m.base_tropo_m;
  // Differential: the two receivers' tropospheres largely cancel.
  const double tropo_sigma =
      (m.differential ? 0.3 : 1.0) * cfg.tropo_model_sigma_m / (std::sin(azel.elevation_rad) + 0.1);
  *model_var += tropo_sigma * tropo_sigma;
  if (m.iono_scale > 0.0) {
    const KlobucharParams* params = m.beidou_iono && bds_iono != nullptr ? bds_iono : gps_iono;
    if (params != nullptr) {
      const double delay_s = (m.beidou_iono && bds_iono != nullptr)
                                 ? beidou_klobuchar_delay_s(*params, t, geo, azel)
                                 : klobuchar_delay_s(*params, t, geo, azel);
      *iono = kSpeedOfLight_m_s * delay_s * m.iono_scale;
      *model_var += (cfg.iono_model_fraction * *iono) * (cfg.iono_model_fraction * *iono);
    } else {
      *model_var += 5.0 * 5.0;
    }
  }
}

// Model, residuals, design matrix and weights at position r and clocks for
// the measurements not excluded and (once the position is known and
// apply_mask is set) above the elevation mask. Returns the number of rows.
int linearise(const SppConfig& cfg, const GpsTime& t, const KlobucharParams* gps_iono,
              const KlobucharParams* bds_iono, Work& w, const Eigen::Vector3d& r,
              const std::array<double, kNumClocks>& clocks, bool apply_mask, MatH& h, VecR& v,
              VecR& weight, std::array<int, kNumClocks>& column, int& cols) noexcept {
  const bool position_known = r.norm() > 6.0e6;
  const Geodetic geo = position_known ? ecef_to_geodetic(r) : Geodetic{};
  // Pass 1: active set and clocks present.
  std::array<int, kNumClocks> used{};
  int rows = 0;
  for (int i = 0; i < w.count; ++i) {
    Meas& m = w.meas[static_cast<std::size_t>(i)];
    m.active = false;
    if (m.excluded)
      continue;
    const Eigen::Vector3d d = m.sat_pos - r;
    m.los = d / d.norm();
    if (position_known) {
      const AzEl azel = azimuth_elevation(m.sat_pos, r, geo);
      m.elevation = azel.elevation_rad;
      if (apply_mask && azel.elevation_rad < cfg.elevation_mask_rad)
        continue;
    } else {
      m.elevation = kHalfPi;
    }
    m.active = true;
    ++used[static_cast<std::size_t>(m.clock)];
    ++rows;
  }
  cols = 3;
  for (int k = 0; k < kNumClocks; ++k)
    column[static_cast<std::size_t>(k)] = used[static_cast<std::size_t>(k)] > 0 ? cols++ : -1;
  h.setZero(rows, cols);
  v.resize(rows);
  weight.resize(rows);

  int row = 0;
  for (int i = 0; i < w.count; ++i) {
    Meas& m = w.meas[static_cast<std::size_t>(i)];
    if (!m.active)
      continue;
    const double range = (m.sat_pos - r).norm() + sagnac_correction_m(m.sat_pos, r);
    double tropo = 0.0;
    double iono = 0.0;
    double model_var = 0.0;
    if (position_known)
      model_delays(cfg, t, gps_iono, bds_iono, m, r, geo, &tropo, &iono, &model_var);
    const double sin_el = std::max(std::sin(m.elevation), 0.05);
    const double noise = cfg.code_sigma_a_m * cfg.code_sigma_a_m +
                         cfg.code_sigma_b_m * cfg.code_sigma_b_m / (sin_el * sin_el);
    const double clock_m = clocks[static_cast<std::size_t>(m.clock)];
    m.residual = m.code_m - (range + clock_m - m.sat_clock_m + tropo + iono);
    m.variance = m.noise_factor * noise + model_var + m.eph_variance;
    h(row, 0) = -m.los.x();
    h(row, 1) = -m.los.y();
    h(row, 2) = -m.los.z();
    h(row, column[static_cast<std::size_t>(m.clock)]) = 1.0;
    v(row) = m.residual;
    weight(row) = 1.0 / m.variance;
    ++row;
  }
  return rows;
}

}  // namespace

SppSolution SppSolver::solve(const ObsEpoch& epoch, const EphemerisStore& nav,
                             const IonoUtcParams& iono) noexcept {
  const BroadcastStates states(nav);
  return solve_impl(epoch, nullptr, nullptr, states, iono);
}

SppSolution SppSolver::solve(const ObsEpoch& epoch, const SatelliteStateSource& states,
                             const IonoUtcParams& iono) noexcept {
  return solve_impl(epoch, nullptr, nullptr, states, iono);
}

SppSolution SppSolver::solve_differential(const ObsEpoch& rover, const ObsEpoch& base,
                                          const Eigen::Vector3d& base_position_ecef_m,
                                          const EphemerisStore& nav,
                                          const IonoUtcParams& iono) noexcept {
  const BroadcastStates states(nav);
  return solve_impl(rover, &base, &base_position_ecef_m, states, iono);
}

SppSolution SppSolver::solve_differential(const ObsEpoch& rover, const ObsEpoch& base,
                                          const Eigen::Vector3d& base_position_ecef_m,
                                          const SatelliteStateSource& states,
                                          const IonoUtcParams& iono) noexcept {
  return solve_impl(rover, &base, &base_position_ecef_m, states, iono);
}

SppSolution SppSolver::solve_impl(const ObsEpoch& epoch, const ObsEpoch* base,
                                  const Eigen::Vector3d* base_position,
                                  const SatelliteStateSource& nav,
                                  const IonoUtcParams& iono) noexcept {
  static thread_local Work w;  // ~30 KiB: kept off the stack, reused every epoch
  SppSolution sol;
  sol.time = epoch.time;
  sol.status = SppStatus::kOk;
  prepare(config_, epoch, nav, w, sol, base, base_position);

  const KlobucharParams* gps_iono = iono.gps_klobuchar ? &*iono.gps_klobuchar : nullptr;
  const KlobucharParams* bds_iono = iono.beidou_klobuchar ? &*iono.beidou_klobuchar : nullptr;

  MatH h;
  VecR v;
  VecR weight;
  std::array<int, kNumClocks> column{};
  int cols = 0;
  Eigen::Vector3d r = have_previous_ ? previous_position_ : Eigen::Vector3d::Zero();
  std::array<double, kNumClocks> clocks{};
  MatN n_inv;
  int rows = 0;

  const auto iterate = [&]() -> bool {
    for (int it = 0; it < config_.max_iterations; ++it) {
      const bool mask = r.norm() > 6.0e6;
      rows = linearise(config_, epoch.time, gps_iono, bds_iono, w, r, clocks, mask, h, v, weight,
                       column, cols);
      sol.iterations = it + 1;
      if (rows < cols)
        return false;
      const MatH hw = weight.asDiagonal() * h;
      const MatN normal = h.transpose() * hw;
      const VecN rhs = hw.transpose() * v;
      const Eigen::LDLT<MatN> ldlt(normal);
      if (ldlt.info() != Eigen::Success)
        return false;
      const VecN dx = ldlt.solve(rhs);
      r += dx.head<3>();
      for (int k = 0; k < kNumClocks; ++k) {
        const int c = column[static_cast<std::size_t>(k)];
        if (c >= 0)
          clocks[static_cast<std::size_t>(k)] += dx(c);
      }
      if (dx.norm() < config_.convergence_m && mask) {
        rows = linearise(config_, epoch.time, gps_iono, bds_iono, w, r, clocks, true, h, v, weight,
                         column, cols);
        if (rows < cols)
          return false;
        const MatN final_normal = h.transpose() * (weight.asDiagonal() * h);
        n_inv = final_normal.ldlt().solve(MatN::Identity(cols, cols));
        return true;
      }
    }
    return false;
  };

  const bool converged = iterate();
  const auto too_few = [&] { return rows < cols; };
  if (!converged) {
    sol.status = too_few() ? SppStatus::kTooFewSatellites : SppStatus::kNotConverged;
    // Count the elevation rejections of the last linearisation.
    for (int i = 0; i < w.count; ++i) {
      if (!w.meas[static_cast<std::size_t>(i)].active &&
          !w.meas[static_cast<std::size_t>(i)].excluded)
        reject(sol, SppReject::kLowElevation);
    }
    return sol;
  }

  // Fault detection and exclusion.
  for (;;) {
    const double chi2 = (v.array().square() * weight.array()).sum();
    const int dof = rows - cols;
    sol.chi_square = chi2;
    sol.chi_square_threshold =
        dof > 0 ? chi_square_quantile(1.0 - config_.probability_false_alarm, dof) : 0.0;
    if (dof <= 0 || chi2 <= sol.chi_square_threshold || !config_.fault_exclusion)
      break;
    if (sol.num_excluded >= std::min<int>(config_.max_exclusions, sol.excluded.size()) || dof < 2) {
      sol.status = SppStatus::kFaultNotExcluded;
      break;
    }
    // Standardised residuals: v_i / sqrt(sigma_i^2 - h_i N^-1 h_i^T).
    int worst_row = -1;
    double worst = 0.0;
    for (int i = 0; i < rows; ++i) {
      const double redundancy = 1.0 / weight(i) - (h.row(i) * n_inv * h.row(i).transpose())(0, 0);
      if (redundancy <= 1e-12)
        continue;
      const double z = std::abs(v(i)) / std::sqrt(redundancy);
      if (z > worst) {
        worst = z;
        worst_row = i;
      }
    }
    if (worst_row < 0) {
      sol.status = SppStatus::kFaultNotExcluded;
      break;
    }
    int row = 0;
    for (int i = 0; i < w.count; ++i) {
      Meas& m = w.meas[static_cast<std::size_t>(i)];
      if (!m.active)
        continue;
      if (row++ == worst_row) {
        m.excluded = true;
        sol.excluded[static_cast<std::size_t>(sol.num_excluded++)] = m.sat;
        reject(sol, SppReject::kExcluded);
        break;
      }
    }
    if (!iterate()) {
      sol.status = too_few() ? SppStatus::kTooFewSatellites : SppStatus::kNotConverged;
      return sol;
    }
  }

  // Elevation rejections of the final set.
  for (int i = 0; i < w.count; ++i) {
    const Meas& m = w.meas[static_cast<std::size_t>(i)];
    if (!m.active && !m.excluded)
      reject(sol, SppReject::kLowElevation);
  }

  sol.position_ecef_m = r;
  sol.position_cov_ecef_m2 = n_inv.topLeftCorner<3, 3>();
  for (int k = 0; k < kNumClocks; ++k) {
    const int c = column[static_cast<std::size_t>(k)];
    if (c >= 0) {
      const auto sys = static_cast<std::size_t>(system_of_clock(k));
      sol.clock_m[sys] = clocks[static_cast<std::size_t>(k)];
      sol.has_clock[sys] = true;
    }
  }
  sol.num_satellites = rows;
  sol.residual_rms_m = std::sqrt(v.squaredNorm() / std::max(rows, 1));

  // DOPs from the unweighted geometry in ENU.
  const Geodetic geo = ecef_to_geodetic(r);
  const Eigen::Matrix3d r_enu = rotation_ecef_to_enu(geo);
  MatH g = h;
  for (int i = 0; i < rows; ++i)
    g.row(i).head<3>() = (r_enu * h.row(i).head<3>().transpose()).transpose();
  const MatN q = (g.transpose() * g).ldlt().solve(MatN::Identity(cols, cols));
  sol.dops.hdop = std::sqrt(q(0, 0) + q(1, 1));
  sol.dops.vdop = std::sqrt(q(2, 2));
  sol.dops.pdop = std::sqrt(q(0, 0) + q(1, 1) + q(2, 2));
  double tdop2 = 0.0;
  for (int c = 3; c < cols; ++c)
    tdop2 += q(c, c);
  sol.dops.tdop = std::sqrt(tdop2 / std::max(cols - 3, 1));
  sol.dops.gdop = std::sqrt(q.trace());

  // Protection levels (weighted RAIM) in ENU.
  {
    const MatH gw = weight.asDiagonal() * g;
    const MatN normal_enu = g.transpose() * gw;
    const MatN cov_enu = normal_enu.ldlt().solve(MatN::Identity(cols, cols));
    const double threshold = sol.chi_square_threshold > 0.0 ? sol.chi_square_threshold : 0.0;
    double max_h = 0.0;
    double max_v = 0.0;
    for (int i = 0; i < rows; ++i) {
      const VecN s_col = cov_enu * g.row(i).transpose() * weight(i);  // column i of S
      const double hs = (g.row(i) * s_col)(0, 0);
      if (1.0 - hs <= 1e-12)
        continue;
      const double sigma = 1.0 / std::sqrt(weight(i));
      const double scale = sigma / std::sqrt(1.0 - hs);
      max_h = std::max(max_h, std::hypot(s_col(0), s_col(1)) * scale);
      max_v = std::max(max_v, std::abs(s_col(2)) * scale);
    }
    const double k_md = normal_quantile(1.0 - config_.probability_missed_detection);
    const double ee = 0.5 * (cov_enu(0, 0) + cov_enu(1, 1));
    const double dd = 0.5 * (cov_enu(0, 0) - cov_enu(1, 1));
    const double semi_major = std::sqrt(ee + std::sqrt(dd * dd + cov_enu(0, 1) * cov_enu(0, 1)));
    sol.hpl_m = max_h * std::sqrt(threshold) + k_md * semi_major;
    sol.vpl_m = max_v * std::sqrt(threshold) + k_md * std::sqrt(cov_enu(2, 2));
  }

  if (sol.status == SppStatus::kOk && sol.dops.gdop > config_.max_gdop)
    sol.status = SppStatus::kHighDop;

  // Doppler velocity and clock drift: -lambda D - u.v_s + c ddt_s = -u.v_r + c ddt_r.
  if (config_.doppler_velocity) {
    Eigen::Matrix<double, Eigen::Dynamic, 4, 0, kMaxRows, 4> hv(rows, 4);
    VecR y(rows);
    VecR wv(rows);
    int n = 0;
    for (int i = 0; i < w.count; ++i) {
      const Meas& m = w.meas[static_cast<std::size_t>(i)];
      if (!m.active || !m.has_doppler)
        continue;
      hv.row(n) << -m.los.x(), -m.los.y(), -m.los.z(), 1.0;
      y(n) = m.range_rate_m_s - m.los.dot(m.sat_vel) + m.sat_drift_m_s;
      const double sin_el = std::max(std::sin(m.elevation), 0.05);
      wv(n) = sin_el * sin_el;
      ++n;
    }
    if (n >= 5) {
      const auto hvn = hv.topRows(n);
      const Eigen::Matrix4d normal = hvn.transpose() * wv.head(n).asDiagonal() * hvn;
      const Eigen::Vector4d x =
          normal.ldlt().solve(hvn.transpose() * wv.head(n).asDiagonal() * y.head(n));
      sol.velocity_ecef_m_s = x.head<3>();
      sol.clock_drift_m_s = x(3);
      sol.has_velocity = true;
    }
  }

  if (sol.ok()) {
    have_previous_ = true;
    previous_position_ = r;
  }
  return sol;
}

void SppSolver::measurements(const ObsEpoch& epoch, const SatelliteStateSource& states,
                             const IonoUtcParams& iono, const Eigen::Vector3d& position,
                             CodeMeasurements* out) const noexcept {
  static thread_local Work w;
  SppSolution rejects;
  prepare(config_, epoch, states, w, rejects, nullptr, nullptr);
  out->time = epoch.time;
  out->count = 0;
  out->rejects = rejects.rejects;
  const KlobucharParams* gps_iono = iono.gps_klobuchar ? &*iono.gps_klobuchar : nullptr;
  const KlobucharParams* bds_iono = iono.beidou_klobuchar ? &*iono.beidou_klobuchar : nullptr;
  const Geodetic geo = ecef_to_geodetic(position);
  for (int i = 0; i < w.count; ++i) {
    const Meas& m = w.meas[static_cast<std::size_t>(i)];
    const AzEl azel = azimuth_elevation(m.sat_pos, position, geo);
    if (azel.elevation_rad < config_.elevation_mask_rad) {
      ++out->rejects[static_cast<std::size_t>(SppReject::kLowElevation)];
      continue;
    }
    double tropo = 0.0, iono_m = 0.0, model_var = 0.0;
    model_delays(config_, epoch.time, gps_iono, bds_iono, m, position, geo, &tropo, &iono_m,
                 &model_var);
    const double sin_el = std::max(std::sin(azel.elevation_rad), 0.05);
    const double noise = config_.code_sigma_a_m * config_.code_sigma_a_m +
                         config_.code_sigma_b_m * config_.code_sigma_b_m / (sin_el * sin_el);
    CodeMeasurement& c = out->items[static_cast<std::size_t>(out->count++)];
    c.sat = m.sat;
    c.clock = m.clock;
    c.sat_position_m = m.sat_pos;
    c.sat_velocity_m_s = m.sat_vel;
    c.pseudorange_m = m.code_m + m.sat_clock_m - tropo - iono_m;
    c.variance_m2 = m.noise_factor * noise + model_var + m.eph_variance;
    c.has_range_rate = m.has_doppler;
    c.range_rate_m_s = m.range_rate_m_s + m.sat_drift_m_s;
    c.elevation_rad = azel.elevation_rad;
    c.cn0_dbhz = m.cn0;
  }
}

}  // namespace gici::gnss
