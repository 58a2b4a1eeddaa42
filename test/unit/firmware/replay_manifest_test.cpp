// replay.yaml, the manifest of a gici-fw recording folder.
#include <gtest/gtest.h>

#include <fstream>
#include <set>
#include <sstream>
#include <string>

#include "gici/replay/replay_manifest.hpp"

namespace gici::replay {
namespace {

TEST(ReplayManifest, GivenEveryKeyThenPathsResolveUnderTheFolderUnlessAbsolute) {
  auto set = parse_replay_manifest(
      "# drive\nobs: rover.21O   # the rover\nnav: [a.rnx, \"b c.rnx\"]\nnav: /abs/d.rnx\n"
      "imu: imu.csv\nimu_format: gins\n",
      "replay.yaml", "/rec");
  ASSERT_TRUE(set.ok()) << set.error().message();
  EXPECT_EQ(set->obs, "/rec/rover.21O");
  ASSERT_EQ(set->nav.size(), 3u);
  EXPECT_EQ(set->nav[0], "/rec/a.rnx");
  EXPECT_EQ(set->nav[1], "/rec/b c.rnx");
  EXPECT_EQ(set->nav[2], "/abs/d.rnx");
  EXPECT_EQ(set->imu, "/rec/imu.csv");
  EXPECT_EQ(set->imu_format, ImuLogFormat::kGins);
  EXPECT_EQ(set->imu_tag, "/rec/imu.csv.tag");
}

// The fuzz target's seed is a manifest that parses, with one fault of every
// kind (a seed refused at its first line would leave the fault parser unfuzzed).
TEST(ReplayManifest, GivenTheFuzzSeedThenItParsesWithEveryFaultKind) {
  const std::string path = std::string(GICI_SOURCE_DIR) + "/test/fuzz/replay_manifest_seed.yaml";
  std::ifstream in(path);
  ASSERT_TRUE(in) << path;
  std::stringstream text;
  text << in.rdbuf();
  auto set = parse_replay_manifest(text.str(), path, "/rec");
  ASSERT_TRUE(set.ok()) << set.error().message();
  std::set<FaultKind> kinds;
  for (const ReplayFault& f : set->faults)
    kinds.insert(f.kind);
  EXPECT_EQ(kinds.size(), static_cast<std::size_t>(FaultKind::kPositionJump) + 1);
}

TEST(ReplayManifest, GivenNoImuThenNoneAndAGiciImuNeedsNoTag) {
  auto none = parse_replay_manifest("obs: r.obs\nnav: n.rnx\n", "m", "/d");
  ASSERT_TRUE(none.ok());
  EXPECT_EQ(none->imu_format, ImuLogFormat::kNone);
  auto gici = parse_replay_manifest("obs: r.obs\nnav: n.rnx\nimu: imu.csv\n", "m", "/d");
  ASSERT_TRUE(gici.ok());
  EXPECT_EQ(gici->imu_format, ImuLogFormat::kGici);
  EXPECT_TRUE(gici->imu_tag.empty());
}

TEST(ReplayManifest, GivenBadLinesThenTheErrorNamesTheLineAndTheReason) {
  const struct {
    const char* text;
    const char* where;
    const char* reason;
  } cases[] = {
      {"obs: a\nnav: b\nspeed: 2\n", "m:3", "unknown key 'speed'"},
      {"obs: a\nobs: b\n", "m:2", "a second 'obs'"},
      {"obs: \"a\nnav: b\n", "m:1", "unterminated"},
      {"obs: a\nnav: [b, c\n", "m:2", "closing ']'"},
      {"obs a\n", "m:1", "expected 'key: value'"},
      {"obs:\n", "m:1", "has no value"},
      {"obs: a\nnav: b\nimu: i\nimu_format: csv\n", "m:4", "imu_format 'csv'"},
      {"obs: a\nnav: b\nimu: i\nimu_tag: t\n", "m", "imu_tag is for imu_format gins"},
      {"nav: b\n", "m", "no 'obs'"},
      {"obs: a\n", "m", "no 'nav'"},
      {"obs: a\nnav: b\nimu_format: gins\n", "m", "without 'imu'"},
      {"obs: a\nnav: b\nlever_arm: [1, 2]\n", "m:3", "'lever_arm' has 2 numbers, not 3"},
      {"obs: a\nnav: b\nlever_arm: 1, 2, 3\n", "m:3", "list of 3 numbers"},
      {"obs: a\nnav: b\nimu_mounting: [1, 2, x]\n", "m:3", "'x'"},
      {"obs: a\nnav: b\nimu_mounting: [1, 2, 3, 4]\n", "m:3", "more than 3"},
      {"obs: a\nnav: b\nrest_thresholds: [0.4, -1]\n", "m:3", "must be positive"},
      {"obs: a\nnav: b\nnon_holonomic: yes\n", "m:3", "'true' or 'false'"},
      {"obs: a\nnav: b\nheading_min_speed: 0\n", "m:3", "outside 0.1..100"},
      {"obs: a\nnav: b\nimu_time_offset: 20\n", "m:3", "beyond 10 s"},
      {"obs: a\nnav: b\nlever_arm: [0, 0, 1]\nlever_arm: [0, 0, 1]\n", "m:4",
       "a second 'lever_arm'"},
  };
  for (const auto& c : cases) {
    auto set = parse_replay_manifest(c.text, "m", "/d");
    ASSERT_FALSE(set.ok()) << c.text;
    const std::string_view message = set.error().message();
    EXPECT_EQ(message.rfind(c.where, 0), 0u) << message;
    EXPECT_NE(message.find(c.reason), std::string_view::npos) << message;
  }
}

TEST(ReplayManifest, GivenTheInstallationKeysThenTheyAreRead) {
  auto set = parse_replay_manifest(
      "obs: r.obs\nnav: n.rnx\nlever_arm: [0, -0.05, 0.1]  # antenna\n"
      "imu_mounting: [180, 0, -90]\nimu_time_offset: -0.25\nnon_holonomic: true\n"
      "heading_min_speed: 0.8\nrest_thresholds: [0.4, 3.44]\n",
      "m", "/d");
  ASSERT_TRUE(set.ok()) << set.error().message();
  const ReplayInstallation& i = set->installation;
  ASSERT_TRUE(i.lever_arm_m && i.imu_mounting_deg && i.imu_time_offset_s && i.non_holonomic &&
              i.heading_min_speed_m_s && i.rest_thresholds);
  EXPECT_EQ(*i.lever_arm_m, (std::array<double, 3>{0.0, -0.05, 0.1}));
  EXPECT_EQ(*i.imu_mounting_deg, (std::array<double, 3>{180.0, 0.0, -90.0}));
  EXPECT_DOUBLE_EQ(*i.imu_time_offset_s, -0.25);
  EXPECT_TRUE(*i.non_holonomic);
  EXPECT_DOUBLE_EQ(*i.heading_min_speed_m_s, 0.8);
  EXPECT_EQ(*i.rest_thresholds, (std::array<double, 2>{0.4, 3.44}));
  auto none = parse_replay_manifest("obs: r.obs\nnav: n.rnx\n", "m", "/d");
  ASSERT_TRUE(none.ok());
  EXPECT_FALSE(none->installation.lever_arm_m || none->installation.non_holonomic);
}

TEST(ReplayManifest, GivenAFolderThatDoesNotExistThenTheErrorSaysSo) {
  auto set = read_replay_dir("/nonexistent/recording");
  ASSERT_FALSE(set.ok());
  EXPECT_EQ(set.error().code(), Errc::kNotFound);
  EXPECT_NE(set.error().message().find("/nonexistent/recording"), std::string_view::npos);
}

}  // namespace
}  // namespace gici::replay
