// The camera in gici-fw's replay, and an IMU at 1 kHz.
//
// What is simulated: gici-sim drives (seed 3; real GPS/Galileo/QZSS orbits
// from the Kamakura navigation file, code noise and multipath, a BMI088-class
// IMU) with a camera: camera.csv lists each frame's exposure start on the GPS
// grid (the board's trigger), and the replay renders the frames with the
// MT9V034 register model (its checkerboard test pattern, 752x480 GREY) in
// snapshot mode, read through the driver, the capture's buffers, the camera
// thread and the frontend thread. The frame times of camera.csv are the
// independent truth of the frontend's exposure-mid times.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include "../../support/gici_test_emulator.hpp"
#include "gici/core/constants.hpp"
#include "gici/core/firmware_config.hpp"
#include "gici/core/logging.hpp"
#include "gici/fw/firmware.hpp"
#include "gici/replay/camera_replay.hpp"
#include "gici/replay/replay_manifest.hpp"
#include "gici/rinex/obs_reader.hpp"
#include "gici/scenario/scenario.hpp"

namespace gici::fw {
namespace {

namespace fs = std::filesystem;

const std::string kGiciSim =
    gici::test::emulator_prefix() + std::string(GICI_BINARY_DIR) + "/tools/sim/gici-sim";

int run_command(const std::string& command) {
  const int status = std::system((command + " > /dev/null 2>&1").c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

fs::path temp_dir(const std::string& name) {
  return fs::temp_directory_path() / ("gici_fw_camera_" + std::to_string(::getpid()) + "_" + name);
}

// gici-sim's default 220 s drive with a 20 Hz camera (4 ms exposure).
const fs::path& camera_folder() {
  static const fs::path dir = [] {
    const fs::path d = temp_dir("sim");
    fs::remove_all(d);
    EXPECT_EQ(run_command(kGiciSim + " --seed 3 --camera-rate 20 -o " + d.string()), 0) << kGiciSim;
    return d;
  }();
  return dir;
}

// The same recording with its own replay.yaml: `camera` false leaves the
// camera out; `faults` are replay.yaml fault lines.
fs::path variant(const std::string& name, bool camera, const std::string& faults) {
  const fs::path sim = camera_folder();
  const fs::path d = temp_dir(name);
  fs::remove_all(d);
  fs::create_directories(d);
  fs::copy_file(sim / "scenario.yaml", d / "scenario.yaml");  // lever arm, NHC
  std::ofstream out(d / "replay.yaml");
  out << "obs: " << (sim / "rover.obs").string() << "\n"
      << "nav: " << (sim / "nav.rnx").string() << "\n"
      << "imu: " << (sim / "imu.csv").string() << "\n";
  if (camera)
    out << "camera: " << (sim / "camera.csv").string() << "\ncamera_exposure_ms: 4\n";
  if (!faults.empty())
    out << "faults:\n" << faults;
  return d;
}

// The visual frontend is off here: these tests are about the camera stage
// (triggers, stamps, drops) over the 220 s drive, which the frontend would
// make several times slower; the 60 s drive below runs it.
FirmwareConfig folder_config(const fs::path& dir) {
  FirmwareConfig cfg;
  cfg.replay.path = dir.string();
  cfg.camera.frontend = false;
  cfg.threads.receiver.priority = 0;  // tests run with normal scheduling
  cfg.threads.estimator.priority = 0;
  cfg.threads.exporter.priority = 0;
  cfg.threads.imu.priority = 0;
  cfg.logging.level = log::Level::kError;
  return cfg;
}

struct CameraRun {
  FirmwareReport report;
  std::vector<NavEpoch> nav;
  std::vector<CameraFrameRecord> frames;
};

CameraRun run_to_end(const FirmwareConfig& cfg) {
  auto fw = Firmware::create(cfg, "");
  EXPECT_TRUE(fw.ok()) << (fw.ok() ? "" : fw.error().message());
  if (!fw.ok())
    return {};
  const Status run = (*fw)->run();
  EXPECT_TRUE(run.ok()) << (run.ok() ? "" : run.error().message());
  return {(*fw)->report(), (*fw)->navigation(), (*fw)->camera_frames()};
}

// Every navigation epoch equal, bit for bit.
void expect_same_navigation(const std::vector<NavEpoch>& a, const std::vector<NavEpoch>& b) {
  ASSERT_EQ(a.size(), b.size());
  ASSERT_FALSE(a.empty());
  std::size_t differing = 0;
  for (std::size_t k = 0; k < a.size(); ++k) {
    if (a[k].time != b[k].time || a[k].status != b[k].status ||
        a[k].antenna_position_ecef_m != b[k].antenna_position_ecef_m ||
        a[k].velocity_ecef_m_s != b[k].velocity_ecef_m_s)
      ++differing;
  }
  EXPECT_EQ(differing, 0u);
}

// The first observation epoch: fault times count from it.
GpsTime first_epoch() {
  auto reader = rinex::ObsReader::open((camera_folder() / "rover.obs").string());
  EXPECT_TRUE(reader.ok());
  auto epoch = std::make_unique<ObsEpoch>();
  if (reader.ok()) {
    auto more = (*reader)->read_epoch(*epoch);
    EXPECT_TRUE(more.ok() && *more);
  }
  return epoch->time;
}

replay::CameraSchedule schedule() {
  auto s = replay::load_camera_times((camera_folder() / "camera.csv").string());
  EXPECT_TRUE(s.ok()) << (s.ok() ? "" : s.error().message());
  return s.ok() ? *s : replay::CameraSchedule{};
}

TEST(CameraReplay, GivenABadCameraCsvThenTheErrorNamesTheFileTheLineAndTheReason) {
  const fs::path d = temp_dir("csv");
  fs::remove_all(d);
  fs::create_directories(d);
  const auto load = [&](const std::string& name, const std::string& text) {
    const fs::path f = d / name;
    std::ofstream(f) << text;
    auto r = replay::load_camera_times(f.string());
    return r.ok() ? std::string("ok") : std::string(r.error().message());
  };
  EXPECT_EQ(load("good.csv", "# c\ngps_week,gps_tow_s\n2176,10.5\n2176,10.55\n"), "ok");
  EXPECT_NE(load("nohdr.csv", "2176,10.5\n").find("nohdr.csv:1: expected the header"),
            std::string::npos);
  EXPECT_NE(load("order.csv", "gps_week,gps_tow_s\n2176,10.5\n2176,10.5\n")
                .find("order.csv:3: frame time not after the previous one"),
            std::string::npos);
  EXPECT_NE(load("num.csv", "gps_week,gps_tow_s\n2176,ten\n").find("num.csv:2: not 'gps_week"),
            std::string::npos);
  EXPECT_NE(load("empty.csv", "gps_week,gps_tow_s\n").find("empty.csv: no frames"),
            std::string::npos);
  // A week whose time in ns would overflow (found by camera_times_fuzz).
  EXPECT_NE(load("week.csv", "gps_week,gps_tow_s\n216802726,0.1\n")
                .find("week.csv:2: GPS week 216802726 outside 0..9999"),
            std::string::npos);
}

TEST(CameraReplay, GivenCameraKeysAndACameraDropThenTheManifestCarriesThem) {
  auto set = replay::parse_replay_manifest(
      "obs: a.obs\nnav: b.rnx\ncamera: c.csv\ncamera_exposure_ms: 2.5\ncamera_seed: 9\n"
      "faults:\n  - camera_drop: {from: 10, to: 20, probability: 0.5, seed: 7}\n",
      "replay.yaml", "/d");
  ASSERT_TRUE(set.ok()) << set.error().message();
  EXPECT_EQ(set->camera, "/d/c.csv");
  EXPECT_DOUBLE_EQ(set->camera_exposure_ms, 2.5);
  EXPECT_EQ(set->camera_seed, 9u);
  ASSERT_EQ(set->faults.size(), 1u);
  EXPECT_EQ(set->faults[0].kind, replay::FaultKind::kCameraDrop);
  EXPECT_DOUBLE_EQ(set->faults[0].probability, 0.5);
  EXPECT_EQ(set->faults[0].seed, 7u);
  auto bad = replay::parse_replay_manifest(
      "obs: a.obs\nnav: b.rnx\nfaults:\n  - camera_drop: {from: 10, to: 20, probability: 1.5}\n",
      "replay.yaml", "/d");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message().find("replay.yaml:4: camera_drop: probability 1.5"),
            std::string::npos)
      << bad.error().message();
  auto exposure = replay::parse_replay_manifest("obs: a\nnav: b\ncamera_exposure_ms: 50\n",
                                                "replay.yaml", "/d");
  ASSERT_FALSE(exposure.ok());
  EXPECT_NE(exposure.error().message().find("replay.yaml:3: 'camera_exposure_ms' 50"),
            std::string::npos);
}

TEST(FirmwareCamera, GivenA20HzCameraThenEveryFrameReachesTheFrontendAtItsExposureMid) {
  const CameraRun r = run_to_end(folder_config(camera_folder()));
  const replay::CameraSchedule s = schedule();
  const CameraReport& c = r.report.camera;
  ASSERT_TRUE(c.present);
  // 220 s drive, frames while the IMU log lasts (gici-sim stops 1 s early).
  ASSERT_EQ(s.exposure_start.size(), 4380u - 2u);
  EXPECT_EQ(c.scheduled, s.exposure_start.size());
  EXPECT_EQ(c.triggered, c.scheduled);
  EXPECT_EQ(c.reader.frames, c.scheduled);
  EXPECT_EQ(c.sink.taken, c.scheduled);
  EXPECT_EQ(c.lost_link + c.capture_dropped + c.reader.dropped_sensor + c.reader.dropped_ring_full +
                c.sink.dropped_late,
            0u);
  EXPECT_EQ(c.driver_state, "running");
  EXPECT_EQ(c.driver.faulty_checks, 0u);
  ASSERT_EQ(r.frames.size(), s.exposure_start.size());
  // Exposure-mid against camera.csv: the spacing of the frames' exposure-mid
  // board times is that of the listed trigger times (to the ns rounding); the
  // frontend checked each one against its trigger plus half the exposure
  // (126 rows x 846 px / 26.6 MHz = 4.007 ms) too (mid_errors).
  std::size_t off = 0;
  for (std::size_t k = 0; k < r.frames.size(); ++k) {
    const std::int64_t from_first_ns = r.frames[k].exposure_mid_ns - r.frames[0].exposure_mid_ns;
    const std::int64_t want_ns = (s.exposure_start[k] - s.exposure_start[0]).ns();
    if (std::llabs(from_first_ns - want_ns) > 2 || r.frames[k].sequence != k)
      ++off;
  }
  EXPECT_EQ(off, 0u);
  EXPECT_EQ(c.mid_errors, 0u);
  // The test pattern at 4 ms of the model's 10 ms reference exposure: squares
  // of 16 and 80 (half each, the first 8 pixels carry the frame counter).
  EXPECT_NEAR(c.mean_intensity, 48.0, 0.1);
  std::printf("camera 20 Hz: %llu frames, ring high water %zu of %zu, mean intensity %.2f\n",
              static_cast<unsigned long long>(c.sink.taken), c.ring_high_water, c.ring_capacity,
              c.mean_intensity);
}

// GIVEN the drive with its camera WHEN 30 s of frames are lost on the link
// (every one) and 20 s more with probability 0.5 (seed 7) THEN each lost
// frame is counted as lost on the link and seen by the camera thread as a
// sequence gap, no frame is dropped for any other cause, and the navigation
// is bit for bit that of the same recording without a camera.
TEST(FirmwareCamera, GivenCameraDropFaultsThenDropsAreCountedByCauseAndNavigationIsUnaffected) {
  const CameraRun r = run_to_end(
      folder_config(variant("drop", true,
                            "  - camera_drop: {from: 60, to: 90}\n"
                            "  - camera_drop: {from: 120, to: 140, probability: 0.5, seed: 7}\n")));
  const CameraRun without = run_to_end(folder_config(variant("none", false, "")));
  const replay::CameraSchedule s = schedule();
  // The frames in the windows, from camera.csv (fault times count from the
  // first observation epoch).
  const GpsTime zero = first_epoch();
  std::size_t in_full = 0, in_half = 0;
  for (const GpsTime& t : s.exposure_start) {
    const double since_s = (t - zero).to_seconds();
    in_full += since_s >= 60.0 && since_s < 90.0;
    in_half += since_s >= 120.0 && since_s < 140.0;
  }
  ASSERT_EQ(in_full, 600u);
  ASSERT_EQ(in_half, 400u);
  const CameraReport& c = r.report.camera;
  ASSERT_TRUE(c.present);
  EXPECT_GT(c.lost_link, in_full + in_half / 4);  // about 200 of the 400
  EXPECT_LT(c.lost_link, in_full + 3 * in_half / 4);
  EXPECT_EQ(c.reader.dropped_sensor, c.lost_link);
  EXPECT_EQ(c.triggered + c.lost_link, c.scheduled);
  EXPECT_EQ(c.sink.taken, c.triggered);
  EXPECT_EQ(c.capture_dropped + c.reader.dropped_ring_full + c.sink.dropped_late, 0u);
  EXPECT_EQ(c.mid_errors, 0u);
  // The same seed loses the same frames.
  std::vector<bool> lost;
  replay::mark_lost_frames(s, zero, 60.0, 90.0, 1.0, 1, lost);
  replay::mark_lost_frames(s, zero, 120.0, 140.0, 0.5, 7, lost);
  std::size_t marked = 0;
  for (bool b : lost)
    marked += b;
  EXPECT_EQ(c.lost_link, marked);
  EXPECT_FALSE(without.report.camera.present);
  expect_same_navigation(r.nav, without.nav);
  EXPECT_EQ(r.report.nav.lc_status, "navigating");
  std::printf("camera_drop: %llu lost on the link (%zu in the full window, %zu in the half one)\n",
              static_cast<unsigned long long>(c.lost_link), in_full, in_half);
}

TEST(FirmwareCamera, GivenACameraDropWithoutACameraThenTheErrorNamesTheFault) {
  const fs::path d = variant("nocam", false, "  - camera_drop: {from: 60, to: 90}\n");
  auto fw = Firmware::create(folder_config(d), "");
  ASSERT_FALSE(fw.ok());
  EXPECT_NE(fw.error().message().find("camera_drop needs a camera stream"), std::string::npos)
      << fw.error().message();
  EXPECT_NE(fw.error().message().find("replay.yaml:5"), std::string::npos) << fw.error().message();
}

// GIVEN a 60 s drive with the IMU at 1 kHz, GNSS at 10 Hz and the camera at
// 20 Hz, the FIFO watermark at 5 ms WHEN it is replayed as fast as possible
// THEN the IMU, export, receiver and camera rings do not overflow and every
// IMU sample of the log is counted through the IMU ring and the navigation.
TEST(FirmwareCamera,
     GivenA1kHzImuWith10HzGnssAnd20HzCameraThenNoRingOverflowsAndEverySampleCounts) {
  const fs::path d = temp_dir("1khz");
  fs::remove_all(d);
  fs::create_directories(d);
  {
    std::ofstream sc(d / "short.yaml");
    sc << "trajectory:\n  segments:\n    - {kind: stop, duration_s: 25}\n"
          "    - {kind: accelerate, speed_m_s: 8}\n    - {kind: cruise, duration_s: 20}\n"
          "    - {kind: decelerate}\n    - {kind: stop, duration_s: 5}\n";
  }
  const fs::path out = d / "sim";
  ASSERT_EQ(run_command(kGiciSim + " --seed 3 -c " + (d / "short.yaml").string() +
                        " --imu-rate 1000 --gnss-rate 10 --camera-rate 20 -o " + out.string()),
            0);
  FirmwareConfig cfg = folder_config(out);
  cfg.replay.imu_watermark_ms = 5;
  cfg.camera.frontend = true;
  const CameraRun r = run_to_end(cfg);
  const FirmwareReport& rep = r.report;
  ASSERT_TRUE(rep.imu.present);
  EXPECT_NEAR(rep.replay.imu_rate_hz, 1000.0, 1e-6);
  EXPECT_NE(rep.replay.imu_model.find("watermark 5 frames"), std::string::npos)
      << rep.replay.imu_model;
  EXPECT_EQ(rep.ring_overflow, 0u);
  EXPECT_EQ(rep.imu.ring_overflow, 0u);
  EXPECT_EQ(rep.nav.export_ring_overflow, 0u);
  // (The PPS ring is left out: once the IMU log has ended, a max-speed
  // replay's PPS thread is no longer held to the IMU and runs the clock on
  // while the estimator drains the 10 Hz receiver backlog; the edges after
  // the recording overflow it, counted. Inside the drive every edge arrives:)
  EXPECT_GE(rep.nav.counts.pps_edges, 60u);
  EXPECT_GE(rep.nav.clock.paired_edges, 58u);
  EXPECT_EQ(rep.nav.clock.sequence_gaps, 0u);
  EXPECT_EQ(rep.camera.ring_overflow, 0u);
  EXPECT_EQ(rep.imu.reader.dropped_full, 0u);
  EXPECT_EQ(rep.imu.driver.fifo_overflows, 0u);
  EXPECT_EQ(rep.imu.driver.dropped_frames, 0u);
  // Every sample inside the log's window went through the ring to the navigation.
  const std::uint64_t in_window = rep.imu.reader.samples - rep.imu.reader.outside_window;
  EXPECT_EQ(rep.imu.ring_pushed, in_window);
  EXPECT_EQ(rep.nav.counts.imu_samples, in_window);
  EXPECT_EQ(rep.nav.counts.imu_refused, 0u);
  // The log's samples at 1 kHz over the drive, each one once.
  EXPECT_NEAR(static_cast<double>(in_window), static_cast<double>(rep.replay.imu_records), 2.0);
  EXPECT_EQ(rep.camera.sink.taken, rep.camera.scheduled);
  EXPECT_GE(rep.replay.epochs, 10u * 55u);
  // The visual frontend on every frame: the simulated MT9V034 renders a
  // checkerboard of 32 px squares moving (4, 1) px per frame (pattern seed
  // 3), corners everywhere. Measured: 150 features per frame, inlier ratio
  // 1.000, finished tracks 45.5 frames long.
  const CameraReport& c = rep.camera;
  ASSERT_TRUE(c.frontend);
  EXPECT_EQ(c.frontend_frames, c.sink.taken);
  EXPECT_EQ(c.frontend_errors, 0u);
  std::printf("%s", format_camera_report(c).c_str());
  EXPECT_GE(c.mean_features, 100.0);
  EXPECT_GT(c.inlier_ratio, 0.95);
  EXPECT_GT(c.keyframes, 0u);
  ASSERT_EQ(r.frames.size(), c.sink.taken);
  std::uint64_t tracked = 0;
  for (std::size_t k = 1; k < r.frames.size(); ++k)
    tracked += static_cast<std::uint64_t>(r.frames[k].tracked);
  EXPECT_GT(static_cast<double>(tracked) / static_cast<double>(r.frames.size() - 1), 90.0);
}

}  // namespace
}  // namespace gici::fw

namespace gici::fw {
namespace {

// What is simulated: gici-sim (seed 3) drives 3 s still, accelerates to
// 8 m/s, turns 90 deg right on a 40 m radius (11.5 deg/s), cruises, stops;
// with --landmarks it lays a landmark field on both sides of the road
// (landmarks.csv) and the replay's MT9V034 model renders it from the truth
// pose at each frame's exposure mid (a forward camera, 752x480, f 460 px,
// radial-tangential lens) instead of its checkerboard. The frontend runs on
// those pixels; once with the gyro-integrated rotation between frames handed
// over (camera.imu_rotation), once without.
struct SceneRun {
  CameraReport camera;
  double turn_tracked = 0.0;  // features carried over per frame inside the turn
  std::vector<CameraFrameRecord> frames;
};

SceneRun run_scene(const fs::path& folder, bool imu_rotation) {
  FirmwareConfig cfg = folder_config(folder);
  cfg.camera.frontend = true;
  cfg.camera.imu_rotation = imu_rotation;
  const CameraRun r = run_to_end(cfg);
  SceneRun out{r.report.camera, 0.0, r.frames};
  // The turn: 9.9 s .. 17.8 s after the first frame (the trajectory's
  // segments; the gyro z rate is above 0.15 rad/s there).
  if (r.frames.empty())
    return out;
  std::size_t n = 0;
  double sum = 0.0;
  for (const CameraFrameRecord& f : r.frames) {
    const double t = static_cast<double>(f.exposure_mid_ns - r.frames[0].exposure_mid_ns) * 1e-9;
    if (t >= 10.5 && t <= 17.5) {
      sum += f.tracked;
      ++n;
    }
  }
  out.turn_tracked = n > 0 ? sum / static_cast<double>(n) : 0.0;
  return out;
}

TEST(FirmwareCameraScene,
     GivenASimulatedFolderWithLandmarksThenTheFrontendTracksTheRenderedLandmarksThroughTheTurn) {
  const fs::path d = temp_dir("scene");
  fs::remove_all(d);
  fs::create_directories(d);
  {
    std::ofstream sc(d / "turn.yaml");
    sc << "trajectory:\n  segments:\n    - {kind: stop, duration_s: 3}\n"
          "    - {kind: accelerate, speed_m_s: 8}\n"
          "    - {kind: turn, angle_deg: 90, radius_m: 40}\n"
          "    - {kind: cruise, duration_s: 3}\n    - {kind: decelerate}\n"
          "    - {kind: stop, duration_s: 2}\n"
          "camera:\n  intrinsics: {k1: -0.25, k2: 0.06, p1: 0.0002, p2: -0.0001}\n";
  }
  const fs::path out = d / "sim";
  ASSERT_EQ(run_command(kGiciSim + " --seed 3 -c " + (d / "turn.yaml").string() +
                        " --camera-rate 20 --landmarks -o " + out.string()),
            0);
  const SceneRun with = run_scene(out, true);
  const SceneRun without = run_scene(out, false);
  std::printf("with the IMU rotation:\n%s  turn: %.1f features carried per frame\n",
              format_camera_report(with.camera).c_str(), with.turn_tracked);
  std::printf("without:\n%s  turn: %.1f features carried per frame\n",
              format_camera_report(without.camera).c_str(), without.turn_tracked);
  for (const SceneRun* r : {&with, &without}) {
    const CameraReport& c = r->camera;
    ASSERT_TRUE(c.present);
    ASSERT_TRUE(c.frontend);
    // Every frame drawn from the field, none refused; each one tracked.
    EXPECT_EQ(c.scene_rendered, c.scheduled);
    EXPECT_EQ(c.scene_refused, 0u);
    EXPECT_EQ(c.scene_landmarks, 186u);
    EXPECT_EQ(c.frontend_frames, c.scheduled);
    EXPECT_EQ(c.frontend_errors, 0u);
    // The background is the renderer's grey 90 with the corners on it.
    EXPECT_NEAR(c.mean_intensity, 90.0, 1.5);
    // Measured: 28.1 / 28.2 features per frame with / without the rotation;
    // inlier ratio 0.925 / 0.968; finished tracks 7.3 / 11.7 frames long.
    // The bounds sit below with room for the threads' timing (the frontend
    // sees the same frames; only the rotation's samples may differ).
    EXPECT_GT(c.mean_features, 20.0);
    EXPECT_GT(c.inlier_ratio, 0.85);
    EXPECT_GT(c.mean_track_length, 5.0);
  }
  EXPECT_TRUE(with.camera.imu_rotation);
  EXPECT_FALSE(without.camera.imu_rotation);
  // Every frame but the first (and one whose samples were not yet in the ring).
  EXPECT_GE(with.camera.rotation_frames, with.camera.scheduled - 3);
  // The turn's 11.5 deg/s at 20 Hz: 0.57 deg between frames.
  EXPECT_NEAR(with.camera.rotation_deg_max, 0.58, 0.05);
  // The navigation's gyro bias: on this short drive its estimate goes beyond
  // 5 deg/s after the turn (measured: 42 frames refused it), so the raw rates
  // are used; a refused bias is counted, never applied. The comparison with
  // the truth below holds either way.
  // Each rotation handed over against the truth: the camera's rotation
  // between the truth poses at the two frames' exposure mids (camera.csv's
  // trigger + half the 4.007 ms exposure), R_bc^T R_eb,cur^T R_eb,prev R_bc.
  {
    auto sc = scenario::load_scenario_yaml((out / "scenario.yaml").string());
    ASSERT_TRUE(sc.ok());
    auto tr = scenario::Trajectory::create(sc->trajectory);
    ASSERT_TRUE(tr.ok());
    auto times = replay::load_camera_times((out / "camera.csv").string());
    ASSERT_TRUE(times.ok());
    ASSERT_EQ(with.frames.size(), times->exposure_start.size());
    const Eigen::Matrix3d r_bc = sc->camera.mount.r_bc;
    const auto r_eb = [&](std::size_t k) {
      const double t_s = (times->exposure_start[k] - sc->start).to_seconds() + 2.0037e-3;
      return tr->at(t_s).r_eb;
    };
    double worst_deg = 0.0;
    double largest_deg = 0.0;
    std::size_t compared = 0;
    for (std::size_t k = 1; k < with.frames.size(); ++k) {
      const auto& v = with.frames[k].rotation_rad;
      const Eigen::Vector3d phi(v[0], v[1], v[2]);
      if (phi.norm() == 0.0)
        continue;
      const Eigen::Matrix3d handed = Eigen::AngleAxisd(phi.norm(), phi.normalized()).matrix();
      const Eigen::Matrix3d truth = r_bc.transpose() * r_eb(k).transpose() * r_eb(k - 1) * r_bc;
      const double err_deg = Eigen::AngleAxisd(handed * truth.transpose()).angle() * 180.0 / kPi;
      worst_deg = std::max(worst_deg, err_deg);
      largest_deg = std::max(largest_deg, Eigen::AngleAxisd(truth).angle() * 180.0 / kPi);
      ++compared;
    }
    std::printf("IMU rotation against the truth: %zu frames, worst %.4f deg (largest %.3f deg)\n",
                compared, worst_deg, largest_deg);
    EXPECT_GE(compared, with.frames.size() - 3);
    // Measured 0.017 deg worst: the raw gyro's turn-on bias (the navigation's
    // estimate was refused here, below) of a few mrad/s over 50 ms plus noise.
    EXPECT_LT(worst_deg, 0.03);
  }
  // Through the turn the rotation does not help on this scene: measured 29.5
  // features carried per frame with it, 34.3 without (the landmarks are
  // 6..25 m beside the road, so the translation moves them as much as the
  // turn does, and the rotation-only first guess is no nearer). Both keep
  // most of the ~37 features tracked there.
  EXPECT_GT(with.turn_tracked, 25.0);
  EXPECT_GT(without.turn_tracked, 25.0);
  fs::remove_all(d);
}

// GIVEN a folder with a landmark field but no scenario.yaml (the truth and
// the camera are not known), then one whose landmarks.csv has a bad line
// THEN the replay refuses to start and the error names the file.
TEST(FirmwareCameraScene, GivenALandmarkFieldWithoutItsScenarioOrWithABadLineThenTheErrorNamesIt) {
  const fs::path d = variant("scene_bad", true, "");
  fs::remove(d / "scenario.yaml");
  std::ofstream(d / "landmarks.csv") << "id,x_m,y_m,z_m\n1,-3961900,3349000,3698200\n";
  auto fw = Firmware::create(folder_config(d), "");
  ASSERT_FALSE(fw.ok());
  EXPECT_NE(fw.error().message().find("scenario.yaml: cannot open"), std::string::npos)
      << fw.error().message();
  fs::copy_file(camera_folder() / "scenario.yaml", d / "scenario.yaml");
  std::ofstream(d / "landmarks.csv") << "# field\nid,x_m,y_m,z_m\n1,-3961900,x,3698200\n";
  fw = Firmware::create(folder_config(d), "");
  ASSERT_FALSE(fw.ok());
  EXPECT_NE(fw.error().message().find("landmarks.csv:3: an id or an ECEF coordinate"),
            std::string::npos)
      << fw.error().message();
}

}  // namespace
}  // namespace gici::fw
