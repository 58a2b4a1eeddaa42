#include "gici/replay/replay_manifest.hpp"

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

}  // namespace

Result<ReplaySet> parse_replay_manifest(std::string_view text, std::string_view source,
                                        const std::string& dir) {
  ReplaySet set;
  set.dir = dir;
  set.manifest = std::string(source);
  bool format_given = false;
  std::size_t line_no = 0;
  while (!text.empty()) {
    const std::size_t nl = text.find('\n');
    std::string_view line = text.substr(0, nl);
    text.remove_prefix(nl == std::string_view::npos ? text.size() : nl + 1);
    ++line_no;
    const std::string where = fmt::format("{}:{}", source, line_no);
    line = trim(strip_comment(line));
    if (line.empty() || line == "---")
      continue;
    const std::size_t colon = line.find(':');
    if (colon == std::string_view::npos || colon == 0) {
      return make_error(Errc::kInvalidArgument, "{}: expected 'key: value', got '{}'", where,
                        line.substr(0, 80));
    }
    const std::string_view key = trim(line.substr(0, colon));
    const std::string_view value = trim(line.substr(colon + 1));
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
                        "{}: unknown key '{}' (obs, nav, imu, imu_format, imu_tag)", where,
                        key.substr(0, 40));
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
  return set;
}

}  // namespace gici::replay
