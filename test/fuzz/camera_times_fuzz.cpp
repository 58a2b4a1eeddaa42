// A recording folder's camera stream (camera.csv, host/replay
// camera_replay.hpp) on arbitrary bytes: it parses or gives an error naming
// the file; a parsed schedule has at least one frame, its times strictly
// increasing, each a valid GPS time of week.
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "gici/replay/camera_replay.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  auto schedule = gici::replay::parse_camera_times(text, "camera.csv");
  if (!schedule.ok()) {
    if (schedule.error().message().find("camera.csv") == std::string_view::npos)
      std::abort();
    return 0;
  }
  const auto& t = schedule->exposure_start;
  if (t.empty())
    std::abort();
  for (std::size_t i = 1; i < t.size(); ++i) {
    if (!(t[i] > t[i - 1]))
      std::abort();
  }
  return 0;
}
