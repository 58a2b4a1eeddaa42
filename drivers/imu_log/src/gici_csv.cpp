#include "gici/imu_log/gici_csv.hpp"

#include <array>
#include <charconv>
#include <cmath>
#include <fstream>
#include <iterator>

#include <fmt/format.h>

namespace gici::imu_log {
namespace {

constexpr double kMaxAccel_m_s2 = 2000.0;
constexpr double kMaxGyro_rad_s = 100.0;
constexpr std::size_t kFields = 8;

bool parse_number(std::string_view field, double* out) {
  while (!field.empty() && (field.front() == ' ' || field.front() == '\t'))
    field.remove_prefix(1);
  while (!field.empty() && (field.back() == ' ' || field.back() == '\t'))
    field.remove_suffix(1);
  if (!field.empty() && field.front() == '+')
    field.remove_prefix(1);
  if (field.empty())
    return false;
  const char* end = field.data() + field.size();
  const auto [ptr, ec] = std::from_chars(field.data(), end, *out);
  return ec == std::errc() && ptr == end && std::isfinite(*out);
}

}  // namespace

Result<GiciImuCsv> parse_gici_imu_csv(std::string_view text, std::string_view source) {
  GiciImuCsv out;
  out.samples.reserve(text.size() / 80 + 1);
  std::size_t pos = 0;
  std::uint64_t line_no = 0;
  bool seen_data = false;
  while (pos < text.size()) {
    std::size_t eol = text.find('\n', pos);
    if (eol == std::string_view::npos)
      eol = text.size();
    std::string_view line = text.substr(pos, eol - pos);
    pos = eol + 1;
    ++line_no;
    if (!line.empty() && line.back() == '\r')
      line.remove_suffix(1);
    const auto fail = [&](std::string_view why) {
      return make_error(Errc::kParse, "{}:{}: {}", source, line_no, why);
    };
    if (line.empty())
      continue;
    if (line.front() == '#') {
      out.comments.emplace_back(line.substr(1));
      continue;
    }
    if (!seen_data && line.substr(0, 8) == "gps_week") {
      seen_data = true;
      continue;
    }
    seen_data = true;
    std::array<std::string_view, kFields> fields;
    std::size_t n = 0;
    std::size_t start = 0;
    while (true) {
      const std::size_t comma = line.find(',', start);
      if (n == kFields)
        return fail(
            fmt::format("more than {} fields (gps_week,gps_tow_s,ax,ay,az,gx,gy,gz)", kFields));
      fields[n++] = line.substr(
          start, comma == std::string_view::npos ? std::string_view::npos : comma - start);
      if (comma == std::string_view::npos)
        break;
      start = comma + 1;
    }
    if (n != kFields)
      return fail(
          fmt::format("{} fields, expected {} (gps_week,gps_tow_s,ax,ay,az,gx,gy,gz)", n, kFields));
    std::array<double, kFields> v{};
    for (std::size_t i = 0; i < kFields; ++i)
      if (!parse_number(fields[i], &v[i]))
        return fail(fmt::format("field {} is not a finite number", i + 1));
    if (!(v[0] >= 0.0 && v[0] <= 9999.0) || v[0] != std::floor(v[0]))
      return fail("GPS week must be a whole number in 0..9999");
    if (!(v[1] >= 0.0 && v[1] < 604800.0))
      return fail("GPS seconds of week outside [0, 604800)");
    GiciImuRecord r;
    r.time = GpsTime::from_week_tow(static_cast<std::int32_t>(v[0]), v[1]);
    for (std::size_t i = 0; i < 3; ++i) {
      r.accel_m_s2[i] = v[2 + i];
      r.gyro_rad_s[i] = v[5 + i];
      if (std::abs(r.accel_m_s2[i]) > kMaxAccel_m_s2)
        return fail(fmt::format("specific force beyond +-{} m/s^2", kMaxAccel_m_s2));
      if (std::abs(r.gyro_rad_s[i]) > kMaxGyro_rad_s)
        return fail(fmt::format("angular rate beyond +-{} rad/s", kMaxGyro_rad_s));
    }
    if (!out.samples.empty() && r.time <= out.samples.back().time)
      return fail("time does not increase");
    out.samples.push_back(r);
  }
  if (out.samples.empty())
    return make_error(Errc::kParse, "{}: no samples", source);
  return out;
}

Result<GiciImuCsv> read_gici_imu_csv(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in)
    return make_error(Errc::kNotFound, "{}: cannot open", path);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  return parse_gici_imu_csv(text, path);
}

}  // namespace gici::imu_log
