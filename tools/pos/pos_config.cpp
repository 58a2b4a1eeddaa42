#include "pos_config.hpp"

#include <algorithm>
#include <array>
#include <cstdio>

#include "gici/core/constants.hpp"

namespace gici::pos {
namespace {

Status check_member(std::string_view option, const std::string& value,
                    std::initializer_list<std::string_view> allowed) {
  for (std::string_view a : allowed) {
    if (value == a)
      return Status::success();
  }
  std::string list;
  for (std::string_view a : allowed) {
    if (!list.empty())
      list += " | ";
    list += a;
  }
  return make_error(Errc::kInvalidArgument, "{}: '{}' is not one of {}", option, value, list);
}

}  // namespace

void describe(config::Visitor& v, PosArgs& a) {
  v.field("mode", a.mode);
  v.field("static", a.static_rover);
  v.field("rcv-antex", a.rcv_antex);
  v.field("systems", a.systems);
  v.field("elevation-mask", a.elevation_mask_deg, config::RealRange{0.0, 90.0});
  v.field("frequencies", a.frequencies);
  v.field("smoothing", a.smoothing_s, config::RealRange{0.0, 3600.0});
  v.field("exclude", a.exclude);
  v.field("exclude-file", a.exclude_file);
  v.field("coordinates", a.coordinates);
  v.field("time-format", a.time_format);
  v.field("base-position", a.base_position);
  v.field("max-base-age", a.max_base_age_s, config::RealRange{0.0, 3600.0});
  v.field("sp3", a.sp3);
  v.field("clk", a.clk);
  v.field("antex", a.antex);
  v.field("missing-sat-antenna", a.missing_sat_antenna);
  v.field("no-solid-tide", a.no_solid_tide);
  v.field("no-windup", a.no_windup);
  v.field("ppp-ar", a.ppp_ar);
  v.field("output", a.output);
  v.field("output-format", a.output_format);
  v.field("quiet", a.quiet);
  v.field("inputs", a.inputs);
}

std::vector<std::string> split_list(const std::string& text) {
  std::vector<std::string> items;
  std::size_t at = 0;
  while (at <= text.size()) {
    const std::size_t comma = text.find(',', at);
    const std::size_t end = comma == std::string::npos ? text.size() : comma;
    if (end > at)
      items.push_back(text.substr(at, end - at));
    if (comma == std::string::npos)
      break;
    at = comma + 1;
  }
  return items;
}

Result<std::vector<SatId>> parse_satellite_list(std::string_view text, std::string_view source) {
  std::vector<SatId> out;
  std::size_t at = 0;
  while (at < text.size()) {
    const std::size_t end = text.find_first_of(" \t\r\n,", at);
    const std::size_t stop = end == std::string_view::npos ? text.size() : end;
    if (stop > at) {
      const std::string_view item = text.substr(at, stop - at);
      auto sat = parse_sat_id(item);
      if (!sat.ok())
        return make_error(Errc::kInvalidArgument, "{}: '{}' is not a satellite such as G01", source,
                          item.substr(0, std::min<std::size_t>(item.size(), 40)));
      out.push_back(*sat);
    }
    at = stop + 1;
  }
  return out;
}

Result<std::vector<SatId>> read_satellite_list_file(const std::string& path) {
  constexpr std::size_t kMaxBytes = 1'000'000;
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (f == nullptr)
    return make_error(Errc::kIo, "{}: cannot open", path);
  std::string text;
  char buffer[4096];
  for (std::size_t n;
       text.size() <= kMaxBytes && (n = std::fread(buffer, 1, sizeof buffer, f)) > 0;)
    text.append(buffer, n);
  const bool failed = std::ferror(f) != 0;
  std::fclose(f);
  if (failed)
    return make_error(Errc::kIo, "{}: read error", path);
  if (text.size() > kMaxBytes)
    return make_error(Errc::kInvalidArgument, "{}: larger than 1 MB", path);
  return parse_satellite_list(text, path);
}

Result<PosOptions> to_options(const PosArgs& a) {
  PosOptions o;
  GICI_RETURN_IF_ERROR(check_member("--mode", a.mode, {"spp", "rtd", "rtk", "ppp"}));
  GICI_RETURN_IF_ERROR(
      check_member("--frequencies", a.frequencies, {"L1", "L1L2", "L1L2L5", "1", "2", "3"}));
  GICI_RETURN_IF_ERROR(check_member("--coordinates", a.coordinates, {"llh", "xyz"}));
  GICI_RETURN_IF_ERROR(check_member("--time-format", a.time_format, {"calendar", "week"}));
  GICI_RETURN_IF_ERROR(
      check_member("--missing-sat-antenna", a.missing_sat_antenna, {"reject", "com"}));
  GICI_RETURN_IF_ERROR(check_member("--output-format", a.output_format, {"pos", "nmea", "tum"}));
  if (!(a.elevation_mask_deg >= 0.0 && a.elevation_mask_deg <= 90.0))
    return make_error(Errc::kInvalidArgument, "--elevation-mask: {} is outside 0..90 deg",
                      a.elevation_mask_deg);
  o.mode = a.mode == "rtd"   ? Mode::kRtd
           : a.mode == "rtk" ? Mode::kRtk
           : a.mode == "ppp" ? Mode::kPpp
                             : Mode::kSpp;
  o.inputs = split_list(a.inputs);
  o.output = a.output;
  o.smoothing_s = a.smoothing_s;
  o.max_base_age_s = a.max_base_age_s;
  if (!a.base_position.empty()) {
    double x = 0, y = 0, z = 0;
    char tail = 0;
    if (std::sscanf(a.base_position.c_str(), "%lf,%lf,%lf%c", &x, &y, &z, &tail) != 3)
      return make_error(Errc::kInvalidArgument,
                        "--base-position: expected X,Y,Z in metres (got '{}')", a.base_position);
    o.base_position = Eigen::Vector3d(x, y, z);
  }
  o.spp.systems.fill(false);
  for (char letter : a.systems) {
    auto system = system_from_rinex_letter(letter);
    if (!system.ok())
      return make_error(Errc::kInvalidArgument, "--systems: '{}' is not a system letter (GRECJSI)",
                        letter);
    o.spp.systems[static_cast<std::size_t>(*system)] = true;
  }
  o.spp.elevation_mask_rad = a.elevation_mask_deg * kDegToRad;
  const bool single = a.frequencies == "L1" || a.frequencies == "1";
  const bool triple = a.frequencies == "L1L2L5" || a.frequencies == "3";
  o.spp.frequencies =
      single ? gnss::SppFrequencies::kSingle : gnss::SppFrequencies::kIonosphereFree;
  o.rtk.systems = o.spp.systems;
  o.rtk.systems[static_cast<std::size_t>(GnssSystem::kGlonass)] = false;  // not in the DD model
  o.rtk.elevation_mask_rad = o.spp.elevation_mask_rad;
  o.rtk.ar_min_elevation_rad = o.spp.elevation_mask_rad;
  o.rtk.frequencies = single ? 1 : triple ? 3 : 2;
  o.rtk.kinematic = !a.static_rover;
  o.receiver_antex = a.rcv_antex;
  o.ppp.use_gps = o.spp.systems[static_cast<std::size_t>(GnssSystem::kGps)];
  o.ppp.use_galileo = o.spp.systems[static_cast<std::size_t>(GnssSystem::kGalileo)];
  o.ppp.elevation_mask_rad = o.spp.elevation_mask_rad;
  o.ppp.kinematic = !a.static_rover;
  o.ppp.solid_tide = !a.no_solid_tide;
  o.ppp.windup = !a.no_windup;
  o.ppp.ambiguity_resolution = a.ppp_ar;
  for (const std::string& item : split_list(a.exclude)) {
    auto sat = parse_sat_id(item);
    if (!sat.ok())
      return make_error(Errc::kInvalidArgument, "--exclude: '{}' is not a satellite such as G01",
                        item);
    o.excluded.push_back(*sat);
  }
  if (!a.exclude_file.empty()) {
    auto listed = read_satellite_list_file(a.exclude_file);
    if (!listed.ok())
      return make_error(listed.error().code(), "--exclude-file {}", listed.error().message());
    o.excluded.insert(o.excluded.end(), listed->begin(), listed->end());
  }
  o.sp3 = split_list(a.sp3);
  o.clock = split_list(a.clk);
  o.antex = split_list(a.antex);
  o.missing_antenna = a.missing_sat_antenna == "com" ? gnss::MissingAntenna::kNoOffset
                                                     : gnss::MissingAntenna::kReject;
  o.format.coordinates =
      a.coordinates == "llh" ? solution::PosCoordinates::kLlh : solution::PosCoordinates::kXyz;
  o.format.time_format = a.time_format == "calendar" ? solution::PosTimeFormat::kCalendar
                                                     : solution::PosTimeFormat::kWeekTow;
  o.format.velocity = true;
  o.output_format = a.output_format == "nmea"  ? OutputFormat::kNmea
                    : a.output_format == "tum" ? OutputFormat::kTum
                                               : OutputFormat::kPos;
  return o;
}

}  // namespace gici::pos
