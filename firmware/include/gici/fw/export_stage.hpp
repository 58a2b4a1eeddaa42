// The IMU-rate export: the firmware's export thread.
//
//   IMU reader --try_push(ImuSample)--> SpscRing<ImuSample> --pop--> ExportStage
//   estimator  --publish(LcSnapshot)--> LatestValue<LcSnapshot> --try_read--^
//
// For every IMU sample the stage reads the estimator's newest snapshot (a
// sequence lock: the estimator never waits for the export, and no lock is
// held across a solve), propagates it to the sample (ins::Propagator), and
// writes
//   - the binary navigation record (nav_record.hpp) to the record UART,
//   - GGA, RMC and HDT (nav_nmea.hpp) at nmea_rate_hz to the NMEA UART,
//   - the six CAN frames (nav_can.hpp, docs/gici_nav.dbc) at can_rate_hz.
// A sink that is absent (nullptr) is skipped; a sink error is counted and the
// next sample goes on. The latency of each sample, from its data-ready time
// (ImuSample::t) to the moment its last output was written, on the board
// clock, goes into a fixed histogram.
//
// GPS time: the board-to-GPS offset comes from the clock model
// (set_gps_minus_board_ns, any thread); without it the record says "no GPS
// time" and NMEA is not written (NMEA carries UTC).
//
// Everything is allocated at create(); drain() allocates nothing.
#pragma once

#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <memory>
#include <string>

#include "gici/core/imu.hpp"
#include "gici/core/latest_value.hpp"
#include "gici/core/result.hpp"
#include "gici/core/spsc_ring.hpp"
#include "gici/core/wake_signal.hpp"
#include "gici/estimator/ins/loose_coupling.hpp"
#include "gici/estimator/ins/propagator.hpp"
#include "gici/hal/can.hpp"
#include "gici/hal/clock.hpp"
#include "gici/hal/uart.hpp"
#include "gici/nav_export/nav_can.hpp"
#include "gici/nav_export/nav_nmea.hpp"
#include "gici/nav_export/nav_record.hpp"

namespace gici::fw {

struct ExportConfig {
  ins::PropagatorConfig propagator;  // history of samples replayed after a snapshot
  int max_torn_retries = 8;          // per snapshot read
  double stale_snapshot_s = 1.0;     // samples whose base is older are counted as stale
  bool records = true;               // the binary record for every sample
  double nmea_rate_hz = 10.0;        // 0: no NMEA
  double can_rate_hz = 50.0;         // 0: no CAN
  nav_export::CanLayout can;         // ids base .. base + 5 (0x300)
  nav_export::NmeaExportOptions nmea;
  // From the IMU to the output point, body frame (m): the record, NMEA and
  // CAN give the position and velocity of that point.
  std::array<double, 3> output_lever_arm_body_m{};
  // Board device names the firmware opens for the sinks.
  std::string record_sink = "export_uart";
  std::string nmea_sink = "nmea_uart";
  std::string can_sink = "can";
};

struct ExportSinks {
  hal::Uart* record = nullptr;
  hal::Uart* nmea = nullptr;
  hal::CanBus* can = nullptr;
};

// Latency bins: [0, 1) us, then [2^(k-1), 2^k) us for k = 1 .. kBins - 2,
// and the last bin for everything from 2^(kBins-2) us (about 1 s) on.
class LatencyHistogram {
 public:
  static constexpr std::size_t kBins = 22;
  void add(std::int64_t latency_ns) noexcept;
  [[nodiscard]] std::uint64_t count() const noexcept { return count_; }
  [[nodiscard]] std::int64_t max_ns() const noexcept { return max_ns_; }
  [[nodiscard]] double mean_ns() const noexcept {
    return count_ == 0 ? 0.0 : static_cast<double>(sum_ns_) / static_cast<double>(count_);
  }
  [[nodiscard]] const std::array<std::uint64_t, kBins>& bins() const noexcept { return bins_; }
  // Upper edge (us) of the bin holding the q-quantile, 0 <= q <= 1; 0 when empty.
  [[nodiscard]] double quantile_upper_us(double q) const noexcept;
  static double bin_upper_us(std::size_t bin) noexcept;

 private:
  std::array<std::uint64_t, kBins> bins_{};
  std::uint64_t count_ = 0;
  std::int64_t sum_ns_ = 0;
  std::int64_t max_ns_ = 0;
};

struct ExportCounters {
  std::uint64_t samples = 0;             // popped from the ring
  std::uint64_t samples_refused = 0;     // the propagator refused (order, not finite)
  std::uint64_t no_state = 0;            // no propagated state yet (estimator not navigating)
  std::uint64_t records = 0;             // binary records written
  std::uint64_t nmea_batches = 0;        // GGA+RMC+HDT groups written
  std::uint64_t nmea_skipped = 0;        // due but not written: no GPS time or encoder error
  std::uint64_t can_frames = 0;          // frames sent
  std::uint64_t snapshots_read = 0;      // new snapshots read from the hand-over
  std::uint64_t snapshots_refused = 0;   // by the propagator (older than its history or base)
  std::uint64_t torn_read_failures = 0;  // reads that stayed torn after the retries
  std::uint64_t stale_samples = 0;       // base older than stale_snapshot_s
  std::int64_t max_snapshot_age_ns = 0;
  std::uint64_t encode_errors = 0;
  std::uint64_t record_sink_errors = 0;
  std::uint64_t nmea_sink_errors = 0;
  std::uint64_t can_sink_errors = 0;
};

class ExportStage {
 public:
  // `space` (may be null) is notified after samples are popped, for a
  // producer that waits for room (lossless replay).
  static Result<std::unique_ptr<ExportStage>> create(const ExportConfig& config,
                                                     SpscRing<ImuSample>& ring,
                                                     WakeSignal& data_ready, WakeSignal* space,
                                                     const LatestValue<ins::LcSnapshot>& handover,
                                                     const hal::Clock& clock, ExportSinks sinks);
  ExportStage(const ExportStage&) = delete;
  ExportStage& operator=(const ExportStage&) = delete;

  // Processes every sample now in the ring; returns how many.
  std::size_t drain() noexcept;
  // Export thread body: drains, sleeps on data_ready while the ring is
  // empty; returns once `producer_done` is set and the ring is empty, or
  // after stop().
  void run(const std::atomic<bool>& producer_done);
  void stop() noexcept;

  // GPS time = board time + offset (ns); kNoGpsTime: unknown. Any thread.
  static constexpr std::int64_t kNoGpsTime = std::numeric_limits<std::int64_t>::min();
  void set_gps_minus_board_ns(std::int64_t offset_ns) noexcept {
    gps_minus_board_ns_.store(offset_ns, std::memory_order_relaxed);
  }

  // Valid after run() returned, or from the thread that calls drain().
  [[nodiscard]] const ExportCounters& counters() const noexcept { return counters_; }
  [[nodiscard]] const LatencyHistogram& latency() const noexcept { return latency_; }
  [[nodiscard]] const ins::Propagator& propagator() const noexcept { return propagator_; }
  [[nodiscard]] const ExportConfig& config() const noexcept { return config_; }
  // The state of the last exported sample.
  [[nodiscard]] const nav_export::NavExportState& last_state() const noexcept { return last_; }

 private:
  ExportStage(const ExportConfig& config, SpscRing<ImuSample>& ring, WakeSignal& data_ready,
              WakeSignal* space, const LatestValue<ins::LcSnapshot>& handover,
              const hal::Clock& clock, ExportSinks sinks, ins::Propagator propagator);
  void process(const ImuSample& sample) noexcept;
  void read_snapshot() noexcept;
  void write_outputs(const ins::PropagatedState& p, const ImuSample& sample) noexcept;
  [[nodiscard]] static bool due(std::int64_t t_ns, std::int64_t period_ns,
                                std::int64_t* next_ns) noexcept;

  ExportConfig config_;
  SpscRing<ImuSample>& ring_;
  WakeSignal& data_ready_;
  WakeSignal* space_;
  const LatestValue<ins::LcSnapshot>& handover_;
  const hal::Clock& clock_;
  ExportSinks sinks_;
  ins::Propagator propagator_;
  std::atomic<std::int64_t> gps_minus_board_ns_{kNoGpsTime};
  std::atomic<bool> stop_{false};
  std::uint64_t handover_version_ = 0;
  std::int64_t nmea_period_ns_ = 0;  // 0: off
  std::int64_t can_period_ns_ = 0;
  std::int64_t next_nmea_ns_ = std::numeric_limits<std::int64_t>::min();
  std::int64_t next_can_ns_ = std::numeric_limits<std::int64_t>::min();
  std::uint32_t sequence_ = 0;
  nav_export::NavExportState last_;
  std::array<std::uint8_t, nav_export::kRecordBytes> record_buf_{};
  std::array<char, 3 * 84> nmea_buf_{};
  std::array<hal::CanFrame, nav_export::kNavCanFrameCount> can_buf_{};
  ExportCounters counters_;
  LatencyHistogram latency_;
};

}  // namespace gici::fw
