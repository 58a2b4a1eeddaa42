// The decoder end of the receiver ring: pops time-tagged byte chunks, frames
// them (OEM4), keeps the counts the firmware reports and hands every
// CRC-valid frame to the message decoder attached with set_decoder() (the
// firmware attaches the OEM4 decoder feeding the SPP stage).
//
// Everything is sized at construction; drain() and the sink callbacks never
// allocate.
#pragma once

#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "gici/core/logging.hpp"
#include "gici/core/wake_signal.hpp"
#include "gici/drivers/tersus/oem4_framer.hpp"
#include "gici/drivers/uart_stream/uart_stream_reader.hpp"

namespace gici::fw {

struct GnssStreamCounts {
  static constexpr std::size_t kTrackedIds = 4096;  // ids >= this are counted as "other"
  std::array<std::uint64_t, kTrackedIds> frames_by_id{};
  std::uint64_t frames_other_id = 0;
  std::uint64_t chunks = 0;
  std::uint64_t bytes = 0;
  std::int64_t first_chunk_t_ns = -1;
  std::int64_t last_chunk_t_ns = -1;
  // Earliest and latest GPS time (week * 604800000 + ms) in the headers of
  // frames with a known time; -1 when none had one.
  std::int64_t min_gps_ms = -1;
  std::int64_t max_gps_ms = -1;
  drivers::tersus::DropEvent first_drop{};  // the first drop seen (when any)
  bool any_drop = false;
};

class GnssStreamStage final : public drivers::tersus::Oem4Sink {
 public:
  // `source_name` (the board device, e.g. "gnss_uart") prefixes every message;
  // it must outlive the stage.
  GnssStreamStage(std::string_view source_name, drivers::uart_stream::ByteRing& ring,
                  WakeSignal& data_ready, WakeSignal& space);

  // Processes every chunk now in the ring; returns how many.
  std::size_t drain();
  // At most max_chunks of them (the estimator thread's time-ordered merge).
  std::size_t drain(std::size_t max_chunks);
  // Board time of the first byte of the chunk being (or last) processed: the
  // arrival time of a frame handed on from it (-1 before the first chunk).
  [[nodiscard]] std::int64_t current_chunk_t_ns() const noexcept { return current_chunk_t_ns_; }

  // Decoder thread body: drains, sleeps on data_ready while the ring is empty,
  // and returns once `producer_done` is set and the ring is empty, or after
  // stop(). Then finishes the framer (a cut final frame is reported).
  void run(const std::atomic<bool>& producer_done);

  void stop() noexcept;
  [[nodiscard]] bool stop_requested() const noexcept { return stop_.load(); }

  // Frames go on to `decoder` (nullptr: none); set before the run.
  void set_decoder(drivers::tersus::Oem4Sink* decoder) noexcept { decoder_ = decoder; }

  // Valid after run() returned (or from the thread that calls drain()).
  [[nodiscard]] const GnssStreamCounts& counts() const noexcept { return counts_; }
  [[nodiscard]] const drivers::tersus::FramerStats& framer_stats() const noexcept {
    return framer_.stats();
  }
  void finish() { framer_.finish(*this); }

  void on_frame(const drivers::tersus::Oem4Frame& frame) override;
  void on_drop(const drivers::tersus::DropEvent& event) override;

 private:
  std::string_view source_name_;
  drivers::uart_stream::ByteRing& ring_;
  WakeSignal& data_ready_;
  WakeSignal& space_;
  drivers::tersus::Oem4Framer framer_;
  drivers::tersus::Oem4Sink* decoder_ = nullptr;
  GnssStreamCounts counts_;
  std::int64_t current_chunk_t_ns_ = -1;
  std::atomic<bool> stop_{false};
  log::RateLimitedLog drop_log_{1'000'000'000};
};

}  // namespace gici::fw
