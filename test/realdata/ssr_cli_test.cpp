// gici-ssr (tools/ssr) as a command on ppp-esbc: ten minutes of corrections
// written, read back by the stream decoder; the usage and runtime errors and
// their exit codes.
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <vector>

#include "../support/gici_test_emulator.hpp"
#include "gici/rtcm3/decoder.hpp"
#include "gici/rtcm3/framer.hpp"

namespace gici {
namespace {

namespace fs = std::filesystem;

const std::string kData = std::string(GICI_SHARED_DATA_DIR) + "/ppp-esbc/";
const std::string kBinary =
    test::emulator_prefix() + std::string(GICI_BINARY_DIR) + "/tools/ssr/gici-ssr";

struct Cli {
  int exit_code = -1;
  std::string out;
  std::string err;
};

std::string temp(const std::string& name) {
  return (fs::temp_directory_path() / ("gici_ssr_cli_" + std::to_string(getpid()) + "_" + name))
      .string();
}

Cli cli(const std::string& args) {
  const std::string out = temp("stdout"), err = temp("stderr");
  const int status = std::system((kBinary + " " + args + " >" + out + " 2>" + err).c_str());
  const auto slurp = [](const std::string& p) {
    std::ifstream in(p);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
  };
  Cli c;
  c.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  c.out = slurp(out);
  c.err = slurp(err);
  fs::remove(out);
  fs::remove(err);
  return c;
}

std::string products() {
  return "--nav " + kData + "ESBC00DNK_R_20201770000_01D_MN.rnx.gz --sp3 " + kData +
         "GRG0MGXFIN_20201760000_01D_15M_ORB.SP3.gz --sp3 " + kData +
         "GRG0MGXFIN_20201770000_01D_15M_ORB.SP3.gz --clk " + kData +
         "GRG0MGXFIN_20201770000_01D_30S_CLK.CLK.gz --antex " + kData +
         "sat_rcv_igs05subset_GR_2020177.atx --missing-sat-antenna com";
}

class SsrCli : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!fs::exists(kData + "GRG0MGXFIN_20201770000_01D_30S_CLK.CLK.gz"))
      GTEST_SKIP() << "ppp-esbc data absent: " << kData;
  }
};

TEST_F(SsrCli, GivenTenMinutesWhenWrittenThenTheDecoderReadsEveryMessageBack) {
  const std::string path = temp("ssr.rtcm3");
  const Cli c = cli(products() +
                    " --interval 5 --from 2020-06-25T12:00:00 --to 2020-06-25T12:10:00 -o " + path);
  ASSERT_EQ(c.exit_code, 0) << c.err;
  EXPECT_NE(c.out.find("120 epochs, 240 messages"), std::string::npos) << c.out;
  std::ifstream in(path, std::ios::binary);
  const std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)),
                                        std::istreambuf_iterator<char>());
  struct Sink : rtcm3::FrameSink, rtcm3::DecoderHandler {
    rtcm3::Decoder decoder{rtcm3::DecoderConfig{
        GpsTime::from_civil_unchecked(CivilTime{2020, 6, 25, 12, 0, 0}), "gici-ssr"}};
    int gps = 0, galileo = 0, errors = 0, sats = 0;
    GpsTime first, last;
    void on_frame(const rtcm3::Frame& f) override {
      if (!decoder.decode(f.payload, *this).ok())
        ++errors;
    }
    void on_ssr(const SsrMessage& m) override {
      if (m.header.message_number == 1060)
        ++gps;
      else if (m.header.message_number == 1243)
        ++galileo;
      if (gps + galileo == 1)
        first = m.header.epoch;
      last = m.header.epoch;
      sats += m.num_sats;
      EXPECT_EQ(m.header.update_interval_s, 5.0);
    }
  } sink;
  rtcm3::Framer framer;
  framer.feed(bytes, sink);
  framer.finish(sink);
  EXPECT_EQ(sink.errors, 0);
  EXPECT_EQ(sink.gps, 120);
  EXPECT_EQ(sink.galileo, 120);
  EXPECT_EQ(framer.stats().dropped_bytes(), 0u);
  EXPECT_EQ(sink.first, GpsTime::from_civil_unchecked(CivilTime{2020, 6, 25, 12, 0, 0}));
  EXPECT_EQ(sink.last,
            GpsTime::from_civil_unchecked(CivilTime{2020, 6, 25, 12, 9, 55'000'000'000}));
  EXPECT_GT(sink.sats, 240 * 8);
  fs::remove(path);
}

TEST_F(SsrCli, GivenBadArgumentsWhenRunThenUsageOrRuntimeErrorsNameTheReason) {
  const std::string out = " -o " + temp("bad.rtcm3");
  Cli c =
      cli(products() + " --interval 4 --from 2020-06-25T12:00:00 --to 2020-06-25T12:10:00" + out);
  EXPECT_EQ(c.exit_code, 2);
  EXPECT_NE(c.err.find("--interval 4 s is none of RTCM's SSR update intervals"), std::string::npos)
      << c.err;
  c = cli(products() + " --from 2020-06-25 --to 2020-06-25T12:10:00" + out);
  EXPECT_EQ(c.exit_code, 2);
  EXPECT_NE(c.err.find("expected YYYY-MM-DDTHH:MM:SS"), std::string::npos) << c.err;
  c = cli(products() + " --systems GR --from 2020-06-25T12:00:00 --to 2020-06-25T12:10:00" + out);
  EXPECT_EQ(c.exit_code, 2);
  c = cli("--nav /nonexistent.rnx --sp3 " + kData +
          "GRG0MGXFIN_20201770000_01D_15M_ORB.SP3.gz --from 2020-06-25T12:00:00 --to "
          "2020-06-25T12:10:00" +
          out);
  EXPECT_EQ(c.exit_code, 1);
  EXPECT_NE(c.err.find("/nonexistent.rnx"), std::string::npos) << c.err;
  fs::remove(temp("bad.rtcm3"));
}

}  // namespace
}  // namespace gici
