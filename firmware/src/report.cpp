#include <fmt/format.h>

#include <iterator>
#include <string>
#include <string_view>

#include "gici/drivers/tersus/oem4_message_ids.hpp"
#include "gici/estimator/gnss/spp.hpp"
#include "gici/fw/firmware.hpp"

namespace gici::fw {
namespace {

constexpr std::int64_t kMsPerWeek = 604'800'000;

struct Appender {
  std::string& out;
  template <typename... Args>
  void operator()(fmt::format_string<Args...> format, Args&&... args) {
    fmt::format_to(std::back_inserter(out), format, std::forward<Args>(args)...);
  }
};

std::string gps_time_text(std::int64_t gps_ms) {
  if (gps_ms < 0)
    return "none";
  return fmt::format("week {} TOW {:.3f} s", gps_ms / kMsPerWeek,
                     static_cast<double>(gps_ms % kMsPerWeek) / 1000.0);
}

void append_drops(Appender& put, const drivers::tersus::FramerStats& s) {
  using drivers::tersus::DropReason;
  for (std::size_t i = 0; i < drivers::tersus::kDropReasonCount; ++i) {
    const auto reason = static_cast<DropReason>(i);
    const auto& d = s.dropped(reason);
    if (d.bytes == 0 && d.events == 0)
      continue;
    put("    dropped: {:<22} {:>8} bytes in {} event(s)\n",
        drivers::tersus::drop_reason_name(reason), d.bytes, d.events);
  }
}

void append_decoder(Appender& put, const drivers::tersus::Oem4DecoderStats& d) {
  put("  OEM4 decoder: {} frames", d.frames);
  for (std::size_t i = 0; i < drivers::tersus::kOem4DecodedIds.size(); ++i) {
    const auto& c = d.per_log[i];
    if (c.frames == 0)
      continue;
    put(", {} {}/{}", drivers::tersus::oem4_message_name(drivers::tersus::kOem4DecodedIds[i]),
        c.decoded, c.frames);
  }
  put(" decoded; {} of other ids skipped\n", d.total_skipped());
  for (std::size_t i = 0; i < drivers::tersus::kOem4DecodeFailureCount; ++i) {
    if (d.failures[i] == 0)
      continue;
    put("    failed: {:<14} {}\n",
        drivers::tersus::decode_failure_name(static_cast<drivers::tersus::Oem4DecodeFailure>(i)),
        d.failures[i]);
  }
}

void append_spp(Appender& put, const SppStageCounts& s) {
  put("  SPP: {} epochs, {} solved, {} failed", s.epochs, s.solved, s.failed);
  for (std::size_t i = 0; i < kSppStatusCount; ++i) {
    if (s.by_status[i] == 0 || i == static_cast<std::size_t>(gnss::SppStatus::kOk))
      continue;
    put(" ({} {})", gnss::to_string(static_cast<gnss::SppStatus>(i)), s.by_status[i]);
  }
  put("; ephemerides {} Kepler + {} GLONASS ({} refused), IONUTC {}\n", s.kepler_ephemerides,
      s.glonass_ephemerides, s.ephemerides_refused, s.iono_updates);
  if (s.has_last) {
    put("    last epoch {}: {} ECEF {:.3f} {:.3f} {:.3f} m, {} satellites\n",
        gps_time_text(s.last.time.ns() / 1'000'000), gnss::to_string(s.last.status),
        s.last.position_ecef_m.x(), s.last.position_ecef_m.y(), s.last.position_ecef_m.z(),
        s.last.num_satellites);
  }
}

void append_imu(Appender& put, const ImuReport& m) {
  const ImuSinkCounts& c = m.sink;
  put("  IMU (BMI088 FIFO): {} samples", c.samples);
  if (c.samples > 0) {
    put(", board time {:.6f} .. {:.6f} s, largest gap {:.3f} ms, {} not increasing\n",
        static_cast<double>(c.first_t_ns) * 1e-9, static_cast<double>(c.last_t_ns) * 1e-9,
        static_cast<double>(c.max_gap_ns) * 1e-6, c.non_increasing);
    const double n = static_cast<double>(c.samples);
    put("    mean specific force {:.6f} {:.6f} {:.6f} m/s^2, angular rate {:.9f} {:.9f} {:.9f} "
        "rad/s\n",
        c.accel_sum[0] / n, c.accel_sum[1] / n, c.accel_sum[2] / n, c.gyro_sum[0] / n,
        c.gyro_sum[1] / n, c.gyro_sum[2] / n);
  } else {
    put("\n");
  }
  put("    lost: {} to a full ring, {} FIFO overflows, {} dropped frames\n", m.reader.dropped_full,
      m.driver.fifo_overflows, m.driver.dropped_frames);
}

// What the navigation produced (a function of the inputs in a lockstep replay).
void append_nav(Appender& put, const NavReport& n) {
  const NavStageCounts& c = n.counts;
  put("  navigation (GNSS/INS loose coupling on the SPP solutions):\n");
  put("    lever arm {:.3f} {:.3f} {:.3f} m ({}), non-holonomic constraint {}\n", n.lever_arm_m[0],
      n.lever_arm_m[1], n.lever_arm_m[2], n.lever_arm_source, n.non_holonomic ? "on" : "off");
  if (n.imu_mounting_deg != std::array<double, 3>{})
    put("    IMU mounting roll {:.2f} pitch {:.2f} yaw {:.2f} deg (body = Rz Ry Rx sensor)\n",
        n.imu_mounting_deg[0], n.imu_mounting_deg[1], n.imu_mounting_deg[2]);
  put("    time: {} PPS edges, {} TIME logs; clock model {} (locked since board {:.3f} s), "
      "edges accepted {}, refused {} outlier, {} unpaired, {} spurious, {} steps\n",
      c.pps_edges, c.time_messages, n.clock_quality,
      static_cast<double>(n.clock_locked_since_ns) * 1e-9, n.clock.accepted_edges,
      n.clock.outlier_edges, n.clock.unpaired_edges, n.clock.spurious_edges,
      n.clock.steps_detected);
  put("    GNSS epochs: {} offered, {} fed, {} without a fine time, {} not solved, {} refused\n",
      c.gnss_epochs, c.gnss_fed, c.gnss_without_time, c.gnss_not_solved, c.gnss_refused);
  put("    late GNSS epochs: {} dropped (over {:.1f} s), {} fed out of order, latest fed {:.3f} s; "
      "{} solutions from the window\n",
      c.gnss_late_dropped, n.max_gnss_lateness_s, c.gnss_out_of_order,
      static_cast<double>(c.gnss_lateness_ns_max) * 1e-9, c.epochs_late);
  put("    GNSS fixes vs the GNSS/INS prediction: {} compared, {} beyond {:.0f} sigma (most {} in "
      "a row), largest {:.1f} m; {} held out, {} rejected as outliers, {} re-anchors\n",
      n.lc.fixes_gated, n.lc.fixes_beyond_gate, n.jump_gate_sigmas, n.lc.beyond_gate_run_max,
      n.lc.innovation_max_m, n.lc.jump_held, n.lc.jump_rejected, n.lc.jump_reanchors);
  put("    IMU samples: {} ({} refused); estimator status at the end: {}\n", c.imu_samples,
      c.imu_refused, n.lc_status);
  put("    epoch solutions: {}", c.epochs_solved);
  for (std::size_t i = 0; i < c.by_status.size(); ++i) {
    if (c.by_status[i] > 0)
      put(", {} {}", ins::to_string(static_cast<ins::LcStatus>(i)), c.by_status[i]);
  }
  put("\n");
  if (n.has_last) {
    put("    last epoch {}: {} antenna ECEF {:.3f} {:.3f} {:.3f} m\n",
        gps_time_text(n.last.time.ns() / 1'000'000), ins::to_string(n.last.status),
        n.last.antenna_position_ecef_m.x(), n.last.antenna_position_ecef_m.y(),
        n.last.antenna_position_ecef_m.z());
  }
  const ExportCounters& e = n.exported;
  put("    IMU-rate export: {} samples, {} without a state yet, {} records, {} refused, {} stale\n",
      e.samples, e.no_state, e.records, e.samples_refused, e.stale_samples);
  put("      {} NMEA groups (GGA+RMC+HDT, {} skipped without GPS time), {} CAN frames; errors: "
      "{} encode, sink {} record / {} NMEA / {} CAN\n",
      e.nmea_batches, e.nmea_skipped, e.can_frames, e.encode_errors, e.record_sink_errors,
      e.nmea_sink_errors, e.can_sink_errors);
}

void append_output(Appender& put, std::string_view what, std::string_view unit, std::uint64_t sent,
                   const ExportOutputReport& o) {
  if (o.device.empty())
    return;
  put("    {}: {} {} sent to {}", what, sent, unit, o.device);
  if (o.lost > 0)
    put(" ({} {} past the simulated device's store of {} lost)", o.lost,
        unit == "frames" ? "frames" : "bytes", o.capacity);
  if (!o.file.empty())
    put("; file {}: {} {}, {} bytes", o.file, o.file_items, unit, o.file_bytes);
  put("\n");
}

}  // namespace

std::string format_received(const FirmwareReport& r) {
  std::string out;
  Appender put{out};
  put("received\n");
  put("  receiver uart: {}\n", r.device_line);
  put("    bytes: {} read, {} lost to a full ring\n", r.uart.bytes, r.uart.bytes_dropped);
  if (r.counts.first_chunk_t_ns >= 0) {
    put("    board time of the first byte: {:.6f} s\n",
        static_cast<double>(r.counts.first_chunk_t_ns) * 1e-9);
  }
  put("  OEM4 frames: {} CRC-valid ({} bytes) of {} bytes decoded\n", r.framer.frames,
      r.framer.frame_bytes, r.counts.bytes);
  for (std::size_t id = 0; id < r.counts.frames_by_id.size(); ++id) {
    const std::uint64_t n = r.counts.frames_by_id[id];
    if (n == 0)
      continue;
    const auto name = drivers::tersus::oem4_message_name(static_cast<std::uint16_t>(id));
    put("    id {:>5} {:<14} {:>6}\n", id, name.empty() ? "-" : name, n);
  }
  if (r.counts.frames_other_id > 0) {
    put("    id >= {} {:>6}\n", GnssStreamCounts::kTrackedIds, r.counts.frames_other_id);
  }
  append_drops(put, r.framer);
  put("    GPS time span of the logs: {} .. {}\n", gps_time_text(r.counts.min_gps_ms),
      gps_time_text(r.counts.max_gps_ms));
  append_decoder(put, r.decoder);
  append_spp(put, r.spp);
  if (r.imu.present)
    append_imu(put, r.imu);
  if (r.nav.present && r.nav.lockstep)
    append_nav(put, r.nav);
  return out;
}

std::string format_report(const FirmwareReport& r) {
  std::string out;
  Appender put{out};
  put("gici-fw report\n");
  put("  hal: {}   speed: {}   ended by: {}\n", r.hal, r.speed, r.end_reason);
  if (r.replay.folder) {
    put("  replay folder: {}\n", r.replay.path);
    put("    observations: {} ({} epochs, {} RANGE records, {} signals without an OEM4 signal "
        "type left out)\n",
        r.replay.obs, r.replay.epochs, r.replay.signals, r.replay.signals_left_out);
    put("    OEM4 stream: {} bytes in {} bursts, {} frames ({} ephemeris logs, {} ephemerides "
        "without an OEM4 log)\n",
        r.replay.bytes, r.replay.bursts, r.replay.planned_frames, r.replay.ephemerides,
        r.replay.ephemerides_not_encoded);
    if (!r.replay.imu.empty()) {
      put("    IMU: {} ({} records at {:.2f} Hz) -> {}\n", r.replay.imu, r.replay.imu_records,
          r.replay.imu_rate_hz, r.replay.imu_model);
    }
  } else if (!r.replay.path.empty()) {
    put("  replay: {} ({} bytes, {} bursts planned from {} frame headers)\n", r.replay.path,
        r.replay.bytes, r.replay.bursts, r.replay.planned_frames);
  }
  out += format_received(r);
  put("run\n");
  put("  uart reads: {} with data, {} timed out\n", r.uart.reads, r.uart.timeouts);
  put("  ring gnss_bytes: capacity {} chunks, pushed {}, high water {}, overflow {}, "
      "full-ring waits {}\n",
      r.ring_capacity, r.ring_pushed, r.ring_high_water, r.ring_overflow, r.uart.waits_for_space);
  if (r.counts.first_chunk_t_ns >= 0) {
    put("  board time of first/last byte chunk: {:.6f} s / {:.6f} s\n",
        static_cast<double>(r.counts.first_chunk_t_ns) * 1e-9,
        static_cast<double>(r.counts.last_chunk_t_ns) * 1e-9);
  }
  if (r.spp.epochs > 0) {
    put("  SPP solve time: mean {:.1f} us, max {:.1f} us, {} over the {} ms budget\n",
        static_cast<double>(r.spp.solve_ns_total) * 1e-3 / static_cast<double>(r.spp.epochs),
        static_cast<double>(r.spp.solve_ns_max) * 1e-3, r.spp.over_budget, 50);
  }
  if (r.imu.present) {
    const auto& m = r.imu;
    const auto& d = m.driver;
    put("  ring imu_samples: capacity {}, pushed {}, high water {}, overflow {}, full-ring waits "
        "{}\n",
        m.ring_capacity, m.ring_pushed, m.ring_high_water, m.ring_overflow,
        m.reader.waits_for_space);
    put("  imu thread: {} reads ({} without samples), {} samples, {} outside the recording; "
        "{} with a clipped axis ({} bridged with the last unclipped values); {} held steps\n",
        m.reader.reads, m.reader.empty_reads, m.reader.samples, m.reader.outside_window,
        m.reader.clipped, m.reader.clipped_bridged, m.reader.held_steps);
    put("  bmi088 driver: state {}; batches {} anchored, {} continued, {} unanchored, {} anchor "
        "rejects; frames accel {} gyro {}; faults: bus {}, chip id {}, overflow {}, config {}, "
        "stuck {}, FIFO data {}, interrupt timeout {}; resets {} ({} failed), transitions {}, "
        "verify reads {}\n",
        m.driver_state, d.anchored_batches, d.continued_batches, d.unanchored_batches,
        d.anchor_rejects, d.accel_frames, d.gyro_frames, d.bus_errors, d.chip_id_faults,
        d.fifo_overflows, d.config_mismatches, d.stuck_faults, d.fifo_data_faults,
        d.interrupt_timeouts, d.resets, d.reset_failures, d.transitions, d.verify_reads);
  }
  if (r.nav.present) {
    if (!r.nav.lockstep)
      append_nav(put, r.nav);
    const LatencyHistogram& h = r.nav.latency;
    if (r.nav.lockstep) {
      put("  export latency: not measured (a lockstep replay runs the export on the estimator "
          "thread, behind the simulated clock; replay with --speed 1 to measure it)\n");
    } else {
      put("  export latency (data-ready to record written, board clock): {} samples, mean {:.1f} "
          "us, p50 <= {:g} us, p99 <= {:g} us, max {:.1f} us; export ring overflow {}, PPS ring "
          "overflow {}\n",
          h.count(), h.mean_ns() * 1e-3, h.quantile_upper_us(0.5), h.quantile_upper_us(0.99),
          static_cast<double>(h.max_ns()) * 1e-3, r.nav.export_ring_overflow,
          r.nav.pps_ring_overflow);
    }
    const ExportOutputReport& ro = r.nav.record_out;
    if (!ro.device.empty() || !r.nav.nmea_out.device.empty() || !r.nav.can_out.device.empty()) {
      put("  export outputs:\n");
      append_output(put, "navigation records", "records", r.nav.exported.records, ro);
      append_output(put, "NMEA", "groups", r.nav.exported.nmea_batches, r.nav.nmea_out);
      append_output(put, "CAN", "frames", r.nav.exported.can_frames, r.nav.can_out);
    }
    const NavStageCounts& c = r.nav.counts;
    if (c.gnss_fed > 0) {
      put("  GNSS/INS solve (add_gnss) time: mean {:.1f} us, max {:.1f} us\n",
          static_cast<double>(c.add_gnss_ns_total) * 1e-3 / static_cast<double>(c.gnss_fed),
          static_cast<double>(c.add_gnss_ns_max) * 1e-3);
    }
  }
  put("  threads: receiver {}, estimator {}{}; memory {}\n",
      r.receiver_realtime ? "SCHED_FIFO" : "normal", r.estimator_realtime ? "SCHED_FIFO" : "normal",
      r.imu.present ? (r.imu.realtime ? ", imu SCHED_FIFO" : ", imu normal") : "",
      r.memory_locked ? "locked" : "not locked");
  if (!r.thread_cpu.empty()) {
    put("  heap allocations while running:");
    const char* sep = " ";
    for (const ThreadCpuReport& t : r.thread_cpu) {
      put("{}{} {}", sep, t.name, t.allocations);
      sep = ", ";
    }
    put("\n");
  }
  out += format_camera_report(r.camera);
  put("  board time at end: {:.3f} s; wall time {:.3f} s\n",
      static_cast<double>(r.board_time_end_ns) * 1e-9, r.wall_seconds);
  return out;
}

}  // namespace gici::fw
