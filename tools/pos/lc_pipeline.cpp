#include "lc_pipeline.hpp"

#include <fmt/format.h>
#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>

#include "camera_input.hpp"
#include "gici/core/constants.hpp"
#include "gici/core/geodesy.hpp"
#include "gici/core/gnss_obs.hpp"
#include "gici/imu_log/gici_csv.hpp"
#include "gici/imu_log/gins_csv.hpp"
#include "gici/imu_log/rtklib_tag.hpp"
#include "gici/solution/tum_file.hpp"

namespace gici::pos {
namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

Eigen::Matrix3d mounting_matrix(const Eigen::Vector3d& rpy_deg) {
  return (Eigen::AngleAxisd(rpy_deg.z() * kDegToRad, Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(rpy_deg.y() * kDegToRad, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(rpy_deg.x() * kDegToRad, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

BoardTime board(GpsTime t) {
  return BoardTime::from_ns(t.ns());
}

bool in_outage(const std::vector<std::pair<double, double>>& outages, double t) {
  for (const auto& [from, to] : outages) {
    if (t >= from && t < to)
      return true;
  }
  return false;
}

// --mode rtk-tc (and rtd-tc, code only): the RTK pipeline with the INS as its motion model.
Result<LcSummary> run_rtk_tc(const LcOptions& options, std::vector<ImuSample>& imu,
                             bool counter_stamped, Clock::time_point start, LcSummary& summary) {
  if (!options.imu_time_offset_s && counter_stamped)
    return make_error(Errc::kInvalidArgument,
                      "{}: --mode {} needs --imu-time-offset for a counter-stamped IMU log",
                      options.imu, options.spp.rtk.use_phase ? "rtk-tc" : "rtd-tc");
  summary.time_offset_s = options.imu_time_offset_s.value_or(0.0);
  const auto shift = Duration::from_seconds(summary.time_offset_s);
  for (ImuSample& s : imu)
    s.t += shift;
  summary.read_s = seconds_since(start);

  ins::RtkInsConfig ic;
  ic.preintegration.noise = options.lc.preintegration.noise;
  ic.lever_arm_body_m = options.lc.lever_arm_body_m;
  ic.alignment = options.lc.alignment;
  ic.static_alignment_s = options.lc.static_alignment_s;
  ic.heading_min_speed_m_s = options.lc.heading_min_speed_m_s;
  ic.non_holonomic = options.lc.non_holonomic;
  ic.nhc_lateral_sigma_m_s = options.lc.nhc_lateral_sigma_m_s;
  ic.nhc_vertical_sigma_m_s = options.lc.nhc_vertical_sigma_m_s;
  auto created = ins::RtkInsMotion::create(ic);
  if (!created)
    return created.error();
  ins::RtkInsMotion& motion = **created;

  PosOptions rtk = options.spp;
  rtk.mode = Mode::kRtk;
  rtk.output = options.output;
  rtk.rtk_motion = &motion;
  std::size_t next_imu = 0;
  rtk.before_rtk_epoch = [&](GpsTime t) -> Status {
    for (; next_imu < imu.size() && imu[next_imu].t <= board(t); ++next_imu)
      (void)motion.add_imu(imu[next_imu]);  // refusals are counted by the model
    return Status::success();
  };
  rtk.after_rtk_epoch = [&](const gnss::RtkSolution& r) {
    ins::RtkInsState s;
    if (!r.ok() || !motion.newest(&s) || s.t != board(r.time))
      return;
    const Eigen::Matrix3d r_nb =
        rotation_ecef_to_enu(ecef_to_geodetic(r.position_ecef_m)) * s.state.r_eb;
    const Eigen::Quaterniond q(r_nb);
    summary.attitude.emplace_back(r.time, Eigen::Vector4d(q.w(), q.x(), q.y(), q.z()));
  };
  const auto solve_start = Clock::now();
  auto ran = pos::run(rtk);
  if (!ran)
    return ran.error();
  summary.solve_s = seconds_since(solve_start);
  summary.rtk = *ran;
  summary.rtk_ins = motion.counters();
  summary.imu_samples = imu.size();
  summary.gnss_epochs = ran->epochs;
  summary.solutions = ran->solutions;
  summary.graph = ran->rtk_graph;
  if (!options.tum.empty()) {
    auto sol = solution::read_pos_file(options.output);
    if (!sol)
      return sol.error();
    std::map<std::int64_t, Eigen::Vector4d> att;
    for (const auto& [t, q] : summary.attitude)
      att[t.ns()] = q;
    std::vector<NavSolution> with_attitude;
    for (NavSolution s : sol->solutions) {
      const auto it = att.find(s.time.ns());
      if (it == att.end())
        continue;
      s.attitude_quat_wxyz = it->second;
      with_attitude.push_back(s);
    }
    solution::TumWriteOptions tum;
    Status st = solution::write_tum_file(options.tum, with_attitude, tum);
    if (!st.ok())
      return st.error();
  }
  summary.total_s = seconds_since(start);
  return summary;
}

// --mode ppp-tc: the PPP pipeline with the INS as its motion model.
Result<LcSummary> run_ppp_tc(const LcOptions& options, std::vector<ImuSample>& imu,
                             bool counter_stamped, Clock::time_point start, LcSummary& summary) {
  if (!options.imu_time_offset_s && counter_stamped)
    return make_error(Errc::kInvalidArgument,
                      "{}: --mode ppp-tc needs --imu-time-offset for a counter-stamped IMU log",
                      options.imu);
  summary.time_offset_s = options.imu_time_offset_s.value_or(0.0);
  const auto shift = Duration::from_seconds(summary.time_offset_s);
  for (ImuSample& s : imu)
    s.t += shift;
  summary.read_s = seconds_since(start);

  ins::PppInsConfig ic;
  ic.preintegration.noise = options.lc.preintegration.noise;
  ic.lever_arm_body_m = options.lc.lever_arm_body_m;
  ic.alignment = options.lc.alignment;
  ic.static_alignment_s = options.lc.static_alignment_s;
  ic.heading_min_speed_m_s = options.lc.heading_min_speed_m_s;
  auto created = ins::PppInsMotion::create(ic);
  if (!created)
    return created.error();
  ins::PppInsMotion& motion = **created;

  PosOptions ppp = options.spp;
  ppp.mode = Mode::kPpp;
  ppp.output = options.output;
  ppp.ppp_motion = &motion;
  std::size_t next_imu = 0;
  ppp.before_ppp_epoch = [&](GpsTime t, const gnss::SppSolution& spp) -> Status {
    // Up to and including the first sample past t (the interval covers t).
    for (; next_imu < imu.size(); ++next_imu) {
      (void)motion.add_imu(imu[next_imu]);  // refusals are counted by the model
      if (imu[next_imu].t > board(t)) {
        ++next_imu;
        break;
      }
    }
    if (spp.ok())
      motion.set_gnss(t, spp.position_ecef_m, spp.velocity_ecef_m_s, spp.has_velocity);
    ins::RtkInsState s;
    if (motion.newest(&s)) {
      const Eigen::Matrix3d r_nb =
          rotation_ecef_to_enu(ecef_to_geodetic(s.state.p_m)) * s.state.r_eb;
      const Eigen::Quaterniond q(r_nb);
      summary.attitude.emplace_back(GpsTime::from_ns(s.t.ns()),
                                    Eigen::Vector4d(q.w(), q.x(), q.y(), q.z()));
    }
    return Status::success();
  };
  const auto solve_start = Clock::now();
  auto ran = pos::run(ppp);
  if (!ran)
    return ran.error();
  summary.solve_s = seconds_since(solve_start);
  summary.rtk = *ran;
  summary.ppp_ins = motion.counters();
  summary.imu_samples = imu.size();
  summary.gnss_epochs = ran->epochs;
  summary.solutions = ran->solutions;
  if (!options.tum.empty()) {
    auto sol = solution::read_pos_file(options.output);
    if (!sol)
      return sol.error();
    std::map<std::int64_t, Eigen::Vector4d> att;
    for (const auto& [t, q] : summary.attitude)
      att[t.ns()] = q;
    std::vector<NavSolution> with_attitude;
    for (NavSolution s : sol->solutions) {
      const auto it = att.find(s.time.ns());
      if (it == att.end())
        continue;
      s.attitude_quat_wxyz = it->second;
      with_attitude.push_back(s);
    }
    solution::TumWriteOptions tum;
    Status st = solution::write_tum_file(options.tum, with_attitude, tum);
    if (!st.ok())
      return st.error();
  }
  summary.total_s = seconds_since(start);
  return summary;
}

}  // namespace

Result<std::vector<std::pair<double, double>>> parse_outages(const std::string& text) {
  std::vector<std::pair<double, double>> out;
  std::size_t pos = 0;
  while (pos < text.size()) {
    std::size_t end = text.find(',', pos);
    if (end == std::string::npos)
      end = text.size();
    const std::string item = text.substr(pos, end - pos);
    pos = end + 1;
    if (item.empty())
      continue;
    const std::size_t colon = item.find(':');
    char* rest = nullptr;
    if (colon == std::string::npos)
      return make_error(Errc::kInvalidArgument, "outage '{}': expected FROM:TO (seconds)", item);
    const std::string a = item.substr(0, colon), b = item.substr(colon + 1);
    const double from = std::strtod(a.c_str(), &rest);
    if (a.empty() || *rest != '\0')
      return make_error(Errc::kInvalidArgument, "outage '{}': '{}' is not a number", item, a);
    const double to = std::strtod(b.c_str(), &rest);
    if (b.empty() || *rest != '\0')
      return make_error(Errc::kInvalidArgument, "outage '{}': '{}' is not a number", item, b);
    if (!(to > from) || from < 0.0)
      return make_error(Errc::kInvalidArgument, "outage '{}': needs 0 <= FROM < TO", item);
    out.emplace_back(from, to);
  }
  std::sort(out.begin(), out.end());
  for (std::size_t i = 1; i < out.size(); ++i) {
    if (out[i].first < out[i - 1].second)
      return make_error(Errc::kInvalidArgument, "outages {}:{} and {}:{} overlap", out[i - 1].first,
                        out[i - 1].second, out[i].first, out[i].second);
  }
  return out;
}

Result<LcSummary> run_lc(const LcOptions& options) {
  const auto start = Clock::now();
  LcSummary summary;
  // --- Camera (SRR): checked and read first, before the long inputs -----------------------
  std::optional<CameraInput> camera;
  FeatureFrames frames;
  if (!options.features.empty() || !options.camera.empty()) {
    if (options.features.empty() || options.camera.empty())
      return make_error(Errc::kInvalidArgument,
                        "the camera needs both --features (the feature list) and --camera (its "
                        "intrinsics, mount and td)");
    if (options.coupling == Coupling::kRtkTight || options.coupling == Coupling::kPppTight)
      return make_error(Errc::kInvalidArgument,
                        "{}: the camera runs with --mode lc or spp-tc (the visual window needs "
                        "the LC estimator as its host)",
                        options.features);
    auto cam = read_camera_yaml(options.camera);
    if (!cam)
      return cam.error();
    camera = *cam;
    auto read = read_feature_frames(options.features, camera->pixel_sigma_px);
    if (!read)
      return read.error();
    frames = std::move(*read);
    summary.camera = true;
    summary.frames_read = frames.size();
  }

  // --- Inputs ---------------------------------------------------------------------------
  // The IMU log: a gici IMU CSV (GPS-stamped; '#' or "gps_week" first) or a
  // gins text log stamped by its counter, placed in GPS time by its .tag.
  bool gps_stamped = false;
  {
    std::FILE* probe = std::fopen(options.imu.c_str(), "rb");
    if (probe == nullptr)
      return make_error(Errc::kIo, "{}: cannot be opened", options.imu);
    char head[16] = {};
    const std::size_t n = std::fread(head, 1, sizeof(head) - 1, probe);
    std::fclose(probe);
    const std::string_view h(head, n);
    gps_stamped = h.starts_with("#") || h.starts_with("gps_week");
  }
  std::string tag_path;
  std::vector<ImuSample> raw_samples;
  std::optional<imu_log::CounterToGps> fit;
  if (gps_stamped) {
    auto csv = imu_log::read_gici_imu_csv(options.imu);
    if (!csv)
      return csv.error();
    raw_samples.reserve(csv->samples.size());
    for (const imu_log::GiciImuRecord& r : csv->samples) {
      ImuSample s;
      s.t = BoardTime::from_ns(r.time.ns());
      s.accel_m_s2 = r.accel_m_s2;
      s.gyro_rad_s = r.gyro_rad_s;
      raw_samples.push_back(s);
    }
  } else {
    tag_path = options.imu_tag.empty() ? options.imu + ".tag" : options.imu_tag;
    auto tag = imu_log::read_rtklib_tag(tag_path);
    if (!tag)
      return tag.error();
    if (tag->records.empty())
      return make_error(Errc::kInvalidArgument, "{}: no time-tag records", tag_path);
    std::error_code ec;
    const auto csv_size = std::filesystem::file_size(options.imu, ec);
    if (ec)
      return make_error(Errc::kIo, "{}: {}", options.imu, ec.message());
    // The logger counts CRLF line ends; a copy with LF only is shorter than
    // the tag's final size.
    imu_log::ParseOptions parse;
    parse.logged_with_crlf = tag->records.back().file_size > csv_size;
    auto log = imu_log::read_gins_imu_csv(options.imu, parse);
    if (!log)
      return log.error();
    summary.imu_dropped_lines = log->dropped_lines;
    auto counter = imu_log::fit_counter_to_gps(*log, *tag);
    if (!counter)
      return counter.error();
    fit = *counter;
    raw_samples.reserve(log->samples.size());
    for (const ImuSample& raw : log->samples) {
      ImuSample s = raw;
      s.t = BoardTime::from_ns(fit->to_gps(raw.t).ns());
      raw_samples.push_back(s);
    }
  }
  // GNSS: a solution file (lc), or the SPP pipeline's epochs with their raw
  // measurements (spp-tc; quality kNone where the SPP failed).
  const bool tight = options.coupling == Coupling::kSppTight;
  std::vector<NavSolution> gnss;
  std::vector<std::pair<std::uint32_t, std::uint32_t>> raw_index;  // [begin, count) per epoch
  std::vector<ins::RawSatellite> raw_pool;
  if (options.coupling == Coupling::kRtkTight || options.coupling == Coupling::kPppTight) {
    // The RTK / PPP pipeline reads the GNSS files itself (run_rtk_tc, run_ppp_tc).
  } else if (!tight) {
    auto gnss_file = solution::read_pos_file(options.gnss);
    if (!gnss_file)
      return gnss_file.error();
    gnss = std::move(gnss_file->solutions);
    if (gnss.empty())
      return make_error(Errc::kInvalidArgument, "{}: no solutions", options.gnss);
  } else {
    PosOptions spp = options.spp;
    spp.mode = Mode::kSpp;
    spp.output = options.output + ".spp.pos";
    summary.spp_output = spp.output;
    auto measurements = std::make_unique<gnss::CodeMeasurements>();
    std::optional<Eigen::Vector3d> last_position;
    spp.on_spp_epoch = [&](const ObsEpoch& epoch, const gnss::SppSolution& sol,
                           const gnss::SppSolver& solver, const gnss::SatelliteStateSource& states,
                           const IonoUtcParams& iono) {
      NavSolution g;
      g.time = epoch.time;
      if (sol.ok()) {
        last_position = sol.position_ecef_m;
        g.quality = SolutionQuality::kSingle;
        g.position_ecef_m = sol.position_ecef_m;
        g.position_cov_ecef_m2 = sol.position_cov_ecef_m2;
        if (sol.has_velocity) {
          g.velocity_ecef_m_s = sol.velocity_ecef_m_s;
          g.velocity_cov_ecef_m2 = Eigen::Matrix3d::Identity() * 0.04;
        }
        g.num_satellites = sol.num_satellites;
      } else {
        g.quality = SolutionQuality::kNone;
        ++summary.epochs_without_spp;
        if (!last_position)
          return;  // nowhere to model the atmosphere yet
      }
      solver.measurements(epoch, states, iono, *last_position, measurements.get());
      // The highest satellites first, as many as a tight epoch takes.
      std::array<int, kMaxSatsPerEpoch> order{};
      const int n = measurements->count;
      for (int i = 0; i < n; ++i)
        order[static_cast<std::size_t>(i)] = i;
      std::sort(order.begin(), order.begin() + n, [&](int a, int b) {
        return measurements->items[static_cast<std::size_t>(a)].elevation_rad >
               measurements->items[static_cast<std::size_t>(b)].elevation_rad;
      });
      const auto begin = static_cast<std::uint32_t>(raw_pool.size());
      for (int i = 0; i < std::min(n, ins::kMaxRawSatellites); ++i) {
        const gnss::CodeMeasurement& m =
            measurements->items[static_cast<std::size_t>(order[static_cast<std::size_t>(i)])];
        if (m.clock < 0 || m.clock >= ins::kTcClockGroups)
          continue;
        ins::RawSatellite r;
        r.id = static_cast<std::uint16_t>(static_cast<int>(m.sat.system) * 100 + m.sat.prn);
        r.clock = m.clock;
        r.sat_position_m = m.sat_position_m;
        r.sat_velocity_m_s = m.sat_velocity_m_s;
        r.pseudorange_m = m.pseudorange_m;
        r.pseudorange_sigma_m = std::sqrt(m.variance_m2);
        r.has_range_rate = m.has_range_rate;
        r.range_rate_m_s = m.range_rate_m_s;
        r.range_rate_sigma_m_s =
            options.range_rate_sigma_m_s / std::max(std::sin(m.elevation_rad), 0.1);
        raw_pool.push_back(r);
      }
      raw_index.emplace_back(begin, static_cast<std::uint32_t>(raw_pool.size()) - begin);
      gnss.push_back(g);
    };
    auto ran = pos::run(spp);
    if (!ran)
      return ran.error();
    summary.spp = *ran;
    if (gnss.empty())
      return make_error(Errc::kInvalidArgument, "{}: no epoch with measurements",
                        summary.spp.rover);
  }

  const Eigen::Matrix3d c_mount = mounting_matrix(options.mounting_rpy_deg);
  std::vector<ImuSample> imu;
  imu.reserve(raw_samples.size());
  for (const ImuSample& raw : raw_samples) {
    ImuSample s = raw;
    const Eigen::Vector3d a =
        c_mount * Eigen::Vector3d(raw.accel_m_s2[0], raw.accel_m_s2[1], raw.accel_m_s2[2]);
    const Eigen::Vector3d w =
        c_mount * Eigen::Vector3d(raw.gyro_rad_s[0], raw.gyro_rad_s[1], raw.gyro_rad_s[2]);
    for (int i = 0; i < 3; ++i) {
      s.accel_m_s2[static_cast<std::size_t>(i)] = a(i);
      s.gyro_rad_s[static_cast<std::size_t>(i)] = w(i);
    }
    imu.push_back(s);
  }
  summary.imu_samples = imu.size();
  if (options.coupling == Coupling::kRtkTight)
    return run_rtk_tc(options, imu, !gps_stamped, start, summary);
  if (options.coupling == Coupling::kPppTight)
    return run_ppp_tc(options, imu, !gps_stamped, start, summary);
  summary.gnss_epochs = gnss.size();

  // --- IMU time offset --------------------------------------------------------------------
  if (options.imu_time_offset_s) {
    summary.time_offset_s = *options.imu_time_offset_s;
  } else if (gps_stamped) {
    summary.time_offset_s = 0.0;  // stamped in GPS time by the logger
  } else {
    // Course from central differences of the positions (a solution file's
    // velocities may be differences over the past interval, which lag).
    std::vector<ins::CourseSample> course;
    course.reserve(gnss.size());
    for (std::size_t k = 1; tight && k < gnss.size(); ++k) {
      // spp-tc: the SPP's Doppler velocities (its positions are metres noisy).
      if (!gnss[k].velocity_ecef_m_s)
        continue;
      const Eigen::Vector3d enu =
          ecef_to_enu_vector(*gnss[k].velocity_ecef_m_s, ecef_to_geodetic(gnss[k].position_ecef_m));
      course.push_back({board(gnss[k].time), Eigen::Vector3d(enu.y(), enu.x(), -enu.z())});
    }
    for (std::size_t k = 1; !tight && k + 1 < gnss.size(); ++k) {
      const double dt = (gnss[k + 1].time - gnss[k - 1].time).to_seconds();
      if (!(dt > 0.0) || dt > 1.0)
        continue;
      const Eigen::Vector3d v = (gnss[k + 1].position_ecef_m - gnss[k - 1].position_ecef_m) / dt;
      const Eigen::Vector3d enu = ecef_to_enu_vector(v, ecef_to_geodetic(gnss[k].position_ecef_m));
      course.push_back({board(gnss[k].time), Eigen::Vector3d(enu.y(), enu.x(), -enu.z())});
    }
    auto est = ins::estimate_imu_time_offset(imu, course, options.time_offset);
    if (!est)
      return make_error(Errc::kInvalidArgument,
                        "{}: the IMU time offset could not be estimated ({}); give "
                        "--imu-time-offset",
                        options.imu, est.error().message());
    summary.time_offset_s = est->offset_s;
    summary.time_offset_estimated = true;
    summary.offset_estimate = *est;
  }
  const auto shift = Duration::from_seconds(summary.time_offset_s);
  for (ImuSample& s : imu)
    s.t += shift;
  summary.read_s = seconds_since(start);

  // --- Run -----------------------------------------------------------------------------------
  // Post-processing: each solve is bounded by its iterations only, not by
  // wall time, so the result does not depend on the machine's load.
  ins::LcConfig lc_config = options.lc;
  lc_config.max_solver_time_s = kPostProcessingSolveTimeS;
  vision::VisualWindowConfig vc = options.visual;
  if (camera) {
    vc.focal_px = std::sqrt(camera->fx_px * camera->fy_px);
    vc.p_b_c = camera->p_b_c_m;
    vc.r_b_c = camera->r_b_c;
    vc.td_initial_s = -camera->td_s;  // the window's td: exposed at stamp - td
    vc.max_keyframes = std::max(vc.max_keyframes, lc_config.window_size + 2);
    lc_config.augment_blocks = vision::VisualWindow::required_blocks(vc);
    lc_config.augment_residuals = vision::VisualWindow::required_residuals(vc);
  }
  auto created = ins::LcEstimator::create(lc_config);
  if (!created)
    return created.error();
  ins::LcEstimator& lc = **created;
  std::unique_ptr<vision::VisualWindow> window;
  if (camera) {
    auto w = vision::VisualWindow::create(vc, lc);
    if (!w)
      return make_error(Errc::kInvalidArgument, "{}: {}", options.camera, w.error().message());
    window = std::move(*w);
  }
  std::size_t next_frame = 0;
  const Duration exposure_shift = Duration::from_seconds(camera ? camera->td_s : 0.0);
  const GpsTime first = gnss.front().time;
  auto since_first = [&](GpsTime t) { return (t - first).to_seconds(); };
  std::vector<NavSolution> out;
  out.reserve(gnss.size());
  summary.attitude.reserve(gnss.size());
  std::vector<char> withheld(gnss.size(), 0);
  std::vector<std::optional<Eigen::Vector3d>> fused(gnss.size());
  std::size_t next = 0;
  double aided_sq = 0.0;
  const auto solve_start = Clock::now();
  std::uint64_t refused_imu = 0;
  for (const ImuSample& s : imu) {
    if (!lc.add_imu(s).ok())
      ++refused_imu;
    // Frames whose exposure the IMU has passed (refusals are counted by the window).
    for (; window && next_frame < frames.size() &&
           board(frames.stamps[next_frame]) + exposure_shift < s.t;
         ++next_frame) {
      const std::uint32_t b = frames.begin[next_frame], e = frames.begin[next_frame + 1];
      (void)window->add_frame(
          board(frames.stamps[next_frame]),
          std::span<const vision::FrameFeature>(frames.features.data() + b, e - b));
      ++summary.frames_fed;
    }
    while (next < gnss.size() && board(gnss[next].time) <= s.t) {
      const NavSolution& g = gnss[next];
      const double rel = since_first(g.time);
      const bool out_now = in_outage(options.outages, rel);
      if (out_now) {
        withheld[next] = 1;
        ++summary.gnss_withheld;
      } else {
        ins::GnssFix fix;
        fix.t = board(g.time);
        fix.has_position = g.quality != SolutionQuality::kNone;
        fix.position_ecef_m = g.position_ecef_m;
        fix.position_cov_m2 =
            fix.has_position ? g.position_cov_ecef_m2 : Eigen::Matrix3d::Identity();
        if (tight) {
          const auto [begin, count] = raw_index[next];
          fix.raw.count = static_cast<int>(count);
          for (std::uint32_t i = 0; i < count; ++i)
            fix.raw.sats[i] = raw_pool[begin + i];
        }
        if (g.velocity_ecef_m_s) {
          fix.has_velocity = true;
          fix.velocity_ecef_m_s = *g.velocity_ecef_m_s;
          fix.velocity_cov_m2_s2 = g.velocity_cov_ecef_m2;
        } else if (!tight && next > 0 && next + 1 < gnss.size()) {
          // No velocity in the file: a central difference of the positions,
          // for the heading only.
          const double dt = (gnss[next + 1].time - gnss[next - 1].time).to_seconds();
          if (dt > 0.0 && dt <= 2.0) {
            fix.has_velocity = true;
            fix.velocity_for_heading_only = true;
            fix.velocity_ecef_m_s =
                (gnss[next + 1].position_ecef_m - gnss[next - 1].position_ecef_m) / dt;
          }
        }
        (void)lc.add_gnss(fix);  // refusals are counted by the estimator
      }
      ins::LcOutput o;
      if (lc.state_at(board(g.time), &o)) {
        NavSolution sol;
        sol.time = g.time;
        const bool dr = o.status == ins::LcStatus::kDeadReckoning || out_now;
        sol.quality = dr                                    ? SolutionQuality::kDeadReckoning
                      : g.quality == SolutionQuality::kNone ? SolutionQuality::kSingle
                                                            : g.quality;
        sol.position_ecef_m = o.antenna_position_ecef_m;
        sol.velocity_ecef_m_s = o.state.v_m_s;
        const Geodetic geo = ecef_to_geodetic(o.antenna_position_ecef_m);
        const Eigen::Matrix3d r_nb = rotation_ecef_to_enu(geo) * o.state.r_eb;
        const Eigen::Quaterniond q(r_nb);
        sol.attitude_quat_wxyz = Eigen::Vector4d(q.w(), q.x(), q.y(), q.z());
        summary.attitude.emplace_back(g.time, *sol.attitude_quat_wxyz);
        sol.num_satellites = g.num_satellites;
        sol.age_s = g.age_s;
        sol.ratio = g.ratio;
        if (dr)
          ++summary.dead_reckoning;
        fused[next] = o.antenna_position_ecef_m;
        if (!out_now && g.quality == SolutionQuality::kFix) {
          const Eigen::Vector3d d =
              ecef_to_enu_vector(o.antenna_position_ecef_m - g.position_ecef_m, geo);
          aided_sq += d.head<2>().squaredNorm();
          ++summary.aided_compared;
        }
        out.push_back(sol);
      }
      ++next;
    }
  }
  summary.solve_s = seconds_since(solve_start);
  summary.solutions = out.size();
  if (window) {
    summary.frames_not_reached = frames.size() - next_frame;
    summary.visual = window->counters();
    summary.td_s = -window->td_s();  // the camera file's convention
  }
  if (summary.aided_compared > 0)
    summary.aided_horizontal_rms_m =
        std::sqrt(aided_sq / static_cast<double>(summary.aided_compared));
  (void)refused_imu;

  // --- Outages: the error at the end of each window ----------------------------------------------
  for (const auto& [from, to] : options.outages) {
    OutageResult r;
    r.from_s = from;
    r.to_s = to;
    for (std::size_t k = gnss.size(); k-- > 0;) {
      const double rel = since_first(gnss[k].time);
      if (rel >= to)
        continue;
      if (rel < from)
        break;
      if (!withheld[k] || gnss[k].quality != SolutionQuality::kFix || !fused[k])
        continue;
      const Geodetic geo = ecef_to_geodetic(gnss[k].position_ecef_m);
      const Eigen::Vector3d d = ecef_to_enu_vector(*fused[k] - gnss[k].position_ecef_m, geo);
      r.evaluated = true;
      r.end_time_s = rel;
      r.horizontal_error_m = d.head<2>().norm();
      r.vertical_error_m = std::abs(d.z());
      break;
    }
    summary.outages.push_back(r);
  }

  // --- Output ----------------------------------------------------------------------------------
  solution::PosHeader header;
  header.program = tight ? "gici-pos (gici-fw) --mode spp-tc" : "gici-pos (gici-fw) --mode lc";
  header.input_files = {options.imu};
  if (!tag_path.empty())
    header.input_files.push_back(tag_path);
  if (tight) {
    header.input_files.insert(header.input_files.end(), options.spp.inputs.begin(),
                              options.spp.inputs.end());
  } else {
    header.input_files.push_back(options.gnss);
  }
  header.pos_mode = tight ? "GNSS/INS tight coupling (SPP)" : "GNSS/INS loose coupling";
  if (camera) {
    header.pos_mode += " + camera";
    header.input_files.push_back(options.features);
    header.input_files.push_back(options.camera);
  }
  if (!out.empty()) {
    header.obs_start = out.front().time;
    header.obs_end = out.back().time;
  }
  header.other.emplace_back(
      "imu offset",
      fmt::format("{:+.4f} s ({})", summary.time_offset_s,
                  summary.time_offset_estimated ? "estimated from the turns" : "given"));
  solution::PosFormat format = options.format;
  format.velocity = true;
  auto text = solution::format_pos(header, format, out);
  if (!text)
    return text.error();
  std::FILE* f = std::fopen(options.output.c_str(), "wb");
  if (f == nullptr)
    return make_error(Errc::kIo, "{}: cannot be written", options.output);
  const bool written = std::fwrite(text->data(), 1, text->size(), f) == text->size();
  const bool closed = std::fclose(f) == 0;
  if (!written || !closed)
    return make_error(Errc::kIo, "{}: write failed", options.output);
  if (!options.tum.empty()) {
    solution::TumWriteOptions tum;
    Status s = solution::write_tum_file(options.tum, out, tum);
    if (!s.ok())
      return s.error();
  }
  summary.counters = lc.counters();
  summary.graph = lc.graph().counters();
  summary.total_s = seconds_since(start);
  return summary;
}

std::string format_lc_summary(const LcSummary& s, const LcOptions& options) {
  std::string out;
  out += fmt::format(
      "IMU: {} samples ({} lines dropped), time offset {:+.4f} s {}\n", s.imu_samples,
      s.imu_dropped_lines, s.time_offset_s,
      s.time_offset_estimated
          ? fmt::format("(estimated from {} epochs in turns: rate residual "
                        "{:.4f} rad/s, {:.4f} at zero offset)",
                        s.offset_estimate.epochs_used, s.offset_estimate.rms_at_best_rad_s,
                        s.offset_estimate.rms_at_zero_rad_s)
          : "(given)");
  out += fmt::format("GNSS: {} epochs, {} withheld in {} outage windows\n", s.gnss_epochs,
                     s.gnss_withheld, options.outages.size());
  out += fmt::format(
      "LC: {} solutions ({} dead reckoning); {} GNSS epochs used, {} position and {} velocity "
      "outliers, {} IMU-only states; alignment after {} retries\n",
      s.solutions, s.dead_reckoning, s.counters.gnss_used, s.counters.position_outliers,
      s.counters.velocity_outliers, s.counters.imu_only_states, s.counters.alignment_retries);
  if (options.coupling == Coupling::kPppTight) {
    out += fmt::format(
        "PPP-TC: {} epochs, {} solutions; {} epochs predicted by the INS, {} starts, {} losses "
        "(prediction screened out), {} epochs the IMU had not reached; INS {} samples, {} "
        "re-starts, alignment after {} retries; outliers code {} phase {}\n",
        s.rtk.epochs, s.rtk.solutions, s.rtk.ppp.motion_predicted, s.ppp_ins.starts,
        s.rtk.ppp.motion_losses, s.ppp_ins.imu_behind, s.ppp_ins.imu_samples, s.ppp_ins.restarts,
        s.ppp_ins.alignment_retries, s.rtk.ppp.code_outliers, s.rtk.ppp.phase_outliers);
    if (options.spp.ppp.ambiguity_resolution) {
      const gnss::PppCounters& c = s.rtk.ppp;
      out += fmt::format(
          "PPP-AR: fixed {} of {} solved epochs; attempts {}, wide lane not validated {}, L1 not "
          "validated {}, refused by the position guard {}, too few SDs {}; SD pairs held {}\n",
          c.ar_fixed, c.solved, c.ar_attempts, c.ar_wide_refused, c.ar_ratio_refused,
          c.ar_guard_refused, c.ar_too_few, c.ar_holds);
    }
  } else if (options.coupling == Coupling::kRtkTight) {
    out += fmt::format(
        "{}: {} epochs, {} solutions ({} fixed, {} float); {} states joined by the INS, {} "
        "epochs with too few DDs carried; {} code and {} phase outliers; INS {} samples, {} "
        "re-starts, alignment after {} retries\n",
        options.spp.rtk.use_phase ? "RTK-TC" : "RTD-TC (DD code and Doppler)", s.rtk.epochs,
        s.rtk.solutions, s.rtk.fixed, s.rtk.floated, s.rtk.rtk.motion_linked,
        s.rtk.rtk.motion_bridged, s.rtk.rtk.code_outliers, s.rtk.rtk.phase_outliers,
        s.rtk_ins.imu_samples, s.rtk_ins.restarts, s.rtk_ins.alignment_retries);
  } else if (options.coupling == Coupling::kSppTight) {
    out += fmt::format(
        "SPP: {} epochs, {} solved ({} without an SPP solution); SPP alone written to {}\n",
        s.spp.epochs, s.spp.solutions, s.epochs_without_spp, s.spp_output);
    out += fmt::format(
        "TC: {} pseudorange and {} range-rate factors; screened against the INS prediction: {} "
        "pseudoranges, {} range rates; {} receiver clock jumps\n",
        s.counters.pseudoranges, s.counters.range_rates, s.counters.pseudoranges_screened,
        s.counters.range_rates_screened, s.counters.clock_jumps);
  } else {
    out += fmt::format("With GNSS: horizontal RMS against the fixed epochs {:.4f} m ({} epochs)\n",
                       s.aided_horizontal_rms_m, s.aided_compared);
  }
  if (!s.outages.empty()) {
    out += "Outages (error at the last fixed epoch inside each window):\n";
    std::vector<double> errors;
    for (const OutageResult& r : s.outages) {
      if (r.evaluated) {
        out += fmt::format(
            "  {:7.1f}-{:7.1f} s  at {:7.2f} s  horizontal {:7.3f} m  vertical "
            "{:7.3f} m\n",
            r.from_s, r.to_s, r.end_time_s, r.horizontal_error_m, r.vertical_error_m);
        errors.push_back(r.horizontal_error_m);
      } else {
        out += fmt::format("  {:7.1f}-{:7.1f} s  not evaluated (no fixed epoch or no solution)\n",
                           r.from_s, r.to_s);
      }
    }
    if (!errors.empty()) {
      std::sort(errors.begin(), errors.end());
      const std::size_t n = errors.size();
      const double median = n % 2 == 1 ? errors[n / 2] : 0.5 * (errors[n / 2 - 1] + errors[n / 2]);
      out += fmt::format("  horizontal: median {:.3f} m, max {:.3f} m over {} windows\n", median,
                         errors.back(), n);
    }
  }
  if (s.camera) {
    const vision::VisualWindowCounters& v = s.visual;
    out += fmt::format(
        "camera: {} frames read, {} fed ({} refused, {} before the estimator had attitude, {} "
        "after the IMU), {} keyframes; landmarks {} created, {} triangulated ({} refused), {} "
        "removed; {} observations, {} outliers; td {:+.4f} s "
        "(exposure = stamp + td)\n",
        s.frames_read, s.frames_fed, v.frames_refused, v.frames_before_states, s.frames_not_reached,
        v.keyframes, v.landmarks_created, v.landmarks_triangulated, v.triangulations_refused,
        v.landmarks_removed, v.observations_added, v.outliers_removed, s.td_s);
  }
  out += fmt::format("Graph: {} solves ({} over the time budget), max {:.1f} ms\n", s.graph.solves,
                     s.graph.solves_over_time, s.graph.max_solve_time_s * 1e3);
  out += fmt::format("Time: read {:.2f} s, estimator {:.2f} s, total {:.2f} s\n", s.read_s,
                     s.solve_s, s.total_s);
  return out;
}

}  // namespace gici::pos
