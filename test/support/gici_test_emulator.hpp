// Starting a binary of this build from a test. Natively that is the binary itself; in a
// cross-build (aarch64 under qemu-user) the kernel cannot start a foreign binary, so the
// command goes through the emulator ctest runs the tests with (CMAKE_CROSSCOMPILING_EMULATOR).
#pragma once

#include <string>
#include <vector>

namespace gici::test {

// "" natively, else the emulator and its arguments followed by a space: put it before the
// binary's path in a std::system() command line.
std::string emulator_prefix();

// The same as separate words (empty natively), for posix_spawn: the first word is the program.
std::vector<std::string> emulator_argv();

}  // namespace gici::test
