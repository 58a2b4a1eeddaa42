// gici-fw: the GICI board firmware.
//
//   gici-fw                              simulated HAL, bundled sample, built-in defaults
//   gici-fw --hal linux -c board.yaml    on the board
//   gici-fw --replay FILE --speed 1      hardware-in-loop replay of an OEM4 capture in real time
//   gici-fw --replay DIR                 replay of a recording folder (RINEX obs + nav as the
//                                        receiver's OEM4 stream, an IMU log through the BMI088)
//   gici-fw --replay DIR --record F --nmea F --can F
//                                        ... and what the IMU-rate export sent: the record
//                                        UART's bytes, the NMEA text, the CAN frames (candump)
//   gici-fw ... --profile OUT.json       run figures: latency and solve-time histograms, ring
//                                        high-water marks, CPU time per thread, drops
//   gici-fw --print-config               the effective configuration as YAML
//
// Exit status: 0 after a normal end or a stop by SIGINT/SIGTERM, 1 when the run
// failed (a device error), 2 for a usage or configuration error.
#include <pthread.h>
#include <signal.h>
#include <CLI/CLI.hpp>

#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include "gici/core/firmware_config.hpp"
#include "gici/core/logging.hpp"
#include "gici/fw/firmware.hpp"
#include "gici/fw/profile.hpp"

namespace {

constexpr int kExitFailure = 1;
constexpr int kExitUsage = 2;

struct Options {
  std::string config_path;
  std::optional<std::string> hal;
  std::optional<std::string> replay;
  std::optional<std::string> speed;
  gici::fw::ExportFiles files;
  std::string profile;
  bool print_config = false;
};

int usage_error(std::string_view message) {
  std::fprintf(stderr, "gici-fw: error: %.*s\n", static_cast<int>(message.size()), message.data());
  return kExitUsage;
}

std::optional<std::string> apply_overrides(const Options& o, gici::FirmwareConfig& cfg) {
  if (o.hal)
    cfg.hal = *o.hal == "linux" ? gici::HalBackend::kLinux : gici::HalBackend::kSim;
  if (o.replay)
    cfg.replay.path = *o.replay;
  if (o.speed) {
    if (*o.speed == "max") {
      cfg.replay.speed_factor.reset();
    } else {
      char* end = nullptr;
      const double factor = std::strtod(o.speed->c_str(), &end);
      if (end == o.speed->c_str() || *end != '\0' || !std::isfinite(factor) || factor <= 0.0) {
        return "--speed: expected 'max' or a positive real-time factor such as 1 or 10 (got '" +
               *o.speed + "')";
      }
      cfg.replay.speed_factor = factor;
    }
  }
  return std::nullopt;
}

// Waits for SIGINT/SIGTERM (blocked in every thread) and stops the firmware;
// SIGUSR1 from main ends it after a normal run.
class SignalWatcher {
 public:
  // Blocks the signals in the calling thread; every thread started later
  // (the logger's included) inherits the mask, so only watch() receives them.
  // Call before any thread exists.
  static sigset_t block_signals() {
    sigset_t set;
    sigemptyset(&set);
    sigaddset(&set, SIGINT);
    sigaddset(&set, SIGTERM);
    sigaddset(&set, SIGUSR1);
    pthread_sigmask(SIG_BLOCK, &set, nullptr);
    return set;
  }

  explicit SignalWatcher(sigset_t set) : set_(set) {
    thread_ = std::thread([this] { watch(); });
  }
  ~SignalWatcher() {
    pthread_kill(thread_.native_handle(), SIGUSR1);
    thread_.join();
  }
  void attach(gici::fw::Firmware* fw) {
    std::lock_guard lock(mutex_);
    firmware_ = fw;
    if (pending_.load() != 0)
      fw->request_stop(pending_.load() == SIGINT ? "SIGINT" : "SIGTERM");
  }
  // After detach() returns no stop request is running or will run, so the
  // firmware may be destroyed.
  void detach() {
    std::lock_guard lock(mutex_);
    firmware_ = nullptr;
  }
  [[nodiscard]] int received() const { return pending_.load(); }

 private:
  void watch() {
    for (;;) {
      int sig = 0;
      if (sigwait(&set_, &sig) != 0 || sig == SIGUSR1)
        return;
      pending_.store(sig);
      // Held across the (short, non-blocking) stop request: see detach().
      std::lock_guard lock(mutex_);
      if (firmware_ != nullptr)
        firmware_->request_stop(sig == SIGINT ? "SIGINT" : "SIGTERM");
    }
  }
  sigset_t set_{};
  std::thread thread_;
  std::mutex mutex_;
  gici::fw::Firmware* firmware_ = nullptr;  // guarded by mutex_
  std::atomic<int> pending_{0};
};

}  // namespace

int main(int argc, char** argv) {
  const sigset_t stop_signals = SignalWatcher::block_signals();
  CLI::App app{
      "gici-fw: GNSS/INS/camera navigation firmware for the GICI board.\n"
      "With no options it runs on the simulated HAL with the built-in configuration, replays "
      "the bundled receiver capture through the simulated receiver UART and prints what it "
      "received."};
  Options o;
  app.add_option("-c,--config", o.config_path,
                 "YAML configuration overlaid on the built-in defaults (see --print-config)")
      ->check(CLI::ExistingFile);
  app.add_option("--hal", o.hal,
                 "HAL backend: sim (simulated devices, replay) or linux (the board)")
      ->check(CLI::IsMember({"sim", "linux"}));
  app.add_option("--replay", o.replay,
                 "sim: receiver capture (OEM4 binary) to replay, or a recording folder "
                 "(rover.obs, nav.rnx, optional imu.csv, or a replay.yaml naming the files); "
                 "default: the bundled sample");
  app.add_option("--speed", o.speed,
                 "sim: replay speed, 'max' or a real-time factor (1 = real time)");
  app.add_option("--record", o.files.record,
                 "sim, replay folder with an IMU log: write the binary navigation records the "
                 "record UART (export_uart) sent to this file, byte for byte");
  app.add_option("--nmea", o.files.nmea,
                 "sim, replay folder with an IMU log: write the NMEA text (GGA, RMC, HDT) the "
                 "NMEA UART (nmea_uart) sent to this file");
  app.add_option("--can", o.files.can,
                 "sim, replay folder with an IMU log: write the CAN frames sent on the bus "
                 "(can0) to this file as a candump log, '(seconds.micro) can0 300#...' in board "
                 "time");
  app.add_option("--profile", o.profile,
                 "write run figures to this JSON file at the end: export latency and GNSS/INS "
                 "solve-time histograms, ring capacities and high-water marks, CPU time per "
                 "thread, drops by cause (tools/profile-report turns it into PNGs)");
  app.add_flag("--print-config", o.print_config, "print the effective configuration and exit");
  app.set_version_flag("--version", "gici-fw 0.1.0");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }

  auto loaded = o.config_path.empty() ? gici::load_firmware_config("", "<defaults>")
                                      : gici::load_firmware_config_file(o.config_path);
  if (!loaded.ok())
    return usage_error(loaded.error().message());
  gici::FirmwareConfig cfg = std::move(*loaded);
  if (auto problem = apply_overrides(o, cfg))
    return usage_error(*problem);
  if (const gici::Status valid = gici::validate(cfg); !valid.ok()) {
    return usage_error(valid.error().message());
  }

  if (o.print_config) {
    auto yaml = gici::to_yaml(cfg);
    if (!yaml.ok())
      return usage_error(yaml.error().message());
    std::fputs(yaml->c_str(), stdout);
    return 0;
  }

  if (const gici::Status logging = gici::log::init(cfg.logging); !logging.ok()) {
    return usage_error(logging.error().message());
  }
  int exit_code = 0;
  {
    SignalWatcher signals(stop_signals);
    auto firmware = gici::fw::Firmware::create(cfg, GICI_DEFAULT_REPLAY);
    if (!firmware.ok()) {
      gici::log::shutdown();
      std::fprintf(stderr, "gici-fw: error: %.*s\n",
                   static_cast<int>(firmware.error().message().size()),
                   firmware.error().message().data());
      return kExitFailure;
    }
    const bool wants_files =
        !o.files.record.empty() || !o.files.nmea.empty() || !o.files.can.empty();
    if (wants_files && !(*firmware)->has_export_outputs()) {
      gici::log::shutdown();
      return usage_error(
          "--record/--nmea/--can: this run has no IMU-rate export (it needs the simulated HAL "
          "and a replay folder with an IMU log)");
    }
    signals.attach(firmware->get());
    const gici::Status run = (*firmware)->run();
    signals.detach();
    gici::log::shutdown();
    if (const gici::Status written = (*firmware)->write_export_files(o.files); !written.ok()) {
      std::fprintf(stderr, "gici-fw: error: %.*s\n",
                   static_cast<int>(written.error().message().size()),
                   written.error().message().data());
      exit_code = kExitFailure;
    }
    if (!o.profile.empty()) {
      if (const gici::Status p = gici::fw::write_profile_json((*firmware)->report(), o.profile);
          !p.ok()) {
        std::fprintf(stderr, "gici-fw: error: %.*s\n", static_cast<int>(p.error().message().size()),
                     p.error().message().data());
        exit_code = kExitFailure;
      }
    }
    std::fputs(gici::fw::format_report((*firmware)->report()).c_str(), stdout);
    std::fflush(stdout);
    if (!run.ok()) {
      std::fprintf(stderr, "gici-fw: error: %.*s\n", static_cast<int>(run.error().message().size()),
                   run.error().message().data());
      exit_code = kExitFailure;
    }
  }
  return exit_code;
}
