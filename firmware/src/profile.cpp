#include "gici/fw/profile.hpp"

#include <fmt/format.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <iterator>
#include <string_view>

#include "gici/drivers/tersus/oem4_message_ids.hpp"

namespace gici::fw {
namespace {

// SPP: a solve longer than this (wall time) is counted as over budget (firmware.cpp).
constexpr double kSppBudgetUs = 50'000.0;

std::string quoted(std::string_view text) {
  std::string out = "\"";
  for (const char c : text) {
    switch (c) {
      case '"':
        out += "\\\"";
        break;
      case '\\':
        out += "\\\\";
        break;
      case '\n':
        out += "\\n";
        break;
      case '\t':
        out += "\\t";
        break;
      default:
        if (static_cast<unsigned char>(c) < 0x20)
          fmt::format_to(std::back_inserter(out), "\\u{:04x}", static_cast<unsigned>(c));
        else
          out += c;
    }
  }
  out += '"';
  return out;
}

// A finite number, or null.
std::string number(double v) {
  return std::isfinite(v) ? fmt::format("{:.6g}", v) : std::string("null");
}

class Json {
 public:
  std::string out;
  void key(std::string_view k) {
    comma();
    out += quoted(k);
    out += ": ";
    fresh_ = false;
  }
  void open(char bracket) {
    comma();
    out += bracket;
    fresh_ = true;
  }
  void close(char bracket) {
    out += bracket;
    fresh_ = false;
  }
  void value(std::string_view raw) {
    comma();
    out += raw;
    fresh_ = false;
  }
  void field(std::string_view k, std::string_view raw) {
    key(k);
    after_key_ = true;
    value(raw);
  }
  void open_field(std::string_view k, char bracket) {
    key(k);
    after_key_ = true;
    open(bracket);
  }

 private:
  void comma() {
    if (after_key_) {
      after_key_ = false;
      return;
    }
    if (!fresh_ && !out.empty())
      out += ", ";
  }
  bool fresh_ = true;
  bool after_key_ = false;
};

std::string count(std::uint64_t v) {
  return fmt::format("{}", v);
}

void histogram(Json& j, const LatencyHistogram& h) {
  j.field("samples", count(h.count()));
  j.field("mean_us", number(h.mean_ns() * 1e-3));
  j.field("p50_us", number(h.quantile_upper_us(0.5)));
  j.field("p99_us", number(h.quantile_upper_us(0.99)));
  j.field("max_us", number(static_cast<double>(h.max_ns()) * 1e-3));
  j.open_field("bins", '[');
  for (std::size_t b = 0; b < LatencyHistogram::kBins; ++b) {
    j.open('{');
    j.field("lower_us", number(b == 0 ? 0.0 : LatencyHistogram::bin_upper_us(b - 1)));
    j.field("upper_us", number(LatencyHistogram::bin_upper_us(b)));
    j.field("count", count(h.bins()[b]));
    j.close('}');
  }
  j.close(']');
}

void ring(Json& j, std::string_view name, std::size_t capacity, std::uint64_t pushed,
          std::size_t high_water, std::uint64_t overflow) {
  j.open('{');
  j.field("name", quoted(name));
  j.field("capacity", count(capacity));
  j.field("pushed", count(pushed));
  j.field("high_water", count(high_water));
  j.field("overflow", count(overflow));
  j.close('}');
}

void drop(Json& j, std::string_view stage, std::string_view cause, std::uint64_t n) {
  j.open('{');
  j.field("stage", quoted(stage));
  j.field("cause", quoted(cause));
  j.field("count", count(n));
  j.close('}');
}

void drops(Json& j, const FirmwareReport& r) {
  j.open_field("drops", '[');
  drop(j, "receiver", "bytes lost to a full ring", r.uart.bytes_dropped);
  drop(j, "receiver", "gnss_bytes ring overflow", r.ring_overflow);
  for (std::size_t i = 0; i < drivers::tersus::kDropReasonCount; ++i) {
    const auto reason = static_cast<drivers::tersus::DropReason>(i);
    drop(j, "OEM4 framer", fmt::format("{} (bytes)", drivers::tersus::drop_reason_name(reason)),
         r.framer.dropped(reason).bytes);
  }
  for (std::size_t i = 0; i < drivers::tersus::kOem4DecodeFailureCount; ++i) {
    drop(j, "OEM4 decoder",
         drivers::tersus::decode_failure_name(static_cast<drivers::tersus::Oem4DecodeFailure>(i)),
         r.decoder.failures[i]);
  }
  if (r.imu.present) {
    drop(j, "imu", "samples lost to a full ring", r.imu.reader.dropped_full);
    drop(j, "imu", "imu_samples ring overflow", r.imu.ring_overflow);
    drop(j, "imu", "BMI088 FIFO overflows", r.imu.driver.fifo_overflows);
    drop(j, "imu", "BMI088 dropped frames", r.imu.driver.dropped_frames);
    drop(j, "imu", "samples with a clipped axis (bridged)", r.imu.reader.clipped_bridged);
    drop(j, "imu", "samples with a clipped axis (not bridged)",
         r.imu.reader.clipped - r.imu.reader.clipped_bridged);
  }
  if (r.nav.present) {
    const NavReport& n = r.nav;
    drop(j, "pps", "pps ring overflow", n.pps_ring_overflow);
    drop(j, "clock model", "outlier edges", n.clock.outlier_edges);
    drop(j, "clock model", "unpaired edges", n.clock.unpaired_edges);
    drop(j, "clock model", "spurious edges", n.clock.spurious_edges);
    drop(j, "navigation", "GNSS epochs without a fine time", n.counts.gnss_without_time);
    drop(j, "navigation", "GNSS epochs refused", n.counts.gnss_refused);
    drop(j, "navigation", "GNSS epochs too late", n.counts.gnss_late_dropped);
    drop(j, "navigation", "IMU samples refused", n.counts.imu_refused);
    drop(j, "navigation", "GNSS positions held out (beyond the INS gate)", n.lc.jump_held);
    drop(j, "navigation", "of them rejected as outliers", n.lc.jump_rejected);
    const ExportCounters& e = n.exported;
    drop(j, "export", "export ring overflow", n.export_ring_overflow);
    drop(j, "export", "samples refused", e.samples_refused);
    drop(j, "export", "samples without a state yet", e.no_state);
    drop(j, "export", "NMEA groups skipped", e.nmea_skipped);
    drop(j, "export", "stale samples", e.stale_samples);
    drop(j, "export", "torn read failures", e.torn_read_failures);
    drop(j, "export", "snapshots refused", e.snapshots_refused);
    drop(j, "export", "encode errors", e.encode_errors);
    drop(j, "export", "record sink errors", e.record_sink_errors);
    drop(j, "export", "NMEA sink errors", e.nmea_sink_errors);
    drop(j, "export", "CAN sink errors", e.can_sink_errors);
  }
  if (r.camera.present) {
    const CameraReport& c = r.camera;
    drop(j, "camera", "frames lost on the link (camera_drop)", c.lost_link);
    drop(j, "camera", "frames without a free capture buffer", c.capture_dropped);
    drop(j, "camera", "camera ring full", c.reader.dropped_ring_full);
    drop(j, "frontend", "frames released unseen (late)", c.sink.dropped_late);
  }
  j.close(']');
}

}  // namespace

std::string format_profile_json(const FirmwareReport& r) {
  Json j;
  j.open('{');
  j.field("format", quoted("gici-fw profile"));
  j.field("version", "1");
  j.open_field("run", '{');
  j.field("hal", quoted(r.hal));
  j.field("speed", quoted(r.speed));
  j.field("replay", quoted(r.replay.path));
  j.field("ended_by", quoted(r.end_reason));
  j.field("lockstep", r.nav.present && r.nav.lockstep ? "true" : "false");
  j.field("wall_s", number(r.wall_seconds));
  j.field("board_time_end_s", number(static_cast<double>(r.board_time_end_ns) * 1e-9));
  j.close('}');

  j.open_field("export_latency", '{');
  // A lockstep replay runs the export behind the simulated clock: no latency.
  j.field("measured", r.nav.present && !r.nav.lockstep ? "true" : "false");
  j.field("from", quoted("IMU sample data-ready time to its last output written, board clock"));
  histogram(j, r.nav.latency);
  j.close('}');

  j.open_field("gnss_ins_solve", '{');
  j.field("from", quoted("wall time of each LcEstimator::add_gnss (the solve) per GNSS epoch"));
  j.field("budget_us", number(r.nav.solve_budget_s * 1e6));
  j.field("epochs", count(r.nav.counts.gnss_fed));
  j.field("positions_held", count(r.nav.lc.jump_held));
  j.field("positions_rejected", count(r.nav.lc.jump_rejected));
  j.field("reanchors", count(r.nav.lc.jump_reanchors));
  histogram(j, r.nav.counts.add_gnss_time);
  j.close('}');

  j.open_field("spp_solve", '{');
  j.field("epochs", count(r.spp.epochs));
  j.field("mean_us", number(r.spp.epochs == 0 ? 0.0
                                              : static_cast<double>(r.spp.solve_ns_total) * 1e-3 /
                                                    static_cast<double>(r.spp.epochs)));
  j.field("max_us", number(static_cast<double>(r.spp.solve_ns_max) * 1e-3));
  j.field("budget_us", number(kSppBudgetUs));
  j.field("over_budget", count(r.spp.over_budget));
  j.close('}');

  j.open_field("rings", '[');
  ring(j, "gnss_bytes", r.ring_capacity, r.ring_pushed, r.ring_high_water, r.ring_overflow);
  if (r.imu.present) {
    ring(j, "imu_samples", r.imu.ring_capacity, r.imu.ring_pushed, r.imu.ring_high_water,
         r.imu.ring_overflow);
  }
  if (r.nav.present) {
    ring(j, "export", r.nav.export_ring_capacity, r.nav.export_ring_pushed,
         r.nav.export_ring_high_water, r.nav.export_ring_overflow);
    ring(j, "pps", r.nav.pps_ring_capacity, r.nav.pps_ring_pushed, r.nav.pps_ring_high_water,
         r.nav.pps_ring_overflow);
  }
  if (r.camera.present) {
    ring(j, "camera", r.camera.ring_capacity, r.camera.ring_pushed, r.camera.ring_high_water,
         r.camera.ring_overflow);
  }
  j.close(']');

  j.open_field("threads", '[');
  for (const ThreadCpuReport& t : r.thread_cpu) {
    j.open('{');
    j.field("name", quoted(t.name));
    j.field("cpu_s", number(t.cpu_s));
    j.field("allocations", fmt::format("{}", t.allocations));
    j.field("allocated_bytes", fmt::format("{}", t.allocated_bytes));
    j.close('}');
  }
  j.close(']');

  drops(j, r);
  j.close('}');
  j.out += '\n';
  return j.out;
}

Status write_profile_json(const FirmwareReport& report, const std::string& path) {
  const std::string text = format_profile_json(report);
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (f == nullptr)
    return make_error(Errc::kIo, "--profile {}: cannot open for writing: {}", path,
                      std::strerror(errno));
  const std::size_t n = std::fwrite(text.data(), 1, text.size(), f);
  const int err = errno;
  const bool closed = std::fclose(f) == 0;
  if (n != text.size() || !closed)
    return make_error(Errc::kIo, "--profile {}: write failed: {}", path, std::strerror(err));
  return Status::success();
}

}  // namespace gici::fw
