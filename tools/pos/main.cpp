// gici-pos: post-process GNSS observation files.
//
//   gici-pos --mode spp -o out.pos ROVER.rnx NAV.rnx [NAV...]
//   gici-pos --mode rtd [--base-position X,Y,Z] -o out.pos ROVER.rnx BASE.rnx NAV.rnx
//
// Inputs are RINEX 2/3/4 observation and navigation files or CRINEX, plain or
// gzip, in any order (their kind is read from their first line). Output: an
// RTKLIB-style .pos file and a summary on stdout.
//
// Exit status: 0 done, 1 a run-time failure (unreadable or malformed input,
// output not writable), 2 a usage error.
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "gici/core/constants.hpp"
#include "pos_pipeline.hpp"

namespace {

constexpr int kExitFailure = 1;
constexpr int kExitUsage = 2;

int usage_error(const std::string& message) {
  std::fprintf(stderr, "gici-pos: error: %s\n", message.c_str());
  return kExitUsage;
}

}  // namespace

int main(int argc, char** argv) {
  using gici::GnssSystem;
  CLI::App app{
      "gici-pos: post-process GNSS observations with the gici-fw estimators.\n"
      "Inputs: RINEX 2.11/3.0x/4.0x observation (or CRINEX) and navigation files, plain or\n"
      "gzip, in any order; the first observation file is the rover."};
  gici::pos::PosOptions options;
  std::string mode = "spp";
  std::string systems = "GREC";
  double mask_deg = 15.0;
  std::string frequencies = "L1";
  std::string exclude;
  std::string coordinates = "llh";
  std::string time_format = "calendar";
  bool quiet = false;
  app.add_option("--mode", mode,
                 "Estimator: spp (single point positioning) or rtd (code differential against a "
                 "base: the second observation file)")
      ->check(CLI::IsMember({"spp", "rtd"}))
      ->default_val("spp");
  app.add_option("--systems", systems,
                 "Systems to use, as RINEX letters: G GPS, R GLONASS, E Galileo, C BeiDou, "
                 "J QZSS, S SBAS, I NavIC")
      ->default_val("GREC");
  app.add_option("--elevation-mask", mask_deg, "Elevation mask (deg)")
      ->check(CLI::Range(0.0, 90.0))
      ->default_val(15.0);
  app.add_option("--frequencies", frequencies,
                 "L1: single frequency with the broadcast ionosphere; L1L2: ionosphere-free "
                 "combination of two frequencies (GPS L1/L2, Galileo E1/E5a, BeiDou B1I/B3I)")
      ->check(CLI::IsMember({"L1", "L1L2"}))
      ->default_val("L1");
  app.add_option("--smoothing", options.smoothing_s,
                 "Carrier smoothing window of the pseudoranges in seconds (0: off)")
      ->check(CLI::Range(0.0, 3600.0))
      ->default_val(300.0);
  app.add_option("--exclude", exclude, "Satellites to leave out, e.g. G01,E12");
  app.add_option("--coordinates", coordinates, "Output coordinates: llh (deg, m) or xyz (ECEF m)")
      ->check(CLI::IsMember({"llh", "xyz"}))
      ->default_val("llh");
  app.add_option("--time-format", time_format,
                 "Output time: calendar (yyyy/mm/dd hh:mm:ss.sss GPST) or week (GPS week, TOW)")
      ->check(CLI::IsMember({"calendar", "week"}))
      ->default_val("calendar");
  std::string base_position;
  app.add_option("--base-position", base_position,
                 "rtd: base antenna position X,Y,Z (ECEF m); default: the base file's APPROX "
                 "POSITION XYZ");
  app.add_option("--max-base-age", options.max_base_age_s,
                 "rtd: oldest base epoch used for a rover epoch (s)")
      ->check(CLI::Range(0.0, 3600.0))
      ->default_val(30.0);
  app.add_option("--sp3", options.sp3,
                 "Precise orbit file (SP3-c/d, plain or gzip; repeat for several days): "
                 "satellite states from it instead of the broadcast ephemerides");
  app.add_option("--clk", options.clock,
                 "Precise clock file (RINEX clock; repeatable); without one the SP3 clocks");
  app.add_option("--antex", options.antex,
                 "ANTEX file with the satellite antenna offsets applied to the SP3 positions "
                 "(repeatable)");
  std::string missing_antenna = "reject";
  app.add_option("--missing-sat-antenna", missing_antenna,
                 "With --sp3, a satellite without an ANTEX entry: reject (not used) or com "
                 "(used at its centre of mass)")
      ->check(CLI::IsMember({"reject", "com"}))
      ->default_val("reject");
  app.add_flag("-q,--quiet", quiet, "No progress line and no summary");
  app.add_option("-o,--output", options.output, "Output .pos file")->required();
  app.add_option("inputs", options.inputs, "Observation and navigation files")->required();
  app.set_version_flag("--version", "gici-pos (gici-fw " GICI_VERSION ")");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }

  options.missing_antenna = missing_antenna == "com" ? gici::gnss::MissingAntenna::kNoOffset
                                                     : gici::gnss::MissingAntenna::kReject;
  options.mode = mode == "rtd" ? gici::pos::Mode::kRtd : gici::pos::Mode::kSpp;
  if (!base_position.empty()) {
    double x = 0, y = 0, z = 0;
    char tail = 0;
    if (std::sscanf(base_position.c_str(), "%lf,%lf,%lf%c", &x, &y, &z, &tail) != 3)
      return usage_error("--base-position: expected X,Y,Z in metres (got '" + base_position + "')");
    options.base_position = Eigen::Vector3d(x, y, z);
  }
  options.spp.systems.fill(false);
  for (char letter : systems) {
    auto system = gici::system_from_rinex_letter(letter);
    if (!system.ok())
      return usage_error("--systems: '" + std::string(1, letter) +
                         "' is not a system letter (GRECJSI)");
    options.spp.systems[static_cast<std::size_t>(*system)] = true;
  }
  options.spp.elevation_mask_rad = mask_deg * gici::kDegToRad;
  options.spp.frequencies = frequencies == "L1" ? gici::gnss::SppFrequencies::kSingle
                                                : gici::gnss::SppFrequencies::kIonosphereFree;
  std::size_t at = 0;
  while (at < exclude.size()) {
    const std::size_t comma = exclude.find(',', at);
    const std::string item =
        exclude.substr(at, comma == std::string::npos ? std::string::npos : comma - at);
    auto sat = gici::parse_sat_id(item);
    if (!sat.ok())
      return usage_error("--exclude: '" + item + "' is not a satellite such as G01");
    options.excluded.push_back(*sat);
    if (comma == std::string::npos)
      break;
    at = comma + 1;
  }
  options.format.coordinates = coordinates == "llh" ? gici::solution::PosCoordinates::kLlh
                                                    : gici::solution::PosCoordinates::kXyz;
  options.format.time_format = time_format == "calendar" ? gici::solution::PosTimeFormat::kCalendar
                                                         : gici::solution::PosTimeFormat::kWeekTow;
  options.format.velocity = true;
  options.progress = !quiet && isatty(STDERR_FILENO) != 0;

  auto summary = gici::pos::run(options);
  if (!summary.ok()) {
    std::fprintf(stderr, "gici-pos: error: %.*s\n",
                 static_cast<int>(summary.error().message().size()),
                 summary.error().message().data());
    return kExitFailure;
  }
  if (!quiet)
    std::fputs(gici::pos::format_summary(*summary, options).c_str(), stdout);
  return 0;
}
