// replay.yaml, the manifest of a gici-fw recording folder.
#include <gtest/gtest.h>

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
  };
  for (const auto& c : cases) {
    auto set = parse_replay_manifest(c.text, "m", "/d");
    ASSERT_FALSE(set.ok()) << c.text;
    const std::string_view message = set.error().message();
    EXPECT_EQ(message.rfind(c.where, 0), 0u) << message;
    EXPECT_NE(message.find(c.reason), std::string_view::npos) << message;
  }
}

TEST(ReplayManifest, GivenAFolderThatDoesNotExistThenTheErrorSaysSo) {
  auto set = read_replay_dir("/nonexistent/recording");
  ASSERT_FALSE(set.ok());
  EXPECT_EQ(set.error().code(), Errc::kNotFound);
  EXPECT_NE(set.error().message().find("/nonexistent/recording"), std::string_view::npos);
}

}  // namespace
}  // namespace gici::replay
