// gici-fw recording folder manifest (replay.yaml, host/replay
// replay_manifest.hpp) on arbitrary bytes: it parses or gives an error naming
// the manifest; a parsed manifest names an observation and a navigation file,
// every path under the folder unless absolute, and a gins IMU always has a tag.
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "gici/replay/replay_manifest.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  auto set = gici::replay::parse_replay_manifest(text, "replay.yaml", "/rec");
  if (!set.ok()) {
    if (set.error().message().find("replay.yaml") == std::string_view::npos)
      std::abort();
    return 0;
  }
  const auto under = [](const std::string& p) {
    return !p.empty() && (p.rfind("/rec/", 0) == 0 || p.front() == '/');
  };
  if (!under(set->obs) || set->nav.empty())
    std::abort();
  for (const std::string& n : set->nav) {
    if (!under(n))
      std::abort();
  }
  if (set->imu.empty() != (set->imu_format == gici::replay::ImuLogFormat::kNone))
    std::abort();
  if (set->imu_format == gici::replay::ImuLogFormat::kGins && set->imu_tag.empty())
    std::abort();
  return 0;
}
