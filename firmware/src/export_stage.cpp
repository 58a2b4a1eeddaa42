#include "gici/fw/export_stage.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <span>

#include "gici/estimator/ins/earth.hpp"

namespace gici::fw {
namespace {

nav_export::NavStatus to_nav_status(ins::LcStatus s) noexcept {
  return static_cast<nav_export::NavStatus>(static_cast<std::uint8_t>(s));
}
static_assert(static_cast<int>(ins::LcStatus::kDeadReckoning) ==
              static_cast<int>(nav_export::NavStatus::kDeadReckoning));

std::int64_t period_ns(double rate_hz) noexcept {
  return rate_hz > 0.0 ? static_cast<std::int64_t>(std::llround(1e9 / rate_hz)) : 0;
}

}  // namespace

// --- Latency histogram ------------------------------------------------------------
void LatencyHistogram::add(std::int64_t latency_ns) noexcept {
  const std::int64_t ns = std::max<std::int64_t>(latency_ns, 0);
  const auto us = static_cast<std::uint64_t>(ns / 1000);
  std::size_t bin = us == 0 ? 0 : static_cast<std::size_t>(std::bit_width(us));
  bin = std::min(bin, kBins - 1);
  ++bins_[bin];
  ++count_;
  sum_ns_ += ns;
  max_ns_ = std::max(max_ns_, ns);
}

double LatencyHistogram::bin_upper_us(std::size_t bin) noexcept {
  if (bin >= kBins - 1)
    return std::numeric_limits<double>::infinity();
  return std::ldexp(1.0, static_cast<int>(bin));
}

double LatencyHistogram::quantile_upper_us(double q) const noexcept {
  if (count_ == 0)
    return 0.0;
  const auto want =
      static_cast<std::uint64_t>(std::ceil(std::clamp(q, 0.0, 1.0) * static_cast<double>(count_)));
  std::uint64_t seen = 0;
  for (std::size_t b = 0; b < kBins; ++b) {
    seen += bins_[b];
    if (seen >= std::max<std::uint64_t>(want, 1))
      return bin_upper_us(b);
  }
  return bin_upper_us(kBins - 1);
}

// --- Stage --------------------------------------------------------------------------
Result<std::unique_ptr<ExportStage>> ExportStage::create(
    const ExportConfig& config, SpscRing<ImuSample>& ring, WakeSignal& data_ready,
    WakeSignal* space, const LatestValue<ins::LcSnapshot>& handover, const hal::Clock& clock,
    ExportSinks sinks) {
  if (!(config.nmea_rate_hz >= 0.0) || config.nmea_rate_hz > 1000.0 ||
      !(config.can_rate_hz >= 0.0) || config.can_rate_hz > 1000.0)
    return make_error(Errc::kInvalidArgument,
                      "export: nmea_rate_hz {} / can_rate_hz {} (0 .. 1000)", config.nmea_rate_hz,
                      config.can_rate_hz);
  if (config.max_torn_retries < 0 || config.max_torn_retries > 1000)
    return make_error(Errc::kInvalidArgument, "export: max_torn_retries {} (0 .. 1000)",
                      config.max_torn_retries);
  const std::uint32_t id_max =
      config.can.extended ? hal::kCanExtendedIdMax : hal::kCanStandardIdMax;
  if (config.can.id_base > id_max - (nav_export::kNavCanFrameCount - 1))
    return make_error(Errc::kInvalidArgument,
                      "export: CAN id base 0x{:x} leaves no room for {} ids", config.can.id_base,
                      nav_export::kNavCanFrameCount);
  auto propagator = ins::Propagator::create(config.propagator);
  if (!propagator)
    return propagator.error();
  return std::unique_ptr<ExportStage>(new ExportStage(config, ring, data_ready, space, handover,
                                                      clock, sinks, std::move(*propagator)));
}

ExportStage::ExportStage(const ExportConfig& config, SpscRing<ImuSample>& ring,
                         WakeSignal& data_ready, WakeSignal* space,
                         const LatestValue<ins::LcSnapshot>& handover, const hal::Clock& clock,
                         ExportSinks sinks, ins::Propagator propagator)
    : config_(config),
      ring_(ring),
      data_ready_(data_ready),
      space_(space),
      handover_(handover),
      clock_(clock),
      sinks_(sinks),
      propagator_(std::move(propagator)),
      nmea_period_ns_(period_ns(config.nmea_rate_hz)),
      can_period_ns_(period_ns(config.can_rate_hz)) {}

std::size_t ExportStage::drain() noexcept {
  std::size_t n = 0;
  while (ImuSample* s = ring_.front()) {
    const ImuSample sample = *s;
    ring_.pop();
    ++n;
    process(sample);
  }
  if (n > 0 && space_ != nullptr)
    space_->notify();
  return n;
}

void ExportStage::run(const std::atomic<bool>& producer_done) {
  while (!stop_.load(std::memory_order_acquire)) {
    const WakeSignal::Ticket ticket = data_ready_.prepare_wait();
    if (drain() > 0) {
      data_ready_.cancel_wait();
      continue;
    }
    if (producer_done.load(std::memory_order_acquire)) {
      data_ready_.cancel_wait();
      drain();
      return;
    }
    if (stop_.load(std::memory_order_acquire)) {
      data_ready_.cancel_wait();
      return;
    }
    data_ready_.wait(ticket);
  }
}

void ExportStage::stop() noexcept {
  stop_.store(true, std::memory_order_release);
  data_ready_.notify();
}

void ExportStage::read_snapshot() noexcept {
  const std::uint64_t version = handover_.versions();
  if (version == handover_version_)
    return;
  ins::LcSnapshot snap;
  if (!handover_.try_read(&snap, config_.max_torn_retries)) {
    ++counters_.torn_read_failures;  // the base stays; the next sample tries again
    return;
  }
  handover_version_ = version;
  ++counters_.snapshots_read;
  if (!propagator_.set_snapshot(snap).ok())
    ++counters_.snapshots_refused;
}

void ExportStage::process(const ImuSample& sample) noexcept {
  ++counters_.samples;
  if (!propagator_.add_sample(sample).ok()) {
    ++counters_.samples_refused;
    return;
  }
  read_snapshot();
  ins::PropagatedState p;
  if (!propagator_.current(&p) || p.t.ns() != sample.t.ns()) {
    ++counters_.no_state;
    return;
  }
  write_outputs(p, sample);
  latency_.add(clock_.now() - sample.t.ns());
}

bool ExportStage::due(std::int64_t t_ns, std::int64_t period, std::int64_t* next_ns) noexcept {
  if (period <= 0)
    return false;
  if (*next_ns == std::numeric_limits<std::int64_t>::min()) {
    // The first output at the first multiple of the period at or after t.
    *next_ns = (t_ns / period + (t_ns % period > 0 ? 1 : 0)) * period;
  }
  if (t_ns < *next_ns)
    return false;
  *next_ns += period;
  if (*next_ns <= t_ns)  // fell behind (a gap): the next multiple after t
    *next_ns = (t_ns / period + 1) * period;
  return true;
}

void ExportStage::write_outputs(const ins::PropagatedState& p, const ImuSample& sample) noexcept {
  nav_export::NavExportState& s = last_;
  s = nav_export::NavExportState{};
  s.sequence = sequence_++;
  s.board_time_ns = sample.t.ns();
  const std::int64_t offset = gps_minus_board_ns_.load(std::memory_order_relaxed);
  s.gps_time_valid = offset != kNoGpsTime;
  if (s.gps_time_valid)
    s.gps_time = GpsTime::from_ns(sample.t.ns() + offset);
  s.status = to_nav_status(p.status);
  const Eigen::Vector3d lever(config_.output_lever_arm_body_m[0],
                              config_.output_lever_arm_body_m[1],
                              config_.output_lever_arm_body_m[2]);
  const Eigen::Vector3d p_out = p.state.p_m + p.state.r_eb * lever;
  // The output point moves with the IMU plus the body's rotation (against
  // the earth) times the lever arm: v + R (w_eb x l), w_eb from this
  // sample's rate minus the gyro bias and the earth rate.
  const Eigen::Vector3d gyro(sample.gyro_rad_s[0], sample.gyro_rad_s[1], sample.gyro_rad_s[2]);
  const Eigen::Vector3d w_eb =
      gyro - p.bias.gyro_rad_s - p.state.r_eb.transpose() * ins::earth_rotation_ecef();
  const Eigen::Vector3d v_out = p.state.v_m_s + p.state.r_eb * w_eb.cross(lever);
  nav_export::set_from_ecef(p_out, v_out, p.state.r_eb, &s);
  s.since_gnss_s = p.since_gnss_s;
  const auto age_ns = static_cast<std::int64_t>(std::llround(p.snapshot_age_s * 1e9));
  counters_.max_snapshot_age_ns = std::max(counters_.max_snapshot_age_ns, age_ns);
  if (p.snapshot_age_s > config_.stale_snapshot_s)
    ++counters_.stale_samples;

  if (config_.records) {
    auto n = nav_export::encode_record(s, record_buf_);
    if (!n) {
      ++counters_.encode_errors;
    } else if (sinks_.record != nullptr) {
      if (sinks_.record->write(std::span<const std::uint8_t>(record_buf_.data(), *n)).ok())
        ++counters_.records;
      else
        ++counters_.record_sink_errors;
    }
  }
  if (due(s.board_time_ns, nmea_period_ns_, &next_nmea_ns_)) {
    auto n = nav_export::encode_nmea(s, config_.nmea, nmea_buf_);
    if (!n) {
      ++counters_.nmea_skipped;
    } else if (sinks_.nmea != nullptr) {
      const auto* bytes = reinterpret_cast<const std::uint8_t*>(nmea_buf_.data());
      if (sinks_.nmea->write(std::span<const std::uint8_t>(bytes, *n)).ok())
        ++counters_.nmea_batches;
      else
        ++counters_.nmea_sink_errors;
    }
  }
  if (due(s.board_time_ns, can_period_ns_, &next_can_ns_)) {
    auto n = nav_export::encode_can_frames(s, config_.can, can_buf_);
    if (!n) {
      ++counters_.encode_errors;
    } else if (sinks_.can != nullptr) {
      for (std::size_t i = 0; i < *n; ++i) {
        if (sinks_.can->send(can_buf_[i]).ok())
          ++counters_.can_frames;
        else
          ++counters_.can_sink_errors;
      }
    }
  }
}

}  // namespace gici::fw
