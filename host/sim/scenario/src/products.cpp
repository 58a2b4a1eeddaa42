#include "gici/scenario/products.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>

#include <fmt/format.h>

#include "gici/core/constants.hpp"
#include "gici/estimator/gnss/broadcast_orbit.hpp"

namespace gici::scenario {
namespace {

struct FileCloser {
  void operator()(std::FILE* f) const noexcept {
    if (f != nullptr)
      std::fclose(f);
  }
};

Status write_text(const std::string& path, const std::string& text) {
  std::unique_ptr<std::FILE, FileCloser> f(std::fopen(path.c_str(), "wb"));
  if (!f)
    return make_error(Errc::kIo, "{}: cannot create", path);
  if (std::fwrite(text.data(), 1, text.size(), f.get()) != text.size())
    return make_error(Errc::kIo, "{}: write failed", path);
  return Status::success();
}

std::string sat_name(SatId sat) {
  return fmt::format("{}{:02d}", rinex_letter(sat.system), sat.prn);
}

// The simulator's satellite state at t (times outside [start, end] take the
// ephemeris of the nearest end).
Result<gnss::SatState> state_at(const gnss::EphemerisStore& store, SatId sat, GpsTime t,
                                GpsTime start, GpsTime end) {
  const GpsTime pick = std::clamp(t, start, end);
  const KeplerEphemeris* eph = store.select_kepler(sat, pick, gnss::GalileoNav::kInav);
  if (eph == nullptr)
    return make_error(Errc::kNotFound, "{}: no ephemeris at the time", sat);
  return gnss::satellite_state(*eph, t);
}

std::vector<GpsTime> grid(GpsTime first, GpsTime last, double step_s) {
  std::vector<GpsTime> out;
  const auto step = Duration::from_seconds(step_s);
  for (GpsTime t = first; t <= last; t = t + step)
    out.push_back(t);
  return out;
}

// First and last grid epochs: whole multiples of the step around the span.
GpsTime floor_to(GpsTime t, double step_s) {
  const std::int64_t step = Duration::from_seconds(step_s).ns();
  return GpsTime::from_ns(t.ns() - ((t.ns() % step) + step) % step);
}

}  // namespace

Status write_precise_products(const gnss::EphemerisStore& store, const std::vector<SatId>& all_sats,
                              GpsTime start, GpsTime end, const std::string& sp3_path,
                              const std::string& clock_path, const ProductsConfig& config) {
  if (!(config.sp3_interval_s >= 1.0) || !(config.clock_interval_s >= 1.0))
    return make_error(Errc::kInvalidArgument, "products: intervals below 1 s");
  // GPS and Galileo: the systems PPP uses.
  std::vector<SatId> sats;
  for (const SatId sat : all_sats)
    if (sat.system == GnssSystem::kGps || sat.system == GnssSystem::kGalileo)
      sats.push_back(sat);
  if (sats.empty() || sats.size() > 85)
    return make_error(Errc::kOutOfRange, "products: {} GPS and Galileo satellites (1..85)",
                      sats.size());
  const auto margin = Duration::from_seconds(config.margin_s);
  const GpsTime first = floor_to(start - margin, config.sp3_interval_s);
  const GpsTime last =
      floor_to(end + margin, config.sp3_interval_s) + Duration::from_seconds(config.sp3_interval_s);

  // SP3-c, positions (km) and clocks (microseconds) of the simulated orbits.
  const std::vector<GpsTime> orbit_times = grid(first, last, config.sp3_interval_s);
  const CivilTime c0 = first.to_civil();
  const double mjd_days = static_cast<double>(days_from_civil(c0.year, c0.month, c0.day)) + 40587.0;
  std::string sp3 = fmt::format(
      "#cP{:4d} {:2d} {:2d} {:2d} {:2d} {:11.8f} {:7d} ORBIT SIM   BCT SIM  \n", c0.year, c0.month,
      c0.day, c0.hour, c0.minute, static_cast<double>(c0.second_ns) * 1e-9, orbit_times.size());
  sp3 += fmt::format("## {:4d} {:15.8f} {:14.8f} {:5.0f} {:15.13f}\n", first.week(), first.tow_s(),
                     config.sp3_interval_s, mjd_days,
                     (c0.hour * 3600.0 + c0.minute * 60.0 + c0.second_ns * 1e-9) / 86400.0);
  for (int line = 0; line < 5; ++line) {
    std::string row = line == 0 ? fmt::format("+  {:3d}   ", sats.size()) : "+        ";
    for (int k = 0; k < 17; ++k) {
      const std::size_t i = static_cast<std::size_t>(line * 17 + k);
      row += i < sats.size() ? sat_name(sats[i]) : "  0";
    }
    sp3 += row + "\n";
  }
  for (int line = 0; line < 5; ++line) {
    std::string row = "++       ";
    for (int k = 0; k < 17; ++k)
      row += "  0";
    sp3 += row + "\n";
  }
  sp3 +=
      "%c M  cc GPS ccc cccc cccc cccc cccc ccccc ccccc ccccc ccccc\n"
      "%c cc cc ccc ccc cccc cccc cccc cccc ccccc ccccc ccccc ccccc\n"
      "%f  0.0000000  0.000000000  0.00000000000  0.000000000000000\n"
      "%f  0.0000000  0.000000000  0.00000000000  0.000000000000000\n"
      "%i    0    0    0    0      0      0      0      0         0\n"
      "%i    0    0    0    0      0      0      0      0         0\n"
      "/* gici-sim: the broadcast orbits and clocks the simulation used\n"
      "/* (signal origin = centre of mass: no antenna offset)\n";
  for (const GpsTime t : orbit_times) {
    const CivilTime c = t.to_civil();
    sp3 += fmt::format("*  {:4d} {:2d} {:2d} {:2d} {:2d} {:11.8f}\n", c.year, c.month, c.day,
                       c.hour, c.minute, static_cast<double>(c.second_ns) * 1e-9);
    for (const SatId sat : sats) {
      auto st = state_at(store, sat, t, start, end);
      if (!st.ok())
        continue;  // no ephemeris there: no record (PPP counts the satellite as without state)
      const double rel =
          -2.0 * st->position_m.dot(st->velocity_m_s) / (kSpeedOfLight_m_s * kSpeedOfLight_m_s);
      sp3 += fmt::format("P{} {:13.6f} {:13.6f} {:13.6f} {:13.6f}\n", sat_name(sat),
                         st->position_m.x() * 1e-3, st->position_m.y() * 1e-3,
                         st->position_m.z() * 1e-3, (st->clock_s - rel) * 1e6);
    }
  }
  sp3 += "EOF\n";
  GICI_RETURN_IF_ERROR(write_text(sp3_path, sp3));

  // RINEX clock 3.00: satellite clocks without the relativistic term.
  std::string clk;
  const auto label = [&](const std::string& body, const char* name) {
    clk += fmt::format("{:<60}{}\n", body, name);
  };
  label("     3.00           CLOCK DATA          M", "RINEX VERSION / TYPE");
  label("gici-sim            gici-fw", "PGM / RUN BY / DATE");
  label("gici-sim broadcast clocks, relativity removed", "COMMENT");
  label("   GPS", "TIME SYSTEM ID");
  label("     1    AS", "# / TYPES OF DATA");
  label("SIM  gici-sim", "ANALYSIS CENTER");
  label(fmt::format("{:6d}", sats.size()), "# OF SOLN SATS");
  for (std::size_t i = 0; i < sats.size(); i += 15) {
    std::string row;
    for (std::size_t k = i; k < std::min(sats.size(), i + 15); ++k)
      row += sat_name(sats[k]) + " ";
    label(row, "PRN LIST");
  }
  label("", "END OF HEADER");
  for (const GpsTime t : grid(first, last, config.clock_interval_s)) {
    const CivilTime c = t.to_civil();
    for (const SatId sat : sats) {
      auto st = state_at(store, sat, t, start, end);
      if (!st.ok())
        continue;
      const double rel =
          -2.0 * st->position_m.dot(st->velocity_m_s) / (kSpeedOfLight_m_s * kSpeedOfLight_m_s);
      clk += fmt::format("AS {}  {:4d}{:3d}{:3d}{:3d}{:3d}{:10.6f}{:3d}   {:19.12E}\n",
                         sat_name(sat), c.year, c.month, c.day, c.hour, c.minute,
                         static_cast<double>(c.second_ns) * 1e-9, 1, st->clock_s - rel);
    }
  }
  return write_text(clock_path, clk);
}

}  // namespace gici::scenario
