#include "gici/estimator/gnss/satellite_states.hpp"

#include "gici/core/constants.hpp"

namespace gici::gnss {
namespace {

// Satellite state at the transmission time of a pseudorange received at t.
template <typename Eph>
Result<SatState> state_at_transmission(const Eph& eph, GpsTime t, double pseudorange_m) noexcept {
  const GpsTime t_tx = t - Duration::from_seconds(pseudorange_m / kSpeedOfLight_m_s);
  auto first = satellite_state(eph, t_tx);
  if (!first.ok())
    return first;
  return satellite_state(eph, t_tx - Duration::from_seconds(first->clock_s));
}

template <typename Eph>
Status fill(const Eph* eph, const StateRequest& request, StateResult& out) noexcept {
  if (eph == nullptr)
    return make_error(Errc::kNotFound, "no ephemeris");
  for (std::size_t i = 0; i < request.receptions.size() && i < out.states.size(); ++i) {
    const Reception& rx = request.receptions[i];
    auto state = state_at_transmission(*eph, rx.time, rx.pseudorange_m);
    if (!state.ok())
      return state.error();
    out.states[i] = *state;
  }
  return Status::success();
}

}  // namespace

double broadcast_group_delay_s(const KeplerEphemeris& eph, int band) noexcept {
  const auto ratio2 = [&](int other) {
    const double f1 = carrier_frequency_hz(eph.sat.system, 1).value_or(1.0);
    const double f = carrier_frequency_hz(eph.sat.system, other).value_or(f1);
    return (f1 / f) * (f1 / f);
  };
  switch (eph.sat.system) {
    case GnssSystem::kGps:
    case GnssSystem::kQzss:
      if (band == 1)
        return eph.tgd[0];
      if (band == 2)
        return ratio2(2) * eph.tgd[0];
      return 0.0;
    case GnssSystem::kGalileo: {
      const bool fnav = eph.source == NavSource::kGalileoFnav;
      const double bgd = fnav ? eph.tgd[0] : eph.tgd[1];
      if (band == 1)
        return bgd;
      if ((band == 5 && fnav) || (band == 7 && !fnav))
        return ratio2(band) * bgd;
      return 0.0;
    }
    case GnssSystem::kBeidou:
      if (band == 2)
        return eph.tgd[0];
      if (band == 7)
        return eph.tgd[1];
      return 0.0;
    default:
      return 0.0;
  }
}

Status BroadcastStates::states(const StateRequest& request, StateResult& out) const noexcept {
  out.group_delay1_s = 0.0;
  out.group_delay2_s = 0.0;
  if (request.receptions.empty())
    return make_error(Errc::kInvalidArgument, "no reception");
  const Reception& first = request.receptions.front();
  const GpsTime t_tx = first.time - Duration::from_seconds(first.pseudorange_m / kSpeedOfLight_m_s);
  switch (request.sat.system) {
    case GnssSystem::kGlonass:
      return fill(store_->select_glonass(request.sat, t_tx), request, out);
    case GnssSystem::kSbas:
      return fill(store_->select_sbas(request.sat, t_tx), request, out);
    default: {
      const KeplerEphemeris* eph = store_->select_kepler(request.sat, t_tx, request.galileo);
      GICI_RETURN_IF_ERROR(fill(eph, request, out));
      out.group_delay1_s = broadcast_group_delay_s(*eph, request.band1);
      out.group_delay2_s = request.band2 > 0 ? broadcast_group_delay_s(*eph, request.band2) : 0.0;
      return Status::success();
    }
  }
}

}  // namespace gici::gnss
