#include "gici/estimator/gnss/ssr_states.hpp"

#include <Eigen/Geometry>
#include <cmath>

#include "gici/core/constants.hpp"

namespace gici::gnss {
namespace {

// Columns e_radial, e_along, e_cross (RTCM 10403.3 3.5.13).
Eigen::Matrix3d rac_frame(const Eigen::Vector3d& r, const Eigen::Vector3d& v) noexcept {
  const Eigen::Vector3d e_along = v.normalized();
  const Eigen::Vector3d e_cross = r.cross(v).normalized();
  const Eigen::Vector3d e_radial = e_along.cross(e_cross);
  Eigen::Matrix3d m;
  m.col(0) = e_radial;
  m.col(1) = e_along;
  m.col(2) = e_cross;
  return m;
}

bool kepler_system(GnssSystem s) noexcept {
  return s == GnssSystem::kGps || s == GnssSystem::kGalileo || s == GnssSystem::kQzss ||
         s == GnssSystem::kBeidou;
}

}  // namespace

Eigen::Vector3d ssr_rac_to_ecef(const Eigen::Vector3d& r_ecef_m, const Eigen::Vector3d& v_ecef_m_s,
                                const Eigen::Vector3d& rac_m) noexcept {
  return rac_frame(r_ecef_m, v_ecef_m_s) * rac_m;
}

Eigen::Vector3d ssr_ecef_to_rac(const Eigen::Vector3d& r_ecef_m, const Eigen::Vector3d& v_ecef_m_s,
                                const Eigen::Vector3d& ecef_m) noexcept {
  return rac_frame(r_ecef_m, v_ecef_m_s).transpose() * ecef_m;
}

SsrStates::SsrStates(const EphemerisStore& broadcast, const AntennaSet* antennas,
                     SsrStatesOptions options) noexcept
    : broadcast_(&broadcast), antennas_(antennas), options_(options) {}

std::array<int, 2> ssr_if_bands(GnssSystem system) noexcept {
  switch (system) {
    case GnssSystem::kGalileo:
      return {1, 5};
    case GnssSystem::kBeidou:
      return {2, 6};
    default:
      return {1, 2};
  }
}

void SsrStates::add(const SsrMessage& m) noexcept {
  ++counts_.messages;
  const SsrHeader& h = m.header;
  if (h.kind == SsrKind::kUra) {
    ++counts_.unsupported_kind;
    return;
  }
  if (!has_solution_) {
    has_solution_ = true;
    provider_ = h.provider_id;
    solution_ = h.solution_id;
  } else if (h.provider_id != provider_ || h.solution_id != solution_) {
    ++counts_.other_solution;
    return;
  }
  const Stamp stamp{true, h.epoch, h.update_interval_s, h.iod_ssr};
  const bool orbit = h.kind == SsrKind::kOrbit || h.kind == SsrKind::kCombined;
  const bool clock = h.kind == SsrKind::kClock || h.kind == SsrKind::kCombined;
  const auto newer = [&](const Stamp& held) {
    if (held.valid && h.epoch < held.t0) {
      ++counts_.older_epoch;
      return false;
    }
    return true;
  };
  for (std::size_t i = 0; i < m.num_sats && i < kSsrMaxSats; ++i) {
    const SsrSatellite& s = m.sats[i];
    const int index = sat_index(s.sat);
    if (index < 0)
      continue;
    ++counts_.satellites;
    Record& r = records_[static_cast<std::size_t>(index)];
    if (orbit && newer(r.orbit)) {
      r.orbit = stamp;
      r.reference = h.message_number == 4076 ? SsrReference::kCentreOfMass
                                             : SsrReference::kAntennaPhaseCentre;
      r.iod = static_cast<int>(s.iod);
      r.orbit_m = s.orbit_m;
      r.orbit_rate_m_s = s.orbit_rate_m_s;
    }
    if (clock && newer(r.clock)) {
      r.clock = stamp;
      r.clock_c = s.clock;
    }
    if (h.kind == SsrKind::kHighRateClock && newer(r.high_rate)) {
      r.high_rate = stamp;
      r.high_rate_m = s.high_rate_clock_m;
    }
    if (h.kind == SsrKind::kCodeBias)
      code_bias_systems_[static_cast<std::size_t>(s.sat.system)] = true;
    if (h.kind == SsrKind::kPhaseBias)
      phase_bias_systems_[static_cast<std::size_t>(s.sat.system)] = true;
    if (h.kind == SsrKind::kPhaseBias && newer(r.phase_bias)) {
      r.phase_bias = stamp;
      r.num_phase_biases = s.num_phase_biases;
      r.phase_biases = s.phase_biases;
    }
    if (h.kind == SsrKind::kCodeBias && newer(r.bias)) {
      r.bias = stamp;
      r.num_biases = s.num_code_biases;
      r.biases = s.code_biases;
    }
  }
}

SsrStates::BiasLookup SsrStates::code_bias_m(SatId sat, SignalCode code, GpsTime t,
                                             double* bias_m) const noexcept {
  const Record* r = record(sat);
  if (r == nullptr || !fresh(r->bias, t))
    return BiasLookup::kNoRecord;
  for (std::size_t b = 0; b < r->num_biases; ++b) {
    if (r->biases[b].code == code) {
      *bias_m = r->biases[b].bias_m;
      return BiasLookup::kFound;
    }
  }
  return BiasLookup::kNoSignal;
}

SsrStates::BiasLookup SsrStates::phase_bias_m(SatId sat, SignalCode code, GpsTime t,
                                              double* bias_m) const noexcept {
  const Record* r = record(sat);
  if (r == nullptr || !fresh(r->phase_bias, t))
    return BiasLookup::kNoRecord;
  for (std::size_t b = 0; b < r->num_phase_biases; ++b) {
    if (r->phase_biases[b].code == code) {
      *bias_m = r->phase_biases[b].bias_m;
      return BiasLookup::kFound;
    }
  }
  return BiasLookup::kNoSignal;
}

bool SsrStates::fresh(const Stamp& s, GpsTime t) const noexcept {
  const double limit = options_.max_age_intervals * s.interval_s + options_.age_margin_s;
  return s.valid && std::abs((t - s.t0).to_seconds()) <= limit;
}

const SsrStates::Record* SsrStates::record(SatId sat) const noexcept {
  const int index = sat_index(sat);
  return index < 0 ? nullptr : &records_[static_cast<std::size_t>(index)];
}

Result<SatState> SsrStates::corrected_state(SatId sat, GpsTime t,
                                            SsrCorrection* correction) const noexcept {
  const Record* r = record(sat);
  if (r == nullptr)
    return make_error(Errc::kInvalidArgument, "ssr: invalid satellite {}", sat);
  if (!kepler_system(sat.system)) {
    ++counts_.unsupported_system;
    return make_error(Errc::kNotFound, "ssr: {}: corrections of this system are not applied", sat);
  }
  if (!r->orbit.valid) {
    ++counts_.no_orbit;
    return make_error(Errc::kNotFound, "ssr: {}: no orbit correction", sat);
  }
  if (!r->clock.valid) {
    ++counts_.no_clock;
    return make_error(Errc::kNotFound, "ssr: {}: no clock correction", sat);
  }
  if (!fresh(r->orbit, t)) {
    ++counts_.stale_orbit;
    return make_error(Errc::kNotFound, "ssr: {}: orbit correction of {} s ago is too old", sat,
                      (t - r->orbit.t0).to_seconds());
  }
  if (!fresh(r->clock, t)) {
    ++counts_.stale_clock;
    return make_error(Errc::kNotFound, "ssr: {}: clock correction of {} s ago is too old", sat,
                      (t - r->clock.t0).to_seconds());
  }
  if (r->orbit.iod_ssr != r->clock.iod_ssr) {
    ++counts_.iod_ssr_mismatch;
    return make_error(Errc::kNotFound, "ssr: {}: orbit IOD SSR {} and clock IOD SSR {} differ", sat,
                      r->orbit.iod_ssr, r->clock.iod_ssr);
  }
  const KeplerEphemeris* eph = broadcast_->select_kepler_iod(sat, r->iod, t, options_.galileo);
  if (eph == nullptr) {
    ++counts_.no_iod_match;
    return make_error(Errc::kNotFound, "ssr: {}: no broadcast ephemeris of IOD {}", sat, r->iod);
  }
  auto state = satellite_state(*eph, t);
  if (!state.ok())
    return state.error();
  const double dt_o = (t - r->orbit.t0).to_seconds();
  const Eigen::Vector3d d_rac(r->orbit_m[0] + r->orbit_rate_m_s[0] * dt_o,
                              r->orbit_m[1] + r->orbit_rate_m_s[1] * dt_o,
                              r->orbit_m[2] + r->orbit_rate_m_s[2] * dt_o);
  const Eigen::Matrix3d frame = rac_frame(state->position_m, state->velocity_m_s);
  const Eigen::Vector3d d_x = frame * d_rac;
  const Eigen::Vector3d d_v =
      frame * Eigen::Vector3d(r->orbit_rate_m_s[0], r->orbit_rate_m_s[1], r->orbit_rate_m_s[2]);
  const double dt_c = (t - r->clock.t0).to_seconds();
  double d_c = r->clock_c[0] + r->clock_c[1] * dt_c + r->clock_c[2] * dt_c * dt_c;
  if (fresh(r->high_rate, t) && r->high_rate.iod_ssr == r->clock.iod_ssr)
    d_c += r->high_rate_m;
  const double d_c_rate = r->clock_c[1] + 2.0 * r->clock_c[2] * dt_c;
  SatState out = *state;
  out.position_m = state->position_m - d_x;
  out.velocity_m_s = state->velocity_m_s - d_v;
  out.clock_s = state->clock_s + d_c / kSpeedOfLight_m_s;
  out.clock_drift_s_s = state->clock_drift_s_s + d_c_rate / kSpeedOfLight_m_s;
  out.variance_m2 = options_.variance_m2;
  if (correction != nullptr) {
    correction->iod = r->iod;
    correction->orbit_rac_m = d_rac;
    correction->orbit_ecef_m = d_x;
    correction->clock_m = d_c;
    correction->reference = r->reference;
  }
  return out;
}

Result<Eigen::Vector3d> SsrStates::antenna_offset_ecef_m(SatId sat, GpsTime t,
                                                         const Eigen::Vector3d& com_ecef_m,
                                                         int band1, int band2) const noexcept {
  return satellite_antenna_offset_ecef_m(antennas_, options_.missing_antenna, sat, t, com_ecef_m,
                                         band1, band2);
}

Result<SatState> SsrStates::centre_of_mass_state(SatId sat, GpsTime t) const noexcept {
  SsrCorrection c;
  auto state = corrected_state(sat, t, &c);
  if (!state.ok() || c.reference == SsrReference::kCentreOfMass)
    return state;
  const auto bands = ssr_if_bands(sat.system);
  auto off = antenna_offset_ecef_m(sat, t, state->position_m, bands[0], bands[1]);
  if (!off.ok()) {
    ++counts_.no_antenna;
    return off.error();
  }
  state->position_m -= *off;
  return state;
}

Result<SatState> SsrStates::antenna_state(SatId sat, GpsTime t, int band1,
                                          int band2) const noexcept {
  auto com = centre_of_mass_state(sat, t);
  if (!com.ok())
    return com;
  auto off = antenna_offset_ecef_m(sat, t, com->position_m, band1, band2);
  if (!off.ok()) {
    ++counts_.no_antenna;
    return off.error();
  }
  com->position_m += *off;
  return com;
}

Status SsrStates::states(const StateRequest& request, StateResult& out) const noexcept {
  out.group_delay1_s = 0.0;
  out.group_delay2_s = 0.0;
  if (request.receptions.empty() || out.states.size() < request.receptions.size())
    return make_error(Errc::kInvalidArgument, "no reception or no room for the states");
  for (std::size_t i = 0; i < request.receptions.size(); ++i) {
    const Reception& rx = request.receptions[i];
    const GpsTime t_tx = rx.time - Duration::from_seconds(rx.pseudorange_m / kSpeedOfLight_m_s);
    auto first = corrected_state(request.sat, t_tx);
    if (!first.ok())
      return first.error();
    auto state = antenna_state(request.sat, t_tx - Duration::from_seconds(first->clock_s),
                               request.band1, request.band2);
    if (!state.ok())
      return state.error();
    out.states[i] = *state;
  }
  const Record* r = record(request.sat);
  const Reception& rx = request.receptions.front();
  const GpsTime t_tx = rx.time - Duration::from_seconds(rx.pseudorange_m / kSpeedOfLight_m_s);
  const KeplerEphemeris* eph = broadcast_->select_kepler(request.sat, t_tx, request.galileo);
  const auto group_delay = [&](int band) {
    if (fresh(r->bias, t_tx)) {
      for (std::size_t b = 0; b < r->num_biases; ++b) {
        if (r->biases[b].code.band == band)
          return -r->biases[b].bias_m / kSpeedOfLight_m_s;
      }
    }
    return eph != nullptr ? broadcast_group_delay_s(*eph, band) : 0.0;
  };
  out.group_delay1_s = group_delay(request.band1);
  out.group_delay2_s = request.band2 > 0 ? group_delay(request.band2) : 0.0;
  return Status::success();
}

}  // namespace gici::gnss
