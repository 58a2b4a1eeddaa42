// gici-fw on real data with an IMU: gins-walk (a handheld u-blox F9 at 4 Hz
// and a low-cost IMU logged at 166.7 Hz, with its RTKLIB time tags) replayed
// through the simulated HAL — the receiver's observations, converted to
// RINEX by gici-convert, as the Tersus OEM4 stream on the UART with TIME logs
// and PPS edges; the IMU log through the BMI088 model — with the recording's
// installation in replay.yaml (mounting, lever arm, the walker's heading
// speed and rest thresholds, as docs/benchmarks.md gives them for gins-walk).
// The firmware's GNSS/INS epochs are checked against gici-pos running SPP
// then LC with the same options on the same files, and both against the
// receiver's own RTK track gnss_1730_sf.pos (its frame is offset from the
// broadcast-orbit frame by several metres, docs/formats.md "gins-walk SPP": one
// common offset is removed).
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include "../../support/gici_test_emulator.hpp"
#include "gici/core/firmware_config.hpp"
#include "gici/core/geodesy.hpp"
#include "gici/fw/firmware.hpp"
#include "gici/solution/pos_file.hpp"

namespace gici::fw {
namespace {

namespace fs = std::filesystem;

const fs::path kWalk = fs::path(GICI_SHARED_DATA_DIR) / "gins-walk";
const std::string kBin = gici::test::emulator_prefix() + std::string(GICI_BINARY_DIR);
constexpr std::int64_t kTenMs = 10'000'000;

int run_command(const std::string& command) {
  const int status = std::system((command + " > /dev/null 2>&1").c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

struct WalkRun {
  bool ok = false;
  fs::path dir;
  FirmwareReport report;
  std::vector<NavEpoch> nav;
};

const WalkRun& walk_run() {
  static const WalkRun run = [] {
    WalkRun r;
    r.dir = fs::temp_directory_path() / ("gici_fw_walk_" + std::to_string(::getpid()));
    fs::remove_all(r.dir);
    fs::create_directories(r.dir);
    const std::string obs = (r.dir / "walk.obs").string();
    const std::string nav = (r.dir / "walk.nav").string();
    EXPECT_EQ(run_command(kBin + "/tools/convert/gici-convert -q " +
                          (kWalk / "gnss_1730.ubx").string() + " -o " + obs + " -n " + nav),
              0);
    std::ofstream(r.dir / "replay.yaml")
        << "obs: walk.obs\nnav: walk.nav\n"
        << "imu: " << (kWalk / "imu_1730.csv").string() << "\nimu_format: gins\n"
        << "imu_tag: " << (kWalk / "imu_1730.csv.tag").string() << "\n"
        << "lever_arm: [0, -0.05, 0]\nimu_mounting: [180, 0, -90]\nimu_time_offset: 0\n"
        << "heading_min_speed: 0.8\nrest_thresholds: [0.4, 3.44]\n";
    FirmwareConfig cfg;
    cfg.replay.path = r.dir.string();
    cfg.threads.receiver.priority = 0;  // tests run with normal scheduling
    cfg.threads.estimator.priority = 0;
    cfg.threads.exporter.priority = 0;
    cfg.threads.imu.priority = 0;
    cfg.logging.level = log::Level::kError;
    auto fw = Firmware::create(cfg, "");
    EXPECT_TRUE(fw.ok()) << (fw.ok() ? "" : fw.error().message());
    if (!fw.ok())
      return r;
    const Status status = (*fw)->run();
    EXPECT_TRUE(status.ok()) << (status.ok() ? "" : status.error().message());
    r.report = (*fw)->report();
    r.nav = (*fw)->navigation();
    r.ok = status.ok();
    return r;
  }();
  return run;
}

#define SKIP_WITHOUT_WALK()                                                        \
  if (!fs::exists(kWalk / "gnss_1730.ubx") || !fs::exists(kWalk / "imu_1730.csv")) \
  GTEST_SKIP() << "real data folder absent: " << kWalk << " not found"

std::map<std::int64_t, NavSolution> by_10ms(const std::string& path, bool fixed_only) {
  std::map<std::int64_t, NavSolution> out;
  auto file = solution::read_pos_file(path);
  EXPECT_TRUE(file.ok()) << (file.ok() ? "" : file.error().message());
  if (!file.ok())
    return out;
  for (const NavSolution& s : file->solutions) {
    if (fixed_only && s.quality != SolutionQuality::kFix)
      continue;
    out[(s.time.ns() + kTenMs / 2) / kTenMs] = s;
  }
  return out;
}

// North, east of p - ref in the local frame of ref.
Eigen::Vector2d north_east(const Eigen::Vector3d& p, const Eigen::Vector3d& ref) {
  const Eigen::Vector3d d = ecef_to_enu_vector(p - ref, ecef_to_geodetic(ref));
  return {d.y(), d.x()};
}

TEST(FirmwareWalk, GivenGinsWalkThenTheFirmwareNavigatesWithGpsTimeFromThePpsClock) {
  SKIP_WITHOUT_WALK();
  const WalkRun& r = walk_run();
  ASSERT_TRUE(r.ok);
  const NavReport& n = r.report.nav;
  ASSERT_TRUE(n.present);
  EXPECT_TRUE(n.lockstep);
  EXPECT_EQ(n.clock_quality, "locked");
  EXPECT_EQ(n.clock.steps_detected, 0u);
  EXPECT_EQ(n.counts.gnss_refused, 0u);
  EXPECT_EQ(n.counts.imu_refused, 0u);
  // 536 epochs at 4 Hz; the first seconds have no fine time yet (ten edges lock the clock).
  EXPECT_EQ(n.counts.gnss_epochs, 536u);
  EXPECT_GT(n.counts.gnss_fed, 480u);
  std::size_t navigating = 0;
  for (const NavEpoch& e : r.nav)
    navigating += e.status == ins::LcStatus::kNavigating ? 1 : 0;
  EXPECT_GT(navigating, 450u);
  EXPECT_EQ(n.exported.samples_refused, 0u);
  EXPECT_EQ(n.export_ring_overflow, 0u);
}

// gici-pos on the same files: SPP (no carrier smoothing, as the firmware),
// then LC with the same installation. The firmware's IMU went through the
// BMI088 model (16-bit samples at its own 200 Hz output rate, each record
// held) and its GNSS epochs through the clock model; gici-pos reads the SPP
// positions from a .pos file. They agree closely, not exactly.
TEST(FirmwareWalk, GivenGinsWalkThenTheFirmwareMatchesGiciPosAndBeatsTheSppAgainstTheRtkTrack) {
  SKIP_WITHOUT_WALK();
  if (!fs::exists(kWalk / "gnss_1730_sf.pos"))
    GTEST_SKIP() << "real data file absent: " << kWalk / "gnss_1730_sf.pos";
  const WalkRun& r = walk_run();
  ASSERT_TRUE(r.ok);
  const std::string spp = (r.dir / "spp.pos").string();
  const std::string lc = (r.dir / "lc.pos").string();
  const std::string pos = kBin + "/tools/pos/gici-pos";
  ASSERT_EQ(run_command(pos + " --mode spp --smoothing 0 --coordinates xyz -q -o " + spp + " " +
                        (r.dir / "walk.obs").string() + " " + (r.dir / "walk.nav").string()),
            0);
  ASSERT_EQ(run_command(pos + " --mode lc -q --imu " + (kWalk / "imu_1730.csv").string() +
                        " --gnss-solution " + spp +
                        " --imu-mounting 180,0,-90 --lever-arm 0,-0.05,0 --imu-time-offset 0"
                        " --heading-min-speed 0.8 --rest-thresholds 0.4,3.44 --coordinates xyz"
                        " -o " +
                        lc),
            0);
  const auto reference = by_10ms(lc, false);
  const auto spp_by = by_10ms(spp, false);
  const auto track = by_10ms((kWalk / "gnss_1730_sf.pos").string(), true);
  ASSERT_FALSE(reference.empty());

  std::vector<double> d;
  std::vector<std::int64_t> keys;
  std::map<std::int64_t, Eigen::Vector2d> fw_ne, spp_ne;
  for (const NavEpoch& e : r.nav) {
    if (e.status != ins::LcStatus::kNavigating)
      continue;
    const std::int64_t k = (e.time.ns() + kTenMs / 2) / kTenMs;
    const auto ref = reference.find(k);
    if (ref != reference.end() && ref->second.quality != SolutionQuality::kNone)
      d.push_back((e.antenna_position_ecef_m - ref->second.position_ecef_m).norm());
    const auto t = track.find(k);
    const auto s = spp_by.find(k);
    if (t != track.end() && s != spp_by.end()) {
      fw_ne[k] = north_east(e.antenna_position_ecef_m, t->second.position_ecef_m);
      spp_ne[k] = north_east(s->second.position_ecef_m, t->second.position_ecef_m);
    }
  }
  ASSERT_GT(d.size(), 400u);
  std::sort(d.begin(), d.end());
  const double median = d[d.size() / 2];
  const double p95 = d[d.size() * 95 / 100];
  std::printf(
      "gins-walk: firmware LC vs gici-pos LC: %zu epochs, median %.4f m, p95 %.4f m, "
      "max %.4f m\n",
      d.size(), median, p95, d.back());

  // Against the RTK-fixed epochs, one common offset (SPP's mean) removed.
  ASSERT_GT(fw_ne.size(), 250u);
  Eigen::Vector2d offset = Eigen::Vector2d::Zero();
  for (const auto& [k, v] : spp_ne)
    offset += v;
  offset /= static_cast<double>(spp_ne.size());
  double fw_sq = 0.0, spp_sq = 0.0;
  for (const auto& [k, v] : fw_ne) {
    fw_sq += (v - offset).squaredNorm();
    spp_sq += (spp_ne.at(k) - offset).squaredNorm();
  }
  const double fw_rms = std::sqrt(fw_sq / static_cast<double>(fw_ne.size()));
  const double spp_rms = std::sqrt(spp_sq / static_cast<double>(fw_ne.size()));
  std::printf(
      "gins-walk vs the RTK track (%zu fixed epochs, offset N %.2f E %.2f m removed): "
      "horizontal RMS firmware LC %.3f m, SPP %.3f m\n",
      fw_ne.size(), offset.x(), offset.y(), fw_rms, spp_rms);
  // Measured: median 7 mm, p95 22 mm, max 29 mm; against the RTK track 0.59 m
  // for the firmware's LC and 1.70 m for the SPP.
  EXPECT_LT(median, 0.015);
  EXPECT_LT(p95, 0.04);
  EXPECT_LT(d.back(), 0.05);
  EXPECT_LT(fw_rms, 0.5 * spp_rms);
  fs::remove_all(r.dir);
}

}  // namespace
}  // namespace gici::fw
