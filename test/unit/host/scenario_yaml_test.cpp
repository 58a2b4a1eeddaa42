// gici-sim scenario files: what is written reads back as the same scenario,
// and bad files are answered with the file, the line and the reason.
#include <gtest/gtest.h>

#include <string>

#include "gici/scenario/scenario.hpp"

namespace gici::scenario {
namespace {

std::string error_of(const std::string& text) {
  auto c = parse_scenario_yaml(text, "s.yaml");
  return c.ok() ? std::string("no error") : std::string(c.error().message());
}

TEST(ScenarioYaml, GivenAWrittenScenarioWhenReadBackThenItIsTheSameScenario) {
  ScenarioConfig c = default_scenario();
  c.seed = 77;
  c.nav_file = "nav/file.rnx";
  c.trajectory.segments.push_back({.kind = SegmentKind::kCruise, .duration_s = 1.25});
  c.scene = *scene_profile("dense-urban");
  c.scene.outages = {{10.0, 20.5}, {30.0, 31.0}};
  c.imu.jitter_s = 1e-5;
  c.gnss.noise = false;
  c.rover_clock.h0 = 3e-19;
  const std::string text = format_scenario_yaml(c);
  auto back = parse_scenario_yaml(text, "s.yaml");
  ASSERT_TRUE(back.ok()) << back.error().message();
  EXPECT_EQ(format_scenario_yaml(*back), text);
  EXPECT_EQ(back->seed, 77U);
  EXPECT_EQ(back->scene.outages.size(), 2U);
  EXPECT_EQ(back->trajectory.segments.size(), c.trajectory.segments.size());
  EXPECT_DOUBLE_EQ(back->trajectory.start.lat_rad, c.trajectory.start.lat_rad);
}

TEST(ScenarioYaml, GivenAPartialScenarioThenAbsentKeysKeepTheirDefaults) {
  auto c = parse_scenario_yaml("seed: 5\nscene: {profile: urban}\n", "s.yaml");
  ASSERT_TRUE(c.ok()) << c.error().message();
  EXPECT_EQ(c->seed, 5U);
  EXPECT_EQ(c->scene.name, "urban");
  EXPECT_DOUBLE_EQ(c->scene.building_height_m, 18.0);
  EXPECT_EQ(c->trajectory.segments.size(), default_scenario().trajectory.segments.size());
}

TEST(ScenarioYaml, GivenBadScenariosThenErrorsNameTheLineAndTheReason) {
  EXPECT_EQ(error_of("seed: 1\nspeed: 3\n"), "s.yaml:2: unknown key 'speed' in the scenario");
  EXPECT_EQ(error_of("trajectory:\n  segments:\n    - {kind: jump}\n"),
            "s.yaml:3: segment kind 'jump' unknown (stop, accelerate, cruise, turn, decelerate)");
  EXPECT_EQ(error_of("imu:\n  enabled: maybe\n"), "s.yaml:2: 'enabled' has a wrong value");
  EXPECT_EQ(error_of("scene: {profile: moon}\n"),
            "s.yaml:1: scene 'moon' unknown (open-sky, tree-lined, urban, dense-urban)");
  EXPECT_EQ(error_of("scene:\n  outages_s: [[5, 1]]\n"),
            "s.yaml:2: an outage needs finite t0 <= t1");
  EXPECT_EQ(error_of("start: \"2021-13-40 00:00:00\"\n").substr(0, 16), "s.yaml:1: 'start");
  EXPECT_EQ(error_of("lever_arm_b_m: [1, 2]\n"),
            "s.yaml:1: 'lever_arm_b_m' must be a list of 3 numbers");
  EXPECT_EQ(error_of("seed: [1\n").substr(0, 17), "s.yaml:2: not YAM");
}

// Found by scenario_yaml_fuzz: a path with a line break was written raw
// inside a double-quoted scalar, and YAML folds that break into a space.
TEST(ScenarioYaml, GivenAPathWithControlCharactersQuotesAndBackslashesThenItRoundTrips) {
  ScenarioConfig c = default_scenario();
  c.nav_file = "dir with \"quotes\"\\and\tcontrols\n";
  const std::string once = format_scenario_yaml(c);
  auto back = parse_scenario_yaml(once, "written");
  ASSERT_TRUE(back.ok()) << back.error().message();
  EXPECT_EQ(back->nav_file, c.nav_file);
  EXPECT_EQ(format_scenario_yaml(*back), once);
}

}  // namespace
}  // namespace gici::scenario
