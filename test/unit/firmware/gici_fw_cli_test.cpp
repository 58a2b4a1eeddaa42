// The gici-fw command line, run as a user runs it: the built binary in a
// child process, its exit status, stdout and stderr.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "../../support/gici_test_emulator.hpp"

extern char** environ;

namespace {

namespace fs = std::filesystem;

const std::string kBinary = std::string(GICI_BINARY_DIR) + "/firmware/gici-fw";

struct Outcome {
  int exit_code = -1;
  int signal = 0;
  std::string out;
  std::string err;
};

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

class Child {
 public:
  explicit Child(const std::vector<std::string>& args) {
    dir_ = fs::temp_directory_path() /
           ("gici_fw_cli_" + std::to_string(::getpid()) + "_" + std::to_string(counter_++));
    fs::create_directories(dir_);
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, 1, (dir_ / "out").c_str(),
                                     O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_addopen(&actions, 2, (dir_ / "err").c_str(),
                                     O_WRONLY | O_CREAT | O_TRUNC, 0644);
    std::vector<std::string> argv_s = gici::test::emulator_argv();
    argv_s.push_back(kBinary);
    argv_s.insert(argv_s.end(), args.begin(), args.end());
    std::vector<char*> argv;
    for (auto& a : argv_s)
      argv.push_back(a.data());
    argv.push_back(nullptr);
    spawned_ = posix_spawn(&pid_, argv_s[0].c_str(), &actions, nullptr, argv.data(), environ) == 0;
    posix_spawn_file_actions_destroy(&actions);
  }
  ~Child() { fs::remove_all(dir_); }
  [[nodiscard]] bool spawned() const { return spawned_; }
  void signal(int sig) const { ::kill(pid_, sig); }
  Outcome wait() {
    Outcome o;
    int status = 0;
    ::waitpid(pid_, &status, 0);
    if (WIFEXITED(status))
      o.exit_code = WEXITSTATUS(status);
    if (WIFSIGNALED(status))
      o.signal = WTERMSIG(status);
    o.out = slurp(dir_ / "out");
    o.err = slurp(dir_ / "err");
    return o;
  }
  [[nodiscard]] const fs::path& dir() const { return dir_; }

 private:
  static inline int counter_ = 0;
  fs::path dir_;
  pid_t pid_ = -1;
  bool spawned_ = false;
};

Outcome run(const std::vector<std::string>& args) {
  Child child(args);
  EXPECT_TRUE(child.spawned()) << kBinary;
  return child.wait();
}

fs::path write_temp(const std::string& name, const std::string& text) {
  const fs::path p = fs::temp_directory_path() / (std::to_string(::getpid()) + "_" + name);
  std::ofstream(p) << text;
  return p;
}

TEST(GiciFwCli, HelpDescribesEveryOption) {
  const Outcome o = run({"--help"});
  EXPECT_EQ(o.exit_code, 0);
  for (const char* option : {"--config", "--hal", "--replay", "--speed", "--record", "--nmea",
                             "--can", "--profile", "--print-config"}) {
    EXPECT_NE(o.out.find(option), std::string::npos) << option << " missing from --help";
  }
}

TEST(GiciFwCli, GivenExportFilesForARunWithoutAnImuThenItIsAUsageErrorSayingWhy) {
  const fs::path record = fs::temp_directory_path() / (std::to_string(::getpid()) + "_x.rec");
  const Outcome o = run({"--record", record.string()});
  EXPECT_EQ(o.exit_code, 2) << o.err;
  EXPECT_NE(o.err.find("this run has no IMU-rate export"), std::string::npos) << o.err;
  EXPECT_FALSE(fs::exists(record));
}

TEST(GiciFwCli, DefaultRunReplaysTheBundledSampleAndReports) {
  const Outcome o = run({});
  EXPECT_EQ(o.exit_code, 0) << o.err;
  EXPECT_NE(o.out.find("ended by: end of replay"), std::string::npos) << o.out;
  EXPECT_NE(o.out.find("data/sample/oemv_200911218.gps"), std::string::npos) << o.out;
  EXPECT_NE(o.out.find("bytes: 262144 read, 0 lost"), std::string::npos) << o.out;
  EXPECT_NE(o.out.find("RANGECMP"), std::string::npos) << o.out;
}

TEST(GiciFwCli, PrintConfigLoadsBackAsTheSameConfiguration) {
  const Outcome first = run({"--print-config", "--speed", "4"});
  ASSERT_EQ(first.exit_code, 0) << first.err;
  const fs::path file = write_temp("printed.yaml", first.out);
  const Outcome second = run({"--print-config", "-c", file.string()});
  EXPECT_EQ(second.exit_code, 0) << second.err;
  EXPECT_EQ(first.out, second.out);
  fs::remove(file);
}

TEST(GiciFwCli, BadConfigGivesOneLineWithFileLineAndKeyPath) {
  const fs::path file = write_temp("bad.yaml", "hal: sim\nreceiver:\n  baud: fast\n");
  const Outcome o = run({"-c", file.string()});
  EXPECT_EQ(o.exit_code, 2);
  EXPECT_EQ(o.signal, 0);
  const std::string expected_prefix = file.string() + ":3:";
  EXPECT_EQ(o.err.rfind("gici-fw: error: " + expected_prefix, 0), 0u) << o.err;
  EXPECT_NE(o.err.find("receiver.baud"), std::string::npos) << o.err;
  EXPECT_EQ(std::count(o.err.begin(), o.err.end(), '\n'), 1) << o.err;
  fs::remove(file);
}

TEST(GiciFwCli, BadSpeedIsAUsageError) {
  const Outcome o = run({"--speed", "-3"});
  EXPECT_EQ(o.exit_code, 2);
  EXPECT_NE(o.err.find("--speed"), std::string::npos) << o.err;
}

TEST(GiciFwCli, MissingDeviceOnTheLinuxHalIsAClearErrorNotACrash) {
  if (fs::exists("/dev/ttyS1") && ::access("/dev/ttyS1", R_OK | W_OK) == 0) {
    GTEST_SKIP() << "/dev/ttyS1 exists here";
  }
  const Outcome o = run({"--hal", "linux"});
  EXPECT_EQ(o.exit_code, 1);
  EXPECT_EQ(o.signal, 0);
  EXPECT_NE(o.err.find("gnss_uart"), std::string::npos) << o.err;
  EXPECT_NE(o.err.find("/dev/ttyS1"), std::string::npos) << o.err;
}

void expect_clean_stop_on(int sig, const char* name) {
  Child child({"--speed", "1"});  // 46 s of data in real time
  ASSERT_TRUE(child.spawned());
  std::this_thread::sleep_for(std::chrono::milliseconds(700));
  child.signal(sig);
  const Outcome o = child.wait();
  EXPECT_EQ(o.signal, 0) << "killed by signal " << o.signal;
  EXPECT_EQ(o.exit_code, 0) << o.err;
  EXPECT_NE(o.out.find(std::string("ended by: ") + name), std::string::npos) << o.out;
  EXPECT_NE(o.out.find("OEM4 frames:"), std::string::npos) << o.out;
}

TEST(GiciFwCli, SigtermStopsCleanlyWithAReport) {
  expect_clean_stop_on(SIGTERM, "SIGTERM");
}
TEST(GiciFwCli, SigintStopsCleanlyWithAReport) {
  expect_clean_stop_on(SIGINT, "SIGINT");
}

// SIGTERM during a real-time replay of a recording folder (receiver, IMU and
// estimator threads running) ends the run with exit 0 and the full report.
TEST(GiciFwCli, SigtermDuringAFolderReplayWithAnImuStopsCleanly) {
  const fs::path dir =
      fs::temp_directory_path() / ("gici_fw_cli_sim_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  const std::string sim =
      gici::test::emulator_prefix() + std::string(GICI_BINARY_DIR) + "/tools/sim/gici-sim";
  ASSERT_EQ(std::system((sim + " --seed 2 -o " + dir.string() + " > /dev/null 2>&1").c_str()), 0)
      << sim;
  Child child({"--replay", dir.string(), "--speed", "1"});
  ASSERT_TRUE(child.spawned());
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  child.signal(SIGTERM);
  const Outcome o = child.wait();
  EXPECT_EQ(o.signal, 0) << "killed by signal " << o.signal;
  EXPECT_EQ(o.exit_code, 0) << o.err;
  EXPECT_NE(o.out.find("ended by: SIGTERM"), std::string::npos) << o.out;
  EXPECT_NE(o.out.find("IMU (BMI088 FIFO): "), std::string::npos) << o.out;
  EXPECT_NE(o.out.find("SPP: "), std::string::npos) << o.out;
  EXPECT_NE(o.out.find("bmi088 driver: state running"), std::string::npos) << o.out;
  fs::remove_all(dir);
}

}  // namespace
