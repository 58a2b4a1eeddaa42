// The camera thread and the camera end of its consumer (the estimator's
// frontend thread, issue 9).
//
//   camera thread:  CameraSource::next_frame() (sleeps until a frame is
//                   captured; V4L2 poll / SimCamera on the SimClock), the
//                   frame's stamp turned into its exposure-mid time,
//                   --try_push(CameraFrame)--> CameraRing (SPSC); after each
//                   frame the MT9V034 driver's health step (one register per
//                   verify period). Each conversion uses the driver's current
//                   timing: an exposure change made on the camera thread
//                   applies from the next frame read.
//   consumer:       CameraFrameSink::take() pops a descriptor, uses the pixels
//                   in place (zero copy), release() gives the buffer back.
//
// The descriptor is fixed-size: sequence, exposure-mid board time, the raw
// stamp and the hal::FrameView (pixels in the source's buffer, its index). The
// source's buffers travel with the descriptors: while a descriptor is in the
// ring or held by the consumer its buffer is lent out.
//
// Exposure-mid time (drivers/mt9v034 timing.hpp):
//   end-of-frame stamp:       t_mid = t - readout_ns - exposure_ns / 2
//   start-of-exposure stamp:  t_mid = t + exposure_ns / 2
//
// Drop rule when the consumer is late (newest frames are worth the most):
//  1. The consumer takes the newest frames: take() first releases the oldest
//     frames queued beyond max_backlog_frames back to the camera (counted
//     dropped_late), then returns the oldest remaining one. With backlog 1
//     the consumer always gets the newest frame.
//  2. When every buffer is lent out the capture itself drops frames (V4L2:
//     no queued buffer; SimCamera counts them); the reader sees the gap in
//     the source's sequence numbers and counts dropped_sensor. The reader
//     never spins: if next_frame() reports every buffer held, it sleeps on the
//     `released` signal until the consumer gives one back.
//  3. A full ring (only when the ring is smaller than the buffer pool): the
//     new frame is released back at once, counted dropped_ring_full.
//
// Nothing allocates per frame after construction (tested with the allocation
// counter); error paths build their message in the fixed Error buffer.
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>

#include "gici/core/result.hpp"
#include "gici/core/spsc_ring.hpp"
#include "gici/core/wake_signal.hpp"
#include "gici/hal/camera.hpp"
#include "gici/mt9v034/mt9v034.hpp"
#include "gici/mt9v034/timing.hpp"

namespace gici::fw {

struct CameraFrame {
  std::uint64_t sequence = 0;        // the source's frame counter
  std::int64_t exposure_mid_ns = 0;  // board time the estimator uses
  std::int64_t stamp_ns = 0;         // the capture's raw stamp (view.timestamp_kind)
  std::int64_t exposure_ns = 0;      // exposure used for the conversion
  bool exposure_exact = true;        // false with AEC on: exposure_ns is the configured one
  std::uint64_t dropped_before = 0;  // sensor drops seen just before this frame
  hal::FrameView view;               // pixels, size, buffer index
};

using CameraRing = SpscRing<CameraFrame>;

struct CameraReaderStats {
  std::uint64_t frames = 0;             // frames next_frame() returned
  std::uint64_t pushed = 0;             // into the ring
  std::uint64_t dropped_sensor = 0;     // gaps in the source's sequence
  std::uint64_t dropped_ring_full = 0;  // released at once: ring full
  std::uint64_t timeouts = 0;           // next_frame() timed out
  std::uint64_t starved = 0;            // every buffer held: waited for a release
  std::uint64_t source_errors = 0;      // other next_frame() errors
  std::uint64_t release_errors = 0;
  std::uint64_t sensor_errors = 0;  // failed recovery steps of the driver
};

class CameraReader {
 public:
  // `sensor` (may be null) is serviced after each frame and gives the
  // current timing; without it `timing` is used throughout.
  CameraReader(hal::CameraSource& camera, CameraRing& ring, WakeSignal& data_ready,
               WakeSignal& released, const mt9v034::FrameTiming& timing,
               mt9v034::Mt9v034* sensor = nullptr);

  // One frame (or one timeout). kEndOfStream after cancel() or at the end of a
  // finite source.
  Status step(std::int64_t timeout_ns);
  // Thread body: steps until stop() or the end of the stream.
  Status run(std::int64_t timeout_ns);
  // Ends run(): cancels the source's wait and wakes a wait for a buffer.
  void stop() noexcept;

  [[nodiscard]] CameraReaderStats stats() const noexcept;

 private:
  hal::CameraSource& camera_;
  CameraRing& ring_;
  WakeSignal& data_ready_;
  WakeSignal& released_;
  mt9v034::FrameTiming timing_;
  mt9v034::Mt9v034* sensor_;
  bool have_last_ = false;
  std::uint64_t last_sequence_ = 0;
  std::atomic<bool> stop_{false};
  std::atomic<std::uint64_t> frames_{0}, pushed_{0}, dropped_sensor_{0}, dropped_full_{0},
      timeouts_{0}, starved_{0}, source_errors_{0}, release_errors_{0}, sensor_errors_{0};
};

struct CameraSinkCounts {
  std::uint64_t taken = 0;
  std::uint64_t released = 0;
  std::uint64_t dropped_late = 0;  // released unseen by rule 1
  std::uint64_t release_errors = 0;
  std::int64_t first_mid_ns = -1;
  std::int64_t last_mid_ns = -1;
  std::uint64_t non_increasing = 0;  // exposure-mid not after the previous taken frame
  std::uint64_t sequence_gaps = 0;   // frames missing between consecutive taken frames
};

class CameraFrameSink {
 public:
  CameraFrameSink(CameraRing& ring, hal::CameraSource& camera, WakeSignal& released,
                  std::size_t max_backlog_frames);

  // Applies the drop rule, then moves the oldest remaining frame into `out`;
  // false when the ring is empty. The caller releases `out` when done.
  [[nodiscard]] bool take(CameraFrame& out) noexcept;
  // Gives the frame's buffer back to the camera and wakes the reader.
  Status release(const CameraFrame& frame) noexcept;
  // Takes and releases every frame now queued (a consumer that only counts);
  // returns how many were taken.
  std::size_t drain() noexcept;

  [[nodiscard]] const CameraSinkCounts& counts() const noexcept { return counts_; }

 private:
  CameraRing& ring_;
  hal::CameraSource& camera_;
  WakeSignal& released_;
  const std::size_t max_backlog_;
  bool have_last_ = false;
  std::uint64_t last_sequence_ = 0;
  CameraSinkCounts counts_;
};

}  // namespace gici::fw
