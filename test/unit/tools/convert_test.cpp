// gici-convert on the real captures and files of ../shared/data: the counts
// of the GMSD7 RTCM capture stated in the data README, RINEX written from a
// stream read back equal to the decoder's epochs, RINEX -> RTCM 3 MSM7/MSM4
// -> RINEX round trips within the message resolution, and the command line.
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "../../support/gici_test_emulator.hpp"
#include "convert.hpp"
#include "gici/core/gnss_obs.hpp"
#include "gici/rinex/nav_reader.hpp"
#include "gici/rinex/obs_reader.hpp"

namespace gici::convert {
namespace {

namespace fs = std::filesystem;

const fs::path kData = fs::path(GICI_SHARED_DATA_DIR);
const fs::path kGmsd = kData / "streams" / "GMSD7_20121014.rtcm3";
const fs::path kOemv = kData / "streams" / "oemv_200911218.gps";
const fs::path kRover = kData / "rtk-kamakura" / "SEPT265G.21O";
const fs::path kRoverNav = kData / "rtk-kamakura" / "SEPT2650.21P";
const std::string kBinary =
    gici::test::emulator_prefix() + std::string(GICI_BINARY_DIR) + "/tools/convert/gici-convert";

class TempDir {
 public:
  TempDir() {
    path_ = fs::temp_directory_path() /
            ("gici_convert_" + std::to_string(getpid()) + "_" + std::to_string(counter_++));
    fs::create_directories(path_);
  }
  ~TempDir() { fs::remove_all(path_); }
  [[nodiscard]] std::string file(const std::string& name) const { return (path_ / name).string(); }

 private:
  static inline int counter_ = 0;
  fs::path path_;
};

#define REQUIRE_FILE(path)                                                          \
  do {                                                                              \
    if (!fs::exists(path)) {                                                        \
      GTEST_SKIP() << "real data file " << (path) << " is absent (../shared/data)"; \
    }                                                                               \
  } while (false)

GpsTime day(int year, int month, int d) {
  CivilTime civil;
  civil.year = year;
  civil.month = month;
  civil.day = d;
  return GpsTime::from_civil(civil).value();
}

std::vector<ObsEpoch> read_all(const std::string& path) {
  std::vector<ObsEpoch> epochs;
  auto reader = rinex::ObsReader::open(path);
  EXPECT_TRUE(reader.ok()) << (reader.ok() ? "" : reader.error().message());
  if (!reader.ok())
    return epochs;
  auto epoch = std::make_unique<ObsEpoch>();
  for (;;) {
    auto more = reader.value()->read_epoch(*epoch);
    EXPECT_TRUE(more.ok()) << (more.ok() ? "" : more.error().message());
    if (!more.ok() || !more.value())
      break;
    epochs.push_back(*epoch);
  }
  return epochs;
}

const SignalObs* find_signal(const SatObs& sat, SignalCode code) {
  for (const SignalObs& s : sat.view()) {
    if (s.code == code)
      return &s;
  }
  return nullptr;
}

TEST(GiciConvert, Gmsd7CaptureCountsAreThoseOfTheDataReadme) {
  REQUIRE_FILE(kGmsd);
  TempDir dir;
  Options options;
  options.input = kGmsd.string();
  options.reference = day(2012, 10, 14);
  options.obs_out = dir.file("gmsd.obs");
  options.nav_out = dir.file("gmsd.nav");
  auto summary = run(options);
  ASSERT_TRUE(summary.ok()) << summary.error().message();
  const Summary& s = summary.value();
  EXPECT_EQ(s.format, Format::kRtcm3);  // detected from the bytes
  EXPECT_EQ(s.frames, 1143u);
  EXPECT_EQ(s.checksum_failures, 0u);
  EXPECT_EQ(s.truncated, 1u);  // the cut final frame, reported
  EXPECT_EQ(s.decode_errors, 0u);
  for (const char* msm : {"1077", "1087", "1117", "1127"})
    EXPECT_EQ(s.messages.at(msm), 257u) << msm;
  EXPECT_EQ(s.messages.at("1019"), 15u);
  EXPECT_EQ(s.messages.at("1020"), 16u);
  EXPECT_EQ(s.messages.at("1033"), 28u);
  EXPECT_EQ(s.messages.at("1007"), 28u);
  EXPECT_EQ(s.messages.at("1008"), 28u);
  EXPECT_EQ(s.epochs, 257u);
  ASSERT_EQ(s.first_errors.size(), 1u);
  EXPECT_NE(s.first_errors[0].find("truncated"), std::string::npos);

  // The RINEX written reads back with every epoch, and its navigation file
  // with the distinct ephemerides.
  EXPECT_EQ(read_all(options.obs_out).size(), 257u);
  auto nav = rinex::read_nav_file(options.nav_out);
  ASSERT_TRUE(nav.ok()) << nav.error().message();
  EXPECT_EQ(nav.value().data.kepler.size(), s.kepler_ephemerides);
  EXPECT_EQ(nav.value().data.glonass.size(), s.glonass_ephemerides);
  EXPECT_GT(s.kepler_ephemerides, 0u);
}

TEST(GiciConvert, Oem4CaptureToRinexKeepsEveryEpochAndValue) {
  REQUIRE_FILE(kOemv);
  TempDir dir;
  Options options;
  options.input = kOemv.string();
  options.obs_out = dir.file("oemv.obs");
  auto summary = run(options);
  ASSERT_TRUE(summary.ok()) << summary.error().message();
  EXPECT_EQ(summary.value().format, Format::kOem4);
  EXPECT_EQ(summary.value().frames, 317u);  // the CRC-valid frames of the capture
  EXPECT_EQ(summary.value().epochs, 46u);
  EXPECT_EQ(summary.value().messages.at("RANGECMP(140)"), 46u);
  const std::vector<ObsEpoch> epochs = read_all(options.obs_out);
  ASSERT_EQ(epochs.size(), 46u);
  for (const ObsEpoch& e : epochs)
    EXPECT_GT(e.num_sats, 4u);
}

// RINEX -> MSM -> RINEX: every epoch, satellite and signal survives; values
// agree within the MSM resolution plus the RINEX print rounding; the phase
// may move by whole cycles where MSM's phase-range window needs it.
void round_trip(int msm) {
  TempDir dir;
  Options to_rtcm;
  to_rtcm.input = kRover.string();
  to_rtcm.rtcm_out = dir.file("rover.rtcm3");
  to_rtcm.msm = msm;
  to_rtcm.station_id = 265;
  to_rtcm.nav_in = kRoverNav.string();
  auto written = run(to_rtcm);
  ASSERT_TRUE(written.ok()) << written.error().message();
  EXPECT_EQ(written.value().format, Format::kRinex);
  EXPECT_EQ(written.value().decode_errors, 0u);
  EXPECT_GT(written.value().rtcm_written.at("1005"), 0u);
  EXPECT_GT(written.value().rtcm_written.at("1019"), 0u);

  Options back;
  back.input = to_rtcm.rtcm_out;
  back.reference = day(2021, 9, 22);
  back.obs_out = dir.file("back.obs");
  back.nav_out = dir.file("back.nav");
  auto read = run(back);
  ASSERT_TRUE(read.ok()) << read.error().message();
  EXPECT_EQ(read.value().checksum_failures, 0u);
  EXPECT_EQ(read.value().decode_errors, 0u);
  EXPECT_EQ(read.value().kepler_ephemerides, written.value().kepler_ephemerides);

  const std::vector<ObsEpoch> original = read_all(kRover.string());
  const std::vector<ObsEpoch> returned = read_all(back.obs_out);
  ASSERT_EQ(returned.size(), original.size());
  std::size_t codes = 0;
  std::size_t phases = 0;
  double worst_code = 0.0;
  double worst_phase = 0.0;
  for (std::size_t i = 0; i < original.size(); ++i) {
    const ObsEpoch& a = original[i];
    const ObsEpoch& b = returned[i];
    ASSERT_EQ(a.time, b.time) << "epoch " << i;
    for (const SatObs& sa : a.view()) {
      const SatObs* sb = b.find(sa.sat);
      ASSERT_NE(sb, nullptr) << "epoch " << i << " satellite lost";
      for (const SignalObs& x : sa.view()) {
        const SignalObs* y = find_signal(*sb, x.code);
        ASSERT_NE(y, nullptr) << "epoch " << i << " signal lost";
        if ((x.flags & SignalObs::kHasCode) != 0) {
          ASSERT_TRUE((y->flags & SignalObs::kHasCode) != 0);
          worst_code = std::max(worst_code, std::abs(x.pseudorange_m - y->pseudorange_m));
          ++codes;
        }
        if ((x.flags & SignalObs::kHasPhase) != 0 && (y->flags & SignalObs::kHasPhase) != 0) {
          const double d = x.carrier_cycles - y->carrier_cycles;
          worst_phase = std::max(worst_phase, std::abs(d - std::round(d)));
          ++phases;
        }
        if ((x.flags & SignalObs::kHasCn0) != 0) {
          // MSM4 sends whole dB-Hz, MSM7 1/16 dB-Hz.
          EXPECT_NEAR(x.cn0_dbhz, y->cn0_dbhz, msm == 4 ? 0.5 + 1e-3 : 0.0625 / 2 + 1e-3);
        }
      }
    }
  }
  std::printf(
      "MSM%d round trip: %zu epochs, %zu pseudoranges (worst %.4f m), %zu phases (worst "
      "%.4f cycle, whole cycles removed)\n",
      msm, original.size(), codes, worst_code, phases, worst_phase);
  EXPECT_GT(codes, 10000u);
  EXPECT_GT(phases, 8000u);
  // Pseudorange: MSM4 2^-24 ms (18 mm) steps, MSM7 2^-29 ms (0.56 mm), plus
  // 0.5 mm RINEX rounding on each side. Phase: 2^-29 / 2^-31 ms and 0.0005 cycle.
  EXPECT_LE(worst_code, msm == 4 ? 0.0090 + 0.001 : 0.00028 + 0.001);
  EXPECT_LE(worst_phase, msm == 4 ? 0.0030 + 0.001 : 0.00074 + 0.001);
}

TEST(GiciConvert, RinexToMsm7AndBackKeepsEveryValueWithinResolution) {
  REQUIRE_FILE(kRover);
  REQUIRE_FILE(kRoverNav);
  round_trip(7);
}

TEST(GiciConvert, RinexToMsm4AndBackKeepsEveryValueWithinResolution) {
  REQUIRE_FILE(kRover);
  REQUIRE_FILE(kRoverNav);
  round_trip(4);
}

TEST(GiciConvert, FormatIsDetectedFromTheFirstBytes) {
  const std::vector<std::uint8_t> rtcm = {0x00, 0xD3, 0x00, 0x13, 0x3E, 0xD0, 0x00};
  EXPECT_EQ(detect_format(rtcm), Format::kRtcm3);
  const std::vector<std::uint8_t> oem4 = {'x', 0xAA, 0x44, 0x12, 0x1C};
  EXPECT_EQ(detect_format(oem4), Format::kOem4);
  const std::vector<std::uint8_t> ubx = {'$', 'G', 0xB5, 0x62, 0x02, 0x15};
  EXPECT_EQ(detect_format(ubx), Format::kUbx);
  const std::string rinex =
      "     3.04           OBSERVATION DATA    M                   RINEX VERSION / TYPE\n";
  EXPECT_EQ(detect_format({reinterpret_cast<const std::uint8_t*>(rinex.data()), rinex.size()}),
            Format::kRinex);
  const std::vector<std::uint8_t> text = {'h', 'e', 'l', 'l', 'o'};
  EXPECT_EQ(detect_format(text), Format::kAuto);
  // A D3 byte followed by set reserved bits is no RTCM frame.
  const std::vector<std::uint8_t> fake = {0xD3, 0xFF, 0x13, 0x3E, 0xD0, 0x00};
  EXPECT_EQ(detect_format(fake), Format::kAuto);
}

struct Cli {
  int exit_code = -1;
  std::string out;
  std::string err;
};

Cli cli(const std::string& args) {
  TempDir dir;
  const std::string cmd = kBinary + " " + args + " >" + dir.file("out") + " 2>" + dir.file("err");
  const int status = std::system(cmd.c_str());
  Cli c;
  c.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  const auto slurp = [](const std::string& p) {
    std::ifstream in(p);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
  };
  c.out = slurp(dir.file("out"));
  c.err = slurp(dir.file("err"));
  return c;
}

TEST(GiciConvertCli, HelpNamesEveryFormatAndOption) {
  const Cli c = cli("--help");
  EXPECT_EQ(c.exit_code, 0);
  for (const char* word : {"rtcm3", "oem4", "ubx", "rinex", "--rtcm", "--msm", "--time", "--json"})
    EXPECT_NE(c.out.find(word), std::string::npos) << word;
}

TEST(GiciConvertCli, UsageErrorsExitWithTwoAndSayWhy) {
  REQUIRE_FILE(kGmsd);
  TempDir dir;
  Cli c = cli(kGmsd.string() + " -o " + dir.file("x.obs"));
  EXPECT_EQ(c.exit_code, 2);
  EXPECT_NE(c.err.find("RTCM 3 carries only the time of week"), std::string::npos) << c.err;
  c = cli(kGmsd.string() + " --format sirf -o " + dir.file("x.obs"));
  EXPECT_EQ(c.exit_code, 2);
  EXPECT_NE(c.err.find("unknown input format \"sirf\""), std::string::npos) << c.err;
  c = cli(kGmsd.string());
  EXPECT_EQ(c.exit_code, 2);
  EXPECT_NE(c.err.find("nothing to write"), std::string::npos) << c.err;
  c = cli(kGmsd.string() + " -t 2012-13-40 -o " + dir.file("x.obs"));
  EXPECT_EQ(c.exit_code, 2);
  EXPECT_NE(c.err.find("--time"), std::string::npos) << c.err;
  c = cli(dir.file("missing.rtcm3") + " -o " + dir.file("x.obs"));
  EXPECT_EQ(c.exit_code, 1);
  EXPECT_NE(c.err.find("missing.rtcm3: cannot open"), std::string::npos) << c.err;
}

TEST(GiciConvertCli, JsonSummaryIsValidJsonWithTheCounts) {
  REQUIRE_FILE(kGmsd);
  if (std::system("python3 -c 'import json' >/dev/null 2>&1") != 0)
    GTEST_SKIP() << "python3 is absent (installed by tools/install-deps)";
  TempDir dir;
  const std::string json = dir.file("summary.json");
  const Cli c = cli(kGmsd.string() + " -t 2012-10-14 -o " + dir.file("x.obs") + " --json");
  ASSERT_EQ(c.exit_code, 0) << c.err;
  {
    std::ofstream out(json);
    out << c.out;
  }
  const std::string check = "python3 -c \"import json,sys; d=json.load(open('" + json +
                            "')); sys.exit(0 if d['frames']==1143 and d['messages']['1077']==257 "
                            "and d['truncated']==1 else 1)\"";
  EXPECT_EQ(std::system(check.c_str()), 0) << c.out;
}

}  // namespace
}  // namespace gici::convert
