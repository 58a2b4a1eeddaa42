// gici-ssr: RTCM 3 SSR orbit and clock corrections (combined messages 1060
// GPS, 1243 Galileo) computed from precise products against the broadcast
// ephemerides of a RINEX navigation file, written as an RTCM 3 stream.
//
// Exit status: 0 success, 1 runtime failure (unreadable input, output not
// writable), 2 usage error.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <iostream>
#include <string>

#include "ssr_tool.hpp"

namespace {

// "YYYY-MM-DDTHH:MM:SS" (GPST).
gici::Result<gici::GpsTime> parse_time(const std::string& text, const char* name) {
  gici::CivilTime civil;
  int second = 0;
  char sep = 0;
  const int n = std::sscanf(text.c_str(), "%d-%d-%d%c%d:%d:%d", &civil.year, &civil.month,
                            &civil.day, &sep, &civil.hour, &civil.minute, &second);
  if (!(n == 7 && (sep == 'T' || sep == ' ')))
    return gici::make_error(gici::Errc::kInvalidArgument,
                            "{} \"{}\": expected YYYY-MM-DDTHH:MM:SS (GPST)", name, text);
  civil.second_ns = static_cast<std::int64_t>(second) * 1'000'000'000;
  auto time = gici::GpsTime::from_civil(civil);
  if (!time)
    return time.error().with_context(name);
  return time.value();
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "gici-ssr: compute RTCM 3 SSR corrections from precise products, as a correction server "
      "does: for every --interval epoch in [--from, --to) and every satellite with both a "
      "broadcast ephemeris (the one valid then; its IODE/IODnav is written) and a precise "
      "state, the orbit difference broadcast - (SP3 centre of mass + ANTEX ionosphere-free "
      "offset) in radial/along/cross with its rate, and the clock difference precise - "
      "broadcast with its rate (C2 = 0). Writes one combined orbit+clock message per system "
      "and epoch (1060 GPS, 1243 Galileo). No code or phase biases, no URA.",
      "gici-ssr"};
  gici::ssr_tool::Options options;
  std::string from, to, missing = "reject";
  int iod_ssr = 1, solution = 0;
  app.add_option("--nav", options.nav, "RINEX navigation file (gzip allowed)")->required();
  app.add_option("--sp3", options.sp3, "SP3 orbit file; repeat for consecutive days")->required();
  app.add_option("--clk", options.clk, "RINEX clock file (without: the SP3 clocks)");
  app.add_option("--antex", options.antex,
                 "ANTEX file with the satellites' antenna offsets (without: centre of mass)");
  app.add_option("--missing-sat-antenna", missing,
                 "A satellite without ANTEX entry: reject (left out) or com (its centre of "
                 "mass is written as antenna phase centre)")
      ->capture_default_str()
      ->check(CLI::IsMember({"reject", "com"}));
  app.add_option("--interval", options.interval_s,
                 "SSR epoch interval and update interval in s (one of RTCM's: 1, 2, 5, 10, 15, "
                 "30, 60, ...)")
      ->capture_default_str();
  app.add_option("--from", from, "First epoch, YYYY-MM-DDTHH:MM:SS (GPST)")->required();
  app.add_option("--to", to, "End (exclusive), YYYY-MM-DDTHH:MM:SS (GPST)")->required();
  app.add_option("--systems", options.systems, "Systems: G (GPS) and/or E (Galileo)")
      ->capture_default_str();
  app.add_option("--provider-id", options.provider_id, "SSR provider ID (DF414)")
      ->capture_default_str();
  app.add_option("--solution-id", solution, "SSR solution ID (DF415, 0-15)")
      ->capture_default_str()
      ->check(CLI::Range(0, 15));
  app.add_option("--iod-ssr", iod_ssr, "IOD SSR (DF413, 0-15)")
      ->capture_default_str()
      ->check(CLI::Range(0, 15));
  app.add_option("-o,--output", options.output, "RTCM 3 file to write")->required();
  bool quiet = false;
  app.add_flag("-q,--quiet", quiet, "Print nothing on success");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  for (const char c : options.systems) {
    if (c != 'G' && c != 'E') {
      std::cerr << "gici-ssr: --systems \"" << options.systems
                << "\": only G and E are supported\n";
      return 2;
    }
  }
  auto t_from = parse_time(from, "--from");
  auto t_to = parse_time(to, "--to");
  if (!t_from || !t_to) {
    std::cerr << "gici-ssr: " << (!t_from ? t_from.error() : t_to.error()).message() << "\n";
    return 2;
  }
  options.from = *t_from;
  options.to = *t_to;
  options.missing_antenna_com = missing == "com";
  options.iod_ssr = static_cast<std::uint8_t>(iod_ssr);
  options.solution_id = static_cast<std::uint8_t>(solution);
  auto summary = gici::ssr_tool::run(options);
  if (!summary) {
    std::cerr << summary.error().message() << "\n";
    return summary.error().code() == gici::Errc::kInvalidArgument ? 2 : 1;
  }
  if (!quiet) {
    std::printf(
        "%s: %llu epochs, %llu messages, %llu bytes, %llu satellite corrections; left out: %llu "
        "without broadcast ephemeris, %llu without precise state, %llu beyond the fields\n",
        options.output.c_str(), static_cast<unsigned long long>(summary->epochs),
        static_cast<unsigned long long>(summary->messages),
        static_cast<unsigned long long>(summary->bytes),
        static_cast<unsigned long long>(summary->satellites),
        static_cast<unsigned long long>(summary->no_broadcast),
        static_cast<unsigned long long>(summary->no_precise),
        static_cast<unsigned long long>(summary->out_of_range));
  }
  return 0;
}
