// The recording folder of a hardware-in-loop replay (gici-fw --replay DIR).
//
// Layout: the scenario simulator's output folder works as it is —
//   DIR/rover.obs   RINEX observations (required)
//   DIR/nav.rnx     RINEX navigation (required)
//   DIR/imu.csv     gici IMU CSV (optional)
// or a manifest DIR/replay.yaml names the files (paths relative to DIR, or
// absolute), one "key: value" per line, '#' comments:
//   obs: SEPT265G.21O
//   nav: [SEPT2650.21P]          # a flow list or one file; the key may repeat
//   imu: imu_1934.csv            # optional
//   imu_format: gins             # gici (default) | gins
//   imu_tag: imu_1934.csv.tag    # gins only (default: IMU path + ".tag")
// Values may be double-quoted. Errors name "replay.yaml:line" and the reason
// (unknown key, missing value, a second obs, an unknown imu_format, a line
// that is not "key: value", a missing required key).
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "gici/core/result.hpp"

namespace gici::replay {

enum class ImuLogFormat : std::uint8_t { kNone, kGici, kGins };

struct ReplaySet {
  std::string dir;
  std::string manifest;  // "" when the default layout was used
  std::string obs;
  std::vector<std::string> nav;
  std::string imu;  // "" = no IMU
  ImuLogFormat imu_format = ImuLogFormat::kNone;
  std::string imu_tag;
};

inline constexpr std::string_view kReplayManifestName = "replay.yaml";
inline constexpr std::size_t kMaxManifestBytes = 64 * 1024;

// Reads DIR/replay.yaml when present, else the default layout; checks that
// every named file exists.
Result<ReplaySet> read_replay_dir(const std::string& dir);

// The manifest text alone (no file checks); `source` names it in errors.
Result<ReplaySet> parse_replay_manifest(std::string_view text, std::string_view source,
                                        const std::string& dir);

}  // namespace gici::replay
