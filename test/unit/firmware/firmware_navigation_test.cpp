// gici-fw's navigation on the estimator thread: the simulator's drive
// replayed through the simulated HAL (RINEX -> Tersus OEM4 on the UART with a
// TIME log per second, the IMU log -> the BMI088 model, PPS edges on whole GPS
// seconds), the PPS clock model giving GPS time, and loose coupling of the
// firmware's own SPP with the IMU. Checked against the simulator's exact
// truth and against gici-pos running the same estimators on the same files.
//
// What is simulated: gici-sim's default 220 s open-sky car drive (seed 3):
// real GPS/Galileo/QZSS orbits from the Kamakura navigation file, code noise
// and multipath, a BMI088-class IMU at 100 Hz with its biases and noise; the
// antenna 0.4 m ahead of and 1.1 m above the IMU.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "../../support/gici_test_emulator.hpp"
#include "gici/core/firmware_config.hpp"
#include "gici/core/geodesy.hpp"
#include "gici/core/logging.hpp"
#include "gici/fw/firmware.hpp"
#include "gici/solution/pos_file.hpp"

namespace gici::fw {
namespace {

namespace fs = std::filesystem;

const std::string kGiciSim =
    gici::test::emulator_prefix() + std::string(GICI_BINARY_DIR) + "/tools/sim/gici-sim";
const std::string kGiciPos =
    gici::test::emulator_prefix() + std::string(GICI_BINARY_DIR) + "/tools/pos/gici-pos";

int run_command(const std::string& command) {
  const int status = std::system((command + " > /dev/null 2>&1").c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

const fs::path& simulated_folder() {
  static const fs::path dir = [] {
    const fs::path d =
        fs::temp_directory_path() / ("gici_fw_nav_" + std::to_string(::getpid()) + "_sim");
    fs::remove_all(d);
    EXPECT_EQ(run_command(kGiciSim + " --seed 3 -o " + d.string()), 0) << kGiciSim;
    return d;
  }();
  return dir;
}

FirmwareConfig folder_config(const fs::path& dir) {
  FirmwareConfig cfg;
  cfg.replay.path = dir.string();
  cfg.threads.receiver.priority = 0;  // tests run with normal scheduling
  cfg.threads.estimator.priority = 0;
  cfg.threads.exporter.priority = 0;
  cfg.threads.imu.priority = 0;
  cfg.logging.level = log::Level::kError;
  return cfg;
}

struct NavRun {
  FirmwareReport report;
  std::vector<EpochSolution> spp;
  std::vector<NavEpoch> nav;
};

NavRun run_to_end(const FirmwareConfig& cfg) {
  auto fw = Firmware::create(cfg, "");
  EXPECT_TRUE(fw.ok()) << (fw.ok() ? "" : fw.error().message());
  if (!fw.ok())
    return {};
  const Status run = (*fw)->run();
  EXPECT_TRUE(run.ok()) << (run.ok() ? "" : run.error().message());
  return {(*fw)->report(), (*fw)->solutions(), (*fw)->navigation()};
}

const NavRun& simulated_run() {
  static const NavRun run = run_to_end(folder_config(simulated_folder()));
  return run;
}

// Horizontal difference (m) of two ECEF points, in the local frame of `ref`.
double horizontal_m(const Eigen::Vector3d& p, const Eigen::Vector3d& ref) {
  const Geodetic g = ecef_to_geodetic(ref);
  const Eigen::Vector3d enu = rotation_ecef_to_enu(g) * (p - ref);
  return std::hypot(enu.x(), enu.y());
}

std::map<std::int64_t, Eigen::Vector3d> positions_by_ms(const std::string& path) {
  std::map<std::int64_t, Eigen::Vector3d> out;
  auto file = solution::read_pos_file(path);
  EXPECT_TRUE(file.ok()) << (file.ok() ? "" : file.error().message());
  if (!file.ok())
    return out;
  for (const NavSolution& s : file->solutions)
    out[s.time.ns() / 1'000'000] = s.position_ecef_m;
  return out;
}

double rms(const std::vector<double>& v) {
  double s = 0.0;
  for (double x : v)
    s += x * x;
  return v.empty() ? 0.0 : std::sqrt(s / static_cast<double>(v.size()));
}

TEST(FirmwareNavigation, GivenTheSimulatedDriveThenThePpsClockLocksAndEveryEpochGetsItsBoardTime) {
  const NavRun& r = simulated_run();
  const NavReport& n = r.report.nav;
  ASSERT_TRUE(n.present);
  EXPECT_TRUE(n.lockstep);
  EXPECT_EQ(n.time_logs, r.report.replay.epochs) << "one TIME log per whole second (1 Hz drive)";
  EXPECT_EQ(n.clock_quality, "locked");
  EXPECT_EQ(n.clock.steps_detected, 0u);
  EXPECT_EQ(n.clock.outlier_edges, 0u);
  // Ten accepted edges lock the model; the epochs before that have no fine time.
  EXPECT_LE(n.counts.gnss_without_time, 11u);
  EXPECT_EQ(n.counts.gnss_refused, 0u);
  EXPECT_EQ(n.counts.gnss_fed + n.counts.gnss_without_time, r.report.spp.solved);
  // The replay maps GPS time t to board time t - first epoch + 1 s exactly;
  // the clock model must find that mapping from the edges and TIME logs.
  ASSERT_FALSE(r.nav.empty());
  const std::int64_t origin_ns = r.spp.front().time.ns();
  double worst_ns = 0.0;
  for (const NavEpoch& e : r.nav) {
    const std::int64_t expected = e.time.ns() - origin_ns + 1'000'000'000;
    worst_ns = std::max(worst_ns, std::abs(static_cast<double>(e.board_ns - expected)));
    EXPECT_LT(e.time_sigma_ns, 1000.0);
  }
  EXPECT_LT(worst_ns, 100.0) << "GNSS epoch board times off the replay's mapping";
  std::printf("firmware PPS clock: %zu epochs timed, worst board-time error %.1f ns\n",
              r.nav.size(), worst_ns);
}

TEST(FirmwareNavigation, GivenTheSimulatedDriveThenLooseCouplingBeatsSppAgainstTheTruth) {
  const NavRun& r = simulated_run();
  const auto truth = positions_by_ms((simulated_folder() / "truth.pos").string());
  ASSERT_FALSE(truth.empty());
  std::map<std::int64_t, Eigen::Vector3d> spp;
  for (const EpochSolution& s : r.spp) {
    if (s.status == gnss::SppStatus::kOk)
      spp[s.time.ns() / 1'000'000] = s.position_ecef_m;
  }
  std::vector<double> lc_h, spp_h;
  std::size_t navigating = 0;
  for (const NavEpoch& e : r.nav) {
    if (e.status != ins::LcStatus::kNavigating)
      continue;
    ++navigating;
    const std::int64_t ms = e.time.ns() / 1'000'000;
    const auto t = truth.find(ms);
    const auto s = spp.find(ms);
    ASSERT_NE(t, truth.end()) << "truth at " << ms << " ms";
    ASSERT_NE(s, spp.end()) << "SPP at " << ms << " ms";
    lc_h.push_back(horizontal_m(e.antenna_position_ecef_m, t->second));
    spp_h.push_back(horizontal_m(s->second, t->second));
  }
  EXPECT_GT(navigating, 180u) << "of 220 epochs: the rest align and converge";
  const double lc_rms = rms(lc_h);
  const double spp_rms = rms(spp_h);
  std::printf("firmware LC vs truth: horizontal RMS %.3f m (SPP %.3f m) over %zu epochs\n", lc_rms,
              spp_rms, navigating);
  EXPECT_LT(lc_rms, 0.75 * spp_rms) << "the IMU must smooth the SPP noise";
}

// The same drive through gici-pos: SPP of the RINEX files, then LC of that
// solution with the IMU log, lever arm and non-holonomic constraint. The
// firmware's IMU went through the BMI088 model (16-bit samples) and its GNSS
// times through the PPS clock model, so the two agree closely, not exactly.
// gici-pos reads the SPP positions from a .pos file (0.1 mm, sigmas to four
// decimals, no velocity sigmas: the estimator's floor, as in the firmware).
TEST(FirmwareNavigation, GivenTheSimulatedDriveThenTheFirmwareMatchesGiciPosLooseCoupling) {
  const NavRun& r = simulated_run();
  const fs::path dir = simulated_folder();
  const std::string spp = (dir / "spp.pos").string();
  const std::string lc = (dir / "lc.pos").string();
  ASSERT_EQ(run_command(kGiciPos + " --mode spp --smoothing 0 --coordinates xyz -q -o " + spp +
                        " " + (dir / "rover.obs").string() + " " + (dir / "nav.rnx").string()),
            0);
  ASSERT_EQ(run_command(kGiciPos + " --mode lc -q --imu " + (dir / "imu.csv").string() +
                        " --gnss-solution " + spp +
                        " --lever-arm 0.4,0,-1.1 --nhc --coordinates xyz -o " + lc),
            0);
  const auto reference = positions_by_ms(lc);
  ASSERT_FALSE(reference.empty());
  std::vector<double> d;
  for (const NavEpoch& e : r.nav) {
    if (e.status != ins::LcStatus::kNavigating)
      continue;
    const auto ref = reference.find(e.time.ns() / 1'000'000);
    if (ref == reference.end())
      continue;
    d.push_back((e.antenna_position_ecef_m - ref->second).norm());
  }
  ASSERT_GT(d.size(), 180u);
  std::sort(d.begin(), d.end());
  const double median = d[d.size() / 2];
  const double worst = d.back();
  std::printf("firmware LC vs gici-pos LC: %zu epochs, median %.4f m, max %.4f m\n", d.size(),
              median, worst);
  // Measured: median 0.5 mm, max 15 mm (the BMI088's 16-bit samples, the .pos
  // file's 0.1 mm positions and 4-decimal sigmas).
  EXPECT_LT(median, 0.005);
  EXPECT_LT(worst, 0.05);
}

TEST(FirmwareNavigation, GivenTheSameFolderTwiceThenTheNavigationIsBitForBitTheSame) {
  const NavRun& first = simulated_run();
  FirmwareConfig other = folder_config(simulated_folder());
  other.rings.gnss_bytes = 16;  // other thread interleavings, same input
  other.rings.imu_samples = 8;
  const NavRun second = run_to_end(other);
  ASSERT_EQ(first.nav.size(), second.nav.size());
  for (std::size_t i = 0; i < first.nav.size(); ++i) {
    EXPECT_EQ(first.nav[i].board_ns, second.nav[i].board_ns) << i;
    EXPECT_EQ(first.nav[i].antenna_position_ecef_m, second.nav[i].antenna_position_ecef_m) << i;
    EXPECT_EQ(first.nav[i].q_eb, second.nav[i].q_eb) << i;
  }
  EXPECT_EQ(format_received(first.report), format_received(second.report));
}

}  // namespace
}  // namespace gici::fw
