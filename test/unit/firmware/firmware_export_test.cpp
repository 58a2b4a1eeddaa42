// gici-fw's IMU-rate export through the simulated board devices: the record
// UART (export_uart), the NMEA UART (nmea_uart) and the CAN bus, written to
// files after the run as `gici-fw --record/--nmea/--can` does, then read back
// with the project's decoders.
//
// What is simulated: gici-sim's default 220 s open-sky car drive (seed 3,
// a BMI088-class IMU at 100 Hz, GPS/Galileo/QZSS code and Doppler), replayed
// as fast as possible (lockstep) through the receiver UART, the BMI088 model
// and the PPS input; the export runs at the IMU rate with NMEA at 10 Hz and
// CAN at 50 Hz (the ExportConfig defaults).
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "../../support/gici_test_emulator.hpp"
#include "gici/core/constants.hpp"
#include "gici/core/firmware_config.hpp"
#include "gici/core/geodesy.hpp"
#include "gici/core/logging.hpp"
#include "gici/fw/firmware.hpp"
#include "gici/nav_export/nav_can.hpp"
#include "gici/nav_export/nav_record.hpp"
#include "gici/solution/nmea.hpp"

namespace gici::fw {
namespace {

namespace fs = std::filesystem;
using nav_export::NavExportState;

const std::string kGiciSim =
    gici::test::emulator_prefix() + std::string(GICI_BINARY_DIR) + "/tools/sim/gici-sim";

int run_command(const std::string& command) {
  const int status = std::system((command + " > /dev/null 2>&1").c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

const fs::path& work_dir() {
  static const fs::path dir = [] {
    const fs::path d = fs::temp_directory_path() / ("gici_fw_export_" + std::to_string(::getpid()));
    fs::remove_all(d);
    fs::create_directories(d);
    EXPECT_EQ(run_command(kGiciSim + " --seed 3 -o " + (d / "sim").string()), 0) << kGiciSim;
    return d;
  }();
  return dir;
}

FirmwareConfig folder_config() {
  FirmwareConfig cfg;
  cfg.replay.path = (work_dir() / "sim").string();
  cfg.threads.receiver.priority = 0;  // tests run with normal scheduling
  cfg.threads.estimator.priority = 0;
  cfg.threads.exporter.priority = 0;
  cfg.threads.imu.priority = 0;
  cfg.logging.level = log::Level::kError;
  return cfg;
}

std::string read_file(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

struct ExportRun {
  FirmwareReport report;
  std::vector<NavEpoch> nav;
  ExportFiles files;
};

// One max-speed replay with --record/--nmea/--can into files named by `tag`.
ExportRun run_with_files(const std::string& tag) {
  ExportRun out;
  out.files.record = (work_dir() / (tag + ".rec")).string();
  out.files.nmea = (work_dir() / (tag + ".nmea")).string();
  out.files.can = (work_dir() / (tag + ".can")).string();
  auto fw = Firmware::create(folder_config(), "");
  EXPECT_TRUE(fw.ok()) << (fw.ok() ? "" : fw.error().message());
  if (!fw.ok())
    return out;
  EXPECT_TRUE((*fw)->has_export_outputs());
  const Status run = (*fw)->run();
  EXPECT_TRUE(run.ok()) << (run.ok() ? "" : run.error().message());
  const Status written = (*fw)->write_export_files(out.files);
  EXPECT_TRUE(written.ok()) << (written.ok() ? "" : written.error().message());
  out.report = (*fw)->report();
  out.nav = (*fw)->navigation();
  return out;
}

const ExportRun& first_run() {
  static const ExportRun run = run_with_files("a");
  return run;
}

std::vector<NavExportState> decode_records(const std::string& bytes) {
  std::vector<NavExportState> out;
  const auto* data = reinterpret_cast<const std::uint8_t*>(bytes.data());
  std::size_t at = 0;
  while (at < bytes.size()) {
    auto r = nav_export::decode_record({data + at, bytes.size() - at});
    EXPECT_TRUE(r.ok()) << "record at byte " << at << ": " << (r.ok() ? "" : r.error().message());
    if (!r.ok())
      break;
    out.push_back(r->state);
    at += r->bytes;
  }
  return out;
}

Eigen::Vector3d ecef_of(const NavExportState& s) {
  return geodetic_to_ecef(Geodetic{s.lat_deg * kPi / 180.0, s.lon_deg * kPi / 180.0, s.height_m});
}

TEST(FirmwareExport,
     GivenAMaxSpeedReplayWithRecordFileThenEveryRecordDecodesInSequenceOnePerExportedSample) {
  const ExportRun& r = first_run();
  const NavReport& n = r.report.nav;
  ASSERT_TRUE(n.present);
  const std::string bytes = read_file(r.files.record);
  ASSERT_EQ(bytes.size() % nav_export::kRecordBytes, 0u);
  const std::vector<NavExportState> recs = decode_records(bytes);
  // Every sample with a propagated state gives one record; none lost.
  EXPECT_EQ(recs.size(), n.exported.samples - n.exported.no_state - n.exported.samples_refused);
  EXPECT_EQ(recs.size(), n.exported.records);
  EXPECT_EQ(n.exported.record_sink_errors, 0u);
  EXPECT_EQ(n.record_out.lost, 0u);
  EXPECT_EQ(n.record_out.file_items, recs.size());
  // 100 Hz from the first navigable state to the end of the recording.
  ASSERT_FALSE(recs.empty());
  const double span_s =
      static_cast<double>(recs.back().board_time_ns - recs.front().board_time_ns) * 1e-9;
  EXPECT_NEAR(static_cast<double>(recs.size()), span_s * 100.0 + 1.0, 1.0);
  EXPECT_GT(span_s, 190.0) << "of the 220 s drive (the estimator aligns first)";
  for (std::size_t i = 0; i < recs.size(); ++i) {
    ASSERT_EQ(recs[i].sequence, static_cast<std::uint32_t>(i)) << "record " << i;
    if (i > 0) {
      ASSERT_GT(recs[i].board_time_ns, recs[i - 1].board_time_ns) << "record " << i;
    }
  }
  std::printf("export records: %zu (%zu bytes), %llu samples without a state yet\n", recs.size(),
              bytes.size(), static_cast<unsigned long long>(n.exported.no_state));
}

// The whole replay, start to end: the threads that carry device data (UART
// bytes, BMI088 FIFO frames, PPS edges) allocate nothing from their first step
// to their last; the estimator thread (which in a lockstep replay also runs the
// export) allocates in the GNSS/INS solve: Ceres' per-epoch problem, documented
// in docs/architecture.md (its IMU-sample path allocates nothing:
// LooseCoupling.GivenTheSteadyStateThenImuSamplesAndStateQueriesAllocateNothing).
TEST(FirmwareExport, GivenAWholeReplayThenTheDeviceThreadsAllocateNothingFromStartToEnd) {
  const ExportRun& r = first_run();
  ASSERT_TRUE(r.report.nav.present);
  std::map<std::string, std::int64_t> allocations;
  for (const ThreadCpuReport& t : r.report.thread_cpu)
    allocations[t.name] = t.allocations;
  for (const char* name : {"receiver", "imu", "pps"}) {
    ASSERT_TRUE(allocations.count(name)) << name;
    EXPECT_EQ(allocations[name], 0) << "thread " << name;
  }
  ASSERT_TRUE(allocations.count("estimator"));
  const auto samples = static_cast<std::int64_t>(r.report.nav.exported.samples);
  const auto epochs = static_cast<std::int64_t>(r.report.nav.counts.gnss_fed);
  EXPECT_GT(epochs, 150);
  EXPECT_GT(allocations["estimator"], 0) << "the counter sees Ceres' solves";
  std::printf("allocations over the run: estimator %lld (%.0f per GNSS epoch, %lld IMU samples)\n",
              static_cast<long long>(allocations["estimator"]),
              static_cast<double>(allocations["estimator"]) / static_cast<double>(epochs),
              static_cast<long long>(samples));
}

// The record's output point is the antenna (the scenario's lever arm). At a
// GNSS epoch the firmware keeps the estimator's solution after that epoch's
// update; the records around the epoch's board time were propagated from the
// snapshot before it (the epoch's logs arrive 20 ms and more later), so the
// two differ by that update's correction of the propagated position: a few
// centimetres on this drive (the loose coupling's position moves little per
// 1 Hz update). Measured: RMS 0.018 m, worst 0.048 m; bounds 0.03 m and
// 0.1 m.
TEST(FirmwareExport, GivenTheRecordsThenTheRecordAtEachGnssEpochAgreesWithTheNavigation) {
  const ExportRun& r = first_run();
  const std::vector<NavExportState> recs = decode_records(read_file(r.files.record));
  ASSERT_FALSE(recs.empty());
  std::vector<double> d;
  double worst = 0.0;
  for (const NavEpoch& e : r.nav) {
    if (e.status != ins::LcStatus::kNavigating)
      continue;
    const auto after = std::lower_bound(
        recs.begin(), recs.end(), e.board_ns,
        [](const NavExportState& s, std::int64_t t) { return s.board_time_ns < t; });
    if (after == recs.begin() || after == recs.end())
      continue;
    const NavExportState& a = *(after - 1);
    const NavExportState& b = *after;
    ASSERT_LT(b.board_time_ns - a.board_time_ns, 20'000'000) << "records 10 ms apart";
    const double w = static_cast<double>(e.board_ns - a.board_time_ns) /
                     static_cast<double>(b.board_time_ns - a.board_time_ns);
    const Eigen::Vector3d p = (1.0 - w) * ecef_of(a) + w * ecef_of(b);
    const double dist = (p - e.antenna_position_ecef_m).norm();
    d.push_back(dist);
    worst = std::max(worst, dist);
    EXPECT_TRUE(a.gps_time_valid);
    EXPECT_NEAR(static_cast<double>(a.gps_time.ns() - a.board_time_ns),
                static_cast<double>(e.time.ns() - e.board_ns), 1000.0)
        << "GPS minus board time of the record and of the epoch";
  }
  ASSERT_GT(d.size(), 180u) << "navigating epochs";
  double ss = 0.0;
  for (double x : d)
    ss += x * x;
  const double rms = std::sqrt(ss / static_cast<double>(d.size()));
  std::printf("record at the GNSS epochs vs the navigation: %zu epochs, RMS %.3f m, worst %.3f m\n",
              d.size(), rms, worst);
  EXPECT_LT(worst, 0.1);
  EXPECT_LT(rms, 0.03);
}

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) {
    if (!line.empty() && line.back() == '\r')  // NMEA lines end in CR LF
      line.pop_back();
    out.push_back(line);
  }
  return out;
}

TEST(FirmwareExport, GivenTheNmeaFileThenEverySentenceParsesAndGroupsComeAtTenHertz) {
  const ExportRun& r = first_run();
  const NavReport& n = r.report.nav;
  const std::vector<std::string> lines = lines_of(read_file(r.files.nmea));
  ASSERT_GT(lines.size(), 3u);
  ASSERT_EQ(lines.size() % 3, 0u) << "GGA, RMC, HDT groups";
  EXPECT_EQ(lines.size() / 3, n.exported.nmea_batches);
  EXPECT_EQ(n.nmea_out.file_items, n.exported.nmea_batches);
  EXPECT_EQ(n.nmea_out.lost, 0u);
  std::vector<std::int64_t> gga_ns;
  for (std::size_t i = 0; i < lines.size(); ++i) {
    auto s = solution::nmea::parse_sentence(lines[i]);
    ASSERT_TRUE(s.ok()) << "line " << i + 1 << ": " << lines[i] << ": " << s.error().message();
    const std::string_view want = i % 3 == 0 ? "GGA" : (i % 3 == 1 ? "RMC" : "HDT");
    ASSERT_EQ(s->formatter, want) << "line " << i + 1;
    if (i % 3 == 0) {
      auto g = solution::nmea::decode_gga(*s);
      ASSERT_TRUE(g.ok() && g->utc_ns_of_day) << "line " << i + 1;
      gga_ns.push_back(*g->utc_ns_of_day);
    }
  }
  // 10 Hz on the board clock: UTC of consecutive groups 100 ms apart (the
  // sentences carry centiseconds; the day does not wrap in this drive).
  std::size_t off = 0;
  for (std::size_t i = 1; i < gga_ns.size(); ++i) {
    if (std::llabs(gga_ns[i] - gga_ns[i - 1] - 100'000'000) > 10'000'000)
      ++off;
  }
  EXPECT_EQ(off, 0u) << "groups not 100 ms apart";
  const double span_s = static_cast<double>(gga_ns.back() - gga_ns.front()) * 1e-9;
  EXPECT_NEAR(static_cast<double>(gga_ns.size()), span_s * 10.0 + 1.0, 1.0);
}

struct CandumpFrame {
  std::int64_t t_us = 0;
  hal::CanFrame frame;
};

// "(seconds.micro) can0 300#0102..." -> frame; false when the line is not that.
bool parse_candump(const std::string& line, CandumpFrame* out) {
  unsigned long long sec = 0, usec = 0;
  char iface[16] = {};
  char rest[64] = {};
  if (std::sscanf(line.c_str(), "(%llu.%6llu) %15s %63s", &sec, &usec, iface, rest) != 4)
    return false;
  if (std::string(iface) != "can0")
    return false;
  const std::string body(rest);
  const std::size_t hash = body.find('#');
  if (hash != 3 || (body.size() - hash - 1) % 2 != 0 || body.size() - hash - 1 > 16)
    return false;
  out->t_us = static_cast<std::int64_t>(sec * 1'000'000 + usec);
  out->frame = hal::CanFrame{};
  out->frame.id = static_cast<std::uint32_t>(std::stoul(body.substr(0, 3), nullptr, 16));
  out->frame.dlc = static_cast<std::uint8_t>((body.size() - hash - 1) / 2);
  for (std::size_t k = 0; k < out->frame.dlc; ++k)
    out->frame.data[k] =
        static_cast<std::uint8_t>(std::stoul(body.substr(hash + 1 + 2 * k, 2), nullptr, 16));
  return true;
}

TEST(FirmwareExport, GivenTheCanFileThenGroupsComeAtFiftyHertzAndDecodeToTheirRecords) {
  const ExportRun& r = first_run();
  const NavReport& n = r.report.nav;
  const std::vector<NavExportState> recs = decode_records(read_file(r.files.record));
  ASSERT_FALSE(recs.empty());
  const std::vector<std::string> lines = lines_of(read_file(r.files.can));
  ASSERT_EQ(lines.size() % nav_export::kNavCanFrameCount, 0u);
  EXPECT_EQ(lines.size(), n.exported.can_frames);
  EXPECT_EQ(n.can_out.lost, 0u);
  const nav_export::CanLayout layout;
  std::size_t groups = 0, off_rate = 0;
  std::int64_t previous_us = -1;
  for (std::size_t i = 0; i < lines.size(); i += nav_export::kNavCanFrameCount) {
    nav_export::NavCanValues v;
    std::int64_t t_us = 0;
    for (std::size_t k = 0; k < nav_export::kNavCanFrameCount; ++k) {
      CandumpFrame f;
      ASSERT_TRUE(parse_candump(lines[i + k], &f)) << "line " << i + k + 1 << ": " << lines[i + k];
      auto decoded = nav_export::decode_can_frame(f.frame, layout, &v);
      ASSERT_TRUE(decoded.ok()) << "line " << i + k + 1 << ": " << decoded.error().message();
      ASSERT_EQ(static_cast<std::size_t>(*decoded), k) << "line " << i + k + 1;
      t_us = f.t_us;
    }
    // The record of that sample: the one whose low 16 sequence bits match,
    // sent just before the group (same sample, same board time within the
    // write).
    const auto at = std::upper_bound(
        recs.begin(), recs.end(), (t_us + 1) * 1000,
        [](std::int64_t t, const NavExportState& s) { return t < s.board_time_ns; });
    ASSERT_NE(at, recs.begin());
    const NavExportState* rec = nullptr;
    for (auto it = at; it != recs.begin() && rec == nullptr; --it) {
      if (((it - 1)->sequence & 0xffffu) == static_cast<std::uint32_t>(v.sequence))
        rec = &*(it - 1);
    }
    ASSERT_NE(rec, nullptr) << "no record with sequence " << v.sequence;
    // Within half a step of each signal (plus the float rounding of the
    // record's velocities and angles).
    EXPECT_NEAR(v.lat_deg, rec->lat_deg, 0.5e-7 + 1e-12);
    EXPECT_NEAR(v.lon_deg, rec->lon_deg, 0.5e-7 + 1e-12);
    EXPECT_NEAR(v.height_m, rec->height_m, 0.0005 + 1e-9);
    EXPECT_NEAR(v.vel_north_m_s, rec->vel_ned_m_s[0], 0.005 + 1e-5);
    EXPECT_NEAR(v.vel_east_m_s, rec->vel_ned_m_s[1], 0.005 + 1e-5);
    EXPECT_NEAR(v.vel_down_m_s, rec->vel_ned_m_s[2], 0.005 + 1e-5);
    EXPECT_NEAR(v.roll_deg, rec->roll_deg, 0.005 + 1e-4);
    EXPECT_NEAR(v.pitch_deg, rec->pitch_deg, 0.005 + 1e-4);
    const double dyaw = std::remainder(v.yaw_deg - rec->yaw_deg, 360.0);
    EXPECT_LE(std::abs(dyaw), 0.005 + 1e-4);
    EXPECT_EQ(static_cast<int>(v.status), static_cast<int>(rec->status));
    EXPECT_NEAR(v.gps_tow_s, rec->gps_time.ns() % (604'800LL * 1'000'000'000) * 1e-9, 0.001);
    // 50 Hz on the samples' board time (the lockstep replay stamps a frame
    // with the time of the sample it carries).
    const std::int64_t sample_us = rec->board_time_ns / 1000;
    EXPECT_EQ(t_us, sample_us) << "frame time";
    if (previous_us >= 0 && std::llabs(sample_us - previous_us - 20'000) > 10'000)
      ++off_rate;
    previous_us = sample_us;
    ++groups;
  }
  const double span_s =
      static_cast<double>(recs.back().board_time_ns - recs.front().board_time_ns) * 1e-9;
  EXPECT_NEAR(static_cast<double>(groups), span_s * 50.0 + 1.0, 1.0) << "50 Hz over the records";
  EXPECT_EQ(off_rate, 0u) << "groups not 20 ms apart";
}

TEST(FirmwareExport, GivenTheSameFolderTwiceThenTheRecordNmeaAndCanFilesAreByteIdentical) {
  const ExportRun& a = first_run();
  const ExportRun b = run_with_files("b");
  const std::string rec_a = read_file(a.files.record), rec_b = read_file(b.files.record);
  const std::string nmea_a = read_file(a.files.nmea), nmea_b = read_file(b.files.nmea);
  const std::string can_a = read_file(a.files.can), can_b = read_file(b.files.can);
  ASSERT_FALSE(rec_a.empty());
  ASSERT_FALSE(nmea_a.empty());
  ASSERT_FALSE(can_a.empty());
  EXPECT_TRUE(rec_a == rec_b) << "records differ (" << rec_a.size() << " / " << rec_b.size()
                              << " bytes)";
  EXPECT_TRUE(nmea_a == nmea_b) << "NMEA differs";
  EXPECT_TRUE(can_a == can_b) << "CAN differs";
  std::printf("two replays: records %zu bytes, NMEA %zu bytes, CAN %zu bytes, identical: %s\n",
              rec_a.size(), nmea_a.size(), can_a.size(),
              rec_a == rec_b && nmea_a == nmea_b && can_a == can_b ? "yes" : "no");
}

TEST(FirmwareExport, GivenAFileThatCannotBeWrittenThenTheErrorNamesIt) {
  auto fw = Firmware::create(folder_config(), "");
  ASSERT_TRUE(fw.ok());
  ExportFiles files;
  files.record = (work_dir() / "no_such_dir" / "x.rec").string();
  const Status written = (*fw)->write_export_files(files);
  ASSERT_FALSE(written.ok());
  EXPECT_NE(written.error().message().find("--record " + files.record), std::string::npos)
      << written.error().message();
}

}  // namespace
}  // namespace gici::fw
