#include "gici/ubx/decoder.hpp"

#include <cmath>

#include "gici/core/geodesy.hpp"
#include "state.hpp"

namespace gici::ubx {
namespace {

Error fail(Decoder::State& s, DecodeFailure reason, Error error) {
  ++s.stats.failures[static_cast<std::size_t>(reason)];
  s.last_error = error;
  return error;
}

Status check_length(Decoder::State& s, std::string_view name, std::size_t got,
                    std::size_t expected) {
  if (got == expected) {
    return {};
  }
  return fail(s, DecodeFailure::kWrongLength,
              make_error(Errc::kTruncated, "{}: {}: payload of {} bytes, expected {}", s.source,
                         name, got, expected));
}

// LLI bit 0 from the lock time: a slip when it shrank or grew by less than
// the time since the signal was last reported.
std::uint8_t lock_lli(LockState& lock, GpsTime time, double lock_s) {
  std::uint8_t lli = 0;
  if (lock.last_seen_ns != 0) {
    const double elapsed_s = static_cast<double>(time.ns() - lock.last_seen_ns) * 1e-9;
    if (lock_s < lock.lock_s || lock_s - lock.lock_s < elapsed_s - 1e-3) {
      lli = kLliLossOfLock;
    }
  } else if (lock_s <= 0.0) {
    lli = kLliLossOfLock;
  }
  lock.last_seen_ns = time.ns();
  lock.lock_s = lock_s;
  return lli;
}

Status decode_rawx(Decoder::State& s, std::span<const std::uint8_t> p) {
  if (p.size() < 16) {
    return check_length(s, "RXM-RAWX", p.size(), 16);
  }
  const std::size_t count = p[11];
  GICI_RETURN_IF_ERROR(check_length(s, "RXM-RAWX", p.size(), 16 + 32 * count));
  const double tow_s = load<double>(p, 0);
  const std::uint16_t week = load<std::uint16_t>(p, 8);
  if (!(tow_s >= 0.0 && tow_s < 604800.0) || week == 0 || week > 9999) {
    return fail(s, DecodeFailure::kInvalidValue,
                make_error(Errc::kOutOfRange, "{}: RXM-RAWX: receiver time week {} tow {} invalid",
                           s.source, week, tow_s));
  }
  ObsEpoch& epoch = s.epoch;
  epoch.clear();
  epoch.time = GpsTime::from_week_tow(week, tow_s);
  epoch.flag = EpochFlag::kOk;
  s.reference = epoch.time;
  for (std::size_t k = 0; k < count; ++k) {
    const auto m = p.subspan(16 + 32 * k, 32);
    const std::uint8_t gnss_id = m[20];
    const auto sat = satellite(gnss_id, m[21]);
    if (!sat) {
      ++s.stats.unknown_satellites;
      continue;
    }
    const std::uint8_t sig_id = m[22];
    const auto code = rinex_signal(gnss_id, sig_id);
    if (!code || sig_id >= kMaxSigIds) {
      ++s.stats.unknown_signals;
      continue;
    }
    auto sat_obs = epoch.find_or_add(*sat);
    if (!sat_obs.ok()) {
      ++s.stats.over_capacity;
      continue;
    }
    auto sig = (*sat_obs)->find_or_add(*code);
    if (!sig.ok()) {
      ++s.stats.over_capacity;
      continue;
    }
    if (sat->system == GnssSystem::kGlonass) {
      (*sat_obs)->glonass_channel = static_cast<std::int8_t>(static_cast<int>(m[23] & 0x0F) - 7);
    }
    SignalObs& obs = **sig;
    const std::uint8_t trk = m[30];
    if ((trk & 0x01) != 0) {
      obs.pseudorange_m = load<double>(m, 0);
      obs.flags |= SignalObs::kHasCode;
      obs.code_sigma_m = static_cast<float>(0.01 * std::ldexp(1.0, m[27] & 0x0F));
    }
    if ((trk & 0x02) != 0) {
      obs.carrier_cycles = load<double>(m, 8);
      obs.flags |= SignalObs::kHasPhase;
      obs.phase_sigma_cycles = static_cast<float>(0.004 * (m[28] & 0x0F));
      if ((trk & 0x04) != 0) {
        obs.flags |= SignalObs::kHalfCycleResolved;
      } else {
        obs.lli |= kLliHalfCycle;
      }
    }
    obs.doppler_hz = load<float>(m, 16);
    obs.flags |= SignalObs::kHasDoppler;
    obs.cn0_dbhz = static_cast<float>(m[26]);
    obs.flags |= SignalObs::kHasCn0;
    const double lock_s = load<std::uint16_t>(m, 24) * 1e-3;
    obs.lock_time_s = static_cast<float>(lock_s);
    obs.flags |= SignalObs::kHasLockTime;
    LockState& lock = s.lock[static_cast<std::size_t>(sat_index(*sat))][sig_id];
    const std::uint8_t slip = lock_lli(lock, epoch.time, lock_s);
    if ((trk & 0x02) != 0) {
      obs.lli |= slip;
    }
  }
  epoch.sort();
  ++s.stats.rawx_epochs;
  s.handler->on_epoch(epoch);
  return {};
}

Status decode_raw(Decoder::State& s, std::span<const std::uint8_t> p) {
  if (p.size() < 8) {
    return check_length(s, "RXM-RAW", p.size(), 8);
  }
  const std::size_t count = p[6];
  GICI_RETURN_IF_ERROR(check_length(s, "RXM-RAW", p.size(), 8 + 24 * count));
  const std::int32_t tow_ms = load<std::int32_t>(p, 0);
  const std::int16_t week = load<std::int16_t>(p, 4);
  if (tow_ms < 0 || tow_ms >= 604800000 || week <= 0 || week > 9999) {
    return fail(
        s, DecodeFailure::kInvalidValue,
        make_error(Errc::kOutOfRange, "{}: RXM-RAW: receiver time week {} tow {} ms invalid",
                   s.source, week, tow_ms));
  }
  ObsEpoch& epoch = s.epoch;
  epoch.clear();
  epoch.time = GpsTime::from_week_tow_ns(week, static_cast<std::int64_t>(tow_ms) * kNsPerMs);
  epoch.flag = EpochFlag::kOk;
  s.reference = epoch.time;
  for (std::size_t k = 0; k < count; ++k) {
    const auto m = p.subspan(8 + 24 * k, 24);
    const std::uint8_t sv = m[20];
    const auto sat = sv >= 120 ? satellite(static_cast<std::uint8_t>(UbxGnss::kSbas), sv)
                               : satellite(static_cast<std::uint8_t>(UbxGnss::kGps), sv);
    if (!sat) {
      ++s.stats.unknown_satellites;
      continue;
    }
    auto sat_obs = epoch.find_or_add(*sat);
    if (!sat_obs.ok()) {
      ++s.stats.over_capacity;
      continue;
    }
    auto sig = (*sat_obs)->find_or_add(SignalCode{1, 'C'});
    if (!sig.ok()) {
      ++s.stats.over_capacity;
      continue;
    }
    SignalObs& obs = **sig;
    // RXM-RAW has no validity bits: a phase of exactly 0 is "not tracked"
    // (mesQI 5: code and Doppler only); lli is the RINEX LLI (bits 0 and 1).
    obs.pseudorange_m = load<double>(m, 8);
    obs.doppler_hz = load<float>(m, 16);
    obs.cn0_dbhz = static_cast<float>(static_cast<std::int8_t>(m[22]));
    obs.flags = SignalObs::kHasCode | SignalObs::kHasDoppler | SignalObs::kHasCn0;
    const double phase = load<double>(m, 0);
    if (phase != 0.0) {
      obs.carrier_cycles = phase;
      obs.flags |= SignalObs::kHasPhase;
      obs.lli = m[23] & (kLliLossOfLock | kLliHalfCycle);
    }
  }
  epoch.sort();
  ++s.stats.raw_epochs;
  s.handler->on_epoch(epoch);
  return {};
}

Status decode_nav_pvt(Decoder::State& s, std::span<const std::uint8_t> p) {
  GICI_RETURN_IF_ERROR(check_length(s, "NAV-PVT", p.size(), 92));
  PvtInfo info;
  info.itow_ms = load<std::uint32_t>(p, 0);
  info.valid = p[11];
  info.fix_type = p[20];
  info.flags = p[21];
  if (info.itow_ms >= 604800000u) {
    return fail(s, DecodeFailure::kInvalidValue,
                make_error(Errc::kOutOfRange, "{}: NAV-PVT: iTOW {} ms out of range", s.source,
                           info.itow_ms));
  }
  NavSolution sol;
  if (s.reference) {
    const GpsTime ref = *s.reference;
    GpsTime t = GpsTime::from_week_tow_ns(ref.week(), std::int64_t{info.itow_ms} * kNsPerMs);
    const std::int64_t half_week = kNsPerWeek / 2;
    if ((t - ref).ns() > half_week) {
      t -= Duration::from_days(7);
    } else if ((t - ref).ns() < -half_week) {
      t += Duration::from_days(7);
    }
    sol.time = t;
  } else {
    return fail(s, DecodeFailure::kNoTime,
                make_error(Errc::kInvalidArgument,
                           "{}: NAV-PVT: iTOW {} ms but no week known yet (no RXM-RAW/RAWX "
                           "and no reference time)",
                           s.source, info.itow_ms));
  }
  const bool fix_ok = (info.flags & 0x01) != 0;
  const int carrier = (info.flags >> 6) & 0x03;
  if (!fix_ok || info.fix_type < 2 || info.fix_type > 4) {
    sol.quality = SolutionQuality::kNone;
  } else if (carrier == 2) {
    sol.quality = SolutionQuality::kFix;
  } else if (carrier == 1) {
    sol.quality = SolutionQuality::kFloat;
  } else if ((info.flags & 0x02) != 0) {
    sol.quality = SolutionQuality::kDgps;
  } else {
    sol.quality = SolutionQuality::kSingle;
  }
  sol.num_satellites = p[23];
  Geodetic g;
  g.lon_rad = load<std::int32_t>(p, 24) * 1e-7 * kDegToRad;
  g.lat_rad = load<std::int32_t>(p, 28) * 1e-7 * kDegToRad;
  g.h_m = load<std::int32_t>(p, 32) * 1e-3;
  info.height_msl_m = load<std::int32_t>(p, 36) * 1e-3;
  info.h_acc_m = load<std::uint32_t>(p, 40) * 1e-3;
  info.v_acc_m = load<std::uint32_t>(p, 44) * 1e-3;
  info.t_acc_s = load<std::uint32_t>(p, 12) * 1e-9;
  info.p_dop = load<std::uint16_t>(p, 76) * 0.01;
  sol.position_ecef_m = geodetic_to_ecef(g);
  const Eigen::Vector3d v_enu(load<std::int32_t>(p, 52) * 1e-3, load<std::int32_t>(p, 48) * 1e-3,
                              -load<std::int32_t>(p, 56) * 1e-3);
  sol.velocity_ecef_m_s = enu_to_ecef_vector(v_enu, g);
  // hAcc/vAcc as 1-sigma horizontal (split evenly between east and north) and vertical.
  const Eigen::Matrix3d r = rotation_ecef_to_enu(g);
  const double he = info.h_acc_m * info.h_acc_m / 2.0;
  const Eigen::Vector3d var_enu(he, he, info.v_acc_m * info.v_acc_m);
  sol.position_cov_ecef_m2 = r.transpose() * var_enu.asDiagonal() * r;
  const double s_acc = load<std::uint32_t>(p, 68) * 1e-3;
  sol.velocity_cov_ecef_m2 = Eigen::Matrix3d::Identity() * (s_acc * s_acc);
  ++s.stats.nav_pvt;
  s.handler->on_nav_pvt(sol, info);
  return {};
}

Status decode_tim_tp(Decoder::State& s, std::span<const std::uint8_t> p) {
  GICI_RETURN_IF_ERROR(check_length(s, "TIM-TP", p.size(), 16));
  TimePulse tp;
  tp.tow_ms = load<std::uint32_t>(p, 0);
  tp.tow_sub_ms = std::ldexp(static_cast<double>(load<std::uint32_t>(p, 4)), -32);
  tp.qerr_ps = load<std::int32_t>(p, 8);
  tp.week = load<std::uint16_t>(p, 12);
  const std::uint8_t flags = p[14];
  tp.ref_info = p[15];
  tp.time_base = flags & 0x01;
  tp.utc_available = (flags & 0x02) != 0;
  tp.raim = (flags >> 2) & 0x03;
  tp.qerr_valid = (flags & 0x10) == 0;
  if (tp.tow_ms >= 604800000u) {
    return fail(
        s, DecodeFailure::kInvalidValue,
        make_error(Errc::kOutOfRange, "{}: TIM-TP: towMS {} out of range", s.source, tp.tow_ms));
  }
  if (tp.week > 9999) {
    return fail(
        s, DecodeFailure::kInvalidValue,
        make_error(Errc::kOutOfRange, "{}: TIM-TP: week {} out of range", s.source, tp.week));
  }
  if (tp.time_base == 0 && (tp.ref_info & 0x0F) == 0) {
    tp.gps_time = GpsTime::from_week_tow_ns(
        tp.week, std::int64_t{tp.tow_ms} * kNsPerMs + std::llround(tp.tow_sub_ms * 1e6));
  }
  ++s.stats.time_pulses;
  s.handler->on_time_pulse(tp);
  return {};
}

}  // namespace

std::string_view decode_failure_name(DecodeFailure failure) noexcept {
  switch (failure) {
    case DecodeFailure::kWrongLength:
      return "wrong_length";
    case DecodeFailure::kInvalidValue:
      return "invalid_value";
    case DecodeFailure::kNoTime:
      return "no_time";
    case DecodeFailure::kOther:
      return "other";
  }
  return "unknown";
}

Decoder::Decoder(Handler& handler, const DecoderConfig& config, FrameSink* drops)
    : state_(std::make_unique<State>()) {
  state_->handler = &handler;
  state_->drops = drops;
  state_->source = config.source;
  state_->reference = config.reference;
}

Decoder::~Decoder() = default;

const DecoderStats& Decoder::stats() const noexcept {
  return state_->stats;
}
const std::optional<Error>& Decoder::last_error() const noexcept {
  return state_->last_error;
}

void Decoder::on_frame(const Frame& frame) {
  (void)decode(frame);
}

void Decoder::on_drop(const DropEvent& event) {
  if (state_->drops != nullptr) {
    state_->drops->on_drop(event);
  }
}

Status Decoder::decode(const Frame& frame) {
  State& s = *state_;
  ++s.stats.frames;
  switch (message_key(frame.msg_class, frame.msg_id)) {
    case kRxmRawx:
      return decode_rawx(s, frame.payload);
    case kRxmRaw:
      return decode_raw(s, frame.payload);
    case kRxmSfrbx:
      return decode_sfrbx(s, frame.payload);
    case kRxmSfrb:
      return decode_sfrb(s, frame.payload);
    case kNavPvt:
      return decode_nav_pvt(s, frame.payload);
    case kTimTp:
      return decode_tim_tp(s, frame.payload);
    default:
      ++s.stats.unknown_messages;
      return make_error(Errc::kUnsupported, "{}: UBX 0x{:02x} 0x{:02x} not decoded", s.source,
                        frame.msg_class, frame.msg_id);
  }
}

}  // namespace gici::ubx
