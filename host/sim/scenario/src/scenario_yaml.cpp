// scenario.yaml: writing every parameter, and reading a scenario description.
#include <yaml-cpp/yaml.h>

#include <fstream>
#include <iterator>
#include <set>

#include <fmt/format.h>

#include "gici/core/constants.hpp"
#include "gici/scenario/scenario.hpp"

namespace gici::scenario {
namespace {

std::string vec3(const Eigen::Vector3d& v) {
  return fmt::format("[{}, {}, {}]", v.x(), v.y(), v.z());
}

std::string time_text(GpsTime t) {
  const CivilTime c = t.to_civil();
  return fmt::format("{:04d}-{:02d}-{:02d} {:02d}:{:02d}:{:012.9f}", c.year, c.month, c.day, c.hour,
                     c.minute, static_cast<double>(c.second_ns) * 1e-9);
}

std::string segment_text(const Segment& s) {
  switch (s.kind) {
    case SegmentKind::kStop:
      return fmt::format("{{kind: stop, duration_s: {}}}", s.duration_s);
    case SegmentKind::kAccelerate:
      return fmt::format("{{kind: accelerate, speed_m_s: {}}}", s.speed_m_s);
    case SegmentKind::kCruise:
      return s.distance_m > 0.0 ? fmt::format("{{kind: cruise, distance_m: {}}}", s.distance_m)
                                : fmt::format("{{kind: cruise, duration_s: {}}}", s.duration_s);
    case SegmentKind::kTurn:
      return fmt::format("{{kind: turn, angle_deg: {}, radius_m: {}}}", s.angle_deg, s.radius_m);
    case SegmentKind::kDecelerate:
      return "{kind: decelerate}";
  }
  return "{}";
}

std::string clock_text(const ClockConfig& c) {
  return fmt::format("{{initial_bias_s: {}, initial_drift_s_s: {}, h0: {}, h_minus2: {}}}",
                     c.initial_bias_s, c.initial_drift_s_s, c.h0, c.h_minus2);
}

// --- reading -------------------------------------------------------------
struct Reader {
  std::string source;
  Status error = Status::success();

  bool fail(const YAML::Node& node, std::string_view what) {
    if (error.ok()) {
      const auto mark = node.Mark();
      error = make_error(Errc::kParse, "{}:{}: {}", source, mark.line + 1, what);
    }
    return false;
  }
  bool keys(const YAML::Node& map, std::string_view where, std::set<std::string> allowed) {
    if (!map.IsMap())
      return fail(map, fmt::format("{} must be a map", where));
    for (const auto& kv : map) {
      const std::string key = kv.first.as<std::string>();
      if (allowed.count(key) == 0)
        return fail(kv.first, fmt::format("unknown key '{}' in {}", key, where));
    }
    return true;
  }
  template <typename T>
  bool get(const YAML::Node& map, const char* key, T& out) {
    const YAML::Node n = map[key];
    if (!n)
      return true;
    try {
      out = n.as<T>();
    } catch (const YAML::Exception&) {
      return fail(n, fmt::format("'{}' has a wrong value", key));
    }
    if constexpr (std::is_floating_point_v<T>) {
      if (!std::isfinite(out))
        return fail(n, fmt::format("'{}' is not finite", key));
    }
    return true;
  }
  bool get_vec3(const YAML::Node& map, const char* key, Eigen::Vector3d& out) {
    const YAML::Node n = map[key];
    if (!n)
      return true;
    if (!n.IsSequence() || n.size() != 3)
      return fail(n, fmt::format("'{}' must be a list of 3 numbers", key));
    for (std::size_t i = 0; i < 3; ++i) {
      try {
        out[static_cast<Eigen::Index>(i)] = n[i].as<double>();
      } catch (const YAML::Exception&) {
        return fail(n, fmt::format("'{}' must be a list of 3 numbers", key));
      }
      if (!std::isfinite(out[static_cast<Eigen::Index>(i)]))
        return fail(n, fmt::format("'{}' is not finite", key));
    }
    return true;
  }
  bool get_clock(const YAML::Node& map, const char* key, ClockConfig& c) {
    const YAML::Node n = map[key];
    if (!n)
      return true;
    return keys(n, key, {"initial_bias_s", "initial_drift_s_s", "h0", "h_minus2"}) &&
           get(n, "initial_bias_s", c.initial_bias_s) &&
           get(n, "initial_drift_s_s", c.initial_drift_s_s) && get(n, "h0", c.h0) &&
           get(n, "h_minus2", c.h_minus2);
  }
  bool get_time(const YAML::Node& map, const char* key, GpsTime& t) {
    const YAML::Node n = map[key];
    if (!n)
      return true;
    std::string text;
    if (!get(map, key, text))
      return false;
    CivilTime c;
    double sec = 0.0;
    if (std::sscanf(text.c_str(), "%d-%d-%d %d:%d:%lf", &c.year, &c.month, &c.day, &c.hour,
                    &c.minute, &sec) != 6 ||
        !(sec >= 0.0 && sec < 60.0))
      return fail(n, fmt::format("'{}' must be 'YYYY-MM-DD hh:mm:ss' (GPST)", key));
    c.second_ns = static_cast<std::int64_t>(std::llround(sec * 1e9));
    auto g = GpsTime::from_civil(c);
    if (!g.ok())
      return fail(n, fmt::format("'{}': {}", key, g.error().message()));
    t = *g;
    return true;
  }
  bool segments(const YAML::Node& list, std::vector<Segment>& out) {
    if (!list.IsSequence())
      return fail(list, "'segments' must be a list");
    out.clear();
    for (const auto& item : list) {
      if (!keys(item, "a segment",
                {"kind", "duration_s", "speed_m_s", "distance_m", "angle_deg", "radius_m"}))
        return false;
      Segment s;
      std::string kind;
      if (!get(item, "kind", kind))
        return false;
      if (kind == "stop")
        s.kind = SegmentKind::kStop;
      else if (kind == "accelerate")
        s.kind = SegmentKind::kAccelerate;
      else if (kind == "cruise")
        s.kind = SegmentKind::kCruise;
      else if (kind == "turn")
        s.kind = SegmentKind::kTurn;
      else if (kind == "decelerate")
        s.kind = SegmentKind::kDecelerate;
      else
        return fail(item, fmt::format("segment kind '{}' unknown (stop, accelerate, cruise, "
                                      "turn, decelerate)",
                                      kind));
      if (!get(item, "duration_s", s.duration_s) || !get(item, "speed_m_s", s.speed_m_s) ||
          !get(item, "distance_m", s.distance_m) || !get(item, "angle_deg", s.angle_deg) ||
          !get(item, "radius_m", s.radius_m))
        return false;
      out.push_back(s);
    }
    return true;
  }
};

// A YAML double-quoted scalar: backslash, quote and control characters
// escaped (a raw line break would be folded into a space on reading).
std::string quoted(std::string_view text) {
  std::string out = "\"";
  for (const char ch : text) {
    const auto u = static_cast<unsigned char>(ch);
    if (ch == '\\' || ch == '"') {
      out += '\\';
      out += ch;
    } else if (u < 0x20 || u == 0x7f) {
      out += fmt::format("\\x{:02x}", u);
    } else {
      out += ch;
    }
  }
  out += '"';
  return out;
}

}  // namespace

std::string format_scenario_yaml(const ScenarioConfig& c, const ImuDraws* draws) {
  std::string o;
  auto line = [&](std::string_view text) {
    o += text;
    o += '\n';
  };
  line("# gici-sim scenario: every parameter of the run (loading this file repeats it).");
  line("# Units in the key names; angles in degrees; times GPST; body frame FRD.");
  line(fmt::format("seed: {}", c.seed));
  line(fmt::format("nav_file: {}", quoted(c.nav_file)));
  line(fmt::format("start: \"{}\"", time_text(c.start)));
  const TrajectoryConfig& t = c.trajectory;
  line("trajectory:");
  line(fmt::format("  start_lat_deg: {}", t.start.lat_rad * kRadToDeg));
  line(fmt::format("  start_lon_deg: {}", t.start.lon_rad * kRadToDeg));
  line(fmt::format("  start_h_m: {}", t.start.h_m));
  line(fmt::format("  heading_deg: {}", t.heading_deg));
  line(fmt::format("  rate_hz: {}", t.rate_hz));
  line(fmt::format("  max_accel_m_s2: {}", t.max_accel_m_s2));
  line(fmt::format("  max_decel_m_s2: {}", t.max_decel_m_s2));
  line(fmt::format("  ramp_s: {}", t.ramp_s));
  line(fmt::format("  roll_deg_per_m_s2: {}", t.roll_deg_per_m_s2));
  line(fmt::format("  pitch_deg_per_m_s2: {}", t.pitch_deg_per_m_s2));
  line("  segments:");
  for (const Segment& s : t.segments)
    line(fmt::format("    - {}", segment_text(s)));
  const ImuErrorConfig& i = c.imu;
  line("imu:");
  line(fmt::format("  enabled: {}", i.enabled));
  line(fmt::format("  gyro_noise_density_rad_s_sqrt_hz: {}", i.noise.gyro_noise_density));
  line(fmt::format("  accel_noise_density_m_s2_sqrt_hz: {}", i.noise.accel_noise_density));
  line(fmt::format("  gyro_bias_random_walk_rad_s_sqrt_s: {}", i.noise.gyro_bias_random_walk));
  line(fmt::format("  accel_bias_random_walk_m_s2_sqrt_s: {}", i.noise.accel_bias_random_walk));
  line(fmt::format("  gyro_turn_on_bias_deg_s: {}", i.gyro_turn_on_bias_deg_s));
  line(fmt::format("  accel_turn_on_bias_mg: {}", i.accel_turn_on_bias_mg));
  line(fmt::format("  gyro_scale_ppm: {}", i.gyro_scale_ppm));
  line(fmt::format("  accel_scale_ppm: {}", i.accel_scale_ppm));
  line(fmt::format("  jitter_s: {}", i.jitter_s));
  line(fmt::format("lever_arm_b_m: {}", vec3(c.lever_arm_b_m)));
  line("camera:");
  line(fmt::format("  rate_hz: {}", c.camera_rate_hz));
  line(fmt::format("  exposure_ms: {}", c.camera_exposure_ms));
  const CameraSceneConfig& cs = c.camera;
  line(fmt::format("  landmarks: {}", cs.landmarks));
  const vision::PinholeRadtan& in = cs.intrinsics;
  line(fmt::format(
      "  intrinsics: {{width_px: {}, height_px: {}, fx: {}, fy: {}, cx: {}, cy: {}, "
      "k1: {}, k2: {}, p1: {}, p2: {}}}",
      in.width_px, in.height_px, in.fx, in.fy, in.cx, in.cy, in.k1, in.k2, in.p1, in.p2));
  const Eigen::Matrix3d& r = cs.mount.r_bc;
  line(fmt::format("  mount: {{r_bc: [{}, {}, {}], p_bc_m: {}}}", vec3(r.row(0).transpose()),
                   vec3(r.row(1).transpose()), vec3(r.row(2).transpose()), vec3(cs.mount.p_bc_m)));
  const LandmarkFieldConfig& lf = cs.field;
  line(fmt::format(
      "  field: {{seed: {}, spacing_m: {}, min_offset_m: {}, max_offset_m: {}, "
      "min_height_m: {}, max_height_m: {}}}",
      lf.seed, lf.spacing_m, lf.min_offset_m, lf.max_offset_m, lf.min_height_m, lf.max_height_m));
  line(fmt::format("  min_depth_m: {}", cs.min_depth_m));
  line(fmt::format("  max_depth_m: {}", cs.max_depth_m));
  line(fmt::format("  pixel_sigma_px: {}", cs.pixel_sigma_px));
  line(fmt::format("  td_s: {}", cs.td_s));
  const GnssErrorConfig& g = c.gnss;
  line("gnss:");
  line(fmt::format("  interval_s: {}", c.gnss_interval_s));
  line(fmt::format("  systems: {}", quoted(c.systems)));
  line(fmt::format("  troposphere: {}", g.troposphere));
  line(fmt::format("  ionosphere: {}", g.ionosphere));
  line(fmt::format("  noise: {}", g.noise));
  line(fmt::format("  multipath: {}", g.multipath));
  line(fmt::format("  code_sigma_m: {}", g.code_sigma_m));
  line(fmt::format("  phase_sigma_m: {}", g.phase_sigma_m));
  line(fmt::format("  doppler_sigma_hz: {}", g.doppler_sigma_hz));
  line(fmt::format("  cn0_sigma_db: {}", g.cn0_sigma_db));
  line(fmt::format("  multipath_code_m: {}", g.multipath_code_m));
  line(fmt::format("  multipath_phase_m: {}", g.multipath_phase_m));
  line(fmt::format("  multipath_time_s: {}", g.multipath_time_s));
  line(fmt::format("  slip_rate_per_hour: {}", g.slip_rate_per_hour));
  line(fmt::format("  slip_lli_probability: {}", g.slip_lli_probability));
  line(fmt::format("  elevation_mask_deg: {}", g.elevation_mask_deg));
  line(fmt::format("  tracking_threshold_dbhz: {}", g.tracking_threshold_dbhz));
  line(fmt::format("  rover_clock: {}", clock_text(c.rover_clock)));
  line(fmt::format("  base_clock: {}", clock_text(c.base_clock)));
  line(fmt::format("base_offset_enu_m: {}", vec3(c.base_offset_enu_m)));
  const SceneProfile& s = c.scene;
  line("scene:");
  line(fmt::format("  profile: {}", quoted(s.name)));
  line(fmt::format("  building_height_m: {}", s.building_height_m));
  line(fmt::format("  street_width_m: {}", s.street_width_m));
  line(fmt::format("  block_length_m: {}", s.block_length_m));
  line(fmt::format("  gap_length_m: {}", s.gap_length_m));
  line(fmt::format("  nlos_probability: {}", s.nlos_probability));
  line(fmt::format("  nlos_bias_min_m: {}", s.nlos_bias_min_m));
  line(fmt::format("  nlos_bias_max_m: {}", s.nlos_bias_max_m));
  line(fmt::format("  nlos_attenuation_db: {}", s.nlos_attenuation_db));
  line(fmt::format("  foliage_elevation_deg: {}", s.foliage_elevation_deg));
  line(fmt::format("  foliage_attenuation_db: {}", s.foliage_attenuation_db));
  std::string outages;
  for (const auto& [a, b] : s.outages)
    outages += fmt::format("{}[{}, {}]", outages.empty() ? "" : ", ", a, b);
  line(fmt::format("  outages_s: [{}]", outages));
  if (draws != nullptr) {
    line("# Drawn by the run (not read back): IMU turn-on biases and scale factors.");
    line("drawn:");
    line(fmt::format("  gyro_turn_on_bias_rad_s: {}", vec3(draws->turn_on_bias.gyro_rad_s)));
    line(fmt::format("  accel_turn_on_bias_m_s2: {}", vec3(draws->turn_on_bias.accel_m_s2)));
    line(fmt::format("  gyro_scale: {}", vec3(draws->gyro_scale)));
    line(fmt::format("  accel_scale: {}", vec3(draws->accel_scale)));
    line(fmt::format("  gyro_bias_at_end_rad_s: {}", vec3(draws->final_bias.gyro_rad_s)));
    line(fmt::format("  accel_bias_at_end_m_s2: {}", vec3(draws->final_bias.accel_m_s2)));
  }
  return o;
}

Result<ScenarioConfig> parse_scenario_yaml(std::string_view text, std::string_view source) {
  ScenarioConfig c = default_scenario();
  Reader r{std::string(source)};
  YAML::Node root;
  try {
    root = YAML::Load(std::string(text));
  } catch (const YAML::Exception& e) {
    return make_error(Errc::kParse, "{}:{}: not YAML: {}", source, e.mark.line + 1, e.msg);
  }
  if (root.IsNull())
    return c;
  try {
    if (!r.keys(root, "the scenario",
                {"seed", "nav_file", "start", "trajectory", "imu", "lever_arm_b_m", "gnss",
                 "base_offset_enu_m", "scene", "drawn", "camera"}))
      return r.error.error();
    r.get(root, "seed", c.seed) && r.get(root, "nav_file", c.nav_file) &&
        r.get_time(root, "start", c.start) && r.get_vec3(root, "lever_arm_b_m", c.lever_arm_b_m) &&
        r.get_vec3(root, "base_offset_enu_m", c.base_offset_enu_m);
    if (const YAML::Node t = root["trajectory"]; t && r.error.ok()) {
      double lat = c.trajectory.start.lat_rad * kRadToDeg;
      double lon = c.trajectory.start.lon_rad * kRadToDeg;
      TrajectoryConfig& tc = c.trajectory;
      if (r.keys(t, "trajectory",
                 {"start_lat_deg", "start_lon_deg", "start_h_m", "heading_deg", "rate_hz",
                  "max_accel_m_s2", "max_decel_m_s2", "ramp_s", "roll_deg_per_m_s2",
                  "pitch_deg_per_m_s2", "segments"}) &&
          r.get(t, "start_lat_deg", lat) && r.get(t, "start_lon_deg", lon) &&
          r.get(t, "start_h_m", tc.start.h_m) && r.get(t, "heading_deg", tc.heading_deg) &&
          r.get(t, "rate_hz", tc.rate_hz) && r.get(t, "max_accel_m_s2", tc.max_accel_m_s2) &&
          r.get(t, "max_decel_m_s2", tc.max_decel_m_s2) && r.get(t, "ramp_s", tc.ramp_s) &&
          r.get(t, "roll_deg_per_m_s2", tc.roll_deg_per_m_s2) &&
          r.get(t, "pitch_deg_per_m_s2", tc.pitch_deg_per_m_s2)) {
        tc.start.lat_rad = lat * kDegToRad;
        tc.start.lon_rad = lon * kDegToRad;
        if (t["segments"])
          r.segments(t["segments"], tc.segments);
      }
    }
    if (const YAML::Node n = root["camera"]; n && r.error.ok()) {
      CameraSceneConfig& cs = c.camera;
      r.keys(n, "camera",
             {"rate_hz", "exposure_ms", "landmarks", "intrinsics", "mount", "field", "min_depth_m",
              "max_depth_m", "pixel_sigma_px", "td_s"}) &&
          r.get(n, "rate_hz", c.camera_rate_hz) && r.get(n, "exposure_ms", c.camera_exposure_ms) &&
          r.get(n, "landmarks", cs.landmarks) && r.get(n, "min_depth_m", cs.min_depth_m) &&
          r.get(n, "max_depth_m", cs.max_depth_m) &&
          r.get(n, "pixel_sigma_px", cs.pixel_sigma_px) && r.get(n, "td_s", cs.td_s);
      if (const YAML::Node in = n["intrinsics"]; in && r.error.ok()) {
        vision::PinholeRadtan& k = cs.intrinsics;
        r.keys(in, "camera intrinsics",
               {"width_px", "height_px", "fx", "fy", "cx", "cy", "k1", "k2", "p1", "p2"}) &&
            r.get(in, "width_px", k.width_px) && r.get(in, "height_px", k.height_px) &&
            r.get(in, "fx", k.fx) && r.get(in, "fy", k.fy) && r.get(in, "cx", k.cx) &&
            r.get(in, "cy", k.cy) && r.get(in, "k1", k.k1) && r.get(in, "k2", k.k2) &&
            r.get(in, "p1", k.p1) && r.get(in, "p2", k.p2);
      }
      if (const YAML::Node m = n["mount"]; m && r.error.ok()) {
        if (r.keys(m, "camera mount", {"r_bc", "p_bc_m"}) &&
            r.get_vec3(m, "p_bc_m", cs.mount.p_bc_m)) {
          if (const YAML::Node rows = m["r_bc"]; rows) {
            if (!rows.IsSequence() || rows.size() != 3)
              return make_error(Errc::kParse, "{}:{}: 'r_bc' must be 3 rows of 3 numbers", source,
                                rows.Mark().line + 1);
            for (std::size_t i = 0; i < 3 && r.error.ok(); ++i) {
              YAML::Node holder;
              holder["row"] = rows[i];
              Eigen::Vector3d row = Eigen::Vector3d::Zero();
              if (!rows[i].IsSequence() || rows[i].size() != 3)
                return make_error(Errc::kParse, "{}:{}: 'r_bc' must be 3 rows of 3 numbers", source,
                                  rows.Mark().line + 1);
              r.get_vec3(holder, "row", row);
              cs.mount.r_bc.row(static_cast<Eigen::Index>(i)) = row.transpose();
            }
          }
        }
      }
      if (const YAML::Node f = n["field"]; f && r.error.ok()) {
        LandmarkFieldConfig& lf = cs.field;
        r.keys(f, "camera field",
               {"seed", "spacing_m", "min_offset_m", "max_offset_m", "min_height_m",
                "max_height_m"}) &&
            r.get(f, "seed", lf.seed) && r.get(f, "spacing_m", lf.spacing_m) &&
            r.get(f, "min_offset_m", lf.min_offset_m) &&
            r.get(f, "max_offset_m", lf.max_offset_m) &&
            r.get(f, "min_height_m", lf.min_height_m) && r.get(f, "max_height_m", lf.max_height_m);
      }
    }
    if (const YAML::Node n = root["imu"]; n && r.error.ok()) {
      ImuErrorConfig& i = c.imu;
      r.keys(n, "imu",
             {"enabled", "gyro_noise_density_rad_s_sqrt_hz", "accel_noise_density_m_s2_sqrt_hz",
              "gyro_bias_random_walk_rad_s_sqrt_s", "accel_bias_random_walk_m_s2_sqrt_s",
              "gyro_turn_on_bias_deg_s", "accel_turn_on_bias_mg", "gyro_scale_ppm",
              "accel_scale_ppm", "jitter_s"}) &&
          r.get(n, "enabled", i.enabled) &&
          r.get(n, "gyro_noise_density_rad_s_sqrt_hz", i.noise.gyro_noise_density) &&
          r.get(n, "accel_noise_density_m_s2_sqrt_hz", i.noise.accel_noise_density) &&
          r.get(n, "gyro_bias_random_walk_rad_s_sqrt_s", i.noise.gyro_bias_random_walk) &&
          r.get(n, "accel_bias_random_walk_m_s2_sqrt_s", i.noise.accel_bias_random_walk) &&
          r.get(n, "gyro_turn_on_bias_deg_s", i.gyro_turn_on_bias_deg_s) &&
          r.get(n, "accel_turn_on_bias_mg", i.accel_turn_on_bias_mg) &&
          r.get(n, "gyro_scale_ppm", i.gyro_scale_ppm) &&
          r.get(n, "accel_scale_ppm", i.accel_scale_ppm) && r.get(n, "jitter_s", i.jitter_s);
    }
    if (const YAML::Node n = root["gnss"]; n && r.error.ok()) {
      GnssErrorConfig& g = c.gnss;
      r.keys(
          n, "gnss",
          {"interval_s", "systems", "troposphere", "ionosphere", "noise", "multipath",
           "code_sigma_m", "phase_sigma_m", "doppler_sigma_hz", "cn0_sigma_db", "multipath_code_m",
           "multipath_phase_m", "multipath_time_s", "slip_rate_per_hour", "slip_lli_probability",
           "elevation_mask_deg", "tracking_threshold_dbhz", "rover_clock", "base_clock"}) &&
          r.get(n, "interval_s", c.gnss_interval_s) && r.get(n, "systems", c.systems) &&
          r.get(n, "troposphere", g.troposphere) && r.get(n, "ionosphere", g.ionosphere) &&
          r.get(n, "noise", g.noise) && r.get(n, "multipath", g.multipath) &&
          r.get(n, "code_sigma_m", g.code_sigma_m) && r.get(n, "phase_sigma_m", g.phase_sigma_m) &&
          r.get(n, "doppler_sigma_hz", g.doppler_sigma_hz) &&
          r.get(n, "cn0_sigma_db", g.cn0_sigma_db) &&
          r.get(n, "multipath_code_m", g.multipath_code_m) &&
          r.get(n, "multipath_phase_m", g.multipath_phase_m) &&
          r.get(n, "multipath_time_s", g.multipath_time_s) &&
          r.get(n, "slip_rate_per_hour", g.slip_rate_per_hour) &&
          r.get(n, "slip_lli_probability", g.slip_lli_probability) &&
          r.get(n, "elevation_mask_deg", g.elevation_mask_deg) &&
          r.get(n, "tracking_threshold_dbhz", g.tracking_threshold_dbhz) &&
          r.get_clock(n, "rover_clock", c.rover_clock) &&
          r.get_clock(n, "base_clock", c.base_clock);
    }
    if (const YAML::Node n = root["scene"]; n && r.error.ok()) {
      std::string name = c.scene.name;
      if (r.keys(
              n, "scene",
              {"profile", "building_height_m", "street_width_m", "block_length_m", "gap_length_m",
               "nlos_probability", "nlos_bias_min_m", "nlos_bias_max_m", "nlos_attenuation_db",
               "foliage_elevation_deg", "foliage_attenuation_db", "outages_s"}) &&
          r.get(n, "profile", name)) {
        auto profile = scene_profile(name);
        if (!profile.ok())
          return make_error(Errc::kParse, "{}:{}: {}", source, n["profile"].Mark().line + 1,
                            profile.error().message());
        c.scene = *profile;
        SceneProfile& s = c.scene;
        r.get(n, "building_height_m", s.building_height_m) &&
            r.get(n, "street_width_m", s.street_width_m) &&
            r.get(n, "block_length_m", s.block_length_m) &&
            r.get(n, "gap_length_m", s.gap_length_m) &&
            r.get(n, "nlos_probability", s.nlos_probability) &&
            r.get(n, "nlos_bias_min_m", s.nlos_bias_min_m) &&
            r.get(n, "nlos_bias_max_m", s.nlos_bias_max_m) &&
            r.get(n, "nlos_attenuation_db", s.nlos_attenuation_db) &&
            r.get(n, "foliage_elevation_deg", s.foliage_elevation_deg) &&
            r.get(n, "foliage_attenuation_db", s.foliage_attenuation_db);
        if (const YAML::Node o = n["outages_s"]; o && r.error.ok()) {
          if (!o.IsSequence())
            return make_error(Errc::kParse, "{}:{}: 'outages_s' must be a list of [t0, t1]", source,
                              o.Mark().line + 1);
          s.outages.clear();
          for (const auto& item : o) {
            if (!item.IsSequence() || item.size() != 2)
              return make_error(Errc::kParse, "{}:{}: an outage must be [t0, t1]", source,
                                item.Mark().line + 1);
            const double a = item[0].as<double>();
            const double b = item[1].as<double>();
            if (!(std::isfinite(a) && std::isfinite(b) && b >= a))
              return make_error(Errc::kParse, "{}:{}: an outage needs finite t0 <= t1", source,
                                item.Mark().line + 1);
            s.outages.emplace_back(a, b);
          }
        }
      }
    }
  } catch (const YAML::Exception& e) {
    return make_error(Errc::kParse, "{}:{}: {}", source, e.mark.line + 1, e.msg);
  }
  if (!r.error.ok())
    return r.error.error();
  return c;
}

Result<ScenarioConfig> load_scenario_yaml(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in)
    return make_error(Errc::kNotFound, "{}: cannot open", path);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  return parse_scenario_yaml(text, path);
}

}  // namespace gici::scenario
