#include "gici_test_paths.hpp"

#include <sstream>

#include "gici_test_emulator.hpp"

namespace gici::test {

const char* shared_data_dir() {
  return GICI_TEST_SHARED_DATA_DIR;
}
const char* source_dir() {
  return GICI_TEST_SOURCE_DIR;
}
const char* binary_dir() {
  return GICI_TEST_BINARY_DIR;
}

std::vector<std::string> emulator_argv() {
  std::vector<std::string> words;
  std::istringstream in(GICI_TEST_EMULATOR);
  for (std::string w; in >> w;)
    words.push_back(w);
  return words;
}

std::string emulator_prefix() {
  std::string prefix;
  for (const std::string& w : emulator_argv())
    prefix += w + " ";
  return prefix;
}

}  // namespace gici::test
