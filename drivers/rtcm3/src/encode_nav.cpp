// Encoders of 1005/1006 and the ephemerides 1019, 1020, 1042, 1044, 1045, 1046
// (the inverse of decode_station.cpp / decode_ephemeris.cpp).
#include <cmath>

#include "field_writer.hpp"
#include "gici/core/constants.hpp"
#include "gici/rtcm3/bits.hpp"
#include "gici/rtcm3/decode.hpp"
#include "gici/rtcm3/encode.hpp"

namespace gici::rtcm3 {
namespace {

using detail::FieldWriter;

// Seconds of toc/toe within their week, with the scale of the field.
double tow_s(GpsTime t) noexcept {
  return t.tow_s();
}

}  // namespace

Status encode_station_arp(const StationArp& arp, EncodedMessage& out) noexcept {
  const std::uint16_t n = arp.antenna_height_m ? 1006 : 1005;
  FieldWriter w(out, n);
  w.u(12, arp.station_id, "station ID");
  w.u(6, arp.itrf_year, "ITRF year");
  w.u(1, arp.gps, "GPS");
  w.u(1, arp.glonass, "GLONASS");
  w.u(1, arp.galileo, "Galileo");
  w.u(1, arp.reference_station, "reference station");
  w.s(38, arp.arp_ecef_m[0] / 0.0001, 0, "ARP X");
  w.u(1, arp.single_receiver_oscillator, "oscillator");
  w.u(1, 0, "reserved");
  w.s(38, arp.arp_ecef_m[1] / 0.0001, 0, "ARP Y");
  w.u(2, arp.quarter_cycle, "quarter cycle");
  w.s(38, arp.arp_ecef_m[2] / 0.0001, 0, "ARP Z");
  if (arp.antenna_height_m) {
    w.us(16, *arp.antenna_height_m / 0.0001, 0, "antenna height");
  }
  return w.finish();
}

Status encode_kepler_ephemeris(const KeplerEphemeris& e, std::uint16_t n,
                               EncodedMessage& out) noexcept {
  const GnssSystem want = n == 1019   ? GnssSystem::kGps
                          : n == 1042 ? GnssSystem::kBeidou
                          : n == 1044 ? GnssSystem::kQzss
                                      : GnssSystem::kGalileo;
  if (n != 1019 && n != 1042 && n != 1044 && n != 1045 && n != 1046) {
    return make_error(Errc::kInvalidArgument, "rtcm3: message {} is not a Keplerian ephemeris", n);
  }
  if (e.sat.system != want || !is_valid(e.sat)) {
    return make_error(Errc::kInvalidArgument, "rtcm3: message {} cannot carry satellite {}", n,
                      e.sat);
  }
  FieldWriter w(out, n);
  constexpr bool kSc = true;
  if (n == 1019) {
    w.u(6, e.sat.prn, "satellite");
    w.u(10, static_cast<std::uint64_t>(e.toe.week()) & 1023u, "week");
    w.u(4, gps_ura_index(e.accuracy_m), "URA");
    w.u(2, e.data_sources & 3u, "codes on L2");
    w.s(14, e.idot, -43, "IDOT", kSc);
    w.u(8, static_cast<std::uint64_t>(e.iode), "IODE");
    w.us(16, tow_s(e.toc), 4, "toc");
    w.s(8, e.af2, -55, "af2");
    w.s(16, e.af1, -43, "af1");
    w.s(22, e.af0, -31, "af0");
    w.u(10, static_cast<std::uint64_t>(e.iodc), "IODC");
    w.s(16, e.crs, -5, "Crs");
    w.s(16, e.delta_n, -43, "delta n", kSc);
    w.s(32, e.m0, -31, "M0", kSc);
    w.s(16, e.cuc, -29, "Cuc");
    w.us(32, e.e, -33, "e");
    w.s(16, e.cus, -29, "Cus");
    w.us(32, e.sqrt_a, -19, "sqrt A");
    w.us(16, tow_s(e.toe), 4, "toe");
    w.s(16, e.cic, -29, "Cic");
    w.s(32, e.omega0, -31, "Omega0", kSc);
    w.s(16, e.cis, -29, "Cis");
    w.s(32, e.i0, -31, "i0", kSc);
    w.s(16, e.crc, -5, "Crc");
    w.s(32, e.omega, -31, "omega", kSc);
    w.s(24, e.omega_dot, -43, "Omega dot", kSc);
    w.s(8, e.tgd[0], -31, "TGD");
    w.u(6, e.health, "health");
    w.u(1, (e.data_sources >> 8) & 1u, "L2 P flag");
    w.u(1, e.fit_interval_h > 4.0 ? 1 : 0, "fit interval");
  } else if (n == 1044) {
    w.u(4, static_cast<std::uint64_t>(e.sat.prn - 192), "satellite");
    w.us(16, tow_s(e.toc), 4, "toc");
    w.s(8, e.af2, -55, "af2");
    w.s(16, e.af1, -43, "af1");
    w.s(22, e.af0, -31, "af0");
    w.u(8, static_cast<std::uint64_t>(e.iode), "IODE");
    w.s(16, e.crs, -5, "Crs");
    w.s(16, e.delta_n, -43, "delta n", kSc);
    w.s(32, e.m0, -31, "M0", kSc);
    w.s(16, e.cuc, -29, "Cuc");
    w.us(32, e.e, -33, "e");
    w.s(16, e.cus, -29, "Cus");
    w.us(32, e.sqrt_a, -19, "sqrt A");
    w.us(16, tow_s(e.toe), 4, "toe");
    w.s(16, e.cic, -29, "Cic");
    w.s(32, e.omega0, -31, "Omega0", kSc);
    w.s(16, e.cis, -29, "Cis");
    w.s(32, e.i0, -31, "i0", kSc);
    w.s(16, e.crc, -5, "Crc");
    w.s(32, e.omega, -31, "omega", kSc);
    w.s(24, e.omega_dot, -43, "Omega dot", kSc);
    w.s(14, e.idot, -43, "IDOT", kSc);
    w.u(2, e.data_sources & 3u, "codes on L2");
    w.u(10, static_cast<std::uint64_t>(e.toe.week()) & 1023u, "week");
    w.u(4, gps_ura_index(e.accuracy_m), "URA");
    w.u(6, e.health, "health");
    w.s(8, e.tgd[0], -31, "TGD");
    w.u(10, static_cast<std::uint64_t>(e.iodc), "IODC");
    w.u(1, e.fit_interval_h > 2.0 ? 1 : 0, "fit interval");
  } else if (n == 1042) {
    const BeidouTime toe = BeidouTime::from_gps(e.toe);
    const BeidouTime toc = BeidouTime::from_gps(e.toc);
    w.u(6, e.sat.prn, "satellite");
    w.u(13, static_cast<std::uint64_t>(toe.week()) & 8191u, "week");
    w.u(4, gps_ura_index(e.accuracy_m), "URAI");
    w.s(14, e.idot, -43, "IDOT", kSc);
    w.u(5, static_cast<std::uint64_t>(e.iode), "AODE");
    w.us(17, toc.tow_s(), 3, "toc");
    w.s(11, e.af2, -66, "a2");
    w.s(22, e.af1, -50, "a1");
    w.s(24, e.af0, -33, "a0");
    w.u(5, static_cast<std::uint64_t>(e.iodc), "AODC");
    w.s(18, e.crs, -6, "Crs");
    w.s(16, e.delta_n, -43, "delta n", kSc);
    w.s(32, e.m0, -31, "M0", kSc);
    w.s(18, e.cuc, -31, "Cuc");
    w.us(32, e.e, -33, "e");
    w.s(18, e.cus, -31, "Cus");
    w.us(32, e.sqrt_a, -19, "sqrt A");
    w.us(17, toe.tow_s(), 3, "toe");
    w.s(18, e.cic, -31, "Cic");
    w.s(32, e.omega0, -31, "Omega0", kSc);
    w.s(18, e.cis, -31, "Cis");
    w.s(32, e.i0, -31, "i0", kSc);
    w.s(18, e.crc, -6, "Crc");
    w.s(32, e.omega, -31, "omega", kSc);
    w.s(24, e.omega_dot, -43, "Omega dot", kSc);
    w.raw_s(10, std::llround(e.tgd[0] * 1e10), "TGD1");
    w.raw_s(10, std::llround(e.tgd[1] * 1e10), "TGD2");
    w.u(1, e.health, "health");
  } else {
    const bool inav = n == 1046;
    const GalileoTime toe = GalileoTime::from_gps(e.toe);
    const GalileoTime toc = GalileoTime::from_gps(e.toc);
    w.u(6, e.sat.prn, "satellite");
    w.u(12, static_cast<std::uint64_t>(toe.week()) & 4095u, "week");
    w.u(10, static_cast<std::uint64_t>(e.iode), "IODnav");
    w.u(8, galileo_sisa_index(e.accuracy_m), "SISA");
    w.s(14, e.idot, -43, "IDOT", kSc);
    w.us(14, toc.tow_s() / 60.0, 0, "toc");
    w.s(6, e.af2, -59, "af2");
    w.s(21, e.af1, -46, "af1");
    w.s(31, e.af0, -34, "af0");
    w.s(16, e.crs, -5, "Crs");
    w.s(16, e.delta_n, -43, "delta n", kSc);
    w.s(32, e.m0, -31, "M0", kSc);
    w.s(16, e.cuc, -29, "Cuc");
    w.us(32, e.e, -33, "e");
    w.s(16, e.cus, -29, "Cus");
    w.us(32, e.sqrt_a, -19, "sqrt A");
    w.us(14, toe.tow_s() / 60.0, 0, "toe");
    w.s(16, e.cic, -29, "Cic");
    w.s(32, e.omega0, -31, "Omega0", kSc);
    w.s(16, e.cis, -29, "Cis");
    w.s(32, e.i0, -31, "i0", kSc);
    w.s(16, e.crc, -5, "Crc");
    w.s(32, e.omega, -31, "omega", kSc);
    w.s(24, e.omega_dot, -43, "Omega dot", kSc);
    w.s(10, e.tgd[0], -32, "BGD E5a/E1");
    if (inav) {
      w.s(10, e.tgd[1], -32, "BGD E5b/E1");
      w.u(2, (e.health >> 7) & 3u, "E5b HS");
      w.u(1, (e.health >> 6) & 1u, "E5b DVS");
      w.u(2, (e.health >> 1) & 3u, "E1-B HS");
      w.u(1, e.health & 1u, "E1-B DVS");
      w.u(2, 0, "reserved");
    } else {
      w.u(2, (e.health >> 4) & 3u, "E5a HS");
      w.u(1, (e.health >> 3) & 1u, "E5a DVS");
      w.u(7, 0, "reserved");
    }
  }
  return w.finish();
}

Status encode_glonass_ephemeris(const GlonassEphemeris& e, EncodedMessage& out) noexcept {
  if (e.sat.system != GnssSystem::kGlonass || !is_valid(e.sat)) {
    return make_error(Errc::kInvalidArgument, "rtcm3: message 1020 cannot carry satellite {}",
                      e.sat);
  }
  FieldWriter w(out, 1020);
  const GlonassTime toe = GlonassTime::from_gps(e.toe);
  const GlonassTime tof = GlonassTime::from_gps(e.tof);
  const std::int64_t tk_s = tof.tod_ns() / kNsPerSecond;
  w.u(6, e.sat.prn, "slot");
  w.u(5, static_cast<std::uint64_t>(e.frequency_channel + 7), "frequency channel");
  w.u(1, 0, "almanac health");
  w.u(1, 0, "almanac health availability");
  w.u(2, 0, "P1");
  w.u(5, static_cast<std::uint64_t>(tk_s / 3600), "t_k hours");
  w.u(6, static_cast<std::uint64_t>((tk_s / 60) % 60), "t_k minutes");
  w.u(1, (tk_s % 60) >= 30 ? 1 : 0, "t_k 30 s");
  w.u(1, e.health & 1u, "B_n");
  w.u(1, 0, "P2");
  w.u(7, static_cast<std::uint64_t>(toe.tod_ns() / (15 * 60 * kNsPerSecond)), "t_b");
  for (std::size_t axis = 0; axis < 3; ++axis) {
    w.sm(24, e.velocity_m_s[axis] * 1e-3, -20, "velocity");
    w.sm(27, e.position_m[axis] * 1e-3, -11, "position");
    w.sm(5, e.acceleration_m_s2[axis] * 1e-3, -30, "acceleration");
  }
  w.u(1, 0, "P3");
  w.sm(11, e.relative_frequency_bias, -40, "gamma_n");
  w.u(2, 0, "P");
  w.u(1, (e.health >> 1) & 1u, "l_n");
  w.sm(22, -e.clock_bias_s, -30, "tau_n");
  w.sm(5, e.delta_tau_n_s, -30, "delta tau_n");
  w.u(5, e.age_days, "E_n");
  w.u(1, 0, "P4");
  w.u(4, 0, "F_T");
  w.u(11, static_cast<std::uint64_t>(toe.nt()), "N_T");
  w.u(2, 0, "M");
  w.u(1, 1, "additional data");
  w.u(11, 0, "N_A");
  w.sm(32, 0.0, -31, "tau_c");
  w.u(5, static_cast<std::uint64_t>(toe.n4()), "N4");
  w.sm(22, 0.0, -30, "tau_GPS");
  w.u(1, (e.health >> 1) & 1u, "l_n");
  w.u(7, 0, "reserved");
  return w.finish();
}

}  // namespace gici::rtcm3
