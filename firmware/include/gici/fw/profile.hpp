// gici-fw --profile: the run's figures as one JSON document, written after
// the run (never on a real-time thread): the export latency histogram, the
// GNSS/INS solve times against their budget, ring capacities with high-water
// marks and overflows, CPU time per thread and every drop counter by cause.
// docs/tools.md ("gici-fw --profile and profile-report") lists the keys.
#pragma once

#include <string>

#include "gici/core/result.hpp"
#include "gici/fw/firmware.hpp"

namespace gici::fw {

std::string format_profile_json(const FirmwareReport& report);

// Writes format_profile_json(report) to `path`; the error names the file.
Status write_profile_json(const FirmwareReport& report, const std::string& path);

}  // namespace gici::fw
