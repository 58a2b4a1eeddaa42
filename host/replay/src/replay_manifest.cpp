#include "gici/replay/replay_manifest.hpp"

#include <array>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <system_error>

namespace gici::replay {
namespace {

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t'))
    s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r'))
    s.remove_suffix(1);
  return s;
}

// Strips a trailing comment outside double quotes.
std::string_view strip_comment(std::string_view s) {
  bool quoted = false;
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s[i] == '"')
      quoted = !quoted;
    else if (s[i] == '#' && !quoted && (i == 0 || s[i - 1] == ' ' || s[i - 1] == '\t'))
      return s.substr(0, i);
  }
  return s;
}

Result<std::string> scalar(std::string_view v, std::string_view where) {
  v = trim(v);
  if (v.size() >= 2 && v.front() == '"' && v.back() == '"')
    v = v.substr(1, v.size() - 2);
  else if (!v.empty() && v.front() == '"')
    return make_error(Errc::kInvalidArgument, "{}: unterminated double-quoted value", where);
  if (v.empty())
    return make_error(Errc::kInvalidArgument, "{}: empty value", where);
  return std::string(v);
}

std::string resolve(const std::string& dir, const std::string& path) {
  if (path.empty() || path.front() == '/' || dir.empty())
    return path;
  return (std::filesystem::path(dir) / path).string();
}

struct FaultSpec {
  std::string_view name;
  FaultKind kind;
  std::string_view keys;  // the keys it takes, for messages
};
constexpr std::array<FaultSpec, 12> kFaultSpecs{{
    {"gnss_outage", FaultKind::kGnssOutage, "from, to"},
    {"satellite_bias", FaultKind::kSatelliteBias, "sat, metres, from, to"},
    {"uart_garbage", FaultKind::kUartGarbage, "at, bytes, seed"},
    {"uart_drop", FaultKind::kUartDrop, "at, bytes"},
    {"pps_loss", FaultKind::kPpsLoss, "from, to"},
    {"clock_step", FaultKind::kClockStep, "at, ns"},
    {"imu_stuck_axis", FaultKind::kImuStuckAxis, "die, axis, from, to"},
    {"imu_fifo_overflow", FaultKind::kImuFifoOverflow, "at, pause_s"},
    {"imu_saturation", FaultKind::kImuSaturation, "die, axis, from, to, value"},
    {"camera_drop", FaultKind::kCameraDrop, "from, to, probability, seed"},
    {"late_messages", FaultKind::kLateMessages, "at, duration, min_ms, max_ms, seed"},
    {"position_jump", FaultKind::kPositionJump, "at, east, north, up"},
}};

// Longest hold of the IMU reader (imu_fifo_overflow) and largest saturating
// input (imu_saturation: m/s^2 or deg/s; the sensor's ranges end at 24 g and
// 2000 deg/s).
constexpr double kMaxPauseS = 60.0;
constexpr double kMaxSaturationInput = 1e5;
// Longest delay of an epoch's logs (late_messages).
constexpr double kMaxLateMs = 60'000.0;
// Largest antenna displacement per axis (position_jump), m.
constexpr double kMaxJumpM = 10'000.0;

// Largest number of bytes one uart_garbage / uart_drop item may touch.
constexpr double kMaxFaultBytes = 1 << 20;

Result<double> number(std::string_view v, std::string_view where, std::string_view key) {
  const std::string text(v);
  char* end = nullptr;
  const double x = std::strtod(text.c_str(), &end);
  if (text.empty() || end != text.c_str() + text.size() || !std::isfinite(x))
    return make_error(Errc::kInvalidArgument, "{}: '{}' is not a number: '{}'", where, key,
                      v.substr(0, 40));
  return x;
}

// "[a, b, c]": exactly N numbers.
template <std::size_t N>
Result<std::array<double, N>> numbers(std::string_view v, std::string_view where,
                                      std::string_view key) {
  if (v.size() < 2 || v.front() != '[' || v.back() != ']')
    return make_error(Errc::kInvalidArgument, "{}: '{}' expects a list of {} numbers [..]", where,
                      key, N);
  std::string_view items = v.substr(1, v.size() - 2);
  std::array<double, N> out{};
  std::size_t n = 0;
  while (true) {
    const std::size_t comma = items.find(',');
    const std::string_view item = trim(items.substr(0, comma));
    if (n == N)
      return make_error(Errc::kInvalidArgument, "{}: '{}' has more than {} numbers", where, key, N);
    auto x = number(item, where, key);
    if (!x.ok())
      return x.error();
    out[n++] = *x;
    if (comma == std::string_view::npos)
      break;
    items.remove_prefix(comma + 1);
  }
  if (n != N)
    return make_error(Errc::kInvalidArgument, "{}: '{}' has {} numbers, not {}", where, key, n, N);
  return out;
}

// The installation keys; false when `key` is none of them.
Result<bool> installation_key(std::string_view key, std::string_view value, std::string_view where,
                              ReplayInstallation& inst) {
  const auto once = [&](bool given) -> Status {
    if (given)
      return make_error(Errc::kInvalidArgument, "{}: a second '{}'", where, key);
    return Status::success();
  };
  if (key == "lever_arm" || key == "imu_mounting") {
    auto& slot = key == "lever_arm" ? inst.lever_arm_m : inst.imu_mounting_deg;
    GICI_RETURN_IF_ERROR(once(slot.has_value()));
    auto v = numbers<3>(value, where, key);
    if (!v.ok())
      return v.error();
    slot = *v;
    return true;
  }
  if (key == "rest_thresholds") {
    GICI_RETURN_IF_ERROR(once(inst.rest_thresholds.has_value()));
    auto v = numbers<2>(value, where, key);
    if (!v.ok())
      return v.error();
    if (!((*v)[0] > 0.0) || !((*v)[1] > 0.0))
      return make_error(Errc::kInvalidArgument, "{}: 'rest_thresholds' must be positive", where);
    inst.rest_thresholds = *v;
    return true;
  }
  if (key == "imu_time_offset" || key == "heading_min_speed") {
    auto& slot = key == "imu_time_offset" ? inst.imu_time_offset_s : inst.heading_min_speed_m_s;
    GICI_RETURN_IF_ERROR(once(slot.has_value()));
    auto v = number(value, where, key);
    if (!v.ok())
      return v.error();
    if (key == "imu_time_offset" && std::abs(*v) > 10.0)
      return make_error(Errc::kInvalidArgument, "{}: 'imu_time_offset' {} s is beyond 10 s", where,
                        *v);
    if (key == "heading_min_speed" && !(*v >= 0.1 && *v <= 100.0))
      return make_error(Errc::kInvalidArgument,
                        "{}: 'heading_min_speed' {} m/s is outside 0.1..100", where, *v);
    slot = *v;
    return true;
  }
  if (key == "non_holonomic") {
    GICI_RETURN_IF_ERROR(once(inst.non_holonomic.has_value()));
    if (value != "true" && value != "false")
      return make_error(Errc::kInvalidArgument, "{}: 'non_holonomic' is 'true' or 'false'", where);
    inst.non_holonomic = value == "true";
    return true;
  }
  return false;
}

// Whether `key` is one of the comma-separated `keys`.
bool takes(std::string_view keys, std::string_view key) {
  while (!keys.empty()) {
    const std::size_t comma = keys.find(',');
    if (trim(keys.substr(0, comma)) == key)
      return true;
    keys.remove_prefix(comma == std::string_view::npos ? keys.size() : comma + 1);
  }
  return false;
}

// "- kind: {key: value, ...}" (the text after the dash).
Result<ReplayFault> parse_fault(std::string_view item, std::string_view where) {
  const std::size_t colon = item.find(':');
  if (colon == std::string_view::npos)
    return make_error(Errc::kInvalidArgument, "{}: expected '- kind: {{key: value, ...}}'", where);
  const std::string_view name = trim(item.substr(0, colon));
  std::string_view body = trim(item.substr(colon + 1));
  const FaultSpec* spec = nullptr;
  for (const FaultSpec& f : kFaultSpecs) {
    if (f.name == name)
      spec = &f;
  }
  if (spec == nullptr) {
    return make_error(Errc::kInvalidArgument,
                      "{}: unknown fault '{}' (gnss_outage, satellite_bias, uart_garbage, "
                      "uart_drop, pps_loss, clock_step, imu_stuck_axis, imu_fifo_overflow, "
                      "imu_saturation, camera_drop, late_messages, position_jump)",
                      where, name.substr(0, 40));
  }
  const std::string at = fmt::format("{}: {}", where, spec->name);
  if (body.size() < 2 || body.front() != '{' || body.back() != '}')
    return make_error(Errc::kInvalidArgument, "{}: expected a flow map {{{}}}", at, spec->keys);
  body = body.substr(1, body.size() - 2);
  ReplayFault fault;
  fault.kind = spec->kind;
  bool has_from = false, has_to = false, has_at = false, has_sat = false, has_metres = false,
       has_bytes = false, has_ns = false, has_die = false, has_axis = false, has_pause = false,
       has_value = false, has_duration = false, has_min_ms = false, has_max_ms = false;
  std::array<bool, 3> has_enu{};
  while (!trim(body).empty()) {
    const std::size_t comma = body.find(',');
    const std::string_view pair = body.substr(0, comma);
    body.remove_prefix(comma == std::string_view::npos ? body.size() : comma + 1);
    const std::size_t c = pair.find(':');
    if (c == std::string_view::npos)
      return make_error(Errc::kInvalidArgument, "{}: expected 'key: value', got '{}'", at,
                        trim(pair).substr(0, 40));
    const std::string_view key = trim(pair.substr(0, c));
    const std::string_view value = trim(pair.substr(c + 1));
    if (value.empty())
      return make_error(Errc::kInvalidArgument, "{}: '{}' has no value", at, key);
    if (!takes(spec->keys, key)) {
      return make_error(Errc::kInvalidArgument, "{}: unknown key '{}' ({})", at, key.substr(0, 40),
                        spec->keys);
    }
    if (key == "sat") {
      auto sat = parse_sat_id(value);
      if (!sat.ok())
        return make_error(Errc::kInvalidArgument, "{}: sat '{}' is not a satellite (e.g. G05)", at,
                          value.substr(0, 40));
      fault.sat = *sat;
      has_sat = true;
      continue;
    }
    if (key == "die") {
      if (value != "accel" && value != "gyro")
        return make_error(Errc::kInvalidArgument, "{}: die '{}' is not 'accel' or 'gyro'", at,
                          value.substr(0, 40));
      fault.gyro = value == "gyro";
      has_die = true;
      continue;
    }
    if (key == "axis") {
      if (value != "x" && value != "y" && value != "z")
        return make_error(Errc::kInvalidArgument, "{}: axis '{}' is not x, y or z", at,
                          value.substr(0, 40));
      fault.axis = value[0] - 'x';
      has_axis = true;
      continue;
    }
    auto x = number(value, at, key);
    if (!x.ok())
      return x.error();
    if (key == "from") {
      fault.from_s = *x;
      has_from = true;
    } else if (key == "to") {
      fault.to_s = *x;
      has_to = true;
    } else if (key == "at") {
      fault.from_s = *x;
      has_at = true;
    } else if (key == "metres") {
      fault.metres = *x;
      has_metres = true;
    } else if (key == "bytes") {
      if (*x < 1 || *x > kMaxFaultBytes || std::floor(*x) != *x)
        return make_error(Errc::kInvalidArgument, "{}: bytes {} (a whole number in 1..{})", at, *x,
                          kMaxFaultBytes);
      fault.bytes = static_cast<std::size_t>(*x);
      has_bytes = true;
    } else if (key == "seed") {
      if (*x < 0 || std::floor(*x) != *x || *x > 4e18)
        return make_error(Errc::kInvalidArgument, "{}: seed {} (a whole number >= 0)", at, *x);
      fault.seed = static_cast<std::uint64_t>(*x);
    } else if (key == "probability") {
      if (!(*x > 0.0 && *x <= 1.0))
        return make_error(Errc::kInvalidArgument, "{}: probability {} (above 0, at most 1)", at,
                          *x);
      fault.probability = *x;
    } else if (key == "ns") {
      if (*x == 0 || std::abs(*x) >= 5e8 || std::floor(*x) != *x)
        return make_error(Errc::kInvalidArgument,
                          "{}: ns {} (a whole, non-zero number below half a second)", at, *x);
      fault.step_ns = static_cast<std::int64_t>(*x);
      has_ns = true;
    } else if (key == "pause_s") {
      if (!(*x > 0.0 && *x <= kMaxPauseS))
        return make_error(Errc::kInvalidArgument, "{}: pause_s {} (above 0, at most {} s)", at, *x,
                          kMaxPauseS);
      fault.pause_s = *x;
      has_pause = true;
    } else if (key == "value") {
      if (std::abs(*x) > kMaxSaturationInput)
        return make_error(Errc::kInvalidArgument, "{}: value {} (at most {} in magnitude)", at, *x,
                          kMaxSaturationInput);
      fault.value = *x;
      has_value = true;
    } else if (key == "duration") {
      if (!(*x > 0.0))
        return make_error(Errc::kInvalidArgument, "{}: duration {} s (above 0)", at, *x);
      fault.duration_s = *x;
      has_duration = true;
    } else if (key == "min_ms" || key == "max_ms") {
      if (!(*x >= 0.0 && *x <= kMaxLateMs))
        return make_error(Errc::kInvalidArgument, "{}: {} {} (0..{} ms)", at, key, *x, kMaxLateMs);
      (key == "min_ms" ? fault.min_ms : fault.max_ms) = *x;
      (key == "min_ms" ? has_min_ms : has_max_ms) = true;
    } else if (key == "east" || key == "north" || key == "up") {
      if (std::abs(*x) > kMaxJumpM)
        return make_error(Errc::kInvalidArgument, "{}: {} {} m (at most {} m in magnitude)", at,
                          key, *x, kMaxJumpM);
      const std::size_t k = key == "east" ? 0 : key == "north" ? 1 : 2;
      fault.enu_m[k] = *x;
      has_enu[k] = true;
    }
  }
  const auto missing = [&](bool given, std::string_view key) -> Status {
    if (!given)
      return make_error(Errc::kInvalidArgument, "{}: no '{}' ({})", at, key, spec->keys);
    return Status::success();
  };
  const bool windowed = takes(spec->keys, "from");
  if (windowed) {
    GICI_RETURN_IF_ERROR(missing(has_from, "from"));
    GICI_RETURN_IF_ERROR(missing(has_to, "to"));
    if (fault.from_s < 0 || !(fault.to_s > fault.from_s))
      return make_error(Errc::kInvalidArgument,
                        "{}: window [{}, {}) s (from >= 0 and to after from)", at, fault.from_s,
                        fault.to_s);
  } else {
    GICI_RETURN_IF_ERROR(missing(has_at, "at"));
    if (fault.from_s < 0)
      return make_error(Errc::kInvalidArgument, "{}: at {} s is before the recording", at,
                        fault.from_s);
    fault.to_s = fault.from_s;
  }
  if (fault.kind == FaultKind::kSatelliteBias) {
    GICI_RETURN_IF_ERROR(missing(has_sat, "sat"));
    GICI_RETURN_IF_ERROR(missing(has_metres, "metres"));
  }
  if (fault.kind == FaultKind::kUartGarbage || fault.kind == FaultKind::kUartDrop)
    GICI_RETURN_IF_ERROR(missing(has_bytes, "bytes"));
  if (fault.kind == FaultKind::kClockStep)
    GICI_RETURN_IF_ERROR(missing(has_ns, "ns"));
  if (fault.kind == FaultKind::kImuStuckAxis || fault.kind == FaultKind::kImuSaturation) {
    GICI_RETURN_IF_ERROR(missing(has_die, "die"));
    GICI_RETURN_IF_ERROR(missing(has_axis, "axis"));
  }
  if (fault.kind == FaultKind::kImuSaturation)
    GICI_RETURN_IF_ERROR(missing(has_value, "value"));
  if (fault.kind == FaultKind::kImuFifoOverflow)
    GICI_RETURN_IF_ERROR(missing(has_pause, "pause_s"));
  if (fault.kind == FaultKind::kLateMessages) {
    GICI_RETURN_IF_ERROR(missing(has_duration, "duration"));
    GICI_RETURN_IF_ERROR(missing(has_min_ms, "min_ms"));
    GICI_RETURN_IF_ERROR(missing(has_max_ms, "max_ms"));
    if (fault.max_ms < fault.min_ms)
      return make_error(Errc::kInvalidArgument, "{}: max_ms {} is below min_ms {}", at,
                        fault.max_ms, fault.min_ms);
    fault.to_s = fault.from_s + fault.duration_s;
  }
  if (fault.kind == FaultKind::kPositionJump) {
    GICI_RETURN_IF_ERROR(missing(has_enu[0], "east"));
    GICI_RETURN_IF_ERROR(missing(has_enu[1], "north"));
    GICI_RETURN_IF_ERROR(missing(has_enu[2], "up"));
  }
  return fault;
}

}  // namespace

std::string_view to_string(FaultKind kind) noexcept {
  for (const FaultSpec& f : kFaultSpecs) {
    if (f.kind == kind)
      return f.name;
  }
  return "?";
}

Result<ReplaySet> parse_replay_manifest(std::string_view text, std::string_view source,
                                        const std::string& dir) {
  ReplaySet set;
  set.dir = dir;
  set.manifest = std::string(source);
  bool format_given = false;
  bool in_faults = false;
  bool faults_seen = false;
  std::size_t line_no = 0;
  while (!text.empty()) {
    const std::size_t nl = text.find('\n');
    std::string_view line = text.substr(0, nl);
    text.remove_prefix(nl == std::string_view::npos ? text.size() : nl + 1);
    ++line_no;
    const std::string where = fmt::format("{}:{}", source, line_no);
    line = strip_comment(line);
    const bool indented = !line.empty() && (line.front() == ' ' || line.front() == '\t');
    line = trim(line);
    if (line.empty() || line == "---")
      continue;
    if (in_faults && indented) {
      if (line.front() != '-')
        return make_error(Errc::kInvalidArgument, "{}: a fault item starts with '- '", where);
      auto fault = parse_fault(trim(line.substr(1)), where);
      if (!fault.ok())
        return fault.error();
      fault->line = line_no;
      set.faults.push_back(*fault);
      continue;
    }
    in_faults = false;
    const std::size_t colon = line.find(':');
    if (colon == std::string_view::npos || colon == 0) {
      return make_error(Errc::kInvalidArgument, "{}: expected 'key: value', got '{}'", where,
                        line.substr(0, 80));
    }
    const std::string_view key = trim(line.substr(0, colon));
    const std::string_view value = trim(line.substr(colon + 1));
    if (key == "faults" && value.empty()) {
      if (faults_seen)
        return make_error(Errc::kInvalidArgument, "{}: a second 'faults' list", where);
      faults_seen = in_faults = true;
      continue;
    }
    if (value.empty())
      return make_error(Errc::kInvalidArgument, "{}: '{}' has no value", where, key);
    if (key == "nav") {
      if (value.front() == '[') {
        if (value.back() != ']')
          return make_error(Errc::kInvalidArgument, "{}: nav list without a closing ']'", where);
        std::string_view items = value.substr(1, value.size() - 2);
        while (!trim(items).empty()) {
          const std::size_t comma = items.find(',');
          auto item = scalar(items.substr(0, comma), where);
          if (!item.ok())
            return item.error();
          set.nav.push_back(resolve(dir, *item));
          if (comma == std::string_view::npos)
            break;
          items.remove_prefix(comma + 1);
        }
      } else {
        auto item = scalar(value, where);
        if (!item.ok())
          return item.error();
        set.nav.push_back(resolve(dir, *item));
      }
      continue;
    }
    auto installation = installation_key(key, value, where, set.installation);
    if (!installation.ok())
      return installation.error();
    if (*installation)
      continue;
    auto v = scalar(value, where);
    if (!v.ok())
      return v.error();
    if (key == "obs") {
      if (!set.obs.empty())
        return make_error(Errc::kInvalidArgument, "{}: a second 'obs' (one rover file)", where);
      set.obs = resolve(dir, *v);
    } else if (key == "imu") {
      if (!set.imu.empty())
        return make_error(Errc::kInvalidArgument, "{}: a second 'imu'", where);
      set.imu = resolve(dir, *v);
    } else if (key == "imu_tag") {
      set.imu_tag = resolve(dir, *v);
    } else if (key == "camera") {
      if (!set.camera.empty())
        return make_error(Errc::kInvalidArgument, "{}: a second 'camera'", where);
      set.camera = resolve(dir, *v);
    } else if (key == "camera_exposure_ms") {
      auto x = number(*v, where, key);
      if (!x.ok())
        return x.error();
      if (!(*x >= 0.1 && *x <= 30.0))
        return make_error(Errc::kInvalidArgument, "{}: 'camera_exposure_ms' {} is outside 0.1..30",
                          where, *x);
      set.camera_exposure_ms = *x;
    } else if (key == "camera_seed") {
      auto x = number(*v, where, key);
      if (!x.ok())
        return x.error();
      if (*x < 0 || std::floor(*x) != *x || *x > 4e18)
        return make_error(Errc::kInvalidArgument, "{}: camera_seed {} (a whole number >= 0)", where,
                          *x);
      set.camera_seed = static_cast<std::uint64_t>(*x);
    } else if (key == "imu_format") {
      if (*v == "gici") {
        set.imu_format = ImuLogFormat::kGici;
      } else if (*v == "gins") {
        set.imu_format = ImuLogFormat::kGins;
      } else {
        return make_error(Errc::kInvalidArgument, "{}: imu_format '{}' is not 'gici' or 'gins'",
                          where, *v);
      }
      format_given = true;
    } else {
      return make_error(Errc::kInvalidArgument,
                        "{}: unknown key '{}' (obs, nav, imu, imu_format, imu_tag, lever_arm, "
                        "imu_mounting, imu_time_offset, non_holonomic, heading_min_speed, "
                        "rest_thresholds, camera, camera_exposure_ms, camera_seed, faults)",
                        where, key.substr(0, 40));
    }
  }
  if (set.obs.empty())
    return make_error(Errc::kInvalidArgument, "{}: no 'obs' file named", source);
  if (set.nav.empty())
    return make_error(Errc::kInvalidArgument, "{}: no 'nav' file named", source);
  if (set.imu.empty()) {
    if (format_given || !set.imu_tag.empty())
      return make_error(Errc::kInvalidArgument, "{}: imu_format/imu_tag without 'imu'", source);
    set.imu_format = ImuLogFormat::kNone;
  } else {
    if (!format_given)
      set.imu_format = ImuLogFormat::kGici;
    if (set.imu_format == ImuLogFormat::kGins && set.imu_tag.empty())
      set.imu_tag = set.imu + ".tag";
    if (set.imu_format == ImuLogFormat::kGici && !set.imu_tag.empty())
      return make_error(Errc::kInvalidArgument,
                        "{}: imu_tag is for imu_format gins (the gici CSV is GPS-stamped)", source);
  }
  return set;
}

Result<ReplaySet> read_replay_dir(const std::string& dir) {
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec))
    return make_error(Errc::kNotFound, "{}: not a folder", dir);
  const std::string manifest = resolve(dir, std::string(kReplayManifestName));
  ReplaySet set;
  if (std::filesystem::exists(manifest, ec)) {
    const auto size = std::filesystem::file_size(manifest, ec);
    if (ec)
      return make_error(Errc::kIo, "{}: {}", manifest, ec.message());
    if (size > kMaxManifestBytes) {
      return make_error(Errc::kInvalidArgument, "{}: {} bytes, more than a manifest's {}", manifest,
                        size, kMaxManifestBytes);
    }
    std::ifstream in(manifest, std::ios::binary);
    if (!in)
      return make_error(Errc::kIo, "{}: cannot open", manifest);
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    auto parsed = parse_replay_manifest(text, manifest, dir);
    if (!parsed.ok())
      return parsed.error();
    set = std::move(*parsed);
  } else {
    set.dir = dir;
    set.obs = resolve(dir, "rover.obs");
    set.nav.push_back(resolve(dir, "nav.rnx"));
    const std::string imu = resolve(dir, "imu.csv");
    if (std::filesystem::exists(imu, ec)) {
      set.imu = imu;
      set.imu_format = ImuLogFormat::kGici;
    }
    const std::string camera = resolve(dir, "camera.csv");
    if (std::filesystem::exists(camera, ec))
      set.camera = camera;
  }
  const auto check = [&](const std::string& path, std::string_view what) -> Status {
    if (!std::filesystem::exists(path, ec)) {
      return make_error(Errc::kNotFound, "{}: {} file {} not found", dir, what, path);
    }
    return Status::success();
  };
  GICI_RETURN_IF_ERROR(check(set.obs, "observation"));
  for (const std::string& n : set.nav)
    GICI_RETURN_IF_ERROR(check(n, "navigation"));
  if (!set.imu.empty())
    GICI_RETURN_IF_ERROR(check(set.imu, "IMU"));
  if (!set.imu_tag.empty())
    GICI_RETURN_IF_ERROR(check(set.imu_tag, "IMU time-tag"));
  if (!set.camera.empty())
    GICI_RETURN_IF_ERROR(check(set.camera, "camera"));
  return set;
}

}  // namespace gici::replay
