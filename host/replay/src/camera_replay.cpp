#include "gici/replay/camera_replay.hpp"

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string_view>

namespace gici::replay {
namespace {
constexpr long kMaxGpsWeek = 9999;
}  // namespace

Result<CameraSchedule> load_camera_times(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in)
    return make_error(Errc::kIo, "{}: cannot open", path);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  return parse_camera_times(text, path);
}

Result<CameraSchedule> parse_camera_times(std::string_view text, const std::string& path) {
  CameraSchedule out;
  out.source = path;
  std::istringstream in{std::string(text)};
  std::string line;
  std::size_t line_no = 0;
  bool header = false;
  while (std::getline(in, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r')
      line.pop_back();
    if (line.empty() || line.front() == '#')
      continue;
    if (!header) {
      if (line != "gps_week,gps_tow_s")
        return make_error(Errc::kInvalidArgument, "{}:{}: expected the header 'gps_week,gps_tow_s'",
                          path, line_no);
      header = true;
      continue;
    }
    const std::size_t comma = line.find(',');
    char* end = nullptr;
    const long week = std::strtol(line.c_str(), &end, 10);
    bool ok = comma != std::string::npos && end == line.c_str() + comma && week >= 0;
    // Continuous GPS weeks (week 0: 1980-01-06); 9999 is the year 2171.
    if (ok && week > kMaxGpsWeek)
      return make_error(Errc::kInvalidArgument, "{}:{}: GPS week {} outside 0..{}", path, line_no,
                        week, kMaxGpsWeek);
    double tow = 0.0;
    if (ok) {
      const char* tow_text = line.c_str() + comma + 1;
      tow = std::strtod(tow_text, &end);
      ok = end != tow_text && *end == '\0' && std::isfinite(tow) && tow >= 0.0 && tow < 604800.0;
    }
    if (!ok)
      return make_error(Errc::kInvalidArgument, "{}:{}: not 'gps_week,gps_tow_s': '{}'", path,
                        line_no, std::string_view(line).substr(0, 60));
    const GpsTime t = GpsTime::from_week_tow(static_cast<int>(week), tow);
    if (!out.exposure_start.empty() && !(t > out.exposure_start.back()))
      return make_error(Errc::kInvalidArgument, "{}:{}: frame time not after the previous one",
                        path, line_no);
    out.exposure_start.push_back(t);
  }
  if (!header)
    return make_error(Errc::kInvalidArgument, "{}: no 'gps_week,gps_tow_s' header", path);
  if (out.exposure_start.empty())
    return make_error(Errc::kInvalidArgument, "{}: no frames", path);
  return out;
}

void mark_lost_frames(const CameraSchedule& schedule, GpsTime zero, double from_s, double to_s,
                      double probability, std::uint64_t seed, std::vector<bool>& lost) {
  lost.resize(schedule.exposure_start.size(), false);
  std::uint64_t state = seed;
  const auto next_uniform = [&state] {  // splitmix64
    std::uint64_t z = (state += 0x9E3779B97F4A7C15ULL);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    z ^= z >> 31;
    return static_cast<double>(z >> 11) * 0x1.0p-53;
  };
  for (std::size_t k = 0; k < schedule.exposure_start.size(); ++k) {
    const double t = (schedule.exposure_start[k] - zero).to_seconds();
    if (t < from_s || t >= to_s)
      continue;
    if (probability >= 1.0 || next_uniform() < probability)
      lost[k] = true;
  }
}

}  // namespace gici::replay
