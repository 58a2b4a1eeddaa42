// ExportStage (export_stage.hpp): the IMU-rate export on the simulated car of
// the estimator tests (ins_test_util.hpp). The loose coupling runs on the
// test's thread and publishes its snapshot into the hand-over; the stage
// pops the same samples from its ring and writes records, NMEA and CAN to
// simulated sinks.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstring>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "../estimator/ins_test_util.hpp"
#include "gici/core/alloc_counter.hpp"
#include "gici/core/geodesy.hpp"
#include "gici/fw/export_stage.hpp"
#include "gici/sim/sim_can.hpp"
#include "gici/sim/sim_clock.hpp"
#include "gici/sim/sim_uart.hpp"
#include "gici/solution/nmea.hpp"

namespace gici::fw {
namespace {

using ins::testing::CarTrajectory;
using ins::testing::Truth;

const Eigen::Vector3d kLever(0.3, -0.05, 0.8);

BoardTime at_s(double t) {
  return BoardTime::from_ns(static_cast<std::int64_t>(std::llround(t * 1e9)));
}

// A UART sink that keeps what is written in storage reserved up front (so
// the allocation test sees only the stage), or fails every write.
class BufferUart final : public hal::Uart {
 public:
  explicit BufferUart(std::size_t capacity, bool failing = false) : failing_(failing) {
    bytes_.reserve(capacity);
  }
  Result<hal::UartRead> read(std::span<std::uint8_t>, std::int64_t) override {
    return make_error(Errc::kUnsupported, "buffer uart: no input");
  }
  Status write(std::span<const std::uint8_t> data) override {
    if (failing_)
      return make_error(Errc::kIo, "buffer uart: write failed");
    if (bytes_.size() + data.size() > bytes_.capacity())
      return make_error(Errc::kOverflow, "buffer uart: full");
    bytes_.insert(bytes_.end(), data.begin(), data.end());
    return Status::success();
  }
  void cancel() override {}
  [[nodiscard]] std::uint32_t baud() const noexcept override { return 921600; }
  [[nodiscard]] std::string_view name() const noexcept override { return "buffer_uart"; }
  std::vector<std::uint8_t> bytes_;

 private:
  bool failing_;
};

ImuSample sample_at(const CarTrajectory& traj, int k) {
  const Truth truth = traj.at(k * 0.01);
  ImuSample s;
  s.t = at_s(k * 0.01);
  for (int i = 0; i < 3; ++i) {
    s.gyro_rad_s[static_cast<std::size_t>(i)] = truth.gyro(i);
    s.accel_m_s2[static_cast<std::size_t>(i)] = truth.accel(i);
  }
  return s;
}

ins::GnssFix fix_at(const CarTrajectory& traj, double t) {
  const Truth truth = traj.at(t);
  ins::GnssFix f;
  f.t = at_s(t);
  f.position_ecef_m = truth.p + truth.r * kLever;
  f.position_cov_m2 = Eigen::Matrix3d::Identity() * 1e-4;
  f.has_velocity = true;
  const Eigen::Vector3d w_eb = truth.gyro - truth.r.transpose() * ins::earth_rotation_ecef();
  f.velocity_ecef_m_s = truth.v + truth.r * w_eb.cross(kLever);
  f.velocity_cov_m2_s2 = Eigen::Matrix3d::Identity() * 4e-4;
  return f;
}

// The car at 100 Hz with GNSS at 4 Hz; the estimator publishes after each
// input, the stage drains after each sample.
struct Rig {
  CarTrajectory traj;
  std::unique_ptr<ins::LcEstimator> lc;
  SpscRing<ImuSample> ring{256};
  WakeSignal ready;
  LatestValue<ins::LcSnapshot> handover;
  sim::SimClock clock{sim::ClockMode::kStepped};
  BufferUart record_uart{4u << 20};
  BufferUart nmea_uart{1u << 20};
  sim::SimCanBus bus{"can0", clock, 70000};
  std::unique_ptr<hal::CanBus> tx = bus.open_endpoint();
  std::unique_ptr<hal::CanBus> rx = bus.open_endpoint();
  std::unique_ptr<ExportStage> stage;
  int k = 0;
  bool publish = true;  // the estimator hands its snapshots over

  explicit Rig(ExportConfig config = {}) {
    ins::LcConfig lcc;
    lcc.lever_arm_body_m = kLever;
    auto estimator = ins::LcEstimator::create(lcc);
    EXPECT_TRUE(estimator.ok());
    lc = std::move(*estimator);
    auto created = ExportStage::create(config, ring, ready, nullptr, handover, clock,
                                       ExportSinks{&record_uart, &nmea_uart, tx.get()});
    EXPECT_TRUE(created.ok());
    stage = std::move(*created);
    stage->set_gps_minus_board_ns(GpsTime::from_week_tow_ns(2345, 100'000'000'000'000).ns());
  }
  // One sample: estimator first (so the snapshot may be at this sample),
  // then the ring and the stage. The clock stands 0.5 ms after the sample.
  void step() {
    const ImuSample s = sample_at(traj, k);
    ASSERT_TRUE(lc->add_imu(s).ok());
    if (k % 25 == 0) {
      ASSERT_TRUE(lc->add_gnss(fix_at(traj, k * 0.01)).ok());
    }
    ins::LcSnapshot snap;
    if (publish && lc->snapshot(&snap))
      handover.publish(snap);
    ASSERT_TRUE(ring.try_push(s));
    ASSERT_TRUE(clock.advance_to(s.t.ns() + 500'000).ok());
    ASSERT_EQ(stage->drain(), 1u);
    ++k;
  }
};

TEST(ExportStage, GivenTheCarThenEveryRecordDecodesAndEqualsTheEstimatorAtItsSample) {
  Rig rig;
  int compared = 0;
  double worst_m = 0.0, worst_yaw_deg = 0.0;
  std::size_t offset = 0;
  for (int n = 0; n < 4500; ++n) {  // 45 s: heading at about 28 s
    rig.step();
    ins::LcOutput o;
    if (!rig.lc->latest(&o))
      continue;
    ASSERT_EQ(rig.stage->counters().records, static_cast<std::uint64_t>(compared + 1));
    auto d = nav_export::decode_record(std::span(rig.record_uart.bytes_).subspan(offset));
    ASSERT_TRUE(d.ok()) << d.error().message();
    offset += d->bytes;
    const nav_export::NavExportState& r = d->state;
    EXPECT_EQ(r.board_time_ns, o.t.ns());
    EXPECT_EQ(r.sequence, static_cast<std::uint32_t>(compared));
    EXPECT_EQ(static_cast<int>(r.status), static_cast<int>(o.status));
    ASSERT_TRUE(r.gps_time_valid);
    EXPECT_EQ(r.gps_time.ns(),
              o.t.ns() + GpsTime::from_week_tow_ns(2345, 100'000'000'000'000).ns());
    const Eigen::Vector3d p =
        geodetic_to_ecef(Geodetic{r.lat_deg * kDegToRad, r.lon_deg * kDegToRad, r.height_m});
    worst_m = std::max(worst_m, (p - o.state.p_m).norm());
    nav_export::NavExportState expected;
    nav_export::set_from_ecef(o.state.p_m, o.state.v_m_s, o.state.r_eb, &expected);
    worst_yaw_deg =
        std::max(worst_yaw_deg, std::abs(std::remainder(r.yaw_deg - expected.yaw_deg, 360.0)));
    EXPECT_NEAR(r.vel_ned_m_s[0], expected.vel_ned_m_s[0], 1e-5);
    ++compared;
  }
  EXPECT_GT(compared, 1500);
  EXPECT_LT(worst_m, 1e-7);        // geodetic round trip of the record's doubles
  EXPECT_LT(worst_yaw_deg, 2e-5);  // the record's float
  const ExportCounters& c = rig.stage->counters();
  EXPECT_EQ(c.samples, 4500u);
  EXPECT_EQ(c.records + c.no_state, 4500u);
  EXPECT_EQ(c.snapshots_refused, 0u);
  EXPECT_EQ(c.torn_read_failures, 0u);
  EXPECT_EQ(c.record_sink_errors, 0u);
  EXPECT_EQ(rig.stage->latency().count(), c.records);
  EXPECT_EQ(rig.stage->latency().max_ns(), 500'000);  // the clock stood 0.5 ms after each sample
  std::printf("%d records compared, worst %.3g m, yaw %.3g deg\n", compared, worst_m,
              worst_yaw_deg);
}

TEST(ExportStage, GivenTheAntennaAsOutputPointThenPositionAndVelocityAreTheAntennas) {
  ExportConfig config;
  config.output_lever_arm_body_m = {kLever(0), kLever(1), kLever(2)};
  Rig rig(config);
  int compared = 0;
  double worst_p = 0.0, worst_v = 0.0, worst_v_imu = 0.0;
  for (int n = 0; n < 4500; ++n) {
    rig.step();
    ins::LcOutput o;
    if (!rig.lc->latest(&o) || o.t.ns() < at_s(35.0).ns())
      continue;
    const nav_export::NavExportState& r = rig.stage->last_state();
    const Eigen::Vector3d p =
        geodetic_to_ecef(Geodetic{r.lat_deg * kDegToRad, r.lon_deg * kDegToRad, r.height_m});
    worst_p = std::max(worst_p, (p - o.antenna_position_ecef_m).norm());
    // Against the antenna's true velocity (the GNSS fixes' noise-free truth).
    const ins::GnssFix truth = fix_at(rig.traj, static_cast<double>(o.t.ns()) * 1e-9);
    nav_export::NavExportState want, imu;
    nav_export::set_from_ecef(truth.position_ecef_m, truth.velocity_ecef_m_s, o.state.r_eb, &want);
    nav_export::set_from_ecef(o.state.p_m, o.state.v_m_s, o.state.r_eb, &imu);
    for (std::size_t i = 0; i < 3; ++i) {
      worst_v = std::max(worst_v, std::abs(r.vel_ned_m_s[i] - want.vel_ned_m_s[i]));
      worst_v_imu = std::max(worst_v_imu, std::abs(imu.vel_ned_m_s[i] - want.vel_ned_m_s[i]));
    }
    ++compared;
  }
  EXPECT_GT(compared, 900);
  EXPECT_LT(worst_p, 1e-7);
  EXPECT_LT(worst_v, 0.002);  // the estimate's own error, noise-free sensors
  // The lever-arm term matters: the IMU's velocity is further off the antenna's.
  EXPECT_GT(worst_v_imu, 2.0 * worst_v);
  std::printf(
      "antenna: %d samples, position %.3g m from the estimator's, velocity %.3g m/s "
      "from the truth (IMU velocity %.3g m/s)\n",
      compared, worst_p, worst_v, worst_v_imu);
}

TEST(ExportStage, GivenRatesThenNmeaAndCanComeAtTheirRatesAndDecode) {
  ExportConfig config;
  config.nmea_rate_hz = 10.0;
  config.can_rate_hz = 25.0;
  Rig rig(config);
  for (int n = 0; n < 4000; ++n)
    rig.step();
  const ExportCounters& c = rig.stage->counters();
  ASSERT_GT(c.records, 1000u);
  // Records at 100 Hz; NMEA every tenth, CAN every fourth sample.
  EXPECT_NEAR(static_cast<double>(c.nmea_batches), static_cast<double>(c.records) / 10.0, 1.0);
  EXPECT_NEAR(static_cast<double>(c.can_frames), 6.0 * static_cast<double>(c.records) / 4.0, 6.0);
  EXPECT_EQ(c.can_frames % 6, 0u);
  // Every NMEA sentence parses (checksum, field counts) and every CAN frame decodes.
  const std::string text(rig.nmea_uart.bytes_.begin(), rig.nmea_uart.bytes_.end());
  std::size_t from = 0, sentences = 0, hdt = 0;
  while (from < text.size()) {
    const std::size_t end = text.find("\r\n", from);
    ASSERT_NE(end, std::string::npos);
    auto s = solution::nmea::parse_sentence(std::string_view(text).substr(from, end + 2 - from));
    ASSERT_TRUE(s.ok()) << s.error().message();
    hdt += s->formatter == "HDT" ? 1 : 0;
    ++sentences;
    from = end + 2;
  }
  EXPECT_EQ(sentences, 3 * c.nmea_batches);
  EXPECT_EQ(hdt, c.nmea_batches);
  hal::CanFrame f;
  nav_export::NavCanValues v;
  std::uint64_t frames = 0;
  while (rig.rx->receive(f, 0).ok()) {
    ASSERT_TRUE(nav_export::decode_can_frame(f, config.can, &v).ok());
    ++frames;
  }
  EXPECT_EQ(frames, c.can_frames);
  EXPECT_EQ(v.seen, 0x3f);
  // The last CAN group carries the state of the record with its sequence.
  std::size_t offset = 0;
  bool found = false;
  while (offset < rig.record_uart.bytes_.size()) {
    auto d = nav_export::decode_record(std::span(rig.record_uart.bytes_).subspan(offset));
    ASSERT_TRUE(d.ok()) << d.error().message();
    offset += d->bytes;
    if ((d->state.sequence & 0xffffU) != static_cast<std::uint32_t>(v.sequence))
      continue;
    found = true;
    EXPECT_NEAR(v.lat_deg, d->state.lat_deg, 0.5e-7 + 1e-12);
    EXPECT_NEAR(v.lon_deg, d->state.lon_deg, 0.5e-7 + 1e-12);
    EXPECT_NEAR(v.height_m, d->state.height_m, 0.5e-3 + 1e-9);
    EXPECT_NEAR(v.vel_north_m_s, d->state.vel_ned_m_s[0], 0.005 + 1e-6);
    EXPECT_EQ(v.status, static_cast<double>(d->state.status));
  }
  EXPECT_TRUE(found);
}

TEST(ExportStage, GivenTheSteadyStateThenASampleThroughTheWholeStageAllocatesNothing) {
  Rig rig;
  for (int n = 0; n < 4000; ++n)
    rig.step();
  ASSERT_GT(rig.stage->counters().records, 1000u);
  // The estimator, off the measured thread's books: snapshots prepared first.
  std::vector<ImuSample> samples;
  std::vector<ins::LcSnapshot> snaps;
  for (int j = 0; j < 100; ++j) {
    const ImuSample s = sample_at(rig.traj, rig.k + j);
    ASSERT_TRUE(rig.lc->add_imu(s).ok());
    ins::LcSnapshot snap;
    ASSERT_TRUE(rig.lc->snapshot(&snap));
    samples.push_back(s);
    snaps.push_back(snap);
  }
  const std::uint64_t records_before = rig.stage->counters().records;
  const std::uint64_t frames_before = rig.stage->counters().can_frames;
  alloc::Mark mark;
  for (std::size_t j = 0; j < samples.size(); ++j) {
    if (j % 10 == 0)
      rig.handover.publish(snaps[j]);
    ASSERT_TRUE(rig.ring.try_push(samples[j]));
    ASSERT_TRUE(rig.clock.advance_to(samples[j].t.ns() + 500'000).ok());
    ASSERT_EQ(rig.stage->drain(), 1u);
  }
  EXPECT_EQ(mark.thread_allocations(), 0u);
  EXPECT_EQ(rig.stage->counters().records - records_before, 100u);
  EXPECT_GT(rig.stage->counters().can_frames, frames_before);
}

TEST(ExportStage, GivenFailingSinksAndNoGpsTimeThenErrorsAreCountedAndExportGoesOn) {
  ExportConfig config;
  config.nmea_rate_hz = 10.0;
  Rig rig(config);
  BufferUart failing(16, true);
  auto created = ExportStage::create(config, rig.ring, rig.ready, nullptr, rig.handover, rig.clock,
                                     ExportSinks{&failing, &failing, nullptr});
  ASSERT_TRUE(created.ok());
  rig.stage = std::move(*created);  // no GPS time set
  for (int n = 0; n < 3500; ++n)
    rig.step();
  const ExportCounters& c = rig.stage->counters();
  EXPECT_EQ(c.records, 0u);
  EXPECT_GT(c.record_sink_errors, 500u);
  EXPECT_EQ(c.record_sink_errors + c.no_state, 3500u);
  EXPECT_EQ(c.nmea_batches, 0u);
  EXPECT_NEAR(static_cast<double>(c.nmea_skipped), static_cast<double>(c.record_sink_errors) / 10.0,
              1.0);
  EXPECT_FALSE(rig.stage->last_state().gps_time_valid);
  ExportConfig bad;
  bad.can.id_base = 0x7fb;
  EXPECT_FALSE(
      ExportStage::create(bad, rig.ring, rig.ready, nullptr, rig.handover, rig.clock, {}).ok());
}

TEST(ExportStage, GivenAnEstimatorThatStallsThenSamplesAreCountedStaleAndTheNextSnapshotTakesOver) {
  Rig rig;
  for (int n = 0; n < 4000; ++n)
    rig.step();
  ASSERT_EQ(rig.stage->counters().stale_samples, 0u);
  const std::uint64_t records = rig.stage->counters().records;
  rig.publish = false;  // 2 s without a snapshot: the export carries on from the old base
  for (int n = 0; n < 200; ++n)
    rig.step();
  const ExportCounters& c = rig.stage->counters();
  EXPECT_EQ(c.records - records, 200u);
  EXPECT_GT(c.stale_samples, 100u);
  EXPECT_GT(c.max_snapshot_age_ns, 1'900'000'000);
  const std::uint64_t stale = c.stale_samples;
  rig.publish = true;
  for (int n = 0; n < 10; ++n)
    rig.step();
  EXPECT_EQ(rig.stage->counters().stale_samples, stale);  // a fresh base again
  EXPECT_EQ(rig.stage->counters().snapshots_refused, 0u);
  ins::LcOutput o;
  ASSERT_TRUE(rig.lc->latest(&o));
  const nav_export::NavExportState& r = rig.stage->last_state();
  const Eigen::Vector3d p =
      geodetic_to_ecef(Geodetic{r.lat_deg * kDegToRad, r.lon_deg * kDegToRad, r.height_m});
  EXPECT_LT((p - o.state.p_m).norm(), 1e-7);
}

TEST(ExportStage, GivenTheSimulatedUartAsRecordSinkThenItsBytesAreTheRecordsInOrder) {
  Rig rig;
  sim::SimUart uart("export_uart", rig.clock, 921600);
  auto created = ExportStage::create(ExportConfig{}, rig.ring, rig.ready, nullptr, rig.handover,
                                     rig.clock, ExportSinks{&uart, nullptr, nullptr});
  ASSERT_TRUE(created.ok());
  rig.stage = std::move(*created);
  for (int n = 0; n < 3500; ++n)
    rig.step();
  const std::vector<std::uint8_t> bytes = uart.written();
  ASSERT_EQ(bytes.size(), rig.stage->counters().records * nav_export::kRecordBytes);
  std::uint32_t expected = 0;
  for (std::size_t off = 0; off < bytes.size(); off += nav_export::kRecordBytes) {
    auto d = nav_export::decode_record(std::span(bytes).subspan(off));
    ASSERT_TRUE(d.ok()) << d.error().message();
    EXPECT_EQ(d->state.sequence, expected++);
  }
  EXPECT_GT(expected, 500u);
}

// The sinks gici-fw opens in a simulated run: the record and NMEA UARTs with
// a reserved transmit store and the CAN bus keeping every frame sent.
TEST(ExportStage,
     GivenTheFirmwaresSimulatedSinksThenTheSteadyStateAllocatesNothingAndAFullStoreIsCounted) {
  Rig rig;
  sim::SimUart record("export_uart", rig.clock, 921600);
  sim::SimUart nmea("nmea_uart", rig.clock, 115200);
  sim::SimCanBus bus("can", rig.clock);
  // Room for 3000 records, and NMEA and CAN for the whole run.
  ASSERT_TRUE(record.reserve_transmit(3000 * nav_export::kRecordBytes).ok());
  ASSERT_TRUE(nmea.reserve_transmit(1u << 20).ok());
  ASSERT_TRUE(bus.capture(40000).ok());
  EXPECT_FALSE(record.reserve_transmit(0).ok());
  EXPECT_FALSE(bus.capture(0).ok());
  std::unique_ptr<hal::CanBus> tx = bus.open_endpoint();
  auto created = ExportStage::create(ExportConfig{}, rig.ring, rig.ready, nullptr, rig.handover,
                                     rig.clock, ExportSinks{&record, &nmea, tx.get()});
  ASSERT_TRUE(created.ok());
  rig.stage = std::move(*created);
  rig.stage->set_gps_minus_board_ns(GpsTime::from_week_tow_ns(2345, 100'000'000'000'000).ns());
  for (int n = 0; n < 4000; ++n)
    rig.step();
  ASSERT_GT(rig.stage->counters().records, 1000u);
  // The estimator, off the measured thread's books: snapshots prepared first.
  std::vector<ImuSample> samples;
  std::vector<ins::LcSnapshot> snaps;
  for (int j = 0; j < 200; ++j) {
    const ImuSample s = sample_at(rig.traj, rig.k + j);
    ASSERT_TRUE(rig.lc->add_imu(s).ok());
    ins::LcSnapshot snap;
    ASSERT_TRUE(rig.lc->snapshot(&snap));
    samples.push_back(s);
    snaps.push_back(snap);
  }
  const ExportCounters before = rig.stage->counters();
  alloc::Mark mark;
  for (std::size_t j = 0; j < samples.size(); ++j) {
    if (j % 10 == 0)
      rig.handover.publish(snaps[j]);
    ASSERT_TRUE(rig.ring.try_push(samples[j]));
    ASSERT_TRUE(rig.clock.advance_to(samples[j].t.ns() + 500'000).ok());
    ASSERT_EQ(rig.stage->drain(), 1u);
  }
  EXPECT_EQ(mark.thread_allocations(), 0u);
  const ExportCounters& after = rig.stage->counters();
  EXPECT_EQ(after.records - before.records, 200u);
  EXPECT_EQ(after.nmea_batches - before.nmea_batches, 20u) << "10 Hz over 2 s";
  EXPECT_EQ(after.can_frames - before.can_frames, 600u) << "50 Hz x 6 frames over 2 s";
  EXPECT_EQ(bus.captured().size(), after.can_frames);
  EXPECT_EQ(nmea.transmit_dropped(), 0u);
  rig.k += static_cast<int>(samples.size());  // the estimator has had those samples
  // Past the reserved store: the writes fail, are counted by the stage and
  // by the device, and the export goes on.
  for (int n = 0; n < 2000; ++n)
    rig.step();
  const ExportCounters& full = rig.stage->counters();
  EXPECT_EQ(full.records, 3000u);
  EXPECT_GT(full.record_sink_errors, 0u);
  EXPECT_EQ(record.transmit_dropped(), full.record_sink_errors * nav_export::kRecordBytes);
  EXPECT_EQ(record.written().size(), 3000 * nav_export::kRecordBytes);
  EXPECT_EQ(full.can_sink_errors, 0u);
}

TEST(ExportStage, GivenTheExportThreadThenItSleepsOnTheSignalAndDrainsEverySample) {
  Rig rig;
  // Estimator and producer on this thread, the stage on its own.
  std::atomic<bool> done{false};
  std::thread exporter([&] { rig.stage->run(done); });
  int pushed = 0;
  for (int n = 0; n < 4000; ++n) {
    const ImuSample s = sample_at(rig.traj, n);
    ASSERT_TRUE(rig.lc->add_imu(s).ok());
    if (n % 25 == 0) {
      ASSERT_TRUE(rig.lc->add_gnss(fix_at(rig.traj, n * 0.01)).ok());
    }
    ins::LcSnapshot snap;
    if (rig.lc->snapshot(&snap))
      rig.handover.publish(snap);
    while (!rig.ring.try_push(s))
      std::this_thread::yield();
    rig.ready.notify();
    ++pushed;
  }
  done.store(true);
  rig.ready.notify();
  exporter.join();
  const ExportCounters& c = rig.stage->counters();
  EXPECT_EQ(c.samples, static_cast<std::uint64_t>(pushed));
  EXPECT_GT(c.records, 1000u);
  EXPECT_EQ(c.records + c.no_state + c.samples_refused, c.samples);
  EXPECT_EQ(c.snapshots_refused, 0u);
  // A snapshot read late is replayed; the base is never older than the history.
  EXPECT_LT(c.max_snapshot_age_ns, 2'000'000'000);
}

TEST(LatencyHistogram, GivenLatenciesThenBinsQuantilesAndMaximumFollow) {
  LatencyHistogram h;
  h.add(500);            // < 1 us: bin 0
  h.add(1'500);          // 1 us: bin 1 [1, 2)
  h.add(3'000);          // 3 us: bin 2 [2, 4)
  h.add(100'000);        // 100 us: bin 7 [64, 128)
  h.add(5'000'000'000);  // 5 s: last bin
  EXPECT_EQ(h.count(), 5u);
  EXPECT_EQ(h.bins()[0], 1u);
  EXPECT_EQ(h.bins()[1], 1u);
  EXPECT_EQ(h.bins()[2], 1u);
  EXPECT_EQ(h.bins()[7], 1u);
  EXPECT_EQ(h.bins()[LatencyHistogram::kBins - 1], 1u);
  EXPECT_EQ(h.max_ns(), 5'000'000'000);
  EXPECT_EQ(h.quantile_upper_us(0.5), 4.0);
  EXPECT_EQ(h.quantile_upper_us(0.8), 128.0);
  EXPECT_TRUE(std::isinf(h.quantile_upper_us(1.0)));
}

}  // namespace
}  // namespace gici::fw
