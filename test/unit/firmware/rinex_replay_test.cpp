// RINEX -> OEM4 bytes -> framer + decoder round trip of the hardware-in-loop
// GNSS replay, on the real rtk-kamakura files.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "gici/core/geodesy.hpp"
#include "gici/drivers/tersus/oem4_decoder.hpp"
#include "gici/drivers/tersus/oem4_framer.hpp"
#include "gici/drivers/tersus/oem4_logs.hpp"
#include "gici/replay/rinex_replay.hpp"
#include "gici/rinex/obs_reader.hpp"

namespace gici::replay {
namespace {

const std::string kDir = std::string(GICI_SHARED_DATA_DIR) + "/rtk-kamakura";

#define REQUIRE_KAMAKURA()                                               \
  if (!std::filesystem::exists(kDir + "/SEPT265G.21O")) {                \
    GTEST_SKIP() << "real data folder absent: " << kDir << " not found"; \
  }

struct Collector final : drivers::tersus::Oem4LogHandler {
  void on_observations(const ObsEpoch& epoch, const drivers::tersus::Oem4Frame&) override {
    epochs.push_back(std::make_unique<ObsEpoch>(epoch));
  }
  void on_kepler_ephemeris(const KeplerEphemeris& eph, const drivers::tersus::Oem4Frame&) override {
    kepler.push_back(eph);
  }
  void on_iono_utc(const IonoUtcParams& p, const drivers::tersus::Oem4Frame&) override { iono = p; }
  std::vector<std::unique_ptr<ObsEpoch>> epochs;
  std::vector<KeplerEphemeris> kepler;
  IonoUtcParams iono;
};

TEST(RinexReplay, GivenTheKamakuraRoverWhenEncodedAndDecodedThenEveryEpochComesBackExactly) {
  REQUIRE_KAMAKURA();
  RinexReplayStats stats;
  auto plan = plan_rinex_replay(kDir + "/SEPT265G.21O", {kDir + "/SEPT2650.21P"},
                                RinexReplayOptions{}, &stats);
  ASSERT_TRUE(plan.ok()) << plan.error().message();
  EXPECT_EQ(stats.epochs, 360u);
  EXPECT_EQ(plan->bursts.size(), 360u);
  EXPECT_TRUE(stats.ionutc);
  EXPECT_GT(stats.ephemerides, 20u);
  // One burst per second of GPS time, 20 ms after the epoch.
  EXPECT_EQ(plan->bursts[0].t_ns, 1'020'000'000);
  EXPECT_EQ(plan->bursts[359].t_ns, 1'020'000'000 + 359'000'000'000);

  Collector got;
  drivers::tersus::Oem4Decoder decoder(got);
  drivers::tersus::Oem4Framer framer;
  framer.feed(plan->bytes, decoder);
  framer.finish(decoder);
  EXPECT_EQ(framer.stats().frames, plan->frames);
  EXPECT_EQ(framer.stats().dropped_bytes(), 0u);
  ASSERT_EQ(got.epochs.size(), 360u);
  EXPECT_EQ(got.kepler.size(), stats.ephemerides);
  ASSERT_TRUE(got.iono.gps_klobuchar.has_value());

  auto reader = rinex::ObsReader::open(kDir + "/SEPT265G.21O");
  ASSERT_TRUE(reader.ok());
  ObsEpoch want;
  std::uint64_t compared = 0;
  std::uint64_t missing = 0;
  double worst_doppler_rel = 0.0;
  for (std::size_t e = 0; e < got.epochs.size(); ++e) {
    auto more = (*reader)->read_epoch(want);
    ASSERT_TRUE(more.ok() && *more);
    const ObsEpoch& have = *got.epochs[e];
    ASSERT_EQ(have.time, want.time) << "epoch " << e;
    for (const SatObs& ws : want.view()) {
      const SatObs* hs = have.find(ws.sat);
      for (const SignalObs& w : ws.view()) {
        const SignalObs* h = hs != nullptr ? hs->find(w.code) : nullptr;
        if (h == nullptr) {
          ++missing;
          continue;
        }
        ++compared;
        if (w.has(SignalObs::kHasCode)) {
          ASSERT_TRUE(h->has(SignalObs::kHasCode));
          EXPECT_EQ(h->pseudorange_m, w.pseudorange_m);
        }
        if (w.has(SignalObs::kHasPhase)) {
          ASSERT_TRUE(h->has(SignalObs::kHasPhase));
          EXPECT_EQ(h->carrier_cycles, w.carrier_cycles);
        }
        if (w.has(SignalObs::kHasDoppler) && w.doppler_hz != 0.0) {
          worst_doppler_rel = std::max(
              worst_doppler_rel, std::abs(h->doppler_hz - w.doppler_hz) / std::abs(w.doppler_hz));
        }
        if (w.has(SignalObs::kHasCn0)) {
          EXPECT_FLOAT_EQ(h->cn0_dbhz, w.cn0_dbhz);
        }
      }
    }
  }
  EXPECT_GT(compared, 360u * 20u);
  EXPECT_EQ(missing, stats.signals_left_out);
  EXPECT_LE(worst_doppler_rel, 6e-8);  // float: 2^-24
}

// Records each epoch's RANGE log and TIME log in the order the stream carries them.
struct OrderCollector final : drivers::tersus::Oem4LogHandler {
  void on_observations(const ObsEpoch& epoch, const drivers::tersus::Oem4Frame&) override {
    ranges.push_back(epoch.time);
    previous_is_time.push_back(!logs.empty() && logs.back().first &&
                               logs.back().second == epoch.time);
    logs.emplace_back(false, epoch.time);
  }
  void on_time(const drivers::tersus::Oem4Time& time, const drivers::tersus::Oem4Frame&) override {
    ++times;
    logs.emplace_back(true, time.time);
  }
  std::vector<GpsTime> ranges;
  std::vector<bool> previous_is_time;  // by RANGE log: the TIME log of its second came just before
  std::size_t times = 0;
  std::vector<std::pair<bool, GpsTime>> logs;  // (TIME log, its time) in stream order
};

// GIVEN the Kamakura rover WHEN the epochs of 100..130 s are sent late by 0.5
// to 2.5 s THEN the plan is in time order again (bursts and bytes), each late
// epoch's TIME log goes out with it (1 s before it is still before it), the
// stream decodes whole, every epoch once, and epochs overtaken by newer ones
// are counted.
TEST(RinexReplay, GivenLateEpochsThenThePlanSendsEachWholeEpochLateAndInTimeOrder) {
  REQUIRE_KAMAKURA();
  RinexReplayOptions options;
  options.time_logs = true;
  RinexReplayStats plain_stats;
  auto plain =
      plan_rinex_replay(kDir + "/SEPT265G.21O", {kDir + "/SEPT2650.21P"}, options, &plain_stats);
  ASSERT_TRUE(plain.ok()) << plain.error().message();
  const GpsTime first = plain_stats.first_epoch;
  options.late.push_back({first + Duration::from_seconds(100.0),
                          first + Duration::from_seconds(130.0), 500'000'000, 2'500'000'000, 3});
  RinexReplayStats stats;
  auto plan = plan_rinex_replay(kDir + "/SEPT265G.21O", {kDir + "/SEPT2650.21P"}, options, &stats);
  ASSERT_TRUE(plan.ok()) << plan.error().message();
  EXPECT_EQ(stats.late_epochs, 30u);
  EXPECT_GE(stats.max_delay_ns, 1'500'000'000);
  EXPECT_LE(stats.max_delay_ns, 2'500'000'000);
  EXPECT_GE(stats.overtaken_epochs, 3u);
  EXPECT_EQ(plain_stats.overtaken_epochs, 0u);
  EXPECT_EQ(plan->bytes.size(), plain->bytes.size());
  ASSERT_EQ(plan->bursts.size(), plain->bursts.size());
  for (std::size_t i = 1; i < plan->bursts.size(); ++i) {
    EXPECT_GE(plan->bursts[i].t_ns, plan->bursts[i - 1].t_ns) << i;
    EXPECT_EQ(plan->bursts[i].offset, plan->bursts[i - 1].offset + plan->bursts[i - 1].size) << i;
  }
  OrderCollector got;
  drivers::tersus::Oem4Decoder decoder(got);
  drivers::tersus::Oem4Framer framer;
  framer.feed(plan->bytes, decoder);
  framer.finish(decoder);
  EXPECT_EQ(framer.stats().dropped_bytes(), 0u);
  ASSERT_EQ(got.ranges.size(), plain_stats.epochs);
  ASSERT_EQ(got.times, plain_stats.time_logs);
  std::size_t backwards = 0;
  for (std::size_t i = 1; i < got.ranges.size(); ++i)
    backwards += got.ranges[i] < got.ranges[i - 1] ? 1 : 0;
  EXPECT_GE(backwards, 3u) << "newer epochs overtake late ones";
  for (std::size_t i = 0; i < got.ranges.size(); ++i) {
    EXPECT_TRUE(got.previous_is_time[i])
        << "epoch " << (got.ranges[i] - first).to_seconds() << " s: its TIME log went apart";
  }
}

// GIVEN the Kamakura rover and every satellite placed 20 000 km straight up
// from the file's approximate position WHEN the antenna jumps 10 m up at
// 60 s THEN from then on every pseudorange is 10 m shorter and every carrier
// phase 10 m / wavelength smaller (the range change along the line of
// sight), the epochs before are untouched, and a jump without the
// satellites' positions is refused with the file named.
TEST(RinexReplay, GivenAnAntennaJumpThenRangesChangeAlongTheLineOfSightFromItsTimeOn) {
  REQUIRE_KAMAKURA();
  const std::string obs = kDir + "/SEPT265G.21O";
  auto reader = rinex::ObsReader::open(obs);
  ASSERT_TRUE(reader.ok());
  const auto approx = (*reader)->header().station.approx_position_ecef_m;
  ASSERT_TRUE(approx.has_value());
  const Eigen::Vector3d r((*approx)[0], (*approx)[1], (*approx)[2]);
  const Eigen::Vector3d up = rotation_ecef_to_enu(ecef_to_geodetic(r)).row(2).transpose();
  RinexReplayOptions options;
  options.max_epochs = 120;
  RinexReplayStats plain_stats;
  ASSERT_TRUE(plan_rinex_replay(obs, {kDir + "/SEPT2650.21P"}, options, &plain_stats).ok());
  options.jumps.push_back(
      {plain_stats.first_epoch + Duration::from_seconds(60.0), {0.0, 0.0, 10.0}});
  auto refused = plan_rinex_replay(obs, {kDir + "/SEPT2650.21P"}, options);
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.error().message().find("SEPT265G.21O: an antenna jump needs the satellites"),
            std::string::npos)
      << refused.error().message();
  options.satellite_position = [&](SatId, GpsTime) -> std::optional<Eigen::Vector3d> {
    return r + 2e7 * up;
  };
  RinexReplayStats stats;
  auto plan = plan_rinex_replay(obs, {kDir + "/SEPT2650.21P"}, options, &stats);
  ASSERT_TRUE(plan.ok()) << plan.error().message();
  EXPECT_GT(stats.jumped_signals, 60u * 20u);
  EXPECT_EQ(stats.jump_sats_unknown, 0u);
  Collector got;
  drivers::tersus::Oem4Decoder decoder(got);
  drivers::tersus::Oem4Framer framer;
  framer.feed(plan->bytes, decoder);
  framer.finish(decoder);
  ASSERT_EQ(got.epochs.size(), 120u);
  ObsEpoch want;
  std::size_t moved = 0, kept = 0;
  for (std::size_t e = 0; e < got.epochs.size(); ++e) {
    auto more = (*reader)->read_epoch(want);
    ASSERT_TRUE(more.ok() && *more);
    const bool after = e >= 60;
    for (const SatObs& ws : want.view()) {
      const SatObs* hs = got.epochs[e]->find(ws.sat);
      if (hs == nullptr)
        continue;
      for (const SignalObs& w : ws.view()) {
        const SignalObs* h = hs->find(w.code);
        if (h == nullptr || !w.has(SignalObs::kHasCode))
          continue;
        EXPECT_NEAR(h->pseudorange_m - w.pseudorange_m, after ? -10.0 : 0.0, 1e-6);
        if (w.has(SignalObs::kHasPhase) && h->has(SignalObs::kHasPhase)) {
          const std::optional<int> channel = ws.glonass_channel == SatObs::kNoChannel
                                                 ? std::nullopt
                                                 : std::optional<int>(ws.glonass_channel);
          auto lambda = wavelength_m(ws.sat.system, w.code.band, channel);
          ASSERT_TRUE(lambda.ok());
          EXPECT_NEAR((h->carrier_cycles - w.carrier_cycles) * *lambda, after ? -10.0 : 0.0, 1e-4);
        }
        (after ? moved : kept) += 1;
      }
    }
  }
  EXPECT_GT(moved, 60u * 20u);
  EXPECT_GT(kept, 60u * 20u);
}

TEST(RinexReplay, GivenAMissingObservationFileThenTheErrorNamesIt) {
  auto plan = plan_rinex_replay("/nonexistent/rover.obs", {}, RinexReplayOptions{});
  ASSERT_FALSE(plan.ok());
  EXPECT_NE(plan.error().message().find("/nonexistent/rover.obs"), std::string_view::npos)
      << plan.error().message();
}

TEST(RinexReplay, GivenIonUtcParametersWhenEncodedThenTheDecoderReadsThemBack) {
  IonoUtcParams p;
  KlobucharParams k;
  k.alpha = {1.1e-8, 2.2e-8, -5.9e-8, -1.2e-7};
  k.beta = {9.0e4, 1.3e5, -6.5e4, -3.9e5};
  p.gps_klobuchar = k;
  std::array<std::uint8_t, 256> frame{};
  auto n = encode_ionutc(p, GpsTime::from_week_tow(2176, 300.0), frame);
  ASSERT_TRUE(n.ok());
  Collector got;
  drivers::tersus::Oem4Decoder decoder(got);
  drivers::tersus::Oem4Framer framer;
  framer.feed(std::span<const std::uint8_t>(frame.data(), *n), decoder);
  ASSERT_TRUE(got.iono.gps_klobuchar.has_value());
  EXPECT_EQ(got.iono.gps_klobuchar->alpha, k.alpha);
  EXPECT_EQ(got.iono.gps_klobuchar->beta, k.beta);
}

}  // namespace
}  // namespace gici::replay
