// Regression: yaml-cpp 0.7's YAML::LoadAll never returns (and grows memory
// without bound) on some malformed input, e.g. a leading ','. The reader now
// counts documents itself with a bound. Input found by pos_config_fuzz.
#include <gtest/gtest.h>

#include <chrono>
#include <string>

#include "gici/core/firmware_config.hpp"

namespace gici {
namespace {

TEST(ConfigRejects, LeadingCommaIsAnErrorNotAHang) {
  const auto start = std::chrono::steady_clock::now();
  for (const char* text : {",", ", gici-pos job file: the keys\n", "hal: sim\n,\n"}) {
    const Result<FirmwareConfig> s = load_firmware_config(text, "job.yaml");
    ASSERT_FALSE(s.ok()) << text;
    EXPECT_NE(s.error().message().find("job.yaml:"), std::string_view::npos) << s.error().message();
  }
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(5));
}

TEST(ConfigRejects, TwoDocumentsStillNamedWithTheSecondOnesLine) {
  const Result<FirmwareConfig> s =
      load_firmware_config("hal: sim\n---\nhal: linux\n", "board.yaml");
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.error().message(), "board.yaml:3:1: expected a single YAML document (got 2)");
}

}  // namespace
}  // namespace gici
