#include "gici/fw/gnss_stream_stage.hpp"

#include <limits>
#include <span>

#include "gici/core/logging.hpp"

namespace gici::fw {
namespace {
constexpr std::int64_t kMsPerWeek = 604'800'000;
constexpr std::uint8_t kTimeStatusUnknown = 20;
}  // namespace

GnssStreamStage::GnssStreamStage(std::string_view source_name, drivers::uart_stream::ByteRing& ring,
                                 WakeSignal& data_ready, WakeSignal& space)
    : source_name_(source_name), ring_(ring), data_ready_(data_ready), space_(space) {}

std::size_t GnssStreamStage::drain() {
  return drain(std::numeric_limits<std::size_t>::max());
}

std::size_t GnssStreamStage::drain(std::size_t max_chunks) {
  std::size_t processed = 0;
  while (processed < max_chunks) {
    drivers::uart_stream::ByteChunk* chunk = ring_.front();
    if (chunk == nullptr)
      break;
    current_chunk_t_ns_ = chunk->t_first_byte_ns;
    if (counts_.first_chunk_t_ns < 0)
      counts_.first_chunk_t_ns = chunk->t_first_byte_ns;
    counts_.last_chunk_t_ns = chunk->t_first_byte_ns;
    ++counts_.chunks;
    counts_.bytes += chunk->size;
    framer_.feed(std::span<const std::uint8_t>(chunk->bytes, chunk->size), *this);
    ring_.pop();
    space_.notify();
    ++processed;
  }
  return processed;
}

void GnssStreamStage::run(const std::atomic<bool>& producer_done) {
  for (;;) {
    const WakeSignal::Ticket ticket = data_ready_.prepare_wait();
    if (drain() > 0) {
      data_ready_.cancel_wait();
      continue;
    }
    if (stop_.load(std::memory_order_acquire) ||
        (producer_done.load(std::memory_order_acquire) && ring_.front() == nullptr)) {
      data_ready_.cancel_wait();
      break;
    }
    data_ready_.wait(ticket);
  }
  drain();
  finish();
}

void GnssStreamStage::stop() noexcept {
  stop_.store(true, std::memory_order_release);
  data_ready_.notify();
}

void GnssStreamStage::on_frame(const drivers::tersus::Oem4Frame& frame) {
  const auto& h = frame.header;
  if (h.message_id < GnssStreamCounts::kTrackedIds) {
    ++counts_.frames_by_id[h.message_id];
  } else {
    ++counts_.frames_other_id;
  }
  if (h.time_status != kTimeStatusUnknown && h.week != 0) {
    const std::int64_t gps_ms = std::int64_t{h.week} * kMsPerWeek + h.gps_ms;
    if (counts_.min_gps_ms < 0 || gps_ms < counts_.min_gps_ms)
      counts_.min_gps_ms = gps_ms;
    if (gps_ms > counts_.max_gps_ms)
      counts_.max_gps_ms = gps_ms;
  }
  if (decoder_ != nullptr)
    decoder_->on_frame(frame);
}

// Bad input is counted by the framer (per reason) and logged here, at most
// once per second of board time with a count of the ones held back.
void GnssStreamStage::on_drop(const drivers::tersus::DropEvent& event) {
  if (!counts_.any_drop) {
    counts_.any_drop = true;
    counts_.first_drop = event;
  }
  const Error described = drivers::tersus::describe(event, source_name_);
  GICI_LOG_RATE_LIMITED(drop_log_, counts_.last_chunk_t_ns, log::Level::kWarn, "{}",
                        described.message());
}

}  // namespace gici::fw
