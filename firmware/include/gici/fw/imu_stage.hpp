// The IMU thread and the IMU end of the estimator thread.
//
//   IMU thread:       Bmi088::read() (sleeps on the gyro FIFO watermark edge,
//                     reads both FIFOs) --try_push(ImuSample)--> ImuRing (SPSC)
//   estimator thread: ImuSampleSink::drain() pops and counts.
//
// One ring IMU -> estimator; in real time a second one IMU -> export
// (set_export), which the IMU thread never waits for. A lockstep replay
// hands the export its samples from the estimator thread instead.
//
// Clipped samples (an axis at the sensor's full-scale code): the clipped
// die's three values are replaced by those of the last sample in which that
// die was not clipped (a zero-order hold across the clipping), the flags are
// kept and the samples counted; the estimator and the export see the same
// bridged sample.
//
// Full ring: real time drops the newest sample and counts it (the FIFO does
// not wait); an as-fast-as-possible replay waits for space (lossless,
// repeatable). Nothing allocates after construction.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <limits>

#include "gici/bmi088/bmi088.hpp"
#include "gici/core/imu.hpp"
#include "gici/core/result.hpp"
#include "gici/core/spsc_ring.hpp"
#include "gici/core/wake_signal.hpp"
#include "gici/hal/clock.hpp"

namespace gici::fw {

using ImuRing = SpscRing<ImuSample>;

enum class ImuFullRingPolicy : std::uint8_t { kDrop, kWait };

struct ImuReaderStats {
  std::uint64_t reads = 0;         // read() calls
  std::uint64_t empty_reads = 0;   // read() calls that gave no sample (faults, recovery)
  std::uint64_t samples = 0;       // samples the driver delivered
  std::uint64_t pushed = 0;        // into the ring
  std::uint64_t dropped_full = 0;  // lost to a full ring
  std::uint64_t waits_for_space = 0;
  std::uint64_t outside_window = 0;  // before the recording's first / after its last sample
  std::uint64_t held_steps = 0;      // steps without a driver read (set_hold)
  // Samples with a clipped die (ImuSample::accel_clipped / gyro_clipped), and
  // of those, the ones whose clipped die was bridged with the last unclipped
  // sample's values (none before the first unclipped one).
  std::uint64_t clipped = 0;
  std::uint64_t clipped_bridged = 0;
};

class ImuReader {
 public:
  // Samples stamped outside [begin_ns, end_ns] are not pushed (a replay's
  // recording window); run() returns once a sample past end_ns was read.
  ImuReader(bmi088::Bmi088& imu, ImuRing& ring, WakeSignal& data_ready, WakeSignal& space,
            ImuFullRingPolicy policy,
            std::int64_t begin_ns = std::numeric_limits<std::int64_t>::min(),
            std::int64_t end_ns = std::numeric_limits<std::int64_t>::max());

  // One driver read and its pushes. kEndOfStream when the clock or the
  // interrupt line was shut down.
  Status step(std::int64_t timeout_ns);
  // Thread body: steps until stop(), the end of the window or the end of the
  // stream. Bring-up errors during recovery are counted by the driver and
  // retried; only kEndOfStream ends the loop early.
  Status run(std::int64_t timeout_ns);
  void stop() noexcept;
  [[nodiscard]] bool past_end() const noexcept { return past_end_.load(); }
  // Before the run: every sample pushed goes into `ring` too (the IMU-rate
  // export, fed straight from this thread so that a solve on the estimator
  // thread does not delay it), and `ready` is notified.
  void set_export(ImuRing* ring, WakeSignal* ready) noexcept {
    export_ring_ = ring;
    export_ready_ = ready;
  }

  // Before the run: the IMU's mounting, body = C sensor (row-major 3x3), so
  // that every sample pushed is in the vehicle's body frame (forward-right-
  // down); the identity (the default) leaves the samples as the driver gives
  // them.
  void set_mounting(const std::array<double, 9>& c_body_sensor) noexcept;

  // Before the run (fault injection in a replay: the IMU thread starved):
  // while `clock` is in [begin_ns, end_ns) a step reads nothing from the
  // driver and sleeps on `clock` for at most step_ns instead, so the
  // sensor's FIFOs fill and overflow as they would on the board.
  void set_hold(hal::Clock& clock, std::int64_t begin_ns, std::int64_t end_ns,
                std::int64_t step_ns) noexcept;

  // Any thread (relaxed counters).
  [[nodiscard]] ImuReaderStats stats() const noexcept;

 private:
  bool wait_for_space() noexcept;

  bmi088::Bmi088& imu_;
  ImuRing& ring_;
  WakeSignal& data_ready_;
  WakeSignal& space_;
  ImuFullRingPolicy policy_;
  std::int64_t begin_ns_;
  std::int64_t end_ns_;
  ImuRing* export_ring_ = nullptr;
  WakeSignal* export_ready_ = nullptr;
  bool rotate_ = false;
  std::array<double, 9> c_body_sensor_{1, 0, 0, 0, 1, 0, 0, 0, 1};
  bool bridge(ImuSample* s) noexcept;

  std::array<double, 3> last_accel_m_s2_{};
  std::array<double, 3> last_gyro_rad_s_{};
  bool have_accel_ = false;
  bool have_gyro_ = false;
  hal::Clock* hold_clock_ = nullptr;
  std::int64_t hold_begin_ns_ = 0;
  std::int64_t hold_end_ns_ = 0;
  std::int64_t hold_step_ns_ = 0;
  std::array<ImuSample, bmi088::Bmi088::kMaxSamplesPerRead> batch_{};
  std::atomic<bool> stop_{false};
  std::atomic<bool> past_end_{false};
  std::atomic<std::uint64_t> reads_{0}, empty_reads_{0}, samples_{0}, pushed_{0}, dropped_{0},
      waits_{0}, outside_{0}, held_{0}, clipped_{0}, bridged_{0};
};

// What the estimator thread received from the IMU: counts, times and sums
// (a function of the samples only, so equal between runs of one replay).
struct ImuSinkCounts {
  std::uint64_t samples = 0;
  std::int64_t first_t_ns = -1;
  std::int64_t last_t_ns = -1;
  std::int64_t max_gap_ns = 0;  // largest step between consecutive stamps
  std::uint64_t non_increasing = 0;
  std::array<double, 3> accel_sum{};
  std::array<double, 3> gyro_sum{};
};

class ImuSampleSink {
 public:
  ImuSampleSink(ImuRing& ring, WakeSignal& space) : ring_(ring), space_(space) {}
  // Pops every sample now in the ring; returns how many.
  std::size_t drain() noexcept;
  // The next sample (nullptr: none); take() counts it and pops it.
  [[nodiscard]] const ImuSample* peek() noexcept { return ring_.front(); }
  void take() noexcept;
  [[nodiscard]] const ImuSinkCounts& counts() const noexcept { return counts_; }

 private:
  ImuRing& ring_;
  WakeSignal& space_;
  ImuSinkCounts counts_;
};

}  // namespace gici::fw
