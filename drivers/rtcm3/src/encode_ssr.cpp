// Encoder of the SSR messages (the inverse of decode_ssr.cpp): RTCM 10403.3
// 1057-1068 / 1240-1263 and IGS SSR in 4076, with the field widths and
// resolutions decode_ssr.cpp reads.
#include "field_writer.hpp"
#include "gici/core/constants.hpp"
#include "gici/rtcm3/encode.hpp"
#include "gici/rtcm3/signals.hpp"

namespace gici::rtcm3 {
namespace {

using detail::FieldWriter;

struct Layout {
  GnssSystem system = GnssSystem::kGps;
  SsrKind kind = SsrKind::kOrbit;
  bool igs = false;
};

bool rtcm_layout(std::uint16_t n, Layout& out) noexcept {
  struct Range {
    std::uint16_t base;
    GnssSystem system;
  };
  constexpr Range kRanges[6] = {{1057, GnssSystem::kGps},     {1063, GnssSystem::kGlonass},
                                {1240, GnssSystem::kGalileo}, {1246, GnssSystem::kQzss},
                                {1252, GnssSystem::kSbas},    {1258, GnssSystem::kBeidou}};
  constexpr SsrKind kKinds[6] = {SsrKind::kOrbit,    SsrKind::kClock, SsrKind::kCodeBias,
                                 SsrKind::kCombined, SsrKind::kUra,   SsrKind::kHighRateClock};
  for (const Range& r : kRanges) {
    if (n >= r.base && n < r.base + 6) {
      out = {r.system, kKinds[n - r.base], false};
      return true;
    }
  }
  return false;
}

bool igs_layout(unsigned igs, Layout& out) noexcept {
  constexpr GnssSystem kSystems[6] = {GnssSystem::kGps,  GnssSystem::kGlonass, GnssSystem::kGalileo,
                                      GnssSystem::kQzss, GnssSystem::kBeidou,  GnssSystem::kSbas};
  constexpr SsrKind kKinds[7] = {
      SsrKind::kOrbit,    SsrKind::kClock,     SsrKind::kCombined, SsrKind::kHighRateClock,
      SsrKind::kCodeBias, SsrKind::kPhaseBias, SsrKind::kUra};
  if (igs < 21 || igs > 127 || (igs - 21) / 20 >= 6 || (igs - 21) % 20 >= 7) {
    return false;
  }
  out = {kSystems[(igs - 21) / 20], kKinds[(igs - 21) % 20], true};
  return true;
}

// The satellite ID field: width and value (decode_ssr.cpp sat_id_bits, prn_of).
unsigned sat_id_bits(const Layout& l) noexcept {
  if (l.igs) {
    return 6;
  }
  return l.system == GnssSystem::kGlonass ? 5u : l.system == GnssSystem::kQzss ? 4u : 6u;
}
int sat_id_of(const Layout& l, SatId sat) noexcept {
  switch (l.system) {
    case GnssSystem::kQzss:
      return sat.prn - 192;
    case GnssSystem::kSbas:
      return sat.prn - 119;
    default:
      return sat.prn;
  }
}

// DF385 / DF386 / IDF003: GPS time of week (IGS: for every system), GLONASS
// time of day, BeiDou BDT time of week; whole seconds.
std::uint32_t epoch_field(const Layout& l, GpsTime t) noexcept {
  std::int64_t ns = 0;
  if (!l.igs && l.system == GnssSystem::kGlonass) {
    ns = GlonassTime::from_gps(t).tod_ns();
  } else if (!l.igs && l.system == GnssSystem::kBeidou) {
    ns = BeidouTime::from_gps(t).tow_ns();
  } else {
    ns = t.tow_ns();
  }
  return static_cast<std::uint32_t>(ns / kNsPerSecond);
}

// DF391 / IDF004: the index of an update interval in s; 16 when none.
unsigned update_interval_index(double seconds) noexcept {
  for (unsigned i = 0; i < 16; ++i) {
    if (ssr_update_interval_s(i) == seconds) {
      return i;
    }
  }
  return 16;
}

void write_iod(FieldWriter& w, const Layout& l, const SsrSatellite& s) {
  if (l.igs) {
    w.u(8, s.iod, "IOD");
    return;
  }
  switch (l.system) {
    case GnssSystem::kGalileo:
      w.u(10, s.iod, "IODnav");
      break;
    case GnssSystem::kSbas:
      w.u(9, s.toe_modulo, "t0 modulo");
      w.u(24, s.iod, "IODCRC");
      break;
    case GnssSystem::kBeidou:
      w.u(10, s.toe_modulo, "toe modulo");
      w.u(8, s.iod, "IOD");
      break;
    default:
      w.u(8, s.iod, "IODE");
      break;
  }
}

void write_satellite(FieldWriter& w, const Layout& l, const SsrSatellite& s) {
  const int id = sat_id_of(l, s.sat);
  w.u(sat_id_bits(l), id < 0 ? ~std::uint64_t{0} : static_cast<std::uint64_t>(id), "satellite ID");
  if (l.kind == SsrKind::kOrbit || l.kind == SsrKind::kCombined) {
    write_iod(w, l, s);
    w.s(22, s.orbit_m[0] / 0.1e-3, 0, "delta radial");
    w.s(20, s.orbit_m[1] / 0.4e-3, 0, "delta along-track");
    w.s(20, s.orbit_m[2] / 0.4e-3, 0, "delta cross-track");
    w.s(21, s.orbit_rate_m_s[0] / 0.001e-3, 0, "dot delta radial");
    w.s(19, s.orbit_rate_m_s[1] / 0.004e-3, 0, "dot delta along-track");
    w.s(19, s.orbit_rate_m_s[2] / 0.004e-3, 0, "dot delta cross-track");
  }
  if (l.kind == SsrKind::kClock || l.kind == SsrKind::kCombined) {
    w.s(22, s.clock[0] / 0.1e-3, 0, "delta clock C0");
    w.s(21, s.clock[1] / 0.001e-3, 0, "delta clock C1");
    w.s(27, s.clock[2] / 0.00002e-3, 0, "delta clock C2");
  }
  if (l.kind == SsrKind::kHighRateClock) {
    w.s(22, s.high_rate_clock_m / 0.1e-3, 0, "high-rate clock");
  }
  if (l.kind == SsrKind::kUra) {
    w.u(6, s.ura_index, "SSR URA");
  }
  if (l.kind == SsrKind::kCodeBias) {
    w.u(5, s.num_code_biases, "number of code biases");
    for (std::size_t b = 0; b < s.num_code_biases && b < kSsrMaxBiases; ++b) {
      const int mode = ssr_signal_id(l.igs ? SsrFormat::kIgs : SsrFormat::kRtcm, l.system,
                                     s.code_biases[b].code);
      w.u(5, mode < 0 ? ~std::uint64_t{0} : static_cast<std::uint64_t>(mode),
          "code bias signal identifier");
      w.s(14, s.code_biases[b].bias_m / 0.01, 0, "code bias");
    }
  }
  if (l.kind == SsrKind::kPhaseBias) {
    w.u(5, s.num_phase_biases, "number of phase biases");
    w.us(9, s.yaw_rad / kPi * 256.0, 0, "yaw angle");
    w.s(8, s.yaw_rate_rad_s / kPi * 8192.0, 0, "yaw rate");
    for (std::size_t b = 0; b < s.num_phase_biases && b < kSsrMaxBiases; ++b) {
      const SsrPhaseBias& pb = s.phase_biases[b];
      const int mode = ssr_signal_id(SsrFormat::kIgs, l.system, pb.code);
      w.u(5, mode < 0 ? ~std::uint64_t{0} : static_cast<std::uint64_t>(mode),
          "phase bias signal identifier");
      w.u(1, pb.integer ? 1 : 0, "integer indicator");
      w.u(2, pb.wide_lane_integer, "wide-lane integer indicator");
      w.u(4, pb.discontinuity_counter, "discontinuity counter");
      w.s(20, pb.bias_m / 0.0001, 0, "phase bias");
    }
  }
}

}  // namespace

Status encode_ssr(const SsrMessage& m, EncodedMessage& out) noexcept {
  const SsrHeader& h = m.header;
  Layout l;
  if (h.message_number == 4076) {
    if (!igs_layout(h.igs_message_number, l)) {
      return make_error(Errc::kUnsupported, "rtcm3: message 4076: IGS SSR message {} not supported",
                        h.igs_message_number);
    }
  } else if (!rtcm_layout(h.message_number, l)) {
    return make_error(Errc::kInvalidArgument, "rtcm3: message {} is not an SSR message",
                      h.message_number);
  }
  if (l.kind != h.kind || l.system != h.system) {
    return make_error(Errc::kInvalidArgument,
                      "rtcm3: SSR message {}: header kind/system do not match the message number",
                      h.message_number);
  }
  if (m.num_sats > kSsrMaxSats) {
    return make_error(Errc::kOutOfRange, "rtcm3: SSR message {}: {} satellites (at most {})",
                      h.message_number, m.num_sats, kSsrMaxSats);
  }
  for (std::size_t i = 0; i < m.num_sats; ++i) {
    if (m.sats[i].sat.system != l.system) {
      return make_error(Errc::kInvalidArgument, "rtcm3: SSR message {}: satellite {} of {}",
                        h.message_number, m.sats[i].sat, m.sats[i].sat.system);
    }
  }
  if (h.epoch.ns() % kNsPerSecond != 0) {
    return make_error(Errc::kOutOfRange, "rtcm3: SSR message {}: epoch is not a whole second",
                      h.message_number);
  }
  const unsigned interval = update_interval_index(h.update_interval_s);
  if (interval > 15) {
    return make_error(Errc::kOutOfRange,
                      "rtcm3: SSR message {}: update interval {} s is none of DF391's",
                      h.message_number, h.update_interval_s);
  }
  FieldWriter w(out, h.message_number);
  if (l.igs) {
    w.u(3, 1, "IGS SSR version");
    w.u(8, h.igs_message_number, "IGS message number");
  }
  const bool glonass_time = !l.igs && l.system == GnssSystem::kGlonass;
  w.u(glonass_time ? 17 : 20, epoch_field(l, h.epoch), "epoch time");
  w.u(4, interval, "update interval");
  w.u(1, h.multiple_message ? 1 : 0, "multiple message");
  const bool has_datum = l.kind == SsrKind::kOrbit || l.kind == SsrKind::kCombined;
  if (has_datum && !l.igs) {
    w.u(1, h.regional_datum ? 1 : 0, "satellite reference datum");
  }
  w.u(4, h.iod_ssr, "IOD SSR");
  w.u(16, h.provider_id, "SSR provider ID");
  w.u(4, h.solution_id, "SSR solution ID");
  if (has_datum && l.igs) {
    w.u(1, h.regional_datum ? 1 : 0, "global/regional CRS");
  }
  if (l.kind == SsrKind::kPhaseBias) {
    w.u(1, h.dispersive_bias_consistent ? 1 : 0, "dispersive bias consistency");
    w.u(1, h.mw_consistent ? 1 : 0, "MW consistency");
  }
  w.u(6, m.num_sats, "number of satellites");
  for (std::size_t i = 0; i < m.num_sats; ++i) {
    write_satellite(w, l, m.sats[i]);
  }
  return w.finish();
}

}  // namespace gici::rtcm3
