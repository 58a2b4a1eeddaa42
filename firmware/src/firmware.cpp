#include "gici/fw/firmware.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <utility>

#include <filesystem>
#include <iterator>
#include <limits>
#include <optional>
#include <system_error>

#include "gici/core/constants.hpp"
#include "gici/core/logging.hpp"
#include "gici/drivers/tersus/oem4_message_ids.hpp"
#include "gici/estimator/gnss/broadcast_orbit.hpp"
#include "gici/estimator/gnss/ephemeris_store.hpp"
#include "gici/fw/backends.hpp"
#include "gici/replay/camera_replay.hpp"
#include "gici/replay/imu_replay.hpp"
#include "gici/replay/receiver_replay.hpp"
#include "gici/replay/replay_manifest.hpp"
#include "gici/replay/rinex_replay.hpp"
#include "gici/rinex/nav_reader.hpp"
#include "gici/rinex/obs_reader.hpp"
#include "gici/scenario/scenario.hpp"
#include "gici/sim/sim_backend.hpp"
#include "gici/sim/sim_bmi088.hpp"
#include "gici/sim/sim_clock.hpp"

namespace gici::fw {
namespace {

// A read wakes at least this often (board time) so stop requests are seen even
// on a silent line; on the board the UART's cancel() wakes it at once anyway.
constexpr std::int64_t kReadTimeoutNs = 200'000'000;
// Replay: the receiver starts sending an epoch's logs this long after the epoch.
constexpr std::int64_t kReplayLatencyNs = 20'000'000;
// Replay: board time of the first epoch's burst (board time starts at 0).
constexpr std::int64_t kReplayStartNs = 1'000'000'000;
// Receive FIFO of the simulated receiver UART (see Firmware::open_sim).
constexpr std::size_t kReceiverFifoTriggerBytes = 16;
constexpr int kReceiverFifoIdleCharTimes = 4;

// The IMU thread's read timeout (board time): a stop request is seen at least
// this often.
constexpr std::int64_t kImuReadTimeoutNs = 200'000'000;
// The PPS thread's wait (board time): a stop request is seen at least this often.
constexpr std::int64_t kPpsWaitTimeoutNs = 200'000'000;
// A lockstep replay's wall-time bound per GNSS/INS solve: in effect none.
constexpr double kLockstepSolveTimeS = 3600.0;
// PPS edges between the PPS thread and the estimator thread.
constexpr std::size_t kPpsRingEdges = 64;
// SPP: a solve longer than this (wall time) is counted as over budget.
constexpr std::int64_t kSppBudgetNs = 50'000'000;
// Ephemerides kept per satellite (gici-pos keeps 128: Galileo I/NAV and F/NAV
// every 10 min over its 4 h look-ahead).
constexpr std::size_t kEphemeridesPerSatellite = 128;

std::string speed_text(const ReplayConfig& replay) {
  return replay.speed_factor ? fmt::format("{:g}x", *replay.speed_factor) : std::string("max");
}

// As-fast-as-possible replay with an IMU: both the receiver UART and the IMU
// move the one simulated clock (a wait jumps it to its deadline). Left alone,
// the UART thread could run the clock ahead of the IMU thread (FIFO overflow,
// frames arriving between the driver's FIFO_STATUS read and its burst, a
// watermark crossed unseen): the result would depend on thread timing. So
// the receiver's reads are held to the board time of the IMU thread's last
// FIFO read: while the IMU runs, only the IMU thread moves the clock (the
// other inputs' waits end at that time, see ImuPacer), and a replay repeats
// exactly. The receiver still gets every byte at its arrival time. Real-time
// replays do not need it.
}  // namespace

// Holds a device wait to the board time of the IMU thread's last FIFO read
// (see above): returns the timeout to wait with, at most `timeout_ns`, once
// the clock is behind that time; nullopt: unpaced (the IMU is done or the
// wait was cancelled).
class ImuPacer {
 public:
  ImuPacer(const hal::Clock& clock, const std::atomic<std::int64_t>& progress,
           const std::atomic<bool>& imu_done, WakeSignal& progress_signal)
      : clock_(clock),
        progress_(progress),
        imu_done_(imu_done),
        progress_signal_(progress_signal) {}

  // `reached`: how far the caller's waits have run to their deadline (the
  // caller sets it after a wait that timed out). A wait may go up to the
  // IMU's time itself (a zero timeout: the clock is there already, see
  // below); once it has reached it, the next one waits for the IMU to move on.
  std::optional<std::int64_t> bounded_timeout(std::int64_t timeout_ns,
                                              const std::atomic<bool>& cancelled,
                                              std::int64_t reached) const {
    for (;;) {
      const WakeSignal::Ticket ticket = progress_signal_.prepare_wait();
      if (cancelled.load(std::memory_order_acquire) || imu_done_.load(std::memory_order_acquire)) {
        progress_signal_.cancel_wait();
        return std::nullopt;
      }
      // The IMU's progress first, then the clock. The IMU thread publishes
      // the clock's time after each step, so a clock read after the progress
      // is at or past it, and the wait never runs the clock beyond it. Read
      // the other way round, an IMU step that ends between the two reads
      // gives a wait from the old time up to the new progress, started at
      // the new time: the clock ran past the IMU, and an input that had not
      // caught up yet never could (a lockstep replay of an hour hung so, in 2
      // of 3 runs).
      const std::int64_t limit = progress_.load(std::memory_order_acquire);
      const std::int64_t now = clock_.now();
      if (limit > reached && now <= limit) {
        progress_signal_.cancel_wait();
        return std::min(timeout_ns, limit - now);
      }
      progress_signal_.wait(ticket);
    }
  }
  void wake() const noexcept { progress_signal_.notify(); }

 private:
  const hal::Clock& clock_;
  const std::atomic<std::int64_t>& progress_;
  const std::atomic<bool>& imu_done_;
  WakeSignal& progress_signal_;
};

namespace {

// `coverage`: board time up to which every byte the line handed on has been
// read (set after a read that ran to its deadline without data).
class PacedUart final : public hal::Uart {
 public:
  PacedUart(hal::Uart& inner, const ImuPacer& pacer, const hal::Clock& clock,
            std::atomic<std::int64_t>& coverage)
      : inner_(inner), pacer_(pacer), clock_(clock), coverage_(coverage) {}

  Result<hal::UartRead> read(std::span<std::uint8_t> buf, std::int64_t timeout_ns) override {
    const std::optional<std::int64_t> t = pacer_.bounded_timeout(timeout_ns, cancelled_, reached_);
    if (!t)
      return inner_.read(buf, timeout_ns);
    const std::int64_t deadline = clock_.now() + *t;
    Result<hal::UartRead> r = inner_.read(buf, *t);
    if (r.ok() && r->bytes == 0) {
      reached_ = deadline;
      coverage_.store(deadline, std::memory_order_release);
    }
    return r;
  }
  Status write(std::span<const std::uint8_t> data) override { return inner_.write(data); }
  void cancel() override {
    cancelled_.store(true, std::memory_order_release);
    inner_.cancel();
    pacer_.wake();
  }
  [[nodiscard]] std::uint32_t baud() const noexcept override { return inner_.baud(); }
  [[nodiscard]] std::string_view name() const noexcept override { return inner_.name(); }

 private:
  hal::Uart& inner_;
  const ImuPacer& pacer_;
  const hal::Clock& clock_;
  std::atomic<std::int64_t>& coverage_;
  std::atomic<bool> cancelled_{false};
  std::int64_t reached_ = std::numeric_limits<std::int64_t>::min();
};

// The PPS input held to the IMU thread like the receiver UART (max-speed
// replay with an IMU): its waits never run the simulated clock ahead. It ends
// with the IMU log: by then every edge up to the IMU's last read has been
// taken (the IMU thread waited for it), and an unpaced wait after it would
// jump the clock on while the receiver's backlog is read, how far depending
// on thread timing.
class PacedPps final : public hal::PpsSource {
 public:
  PacedPps(hal::PpsSource& inner, const ImuPacer& pacer, const hal::Clock& clock,
           std::atomic<std::int64_t>& coverage)
      : inner_(inner), pacer_(pacer), clock_(clock), coverage_(coverage) {}

  Result<hal::PpsEdge> wait_edge(std::int64_t timeout_ns) override {
    const std::optional<std::int64_t> t = pacer_.bounded_timeout(timeout_ns, cancelled_, reached_);
    if (!t) {
      if (cancelled_.load(std::memory_order_acquire))
        return inner_.wait_edge(timeout_ns);  // reports the cancellation
      return make_error(Errc::kEndOfStream, "{}: the IMU log has ended (lockstep replay)",
                        inner_.name());
    }
    const std::int64_t deadline = clock_.now() + *t;
    Result<hal::PpsEdge> r = inner_.wait_edge(*t);
    if (!r.ok() && r.error().code() == Errc::kTimeout) {
      reached_ = deadline;
      coverage_.store(deadline, std::memory_order_release);
    }
    return r;
  }
  void cancel() override {
    cancelled_.store(true, std::memory_order_release);
    inner_.cancel();
    pacer_.wake();
  }
  [[nodiscard]] std::string_view name() const noexcept override { return inner_.name(); }

 private:
  hal::PpsSource& inner_;
  const ImuPacer& pacer_;
  const hal::Clock& clock_;
  std::atomic<std::int64_t>& coverage_;
  std::atomic<bool> cancelled_{false};
  std::int64_t reached_ = std::numeric_limits<std::int64_t>::min();
};

std::string describe_model(const bmi088::Bmi088Config& c) {
  static constexpr std::array<int, 4> kAccelG{3, 6, 12, 24};
  static constexpr std::array<int, 5> kGyroDps{2000, 1000, 500, 250, 125};
  return fmt::format(
      "BMI088 accel {:g} Hz +-{} g, gyro {:g} Hz (bandwidth {:g} Hz) +-{} deg/s, watermark {} "
      "frames",
      c.accel_odr_hz, kAccelG[static_cast<std::size_t>(c.accel_range)], c.gyro_odr_hz,
      c.gyro_bandwidth_hz, kGyroDps[static_cast<std::size_t>(c.gyro_range)],
      c.gyro_watermark_frames);
}

}  // namespace

Firmware::Firmware(const FirmwareConfig& config) : config_(config) {
  receiver_thread_.name = "receiver";
  receiver_thread_.wanted = config.threads.receiver;
  estimator_thread_.name = "estimator";
  estimator_thread_.wanted = config.threads.estimator;
  imu_thread_.name = "imu";
  imu_thread_.wanted = config.threads.imu;
  pps_thread_.name = "pps";
  pps_thread_.wanted = config.threads.receiver;  // as time-critical as the receiver line
  export_thread_.name = "export";
  export_thread_.wanted = config.threads.exporter;
  camera_thread_.name = "camera";
  camera_thread_.wanted = config.threads.imu;  // a sensor thread like the IMU's
  frontend_thread_.name = "frontend";
  frontend_thread_.wanted = config.threads.estimator;
}

const std::vector<CameraFrameRecord>& Firmware::camera_frames() const noexcept {
  static const std::vector<CameraFrameRecord> kNone;
  return camera_ ? camera_->frames() : kNone;
}

const std::vector<EpochSolution>& Firmware::solutions() const noexcept {
  return spp_->history();
}

const std::vector<NavEpoch>& Firmware::navigation() const noexcept {
  static const std::vector<NavEpoch> kNone;
  return nav_ ? nav_->history() : kNone;
}

Firmware::~Firmware() = default;

Result<std::unique_ptr<Firmware>> Firmware::create(const FirmwareConfig& config,
                                                   const std::string& default_replay) {
  GICI_RETURN_IF_ERROR(validate(config));
  if (config.receiver.format != ReceiverFormat::kOem4) {
    return make_error(Errc::kUnsupported,
                      "receiver.format: this firmware frames the Tersus receiver's OEM4 binary "
                      "only; set receiver.format: oem4");
  }
  std::unique_ptr<Firmware> fw(new Firmware(config));
  fw->report_.hal = config.hal == HalBackend::kSim ? "sim" : "linux";
  fw->report_.speed = config.hal == HalBackend::kSim ? speed_text(config.replay) : "real time";
  GICI_RETURN_IF_ERROR(config.hal == HalBackend::kSim ? fw->open_sim(default_replay)
                                                      : fw->open_linux());
  GICI_RETURN_IF_ERROR(fw->open_receiver());
  return fw;
}

Status Firmware::open_sim(const std::string& default_replay) {
  const std::string path = config_.replay.path.empty() ? default_replay : config_.replay.path;
  std::error_code ec;
  const bool folder = std::filesystem::is_directory(path, ec);
  std::optional<replay::ReplayPlan> oem4_plan;
  if (!folder) {
    auto bytes = replay::read_file_bytes(path);
    if (!bytes.ok())
      return bytes.error().with_context("replay");
    auto plan = replay::plan_oem4_replay(std::move(*bytes), path, kReplayStartNs, kReplayLatencyNs);
    if (!plan.ok())
      return plan.error().with_context("replay");
    oem4_plan = std::move(*plan);
  }

  if (config_.replay.speed_factor) {
    auto clock = sim::SimClock::scaled_real_time(0, *config_.replay.speed_factor);
    if (!clock.ok())
      return clock.error().with_context("replay.speed");
    sim_clock_ = std::move(*clock);
  } else {
    sim_clock_ = std::make_unique<sim::SimClock>(sim::ClockMode::kMaxSpeed, 0);
  }
  auto board = board_for(config_);
  if (!board.ok())
    return board.error();
  auto backend = std::make_unique<sim::SimBackend>(std::move(*board), *sim_clock_);
  auto uart = backend->add_uart(config_.receiver.device);
  if (!uart.ok())
    return uart.error();
  // The simulated receiver UART hands bytes on as the board's does: a 32-byte
  // receive FIFO interrupting at half full, or after 4 idle character times.
  GICI_RETURN_IF_ERROR(
      (*uart)->set_receive_fifo(kReceiverFifoTriggerBytes, kReceiverFifoIdleCharTimes));
  report_.replay.path = path;
  if (oem4_plan) {
    GICI_RETURN_IF_ERROR(replay::schedule_replay(*oem4_plan, **uart));
    report_.replay.bytes = oem4_plan->bytes.size();
    report_.replay.bursts = oem4_plan->bursts.size();
    report_.replay.planned_frames = oem4_plan->frames;
  } else {
    GICI_RETURN_IF_ERROR(open_sim_folder(path, *backend, **uart));
  }
  backend_ = std::move(backend);
  return Status::success();
}

// A recording folder: RINEX obs + nav through the receiver UART as OEM4, and
// an IMU log (when named) through the BMI088 model. One origin for both: the
// earlier of the first observation epoch and the first IMU record is board
// time kReplayStartNs.
Status Firmware::open_sim_folder(const std::string& dir, sim::SimBackend& backend,
                                 sim::SimUart& uart) {
  auto set = replay::read_replay_dir(dir);
  if (!set.ok())
    return set.error().with_context("replay");
  report_.replay.folder = true;
  report_.replay.obs = set->obs;
  // The simulator's folder carries its truth: the status lines give the error against it.
  const std::string truth = (std::filesystem::path(dir) / "truth.pos").string();
  std::error_code truth_ec;
  if (std::filesystem::exists(truth, truth_ec)) {
    auto track = ReferenceTrack::load(truth);
    if (!track.ok())
      return track.error().with_context("replay");
    reference_ = std::make_unique<ReferenceTrack>(std::move(*track));
  }
  if (set->imu_format != replay::ImuLogFormat::kNone) {
    auto rec = set->imu_format == replay::ImuLogFormat::kGins
                   ? replay::load_gins_imu(set->imu, set->imu_tag)
                   : replay::load_gici_imu(set->imu);
    if (!rec.ok())
      return rec.error().with_context("replay IMU");
    if (set->installation.imu_time_offset_s) {
      const Duration shift = Duration::from_seconds(*set->installation.imu_time_offset_s);
      for (replay::ImuRecord& r : rec->records)
        r.time += shift;
    }
    imu_recording_ = std::make_unique<replay::ImuRecording>(std::move(*rec));
  }
  installation_ = std::make_unique<replay::ReplayInstallation>(set->installation);
  GpsTime origin;
  {
    auto reader = rinex::ObsReader::open(set->obs);
    if (!reader.ok())
      return reader.error().with_context("replay observations");
    auto first = std::make_unique<ObsEpoch>();
    auto more = (*reader)->read_epoch(*first);
    if (!more.ok())
      return more.error().with_context("replay observations");
    if (!*more)
      return make_error(Errc::kInvalidArgument, "replay: {}: no observation epochs", set->obs);
    origin = first->time;
  }
  const GpsTime first_obs = origin;
  if (imu_recording_ && imu_recording_->records.front().time < origin)
    origin = imu_recording_->records.front().time;
  // Fault injection: times are seconds from the first observation epoch.
  faults_ = set->faults;
  fault_zero_board_ns_ = kReplayStartNs + (first_obs - origin).ns();
  const auto fault_gps = [&](double s) { return first_obs + Duration::from_seconds(s); };

  replay::RinexReplayOptions options;
  options.start_ns = kReplayStartNs;
  options.latency_ns = kReplayLatencyNs;
  options.origin = origin;
  options.time_logs = imu_recording_ != nullptr;  // for the PPS clock model
  for (GnssSystem s : kAllSystems)
    options.lookahead_s[static_cast<std::size_t>(s)] = gnss::ephemeris_validity_s(s);
  for (const replay::ReplayFault& f : faults_) {
    if (f.kind == replay::FaultKind::kGnssOutage)
      options.outages.push_back({fault_gps(f.from_s), fault_gps(f.to_s)});
    if (f.kind == replay::FaultKind::kSatelliteBias)
      options.biases.push_back({f.sat, f.metres, fault_gps(f.from_s), fault_gps(f.to_s)});
    if (f.kind == replay::FaultKind::kLateMessages) {
      options.late.push_back({fault_gps(f.from_s), fault_gps(f.to_s), std::llround(f.min_ms * 1e6),
                              std::llround(f.max_ms * 1e6), f.seed});
    }
    const bool timing_fault = f.kind == replay::FaultKind::kPpsLoss ||
                              f.kind == replay::FaultKind::kClockStep ||
                              f.kind == replay::FaultKind::kImuStuckAxis ||
                              f.kind == replay::FaultKind::kImuFifoOverflow ||
                              f.kind == replay::FaultKind::kImuSaturation;
    if (timing_fault && !imu_recording_) {
      return make_error(Errc::kInvalidArgument,
                        "replay: {}:{}: {} needs an IMU log (PPS and BMI088 run with navigation)",
                        set->manifest, f.line, replay::to_string(f.kind));
    }
  }
  // position_jump: the satellites' positions from the folder's broadcast
  // ephemerides (the estimator's orbit code), for the displaced antenna's ranges.
  std::shared_ptr<gnss::EphemerisStore> orbits;
  for (const replay::ReplayFault& f : faults_) {
    if (f.kind != replay::FaultKind::kPositionJump)
      continue;
    options.jumps.push_back({fault_gps(f.from_s), f.enu_m});
    if (orbits)
      continue;
    orbits = std::make_shared<gnss::EphemerisStore>(kEphemeridesPerSatellite);
    for (const std::string& nav_path : set->nav) {
      auto nav = rinex::read_nav_file(nav_path);
      if (!nav.ok())
        return nav.error().with_context("replay position_jump");
      orbits->add_all(nav->data);
    }
    options.satellite_position = [orbits](SatId sat, GpsTime t) -> std::optional<Eigen::Vector3d> {
      Result<gnss::SatState> state = make_error(Errc::kNotFound, "no ephemeris");
      if (sat.system == GnssSystem::kGlonass) {
        if (const GlonassEphemeris* eph = orbits->select_glonass(sat, t))
          state = gnss::satellite_state(*eph, t);
      } else if (const KeplerEphemeris* eph = orbits->select_kepler(sat, t)) {
        state = gnss::satellite_state(*eph, t);
      }
      if (!state.ok())
        return std::nullopt;
      return state->position_m;
    };
  }
  replay::RinexReplayStats stats;
  auto plan = replay::plan_rinex_replay(set->obs, set->nav, options, &stats);
  if (!plan.ok())
    return plan.error();
  for (const replay::ReplayFault& f : faults_) {
    const std::int64_t at_ns = fault_zero_board_ns_ + Duration::from_seconds(f.from_s).ns();
    Result<std::uint64_t> damaged = std::uint64_t{0};
    if (f.kind == replay::FaultKind::kUartGarbage) {
      damaged = replay::insert_garbage(*plan, at_ns, f.bytes, f.seed);
      report_.replay.garbage_bytes += f.bytes;
    } else if (f.kind == replay::FaultKind::kUartDrop) {
      damaged = replay::drop_bytes(*plan, at_ns, f.bytes);
      report_.replay.dropped_bytes += f.bytes;
    }
    if (!damaged.ok())
      return damaged.error().with_context(fmt::format("replay: {}:{}", set->manifest, f.line));
  }
  report_.replay.faults = faults_.size();
  report_.replay.outage_epochs = stats.outage_epochs;
  report_.replay.biased_signals = stats.biased_signals;
  report_.replay.late_epochs = stats.late_epochs;
  report_.replay.overtaken_epochs = stats.overtaken_epochs;
  report_.replay.max_delay_ns = stats.max_delay_ns;
  report_.replay.jumped_signals = stats.jumped_signals;
  report_.replay.jump_sats_unknown = stats.jump_sats_unknown;
  GICI_RETURN_IF_ERROR(replay::schedule_replay(*plan, uart));
  report_.replay.bytes = plan->bytes.size();
  report_.replay.bursts = plan->bursts.size();
  report_.replay.planned_frames = plan->frames;
  report_.replay.epochs = stats.epochs;
  report_.replay.signals = stats.signals;
  report_.replay.signals_left_out = stats.signals_left_out;
  report_.replay.ephemerides = stats.ephemerides;
  report_.replay.ephemerides_not_encoded = stats.ephemerides_not_encoded;
  if (imu_recording_) {
    GICI_RETURN_IF_ERROR(open_imu(backend, kReplayStartNs - origin.ns()));
    GICI_RETURN_IF_ERROR(open_navigation(backend, dir, kReplayStartNs - origin.ns()));
  }
  GICI_RETURN_IF_ERROR(open_camera(backend, *set, kReplayStartNs - origin.ns()));
  return Status::success();
}

Status Firmware::open_imu(sim::SimBackend& backend, std::int64_t offset_ns) {
  const replay::ImuRecording& rec = *imu_recording_;
  imu_truth_ = std::make_unique<replay::ImuReplayTruth>(rec, offset_ns);
  const replay::ImuReplayTruth* truth = imu_truth_.get();
  // imu_saturation: the model's input on one axis replaced over a window (a
  // shock the mount passes to the sensor, not to the vehicle's path).
  struct InputOverride {
    bool gyro;
    std::size_t axis;
    std::int64_t begin_ns, end_ns;
    double value;  // m/s^2 or rad/s
  };
  std::vector<InputOverride> overrides;
  for (const replay::ReplayFault& f : faults_) {
    if (f.kind == replay::FaultKind::kImuSaturation)
      overrides.push_back({f.gyro, static_cast<std::size_t>(f.axis),
                           fault_zero_board_ns_ + Duration::from_seconds(f.from_s).ns(),
                           fault_zero_board_ns_ + Duration::from_seconds(f.to_s).ns(),
                           f.gyro ? f.value * kDegToRad : f.value});
  }
  imu_model_ = std::make_unique<sim::SimBmi088>(*sim_clock_, [truth, overrides](std::int64_t t_ns) {
    sim::ImuTruth in = truth->at(t_ns);
    for (const InputOverride& o : overrides) {
      if (t_ns >= o.begin_ns && t_ns < o.end_ns)
        (o.gyro ? in.angular_rate_rad_s : in.specific_force_m_s2)[o.axis] = o.value;
    }
    return in;
  });
  std::array<bool, 2> die_stuck{};
  for (const replay::ReplayFault& f : faults_) {
    if (f.kind != replay::FaultKind::kImuStuckAxis)
      continue;
    if (die_stuck[f.gyro ? 1 : 0])
      return make_error(Errc::kUnsupported, "replay: line {}: one imu_stuck_axis per die", f.line);
    die_stuck[f.gyro ? 1 : 0] = true;
    imu_model_->set_stuck_axis_window(f.gyro ? sim::Bmi088Die::kGyro : sim::Bmi088Die::kAccel,
                                      f.axis,
                                      fault_zero_board_ns_ + Duration::from_seconds(f.from_s).ns(),
                                      fault_zero_board_ns_ + Duration::from_seconds(f.to_s).ns());
  }
  GICI_RETURN_IF_ERROR(backend.add_spi_model("imu_accel", imu_model_->accel_model()));
  GICI_RETURN_IF_ERROR(backend.add_spi_model("imu_gyro", imu_model_->gyro_model()));
  auto accel = backend.open_spi("imu_accel");
  if (!accel.ok())
    return accel.error();
  auto gyro = backend.open_spi("imu_gyro");
  if (!gyro.ok())
    return gyro.error();
  imu_accel_ = std::move(*accel);
  imu_gyro_ = std::move(*gyro);
  const bmi088::Bmi088Config imu_config =
      replay::model_config_for(rec, static_cast<double>(config_.replay.imu_watermark_ms) * 1e-3);
  // Bring-up runs here, before any other thread moves the simulated clock,
  // so the sample grid (and every replayed value) repeats from run to run.
  auto imu = bmi088::Bmi088::probe(*imu_accel_, *imu_gyro_, imu_model_->accel_int1(),
                                   imu_model_->gyro_int3(), *sim_clock_, imu_config);
  if (!imu.ok())
    return imu.error().with_context("imu");
  imu_ = std::move(*imu);
  imu_ring_ = std::make_unique<ImuRing>(config_.rings.imu_samples);
  const bool lossless = !config_.replay.speed_factor;
  imu_reader_ =
      std::make_unique<ImuReader>(*imu_, *imu_ring_, data_ready_, imu_space_,
                                  lossless ? ImuFullRingPolicy::kWait : ImuFullRingPolicy::kDrop,
                                  truth->begin_board_ns(), truth->end_board_ns());
  bool held = false;
  for (const replay::ReplayFault& f : faults_) {
    if (f.kind != replay::FaultKind::kImuFifoOverflow)
      continue;
    if (held)
      return make_error(Errc::kUnsupported, "replay: line {}: one imu_fifo_overflow per replay",
                        f.line);
    held = true;
    // Held in steps of one gyro watermark, so a lockstep replay's receiver
    // keeps pace with the IMU thread's progress.
    const std::int64_t begin_ns = fault_zero_board_ns_ + Duration::from_seconds(f.from_s).ns();
    imu_reader_->set_hold(
        *sim_clock_, begin_ns, begin_ns + Duration::from_seconds(f.pause_s).ns(),
        static_cast<std::int64_t>(1e9 * imu_config.gyro_watermark_frames / imu_config.gyro_odr_hz));
  }
  if (installation_ && installation_->imu_mounting_deg) {
    // body = Rz(yaw) Ry(pitch) Rx(roll) sensor, as gici-pos --imu-mounting.
    const std::array<double, 3>& rpy = *installation_->imu_mounting_deg;
    const Eigen::Matrix3d c = (Eigen::AngleAxisd(rpy[2] * kDegToRad, Eigen::Vector3d::UnitZ()) *
                               Eigen::AngleAxisd(rpy[1] * kDegToRad, Eigen::Vector3d::UnitY()) *
                               Eigen::AngleAxisd(rpy[0] * kDegToRad, Eigen::Vector3d::UnitX()))
                                  .toRotationMatrix();
    std::array<double, 9> rows{};
    for (int r = 0; r < 3; ++r)
      for (int k = 0; k < 3; ++k)
        rows[static_cast<std::size_t>(3 * r + k)] = c(r, k);
    imu_reader_->set_mounting(rows);
    report_.nav.imu_mounting_deg = rpy;
  }
  imu_sink_ = std::make_unique<ImuSampleSink>(*imu_ring_, imu_space_);
  report_.imu.present = true;
  report_.imu.begin_ns = truth->begin_board_ns();
  report_.imu.end_ns = truth->end_board_ns();
  report_.replay.imu = rec.source;
  report_.replay.imu_records = rec.records.size();
  report_.replay.imu_rate_hz = rec.rate_hz;
  report_.replay.imu_model = describe_model(imu_config);
  if (lossless) {
    lockstep_ = true;
    pacer_ = std::make_unique<ImuPacer>(*sim_clock_, imu_progress_ns_, imu_done_, imu_progress_);
  }
  return Status::success();
}

// The camera stream of a folder (replay.yaml camera): frames triggered at the
// recording's times; camera_drop faults lose frames on the link. It needs the
// IMU: a max-speed replay's clock is paced by the IMU thread.
Status Firmware::open_camera(sim::SimBackend& backend, const replay::ReplaySet& set,
                             std::int64_t offset_ns) {
  const auto drop_fault = std::find_if(faults_.begin(), faults_.end(), [](const auto& f) {
    return f.kind == replay::FaultKind::kCameraDrop;
  });
  if (set.camera.empty()) {
    if (drop_fault != faults_.end())
      return make_error(Errc::kInvalidArgument, "replay: {}:{}: camera_drop needs a camera stream",
                        set.manifest, drop_fault->line);
    return Status::success();
  }
  if (!imu_recording_)
    return make_error(Errc::kInvalidArgument, "replay: {}: the camera needs an IMU log",
                      set.camera);
  auto schedule = replay::load_camera_times(set.camera);
  if (!schedule.ok())
    return schedule.error().with_context("replay camera");
  CameraPipeline::Options o;
  o.source = set.camera;
  o.exposure_ms = set.camera_exposure_ms;
  o.pattern_seed = set.camera_seed;
  o.frontend = config_.camera.frontend;
  o.frontend_config.max_features = config_.camera.max_features;
  if (LandmarkScene::present(set.dir)) {
    // A simulated folder with its landmark field: the sensor sees it.
    auto scene = LandmarkScene::load(set.dir, offset_ns);
    if (!scene.ok())
      return scene.error().with_context("replay");
    o.scene = std::move(*scene);
    o.r_bc = o.scene->camera().mount.r_bc;
  }
  // The IMU rotation between frames; a test pattern does not move with the vehicle.
  if (o.frontend && config_.camera.imu_rotation && o.scene && nav_) {
    camera_imu_ring_ = std::make_unique<SpscRing<ImuSample>>(config_.rings.imu_samples);
    o.imu = camera_imu_ring_.get();
    o.nav = &nav_->handover();
  }
  o.trigger_ns.reserve(schedule->exposure_start.size());
  for (const GpsTime& t : schedule->exposure_start)
    o.trigger_ns.push_back(t.ns() + offset_ns);
  const GpsTime zero = GpsTime::from_ns(fault_zero_board_ns_ - offset_ns);
  for (const replay::ReplayFault& f : faults_) {
    if (f.kind == replay::FaultKind::kCameraDrop)
      replay::mark_lost_frames(*schedule, zero, f.from_s, f.to_s, f.probability, f.seed, o.lost);
  }
  o.lossless = lockstep_;
  if (pacer_) {
    const ImuPacer* pacer = pacer_.get();
    o.bound = [pacer](std::int64_t timeout_ns, const std::atomic<bool>& cancelled,
                      std::int64_t reached) {
      return pacer->bounded_timeout(timeout_ns, cancelled, reached);
    };
  }
  o.wake = [this] {
    caught_up_.notify();
    if (pacer_)
      pacer_->wake();
  };
  auto camera = CameraPipeline::create(backend, *sim_clock_, std::move(o));
  if (!camera.ok())
    return camera.error();
  camera_ = std::move(*camera);
  report_.camera = camera_->report();
  return Status::success();
}

// GPS time and GNSS/INS for a replay with an IMU: a PPS input on whole GPS
// seconds of the replay's timeline (the receiver's TIME logs name them), the
// navigation stage and the IMU-rate export.
Status Firmware::open_navigation(sim::SimBackend& backend, const std::string& dir,
                                 std::int64_t offset_ns) {
  NavStageConfig nav;
  const std::string scenario = (std::filesystem::path(dir) / "scenario.yaml").string();
  std::error_code ec;
  if (std::filesystem::exists(scenario, ec)) {
    // The scenario simulator's folder: its antenna lever arm, and a car whose
    // body axes are the IMU's (forward-right-down): the non-holonomic
    // constraint applies.
    auto sc = scenario::load_scenario_yaml(scenario);
    if (!sc.ok())
      return sc.error().with_context("replay");
    nav.lc.lever_arm_body_m = sc->lever_arm_b_m;
    nav.lc.non_holonomic = true;
    report_.nav.lever_arm_source = scenario;
  } else {
    report_.nav.lever_arm_source = "none (antenna at the IMU)";
  }
  // The recording's own installation (replay.yaml) comes last.
  if (installation_) {
    const replay::ReplayInstallation& inst = *installation_;
    if (inst.lever_arm_m) {
      nav.lc.lever_arm_body_m =
          Eigen::Vector3d((*inst.lever_arm_m)[0], (*inst.lever_arm_m)[1], (*inst.lever_arm_m)[2]);
      report_.nav.lever_arm_source = (std::filesystem::path(dir) / "replay.yaml").string();
    }
    if (inst.non_holonomic)
      nav.lc.non_holonomic = *inst.non_holonomic;
    if (inst.heading_min_speed_m_s)
      nav.lc.heading_min_speed_m_s = *inst.heading_min_speed_m_s;
    if (inst.rest_thresholds) {
      nav.lc.alignment.max_accel_std_m_s2 = (*inst.rest_thresholds)[0];
      nav.lc.alignment.max_gyro_std_rad_s = (*inst.rest_thresholds)[1] * kDegToRad;
    }
  }
  // Lockstep: each solve bounded by its iterations only (the wall-time bound
  // would make the result depend on the machine's load); in real time the
  // estimator's wall-time budget applies as well.
  if (lockstep_)
    nav.lc.max_solver_time_s = kLockstepSolveTimeS;
  report_.nav.solve_budget_s = nav.lc.max_solver_time_s;
  report_.nav.jump_gate_sigmas = nav.lc.jump_gate_sigmas;
  report_.nav.max_gnss_lateness_s = nav.max_gnss_lateness_s;
  for (int k = 0; k < 3; ++k)
    report_.nav.lever_arm_m[static_cast<std::size_t>(k)] = nav.lc.lever_arm_body_m[k];
  report_.nav.non_holonomic = nav.lc.non_holonomic;
  nav.history = kSolutionHistory;
  auto stage = NavStage::create(nav);
  if (!stage.ok())
    return stage.error();
  nav_ = std::move(*stage);

  // Edges at board offset_ns + k s: the whole GPS seconds (board = GPS + offset).
  constexpr std::int64_t kSecond = 1'000'000'000;
  sim::SimPpsConfig pps;
  pps.offset_ns = ((offset_ns % kSecond) + kSecond) % kSecond;
  bool stepped = false;
  for (const replay::ReplayFault& f : faults_) {
    if (f.kind != replay::FaultKind::kClockStep)
      continue;
    if (stepped)
      return make_error(Errc::kUnsupported, "replay: line {}: one clock_step per replay", f.line);
    pps.step_at_ns = fault_zero_board_ns_ + Duration::from_seconds(f.from_s).ns();
    pps.step_ns = f.step_ns;
    stepped = true;
  }
  auto added = backend.add_pps("pps", pps);
  if (!added.ok())
    return added.error().with_context("replay PPS");
  for (const replay::ReplayFault& f : faults_) {
    if (f.kind != replay::FaultKind::kPpsLoss)
      continue;
    GICI_RETURN_IF_ERROR(
        (*added)->add_dropout(fault_zero_board_ns_ + Duration::from_seconds(f.from_s).ns(),
                              fault_zero_board_ns_ + Duration::from_seconds(f.to_s).ns()));
  }
  auto source = backend.open_pps("pps");
  if (!source.ok())
    return source.error();
  pps_raw_ = std::move(*source);
  if (pacer_) {
    pps_ = std::make_unique<PacedPps>(*pps_raw_, *pacer_, backend.clock(), pps_progress_ns_);
  } else {
    pps_ = std::move(pps_raw_);
  }
  pps_ring_ = std::make_unique<SpscRing<hal::PpsEdge>>(kPpsRingEdges);

  ExportConfig exp;
  for (int k = 0; k < 3; ++k)
    exp.output_lever_arm_body_m[static_cast<std::size_t>(k)] = nav.lc.lever_arm_body_m[k];
  export_ring_ = std::make_unique<SpscRing<ImuSample>>(config_.rings.imu_samples);
  ExportSinks sinks;
  GICI_RETURN_IF_ERROR(open_export_sinks(backend, exp, &sinks));
  auto stage_export = ExportStage::create(exp, *export_ring_, export_ready_, nullptr,
                                          nav_->handover(), backend.clock(), sinks);
  if (!stage_export.ok())
    return stage_export.error().with_context("export");
  export_ = std::move(*stage_export);
  if (!lockstep_)
    imu_reader_->set_export(export_ring_.get(), &export_ready_);
  report_.nav.present = true;
  report_.nav.lockstep = lockstep_;
  return Status::success();
}

// The export's devices in a simulated run: the record and NMEA UARTs and the
// CAN bus of the board description, each keeping what it is sent in a store
// sized here for the whole recording (so a sink write never allocates);
// write_export_files() puts it into files after the run.
Status Firmware::open_export_sinks(sim::SimBackend& backend, const ExportConfig& exp,
                                   ExportSinks* sinks) {
  constexpr std::size_t kMaxUartBytes = std::size_t{1} << 30;
  constexpr std::size_t kMaxCanFrames = std::size_t{1} << 24;
  const double span_s = static_cast<double>(report_.imu.end_ns - report_.imu.begin_ns) * 1e-9 + 1.0;
  const double odr_hz = replay::model_config_for(*imu_recording_).gyro_odr_hz;
  const auto at_rate = [span_s](double rate_hz) {
    return static_cast<std::size_t>(std::ceil(std::max(span_s, 0.0) * rate_hz * 1.02)) + 64;
  };
  const std::size_t record_bytes =
      std::min(at_rate(odr_hz) * nav_export::kRecordBytes, kMaxUartBytes);
  const std::size_t nmea_bytes = std::min(at_rate(exp.nmea_rate_hz) * 3 * 84, kMaxUartBytes);
  const std::size_t can_frames =
      std::min(at_rate(exp.can_rate_hz) * nav_export::kNavCanFrameCount, kMaxCanFrames);

  const auto open_uart =
      [&](const std::string& name, std::size_t capacity, std::shared_ptr<sim::SimUart>* device,
          std::unique_ptr<hal::Uart>* handle, ExportOutputReport* out) -> Status {
    auto added = backend.add_uart(name);
    if (!added.ok())
      return added.error().with_context("export");
    GICI_RETURN_IF_ERROR((*added)->reserve_transmit(capacity));
    auto opened = backend.open_uart(name);
    if (!opened.ok())
      return opened.error().with_context("export");
    *device = std::move(*added);
    *handle = std::move(*opened);
    out->device = hal::describe(**backend.board().find(name));
    out->capacity = capacity;
    return Status::success();
  };
  GICI_RETURN_IF_ERROR(open_uart(exp.record_sink, record_bytes, &record_device_, &record_uart_,
                                 &report_.nav.record_out));
  GICI_RETURN_IF_ERROR(
      open_uart(exp.nmea_sink, nmea_bytes, &nmea_device_, &nmea_uart_, &report_.nav.nmea_out));
  // Lockstep: the export of a sample runs at that sample's board time (the
  // simulated clock itself may already be further on, by how the threads
  // ran), so the bus stamps its frames from a clock the export steps to each
  // sample; the CAN log then repeats exactly. Real time: the board clock.
  if (lockstep_) {
    auto entry = backend.board().can(exp.can_sink);
    if (!entry.ok())
      return entry.error().with_context("export");
    export_clock_ = std::make_unique<sim::SimClock>(sim::ClockMode::kStepped, 0);
    can_device_ = std::make_shared<sim::SimCanBus>(exp.can_sink, *export_clock_);
  } else {
    auto bus = backend.add_can(exp.can_sink);
    if (!bus.ok())
      return bus.error().with_context("export");
    can_device_ = std::move(*bus);
  }
  GICI_RETURN_IF_ERROR(can_device_->capture(can_frames));
  can_bus_ = can_device_->open_endpoint();
  report_.nav.can_out.device = hal::describe(**backend.board().find(exp.can_sink));
  report_.nav.can_out.capacity = can_frames;
  *sinks = ExportSinks{record_uart_.get(), nmea_uart_.get(), can_bus_.get()};
  return Status::success();
}

bool Firmware::has_export_outputs() const noexcept {
  return export_ != nullptr && record_device_ && nmea_device_ && can_device_;
}

namespace {

Status write_whole_file(const std::string& path, std::string_view what,
                        std::span<const std::uint8_t> bytes) {
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (f == nullptr)
    return make_error(Errc::kIo, "{} {}: cannot open for writing: {}", what, path,
                      std::strerror(errno));
  const std::size_t n = bytes.empty() ? 0 : std::fwrite(bytes.data(), 1, bytes.size(), f);
  const bool flushed = std::fflush(f) == 0;
  const int err = errno;
  const bool closed = std::fclose(f) == 0;
  if (n != bytes.size() || !flushed || !closed)
    return make_error(Errc::kIo, "{} {}: write failed: {}", what, path, std::strerror(err));
  return Status::success();
}

// One frame as a candump log line: "(seconds.micro) can0 300#0102..."
void append_candump_line(std::string& out, std::string_view interface_name,
                         const hal::CanFrame& f) {
  const std::int64_t us = f.t_ns / 1000;
  fmt::format_to(std::back_inserter(out), "({}.{:06}) {} ", us / 1'000'000, us % 1'000'000,
                 interface_name);
  if (f.extended)
    fmt::format_to(std::back_inserter(out), "{:08X}#", f.id);
  else
    fmt::format_to(std::back_inserter(out), "{:03X}#", f.id);
  if (f.remote) {
    out += 'R';
  } else {
    for (std::size_t i = 0; i < f.dlc && i < f.data.size(); ++i)
      fmt::format_to(std::back_inserter(out), "{:02X}", f.data[i]);
  }
  out += '\n';
}

}  // namespace

Status Firmware::write_export_files(const ExportFiles& files) {
  if (files.record.empty() && files.nmea.empty() && files.can.empty())
    return Status::success();
  if (!has_export_outputs()) {
    return make_error(Errc::kUnsupported,
                      "--record/--nmea/--can: this run has no IMU-rate export (it needs the "
                      "simulated HAL and a replay folder with an IMU log)");
  }
  NavReport& n = report_.nav;
  if (!files.record.empty()) {
    const std::vector<std::uint8_t> bytes = record_device_->written();
    GICI_RETURN_IF_ERROR(write_whole_file(files.record, "--record", bytes));
    n.record_out.file = files.record;
    n.record_out.file_bytes = bytes.size();
    n.record_out.file_items = bytes.size() / nav_export::kRecordBytes;
  }
  if (!files.nmea.empty()) {
    const std::vector<std::uint8_t> bytes = nmea_device_->written();
    GICI_RETURN_IF_ERROR(write_whole_file(files.nmea, "--nmea", bytes));
    n.nmea_out.file = files.nmea;
    n.nmea_out.file_bytes = bytes.size();
    const std::string_view text(reinterpret_cast<const char*>(bytes.data()), bytes.size());
    std::uint64_t groups = 0;
    for (std::size_t at = text.find("HDT,"); at != std::string_view::npos;
         at = text.find("HDT,", at + 4))
      ++groups;
    n.nmea_out.file_items = groups;
  }
  if (!files.can.empty()) {
    const std::vector<hal::CanFrame> frames = can_device_->captured();
    auto entry = backend_->board().can(export_->config().can_sink);
    const std::string interface_name = entry.ok() ? (*entry)->interface_name : "can";
    std::string text;
    text.reserve(frames.size() * 40);
    for (const hal::CanFrame& f : frames)
      append_candump_line(text, interface_name, f);
    const auto* data = reinterpret_cast<const std::uint8_t*>(text.data());
    GICI_RETURN_IF_ERROR(write_whole_file(files.can, "--can", {data, text.size()}));
    n.can_out.file = files.can;
    n.can_out.file_bytes = text.size();
    n.can_out.file_items = frames.size();
  }
  return Status::success();
}

Status Firmware::open_linux() {
  auto board = board_for(config_);
  if (!board.ok())
    return board.error();
  auto backend = make_linux_backend(std::move(*board));
  if (!backend.ok())
    return backend.error();
  backend_ = std::move(*backend);
  return Status::success();
}

Status Firmware::open_receiver() {
  auto entry = backend_->board().find(config_.receiver.device);
  if (!entry.ok())
    return entry.error().with_context("receiver.device");
  report_.device = config_.receiver.device;
  report_.device_line = hal::describe(**entry);

  auto uart = backend_->open_uart(config_.receiver.device);
  if (!uart.ok())
    return uart.error();
  uart_ = std::move(*uart);
  hal::Uart* line = uart_.get();
  if (pacer_) {
    paced_uart_ = std::make_unique<PacedUart>(*uart_, *pacer_, backend_->clock(), rx_progress_ns_);
    line = paced_uart_.get();
  }
  // What the receiver UART's FIFO can still hold back after a read returns:
  // its trigger level plus its idle timeout, in character times (10 bits),
  // twice over. Chunks handed on later started no earlier than this before.
  rx_holdback_ns_ =
      2 * (static_cast<std::int64_t>(kReceiverFifoTriggerBytes) + kReceiverFifoIdleCharTimes) * 10 *
      1'000'000'000 / std::max<std::int64_t>(1, line->baud());
  ring_ = std::make_unique<drivers::uart_stream::ByteRing>(config_.rings.gnss_bytes);
  // An as-fast-as-possible replay waits for ring space (lossless, repeatable);
  // anything in real time drops and counts, as the line would not wait.
  const bool lossless = config_.hal == HalBackend::kSim && !config_.replay.speed_factor;
  reader_ = std::make_unique<drivers::uart_stream::UartStreamReader>(
      *line, *ring_, data_ready_, space_,
      lossless ? drivers::uart_stream::FullRingPolicy::kWait
               : drivers::uart_stream::FullRingPolicy::kDrop);
  stage_ = std::make_unique<GnssStreamStage>(report_.device, *ring_, data_ready_, space_);
  spp_ = std::make_unique<SppStage>(firmware_spp_config(), kEphemeridesPerSatellite,
                                    kSolutionHistory, kSppBudgetNs);
  router_ = std::make_unique<NavLogRouter>(*spp_, nav_.get(), *stage_);
  if (config_.logging.status_interval_s > 0.0) {
    status_line_ =
        std::make_unique<StatusLine>(config_.logging.status_interval_s, reference_.get());
    router_->set_status(status_line_.get());
  }
  decoder_ = std::make_unique<drivers::tersus::Oem4Decoder>(*router_);
  stage_->set_decoder(decoder_.get());
  return Status::success();
}

// Board time up to which every producer has handed on all it will: a
// max-speed replay processes inputs only up to here, in board-time order, so
// the result does not depend on how the threads ran (lockstep). Real time:
// no limit (whatever is in the rings, oldest first).
std::int64_t Firmware::merge_horizon() const noexcept {
  constexpr std::int64_t kOpen = std::numeric_limits<std::int64_t>::max();
  if (!lockstep_)
    return kOpen;
  std::int64_t h = kOpen;
  if (!producer_done_.load(std::memory_order_acquire))
    h = std::min(h, rx_progress_ns_.load(std::memory_order_acquire) - rx_holdback_ns_);
  if (imu_sink_ && !imu_done_.load(std::memory_order_acquire))
    h = std::min(h, imu_progress_ns_.load(std::memory_order_acquire));
  if (pps_ring_ && !pps_done_.load(std::memory_order_acquire))
    h = std::min(h, pps_progress_ns_.load(std::memory_order_acquire));
  return h;
}

// Takes inputs from the three rings in board-time order (ties: PPS edge,
// receiver bytes, IMU sample) up to `horizon`; returns how many.
std::size_t Firmware::process_merged(std::int64_t horizon) {
  constexpr std::int64_t kNone = std::numeric_limits<std::int64_t>::max();
  std::size_t n = 0;
  for (;;) {
    const hal::PpsEdge* edge = pps_ring_ ? pps_ring_->front() : nullptr;
    const drivers::uart_stream::ByteChunk* chunk = ring_->front();
    const ImuSample* sample = imu_sink_ ? imu_sink_->peek() : nullptr;
    const std::int64_t t_pps = edge ? edge->t_ns : kNone;
    const std::int64_t t_rx = chunk ? chunk->t_first_byte_ns : kNone;
    const std::int64_t t_imu = sample ? sample->t.ns() : kNone;
    const std::int64_t t = std::min({t_pps, t_rx, t_imu});
    if ((edge == nullptr && chunk == nullptr && sample == nullptr) || t > horizon)
      return n;
    if (edge != nullptr && t_pps == t) {
      if (nav_)
        nav_->on_pps_edge(*edge);
      pps_ring_->pop();
    } else if (chunk != nullptr && t_rx == t) {
      stage_->drain(1);
    } else {
      const ImuSample copy = *sample;
      imu_sink_->take();
      on_imu_sample(copy);
    }
    ++n;
  }
}

void Firmware::on_imu_sample(const ImuSample& sample) {
  if (!nav_)
    return;
  nav_->on_imu(sample);
  if (camera_imu_ring_)
    (void)camera_imu_ring_->try_push(sample);  // full: counted in its overflow
  if (!export_)
    return;
  const timing::GpsConversion gps = nav_->clock().to_gps(sample.t.ns());
  const bool timed = gps.quality == timing::ClockQuality::kLocked ||
                     gps.quality == timing::ClockQuality::kHoldover ||
                     gps.quality == timing::ClockQuality::kConverging;
  export_->set_gps_minus_board_ns(timed ? gps.gps.ns() - sample.t.ns() : ExportStage::kNoGpsTime);
  // Lockstep: the export runs here, in order, so its output repeats exactly.
  // Real time: the IMU thread feeds the export thread itself (set_export).
  if (lockstep_ && export_ring_->try_push(sample)) {
    if (export_clock_)
      (void)export_clock_->advance_to(sample.t.ns());  // (a sample out of order keeps the time)
    export_->drain();
  }
}

// Merges the rings (see merge_horizon), sleeping on data_ready while nothing
// can be taken; ends when every producer is done and its ring is empty (a
// stop request ends the producers first, so what they pushed before
// stopping is still counted).
void Firmware::estimator_loop() {
  constexpr std::int64_t kOpen = std::numeric_limits<std::int64_t>::max();
  for (;;) {
    const WakeSignal::Ticket ticket = data_ready_.prepare_wait();
    // Done flags before the rings: what a producer pushed before it said so is seen.
    const bool gnss_done = producer_done_.load(std::memory_order_acquire);
    const bool imu_finished = !imu_sink_ || imu_done_.load(std::memory_order_acquire);
    const bool pps_finished = !pps_ring_ || pps_done_.load(std::memory_order_acquire);
    const std::size_t n = process_merged(merge_horizon());
    if (n > 0) {
      data_ready_.cancel_wait();
      continue;
    }
    const bool empty = ring_->front() == nullptr && (!imu_sink_ || imu_ring_->front() == nullptr) &&
                       (!pps_ring_ || pps_ring_->front() == nullptr);
    if (gnss_done && imu_finished && pps_finished && empty) {
      data_ready_.cancel_wait();
      break;
    }
    data_ready_.wait(ticket);
  }
  process_merged(kOpen);
  stage_->finish();
  export_input_done_.store(true, std::memory_order_release);
  export_ready_.notify();
}

Status Firmware::run() {
  report_.memory_locked = apply_memory_lock(config_.realtime);
  GICI_LOG_INFO("gici-fw: hal {}, receiver '{}' ({}), replay speed {}", report_.hal, report_.device,
                report_.device_line, report_.speed);
  const auto wall_start = std::chrono::steady_clock::now();

  Status receiver_status;
  Status imu_status;
  std::thread estimator = start_thread(estimator_thread_, [this] { estimator_loop(); });
  std::thread imu_thread;
  if (imu_reader_) {
    imu_thread = start_thread(imu_thread_, [this, &imu_status] {
      while (!stop_requested_.load(std::memory_order_acquire) && !imu_reader_->past_end()) {
        const Status step = imu_reader_->step(kImuReadTimeoutNs);
        const std::int64_t progress = backend_->clock().now();
        imu_progress_ns_.store(progress, std::memory_order_release);
        imu_progress_.notify();
        if (lockstep_)
          wait_for_catch_up(progress);
        if (!step.ok()) {
          if (step.error().code() != Errc::kEndOfStream)
            imu_status = step;
          break;
        }
      }
      imu_done_.store(true, std::memory_order_release);
      imu_progress_.notify();
      data_ready_.notify();
      end_pps_when_inputs_end();
    });
  }
  if (camera_)
    camera_->start(camera_thread_, frontend_thread_);
  std::thread pps_thread;
  if (pps_) {
    pps_thread = start_thread(pps_thread_, [this] { pps_loop(); });
  }
  std::thread export_thread;
  if (export_ && !lockstep_) {
    export_thread = start_thread(export_thread_, [this] { export_->run(export_input_done_); });
  }
  std::thread receiver = start_thread(receiver_thread_, [this, &receiver_status] {
    // reader_->run(), publishing how far the line has been read after every read.
    while (!stop_requested_.load(std::memory_order_acquire)) {
      const Status step = reader_->step(kReadTimeoutNs);
      // (lockstep: the paced line publishes how far it has read, rx_progress_ns_)
      data_ready_.notify();
      caught_up_.notify();
      if (!step.ok()) {
        if (step.error().code() != Errc::kEndOfStream)
          receiver_status = step;
        break;
      }
    }
    producer_done_.store(true, std::memory_order_release);
    data_ready_.notify();
    caught_up_.notify();
    end_pps_when_inputs_end();
  });
  receiver.join();
  if (imu_thread.joinable())
    imu_thread.join();
  if (pps_thread.joinable())
    pps_thread.join();
  estimator.join();
  if (export_thread.joinable())
    export_thread.join();
  if (camera_)
    camera_->join();
  if (status_line_)
    status_line_->flush();  // the estimator thread has ended
  if (receiver_status.ok() && !imu_status.ok())
    receiver_status = imu_status;

  const double wall_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  if (stop_requested_.load(std::memory_order_acquire)) {
    report_.end_reason = stop_reason_;
  } else if (!receiver_status.ok()) {
    report_.end_reason = std::string(receiver_status.error().message());
    report_.failed = true;
  } else {
    report_.end_reason = config_.hal == HalBackend::kSim ? "end of replay" : "end of stream";
  }
  collect_report(wall_seconds);
  return receiver_status;
}

// Lockstep: the IMU thread's next FIFO wait would move the simulated clock on;
// it first lets the receiver and PPS threads read up to `progress`, so every
// byte and edge is taken at its own board time.
void Firmware::wait_for_catch_up(std::int64_t progress) {
  for (;;) {
    const WakeSignal::Ticket ticket = caught_up_.prepare_wait();
    const bool rx = producer_done_.load(std::memory_order_acquire) ||
                    rx_progress_ns_.load(std::memory_order_acquire) >= progress;
    const bool pps = !pps_ || pps_done_.load(std::memory_order_acquire) ||
                     pps_progress_ns_.load(std::memory_order_acquire) >= progress;
    const bool camera = !camera_ || camera_->reached(progress);
    if ((rx && pps && camera) || stop_requested_.load(std::memory_order_acquire)) {
      caught_up_.cancel_wait();
      return;
    }
    caught_up_.wait(ticket);
  }
}

// Nothing is left to time once the receiver and the IMU are done. A lockstep
// replay with an IMU ends the PPS input with the IMU: every edge up to the
// IMU's last read is in the ring by then (the IMU thread waited for the PPS
// to catch up), and an unpaced PPS wait would only jump the simulated clock
// on while the receiver's backlog is read, its edges overflowing the ring in
// a way that depends on thread timing. Nothing after the IMU log needs the
// edges: the GNSS/INS has no samples left to time.
void Firmware::end_pps_when_inputs_end() {
  if (!pps_)
    return;
  const bool imu_over = !imu_reader_ || imu_done_.load(std::memory_order_acquire);
  const bool receiver_over = producer_done_.load(std::memory_order_acquire);
  if (imu_over && (receiver_over || (lockstep_ && imu_reader_)))
    pps_->cancel();
}

// PPS edges into the PPS ring for the estimator thread, which owns the clock
// model. Ends at cancel() (the receiver's end, or a stop request).
void Firmware::pps_loop() {
  for (;;) {
    const Result<hal::PpsEdge> edge = pps_->wait_edge(kPpsWaitTimeoutNs);
    if (edge.ok()) {
      if (!pps_ring_->try_push(*edge))
        pps_ring_overflow_.fetch_add(1, std::memory_order_relaxed);
    } else if (edge.error().code() != Errc::kTimeout) {
      break;
    }
    // (lockstep: the paced input publishes how far it has waited, pps_progress_ns_)
    data_ready_.notify();
    caught_up_.notify();
  }
  pps_done_.store(true, std::memory_order_release);
  data_ready_.notify();
  caught_up_.notify();
}

void Firmware::request_stop(std::string_view reason) {
  const std::size_t n = std::min(reason.size(), sizeof(stop_reason_) - 1);
  std::memcpy(stop_reason_, reason.data(), n);
  stop_reason_[n] = '\0';
  stop_requested_.store(true, std::memory_order_release);
  if (reader_)
    reader_->stop();
  if (imu_reader_)
    imu_reader_->stop();
  imu_progress_.notify();
  if (stage_)
    stage_->stop();
  if (pps_)
    pps_->cancel();
  if (export_)
    export_->stop();
  if (camera_)
    camera_->stop();
  caught_up_.notify();
}

void Firmware::collect_report(double wall_seconds) {
  report_.uart = reader_->stats();
  report_.ring_capacity = ring_->capacity();
  report_.ring_pushed = ring_->pushed_count();
  report_.ring_overflow = ring_->overflow_count();
  report_.ring_high_water = ring_->high_water();
  report_.counts = stage_->counts();
  report_.framer = stage_->framer_stats();
  report_.decoder = decoder_->stats();
  report_.spp = spp_->counts();
  if (imu_reader_) {
    report_.imu.reader = imu_reader_->stats();
    report_.imu.sink = imu_sink_->counts();
    report_.imu.driver = imu_->counters();
    report_.imu.driver_state = std::string(bmi088::state_name(imu_->state()));
    report_.imu.ring_capacity = imu_ring_->capacity();
    report_.imu.ring_pushed = imu_ring_->pushed_count();
    report_.imu.ring_overflow = imu_ring_->overflow_count();
    report_.imu.ring_high_water = imu_ring_->high_water();
    report_.imu.realtime = imu_thread_.realtime_applied.load();
  }
  if (nav_) {
    NavReport& n = report_.nav;
    n.counts = nav_->counts();
    n.clock = nav_->clock().counters();
    n.clock_quality = std::string(timing::to_string(nav_->clock().quality()));
    n.clock_locked_since_ns = nav_->clock().locked_since_ns();
    n.lc = nav_->estimator().counters();
    n.lc_status = ins::to_string(nav_->estimator().status());
    n.pps_ring_overflow = pps_ring_overflow_.load();
    n.time_logs = router_->time_logs();
    n.has_last = !nav_->history().empty();
    if (n.has_last)
      n.last = nav_->history().back();
    if (export_) {
      n.exported = export_->counters();
      n.latency = export_->latency();
      n.export_ring_overflow = export_ring_->overflow_count();
    }
    n.pps_ring_capacity = pps_ring_->capacity();
    n.pps_ring_pushed = pps_ring_->pushed_count();
    n.pps_ring_high_water = pps_ring_->high_water();
    if (export_ring_) {
      n.export_ring_capacity = export_ring_->capacity();
      n.export_ring_pushed = export_ring_->pushed_count();
      n.export_ring_high_water = export_ring_->high_water();
    }
    if (record_device_)
      n.record_out.lost = record_device_->transmit_dropped();
    if (nmea_device_)
      n.nmea_out.lost = nmea_device_->transmit_dropped();
    if (can_device_)
      n.can_out.lost = can_device_->capture_dropped();
  }
  report_.thread_cpu.clear();
  for (const ThreadSetup* t :
       {&receiver_thread_, &estimator_thread_, &imu_thread_, &pps_thread_, &export_thread_}) {
    const std::int64_t cpu_ns = t->cpu_ns.load();
    if (cpu_ns >= 0)
      report_.thread_cpu.push_back({t->name, static_cast<double>(cpu_ns) * 1e-9,
                                    t->allocations.load(), t->allocated_bytes.load()});
  }
  if (camera_) {
    report_.camera = camera_->report();
    for (const ThreadSetup* t : {&camera_thread_, &frontend_thread_}) {
      const std::int64_t cpu_ns = t->cpu_ns.load();
      if (cpu_ns >= 0)
        report_.thread_cpu.push_back({t->name, static_cast<double>(cpu_ns) * 1e-9,
                                      t->allocations.load(), t->allocated_bytes.load()});
    }
  }
  report_.receiver_realtime = receiver_thread_.realtime_applied.load();
  report_.estimator_realtime = estimator_thread_.realtime_applied.load();
  report_.board_time_end_ns = backend_->clock().now();
  report_.wall_seconds = wall_seconds;
}

}  // namespace gici::fw
