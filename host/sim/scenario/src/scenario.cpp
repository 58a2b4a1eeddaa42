#include "gici/scenario/scenario.hpp"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <span>

#include <fmt/format.h>

#include "gici/core/constants.hpp"
#include "gici/estimator/gnss/ephemeris_store.hpp"
#include "gici/rinex/nav_reader.hpp"
#include "gici/rinex/writer.hpp"
#include "gici/scenario/camera_files.hpp"
#include "gici/scenario/products.hpp"
#include "gici/scenario/random.hpp"
#include "gici/solution/pos_file.hpp"

namespace gici::scenario {
namespace {

struct FileCloser {
  void operator()(std::FILE* f) const noexcept {
    if (f != nullptr)
      std::fclose(f);
  }
};
using File = std::unique_ptr<std::FILE, FileCloser>;

Result<File> open_out(const std::string& path) {
  File f(std::fopen(path.c_str(), "wb"));
  if (!f)
    return make_error(Errc::kIo, "{}: cannot create", path);
  return f;
}

Status write_all(std::FILE* f, const std::string& text, const std::string& path) {
  if (std::fwrite(text.data(), 1, text.size(), f) != text.size())
    return make_error(Errc::kIo, "{}: write failed", path);
  return Status::success();
}

rinex::ObsHeader obs_header(const std::vector<SignalSet>& sets, const std::string& marker,
                            const Eigen::Vector3d& approx, GpsTime first, double interval) {
  rinex::ObsHeader h;
  h.version = 3.04;
  h.system = 'M';
  h.station.marker_name = marker;
  h.station.receiver_type = "GICI-SIM";
  h.station.antenna_type = "SIM_ISOTROPIC   NONE";
  h.station.approx_position_ecef_m = std::array<double, 3>{approx.x(), approx.y(), approx.z()};
  for (const SignalSet& s : sets) {
    auto& types = h.types[static_cast<std::size_t>(s.system)];
    for (const SignalCode code : s.signals) {
      for (const ObservationKind kind : {ObservationKind::kCode, ObservationKind::kPhase,
                                         ObservationKind::kDoppler, ObservationKind::kSnr}) {
        rinex::ObsTypeEntry e;
        const ObservationType type{kind, code};
        const ShortText text = to_rinex(type);
        for (std::size_t i = 0; i < 3 && i < text.size; ++i)
          e.code[i] = text.chars[i];
        e.type = type;
        types.push_back(e);
      }
    }
  }
  h.first_obs = first;
  h.time_system = "GPS";
  h.interval_s = interval;
  h.signal_strength_unit = "DBHZ";
  return h;
}

Status check_camera_scene(const ScenarioConfig& config) {
  const CameraSceneConfig& c = config.camera;
  if (!c.landmarks)
    return Status::success();
  if (config.camera_rate_hz <= 0.0)
    return make_error(Errc::kInvalidArgument,
                      "camera landmarks need a camera rate (camera rate_hz > 0)");
  GICI_RETURN_IF_ERROR(c.intrinsics.validate());
  const Eigen::Matrix3d& r = c.mount.r_bc;
  if (!((r.transpose() * r - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() < 1e-6 &&
        r.determinant() > 0.0))
    return make_error(Errc::kInvalidArgument,
                      "camera mount r_bc is not a rotation (orthonormal to 1e-6, determinant +1)");
  if (!(c.min_depth_m > 0.0 && c.max_depth_m > c.min_depth_m))
    return make_error(Errc::kOutOfRange, "camera depth range [{}, {}] m: need 0 < min < max",
                      c.min_depth_m, c.max_depth_m);
  if (!(c.pixel_sigma_px >= 0.0 && c.pixel_sigma_px <= 10.0))
    return make_error(Errc::kOutOfRange, "camera pixel_sigma_px {} outside 0 .. 10 px",
                      c.pixel_sigma_px);
  if (!(std::abs(c.td_s) <= 0.5))
    return make_error(Errc::kOutOfRange, "camera td_s {} outside -0.5 .. 0.5 s", c.td_s);
  return Status::success();
}

// landmarks.csv and features.csv (camera_files.hpp): the field along the
// drive, and per frame every landmark seen from the truth pose at the
// frame's stamp + td, its pixel with noise.
Status write_camera_scene(const ScenarioConfig& config, const Trajectory& tr,
                          std::span<const GpsTime> stamps, const std::string& landmarks_path,
                          const std::string& features_path) {
  const CameraSceneConfig& c = config.camera;
  auto field = make_landmark_field(tr, c.field);
  if (!field.ok())
    return field.error();
  auto lf = open_out(landmarks_path);
  if (!lf.ok())
    return lf.error();
  std::string text = fmt::format("# gici-sim landmarks: the field along the drive, ECEF (m)\n{}\n",
                                 kLandmarksHeader);
  for (const Landmark& l : *field)
    text += format_landmark_line(l);
  GICI_RETURN_IF_ERROR(write_all(lf->get(), text, landmarks_path));

  auto ff = open_out(features_path);
  if (!ff.ok())
    return ff.error();
  text = fmt::format(
      "# gici-sim features: every landmark seen per frame; stamp = exposure mid (GPS time), the "
      "view at stamp + td ({} s); pixel noise {} px; pixel through the lens distortion, x, y its "
      "normalised undistorted coordinates\n{}\n",
      c.td_s, c.pixel_sigma_px, kFeaturesHeader);
  RenderConfig visibility;
  visibility.min_depth_m = c.min_depth_m;
  visibility.max_depth_m = c.max_depth_m;
  Rng rng(config.seed, "camera pixels");
  std::vector<VisibleLandmark> seen;
  seen.reserve(field->size());
  for (std::size_t k = 0; k < stamps.size(); ++k) {
    const double t_s = (stamps[k] - config.start).to_seconds() + c.td_s;
    observe_landmarks(c.intrinsics, c.mount, visibility, *field, tr.at(t_s), seen);
    for (const VisibleLandmark& v : seen) {
      FeatureObservation o;
      o.stamp = stamps[k];
      o.frame = k;
      o.id = v.id;
      o.pixel = v.pixel;
      if (c.pixel_sigma_px > 0.0) {
        o.pixel.x() += rng.normal(c.pixel_sigma_px);
        o.pixel.y() += rng.normal(c.pixel_sigma_px);
      }
      o.xy = c.intrinsics.undistort(o.pixel);
      text += format_feature_line(o);
    }
    if (text.size() > (1U << 20)) {
      GICI_RETURN_IF_ERROR(write_all(ff->get(), text, features_path));
      text.clear();
    }
  }
  return write_all(ff->get(), text, features_path);
}

}  // namespace

Result<ScenarioSummary> run_scenario(const ScenarioConfig& config, const std::string& out_dir,
                                     const Progress& progress,
                                     const RoverEpochHook& on_rover_epoch) {
  if (config.camera_rate_hz != 0.0 &&
      !(config.camera_rate_hz >= 1.0 && config.camera_rate_hz <= 40.0))
    return make_error(Errc::kOutOfRange, "camera rate {} Hz outside 1 .. 40 Hz (0: no camera)",
                      config.camera_rate_hz);
  if (!(config.camera_exposure_ms >= 0.1 && config.camera_exposure_ms <= 20.0))
    return make_error(Errc::kOutOfRange, "camera exposure {} ms outside 0.1 .. 20 ms",
                      config.camera_exposure_ms);
  GICI_RETURN_IF_ERROR(check_camera_scene(config));
  if (!(config.gnss_interval_s >= 0.05 && config.gnss_interval_s <= 60.0))
    return make_error(Errc::kOutOfRange, "gnss interval {} s outside 0.05 .. 60 s",
                      config.gnss_interval_s);
  if (config.start.ns() % kNsPerSecond != 0)
    return make_error(Errc::kInvalidArgument, "the start time must be a whole GPS second");
  auto trajectory = Trajectory::create(config.trajectory);
  if (!trajectory.ok())
    return trajectory.error();
  auto nav = rinex::read_nav_file(config.nav_file);
  if (!nav.ok())
    return nav.error();

  // Satellites of the systems asked for that have an ephemeris at the start.
  gnss::EphemerisStore store(64);
  store.add_all(nav->data);
  std::vector<SatId> sats;
  std::vector<SignalSet> signals;
  for (const SignalSet& s : default_signal_sets())
    if (config.systems.find(rinex_letter(s.system)) != std::string::npos)
      signals.push_back(s);
  for (const KeplerEphemeris& e : nav->data.kepler) {
    const bool wanted = std::any_of(signals.begin(), signals.end(),
                                    [&](const SignalSet& s) { return s.system == e.sat.system; });
    if (wanted && store.select_kepler(e.sat, config.start) != nullptr)
      sats.push_back(e.sat);
  }
  std::sort(sats.begin(), sats.end());
  sats.erase(std::unique(sats.begin(), sats.end()), sats.end());
  // Only the systems with satellites go into the observation headers.
  std::erase_if(signals, [&](const SignalSet& set) {
    return std::none_of(sats.begin(), sats.end(),
                        [&](SatId sat) { return sat.system == set.system; });
  });
  if (sats.size() < 5)
    return make_error(Errc::kOutOfRange,
                      "{}: only {} satellites of systems {} have an ephemeris valid at the start "
                      "time (the start must fall inside the file's validity)",
                      config.nav_file, sats.size(), config.systems);
  std::optional<KlobucharParams> iono = nav->data.iono_utc.gps_klobuchar;
  if (!iono)
    iono = nav->data.iono_utc.qzss_klobuchar;

  std::error_code ec;
  std::filesystem::create_directories(out_dir, ec);
  if (ec)
    return make_error(Errc::kIo, "{}: cannot create the folder: {}", out_dir, ec.message());
  const auto path = [&](const char* name) {
    return (std::filesystem::path(out_dir) / name).string();
  };

  ScenarioSummary summary;
  summary.duration_s = trajectory->duration_s();
  const EnuFrame start_frame(config.trajectory.start);
  summary.base_position_ecef_m = start_frame.to_ecef(config.base_offset_enu_m);

  // IMU and truth at the IMU rate.
  const ImuSimOutput imu = simulate_imu(*trajectory, config.start, config.imu, config.seed);
  summary.imu = imu.draws;
  summary.imu_samples = imu.samples.size();
  {
    auto f = open_out(path("imu.csv"));
    if (!f.ok())
      return f.error();
    std::string text =
        "# gici IMU CSV: gps_week,gps_tow_s,ax,ay,az (m/s^2, specific force),gx,gy,gz (rad/s), "
        "body FRD\n"
        "# source: gici-sim (simulated BMI088-class IMU)\n"
        "gps_week,gps_tow_s,ax_m_s2,ay_m_s2,az_m_s2,gx_rad_s,gy_rad_s,gz_rad_s\n";
    for (const SimImuSample& s : imu.samples) {
      text += fmt::format("{},{:.6f},{:.8f},{:.8f},{:.8f},{:.10f},{:.10f},{:.10f}\n", s.time.week(),
                          s.time.tow_s(), s.accel_m_s2.x(), s.accel_m_s2.y(), s.accel_m_s2.z(),
                          s.gyro_rad_s.x(), s.gyro_rad_s.y(), s.gyro_rad_s.z());
      if (text.size() > (1U << 20)) {
        GICI_RETURN_IF_ERROR(write_all(f->get(), text, path("imu.csv")));
        text.clear();
      }
    }
    GICI_RETURN_IF_ERROR(write_all(f->get(), text, path("imu.csv")));
  }
  if (progress)
    progress(0.2);
  {
    solution::PosHeader ph;
    ph.program = "gici-sim";
    ph.pos_mode = "Truth (simulated rover antenna)";
    ph.obs_start = config.start;
    ph.obs_end = config.start + Duration::from_seconds(trajectory->duration_s());
    solution::PosFormat pf;
    pf.coordinates = solution::PosCoordinates::kLlh;
    pf.time_format = solution::PosTimeFormat::kCalendar;
    pf.velocity = true;
    pf.time_decimals = 3;
    auto pos = solution::PosFileWriter::open(path("truth.pos"), ph, pf);
    if (!pos.ok())
      return pos.error();
    auto csv = open_out(path("truth.csv"));
    if (!csv.ok())
      return csv.error();
    std::string text =
        "# gici-sim truth of the IMU (body origin): GPS week, seconds of week, ECEF position (m), "
        "ECEF velocity (m/s), roll/pitch/yaw of the body FRD against local NED (deg), WGS 84 "
        "latitude/longitude (deg) and height (m), NED velocity (m/s)\n"
        "gps_week,gps_tow_s,x_m,y_m,z_m,vx_m_s,vy_m_s,vz_m_s,roll_deg,pitch_deg,yaw_deg,lat_deg,"
        "lon_deg,h_m,vn_m_s,ve_m_s,vd_m_s\n";
    for (std::size_t k = 0; k < trajectory->grid_size(); ++k) {
      const TruthState s = trajectory->grid(k);
      const GpsTime t = imu.samples[k].time;
      text += fmt::format(
          "{},{:.6f},{:.4f},{:.4f},{:.4f},{:.5f},{:.5f},{:.5f},{:.6f},{:.6f},{:.6f},{:.10f},{:.10f}"
          ","
          "{:.4f},{:.5f},{:.5f},{:.5f}\n",
          t.week(), t.tow_s(), s.p_ecef_m.x(), s.p_ecef_m.y(), s.p_ecef_m.z(), s.v_ecef_m_s.x(),
          s.v_ecef_m_s.y(), s.v_ecef_m_s.z(), s.roll_rad * kRadToDeg, s.pitch_rad * kRadToDeg,
          s.yaw_rad * kRadToDeg, s.llh.lat_rad * kRadToDeg, s.llh.lon_rad * kRadToDeg, s.llh.h_m,
          s.v_ned_m_s.x(), s.v_ned_m_s.y(), s.v_ned_m_s.z());
      if (text.size() > (1U << 20)) {
        GICI_RETURN_IF_ERROR(write_all(csv->get(), text, path("truth.csv")));
        text.clear();
      }
      NavSolution sol;
      sol.time = t;
      sol.quality = SolutionQuality::kFix;
      sol.position_ecef_m = s.point_ecef_m(config.lever_arm_b_m);
      sol.velocity_ecef_m_s = s.point_velocity_ecef_m_s(config.lever_arm_b_m);
      sol.num_satellites = 0;
      GICI_RETURN_IF_ERROR(pos->write(sol));
    }
    GICI_RETURN_IF_ERROR(write_all(csv->get(), text, path("truth.csv")));
    GICI_RETURN_IF_ERROR(pos->close());
  }
  if (progress)
    progress(0.4);

  // GNSS rover and base.
  SceneProfile open_sky;
  GnssReceiverSim rover("rover", store, iono, sats, signals, config.gnss, config.rover_clock,
                        config.scene, config.seed);
  GnssReceiverSim base("base", store, iono, sats, signals, config.gnss, config.base_clock, open_sky,
                       config.seed);
  const Trajectory& tr = *trajectory;
  const Eigen::Vector3d lever = config.lever_arm_b_m;
  const GpsTime t0 = config.start;
  const AntennaAt rover_at = [&](GpsTime t) {
    const TruthState s = tr.at((t - t0).to_seconds());
    AntennaState a;
    a.p_ecef_m = s.point_ecef_m(lever);
    a.heading_rad = s.yaw_rad;
    a.distance_m = s.distance_m;
    a.t_s = (t - t0).to_seconds();
    return a;
  };
  const Eigen::Vector3d base_p = summary.base_position_ecef_m;
  const AntennaAt base_at = [&](GpsTime t) {
    AntennaState a;
    a.p_ecef_m = base_p;
    a.t_s = (t - t0).to_seconds();
    return a;
  };
  const auto interval = Duration::from_seconds(config.gnss_interval_s);
  const auto n_epochs =
      static_cast<std::int64_t>(std::floor(tr.duration_s() / config.gnss_interval_s + 1e-9)) + 1;
  // Epochs whose true reception time would fall outside the trajectory are left out.
  const double margin_s = 1e-3;
  auto first_rover = t0;
  while (
      (first_rover - Duration::from_seconds(config.rover_clock.initial_bias_s) - t0).to_seconds() <
      0.0)
    first_rover = first_rover + interval;
  auto rover_writer = rinex::ObsWriter::create(
      path("rover.obs"),
      obs_header(signals, "ROVER", rover_at(t0).p_ecef_m, first_rover, config.gnss_interval_s));
  if (!rover_writer.ok())
    return rover_writer.error();
  auto base_writer = rinex::ObsWriter::create(
      path("base.obs"), obs_header(signals, "BASE", base_p, t0, config.gnss_interval_s));
  if (!base_writer.ok())
    return base_writer.error();
  auto epoch = std::make_unique<ObsEpoch>();
  for (std::int64_t n = 0; n < n_epochs; ++n) {
    const GpsTime tag = t0 + interval * n;
    GICI_RETURN_IF_ERROR(base.simulate(tag, base_at, *epoch, nullptr));
    if (epoch->num_sats > 0) {
      GICI_RETURN_IF_ERROR((*base_writer)->write_epoch(*epoch));
      ++summary.base_epochs;
    }
    if (tag < first_rover)
      continue;
    // The rover's true reception time must lie inside the trajectory.
    const double bias_guess =
        rover.clock_bias_s() == 0.0 ? config.rover_clock.initial_bias_s : rover.clock_bias_s();
    if ((tag - t0).to_seconds() - bias_guess > tr.duration_s() - margin_s)
      break;
    EpochCounts counts;
    GICI_RETURN_IF_ERROR(rover.simulate(tag, rover_at, *epoch, &counts));
    summary.rover_counts.push_back(counts);
    if (on_rover_epoch)
      on_rover_epoch(*epoch, rover);
    if (epoch->num_sats > 0) {
      GICI_RETURN_IF_ERROR((*rover_writer)->write_epoch(*epoch));
      ++summary.rover_epochs;
    }
    if (progress && n % 30 == 0)
      progress(0.4 + 0.6 * static_cast<double>(n) / static_cast<double>(n_epochs));
  }
  GICI_RETURN_IF_ERROR((*rover_writer)->close());
  GICI_RETURN_IF_ERROR((*base_writer)->close());

  // The ephemerides used, in satellite and time order.
  NavData used;
  used.iono_utc = nav->data.iono_utc;
  for (const GnssReceiverSim* r : {&rover, &base})
    for (const KeplerEphemeris* e : r->used_ephemerides())
      used.kepler.push_back(*e);
  std::sort(used.kepler.begin(), used.kepler.end(), [](const auto& a, const auto& b) {
    return a.sat != b.sat ? a.sat < b.sat : (a.toe != b.toe ? a.toe < b.toe : a.source < b.source);
  });
  used.kepler.erase(std::unique(used.kepler.begin(), used.kepler.end(),
                                [](const auto& a, const auto& b) {
                                  return a.sat == b.sat && a.toe == b.toe && a.source == b.source &&
                                         a.iode == b.iode;
                                }),
                    used.kepler.end());
  summary.ephemerides = used.kepler.size();
  GICI_RETURN_IF_ERROR(rinex::write_nav_file(path("nav.rnx"), used));
  // Precise products of the same orbits and clocks, for PPP.
  GICI_RETURN_IF_ERROR(write_precise_products(store, sats, t0,
                                              t0 + Duration::from_seconds(tr.duration_s()),
                                              path("sim.sp3"), path("sim.clk")));

  if (config.camera_rate_hz > 0.0) {
    // The board triggers the camera on the GPS grid from the start: frame k's
    // exposure begins at t0 + k / rate (ns-exact), while inside the drive.
    auto f = open_out(path("camera.csv"));
    if (!f.ok())
      return f.error();
    std::string text = fmt::format(
        "# gici camera frames: exposure start of each frame (the trigger to the MT9V034, "
        "752x480 GREY, snapshot mode), {} Hz, exposure {} ms\n"
        "gps_week,gps_tow_s\n",
        config.camera_rate_hz, config.camera_exposure_ms);
    const double last_s = tr.duration_s() - 1.0;  // the frame's readout inside the IMU log
    const std::int64_t half_exposure_ns = std::llround(config.camera_exposure_ms * 0.5e6);
    std::vector<GpsTime> stamps;  // exposure mid of each frame
    for (std::int64_t k = 0;; ++k) {
      const std::int64_t offset_ns = static_cast<std::int64_t>(
          std::llround(static_cast<double>(k) * 1e9 / config.camera_rate_hz));
      if (static_cast<double>(offset_ns) * 1e-9 > last_s)
        break;
      const GpsTime t = t0 + Duration::from_ns(offset_ns);
      text += fmt::format("{},{:.9f}\n", t.week(), t.tow_s());
      stamps.push_back(t + Duration::from_ns(half_exposure_ns));
    }
    GICI_RETURN_IF_ERROR(write_all(f->get(), text, path("camera.csv")));
    if (config.camera.landmarks)
      GICI_RETURN_IF_ERROR(
          write_camera_scene(config, tr, stamps, path("landmarks.csv"), path("features.csv")));
    auto m = open_out(path("replay.yaml"));
    if (!m.ok())
      return m.error();
    GICI_RETURN_IF_ERROR(write_all(
        m->get(),
        fmt::format("# gici-sim replay manifest (gici-fw --replay DIR)\nobs: rover.obs\nnav: "
                    "nav.rnx\nimu: imu.csv\ncamera: camera.csv\ncamera_exposure_ms: {}\n"
                    "camera_seed: {}\n",
                    config.camera_exposure_ms, config.seed),
        path("replay.yaml")));
  }
  {
    auto f = open_out(path("scenario.yaml"));
    if (!f.ok())
      return f.error();
    GICI_RETURN_IF_ERROR(
        write_all(f->get(), format_scenario_yaml(config, &imu.draws), path("scenario.yaml")));
  }
  if (progress)
    progress(1.0);
  return summary;
}

}  // namespace gici::scenario
