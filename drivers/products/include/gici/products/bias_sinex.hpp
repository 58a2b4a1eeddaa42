// Bias-SINEX 1.00 files (CODE/IGS "SINEX Format for GNSS Biases"), plain or
// gzip, into a core SignalBiasSet.
//
//   auto bia = products::read_bias_sinex_file("CAS0MGXRAP_20201770000_01D_01D_DCB.BSX.gz");
//   const gici::SignalBias* b = bia->biases.satellite_dsb(sat, c1c, c1w, t);
//
// Read: the header line ("%=BIA"), BIAS/DESCRIPTION TIME_SYSTEM (G, UTC, TAI;
// default G), BIAS/SOLUTION records: BIAS (DSB, ISB, OSB), SVN, PRN (a
// satellite "G01" or, for receiver biases, a system letter), STATION, OBS1,
// OBS2, BIAS_START, BIAS_END, UNIT (ns or cyc), ESTIMATED_VALUE, STD_DEV.
// Time tags "YYYY:DDD:SSSSS" (and the 2-digit year of drafts). An empty
// BIAS_END makes the entry valid until the next one of the same signal (the
// piece-wise linear interpolation the format allows for such time stamps is
// not done). The slope columns and the other blocks are skipped.
//
// Errors name the file and the line: "FILE:LINE: reason".
//
// Write (write_bias_sinex): a Bias-SINEX 1.00 file of the set's entries in
// their order, time system G (GPST), the header line with the agency, the
// file time and the entries' first start / last end, a BIAS/DESCRIPTION with
// the time system and the bias mode (ABSOLUTE when it has OSBs, RELATIVE
// otherwise), and one BIAS/SOLUTION record per entry (values %.14E, standard
// deviations %.5E). Every entry must have a start and, for satellites, a SatId.
// Read back, the set is the same (times to the second, values to 15 digits).
#pragma once

#include <string>

#include "gici/core/signal_biases.hpp"
#include "gici/products/time_system.hpp"
#include "gici/rinex/text_source.hpp"

namespace gici::products {

struct BiasSinexFile {
  double version = 0.0;
  std::string agency;
  ProductTimeSystem time_system = ProductTimeSystem::kGps;
  SignalBiasSet biases;  // finalized
  int dsb = 0, isb = 0, osb = 0;
  int unsupported_records = 0;  // satellites/signals the core tables do not hold
};

Result<BiasSinexFile> read_bias_sinex(rinex::LineSource& source);
Result<BiasSinexFile> read_bias_sinex_file(const std::string& path);

// The file as text; kInvalidArgument for an entry the format cannot hold
// (a time before 1980 or after 2099, a station name over 9 characters).
Result<std::string> format_bias_sinex(const SignalBiasSet& biases, const std::string& agency,
                                      GpsTime created);
// kIo naming the path when it cannot be written.
Status write_bias_sinex_file(const std::string& path, const SignalBiasSet& biases,
                             const std::string& agency, GpsTime created);

}  // namespace gici::products
