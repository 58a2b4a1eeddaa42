// Per-sample cost of the IMU-rate export (docs/benchmarks.md "IMU-rate
// export"): propagation of the estimator's snapshot by one IMU sample, the
// replay of a snapshot over the samples since its time, the encoders, and
// the whole ExportStage per sample (ring pop, hand-over read, propagation,
// record, NMEA at 10 Hz and CAN at 50 Hz to sinks that only count).
#include <benchmark/benchmark.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <memory>

#include "gici/core/geodesy.hpp"
#include "gici/estimator/ins/earth.hpp"
#include "gici/estimator/ins/propagator.hpp"
#include "gici/fw/export_stage.hpp"
#include "gici/nav_export/nav_can.hpp"
#include "gici/nav_export/nav_nmea.hpp"
#include "gici/nav_export/nav_record.hpp"
#include "gici/sim/sim_can.hpp"
#include "gici/sim/sim_clock.hpp"

namespace {

using namespace gici;

constexpr std::int64_t kStepNs = 5'000'000;  // 200 Hz

// A car-like sample: gravity plus a little motion, at 200 Hz.
ImuSample sample(std::int64_t k) {
  ImuSample s;
  s.t = BoardTime::from_ns(k * kStepNs);
  const double t = static_cast<double>(k) * 0.005;
  s.accel_m_s2 = {0.3 * std::sin(t), 0.1 * std::cos(2 * t), -9.80};
  s.gyro_rad_s = {1e-3 * std::sin(3 * t), 2e-3, 0.05 * std::sin(0.5 * t)};
  return s;
}

ins::LcSnapshot snapshot_at(std::int64_t t_ns) {
  const Geodetic geo{35.3 * kDegToRad, 139.5 * kDegToRad, 60.0};
  const Eigen::Vector3d p = geodetic_to_ecef(geo);
  const Eigen::Matrix3d r_en = rotation_ecef_to_enu(geo).transpose();
  Eigen::Matrix3d r_ned_enu;
  r_ned_enu << 0, 1, 0, 1, 0, 0, 0, 0, -1;
  const Eigen::Matrix3d r_eb = r_en * r_ned_enu.transpose();  // body FRD on NED
  ins::LcSnapshot s;
  s.t_ns = t_ns;
  s.newest_gnss_t_ns = t_ns;
  s.status = ins::LcStatus::kNavigating;
  s.gnss_timeout_s = 1.5;
  const Eigen::Vector3d v = r_en * Eigen::Vector3d(5.0, 0.0, 0.0);
  for (int i = 0; i < 3; ++i) {
    s.p_m[static_cast<std::size_t>(i)] = p(i);
    s.v_m_s[static_cast<std::size_t>(i)] = v(i);
    for (int j = 0; j < 3; ++j)
      s.r_eb[static_cast<std::size_t>(i * 3 + j)] = r_eb(i, j);
  }
  return s;
}

void BM_PropagateOneSample(benchmark::State& state) {
  auto prop = ins::Propagator::create(ins::PropagatorConfig{});
  std::int64_t k = 0;
  (void)prop->add_sample(sample(k++));
  (void)prop->set_snapshot(snapshot_at(0));
  ins::PropagatedState out;
  for (auto _ : state) {
    // A new base every 50 samples (the estimator's 4 Hz at 200 Hz), outside the timing.
    if (k % 50 == 0) {
      state.PauseTiming();
      (void)prop->set_snapshot(snapshot_at((k - 1) * kStepNs));
      state.ResumeTiming();
    }
    benchmark::DoNotOptimize(prop->add_sample(sample(k++)));
    benchmark::DoNotOptimize(prop->current(&out));
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_PropagateOneSample);

// A snapshot `range(0)` samples old: the replay of those samples.
void BM_SnapshotReplay(benchmark::State& state) {
  const auto n = static_cast<std::int64_t>(state.range(0));
  auto prop = ins::Propagator::create(ins::PropagatorConfig{});
  for (std::int64_t k = 0; k <= n; ++k)
    (void)prop->add_sample(sample(k));
  const ins::LcSnapshot snap = snapshot_at(0);
  for (auto _ : state)
    benchmark::DoNotOptimize(prop->set_snapshot(snap));
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_SnapshotReplay)->Arg(20)->Arg(50)->Arg(150);

nav_export::NavExportState export_state() {
  nav_export::NavExportState s;
  s.gps_time_valid = true;
  s.gps_time = GpsTime::from_week_tow_ns(2345, 123'456'789'000'000);
  s.status = nav_export::NavStatus::kNavigating;
  s.lat_deg = 35.3;
  s.lon_deg = 139.5;
  s.height_m = 60.0;
  s.vel_ned_m_s = {5.0, 0.1, 0.0};
  s.yaw_deg = 1.2;
  return s;
}

void BM_EncodeRecord(benchmark::State& state) {
  const nav_export::NavExportState s = export_state();
  std::array<std::uint8_t, nav_export::kRecordBytes> buf{};
  for (auto _ : state)
    benchmark::DoNotOptimize(nav_export::encode_record(s, buf));
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_EncodeRecord);

void BM_EncodeCanFrames(benchmark::State& state) {
  const nav_export::NavExportState s = export_state();
  std::array<hal::CanFrame, nav_export::kNavCanFrameCount> frames{};
  for (auto _ : state)
    benchmark::DoNotOptimize(nav_export::encode_can_frames(s, {}, frames));
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_EncodeCanFrames);

void BM_EncodeNmeaGgaRmcHdt(benchmark::State& state) {
  const nav_export::NavExportState s = export_state();
  std::array<char, 300> buf{};
  for (auto _ : state)
    benchmark::DoNotOptimize(nav_export::encode_nmea(s, {}, buf));
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_EncodeNmeaGgaRmcHdt);

class CountingUart final : public hal::Uart {
 public:
  Result<hal::UartRead> read(std::span<std::uint8_t>, std::int64_t) override {
    return make_error(Errc::kUnsupported, "counting uart: no input");
  }
  Status write(std::span<const std::uint8_t> data) override {
    bytes += data.size();
    return Status::success();
  }
  void cancel() override {}
  [[nodiscard]] std::uint32_t baud() const noexcept override { return 921600; }
  [[nodiscard]] std::string_view name() const noexcept override { return "counting_uart"; }
  std::uint64_t bytes = 0;
};

void BM_ExportStagePerSample(benchmark::State& state) {
  SpscRing<ImuSample> ring(64);
  WakeSignal ready;
  LatestValue<ins::LcSnapshot> handover;
  sim::SimClock clock(sim::ClockMode::kStepped);
  sim::SimCanBus bus("can0", clock);
  auto can = bus.open_endpoint();
  CountingUart records, nmea;
  fw::ExportConfig config;  // records every sample, NMEA 10 Hz, CAN 50 Hz
  auto stage = fw::ExportStage::create(config, ring, ready, nullptr, handover, clock,
                                       fw::ExportSinks{&records, &nmea, can.get()});
  (*stage)->set_gps_minus_board_ns(GpsTime::from_week_tow_ns(2345, 0).ns());
  std::int64_t k = 0;
  for (auto _ : state) {
    if (k % 50 == 1) {  // the estimator's 4 Hz: a snapshot one sample old
      state.PauseTiming();
      handover.publish(snapshot_at((k - 1) * kStepNs));
      state.ResumeTiming();
    }
    (void)ring.try_push(sample(k++));
    benchmark::DoNotOptimize((*stage)->drain());
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["records"] = static_cast<double>((*stage)->counters().records);
  state.counters["can_frames"] = static_cast<double>((*stage)->counters().can_frames);
}
BENCHMARK(BM_ExportStagePerSample);

}  // namespace
