// gici-fw replaying recording folders: RINEX through the Tersus path into the
// decoder and SPP, an IMU log through the BMI088 model into the IMU thread.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <string>
#include <thread>

#include "../../support/gici_test_emulator.hpp"
#include "gici/bmi088/bmi088.hpp"
#include "gici/core/alloc_counter.hpp"
#include "gici/core/firmware_config.hpp"
#include "gici/core/logging.hpp"
#include "gici/drivers/tersus/oem4_decoder.hpp"
#include "gici/drivers/uart_stream/uart_stream_reader.hpp"
#include "gici/fw/firmware.hpp"
#include "gici/fw/gnss_stream_stage.hpp"
#include "gici/fw/imu_stage.hpp"
#include "gici/fw/spp_stage.hpp"
#include "gici/replay/rinex_replay.hpp"
#include "gici/sim/sim_bmi088.hpp"
#include "gici/sim/sim_clock.hpp"
#include "gici/sim/sim_spi.hpp"
#include "gici/sim/sim_uart.hpp"
#include "gici/solution/pos_file.hpp"

namespace gici::fw {
namespace {

namespace fs = std::filesystem;

const std::string kKamakura = std::string(GICI_SHARED_DATA_DIR) + "/rtk-kamakura";
const std::string kGiciSim =
    gici::test::emulator_prefix() + std::string(GICI_BINARY_DIR) + "/tools/sim/gici-sim";
const std::string kGiciPos =
    gici::test::emulator_prefix() + std::string(GICI_BINARY_DIR) + "/tools/pos/gici-pos";

#define REQUIRE_KAMAKURA()                                                    \
  if (!fs::exists(kKamakura + "/SEPT265G.21O")) {                             \
    GTEST_SKIP() << "real data folder absent: " << kKamakura << " not found"; \
  }

int run_command(const std::string& command) {
  const int status = std::system((command + " > /dev/null 2>&1").c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

fs::path temp_dir(const std::string& name) {
  const fs::path dir =
      fs::temp_directory_path() / ("gici_fw_folder_" + std::to_string(::getpid()) + "_" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

// A folder with a manifest naming the Kamakura rover and its navigation file
// in place (nothing copied).
fs::path kamakura_folder() {
  const fs::path dir = temp_dir("kamakura");
  std::ofstream(dir / "replay.yaml") << "# rtk-kamakura rover\nobs: " << kKamakura
                                     << "/SEPT265G.21O\nnav: [" << kKamakura << "/SEPT2650.21P]\n";
  return dir;
}

// gici-sim's open-sky drive (220 s: RINEX rover + nav and a 100 Hz IMU).
const fs::path& simulated_folder() {
  static const fs::path dir = [] {
    const fs::path d = temp_dir("sim");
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

struct RunResult {
  FirmwareReport report;
  std::vector<EpochSolution> solutions;
};

RunResult run_to_end(const FirmwareConfig& cfg) {
  auto fw = Firmware::create(cfg, "");
  EXPECT_TRUE(fw.ok()) << (fw.ok() ? "" : fw.error().message());
  if (!fw.ok())
    return {};
  const Status run = (*fw)->run();
  EXPECT_TRUE(run.ok()) << (run.ok() ? "" : run.error().message());
  return {(*fw)->report(), (*fw)->solutions()};
}

struct SppComparison {
  std::uint64_t solved = 0;
  std::uint64_t reference = 0;
  double worst_m = 0.0;
};

// gici-pos SPP (`pos_args`) on the same files against the firmware's epochs.
SppComparison compare_with_gici_pos(const RunResult& r, const fs::path& dir,
                                    const std::string& pos_args, const std::string& files) {
  SppComparison c;
  const fs::path pos = dir / "spp.pos";
  EXPECT_EQ(run_command(kGiciPos + " --mode spp --smoothing 0 --coordinates xyz " + pos_args +
                        " -o " + pos.string() + " " + files),
            0);
  auto file = solution::read_pos_file(pos.string());
  EXPECT_TRUE(file.ok()) << (file.ok() ? "" : file.error().message());
  if (!file.ok())
    return c;
  std::map<std::int64_t, Eigen::Vector3d> reference;
  for (const NavSolution& s : file->solutions)
    reference[s.time.ns()] = s.position_ecef_m;
  c.reference = reference.size();
  for (const EpochSolution& s : r.solutions) {
    const auto it = reference.find(s.time.ns());
    if (s.status != gnss::SppStatus::kOk) {
      EXPECT_TRUE(it == reference.end()) << "gici-pos solved an epoch the firmware did not";
      continue;
    }
    ++c.solved;
    EXPECT_TRUE(it != reference.end()) << "epoch " << s.time.ns() << " only in the firmware";
    if (it != reference.end())
      c.worst_m = std::max(c.worst_m, (s.position_ecef_m - it->second).norm());
  }
  return c;
}

// The estimator thread's SPP on the RINEX -> OEM4 -> decoder path gives the
// positions gici-pos computes from the RINEX files directly (same solver
// configuration: GPS, GLONASS, Galileo, BeiDou, 15 deg, L1, no smoothing).
TEST(FirmwareFolder, GivenTheKamakuraRoverThenSppOnTheEstimatorThreadMatchesGiciPosToAMillimetre) {
  REQUIRE_KAMAKURA();
  const fs::path dir = kamakura_folder();
  const RunResult r = run_to_end(folder_config(dir));
  EXPECT_EQ(r.report.end_reason, "end of replay");
  EXPECT_EQ(r.report.replay.epochs, 360u);
  EXPECT_EQ(r.report.spp.epochs, 360u);
  EXPECT_EQ(r.report.counts.frames_by_id[43], 360u);
  EXPECT_EQ(r.report.framer.dropped_bytes(), 0u);
  EXPECT_GT(r.report.spp.solved, 350u);
  EXPECT_EQ(r.report.spp.solved + r.report.spp.failed, 360u);
  ASSERT_EQ(r.solutions.size(), 360u);
  const SppComparison c =
      compare_with_gici_pos(r, dir, "", kKamakura + "/SEPT265G.21O " + kKamakura + "/SEPT2650.21P");
  EXPECT_EQ(c.solved, c.reference);
  EXPECT_LT(c.worst_m, 1e-3) << "largest firmware - gici-pos difference";
  std::printf(
      "firmware SPP (kamakura): %llu epochs solved, largest difference to gici-pos %.2e m\n",
      static_cast<unsigned long long>(c.solved), c.worst_m);
  fs::remove_all(dir);
}

// NYA1 (24 h, CRINEX + gzip): its Galileo and BeiDou signals are tracked in
// codes (C1X, C5X, C2X, ...) that have no RANGE signal type, so they do not
// reach the firmware and its SPP is GPS-only; it equals gici-pos GPS-only.
TEST(FirmwareFolder, GivenNya1ThenSppOnTheEstimatorThreadMatchesGiciPosGpsOnlyToAMillimetre) {
  const std::string d =
      std::string(GICI_SHARED_DATA_DIR) + "/spp-nya1/NYA100NOR_S_20241240000_01D_";
  if (!fs::exists(d + "30S_MO.crx.gz"))
    GTEST_SKIP() << "real data folder absent: " << GICI_SHARED_DATA_DIR << "/spp-nya1 not found";
  const fs::path dir = temp_dir("nya1");
  std::ofstream(dir / "replay.yaml") << "obs: " << d << "30S_MO.crx.gz\nnav: [" << d
                                     << "GN.rnx.gz, " << d << "EN.rnx.gz, " << d << "CN.rnx.gz]\n";
  const RunResult r = run_to_end(folder_config(dir));
  EXPECT_EQ(r.report.spp.epochs, 2880u);
  ASSERT_EQ(r.solutions.size(), 2880u);
  const SppComparison c = compare_with_gici_pos(
      r, dir, "--systems G",
      d + "30S_MO.crx.gz " + d + "GN.rnx.gz " + d + "EN.rnx.gz " + d + "CN.rnx.gz");
  EXPECT_EQ(c.solved, c.reference);
  EXPECT_GT(c.solved, 2800u);
  EXPECT_LT(c.worst_m, 1e-3) << "largest firmware - gici-pos difference";
  std::printf("firmware SPP (nya1): %llu epochs solved, largest difference to gici-pos %.2e m\n",
              static_cast<unsigned long long>(c.solved), c.worst_m);
  fs::remove_all(dir);
}

TEST(FirmwareFolder, GivenTheSimulatedDriveWhenReplayedAtMaxSpeedThenGnssAndImuArriveWhole) {
  const fs::path& dir = simulated_folder();
  ASSERT_TRUE(fs::exists(dir / "imu.csv"));
  const RunResult r = run_to_end(folder_config(dir));
  EXPECT_EQ(r.report.end_reason, "end of replay");
  EXPECT_TRUE(r.report.imu.present);
  EXPECT_EQ(r.report.spp.epochs, r.report.replay.epochs);
  EXPECT_EQ(r.report.spp.failed, 0u);
  // Every IMU record inside the window arrives once, 10 ms apart, nothing lost.
  const auto& imu = r.report.imu;
  EXPECT_EQ(imu.sink.samples + 1, r.report.replay.imu_records)
      << "the first record sits before the model's first sample at or after it";
  EXPECT_EQ(imu.sink.max_gap_ns, 10'000'000);
  EXPECT_EQ(imu.sink.non_increasing, 0u);
  EXPECT_EQ(imu.reader.dropped_full, 0u);
  EXPECT_EQ(imu.ring_overflow, 0u);
  EXPECT_EQ(imu.driver.fifo_overflows, 0u);
  EXPECT_EQ(imu.driver.interrupt_timeouts, 0u);
  EXPECT_EQ(imu.driver.continued_batches, 0u);
  EXPECT_EQ(imu.driver_state, "running");
  // Mean specific force of a car on a road: gravity, down (FRD body frame).
  EXPECT_NEAR(imu.sink.accel_sum[2] / static_cast<double>(imu.sink.samples), -9.8, 0.1);
}

TEST(FirmwareFolder, GivenTheSameFolderTwiceAtMaxSpeedThenWhatWasReceivedIsIdentical) {
  const fs::path& dir = simulated_folder();
  const std::string first = format_received(run_to_end(folder_config(dir)).report);
  FirmwareConfig other = folder_config(dir);
  other.rings.gnss_bytes = 16;  // other thread interleavings, same input
  other.rings.imu_samples = 8;
  const std::string second = format_received(run_to_end(other).report);
  EXPECT_EQ(first, second);
  EXPECT_NE(first.find("IMU (BMI088 FIFO): "), std::string::npos) << first;
  EXPECT_NE(first.find("SPP: "), std::string::npos) << first;
}

TEST(FirmwareFolder, GivenAStopRequestDuringARealTimeReplayThenEveryThreadEndsAndTheReportSaysWhy) {
  const fs::path& dir = simulated_folder();
  FirmwareConfig cfg = folder_config(dir);
  cfg.replay.speed_factor = 1.0;
  auto fw = Firmware::create(cfg, "");
  ASSERT_TRUE(fw.ok()) << fw.error().message();
  std::thread stopper([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(1500));
    (*fw)->request_stop("SIGTERM");  // what the signal thread calls on SIGTERM
  });
  const auto t0 = std::chrono::steady_clock::now();
  const Status run = (*fw)->run();
  const double wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  stopper.join();
  EXPECT_TRUE(run.ok());
  const FirmwareReport& r = (*fw)->report();
  EXPECT_EQ(r.end_reason, "SIGTERM");
  EXPECT_LT(wall_s, 3.0) << "threads did not stop promptly";
  EXPECT_GT(r.imu.sink.samples, 20u) << "the IMU ran until the stop";
  EXPECT_LT(r.imu.sink.samples, 1000u);
  EXPECT_GT(r.spp.epochs, 0u);
  // What the producers pushed before they stopped was consumed, not lost.
  EXPECT_EQ(r.imu.sink.samples, r.imu.ring_pushed);
  EXPECT_EQ(r.counts.chunks, r.ring_pushed);
}

TEST(FirmwareFolder, GivenAManifestWithAnUnknownKeyThenTheErrorNamesFileAndLine) {
  const fs::path dir = temp_dir("badmanifest");
  std::ofstream(dir / "replay.yaml") << "obs: a.obs\nnavigation: b.rnx\n";
  auto fw = Firmware::create(folder_config(dir), "");
  ASSERT_FALSE(fw.ok());
  EXPECT_NE(fw.error().message().find("replay.yaml:2"), std::string_view::npos)
      << fw.error().message();
  EXPECT_NE(fw.error().message().find("navigation"), std::string_view::npos);
  fs::remove_all(dir);
}

TEST(FirmwareFolder, GivenAFolderWithoutObservationsThenTheErrorNamesTheMissingFile) {
  const fs::path dir = temp_dir("empty");
  auto fw = Firmware::create(folder_config(dir), "");
  ASSERT_FALSE(fw.ok());
  EXPECT_NE(fw.error().message().find("rover.obs"), std::string_view::npos) << fw.error().message();
  fs::remove_all(dir);
}

// --- IMU thread pieces on the register model ---------------------------------

struct ImuRig {
  ImuRig()
      : clock(sim::ClockMode::kMaxSpeed, 0),
        model(
            clock,
            [](std::int64_t) {
              sim::ImuTruth truth;
              truth.specific_force_m_s2 = {0.3, -0.2, 9.8};
              truth.angular_rate_rad_s = {0.01, 0.02, -0.03};
              return truth;
            },
            sim::SimBmi088Config{0.02, 0.002, 5}),
        accel("imu_accel", model.accel_model()),
        gyro("imu_gyro", model.gyro_model()) {}
  Result<std::unique_ptr<bmi088::Bmi088>> probe() {
    return bmi088::Bmi088::probe(accel, gyro, model.accel_int1(), model.gyro_int3(), clock, {});
  }
  sim::SimClock clock;
  sim::SimBmi088 model;
  sim::SimSpi accel;
  sim::SimSpi gyro;
};

// A consumer that falls behind: the real-time policy drops the newest sample
// and counts it, in the reader and in the ring, and the rest arrive in order.
TEST(FirmwareImu, GivenASlowConsumerWhenTheRingFillsThenOverflowIsCountedNotHidden) {
  ImuRig rig;
  auto imu = rig.probe();
  ASSERT_TRUE(imu.ok()) << imu.error().message();
  ImuRing ring(16);
  WakeSignal data_ready;
  WakeSignal space;
  ImuReader reader(**imu, ring, data_ready, space, ImuFullRingPolicy::kDrop);
  ImuSampleSink sink(ring, space);
  for (int i = 0; i < 10; ++i)  // 10 batches of 8 samples, nobody drains
    ASSERT_TRUE(reader.step(200'000'000).ok());
  const ImuReaderStats s = reader.stats();
  EXPECT_EQ(s.samples, 80u);
  EXPECT_EQ(s.pushed, 16u);
  EXPECT_EQ(s.dropped_full, 64u);
  EXPECT_EQ(ring.overflow_count(), 64u);
  EXPECT_EQ(ring.high_water(), 16u);
  EXPECT_EQ(sink.drain(), 16u);
  // The consumer keeps up again: nothing more is lost.
  for (int i = 0; i < 10; ++i) {
    ASSERT_TRUE(reader.step(200'000'000).ok());
    sink.drain();
  }
  EXPECT_EQ(reader.stats().dropped_full, 64u);
  EXPECT_EQ(sink.counts().samples, 96u);
  EXPECT_EQ(sink.counts().non_increasing, 0u);
}

// Steady state of the IMU thread's path: driver read (SPI, FIFO, interrupt),
// ring push, ring pop and counting allocate nothing.
TEST(FirmwareRealTime, ImuPathAllocatesNothingInSteadyState) {
  ImuRig rig;
  auto imu = rig.probe();
  ASSERT_TRUE(imu.ok());
  ImuRing ring(64);
  WakeSignal data_ready;
  WakeSignal space;
  ImuReader reader(**imu, ring, data_ready, space, ImuFullRingPolicy::kDrop);
  ImuSampleSink sink(ring, space);
  for (int i = 0; i < 50; ++i) {  // warm-up: health checks, temperature
    ASSERT_TRUE(reader.step(200'000'000).ok());
    sink.drain();
  }
  alloc::Mark mark;
  for (int i = 0; i < 500; ++i) {
    ASSERT_TRUE(reader.step(200'000'000).ok());
    sink.drain();
  }
  EXPECT_EQ(mark.thread_allocations(), 0u);
  EXPECT_EQ(sink.counts().samples, 550u * 8u);
  EXPECT_EQ(reader.stats().dropped_full, 0u);
}

// Steady state of the estimator thread's GNSS path: framing, OEM4 decoding
// (RANGE, ephemerides), the ephemeris store and one SPP solve per epoch
// allocate nothing (the real Kamakura rover through the RINEX replay).
TEST(FirmwareRealTime, DecodeAndSppPathAllocatesNothingPerEpoch) {
  REQUIRE_KAMAKURA();
  auto plan = replay::plan_rinex_replay(kKamakura + "/SEPT265G.21O", {kKamakura + "/SEPT2650.21P"},
                                        replay::RinexReplayOptions{});
  ASSERT_TRUE(plan.ok());
  sim::SimClock clock(sim::ClockMode::kMaxSpeed, 0);
  sim::SimUart uart("gnss_uart", clock, 460800);
  ASSERT_TRUE(replay::schedule_replay(*plan, uart).ok());
  drivers::uart_stream::ByteRing ring(64);
  WakeSignal data_ready;
  WakeSignal space;
  drivers::uart_stream::UartStreamReader reader(uart, ring, data_ready, space,
                                                drivers::uart_stream::FullRingPolicy::kDrop);
  GnssStreamStage stage("gnss_uart", ring, data_ready, space);
  SppStage spp(firmware_spp_config(), 128, 1000, 50'000'000);
  drivers::tersus::Oem4Decoder decoder(spp);
  stage.set_decoder(&decoder);
  while (spp.counts().epochs < 20) {
    ASSERT_TRUE(reader.step(1'000'000'000).ok());
    stage.drain();
  }
  alloc::Mark mark;
  while (spp.counts().epochs < 300) {
    ASSERT_TRUE(reader.step(1'000'000'000).ok());
    stage.drain();
  }
  EXPECT_EQ(mark.thread_allocations(), 0u);
  EXPECT_GT(spp.counts().solved, 270u);
}

}  // namespace
}  // namespace gici::fw
