#include "gici/scenario/gnss_sim.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "gici/core/constants.hpp"
#include "gici/estimator/gnss/atmosphere.hpp"
#include "gici/estimator/gnss/broadcast_orbit.hpp"
#include "gici/estimator/gnss/satellite_states.hpp"
#include "gici/estimator/ins/earth.hpp"

namespace gici::scenario {
namespace {

constexpr double kC = kSpeedOfLight_m_s;
constexpr double kDopplerStep_s = 0.05;

SignalCode sig(int band, char attribute) {
  return SignalCode{static_cast<std::uint8_t>(band), attribute};
}

// Range, satellite state and transmission time for a receiver at p_rx at
// true reception time t_rx.
struct Geometry {
  double range_m = 0.0;
  double sat_clock_s = 0.0;
  Eigen::Vector3d sat_in_rx_frame = Eigen::Vector3d::Zero();
};

Result<Geometry> geometry(const KeplerEphemeris& eph, const Eigen::Vector3d& p_rx, GpsTime t_rx) {
  Geometry g;
  double tau = 0.075;
  for (int i = 0; i < 6; ++i) {
    const GpsTime t_tx = t_rx - Duration::from_seconds(tau);
    auto st = gnss::satellite_state(eph, t_tx);
    if (!st.ok())
      return st.error();
    g.sat_in_rx_frame = ins::earth_rotation_over(-tau) * st->position_m;
    g.sat_clock_s = st->clock_s;
    const double range = (g.sat_in_rx_frame - p_rx).norm();
    const double next = range / kC;
    g.range_m = range;
    if (std::abs(next - tau) < 1e-13) {
      tau = next;
      break;
    }
    tau = next;
  }
  return g;
}

double band_offset_db(int band) {
  if (band == 2)
    return -3.0;
  if (band == 5 || band == 7)
    return 2.0;
  return 0.0;
}

double code_factor(GnssSystem system, SignalCode s) {
  if (s.band == 5 || s.band == 7)
    return 0.4;
  if (system == GnssSystem::kGps && s.band == 2 && s.attribute == 'W')
    return 1.5;
  return 1.0;
}

}  // namespace

std::vector<SignalSet> default_signal_sets() {
  return {
      {GnssSystem::kGps, {sig(1, 'C'), sig(2, 'W'), sig(5, 'Q')}},
      {GnssSystem::kGalileo, {sig(1, 'C'), sig(7, 'Q'), sig(5, 'Q')}},
      {GnssSystem::kQzss, {sig(1, 'C'), sig(2, 'L'), sig(5, 'Q')}},
      {GnssSystem::kBeidou, {sig(2, 'I'), sig(7, 'I'), sig(6, 'I')}},
  };
}

GnssReceiverSim::GnssReceiverSim(std::string name, const gnss::EphemerisStore& store,
                                 std::optional<KlobucharParams> iono, std::vector<SatId> sats,
                                 std::vector<SignalSet> signals, GnssErrorConfig errors,
                                 ClockConfig clock, SceneProfile scene, std::uint64_t seed)
    : name_(std::move(name)),
      store_(&store),
      iono_(iono),
      sats_(std::move(sats)),
      signals_(std::move(signals)),
      errors_(errors),
      clock_config_(clock),
      scene_(std::move(scene)),
      tracks_(sats_.size()),
      noise_rng_(seed, name_ + ".noise"),
      mp_rng_(seed, name_ + ".multipath"),
      amb_rng_(seed, name_ + ".ambiguity"),
      slip_rng_(seed, name_ + ".slip"),
      clock_rng_(seed, name_ + ".clock"),
      scene_rng_(seed, name_ + ".scene") {
  std::sort(sats_.begin(), sats_.end());
  sats_.erase(std::unique(sats_.begin(), sats_.end()), sats_.end());
  tracks_.resize(sats_.size());
}

void GnssReceiverSim::step_clock(GpsTime tag) {
  if (!last_tag_) {
    clock_bias_s_ = clock_config_.initial_bias_s;
    clock_drift_s_s_ = clock_config_.initial_drift_s_s;
    return;
  }
  const double dt = (tag - *last_tag_).to_seconds();
  const double q1 = clock_config_.h0 / 2.0;
  const double q2 = 2.0 * std::numbers::pi * std::numbers::pi * clock_config_.h_minus2;
  const double c11 = q1 * dt + q2 * dt * dt * dt / 3.0;
  const double c21 = q2 * dt * dt / 2.0;
  const double c22 = q2 * dt;
  const double l11 = std::sqrt(std::max(c11, 0.0));
  const double l21 = l11 > 0.0 ? c21 / l11 : 0.0;
  const double l22 = std::sqrt(std::max(c22 - l21 * l21, 0.0));
  const double w1 = clock_rng_.normal();
  const double w2 = clock_rng_.normal();
  clock_bias_s_ += clock_drift_s_s_ * dt + l11 * w1;
  clock_drift_s_s_ += l21 * w1 + l22 * w2;
}

Status GnssReceiverSim::simulate(GpsTime tag, const AntennaAt& antenna, ObsEpoch& out,
                                 EpochCounts* counts) {
  if (last_tag_ && tag <= *last_tag_)
    return make_error(Errc::kInvalidArgument, "{}: epoch times must increase", name_);
  const double dt_epoch = last_tag_ ? (tag - *last_tag_).to_seconds() : 0.0;
  step_clock(tag);
  last_tag_ = tag;
  out.clear();
  out.time = tag;
  out.flag = EpochFlag::kOk;
  out.receiver_clock_offset_s.reset();
  EpochCounts local;
  EpochCounts& cnt = counts != nullptr ? *counts : local;
  cnt = EpochCounts{};

  const GpsTime t_rx = tag - Duration::from_seconds(clock_bias_s_);
  const AntennaState ant = antenna(t_rx);
  if (in_outage(scene_, ant.t_s)) {
    cnt.outage = true;
    for (SatTrack& st : tracks_) {
      st = SatTrack{};
    }
    return Status::success();
  }
  const Geodetic llh = ecef_to_geodetic(ant.p_ecef_m);
  const double mask = errors_.elevation_mask_deg * kDegToRad;
  const double mp_a = errors_.multipath_time_s > 0.0 && dt_epoch > 0.0
                          ? std::exp(-dt_epoch / errors_.multipath_time_s)
                          : 0.0;
  const double slip_p = errors_.slip_rate_per_hour * dt_epoch / 3600.0;
  const double f_l1 = kGpsL1_hz;

  for (std::size_t i = 0; i < sats_.size(); ++i) {
    const SatId sat = sats_[i];
    SatTrack& st = tracks_[i];
    const SignalSet* set = nullptr;
    for (const SignalSet& s : signals_)
      if (s.system == sat.system)
        set = &s;
    if (set == nullptr || set->signals.empty())
      continue;
    const KeplerEphemeris* eph = store_->select_kepler(sat, t_rx, gnss::GalileoNav::kInav);
    if (eph == nullptr) {
      st = SatTrack{};
      continue;
    }
    auto g = geometry(*eph, ant.p_ecef_m, t_rx);
    if (!g.ok())
      return make_error(Errc::kInternal, "{}: {} orbit: {}", name_, sat, g.error().message());
    const AzEl azel = azimuth_elevation(g->sat_in_rx_frame, ant.p_ecef_m, llh);
    if (azel.elevation_rad < mask) {
      st = SatTrack{};
      continue;
    }
    ++cnt.above_mask;
    // Scene: canyon walls and foliage, relative to the heading.
    const double rel_az = azel.azimuth_rad - ant.heading_rad;
    const bool behind_wall =
        azel.elevation_rad < wall_elevation_rad(scene_, rel_az, ant.distance_m);
    bool reset_all = false;
    if (behind_wall != st.blocked) {
      reset_all = true;
      st.nlos = behind_wall && scene_rng_.uniform() < scene_.nlos_probability;
      st.nlos_bias_m = scene_.nlos_bias_min_m +
                       (scene_.nlos_bias_max_m - scene_.nlos_bias_min_m) * scene_rng_.uniform();
      st.blocked = behind_wall;
    }
    if (behind_wall && !st.nlos) {
      ++cnt.blocked;
      for (Track& t : st.signals)
        t.tracking = false;
      continue;
    }
    double attenuation = 0.0;
    if (behind_wall) {
      attenuation += scene_.nlos_attenuation_db;
      ++cnt.nlos;
    } else {
      ++cnt.line_of_sight;
    }
    const bool side = std::abs(std::sin(rel_az)) > 0.5;
    if (scene_.foliage_elevation_deg > 0.0 &&
        azel.elevation_rad < scene_.foliage_elevation_deg * kDegToRad && side) {
      st.foliage_factor = std::clamp(st.foliage_factor + scene_rng_.normal(0.1), 0.5, 1.5);
      attenuation += scene_.foliage_attenuation_db * st.foliage_factor;
    }
    const double excess = behind_wall ? st.nlos_bias_m : 0.0;

    // Atmosphere and the phase range at t_rx +- a step for the Doppler.
    const auto delays = [&](const Geodetic& at, const AzEl& ae, GpsTime t) {
      double tropo = errors_.troposphere ? gnss::tropo_delay_m(at, ae.elevation_rad, t) : 0.0;
      double iono_l1 =
          errors_.ionosphere && iono_ ? kC * gnss::klobuchar_delay_s(*iono_, t, at, ae) : 0.0;
      return std::pair<double, double>{tropo, iono_l1};
    };
    const auto [tropo, iono_l1] = delays(llh, azel, t_rx);
    double phase_range_rate = 0.0;
    {
      const GpsTime ta = t_rx - Duration::from_seconds(kDopplerStep_s);
      const GpsTime tb = t_rx + Duration::from_seconds(kDopplerStep_s);
      const AntennaState aa = antenna(ta);
      const AntennaState ab = antenna(tb);
      auto ga = geometry(*eph, aa.p_ecef_m, ta);
      auto gb = geometry(*eph, ab.p_ecef_m, tb);
      if (!ga.ok() || !gb.ok())
        return make_error(Errc::kInternal, "{}: {} orbit at the Doppler steps", name_, sat);
      const Geodetic la = ecef_to_geodetic(aa.p_ecef_m);
      const Geodetic lb = ecef_to_geodetic(ab.p_ecef_m);
      const AzEl ea = azimuth_elevation(ga->sat_in_rx_frame, aa.p_ecef_m, la);
      const AzEl eb = azimuth_elevation(gb->sat_in_rx_frame, ab.p_ecef_m, lb);
      const auto [ta_tropo, ta_iono] = delays(la, ea, ta);
      const auto [tb_tropo, tb_iono] = delays(lb, eb, tb);
      // Non-dispersive part and the L1 ionosphere separately (scaled per band below).
      const double na = ga->range_m - kC * ga->sat_clock_s + ta_tropo;
      const double nb = gb->range_m - kC * gb->sat_clock_s + tb_tropo;
      phase_range_rate = (nb - na) / (2.0 * kDopplerStep_s);
      // The L1 ionosphere rate, scaled per band below.
      const double iono_rate = (tb_iono - ta_iono) / (2.0 * kDopplerStep_s);
      const double sin_el = std::max(std::sin(azel.elevation_rad), 0.05);
      const double base_cn0 = 30.0 + 20.0 * sin_el;
      const double mp_scale = std::exp(-azel.elevation_rad / (20.0 * kDegToRad));

      auto sat_entry = out.find_or_add(sat);
      if (!sat_entry.ok())
        return sat_entry.error();
      SatObs* so = *sat_entry;
      const std::size_t n_sig = std::min(set->signals.size(), kMaxSignalsPerSat);
      for (std::size_t k = 0; k < n_sig; ++k) {
        const SignalCode code = set->signals[k];
        Track& tr = st.signals[k];
        auto lambda = wavelength_m(sat.system, code.band);
        auto freq = carrier_frequency_hz(sat.system, code.band);
        if (!lambda.ok() || !freq.ok()) {
          tr.tracking = false;
          continue;
        }
        double cn0 = base_cn0 + band_offset_db(code.band) - attenuation;
        if (errors_.noise)
          cn0 += noise_rng_.normal(errors_.cn0_sigma_db);
        if (cn0 < errors_.tracking_threshold_dbhz) {
          tr.tracking = false;
          continue;
        }
        if (reset_all)
          tr.tracking = false;
        if (!tr.tracking) {
          tr.tracking = true;
          tr.ambiguity = amb_rng_.integer(-500000, 500000);
          tr.pending_lli = true;
        } else if (slip_p > 0.0 && slip_rng_.uniform() < slip_p) {
          const std::int64_t jump = slip_rng_.integer(1, 20) * (slip_rng_.uniform() < 0.5 ? -1 : 1);
          tr.ambiguity += jump;
          tr.pending_lli = slip_rng_.uniform() < errors_.slip_lli_probability;
        }
        const double scale = std::pow(10.0, (45.0 - cn0) / 20.0);
        if (errors_.multipath) {
          const double sc = errors_.multipath_code_m * mp_scale;
          const double sp = errors_.multipath_phase_m * mp_scale;
          if (!tr.mp_started) {
            tr.multipath_code = mp_rng_.normal(sc);
            tr.multipath_phase = mp_rng_.normal(sp);
            tr.mp_started = true;
          } else {
            const double b = std::sqrt(std::max(0.0, 1.0 - mp_a * mp_a));
            tr.multipath_code = mp_a * tr.multipath_code + b * mp_rng_.normal(sc);
            tr.multipath_phase = mp_a * tr.multipath_phase + b * mp_rng_.normal(sp);
          }
        }
        const double iono_f = iono_l1 * (f_l1 / *freq) * (f_l1 / *freq);
        const double iono_rate_f = iono_rate * (f_l1 / *freq) * (f_l1 / *freq);
        const double gd = gnss::broadcast_group_delay_s(*eph, code.band);
        const double clocks = kC * (clock_bias_s_ - g->sat_clock_s);
        double code_m = g->range_m + clocks + kC * gd + tropo + iono_f + excess;
        double phase_m = g->range_m + clocks + tropo - iono_f + excess;
        double doppler_hz = -(phase_range_rate - iono_rate_f + kC * clock_drift_s_s_) / *lambda;
        if (errors_.multipath) {
          code_m += tr.multipath_code;
          phase_m += tr.multipath_phase;
        }
        if (errors_.noise) {
          code_m += noise_rng_.normal(errors_.code_sigma_m * code_factor(sat.system, code) * scale);
          phase_m += noise_rng_.normal(errors_.phase_sigma_m * scale);
          doppler_hz += noise_rng_.normal(errors_.doppler_sigma_hz * scale);
        }
        auto added = so->find_or_add(code);
        if (!added.ok())
          return added.error();
        SignalObs& o = **added;
        o.flags = SignalObs::kHasCode | SignalObs::kHasPhase | SignalObs::kHasDoppler |
                  SignalObs::kHasCn0;
        o.pseudorange_m = code_m;
        o.carrier_cycles = phase_m / *lambda + static_cast<double>(tr.ambiguity);
        o.doppler_hz = doppler_hz;
        // RINEX S fields carry 3 decimals; keep C/N0 on a 0.25 dB grid like receivers.
        o.cn0_dbhz = static_cast<float>(std::round(cn0 * 4.0) / 4.0);
        o.lli = tr.pending_lli ? kLliLossOfLock : 0;
        tr.pending_lli = false;
      }
      if (so->num_signals == 0) {
        --out.num_sats;  // the entry was the last one added
        ++cnt.attenuated_out;
        continue;
      }
      ++cnt.tracked;
      if (std::find(used_.begin(), used_.end(), eph) == used_.end())
        used_.push_back(eph);
    }
  }
  return Status::success();
}

std::optional<std::int64_t> GnssReceiverSim::ambiguity_cycles(SatId sat,
                                                              SignalCode code) const noexcept {
  for (std::size_t i = 0; i < sats_.size(); ++i) {
    if (sats_[i] != sat)
      continue;
    for (const SignalSet& s : signals_) {
      if (s.system != sat.system)
        continue;
      const std::size_t n = std::min(s.signals.size(), kMaxSignalsPerSat);
      for (std::size_t k = 0; k < n; ++k) {
        const Track& tr = tracks_[i].signals[k];
        if (s.signals[k] == code && tr.tracking)
          return tr.ambiguity;
      }
    }
  }
  return std::nullopt;
}

}  // namespace gici::scenario
