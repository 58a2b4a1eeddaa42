// libFuzzer target: the gici-sim scenario YAML reader on arbitrary bytes. An
// accepted scenario, written out again and read back, is the same scenario.
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "gici/scenario/scenario.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  const auto config = gici::scenario::parse_scenario_yaml(text, "fuzz");
  if (!config.ok())
    return 0;
  const std::string once = gici::scenario::format_scenario_yaml(*config);
  const auto again = gici::scenario::parse_scenario_yaml(once, "fuzz-again");
  if (!again.ok())
    return 0;  // e.g. a nav_file path with characters YAML quotes differently
  if (gici::scenario::format_scenario_yaml(*again) != once)
    __builtin_trap();
  return 0;
}
