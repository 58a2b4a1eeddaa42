// gici-ssr: an RTCM 3 SSR stream computed from precise products, as a
// correction server computes it (gnss::SsrGenerator): for every epoch of a
// fixed interval the combined orbit and clock message of each system
// (1060 GPS, 1243 Galileo), each satellite's correction referring to the
// broadcast ephemeris of the navigation file valid then.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "gici/core/result.hpp"
#include "gici/core/time.hpp"

namespace gici::ssr_tool {

struct Options {
  std::string nav;                   // RINEX navigation file
  std::vector<std::string> sp3;      // SP3 files (consecutive days)
  std::string clk;                   // RINEX clock file (optional: SP3 clocks)
  std::string antex;                 // ANTEX with the satellites' antenna offsets
  bool missing_antenna_com = false;  // a satellite without ANTEX entry: centre of mass
  std::string output;                // RTCM 3 file to write
  double interval_s = 5.0;           // one of DF391's values
  std::string systems = "GE";
  GpsTime from;  // first epoch (whole second)
  GpsTime to;    // end (exclusive)
  std::uint16_t provider_id = 0;
  std::uint8_t solution_id = 0;
  std::uint8_t iod_ssr = 1;
};

struct Summary {
  std::uint64_t epochs = 0;
  std::uint64_t messages = 0;
  std::uint64_t bytes = 0;
  std::uint64_t satellites = 0;
  std::uint64_t no_broadcast = 0;
  std::uint64_t no_precise = 0;
  std::uint64_t out_of_range = 0;
  GpsTime first;
  GpsTime last;
};

Result<Summary> run(const Options& options);

}  // namespace gici::ssr_tool
