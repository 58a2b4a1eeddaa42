#include "gici/scenario/camera_files.hpp"

#include <array>
#include <charconv>
#include <cmath>
#include <fstream>
#include <iterator>
#include <unordered_set>

#include <fmt/format.h>

namespace gici::scenario {
namespace {

constexpr long kMaxGpsWeek = 9999;
constexpr double kMaxEcefM = 1e8;  // well beyond any orbit
constexpr double kMaxPixel = 1e5;  // far outside any sensor
constexpr double kMaxNormalised = 1e3;

template <typename T>
bool parse_number(std::string_view s, T& out) {
  if (s.empty())
    return false;
  const char* begin = s.data();
  if constexpr (std::is_floating_point_v<T>) {
    if (*begin == '+')
      return false;
  }
  const auto [end, ec] = std::from_chars(begin, s.data() + s.size(), out);
  if (ec != std::errc() || end != s.data() + s.size())
    return false;
  if constexpr (std::is_floating_point_v<T>)
    return std::isfinite(out);
  return true;
}

// Splits `line` at commas into exactly N fields.
template <std::size_t N>
bool split(std::string_view line, std::array<std::string_view, N>& fields) {
  std::size_t n = 0;
  std::size_t start = 0;
  for (;;) {
    const std::size_t comma = line.find(',', start);
    if (n == N)
      return false;
    fields[n++] = line.substr(start, comma == std::string_view::npos ? line.npos : comma - start);
    if (comma == std::string_view::npos)
      break;
    start = comma + 1;
  }
  return n == N;
}

Result<std::string> slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in)
    return make_error(Errc::kIo, "{}: cannot open", path);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

// Calls on_row(line_no, line) for each line after the header; comments and
// empty lines are skipped.
template <typename OnRow>
Status for_each_row(std::string_view text, std::string_view source, std::string_view header,
                    OnRow on_row) {
  std::size_t line_no = 0;
  bool seen_header = false;
  std::size_t pos = 0;
  while (pos < text.size()) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string_view::npos)
      end = text.size();
    std::string_view line = text.substr(pos, end - pos);
    pos = end + 1;
    ++line_no;
    if (!line.empty() && line.back() == '\r')
      line.remove_suffix(1);
    if (line.empty() || line.front() == '#')
      continue;
    if (!seen_header) {
      if (line != header)
        return make_error(Errc::kParse, "{}:{}: expected the header '{}'", source, line_no, header);
      seen_header = true;
      continue;
    }
    GICI_RETURN_IF_ERROR(on_row(line_no, line));
  }
  if (!seen_header)
    return make_error(Errc::kParse, "{}: no '{}' header", source, header);
  return Status::success();
}

std::string_view excerpt(std::string_view line) {
  return line.substr(0, 60);
}

}  // namespace

std::string format_landmark_line(const Landmark& l) {
  // Shortest text that reads back to the same double: the field exactly.
  return fmt::format("{},{},{},{}\n", l.id, l.p_ecef_m.x(), l.p_ecef_m.y(), l.p_ecef_m.z());
}

std::string format_feature_line(const FeatureObservation& f) {
  return fmt::format("{},{:.9f},{},{},{:.6f},{:.6f},{:.9f},{:.9f}\n", f.stamp.week(),
                     f.stamp.tow_s(), f.frame, f.id, f.pixel.x(), f.pixel.y(), f.xy.x(), f.xy.y());
}

Result<std::vector<Landmark>> parse_landmarks_csv(std::string_view text, std::string_view source) {
  std::vector<Landmark> out;
  std::unordered_set<std::uint32_t> ids;
  const Status s =
      for_each_row(text, source, kLandmarksHeader, [&](std::size_t line_no, std::string_view line) {
        std::array<std::string_view, 4> f;
        if (!split(line, f))
          return Status(make_error(Errc::kParse, "{}:{}: not 4 fields ({}): '{}'", source, line_no,
                                   kLandmarksHeader, excerpt(line)));
        Landmark l;
        bool ok = parse_number(f[0], l.id);
        for (int i = 0; i < 3 && ok; ++i)
          ok = parse_number(f[static_cast<std::size_t>(i) + 1], l.p_ecef_m[i]) &&
               std::abs(l.p_ecef_m[i]) <= kMaxEcefM;
        if (!ok)
          return Status(make_error(Errc::kParse,
                                   "{}:{}: an id or an ECEF coordinate that is not a number "
                                   "(or beyond 1e8 m): '{}'",
                                   source, line_no, excerpt(line)));
        if (!ids.insert(l.id).second)
          return Status(
              make_error(Errc::kParse, "{}:{}: landmark id {} repeated", source, line_no, l.id));
        out.push_back(l);
        return Status::success();
      });
  if (!s.ok())
    return s.error();
  return out;
}

Result<std::vector<Landmark>> read_landmarks_csv(const std::string& path) {
  auto text = slurp(path);
  if (!text.ok())
    return text.error();
  return parse_landmarks_csv(*text, path);
}

Result<std::vector<FeatureObservation>> parse_features_csv(std::string_view text,
                                                           std::string_view source) {
  std::vector<FeatureObservation> out;
  const Status s =
      for_each_row(text, source, kFeaturesHeader, [&](std::size_t line_no, std::string_view line) {
        std::array<std::string_view, 8> f;
        if (!split(line, f))
          return Status(make_error(Errc::kParse, "{}:{}: not 8 fields ({}): '{}'", source, line_no,
                                   kFeaturesHeader, excerpt(line)));
        long week = 0;
        double tow = 0.0;
        if (!parse_number(f[0], week) || week < 0 || week > kMaxGpsWeek ||
            !parse_number(f[1], tow) || !(tow >= 0.0 && tow < 604800.0))
          return Status(make_error(Errc::kParse,
                                   "{}:{}: not a GPS week (0..{}) and seconds of week: '{}'",
                                   source, line_no, kMaxGpsWeek, excerpt(line)));
        FeatureObservation o;
        o.stamp = GpsTime::from_week_tow(static_cast<int>(week), tow);
        if (!parse_number(f[2], o.frame) || !parse_number(f[3], o.id))
          return Status(make_error(Errc::kParse, "{}:{}: frame or id not an unsigned integer: '{}'",
                                   source, line_no, excerpt(line)));
        bool ok = true;
        for (int i = 0; i < 2 && ok; ++i)
          ok = parse_number(f[4 + static_cast<std::size_t>(i)], o.pixel[i]) &&
               std::abs(o.pixel[i]) <= kMaxPixel &&
               parse_number(f[6 + static_cast<std::size_t>(i)], o.xy[i]) &&
               std::abs(o.xy[i]) <= kMaxNormalised;
        if (!ok)
          return Status(make_error(Errc::kParse,
                                   "{}:{}: a pixel (|u|, |v| <= 1e5) or normalised coordinate "
                                   "(|x|, |y| <= 1e3) that is not a number: '{}'",
                                   source, line_no, excerpt(line)));
        if (!out.empty()) {
          const FeatureObservation& prev = out.back();
          if (o.frame < prev.frame || (o.frame == prev.frame && o.stamp != prev.stamp) ||
              (o.frame > prev.frame && !(o.stamp > prev.stamp)))
            return Status(make_error(Errc::kParse,
                                     "{}:{}: frame {} at {:.9f} s does not follow frame {} at "
                                     "{:.9f} s (frames and stamps increase together)",
                                     source, line_no, o.frame, tow, prev.frame,
                                     prev.stamp.tow_s()));
        }
        out.push_back(o);
        return Status::success();
      });
  if (!s.ok())
    return s.error();
  return out;
}

Result<std::vector<FeatureObservation>> read_features_csv(const std::string& path) {
  auto text = slurp(path);
  if (!text.ok())
    return text.error();
  return parse_features_csv(*text, path);
}

}  // namespace gici::scenario
