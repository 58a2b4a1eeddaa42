// Fault injection through the simulated HAL: a replay folder's replay.yaml
// "faults:" list damages what the receiver, its UART and the PPS input give
// the firmware, and each scenario states what gici-fw must do about it.
//
// What is simulated: gici-sim's default 220 s open-sky car drive (seed 3):
// real GPS/Galileo/QZSS orbits from the Kamakura navigation file, code noise
// and multipath, a BMI088-class IMU at 100 Hz with its biases and noise; the
// antenna 0.4 m ahead of and 1.1 m above the IMU. The faults are the
// replay's (host/replay): fault times are seconds from the first epoch.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <optional>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "../../support/gici_test_emulator.hpp"
#include "gici/core/firmware_config.hpp"
#include "gici/core/geodesy.hpp"
#include "gici/core/logging.hpp"
#include "gici/fw/firmware.hpp"
#include "gici/replay/replay_manifest.hpp"
#include "gici/rinex/obs_reader.hpp"
#include "gici/solution/pos_file.hpp"

namespace gici::fw {
namespace {

namespace fs = std::filesystem;

const std::string kGiciSim =
    gici::test::emulator_prefix() + std::string(GICI_BINARY_DIR) + "/tools/sim/gici-sim";

int run_command(const std::string& command) {
  const int status = std::system((command + " > /dev/null 2>&1").c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

const fs::path& simulated_folder() {
  static const fs::path dir = [] {
    const fs::path d =
        fs::temp_directory_path() / ("gici_fw_faults_" + std::to_string(::getpid()) + "_sim");
    fs::remove_all(d);
    EXPECT_EQ(run_command(kGiciSim + " --seed 3 -o " + d.string()), 0) << kGiciSim;
    return d;
  }();
  return dir;
}

// A folder replaying the simulated files with `faults` (replay.yaml lines).
fs::path fault_folder(const std::string& name, const std::string& faults) {
  const fs::path sim = simulated_folder();
  const fs::path d = sim.parent_path() / (sim.filename().string() + "_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  fs::copy_file(sim / "scenario.yaml", d / "scenario.yaml");  // lever arm, NHC
  std::ofstream out(d / "replay.yaml");
  out << "obs: " << (sim / "rover.obs").string() << "\n"
      << "nav: " << (sim / "nav.rnx").string() << "\n"
      << "imu: " << (sim / "imu.csv").string() << "\n"
      << "faults:\n"
      << faults;
  return d;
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

struct FaultRun {
  FirmwareReport report;
  std::vector<EpochSolution> spp;
  std::vector<NavEpoch> nav;
};

FaultRun run_to_end(const fs::path& dir) {
  auto fw = Firmware::create(folder_config(dir), "");
  EXPECT_TRUE(fw.ok()) << (fw.ok() ? "" : fw.error().message());
  if (!fw.ok())
    return {};
  const Status run = (*fw)->run();
  EXPECT_TRUE(run.ok()) << (run.ok() ? "" : run.error().message());
  return {(*fw)->report(), (*fw)->solutions(), (*fw)->navigation()};
}

const FaultRun& nominal_run() {
  static const FaultRun run = run_to_end(simulated_folder());
  return run;
}

const std::map<std::int64_t, Eigen::Vector3d>& truth() {
  static const std::map<std::int64_t, Eigen::Vector3d> out = [] {
    std::map<std::int64_t, Eigen::Vector3d> m;
    auto file = solution::read_pos_file((simulated_folder() / "truth.pos").string());
    EXPECT_TRUE(file.ok()) << (file.ok() ? "" : file.error().message());
    if (file.ok()) {
      for (const NavSolution& s : file->solutions)
        m[s.time.ns() / 1'000'000] = s.position_ecef_m;
    }
    return m;
  }();
  return out;
}

// Horizontal difference (m) of `p` from the truth at `t` (negative: no truth).
double horizontal_error_m(GpsTime t, const Eigen::Vector3d& p) {
  const auto it = truth().find(t.ns() / 1'000'000);
  if (it == truth().end())
    return -1.0;
  const Geodetic g = ecef_to_geodetic(it->second);
  const Eigen::Vector3d enu = rotation_ecef_to_enu(g) * (p - it->second);
  return std::hypot(enu.x(), enu.y());
}

// Seconds of `t` from the first epoch of the run.
double since_start_s(const FaultRun& r, GpsTime t) {
  return static_cast<double>((t - r.spp.front().time).ns()) * 1e-9;
}

double rms(const std::vector<double>& v) {
  double s = 0.0;
  for (double x : v)
    s += x * x;
  return v.empty() ? 0.0 : std::sqrt(s / static_cast<double>(v.size()));
}

// Horizontal RMS of the navigating LC epochs in [from_s, to_s).
double lc_rms_m(const FaultRun& r, double from_s, double to_s) {
  std::vector<double> h;
  for (const NavEpoch& e : r.nav) {
    const double s = since_start_s(r, e.time);
    if (s >= from_s && s < to_s && e.status == ins::LcStatus::kNavigating)
      h.push_back(horizontal_error_m(e.time, e.antenna_position_ecef_m));
  }
  return rms(h);
}

// ---------------------------------------------------------------- manifest --

TEST(ReplayFaults, GivenAFaultsListThenEveryKindIsParsedWithItsWindow) {
  const std::string text =
      "obs: a.obs\nnav: b.rnx\nfaults:\n"
      "  - gnss_outage: {from: 60, to: 90}\n"
      "  - satellite_bias: {sat: G05, metres: 30, from: 60, to: 120.5}\n"
      "  - uart_garbage: {at: 50, bytes: 200, seed: 7}\n"
      "  - uart_drop: {at: 70, bytes: 100}   # a comment\n"
      "  - pps_loss: {from: 100, to: 160}\n"
      "  - clock_step: {at: 100, ns: -50000}\n"
      "  - imu_stuck_axis: {die: gyro, axis: z, from: 10, to: 20}\n"
      "  - imu_fifo_overflow: {at: 80, pause_s: 2.5}\n"
      "  - imu_saturation: {die: accel, axis: x, from: 90, to: 90.25, value: -300}\n"
      "  - late_messages: {at: 100, duration: 30, min_ms: 50, max_ms: 2500, seed: 7}\n"
      "  - position_jump: {at: 120, east: 20, north: -1.5, up: 0}\n"
      "imu: c.csv\n";
  auto set = replay::parse_replay_manifest(text, "m", "/d");
  ASSERT_TRUE(set.ok()) << set.error().message();
  EXPECT_EQ(set->imu, "/d/c.csv") << "a key after the list ends it";
  ASSERT_EQ(set->faults.size(), 11u);
  const auto& f = set->faults;
  EXPECT_EQ(f[0].kind, replay::FaultKind::kGnssOutage);
  EXPECT_EQ(f[0].from_s, 60.0);
  EXPECT_EQ(f[0].to_s, 90.0);
  EXPECT_EQ(f[0].line, 4u);
  EXPECT_EQ(f[1].kind, replay::FaultKind::kSatelliteBias);
  EXPECT_EQ(f[1].sat, (SatId{GnssSystem::kGps, 5}));
  EXPECT_EQ(f[1].metres, 30.0);
  EXPECT_EQ(f[1].to_s, 120.5);
  EXPECT_EQ(f[2].kind, replay::FaultKind::kUartGarbage);
  EXPECT_EQ(f[2].bytes, 200u);
  EXPECT_EQ(f[2].seed, 7u);
  EXPECT_EQ(f[3].kind, replay::FaultKind::kUartDrop);
  EXPECT_EQ(f[3].from_s, 70.0);
  EXPECT_EQ(f[4].kind, replay::FaultKind::kPpsLoss);
  EXPECT_EQ(f[5].kind, replay::FaultKind::kClockStep);
  EXPECT_EQ(f[5].step_ns, -50000);
  EXPECT_EQ(f[6].kind, replay::FaultKind::kImuStuckAxis);
  EXPECT_TRUE(f[6].gyro);
  EXPECT_EQ(f[6].axis, 2);
  EXPECT_EQ(f[6].to_s, 20.0);
  EXPECT_EQ(f[7].kind, replay::FaultKind::kImuFifoOverflow);
  EXPECT_EQ(f[7].from_s, 80.0);
  EXPECT_EQ(f[7].pause_s, 2.5);
  EXPECT_EQ(f[8].kind, replay::FaultKind::kImuSaturation);
  EXPECT_FALSE(f[8].gyro);
  EXPECT_EQ(f[8].axis, 0);
  EXPECT_EQ(f[8].from_s, 90.0);
  EXPECT_EQ(f[8].to_s, 90.25);
  EXPECT_EQ(f[8].value, -300.0);
  EXPECT_EQ(f[9].kind, replay::FaultKind::kLateMessages);
  EXPECT_EQ(f[9].from_s, 100.0);
  EXPECT_EQ(f[9].to_s, 130.0);
  EXPECT_EQ(f[9].min_ms, 50.0);
  EXPECT_EQ(f[9].max_ms, 2500.0);
  EXPECT_EQ(f[9].seed, 7u);
  EXPECT_EQ(f[10].kind, replay::FaultKind::kPositionJump);
  EXPECT_EQ(f[10].from_s, 120.0);
  EXPECT_EQ(f[10].enu_m[0], 20.0);
  EXPECT_EQ(f[10].enu_m[1], -1.5);
  EXPECT_EQ(f[10].enu_m[2], 0.0);
}

TEST(ReplayFaults, GivenABadFaultThenTheErrorNamesTheLineAndTheKey) {
  struct Case {
    std::string item;
    std::string expected;
  };
  const std::vector<Case> cases = {
      {"  - gnss_outage: {from: 60}\n", "m:4: gnss_outage: no 'to'"},
      {"  - gnss_outage: {from: 90, to: 60}\n", "m:4: gnss_outage: window [90, 60)"},
      {"  - gnss_outage: {from: 60, to: 9O}\n", "'to' is not a number: '9O'"},
      {"  - gnss_outage: {from: 1, to: 2, o: 3}\n", "unknown key 'o' (from, to)"},
      {"  - satellite_bias: {sat: X99, metres: 3, from: 0, to: 1}\n", "sat 'X99'"},
      {"  - satellite_bias: {sat: G05, from: 0, to: 1}\n", "no 'metres'"},
      {"  - uart_garbage: {at: 5, bytes: 0}\n", "bytes 0"},
      {"  - uart_drop: {bytes: 10}\n", "m:4: uart_drop: no 'at'"},
      {"  - clock_step: {at: 5, ns: 0}\n", "ns 0"},
      {"  - jam: {at: 5}\n", "m:4: unknown fault 'jam'"},
      {"  - imu_stuck_axis: {die: mag, axis: x, from: 1, to: 2}\n", "die 'mag'"},
      {"  - imu_stuck_axis: {die: gyro, axis: w, from: 1, to: 2}\n", "axis 'w' is not x, y or z"},
      {"  - imu_stuck_axis: {die: gyro, from: 1, to: 2}\n", "no 'axis'"},
      {"  - imu_fifo_overflow: {at: 5}\n", "m:4: imu_fifo_overflow: no 'pause_s' (at, pause_s)"},
      {"  - imu_fifo_overflow: {at: 5, pause_s: 0}\n", "pause_s 0 (above 0, at most 60 s)"},
      {"  - imu_fifo_overflow: {at: 5, pause_s: 61}\n", "pause_s 61"},
      {"  - imu_fifo_overflow: {pause_s: 2}\n", "no 'at'"},
      {"  - imu_saturation: {die: accel, axis: x, from: 1, to: 2}\n",
       "m:4: imu_saturation: no 'value'"},
      {"  - imu_saturation: {die: gyro, axis: q, from: 1, to: 2, value: 3}\n", "axis 'q'"},
      {"  - imu_saturation: {axis: x, from: 1, to: 2, value: 3}\n", "no 'die'"},
      {"  - imu_saturation: {die: gyro, axis: x, from: 2, to: 1, value: 3}\n", "window [2, 1)"},
      {"  - imu_saturation: {die: gyro, axis: x, from: 1, to: 2, value: 2e5}\n", "value 200000"},
      {"  - imu_saturation: {die: gyro, axis: x, at: 1, value: 3}\n", "unknown key 'at'"},
      {"  - late_messages: {at: 1, min_ms: 5, max_ms: 9}\n", "m:4: late_messages: no 'duration'"},
      {"  - late_messages: {at: 1, duration: 2, max_ms: 9}\n", "no 'min_ms'"},
      {"  - late_messages: {at: 1, duration: 2, min_ms: 9}\n", "no 'max_ms'"},
      {"  - late_messages: {at: 1, duration: 0, min_ms: 5, max_ms: 9}\n", "duration 0 s"},
      {"  - late_messages: {at: 1, duration: 2, min_ms: 9, max_ms: 5}\n",
       "max_ms 5 is below min_ms 9"},
      {"  - late_messages: {at: 1, duration: 2, min_ms: -1, max_ms: 5}\n", "min_ms -1 (0..60000"},
      {"  - late_messages: {at: 1, duration: 2, min_ms: 5, max_ms: 7e4}\n", "max_ms 70000"},
      {"  - late_messages: {at: 1, duration: 2, min_ms: 5, max_ms: [50, 300]}\n",
       "'max_ms' is not a number: '[50'"},
      {"  - late_messages: {from: 1, to: 2, min_ms: 5, max_ms: 9}\n", "unknown key 'from'"},
      {"  - position_jump: {at: 1, east: 2, north: 3}\n", "m:4: position_jump: no 'up'"},
      {"  - position_jump: {east: 2, north: 3, up: 0}\n", "no 'at'"},
      {"  - position_jump: {at: 1, east: 2e4, north: 3, up: 0}\n", "east 20000 m (at most 10000"},
      {"  - position_jump: {at: 1, east: 2, north: x, up: 0}\n", "'north' is not a number: 'x'"},
      {"  - gnss_outage from 1 to 2\n", "m:4: expected '- kind: {key: value, ...}'"},
      {"  - gnss_outage: from 1\n", "m:4: gnss_outage: expected a flow map"},
      {"  gnss_outage: {from: 1, to: 2}\n", "m:4: a fault item starts with '- '"},
  };
  for (const Case& c : cases) {
    auto set = replay::parse_replay_manifest("obs: a\nnav: b\nfaults:\n" + c.item, "m", "");
    ASSERT_FALSE(set.ok()) << c.item;
    EXPECT_NE(set.error().message().find(c.expected), std::string::npos)
        << c.item << " -> " << set.error().message();
  }
  auto twice = replay::parse_replay_manifest("obs: a\nnav: b\nfaults:\nfaults:\n", "m", "");
  ASSERT_FALSE(twice.ok());
  EXPECT_NE(twice.error().message().find("m:4: a second 'faults' list"), std::string::npos);
}

// ------------------------------------------------------------- GNSS outage --

// GIVEN the drive WHEN the receiver tracks nothing for 30 s (120..150 s; its
// clock, TIME logs and PPS go on) THEN the navigation output goes on at
// every epoch from the IMU alone, flagged dead reckoning, its horizontal
// error at the end of the outage stays within what the IMU's residual
// errors allow, and the first GNSS epoch after it brings kNavigating and the
// nominal accuracy back.
TEST(FirmwareFaults, GivenA30sGnssOutageThenTheImuCoastsFlaggedAndRecoversAfterIt) {
  const FaultRun r = run_to_end(fault_folder("outage", "  - gnss_outage: {from: 120, to: 150}\n"));
  const FaultRun& nominal = nominal_run();
  ASSERT_FALSE(r.nav.empty());
  EXPECT_EQ(r.report.replay.outage_epochs, 30u);
  EXPECT_EQ(r.report.nav.counts.gnss_coasted, 30u) << "every outage epoch timed and coasted";
  std::size_t in_window = 0, dead_reckoning = 0;
  double end_error_m = -1.0;
  double first_back_s = -1.0;
  for (const NavEpoch& e : r.nav) {
    const double s = since_start_s(r, e.time);
    if (s >= 120.0 && s < 150.0) {
      ++in_window;
      EXPECT_FALSE(e.gnss_used) << s;
      // Past gnss_timeout_s (1.5 s) without GNSS: dead reckoning.
      if (s >= 122.0) {
        EXPECT_EQ(e.status, ins::LcStatus::kDeadReckoning) << s;
        dead_reckoning += e.status == ins::LcStatus::kDeadReckoning ? 1 : 0;
      }
      end_error_m = horizontal_error_m(e.time, e.antenna_position_ecef_m);
    } else if (s >= 150.0 && first_back_s < 0 && e.status == ins::LcStatus::kNavigating) {
      first_back_s = s;
    }
  }
  EXPECT_EQ(in_window, 30u);
  EXPECT_EQ(dead_reckoning, 28u);
  // The coupled estimate's accelerometer bias is known to about 0.01 m/s^2
  // and its tilt to about 1 mrad (0.01 m/s^2 of gravity) after 80 s of
  // driving: 0.5 * 0.02 m/s^2 * (29 s)^2 = 8.4 m at worst.
  ASSERT_GE(end_error_m, 0.0);
  EXPECT_LT(end_error_m, 8.4);
  EXPECT_GE(first_back_s, 150.0);
  EXPECT_LE(first_back_s, 151.0) << "kNavigating again at the first GNSS epoch (or the next)";
  const double after_m = lc_rms_m(r, 160.0, 1e9);
  const double nominal_after_m = lc_rms_m(nominal, 160.0, 1e9);
  EXPECT_LT(after_m, nominal_after_m + 0.2) << "10 s after the outage the error is nominal again";
  std::printf(
      "GNSS outage 30 s: horizontal error at its end %.2f m; from 160 s horizontal RMS %.3f m "
      "(nominal %.3f m); kNavigating again at %.0f s\n",
      end_error_m, after_m, nominal_after_m, first_back_s);
}

// ---------------------------------------------------------- satellite bias --

// A GPS satellite tracked over the whole window [from_s, to_s) of the drive.
SatId satellite_tracked_over(double from_s, double to_s) {
  auto reader = rinex::ObsReader::open((simulated_folder() / "rover.obs").string());
  EXPECT_TRUE(reader.ok());
  std::map<std::uint8_t, int> seen;
  std::map<std::uint8_t, double> cn0_sum;
  int epochs = 0;
  auto epoch = std::make_unique<ObsEpoch>();
  std::optional<GpsTime> first;
  while (reader.ok()) {
    auto more = (*reader)->read_epoch(*epoch);
    if (!more.ok() || !*more)
      break;
    if (!first)
      first = epoch->time;
    const double s = static_cast<double>((epoch->time - *first).ns()) * 1e-9;
    if (s < from_s || s >= to_s)
      continue;
    ++epochs;
    for (const SatObs& sat : epoch->view()) {
      if (sat.sat.system != GnssSystem::kGps || sat.num_signals == 0)
        continue;
      ++seen[sat.sat.prn];
      cn0_sum[sat.sat.prn] += sat.signals[0].cn0_dbhz;
    }
  }
  // Of those tracked throughout, the strongest (high in the sky: above the
  // SPP's 15 degree mask).
  std::optional<SatId> best;
  double best_cn0 = 0.0;
  for (const auto& [prn, n] : seen) {
    if (n == epochs && cn0_sum[prn] / n > best_cn0) {
      best = SatId{GnssSystem::kGps, prn};
      best_cn0 = cn0_sum[prn] / n;
    }
  }
  EXPECT_TRUE(best.has_value()) << "no GPS satellite over the whole window";
  return best.value_or(SatId{GnssSystem::kGps, 1});
}

// GIVEN the drive WHEN one GPS satellite's pseudoranges are 30 m off for
// 120 s (60..180 s) THEN the SPP's chi-square test excludes that satellite
// at (nearly) every epoch of the window, the SPP and LC errors stay near the
// nominal ones, and the exclusion counter rises by about the window's epochs.
TEST(FirmwareFaults, GivenA30mSatelliteBiasThenTheSppExcludesThatSatellite) {
  const SatId sat = satellite_tracked_over(60.0, 180.0);
  const std::string name = fmt::format("{}", sat);
  const FaultRun r = run_to_end(fault_folder(
      "bias", "  - satellite_bias: {sat: " + name + ", metres: 30, from: 60, to: 180}\n"));
  const FaultRun& nominal = nominal_run();
  ASSERT_EQ(r.spp.size(), nominal.spp.size());
  EXPECT_GT(r.report.replay.biased_signals, 120u);
  std::size_t window = 0, excluded_sat = 0;
  std::vector<double> spp_h, nominal_h;
  for (std::size_t i = 0; i < r.spp.size(); ++i) {
    const double s = since_start_s(r, r.spp[i].time);
    if (s < 60.0 || s >= 180.0)
      continue;
    ++window;
    if (r.spp[i].num_excluded > 0 && r.spp[i].first_excluded == sat)
      ++excluded_sat;
    if (r.spp[i].status == gnss::SppStatus::kOk)
      spp_h.push_back(horizontal_error_m(r.spp[i].time, r.spp[i].position_ecef_m));
    if (nominal.spp[i].status == gnss::SppStatus::kOk)
      nominal_h.push_back(horizontal_error_m(nominal.spp[i].time, nominal.spp[i].position_ecef_m));
  }
  EXPECT_EQ(window, 120u);
  EXPECT_GE(excluded_sat, 114u) << "the biased satellite excluded at >= 95 % of the epochs";
  EXPECT_GE(r.report.spp.satellites_excluded, nominal.report.spp.satellites_excluded + 114);
  const double spp_rms = rms(spp_h), nominal_rms = rms(nominal_h);
  EXPECT_EQ(spp_h.size(), nominal_h.size()) << "no epoch lost to the bias";
  EXPECT_LT(spp_rms, 1.25 * nominal_rms) << "one satellite fewer, not a 30 m error";
  const double lc = lc_rms_m(r, 60.0, 180.0), lc_nominal = lc_rms_m(nominal, 60.0, 180.0);
  EXPECT_LT(lc, 1.25 * lc_nominal);
  std::printf(
      "satellite bias 30 m on %s: excluded at %zu of %zu epochs; SPP horizontal RMS %.3f m "
      "(nominal %.3f m), LC %.3f m (nominal %.3f m)\n",
      name.c_str(), excluded_sat, window, spp_rms, nominal_rms, lc, lc_nominal);
}

// ------------------------------------------------------ UART garbage / drop --

// GIVEN the drive WHEN 300 random bytes land in the receiver stream at 100 s
// and 500 bytes are lost at 140 s THEN the framer counts the damage (CRC
// failures, garbage, resyncs), only the epochs around the damage are lost
// (at most two per site), and the navigation goes on to the end.
TEST(FirmwareFaults, GivenUartGarbageAndDropsThenTheFramerCountsThemAndOnlyNearbyEpochsAreLost) {
  const FaultRun r = run_to_end(fault_folder("uart",
                                             "  - uart_garbage: {at: 100, bytes: 300, seed: 7}\n"
                                             "  - uart_drop: {at: 140, bytes: 500}\n"));
  const FaultRun& nominal = nominal_run();
  EXPECT_EQ(r.report.replay.garbage_bytes, 300u);
  EXPECT_EQ(r.report.replay.dropped_bytes, 500u);
  const auto& fr = r.report.framer;
  const auto& fn = nominal.report.framer;
  EXPECT_EQ(fn.dropped_bytes(), 0u) << "the nominal stream is clean";
  EXPECT_GE(fr.crc_mismatch.events + fr.length_over_limit.events + fr.truncated.events +
                fr.header_length_invalid.events,
            2u)
      << "each damage site breaks at least one frame";
  EXPECT_GE(fr.dropped_bytes(), 300u) << "the garbage at least is dropped, and counted";
  // Which epochs were lost: every one is within 2 s of a damage site.
  std::map<std::int64_t, bool> have;
  for (const EpochSolution& e : r.spp)
    have[e.time.ns()] = true;
  std::size_t lost = 0;
  for (const EpochSolution& e : nominal.spp) {
    if (have.count(e.time.ns()) != 0)
      continue;
    ++lost;
    const double s = since_start_s(nominal, e.time);
    EXPECT_TRUE(std::abs(s - 100.0) <= 2.0 || std::abs(s - 140.0) <= 2.0) << "lost epoch " << s;
  }
  EXPECT_GE(lost, 1u) << "500 bytes lost take (part of) an epoch's RANGE log";
  EXPECT_LE(lost, 4u);
  EXPECT_EQ(r.report.nav.lc_status, "navigating");
  const double lc = lc_rms_m(r, 0.0, 1e9), lc_nominal = lc_rms_m(nominal, 0.0, 1e9);
  EXPECT_LT(lc, lc_nominal + 0.05);
  std::printf(
      "UART: 300 garbage + 500 dropped bytes: framer dropped %llu bytes (CRC mismatches %llu, "
      "garbage runs %llu), %zu SPP epochs lost; LC horizontal RMS %.3f m (nominal %.3f m)\n",
      static_cast<unsigned long long>(fr.dropped_bytes()),
      static_cast<unsigned long long>(fr.crc_mismatch.events),
      static_cast<unsigned long long>(fr.garbage.events), lost, lc, lc_nominal);
}

// ---------------------------------------------------------------- PPS loss --

// Board time the replay maps GPS time `t` to (first epoch -> 1 s).
std::int64_t replay_board_ns(const FaultRun& r, GpsTime t) {
  return (t - r.spp.front().time).ns() + 1'000'000'000;
}

// GIVEN the drive WHEN the PPS input is silent for 60 s (100..160 s) THEN the
// clock model holds over (quality kHoldover from 3 s without an edge), the
// epochs keep their board times within a bound that grows with the
// holdover, and the first edge after the loss locks it again.
TEST(FirmwareFaults, GivenA60sPpsLossThenTheClockHoldsOverAndLocksAgain) {
  const FaultRun r = run_to_end(fault_folder("pps", "  - pps_loss: {from: 100, to: 160}\n"));
  ASSERT_FALSE(r.nav.empty());
  const NavReport& n = r.report.nav;
  EXPECT_GE(n.clock.missed_seconds, 59u);
  EXPECT_EQ(n.clock_quality, "locked");
  std::size_t holdover = 0;
  double worst_ns = 0.0, sigma_end_ns = 0.0, relocked_s = -1.0;
  for (const NavEpoch& e : r.nav) {
    const double s = since_start_s(r, e.time);
    const double err = std::abs(static_cast<double>(e.board_ns - replay_board_ns(r, e.time)));
    if (s >= 103.0 && s < 160.0) {
      EXPECT_EQ(e.time_quality, timing::ClockQuality::kHoldover) << s;
      holdover += e.time_quality == timing::ClockQuality::kHoldover ? 1 : 0;
      worst_ns = std::max(worst_ns, err);
      sigma_end_ns = e.time_sigma_ns;
      EXPECT_LT(err, 3.0 * e.time_sigma_ns + 100.0) << "within the model's own sigma at " << s;
    } else if (s >= 160.0 && relocked_s < 0 && e.time_quality == timing::ClockQuality::kLocked) {
      relocked_s = s;
    }
    if (s >= 165.0) {
      EXPECT_LT(err, 100.0) << s;
    }
  }
  EXPECT_GE(holdover, 56u);
  EXPECT_LT(worst_ns, 1000.0);
  EXPECT_GE(relocked_s, 160.0);
  EXPECT_LE(relocked_s, 162.0);
  EXPECT_EQ(r.report.nav.lc_status, "navigating");
  std::printf(
      "PPS loss 60 s: holdover at %zu epochs, worst board-time error %.0f ns (sigma at the end "
      "%.0f ns), locked again at %.0f s\n",
      holdover, worst_ns, sigma_end_ns, relocked_s);
}

// -------------------------------------------------------------- clock step --

// GIVEN the drive WHEN the board clock as the PPS edges see it steps by
// 50 us at 100 s THEN the clock model refuses the first stepped edges
// (step_edges, 3), then detects and counts one step, re-initialises on the
// stepped mapping, locks again, and maps every later epoch with the step.
TEST(FirmwareFaults, GivenABoardClockStepThenItIsDetectedCountedAndTheClockRelocks) {
  const FaultRun r = run_to_end(fault_folder("step", "  - clock_step: {at: 100, ns: 50000}\n"));
  ASSERT_FALSE(r.nav.empty());
  const NavReport& n = r.report.nav;
  EXPECT_EQ(n.clock.steps_detected, 1u);
  EXPECT_EQ(nominal_run().report.nav.clock.steps_detected, 0u);
  EXPECT_EQ(n.clock_quality, "locked");
  double stepped_s = -1.0, relocked_s = -1.0;
  for (const NavEpoch& e : r.nav) {
    const double s = since_start_s(r, e.time);
    const double err = static_cast<double>(e.board_ns - replay_board_ns(r, e.time));
    if (stepped_s < 0 && std::abs(err - 50'000.0) < 100.0)
      stepped_s = s;
    if (stepped_s < 0) {
      EXPECT_LT(std::abs(err), 100.0) << "the old mapping until the step is confirmed, at " << s;
      continue;
    }
    EXPECT_LT(std::abs(err - 50'000.0), 100.0) << "mapped with the step at " << s;
    if (relocked_s < 0 && e.time_quality == timing::ClockQuality::kLocked)
      relocked_s = s;
    if (relocked_s < 0) {
      EXPECT_NE(e.time_quality, timing::ClockQuality::kLocked) << s;
    }
  }
  // Confirmed by the third stepped edge (102 s), converged again after
  // lock_edges (10) accepted edges: the epochs in between have no fine time
  // and are left out of the estimator (counted).
  EXPECT_GE(stepped_s, 103.0);
  EXPECT_LE(stepped_s, 114.0);
  EXPECT_GE(relocked_s, stepped_s);
  EXPECT_LE(relocked_s, 114.0);
  const std::uint64_t untimed =
      n.counts.gnss_without_time - nominal_run().report.nav.counts.gnss_without_time;
  EXPECT_GE(untimed, 1u);
  EXPECT_LE(untimed, 14u);
  EXPECT_EQ(r.report.nav.lc_status, "navigating");
  std::printf(
      "clock step 50 us at 100 s: %llu step detected, %llu epochs without fine time, stepped "
      "mapping from %.0f s, locked at %.0f s\n",
      static_cast<unsigned long long>(n.clock.steps_detected),
      static_cast<unsigned long long>(untimed), stepped_s, relocked_s);
}

// -------------------------------------------------------------- stuck axis --

// GIVEN the drive WHEN the BMI088 model's gyro z axis holds its last raw
// value for 10 s (100..110 s) THEN the driver sees the same raw value repeat
// (stuck_sample_limit, 200 samples) and counts a stuck-data fault, the
// samples it flags are not delivered, and after the window the IMU and the
// navigation run on with no further fault.
TEST(FirmwareFaults, GivenAStuckGyroAxisThenTheDriverFlagsItAndTheNavigationGoesOn) {
  const FaultRun r = run_to_end(
      fault_folder("stuck", "  - imu_stuck_axis: {die: gyro, axis: z, from: 100, to: 110}\n"));
  const FaultRun& nominal = nominal_run();
  const auto& d = r.report.imu.driver;
  EXPECT_EQ(nominal.report.imu.driver.stuck_faults, 0u) << "the nominal gyro never repeats so long";
  EXPECT_GE(d.stuck_faults, 1u);
  EXPECT_GT(d.faulty_reads, nominal.report.imu.driver.faulty_reads);
  EXPECT_EQ(r.report.imu.driver_state, nominal.report.imu.driver_state) << "recovered by the end";
  EXPECT_EQ(r.report.nav.lc_status, "navigating");
  const double lc = lc_rms_m(r, 120.0, 1e9), lc_nominal = lc_rms_m(nominal, 120.0, 1e9);
  EXPECT_LT(lc, lc_nominal + 0.2);
  std::printf(
      "stuck gyro z 10 s: %llu stuck faults, %llu faulty reads, %llu resets, samples %llu "
      "(nominal %llu); LC horizontal RMS from 120 s %.3f m (nominal %.3f m)\n",
      static_cast<unsigned long long>(d.stuck_faults),
      static_cast<unsigned long long>(d.faulty_reads), static_cast<unsigned long long>(d.resets),
      static_cast<unsigned long long>(d.samples),
      static_cast<unsigned long long>(nominal.report.imu.driver.samples), lc, lc_nominal);
}

// ------------------------------------------------------- IMU FIFO overflow --

// Largest horizontal LC error (m) over the epochs in [from_s, to_s).
double lc_max_m(const FaultRun& r, double from_s, double to_s) {
  double worst = 0.0;
  for (const NavEpoch& e : r.nav) {
    const double s = since_start_s(r, e.time);
    if (s >= from_s && s < to_s)
      worst = std::max(worst, horizontal_error_m(e.time, e.antenna_position_ecef_m));
  }
  return worst;
}

// GIVEN the drive WHEN the IMU reader is held for 2.5 s at 100 s (no FIFO
// read: the BMI088 model's gyro FIFO, 100 frames = 1 s at 100 Hz, sets its
// overrun flag and stops; the accel FIFO, 1 kB = 146 frames, drops its
// oldest frames and leads with a skip frame) THEN the driver counts the
// overflow, drops the overflowed batch, flushes and runs on; the estimator
// sees one long IMU step (bridged, counted in imu_gaps) instead of frames
// stamped wrongly; every GNSS epoch is still used; and the error stays
// bounded: its largest value over the 10 s from the pause within 0.3 m of
// the fault-free run's (the GNSS fixes, SPP at about 0.4 m, hold the
// position while the IMU is blind).
TEST(FirmwareFaults, GivenTheImuReaderHeldThenTheFifoOverflowIsCountedAndTheGapBridged) {
  const FaultRun r =
      run_to_end(fault_folder("fifo", "  - imu_fifo_overflow: {at: 100, pause_s: 2.5}\n"));
  const FaultRun& nominal = nominal_run();
  ASSERT_FALSE(r.nav.empty());
  const auto& d = r.report.imu.driver;
  const auto& dn = nominal.report.imu.driver;
  EXPECT_EQ(dn.fifo_overflows, 0u) << "the nominal reader keeps up";
  EXPECT_GE(d.fifo_overflows, 1u);
  EXPECT_GT(d.dropped_frames, dn.dropped_frames) << "the overflowed batch is dropped, counted";
  EXPECT_GE(r.report.imu.reader.held_steps, 50u) << "2.5 s in steps of one 50 ms watermark";
  EXPECT_EQ(nominal.report.imu.reader.held_steps, 0u);
  // The gap the estimator sees: the pause, less the watermark batch (50 ms)
  // read as it began, plus less than a second (the overflowed batch dropped).
  const double gap_s = static_cast<double>(r.report.imu.sink.max_gap_ns) * 1e-9;
  EXPECT_GE(gap_s, 2.45);
  EXPECT_LT(gap_s, 3.6);
  EXPECT_EQ(r.report.imu.sink.non_increasing, 0u) << "no frame stamped out of order";
  EXPECT_GE(r.report.nav.lc.imu_gaps, nominal.report.nav.lc.imu_gaps + 1);
  EXPECT_EQ(r.report.nav.counts.imu_refused, 0u);
  EXPECT_EQ(r.report.nav.counts.gnss_fed, nominal.report.nav.counts.gnss_fed);
  EXPECT_EQ(r.report.nav.counts.gnss_refused, 0u);
  EXPECT_EQ(r.report.nav.lc.gnss_used, nominal.report.nav.lc.gnss_used)
      << "every GNSS epoch still used: the two that came while the IMU was silent waited for it";
  EXPECT_EQ(r.report.nav.lc_status, "navigating");
  EXPECT_EQ(r.report.imu.driver_state, nominal.report.imu.driver_state);
  const double worst = lc_max_m(r, 100.0, 110.0);
  const double worst_nominal = lc_max_m(nominal, 100.0, 110.0);
  EXPECT_LT(worst, worst_nominal + 0.3);
  const double after = lc_rms_m(r, 110.0, 1e9), after_nominal = lc_rms_m(nominal, 110.0, 1e9);
  EXPECT_LT(after, after_nominal + 0.05);
  std::printf(
      "IMU reader held 2.5 s: %llu FIFO overflows, %llu frames dropped (nominal %llu), IMU gap "
      "%.2f s, %llu LC gaps; worst LC horizontal error 100..110 s %.3f m (nominal %.3f m), RMS "
      "from 110 s %.3f m (nominal %.3f m)\n",
      static_cast<unsigned long long>(d.fifo_overflows),
      static_cast<unsigned long long>(d.dropped_frames),
      static_cast<unsigned long long>(dn.dropped_frames), gap_s,
      static_cast<unsigned long long>(r.report.nav.lc.imu_gaps), worst, worst_nominal, after,
      after_nominal);
}

// --------------------------------------------------------- IMU saturation --

// GIVEN the drive WHEN the BMI088 model's input is beyond its range for
// 0.25 s twice: the forward accelerometer axis at -300 m/s^2 (a 30 g shock;
// the replay's range is 3 g) at 100 s, the gyro z axis at 3000 deg/s (range
// 125 deg/s) at 140 s, while the vehicle's path goes on as recorded (a shock
// through the mount) THEN the samples come out at the full-scale code, the
// driver counts them, each sample is flagged clipped on its die, the IMU
// stage bridges the clipped die with its last unclipped values (counted), no
// sample is refused, and the navigation is unharmed: the largest error in
// the 10 s after each shock stays within 0.3 m of the fault-free run's.
// Integrated as measured, 0.25 s at the 3 g clip is 7 m/s of false velocity
// and 0.25 s at the 125 deg/s clip a 31 degree heading error.
TEST(FirmwareFaults, GivenSaturatingImuInputThenClippedSamplesAreFlaggedBridgedAndHarmless) {
  const FaultRun r = run_to_end(fault_folder(
      "saturation",
      "  - imu_saturation: {die: accel, axis: x, from: 100, to: 100.25, value: -300}\n"
      "  - imu_saturation: {die: gyro, axis: z, from: 140, to: 140.25, value: 3000}\n"));
  const FaultRun& nominal = nominal_run();
  ASSERT_FALSE(r.nav.empty());
  const auto& reader = r.report.imu.reader;
  EXPECT_EQ(nominal.report.imu.driver.saturated_samples, 0u);
  EXPECT_EQ(nominal.report.imu.reader.clipped, 0u);
  // 25 accel and 25 gyro frames at 100 Hz (one more where the interpolation
  // reaches a clipped accel frame).
  EXPECT_GE(r.report.imu.driver.saturated_samples, 50u);
  EXPECT_LE(r.report.imu.driver.saturated_samples, 52u);
  EXPECT_GE(reader.clipped, 50u);
  EXPECT_LE(reader.clipped, 54u);
  EXPECT_EQ(reader.clipped_bridged, reader.clipped);
  EXPECT_EQ(r.report.nav.counts.imu_refused, 0u);
  EXPECT_EQ(r.report.imu.driver.stuck_faults, 0u) << "0.25 s at the clip is not a stuck axis";
  EXPECT_EQ(r.report.nav.lc_status, "navigating");
  const double accel_worst = lc_max_m(r, 100.0, 110.0);
  const double accel_nominal = lc_max_m(nominal, 100.0, 110.0);
  const double gyro_worst = lc_max_m(r, 140.0, 150.0);
  const double gyro_nominal = lc_max_m(nominal, 140.0, 150.0);
  EXPECT_LT(accel_worst, accel_nominal + 0.3);
  EXPECT_LT(gyro_worst, gyro_nominal + 0.3);
  std::printf(
      "IMU saturation (accel x 30 g, gyro z 3000 deg/s, 0.25 s each): %llu frames at full scale, "
      "%llu samples clipped, %llu bridged; worst LC horizontal error after the accel shock %.3f "
      "m (nominal %.3f m), after the gyro one %.3f m (nominal %.3f m)\n",
      static_cast<unsigned long long>(r.report.imu.driver.saturated_samples),
      static_cast<unsigned long long>(reader.clipped),
      static_cast<unsigned long long>(reader.clipped_bridged), accel_worst, accel_nominal,
      gyro_worst, gyro_nominal);
}

// ----------------------------------------------------------- late messages --

// GIVEN the drive WHEN, for 30 s from 100 s, each epoch's logs (its TIME log
// with its RANGE log) reach the UART late by a delay drawn uniformly from
// [50, 2500] ms (seed 5; at 1 Hz a delay above the interval lets the next
// epoch overtake) THEN the rule holds: an epoch more than 2 s late
// (max_gnss_lateness_s, arrival less its board time) is dropped, counted and
// logged; every other one is used, out of order too (the estimator joins or
// inserts its state in the window) and gets its solution from the window;
// nothing else is lost; the clock model stays locked (edges whose TIME log
// came too late are inferred); and the navigation stays within 0.2 m of the
// fault-free run's at every epoch both have (a dropped epoch is one more
// second of IMU propagation between fixes, a few cm).
TEST(FirmwareFaults, GivenLateAndOutOfOrderEpochsThenThoseWithinTheLimitAreUsedAndTheRestCounted) {
  const FaultRun r = run_to_end(fault_folder(
      "late", "  - late_messages: {at: 100, duration: 30, min_ms: 50, max_ms: 2500, seed: 5}\n"));
  const FaultRun& nominal = nominal_run();
  ASSERT_FALSE(r.nav.empty());
  const NavStageCounts& c = r.report.nav.counts;
  const NavStageCounts& cn = nominal.report.nav.counts;
  EXPECT_EQ(r.report.replay.late_epochs, 30u);
  EXPECT_GE(r.report.replay.overtaken_epochs, 5u) << "epochs sent after a newer one";
  EXPECT_EQ(cn.gnss_late_dropped, 0u);
  EXPECT_EQ(cn.gnss_out_of_order, 0u);
  EXPECT_LT(cn.gnss_lateness_ns_max, 200'000'000) << "nominal: latency and line time";
  EXPECT_EQ(r.spp.size(), nominal.spp.size()) << "every epoch arrives and is solved";
  // The delays the plan drew (the same generator and distribution).
  std::mt19937_64 gen(5);
  std::uniform_int_distribution<std::int64_t> draw(50'000'000, 2'500'000'000);
  std::map<std::int64_t, double> delay_s;  // by epoch time (ms) in the window
  for (const EpochSolution& e : nominal.spp) {
    const double s = since_start_s(nominal, e.time);
    if (s >= 100.0 && s < 130.0)
      delay_s[e.time.ns() / 1'000'000] = static_cast<double>(draw(gen)) * 1e-9;
  }
  ASSERT_EQ(delay_s.size(), 30u);
  // Dropped: those more than 2 s late; counted, nothing else lost.
  EXPECT_GE(c.gnss_late_dropped, 1u);
  EXPECT_EQ(c.gnss_fed + c.gnss_late_dropped, cn.gnss_fed);
  EXPECT_EQ(c.gnss_refused, 0u);
  EXPECT_EQ(r.report.nav.lc.gnss_too_old, 0u);
  EXPECT_EQ(r.report.nav.lc.gnss_used + c.gnss_late_dropped, nominal.report.nav.lc.gnss_used)
      << "every epoch fed is used";
  EXPECT_GE(c.gnss_out_of_order, 3u) << "fed after a newer epoch";
  EXPECT_LE(c.gnss_lateness_ns_max, 2'000'000'000);
  EXPECT_GE(c.gnss_lateness_ns_max, 1'500'000'000);
  EXPECT_EQ(c.epochs_unsolved, cn.epochs_unsolved) << "only those before the heading";
  EXPECT_EQ(r.nav.size() + c.gnss_late_dropped, nominal.nav.size());
  std::map<std::int64_t, const NavEpoch*> have;
  std::size_t late = 0, out_of_order = 0;
  double newest_s = -1.0;
  for (const NavEpoch& e : r.nav) {
    have[e.time.ns()] = &e;
    late += e.late ? 1 : 0;
    const double s = since_start_s(r, e.time);
    if (s >= 100.0 && s < 135.0) {
      EXPECT_EQ(e.time_quality, timing::ClockQuality::kLocked) << s;
    }
    out_of_order += s < newest_s ? 1 : 0;
    newest_s = std::max(newest_s, s);
  }
  EXPECT_EQ(late, c.epochs_late);
  EXPECT_GE(out_of_order, 3u) << "kept as they came";
  std::size_t missing = 0;
  double worst_m = 0.0;
  for (const NavEpoch& e : nominal.nav) {
    const auto it = have.find(e.time.ns());
    const auto d = delay_s.find(e.time.ns() / 1'000'000);
    if (it == have.end()) {
      ++missing;
      ASSERT_NE(d, delay_s.end()) << "lost outside the window: " << since_start_s(nominal, e.time);
      EXPECT_GT(d->second, 1.8) << "lost within the limit";
      continue;
    }
    if (d != delay_s.end()) {
      EXPECT_LT(d->second, 2.0) << "more than 2 s late yet used";
    }
    worst_m =
        std::max(worst_m, (it->second->antenna_position_ecef_m - e.antenna_position_ecef_m).norm());
  }
  EXPECT_EQ(missing, c.gnss_late_dropped);
  EXPECT_LT(worst_m, 0.2);
  EXPECT_EQ(r.report.nav.clock_quality, "locked");
  EXPECT_GE(r.report.nav.clock.inferred_edges, 1u);
  EXPECT_EQ(r.report.nav.clock.outlier_edges, nominal.report.nav.clock.outlier_edges);
  EXPECT_EQ(r.report.nav.lc_status, "navigating");
  const double rms = lc_rms_m(r, 100.0, 140.0), rms_nominal = lc_rms_m(nominal, 100.0, 140.0);
  std::printf(
      "late messages 50..2500 ms for 30 s: %llu epochs sent after a newer one; %llu dropped "
      "(over 2 s late), %llu fed out of order, latest used %.2f s; %llu solutions from the "
      "window; worst difference from the fault-free run %.3f m; LC horizontal RMS 100..140 s "
      "%.3f m (nominal %.3f m); %llu PPS edges inferred\n",
      static_cast<unsigned long long>(r.report.replay.overtaken_epochs),
      static_cast<unsigned long long>(c.gnss_late_dropped),
      static_cast<unsigned long long>(c.gnss_out_of_order),
      static_cast<double>(c.gnss_lateness_ns_max) * 1e-9,
      static_cast<unsigned long long>(c.epochs_late), worst_m, rms, rms_nominal,
      static_cast<unsigned long long>(r.report.nav.clock.inferred_edges));
}

// ----------------------------------------------------------- position jump --

// Horizontal and 3-D difference (m) of `p` from the truth at `t` moved by
// `enu_m` (east, north, up); negative: no truth.
std::pair<double, double> displaced_error_m(GpsTime t, const Eigen::Vector3d& p,
                                            const Eigen::Vector3d& enu_m) {
  const auto it = truth().find(t.ns() / 1'000'000);
  if (it == truth().end())
    return {-1.0, -1.0};
  const Eigen::Matrix3d r = rotation_ecef_to_enu(ecef_to_geodetic(it->second));
  const Eigen::Vector3d enu = r * (p - it->second) - enu_m;
  return {std::hypot(enu.x(), enu.y()), enu.norm()};
}

// GIVEN the drive WHEN at 120 s the rover's observations become those of an
// antenna 20 m further east (code and phase of every satellite moved by the
// range change along its line of sight, satellites from the broadcast
// ephemeris) THEN the SPP follows at once: against the displaced truth its
// error is the nominal one, which checks the injected geometry. The
// GNSS/INS (jump handling on in the navigation stage, loose_coupling.hpp)
// flags, coasts and recovers: the first fixes after the jump are beyond 5
// sigma of its INS prediction and held out (the INS coasts, the status turns
// dead-reckoning), and when jump_reset_epochs (5) of them in a row agree the
// window is re-anchored onto the moved antenna (once); two seconds later the
// GNSS/INS is within a metre of the displaced truth and navigating again.
// The fault-free run holds and re-anchors nothing.
TEST(FirmwareFaults, GivenAnAntennaJumpThenTheSppFollowsAndTheGnssInsCoastsThenReanchors) {
  const FaultRun r =
      run_to_end(fault_folder("jump", "  - position_jump: {at: 120, east: 20, north: 0, up: 0}\n"));
  const FaultRun& nominal = nominal_run();
  ASSERT_FALSE(r.nav.empty());
  const Eigen::Vector3d jump(20.0, 0.0, 0.0);
  constexpr double kAt = 120.0;
  constexpr std::uint64_t kResetEpochs = 5;  // the navigation stage's jump_reset_epochs
  EXPECT_GT(r.report.replay.jumped_signals, 100u * 10u);
  EXPECT_EQ(r.report.replay.jump_sats_unknown, 0u);
  // The SPP against the displaced truth from the jump on, the fault-free SPP against the truth.
  std::vector<double> spp_h, nominal_h;
  for (const EpochSolution& e : r.spp) {
    const double s = since_start_s(r, e.time);
    if (s >= kAt && e.status == gnss::SppStatus::kOk)
      spp_h.push_back(displaced_error_m(e.time, e.position_ecef_m, jump).first);
  }
  for (const EpochSolution& e : nominal.spp) {
    const double s = since_start_s(nominal, e.time);
    if (s >= kAt && e.status == gnss::SppStatus::kOk)
      nominal_h.push_back(horizontal_error_m(e.time, e.position_ecef_m));
  }
  ASSERT_GE(spp_h.size(), 90u);
  EXPECT_LT(rms(spp_h), rms(nominal_h) + 0.1) << "the SPP is at the displaced antenna";
  // Fault-free: every fix inside the gate.
  const ins::LcCounters& c0 = nominal.report.nav.lc;
  EXPECT_EQ(c0.fixes_beyond_gate, 0u);
  EXPECT_EQ(c0.jump_held, 0u);
  EXPECT_EQ(c0.jump_reanchors, 0u);
  EXPECT_GT(c0.fixes_gated, 150u);
  EXPECT_LT(c0.innovation_max_m, 5.0);
  // The jump: one run of held fixes, the last of them re-anchoring; every
  // other fix used as in the fault-free run.
  const NavReport& n = r.report.nav;
  EXPECT_EQ(n.lc.fixes_beyond_gate, kResetEpochs);
  EXPECT_EQ(n.lc.beyond_gate_run_max, kResetEpochs);
  EXPECT_EQ(n.lc.jump_held, kResetEpochs);
  EXPECT_EQ(n.lc.jump_reanchors, 1u);
  EXPECT_EQ(n.lc.jump_rejected, 0u);
  EXPECT_EQ(n.lc.gnss_used + kResetEpochs - 1, c0.gnss_used) << "all but the held ones";
  EXPECT_EQ(n.lc.position_outliers, 0u);
  EXPECT_EQ(n.counts.gnss_refused, 0u);
  EXPECT_GT(n.lc.innovation_max_m, 19.0);
  EXPECT_LT(n.lc.innovation_max_m, 21.0);
  // The GNSS/INS against the displaced truth: coasting (flagged) while the
  // fixes are held, within a metre from 2 s after the re-anchoring fix on.
  const double settled_s = kAt + static_cast<double>(kResetEpochs) + 2.0;
  double worst_after = 0.0, at_121 = -1.0;
  int settled = 0, coasting = 0;
  for (const NavEpoch& e : r.nav) {
    const double s = since_start_s(r, e.time);
    const double h = displaced_error_m(e.time, e.antenna_position_ecef_m, jump).first;
    if (std::abs(s - 121.0) < 0.5)
      at_121 = h;
    if (s >= kAt + 2.0 && s < kAt + static_cast<double>(kResetEpochs) - 1.0 &&
        e.status == ins::LcStatus::kDeadReckoning)
      ++coasting;
    if (s >= settled_s && h >= 0.0) {
      worst_after = std::max(worst_after, h);
      ++settled;
      EXPECT_EQ(e.status, ins::LcStatus::kNavigating) << s;
    }
  }
  ASSERT_GE(at_121, 0.0);
  ASSERT_GE(settled, 50);
  EXPECT_GT(at_121, 15.0) << "coasting at the old position";
  EXPECT_GE(coasting, 2) << "the coast is flagged";
  EXPECT_LT(worst_after, 1.0);
  std::printf(
      "antenna jump 20 m east at 120 s: %llu signals moved; SPP horizontal RMS against the "
      "displaced truth %.3f m (fault-free %.3f m); %llu fixes held (largest innovation %.1f m), "
      "%llu re-anchor; GNSS/INS horizontal error against the displaced truth %.1f m at 121 s, "
      "at most %.3f m from %.0f s on (%d epochs)\n",
      static_cast<unsigned long long>(r.report.replay.jumped_signals), rms(spp_h), rms(nominal_h),
      static_cast<unsigned long long>(n.lc.jump_held), n.lc.innovation_max_m,
      static_cast<unsigned long long>(n.lc.jump_reanchors), at_121, worst_after, settled_s,
      settled);
}

}  // namespace
}  // namespace gici::fw
