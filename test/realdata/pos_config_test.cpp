// gici-pos -c CONFIG.yaml (keys mirror the long options, the command line
// overrides them, unknown keys are errors naming key and line) and
// --output-format nmea|tum, run through the real binary on spp-nya1.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include <sys/wait.h>
#include <unistd.h>

#include "gici/core/config_yaml.hpp"
#include "gici/solution/nmea.hpp"
#include "gici/solution/pos_file.hpp"
#include "gici/solution/tum_file.hpp"
#include "pos_config.hpp"

namespace gici {
namespace {

const std::string kData = std::string(GICI_SHARED_DATA_DIR) + "/spp-nya1/";
const std::string kBinary = std::string(GICI_BINARY_DIR) + "/tools/pos/gici-pos";

std::string temp_path(const std::string& name) {
  return (std::filesystem::temp_directory_path() /
          ("gici_pos_config_" + std::to_string(::getpid()) + "_" + name))
      .string();
}

void write_text(const std::string& path, const std::string& text) {
  std::ofstream(path) << text;
}

struct CommandRun {
  int status = -1;
  std::string output;  // stdout and stderr
};

CommandRun run(const std::string& args) {
  CommandRun r;
  const std::string command = kBinary + " " + args + " 2>&1";
  std::FILE* pipe = ::popen(command.c_str(), "r");
  if (pipe == nullptr)
    return r;
  char buffer[4096];
  std::size_t n = 0;
  while ((n = std::fread(buffer, 1, sizeof buffer, pipe)) > 0)
    r.output.append(buffer, n);
  const int status = ::pclose(pipe);
  r.status = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

std::string nya1_inputs() {
  return kData + "NYA100NOR_S_20241240000_01D_30S_MO.crx.gz," + kData +
         "NYA100NOR_S_20241240000_01D_GN.rnx.gz," + kData + "NYA100NOR_S_20241240000_01D_EN.rnx.gz";
}

TEST(PosConfig, GivenYamlWhenLoadedThenKeysMirrorLongOptions) {
  pos::PosArgs args;
  const Status s = config::load(
      "mode: rtd\nsystems: GE\nelevation-mask: 10\nfrequencies: L1L2\nsmoothing: 0\n"
      "exclude: G01,E12\nbase-position: 1,2,3\nmax-base-age: 5\nsp3: a.sp3,b.sp3\n"
      "output: x.pos\noutput-format: tum\nquiet: true\ninputs: r.obs,n.rnx\n",
      "job.yaml", args);
  ASSERT_TRUE(s.ok()) << s.error().message();
  auto o = pos::to_options(args);
  ASSERT_TRUE(o.ok()) << o.error().message();
  EXPECT_EQ(o->mode, pos::Mode::kRtd);
  EXPECT_TRUE(o->spp.systems[static_cast<std::size_t>(GnssSystem::kGalileo)]);
  EXPECT_FALSE(o->spp.systems[static_cast<std::size_t>(GnssSystem::kBeidou)]);
  EXPECT_NEAR(o->spp.elevation_mask_rad, 10.0 * 3.14159265358979 / 180.0, 1e-12);
  EXPECT_EQ(o->spp.frequencies, gnss::SppFrequencies::kIonosphereFree);
  EXPECT_EQ(o->excluded.size(), 2U);
  ASSERT_TRUE(o->base_position.has_value());
  EXPECT_EQ(o->base_position->z(), 3.0);
  EXPECT_EQ(o->sp3.size(), 2U);
  EXPECT_EQ(o->output_format, pos::OutputFormat::kTum);
  EXPECT_EQ(o->inputs.size(), 2U);
  EXPECT_TRUE(args.quiet);
}

TEST(PosConfig, GivenUnknownKeyOrBadValueWhenLoadedThenErrorNamesKeyAndLine) {
  pos::PosArgs args;
  const Status unknown = config::load("systems: G\nelevaton-mask: 10\n", "job.yaml", args);
  ASSERT_FALSE(unknown.ok());
  EXPECT_NE(unknown.error().message().find("job.yaml:2:"), std::string_view::npos)
      << unknown.error().message();
  EXPECT_NE(unknown.error().message().find("'elevaton-mask'"), std::string_view::npos);
  EXPECT_EQ(args.systems, "GREC");  // unchanged on error
  const Status range = config::load("elevation-mask: 100\n", "job.yaml", args);
  ASSERT_FALSE(range.ok());
  EXPECT_NE(range.error().message().find("job.yaml:1:"), std::string_view::npos);
  pos::PosArgs bad_enum;
  ASSERT_TRUE(config::load("output-format: kml\n", "job.yaml", bad_enum).ok());
  auto o = pos::to_options(bad_enum);
  ASSERT_FALSE(o.ok());
  EXPECT_NE(o.error().message().find("--output-format: 'kml'"), std::string_view::npos);
}

class PosCommandLine : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!std::filesystem::exists(kData + "NYA100NOR_S_20241240000_01D_GN.rnx.gz"))
      GTEST_SKIP() << "spp-nya1 data absent: " << kData;
    ASSERT_TRUE(std::filesystem::exists(kBinary)) << kBinary;
  }
};

TEST_F(PosCommandLine, GivenConfigAndOptionsWhenRunThenCommandLineOverrides) {
  const std::string yaml = temp_path("job.yaml");
  const std::string from_yaml = temp_path("from_yaml.pos");
  const std::string from_cli = temp_path("from_cli.pos");
  write_text(yaml, "systems: G\nelevation-mask: 20\nquiet: true\noutput: " + from_yaml +
                       "\ninputs: " + nya1_inputs() + "\n");
  CommandRun a = run("-c " + yaml);
  ASSERT_EQ(a.status, 0) << a.output;
  CommandRun b = run("-c " + yaml + " --systems GE -o " + from_cli);
  ASSERT_EQ(b.status, 0) << b.output;
  auto fa = solution::read_pos_file(from_yaml);
  auto fb = solution::read_pos_file(from_cli);
  std::filesystem::remove(yaml);
  std::filesystem::remove(from_yaml);
  std::filesystem::remove(from_cli);
  ASSERT_TRUE(fa.ok() && fb.ok());
  EXPECT_EQ(fa->solutions.size(), 2880U);
  EXPECT_EQ(fb->solutions.size(), 2880U);
  // The header records the options: GPS (from the file) against GPS+Galileo
  // (the command line), both with the file's 20 deg mask.
  EXPECT_EQ(fa->header.navigation_systems, "GPS");
  EXPECT_EQ(fb->header.navigation_systems, "GPS Galileo");
  EXPECT_EQ(fa->header.elevation_mask_deg.value_or(0.0), 20.0);
  EXPECT_EQ(fb->header.elevation_mask_deg.value_or(0.0), 20.0);
  EXPECT_EQ(b.output.find("gici-pos:"), std::string::npos) << "quiet from the file: no summary";
}

TEST_F(PosCommandLine, GivenUnknownKeyWhenRunThenUsageErrorNamingKeyAndLine) {
  const std::string yaml = temp_path("bad.yaml");
  write_text(yaml, "systems: G\n\nsystem-mask: 10\n");
  CommandRun r = run("-c " + yaml + " -o /dev/null x");
  std::filesystem::remove(yaml);
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.output.find(yaml + ":3:"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("'system-mask'"), std::string::npos) << r.output;
}

TEST_F(PosCommandLine, GivenNmeaAndTumFormatsWhenRunThenOneRecordPerSolution) {
  const std::string nmea = temp_path("out.nmea");
  const std::string tum = temp_path("out.tum");
  std::string inputs = nya1_inputs();
  for (char& c : inputs)
    c = c == ',' ? ' ' : c;
  CommandRun a = run("-q --systems GE --output-format nmea -o " + nmea + " " + inputs);
  ASSERT_EQ(a.status, 0) << a.output;
  CommandRun b = run("-q --systems GE --output-format tum -o " + tum + " " + inputs);
  ASSERT_EQ(b.status, 0) << b.output;
  std::ifstream in(nmea);
  std::string line;
  int gga = 0, rmc = 0, gst = 0;
  while (std::getline(in, line)) {
    if (!line.empty() && line.back() == '\r')
      line.pop_back();
    auto s = solution::nmea::parse_sentence(line);
    ASSERT_TRUE(s.ok()) << line << ": " << s.error().message();
    gga += s->type == solution::nmea::SentenceType::kGga;
    rmc += s->type == solution::nmea::SentenceType::kRmc;
    gst += s->type == solution::nmea::SentenceType::kGst;
  }
  EXPECT_EQ(gga, 2880);
  EXPECT_EQ(rmc, 2880);
  EXPECT_EQ(gst, 2880);
  auto t = solution::read_tum_file(tum);
  ASSERT_TRUE(t.ok()) << t.error().message();
  EXPECT_EQ(t->solutions.size(), 2880U);
  std::filesystem::remove(nmea);
  std::filesystem::remove(tum);
}

}  // namespace
}  // namespace gici
