// gici-convert: receiver streams (RTCM 3, NovAtel OEM4 / Tersus, u-blox UBX)
// and RINEX files into RINEX 3.04, and RINEX observations into an RTCM 3
// MSM4/MSM7 stream, with a summary of what was read.
//
// Exit status: 0 success, 1 runtime failure (unreadable input, nothing
// decoded, output not writable), 2 usage error.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <iostream>
#include <string>

#include "convert.hpp"

namespace {

constexpr int kExitOk = 0;
constexpr int kExitFailure = 1;
constexpr int kExitUsage = 2;

// "YYYY-MM-DD" or "YYYY-MM-DDTHH:MM:SS" (GPST) as a GPS time.
gici::Result<gici::GpsTime> parse_time(const std::string& text) {
  gici::CivilTime civil;
  int second = 0;
  char sep = 0;
  const int n = std::sscanf(text.c_str(), "%d-%d-%d%c%d:%d:%d", &civil.year, &civil.month,
                            &civil.day, &sep, &civil.hour, &civil.minute, &second);
  if (!(n == 3 || (n == 7 && (sep == 'T' || sep == ' '))))
    return gici::make_error(gici::Errc::kInvalidArgument,
                            "--time \"{}\": expected YYYY-MM-DD or YYYY-MM-DDTHH:MM:SS", text);
  civil.second_ns = static_cast<std::int64_t>(second) * 1'000'000'000;
  auto time = gici::GpsTime::from_civil(civil);
  if (!time)
    return time.error().with_context("--time");
  return time.value();
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "gici-convert: convert a receiver stream (RTCM 3, NovAtel OEM4 / Tersus binary, u-blox "
      "UBX) or a RINEX observation file (2.11, 3.0x, 4.0x, CRINEX, gzip) into RINEX 3.04 "
      "observations (-o) and navigation (-n), or RINEX observations into an RTCM 3 MSM4/MSM7 "
      "stream (--rtcm). Prints a summary: message counts per type, checksum failures, decode "
      "errors.",
      "gici-convert"};
  gici::convert::Options options;
  std::string format = "auto";
  std::string time;
  bool json = false;
  bool quiet = false;
  app.add_option("input", options.input, "Input file")->required();
  app.add_option("-f,--format", format,
                 "Input format: auto (from the first bytes), rtcm3, oem4, ubx, rinex")
      ->capture_default_str();
  app.add_option("-o,--obs", options.obs_out, "RINEX 3.04 observation file to write");
  app.add_option("-n,--nav", options.nav_out,
                 "RINEX 3.04 navigation file to write (from a stream's ephemerides, or from "
                 "--nav-in for RINEX input)");
  app.add_option("--rtcm", options.rtcm_out,
                 "RTCM 3 stream to write from RINEX observations (MSM, 1005 and, with --nav-in, "
                 "the ephemeris messages)");
  app.add_option("--msm", options.msm, "MSM type of --rtcm: 4 or 7")->capture_default_str();
  app.add_option("--station-id", options.station_id, "RTCM reference station ID (0-4095)")
      ->capture_default_str()
      ->check(CLI::Range(0, 4095));
  app.add_option("--nav-in", options.nav_in,
                 "RINEX navigation file whose ephemerides go ahead of the first epoch in --rtcm");
  app.add_option("--arp-every", options.arp_every,
                 "Send 1005 (station position from the RINEX header) every N epochs; 0: never")
      ->capture_default_str();
  app.add_option("-t,--time", time,
                 "A GPS time near the data, YYYY-MM-DD[THH:MM:SS] (needed for RTCM 3 input)");
  app.add_flag("--json", json, "Print the summary as one JSON object");
  app.add_flag("-q,--quiet", quiet, "Print nothing on success");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? kExitOk : kExitUsage;
  }
  auto parsed_format = gici::convert::parse_format(format);
  if (!parsed_format) {
    std::cerr << "gici-convert: " << parsed_format.error().message() << "\n";
    return kExitUsage;
  }
  options.format = parsed_format.value();
  if (!time.empty()) {
    auto reference = parse_time(time);
    if (!reference) {
      std::cerr << "gici-convert: " << reference.error().message() << "\n";
      return kExitUsage;
    }
    options.reference = reference.value();
  }
  auto summary = gici::convert::run(options);
  if (!summary) {
    std::cerr << "gici-convert: " << summary.error().message() << "\n";
    return summary.error().code() == gici::Errc::kInvalidArgument ? kExitUsage : kExitFailure;
  }
  if (!quiet)
    std::cout << (json ? gici::convert::summary_json(summary.value())
                       : gici::convert::summary_text(summary.value()));
  return kExitOk;
}
