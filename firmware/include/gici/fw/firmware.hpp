// gici-fw: the board firmware's wiring.
//
// create() builds everything the run needs — backend (simulated or Linux),
// receiver UART handle, rings, drivers (the BMI088 is brought up here), the
// decoder and SPP stages — so that nothing is allocated once run() starts the
// threads:
//
//   receiver thread:  hal::Uart --UartStreamReader--> ByteRing (SPSC) --------+
//   IMU thread:       Bmi088 (FIFO watermark edge) --ImuReader--> ImuRing ---+ |
//   estimator thread: <-- WakeSignal data_ready -- ImuSampleSink (counts)     | |
//                     GnssStreamStage (OEM4 framing) -> Oem4Decoder -> SppStage
//
// The IMU thread runs when the replay folder has an IMU log (the board table
// has no BMI088 interrupt lines yet, so not on the Linux HAL).
//
// run() returns when the replayed streams end, the UART fails, or
// request_stop() is called (SIGINT/SIGTERM in main.cpp).
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "gici/bmi088/bmi088.hpp"
#include "gici/core/firmware_config.hpp"
#include "gici/core/result.hpp"
#include "gici/core/wake_signal.hpp"
#include "gici/drivers/tersus/oem4_decoder.hpp"
#include "gici/drivers/uart_stream/uart_stream_reader.hpp"
#include "gici/fw/camera_pipeline.hpp"
#include "gici/fw/export_stage.hpp"
#include "gici/fw/gnss_stream_stage.hpp"
#include "gici/fw/imu_stage.hpp"
#include "gici/fw/nav_stage.hpp"
#include "gici/fw/spp_stage.hpp"
#include "gici/fw/status_line.hpp"
#include "gici/fw/threads.hpp"
#include "gici/hal/backend.hpp"

namespace gici::sim {
class SimBackend;
class SimClock;
class SimUart;
class SimBmi088;
class SimCanBus;
}  // namespace gici::sim
namespace gici::replay {
struct ImuRecording;
struct ReplayFault;
struct ReplayInstallation;
struct ReplaySet;
class ImuReplayTruth;
}  // namespace gici::replay

namespace gici::fw {

class ImuPacer;  // firmware.cpp

struct ReplaySummary {
  std::string path;
  std::uint64_t bytes = 0;
  std::size_t bursts = 0;
  std::uint64_t planned_frames = 0;
  // Recording folder (--replay DIR): what was planned from the RINEX files.
  bool folder = false;
  std::string obs;
  std::uint64_t epochs = 0;
  std::uint64_t signals = 0;
  std::uint64_t signals_left_out = 0;
  std::uint64_t ephemerides = 0;
  std::uint64_t ephemerides_not_encoded = 0;
  std::string imu;  // IMU log ("" = none)
  std::uint64_t imu_records = 0;
  double imu_rate_hz = 0.0;
  std::string imu_model;  // the BMI088 configuration chosen for it
  // Fault injection (replay.yaml faults).
  std::size_t faults = 0;
  std::uint64_t outage_epochs = 0;      // epochs sent without observations
  std::uint64_t biased_signals = 0;     // pseudoranges biased
  std::uint64_t late_epochs = 0;        // epochs sent late (late_messages)
  std::uint64_t overtaken_epochs = 0;   // of them, sent after a newer epoch
  std::int64_t max_delay_ns = 0;        // largest delay drawn
  std::uint64_t jumped_signals = 0;     // signals of the displaced antenna (position_jump)
  std::uint64_t jump_sats_unknown = 0;  // satellites without a position to displace them by
  std::uint64_t garbage_bytes = 0;      // random bytes inserted into the receiver stream
  std::uint64_t dropped_bytes = 0;      // bytes removed from it (asked for)
};

struct ImuReport {
  bool present = false;
  ImuReaderStats reader;
  ImuSinkCounts sink;
  bmi088::Bmi088Counters driver;
  std::string driver_state;
  std::size_t ring_capacity = 0;
  std::uint64_t ring_pushed = 0;
  std::uint64_t ring_overflow = 0;
  std::size_t ring_high_water = 0;
  std::int64_t begin_ns = 0;  // recording window in board time
  std::int64_t end_ns = 0;
  bool realtime = false;
};

// One output of the IMU-rate export: the board device it goes to and, after
// Firmware::write_export_files(), the file that holds what it sent.
struct ExportOutputReport {
  std::string device;            // board description line ("" = not opened)
  std::uint64_t capacity = 0;    // bytes (UART) or frames (CAN) the simulated device keeps
  std::uint64_t lost = 0;        // past that capacity (counted, not kept)
  std::string file;              // "" = not written to a file
  std::uint64_t file_items = 0;  // records, NMEA groups or CAN frames in the file
  std::uint64_t file_bytes = 0;
};

// Files for the export's transmitted bytes and frames (gici-fw --record,
// --nmea, --can); "" = not written.
struct ExportFiles {
  std::string record;  // the record UART's bytes, as sent
  std::string nmea;    // the NMEA UART's text
  std::string can;     // the CAN frames, candump log format, board time
};

// GPS time and GNSS/INS (replay folders with an IMU log).
struct NavReport {
  bool present = false;
  bool lockstep = false;  // inputs merged in board-time order (max-speed replay)
  std::string lever_arm_source;
  std::array<double, 3> lever_arm_m{};
  bool non_holonomic = false;
  std::array<double, 3> imu_mounting_deg{};  // roll, pitch, yaw (replay.yaml imu_mounting)
  NavStageCounts counts;
  timing::PpsClockCounters clock;
  std::string clock_quality;  // at the end
  std::int64_t clock_locked_since_ns = 0;
  ins::LcCounters lc;
  std::string lc_status;  // at the end
  std::uint64_t pps_ring_overflow = 0;
  std::uint64_t time_logs = 0;  // TIME logs decoded
  bool has_last = false;
  NavEpoch last;
  // The IMU-rate export.
  ExportCounters exported;
  LatencyHistogram latency;
  std::uint64_t export_ring_overflow = 0;
  ExportOutputReport record_out;
  ExportOutputReport nmea_out;
  ExportOutputReport can_out;
  std::size_t export_ring_capacity = 0;
  std::uint64_t export_ring_pushed = 0;
  std::size_t export_ring_high_water = 0;
  std::size_t pps_ring_capacity = 0;
  std::uint64_t pps_ring_pushed = 0;
  std::size_t pps_ring_high_water = 0;
  double solve_budget_s = 0.0;       // the GNSS/INS solve's wall-time bound
  double jump_gate_sigmas = 0.0;     // the GNSS/INS innovation gate (fix sigmas)
  double max_gnss_lateness_s = 0.0;  // later GNSS epochs are dropped (NavStageConfig)
};

// CPU time and heap allocations of one of the firmware's threads, taken as it
// ended (allocations: from the thread's first step to its end).
struct ThreadCpuReport {
  std::string name;
  double cpu_s = 0.0;
  std::int64_t allocations = -1;  // -1: not counted
  std::int64_t allocated_bytes = -1;
};

struct FirmwareReport {
  std::string hal;          // "sim" | "linux"
  std::string speed;        // "max" | "1x" ...
  std::string device;       // board name of the receiver UART
  std::string device_line;  // board description line of it
  ReplaySummary replay;     // sim only
  drivers::uart_stream::UartStreamStats uart;
  std::size_t ring_capacity = 0;
  std::uint64_t ring_pushed = 0;
  std::uint64_t ring_overflow = 0;
  std::size_t ring_high_water = 0;
  GnssStreamCounts counts;
  drivers::tersus::FramerStats framer;
  drivers::tersus::Oem4DecoderStats decoder;
  SppStageCounts spp;
  ImuReport imu;
  NavReport nav;
  CameraReport camera;  // replay folders with a camera stream
  bool receiver_realtime = false;
  bool estimator_realtime = false;
  bool memory_locked = false;
  std::string end_reason;  // "end of replay", "SIGTERM", or the UART error
  bool failed = false;     // the UART failed (not a normal end or a requested stop)
  std::int64_t board_time_end_ns = 0;
  double wall_seconds = 0.0;
  std::vector<ThreadCpuReport> thread_cpu;  // the threads that ran
};

// What was received: a function of the input bytes and the configuration
// only, identical from run to run of the same replay (the bit-exact replay check).
std::string format_received(const FirmwareReport& report);

// The whole report as gici-fw prints it at the end of a run: the above plus how
// the run went (reads, ring fill, waits, scheduling, times), which depends on
// thread timing.
std::string format_report(const FirmwareReport& report);

class Firmware {
 public:
  // `default_replay` is the bundled sample used when replay.path is "".
  static Result<std::unique_ptr<Firmware>> create(const FirmwareConfig& config,
                                                  const std::string& default_replay);
  ~Firmware();
  Firmware(const Firmware&) = delete;
  Firmware& operator=(const Firmware&) = delete;

  // Runs the threads to the end (see above). Errors: the UART failed.
  Status run();

  // Any thread (not a signal handler): stops the run; `reason` is reported.
  void request_stop(std::string_view reason);

  [[nodiscard]] const FirmwareReport& report() const noexcept { return report_; }
  // The per-epoch SPP solutions kept (the first kSolutionHistory epochs).
  [[nodiscard]] const std::vector<EpochSolution>& solutions() const noexcept;
  // The GNSS/INS solution at each GNSS epoch given to it (empty without an IMU).
  [[nodiscard]] const std::vector<NavEpoch>& navigation() const noexcept;
  // What the camera's frontend recorded of each frame (empty without a camera).
  [[nodiscard]] const std::vector<CameraFrameRecord>& camera_frames() const noexcept;

  // Whether this run has the IMU-rate export with its sinks kept (a simulated
  // run of a folder with an IMU log).
  [[nodiscard]] bool has_export_outputs() const noexcept;
  // After run(): writes what the export's devices sent to the files named
  // (the record UART's bytes, the NMEA text, the CAN frames as a candump log)
  // and notes them in the report. Errors: no export outputs in this run, a
  // file that cannot be written (named).
  Status write_export_files(const ExportFiles& files);

  static constexpr std::size_t kSolutionHistory = 100'000;

 private:
  explicit Firmware(const FirmwareConfig& config);
  Status open_sim(const std::string& default_replay);
  Status open_sim_folder(const std::string& dir, sim::SimBackend& backend, sim::SimUart& uart);
  Status open_imu(sim::SimBackend& backend, std::int64_t offset_ns);
  Status open_camera(sim::SimBackend& backend, const replay::ReplaySet& set,
                     std::int64_t offset_ns);
  void estimator_loop();
  void pps_loop();
  void end_pps_when_inputs_end();
  void wait_for_catch_up(std::int64_t progress);
  std::int64_t merge_horizon() const noexcept;
  std::size_t process_merged(std::int64_t horizon);
  void on_imu_sample(const ImuSample& sample);
  Status open_navigation(sim::SimBackend& backend, const std::string& dir, std::int64_t offset_ns);
  Status open_linux();
  Status open_receiver();
  void collect_report(double wall_seconds);
  Status open_export_sinks(sim::SimBackend& backend, const ExportConfig& exp, ExportSinks* sinks);

  FirmwareConfig config_;
  std::unique_ptr<sim::SimClock> sim_clock_;
  std::unique_ptr<hal::Backend> backend_;
  std::unique_ptr<hal::Uart> uart_;
  std::unique_ptr<drivers::uart_stream::ByteRing> ring_;
  WakeSignal data_ready_;
  WakeSignal space_;
  std::unique_ptr<drivers::uart_stream::UartStreamReader> reader_;
  std::unique_ptr<GnssStreamStage> stage_;
  std::unique_ptr<SppStage> spp_;
  std::unique_ptr<drivers::tersus::Oem4Decoder> decoder_;
  // Faults injected by the replay folder's manifest; board time of its first
  // observation epoch (fault times count from there).
  std::vector<replay::ReplayFault> faults_;
  // The recording's installation (replay.yaml lever_arm, imu_mounting, ...).
  std::unique_ptr<replay::ReplayInstallation> installation_;
  std::int64_t fault_zero_board_ns_ = 0;
  // IMU (replay folders with an IMU log).
  std::unique_ptr<replay::ImuRecording> imu_recording_;
  std::unique_ptr<replay::ImuReplayTruth> imu_truth_;
  std::unique_ptr<sim::SimBmi088> imu_model_;
  std::unique_ptr<hal::SpiDevice> imu_accel_;
  std::unique_ptr<hal::SpiDevice> imu_gyro_;
  std::unique_ptr<bmi088::Bmi088> imu_;
  std::unique_ptr<ImuRing> imu_ring_;
  WakeSignal imu_space_;
  WakeSignal imu_progress_;
  std::atomic<std::int64_t> imu_progress_ns_{0};
  std::atomic<bool> imu_done_{false};
  std::unique_ptr<ImuReader> imu_reader_;
  std::unique_ptr<ImuSampleSink> imu_sink_;
  std::unique_ptr<ImuPacer> pacer_;
  std::unique_ptr<hal::Uart> paced_uart_;
  // Navigation (an IMU replay): PPS thread -> PPS ring -> estimator thread.
  std::unique_ptr<NavStage> nav_;
  std::unique_ptr<NavLogRouter> router_;
  // Status lines on the log (logging.status_interval); the reference track of
  // a replay folder (the simulator's truth.pos) when it has one.
  std::unique_ptr<ReferenceTrack> reference_;
  std::unique_ptr<StatusLine> status_line_;
  std::unique_ptr<hal::PpsSource> pps_raw_;
  std::unique_ptr<hal::PpsSource> pps_;
  std::unique_ptr<SpscRing<hal::PpsEdge>> pps_ring_;
  std::atomic<std::uint64_t> pps_ring_overflow_{0};
  std::atomic<std::int64_t> pps_progress_ns_{0};
  std::atomic<bool> pps_done_{false};
  std::atomic<std::int64_t> rx_progress_ns_{0};
  std::int64_t rx_holdback_ns_ = 0;
  WakeSignal caught_up_;  // receiver / PPS progress moved (lockstep)
  bool lockstep_ = false;
  // IMU-rate export: estimator thread -> export ring -> export stage.
  std::unique_ptr<SpscRing<ImuSample>> export_ring_;
  // Each IMU sample for the camera's frontend (its rotation between frames),
  // pushed by the estimator thread, never waited for.
  std::unique_ptr<SpscRing<ImuSample>> camera_imu_ring_;
  WakeSignal export_ready_;
  std::atomic<bool> export_input_done_{false};
  std::unique_ptr<ExportStage> export_;
  // The export's simulated devices (kept to read what was sent) and handles.
  std::unique_ptr<sim::SimClock> export_clock_;  // lockstep: the CAN bus's time (firmware.cpp)
  std::shared_ptr<sim::SimUart> record_device_;
  std::shared_ptr<sim::SimUart> nmea_device_;
  std::shared_ptr<sim::SimCanBus> can_device_;
  std::unique_ptr<hal::Uart> record_uart_;
  std::unique_ptr<hal::Uart> nmea_uart_;
  std::unique_ptr<hal::CanBus> can_bus_;
  ThreadSetup pps_thread_;
  ThreadSetup export_thread_;
  ThreadSetup receiver_thread_;
  ThreadSetup estimator_thread_;
  ThreadSetup imu_thread_;
  // The camera (replay folders with a camera stream): camera and frontend threads.
  std::unique_ptr<CameraPipeline> camera_;
  ThreadSetup camera_thread_;
  ThreadSetup frontend_thread_;
  std::atomic<bool> producer_done_{false};
  std::atomic<bool> stop_requested_{false};
  char stop_reason_[32] = {};
  FirmwareReport report_;
};

}  // namespace gici::fw
