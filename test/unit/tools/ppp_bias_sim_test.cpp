// PPP with satellite signal biases (gici-pos --bias, tools/pos) and PPP-TC
// with SSR (--mode ppp-tc --ssr) on the scenario simulator.
//
// Simulated: the thirty-minute open-sky city drive of ppp_tc_sim_test.cpp
// (host/sim/scenario: the real GPS satellites of rtk-kamakura/SEPT2650.21P,
// L1/L2 code and phase with integer ambiguities, Klobuchar ionosphere,
// troposphere, receiver clock, noise, multipath, slips, the broadcast TGD in
// the code, a BMI088-class IMU; SP3 and clock files of the orbits and clocks
// it used). On top of that, here: per GPS satellite and signal a seeded code
// bias (uniform within +-1.5 m, about +-5 ns, whole mm) and phase bias
// (uniform within +-0.5 cycle, whole 0.001 cycle) added to every observation
// of the simulated RINEX file, and the Bias-SINEX OSB file of them written
// with products::write_bias_sinex_file. The code OSB is the whole satellite
// code bias relative to the clock product: the added bias plus the
// broadcast group delay c gd_f the simulator puts in the code.
#include <gtest/gtest.h>
#include <unistd.h>

#include <Eigen/Core>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <memory>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "../../support/gici_test_emulator.hpp"
#include "gici/core/alloc_counter.hpp"
#include "gici/core/constants.hpp"
#include "gici/core/geodesy.hpp"
#include "gici/core/signal_biases.hpp"
#include "gici/estimator/gnss/ephemeris_store.hpp"
#include "gici/estimator/gnss/satellite_states.hpp"
#include "gici/estimator/gnss/ssr_generator.hpp"
#include "gici/products/bias_sinex.hpp"
#include "gici/products/clock_file.hpp"
#include "gici/products/sp3.hpp"
#include "gici/rinex/nav_reader.hpp"
#include "gici/rinex/obs_reader.hpp"
#include "gici/rinex/writer.hpp"
#include "gici/rtcm3/encode.hpp"
#include "gici/scenario/scenario.hpp"
#include "gici/solution/pos_file.hpp"
#include "lc_pipeline.hpp"
#include "pos_pipeline.hpp"

namespace gici {
namespace {

std::string nav_file() {
  return std::string(GICI_SHARED_DATA_DIR) + "/rtk-kamakura/SEPT2650.21P";
}

// Positions of a .pos file by time (ms).
using Track = std::map<std::int64_t, Eigen::Vector3d>;
Track read_track(const std::string& path) {
  Track out;
  auto sol = solution::read_pos_file(path);
  if (!sol.ok()) {
    ADD_FAILURE() << sol.error().message();
    return out;
  }
  for (const NavSolution& s : sol->solutions)
    out[s.time.ns() / 1'000'000] = s.position_ecef_m;
  return out;
}

// 3D RMS of a - b over their common epochs at or after `from_ms`.
double rms_3d(const Track& a, const Track& b, std::int64_t from_ms = 0) {
  double sq = 0.0;
  int n = 0;
  for (const auto& [t, p] : a) {
    const auto it = b.find(t);
    if (t < from_ms || it == b.end())
      continue;
    sq += (p - it->second).squaredNorm();
    ++n;
  }
  return n > 100 ? std::sqrt(sq / n) : 1e9;
}

struct Biases {
  double code_m = 0.0;
  double phase_cycles = 0.0;
};

class PppBiasSimulated : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    if (!std::filesystem::exists(nav_file()))
      return;
    dir_ = (std::filesystem::temp_directory_path() /
            ("gici_ppp_bias_sim_" + std::to_string(::getpid())))
               .string();
    auto loaded = scenario::load_scenario_yaml(std::string(GICI_SOURCE_DIR) +
                                               "/tools/bench/scenarios/city-30min.yaml");
    ASSERT_TRUE(loaded.ok()) << loaded.error().message();
    loaded->nav_file = nav_file();
    auto profile = scenario::scene_profile("open-sky");
    ASSERT_TRUE(profile.ok());
    loaded->scene = *profile;
    config_ = std::make_unique<scenario::ScenarioConfig>(*loaded);
    auto sim = scenario::run_scenario(*config_, dir_);
    ASSERT_TRUE(sim.ok()) << sim.error().message();
    ASSERT_TRUE(add_biases());
    auto ran = pos::run(options(false, "unbiased.pos"));
    ASSERT_TRUE(ran.ok()) << ran.error().message();
    unbiased_ = std::make_unique<Track>(read_track(dir_ + "/unbiased.pos"));
    truth_ = std::make_unique<Track>(read_track(dir_ + "/truth.pos"));
    ready_ = true;
  }
  static void TearDownTestSuite() {
    if (!dir_.empty())
      std::filesystem::remove_all(dir_);
  }
  void SetUp() override {
    if (!ready_)
      GTEST_SKIP() << nav_file() << " is absent (or the simulation failed)";
  }

  // The broadcast group delay per GPS PRN and band, as the simulator puts it
  // in the code (one value per satellite over the drive).
  static bool group_delays(std::map<std::pair<int, int>, double>& gd_s) {
    auto nav = rinex::read_nav_file(dir_ + "/nav.rnx");
    if (!nav.ok()) {
      ADD_FAILURE() << nav.error().message();
      return false;
    }
    for (const KeplerEphemeris& e : nav->data.kepler) {
      if (e.sat.system != GnssSystem::kGps)
        continue;
      for (int band : {1, 2, 5}) {
        const double g = gnss::broadcast_group_delay_s(e, band);
        const auto [it, inserted] = gd_s.emplace(std::make_pair(e.sat.prn, band), g);
        if (!inserted && it->second != g) {
          ADD_FAILURE() << "G" << e.sat.prn << ": the TGD changes between ephemerides";
          return false;
        }
      }
    }
    return true;
  }

  // rover_biased.obs (rover.obs + the seeded biases), sim.bsx (their OSBs)
  // and sim_no_l2w_g{prn}.bsx (the same without one satellite's L2W OSB).
  static bool add_biases() {
    std::map<std::pair<int, int>, double> gd_s;
    if (!group_delays(gd_s))
      return false;
    auto reader = rinex::ObsReader::open(dir_ + "/rover.obs");
    if (!reader.ok()) {
      ADD_FAILURE() << reader.error().message();
      return false;
    }
    auto writer = rinex::ObsWriter::create(dir_ + "/rover_biased.obs", (*reader)->header());
    if (!writer.ok()) {
      ADD_FAILURE() << writer.error().message();
      return false;
    }
    std::mt19937_64 rng(20261217);
    std::uniform_real_distribution<double> unit(-1.0, 1.0);
    std::map<std::pair<int, SignalCode>, Biases> biases;  // (PRN, signal), first seen first drawn
    auto epoch = std::make_unique<ObsEpoch>();
    for (;;) {
      auto more = (*reader)->read_epoch(*epoch);
      if (!more.ok()) {
        ADD_FAILURE() << more.error().message();
        return false;
      }
      if (!*more)
        break;
      for (SatObs& sat : epoch->view()) {
        if (sat.sat.system != GnssSystem::kGps)
          continue;
        for (SignalObs& s : sat.view()) {
          auto [it, inserted] = biases.try_emplace({sat.sat.prn, s.code});
          if (inserted) {
            it->second.code_m = std::round(1500.0 * unit(rng)) / 1000.0;
            it->second.phase_cycles = std::round(500.0 * unit(rng)) / 1000.0;
          }
          if (s.has(SignalObs::kHasCode))
            s.pseudorange_m += it->second.code_m;
          if (s.has(SignalObs::kHasPhase))
            s.carrier_cycles += it->second.phase_cycles;
        }
      }
      if (!(*writer)->write_epoch(*epoch).ok())
        return false;
    }
    if (!(*writer)->close().ok())
      return false;
    missing_prn_ = biases.begin()->first.first;
    SignalBiasSet all, without;
    for (const auto& [key, b] : biases) {
      const SatId sat{GnssSystem::kGps, static_cast<std::uint8_t>(key.first)};
      SignalBias osb;
      osb.kind = BiasKind::kOsb;
      osb.system = GnssSystem::kGps;
      osb.sat = sat;
      osb.start = config_->start - Duration::from_hours(1);
      osb.end = config_->start + Duration::from_days(1);
      osb.obs1 = ObservationType{ObservationKind::kCode, key.second};
      const auto gd = gd_s.find({key.first, key.second.band});
      osb.value = 1e9 * (b.code_m / kSpeedOfLight_m_s + (gd != gd_s.end() ? gd->second : 0.0));
      all.add(osb);
      without.add(osb);
      osb.obs1.kind = ObservationKind::kPhase;
      osb.unit = BiasUnit::kCycles;
      osb.value = b.phase_cycles;
      all.add(osb);
      if (!(key.first == missing_prn_ && key.second == SignalCode{2, 'W'}))
        without.add(osb);
    }
    all.finalize();
    without.finalize();
    return products::write_bias_sinex_file(dir_ + "/sim.bsx", all, "SIM", config_->start).ok() &&
           products::write_bias_sinex_file(dir_ + "/sim_missing.bsx", without, "SIM",
                                           config_->start)
               .ok();
  }

  static pos::PosOptions options(bool biased, const std::string& out) {
    pos::PosOptions o;
    o.mode = pos::Mode::kPpp;
    o.inputs = {dir_ + (biased ? "/rover_biased.obs" : "/rover.obs"), dir_ + "/nav.rnx"};
    o.sp3 = {dir_ + "/sim.sp3"};
    o.clock = {dir_ + "/sim.clk"};
    o.missing_antenna = gnss::MissingAntenna::kNoOffset;
    o.spp.systems.fill(false);
    o.spp.systems[static_cast<std::size_t>(GnssSystem::kGps)] = true;
    o.spp.frequencies = gnss::SppFrequencies::kIonosphereFree;
    o.spp.elevation_mask_rad = 10.0 * kDegToRad;
    o.smoothing_s = 0.0;
    o.ppp.use_gps = true;
    o.ppp.use_galileo = false;
    o.ppp.elevation_mask_rad = 10.0 * kDegToRad;
    o.ppp.solid_tide = false;
    o.ppp.windup = false;
    o.output = dir_ + "/" + out;
    return o;
  }

  static std::uint64_t n(const std::array<std::uint64_t, gnss::kNumBiasApplied>& a,
                         gnss::BiasApplied k) {
    return a[static_cast<std::size_t>(k)];
  }

  static inline std::string dir_;
  static inline std::unique_ptr<scenario::ScenarioConfig> config_;
  static inline std::unique_ptr<Track> unbiased_;
  static inline std::unique_ptr<Track> truth_;
  static inline int missing_prn_ = 0;
  static inline bool ready_ = false;
};

TEST_F(PppBiasSimulated,
       GivenBiasedObservationsWhenTheirBiasSinexIsAppliedThenPppEqualsTheUnbiased) {
  pos::PosOptions o = options(true, "biased_bsx.pos");
  o.bias = {dir_ + "/sim.bsx"};
  auto ran = pos::run(o);
  ASSERT_TRUE(ran.ok()) << ran.error().message();
  const gnss::SignalBiasCounts& c = ran->ppp.biases;
  EXPECT_GT(n(c.code, gnss::BiasApplied::kOsb), 20000U);
  EXPECT_EQ(n(c.phase, gnss::BiasApplied::kOsb), n(c.code, gnss::BiasApplied::kOsb));
  EXPECT_EQ(n(c.code, gnss::BiasApplied::kMissing) + n(c.phase, gnss::BiasApplied::kMissing), 0U);
  EXPECT_EQ(c.satellites_left_out, 0U);
  const Track biased = read_track(o.output);
  const double diff = rms_3d(biased, *unbiased_);
  const double err_unbiased = rms_3d(*unbiased_, *truth_, 0);
  const double err_biased = rms_3d(biased, *truth_, 0);
  std::printf(
      "biased + Bias-SINEX against unbiased: 3D RMS difference %.5f m; 3D RMS error %.4f / %.4f "
      "m\n",
      diff, err_biased, err_unbiased);
  // The OSBs take off exactly what was added (whole mm, 0.001 cycle): the
  // two runs differ only by the TGD moving from the ionosphere state to the
  // correction.
  // Measured 0.9 mm (3D RMS error 0.394 m both).
  EXPECT_LT(diff, 0.003);
  EXPECT_NEAR(err_biased, err_unbiased, 0.003);
}

TEST_F(PppBiasSimulated, GivenBiasedObservationsWithoutTheirBiasSinexThenPppIsClearlyWorse) {
  const pos::PosOptions o = options(true, "biased.pos");
  auto ran = pos::run(o);
  ASSERT_TRUE(ran.ok()) << ran.error().message();
  const Track biased = read_track(o.output);
  // After the first ten minutes (float PPP converging).
  const std::int64_t from = (config_->start + Duration::from_seconds(600)).ns() / 1'000'000;
  const double err_biased = rms_3d(biased, *truth_, from);
  const double err_unbiased = rms_3d(*unbiased_, *truth_, from);
  std::printf("3D RMS error after 600 s: biased without Bias-SINEX %.4f m, unbiased %.4f m\n",
              err_biased, err_unbiased);
  // Measured 0.434 m against 0.148 m: the code biases (up to 1.5 m per
  // signal, a few metres in the ionosphere-free code) pull the float
  // solution the phase has not yet pinned down.
  EXPECT_GT(err_biased, 2.5 * err_unbiased);
}

TEST_F(PppBiasSimulated, GivenPhaseOsbsWhenPppArRunsOnTheBiasedDataThenItFixesAsOnTheUnbiased) {
  pos::PosOptions ar = options(false, "ar.pos");
  ar.ppp.ambiguity_resolution = true;
  auto plain = pos::run(ar);
  ASSERT_TRUE(plain.ok()) << plain.error().message();
  pos::PosOptions ar_bsx = options(true, "ar_bsx.pos");
  ar_bsx.ppp.ambiguity_resolution = true;
  ar_bsx.bias = {dir_ + "/sim.bsx"};
  // Allocations inside the filter's update (biases and AR), after the first epoch.
  alloc::Mark mark;
  int epochs = 0;
  std::uint64_t allocations = 0;
  ar_bsx.before_ppp_epoch = [&](GpsTime, const gnss::SppSolution&) -> Status {
    mark.reset();
    return Status::success();
  };
  ar_bsx.after_ppp_epoch = [&](const gnss::PppSolution&) {
    if (epochs++ > 0)
      allocations += mark.thread_allocations();
  };
  auto with_bsx = pos::run(ar_bsx);
  ASSERT_TRUE(with_bsx.ok()) << with_bsx.error().message();
  const Track a = read_track(ar.output);
  const Track b = read_track(ar_bsx.output);
  const std::int64_t from = (config_->start + Duration::from_seconds(600)).ns() / 1'000'000;
  std::printf(
      "PPP-AR fixed epochs: unbiased %lu, biased + Bias-SINEX %lu of %lu; 3D RMS error after "
      "600 s %.4f / %.4f m\n",
      static_cast<unsigned long>(plain->ppp.ar_fixed),
      static_cast<unsigned long>(with_bsx->ppp.ar_fixed),
      static_cast<unsigned long>(with_bsx->ppp.solved), rms_3d(a, *truth_, from),
      rms_3d(b, *truth_, from));
  // Measured: 1381 fixed epochs of 1817 both, 0.018 m both.
  ASSERT_GT(plain->ppp.ar_fixed, 500U);
  EXPECT_NEAR(static_cast<double>(with_bsx->ppp.ar_fixed), static_cast<double>(plain->ppp.ar_fixed),
              0.02 * static_cast<double>(plain->ppp.ar_fixed));
  EXPECT_EQ(with_bsx->ppp.ar_guard_refused, 0U);
  EXPECT_LT(rms_3d(b, *truth_, from), 0.02);
  ASSERT_TRUE(alloc::hook_installed());
  EXPECT_EQ(allocations, 0U) << "PppSolver::update with biases allocated over " << epochs
                             << " epochs";
}

TEST_F(PppBiasSimulated, GivenABiasSinexWithoutOneSatellitesL2wOsbThenThatSatelliteIsLeftOut) {
  pos::PosOptions o = options(true, "missing.pos");
  o.bias = {dir_ + "/sim_missing.bsx"};
  auto ran = pos::run(o);
  ASSERT_TRUE(ran.ok()) << ran.error().message();
  const gnss::SignalBiasCounts& c = ran->ppp.biases;
  std::printf("G%02d without its L2W OSB: %lu satellite-epochs left out\n", missing_prn_,
              static_cast<unsigned long>(c.satellites_left_out));
  // Measured 1817: G05 is up the whole drive.
  EXPECT_GT(c.satellites_left_out, 100U);
  EXPECT_EQ(n(c.phase, gnss::BiasApplied::kMissing), c.satellites_left_out);
  EXPECT_EQ(n(c.code, gnss::BiasApplied::kMissing), 0U);
  const std::string summary = pos::format_summary(*ran, o);
  EXPECT_NE(summary.find("satellite-epochs left out (a missing bias) " +
                         std::to_string(c.satellites_left_out)),
            std::string::npos)
      << summary;
}

TEST_F(PppBiasSimulated, GivenABadBiasFileOrABiasOutsidePppWhenRunThenTheErrorSaysWhy) {
  // The first record (line 8) with the unit "m": an error naming the file and the line.
  std::ifstream in(dir_ + "/sim.bsx");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::size_t at = text.find(" ns   ");
  ASSERT_NE(at, std::string::npos);
  text.replace(at, 6, " m    ");
  const std::string bad = dir_ + "/bad_unit.bsx";
  std::ofstream(bad) << text;
  pos::PosOptions o = options(true, "bad.pos");
  o.bias = {bad};
  auto ran = pos::run(o);
  ASSERT_FALSE(ran.ok());
  EXPECT_EQ(ran.error().message(), bad + ":8: unknown unit 'm' (ns, cyc)");
  // Not for SPP, and not with SSR (the stream's own biases match its clocks).
  pos::PosOptions spp = options(true, "spp.pos");
  spp.mode = pos::Mode::kSpp;
  spp.sp3.clear();
  spp.clock.clear();
  spp.bias = {dir_ + "/sim.bsx"};
  auto refused = pos::run(spp);
  ASSERT_FALSE(refused.ok());
  EXPECT_EQ(refused.error().message(), "--bias is for --mode ppp and ppp-tc");
  pos::PosOptions with_ssr = options(true, "ssr.pos");
  with_ssr.sp3.clear();
  with_ssr.clock.clear();
  with_ssr.ssr = {dir_ + "/sim.bsx"};
  with_ssr.bias = {dir_ + "/sim.bsx"};
  refused = pos::run(with_ssr);
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.error().message().find("--bias with --ssr"), std::string::npos)
      << refused.error().message();
}

// SSR generated every 5 s from the simulator's SP3 and clock files (as
// gici-ssr writes it): PPP-TC on broadcast + SSR against PPP-TC on SP3.
bool write_ssr_file(const std::string& dir, GpsTime from, double duration_s,
                    const std::string& path) {
  PreciseOrbit orbit;
  PreciseClock clock;
  if (!products::read_sp3_file(dir + "/sim.sp3", orbit).ok() ||
      !products::read_clock_file(dir + "/sim.clk", clock).ok())
    return false;
  orbit.finalize();
  clock.finalize();
  auto nav = rinex::read_nav_file(dir + "/nav.rnx");
  if (!nav.ok())
    return false;
  gnss::EphemerisStore store(256);
  store.add_all(nav->data);
  const gnss::PreciseStates precise(orbit, &clock, nullptr, &store,
                                    {gnss::MissingAntenna::kNoOffset, 0.01});
  gnss::SsrGenerator generator(store, precise);
  std::ofstream out(path, std::ios::binary);
  auto message = std::make_unique<SsrMessage>();
  rtcm3::EncodedMessage encoded;
  std::array<std::uint8_t, rtcm3::kMaxFrameBytes> frame{};
  for (double t = -30.0; t < duration_s + 30.0; t += 5.0) {
    if (!generator.combined(GnssSystem::kGps, from + Duration::from_seconds(t), *message).ok() ||
        !rtcm3::encode_ssr(*message, encoded).ok())
      return false;
    auto n = rtcm3::frame_message(encoded.payload(), frame);
    if (!n.ok())
      return false;
    out.write(reinterpret_cast<const char*>(frame.data()), static_cast<std::streamsize>(*n));
  }
  return static_cast<bool>(out);
}

TEST_F(PppBiasSimulated, GivenSsrFromTheSimulatorsProductsWhenPppTcRunsThenItEqualsTheSp3Run) {
  const std::string ssr_file = dir_ + "/sim.rtcm3";
  const double duration_s = (truth_->rbegin()->first - truth_->begin()->first) / 1000.0;
  ASSERT_TRUE(write_ssr_file(dir_, config_->start, duration_s, ssr_file));
  pos::LcOptions tc;
  tc.coupling = pos::Coupling::kPppTight;
  tc.spp = options(false, "unused.pos");
  tc.imu = dir_ + "/imu.csv";
  tc.output = dir_ + "/ppp_tc_sp3.pos";
  tc.lc.lever_arm_body_m = config_->lever_arm_b_m;
  auto sp3_run = pos::run_lc(tc);
  ASSERT_TRUE(sp3_run.ok()) << sp3_run.error().message();
  pos::LcOptions tc_ssr = tc;
  tc_ssr.spp.sp3.clear();
  tc_ssr.spp.clock.clear();
  tc_ssr.spp.ssr = {ssr_file};
  tc_ssr.output = dir_ + "/ppp_tc_ssr.pos";
  auto ssr_run = pos::run_lc(tc_ssr);
  ASSERT_TRUE(ssr_run.ok()) << ssr_run.error().message();
  EXPECT_GT(ssr_run->rtk.ppp.motion_predicted, 1000U);
  EXPECT_EQ(ssr_run->rtk.ppp.no_state, sp3_run->rtk.ppp.no_state);
  EXPECT_FALSE(ssr_run->rtk.ssr_line.empty());
  const Track a = read_track(tc.output);
  const Track b = read_track(tc_ssr.output);
  ASSERT_GT(b.size(), 1000U);
  const double diff = rms_3d(a, b);
  std::printf("PPP-TC broadcast + SSR against SP3: 3D RMS difference %.4f m over %zu epochs\n",
              diff, b.size());
  // Measured 2.3 mm: the SSR orbit/clock corrections (1 mm, 0.1 mm
  // resolution) of the SP3/clock files interpolated against the broadcast
  // orbits the simulator used.
  EXPECT_LT(diff, 0.01);

  // The command line: --mode ppp-tc with --ssr reaches the same pipeline
  // (without the corrections it would refuse to run: no orbits and clocks).
  // With the command's defaults for what options() sets explicitly (e.g.
  // the SPP frequencies) it agrees to millimetres (measured 2.1 mm), not
  // bit for bit.
  const std::string cli_out = dir_ + "/ppp_tc_ssr_cli.pos";
  const std::string cmd = test::emulator_prefix() + std::string(GICI_BINARY_DIR) +
                          "/tools/pos/gici-pos -q --mode ppp-tc --systems G --elevation-mask 10 "
                          "--no-solid-tide --no-windup --missing-sat-antenna com --smoothing 0 "
                          "--imu " +
                          dir_ + "/imu.csv --lever-arm 0.4,0,-1.1 --ssr " + ssr_file + " -o " +
                          cli_out + " " + dir_ + "/rover.obs " + dir_ + "/nav.rnx";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  const Track c = read_track(cli_out);
  ASSERT_EQ(c.size(), b.size());
  EXPECT_LT(rms_3d(c, b), 0.01);
}

}  // namespace
}  // namespace gici
