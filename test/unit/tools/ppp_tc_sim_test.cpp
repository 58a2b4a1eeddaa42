// PPP and PPP tight coupling (gici-pos --mode ppp / ppp-tc, tools/pos) on the
// scenario simulator against its exact truth. The simulator
// (host/sim/scenario) drives a car with a BMI088-class IMU and receives the
// real GPS satellites of rtk-kamakura/SEPT2650.21P with code and phase on
// L1/L2, Klobuchar ionosphere (code +, phase -), Saastamoinen troposphere,
// receiver clock, noise, multipath and cycle slips; it writes the orbits and
// clocks it used as SP3 and RINEX clock files (products.hpp), which PPP reads.
// The simulator has no solid earth tide, no phase wind-up and no antenna
// offsets: PPP runs without them (--no-solid-tide --no-windup,
// --missing-sat-antenna com).
#include <gtest/gtest.h>
#include <unistd.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "gici/core/alloc_counter.hpp"
#include "gici/core/constants.hpp"
#include "gici/core/geodesy.hpp"
#include "gici/scenario/scenario.hpp"
#include "gici/solution/pos_file.hpp"
#include "lc_pipeline.hpp"
#include "pos_pipeline.hpp"

namespace gici {
namespace {

std::string nav_file() {
  return std::string(GICI_SHARED_DATA_DIR) + "/rtk-kamakura/SEPT2650.21P";
}

// Horizontal error per solution epoch: (seconds since the scenario start, m).
using Series = std::vector<std::pair<double, double>>;

Series horizontal_errors(const std::string& path, const std::string& dir, GpsTime start) {
  Series out;
  auto truth = solution::read_pos_file(dir + "/truth.pos");
  auto sol = solution::read_pos_file(path);
  if (!truth.ok() || !sol.ok()) {
    ADD_FAILURE() << (truth.ok() ? sol.error().message() : truth.error().message());
    return out;
  }
  std::map<std::int64_t, Eigen::Vector3d> ref;
  for (const NavSolution& s : truth->solutions)
    ref[s.time.ns() / 1'000'000] = s.position_ecef_m;
  for (const NavSolution& s : sol->solutions) {
    const auto it = ref.find(s.time.ns() / 1'000'000);
    if (it == ref.end())
      continue;
    const Eigen::Vector3d d =
        ecef_to_enu_vector(s.position_ecef_m - it->second, ecef_to_geodetic(it->second));
    out.emplace_back((s.time - start).to_seconds(), d.head<2>().norm());
  }
  return out;
}

// The first time in [from, to) after which the error stays below `limit`
// until `to` (nullopt: it does not).
std::optional<double> converged(const Series& e, double from, double to, double limit) {
  std::optional<double> since;
  for (const auto& [t, h] : e) {
    if (t < from || t >= to)
      continue;
    if (h >= limit)
      since.reset();
    else if (!since)
      since = t;
  }
  return since;
}

double rms(const Series& e, double from, double to) {
  double sq = 0.0;
  int n = 0;
  for (const auto& [t, h] : e) {
    if (t >= from && t < to) {
      sq += h * h;
      ++n;
    }
  }
  return n > 0 ? std::sqrt(sq / n) : 1e9;
}

std::string temp_dir(const std::string& stem) {
  return (std::filesystem::temp_directory_path() / (stem + "_" + std::to_string(::getpid())))
      .string();
}

pos::PosOptions ppp_options(const std::string& dir, const std::string& out) {
  pos::PosOptions o;
  o.mode = pos::Mode::kPpp;
  o.inputs = {dir + "/rover.obs", dir + "/nav.rnx"};
  o.sp3 = {dir + "/sim.sp3"};
  o.clock = {dir + "/sim.clk"};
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
  o.output = out;
  return o;
}

// The thirty-minute city drive of the benchmark (tools/bench/ppp-tc-urban).
Result<scenario::ScenarioConfig> city_drive(const char* scene) {
  auto loaded = scenario::load_scenario_yaml(std::string(GICI_SOURCE_DIR) +
                                             "/tools/bench/scenarios/city-30min.yaml");
  if (!loaded.ok())
    return loaded.error();
  loaded->nav_file = nav_file();
  auto profile = scenario::scene_profile(scene);
  if (!profile.ok())
    return profile.error();
  loaded->scene = *profile;
  return loaded;
}

TEST(PppSimulated,
     GivenTheSimulatorsOwnProductsOnAThirtyMinuteOpenSkyDriveThenKinematicPppConvergesBelow10cm) {
  if (!std::filesystem::exists(nav_file()))
    GTEST_SKIP() << nav_file() << " is absent";
  const std::string dir = temp_dir("gici_ppp_sim");
  auto config = city_drive("open-sky");
  ASSERT_TRUE(config.ok()) << config.error().message();
  auto sim = scenario::run_scenario(*config, dir);
  ASSERT_TRUE(sim.ok()) << sim.error().message();
  const pos::PosOptions ppp = ppp_options(dir, dir + "/ppp.pos");
  auto ran = pos::run(ppp);
  ASSERT_TRUE(ran.ok()) << ran.error().message();
  const Series e = horizontal_errors(ppp.output, dir, config->start);
  ASSERT_GT(e.size(), 800U);
  const auto conv = converged(e, 0.0, 1e9, 0.10);
  ASSERT_TRUE(conv.has_value());
  std::printf("PPP open sky: converged below 10 cm after %.0f s; horizontal RMS after it %.3f m\n",
              *conv, rms(e, *conv, 1e9));
  EXPECT_LT(*conv, 1200.0);  // measured 804 s on this run (tools/bench/ppp-tc-urban open sky)
  EXPECT_LT(rms(e, *conv, 1e9), 0.07);  // measured 0.054 m
  std::filesystem::remove_all(dir);
}

TEST(PppTcSimulated, GivenAnUrbanDriveWithTwoOutagesThenPppTcIsCloserThanPppAfterEachOutage) {
  if (!std::filesystem::exists(nav_file()))
    GTEST_SKIP() << nav_file() << " is absent";
  const std::string dir = temp_dir("gici_ppp_tc_sim");
  auto config = city_drive("urban");
  ASSERT_TRUE(config.ok()) << config.error().message();
  const std::pair<double, double> outages[2] = {{900.0, 930.0}, {1300.0, 1330.0}};
  for (const auto& w : outages)
    config->scene.outages.push_back(w);
  auto sim = scenario::run_scenario(*config, dir);
  ASSERT_TRUE(sim.ok()) << sim.error().message();
  const pos::PosOptions ppp = ppp_options(dir, dir + "/ppp.pos");
  auto ran = pos::run(ppp);
  ASSERT_TRUE(ran.ok()) << ran.error().message();

  pos::LcOptions tc;
  tc.coupling = pos::Coupling::kPppTight;
  tc.spp = ppp;
  tc.imu = dir + "/imu.csv";
  tc.output = dir + "/ppp_tc.pos";
  tc.lc.lever_arm_body_m = config->lever_arm_b_m;
  auto tc_run = pos::run_lc(tc);
  ASSERT_TRUE(tc_run.ok()) << tc_run.error().message();
  EXPECT_GT(tc_run->rtk.ppp.motion_predicted, 1000U);

  const Series a = horizontal_errors(ppp.output, dir, config->start);
  const Series b = horizontal_errors(tc.output, dir, config->start);
  ASSERT_GT(a.size(), 1000U);
  ASSERT_GT(b.size(), 1000U);
  // From each outage's end to the next outage (or the end of the drive).
  // Measured: 29.9 / 16.5 m after the first, 23.7 / 4.2 m after the second.
  for (int i = 0; i < 2; ++i) {
    const double from = outages[i].second;
    const double to = i == 0 ? outages[1].first : 1e9;
    const double ppp_rms = rms(a, from, to);
    const double tc_rms = rms(b, from, to);
    std::printf("after the outage ending at %.0f s: horizontal RMS PPP %.3f m, PPP-TC %.3f m\n",
                from, ppp_rms, tc_rms);
    EXPECT_LT(tc_rms, 0.75 * ppp_rms) << "outage " << i;
  }
  std::filesystem::remove_all(dir);
}

// PPP-AR on the simulator: each simulated track carries a random integer
// ambiguity (a new one after a slip or re-acquisition) and no phase biases,
// and the products are those of the signals, so the between-satellite SD
// ambiguities are integers once the satellite code biases (broadcast TGD)
// the uncombined float ambiguities absorb are taken off: the precondition of
// PppConfig::ambiguity_resolution holds.
std::optional<double> pos_convergence(const Series& e, double limit) {
  return converged(e, 0.0, 1e9, limit);
}

TEST(
    PppArSimulated,
    GivenTheSimulatorsIntegerAmbiguitiesWhenPppFixesThenEveryFixedSdIsTheTruthAndTheFixBeatsTheFloat) {
  if (!std::filesystem::exists(nav_file()))
    GTEST_SKIP() << nav_file() << " is absent";
  const std::string dir = temp_dir("gici_ppp_ar_truth");
  auto config = city_drive("open-sky");
  ASSERT_TRUE(config.ok()) << config.error().message();
  // The truth: per epoch and GPS PRN the simulator's L1C and L2W integers.
  std::map<std::int64_t, std::map<int, std::pair<std::int64_t, std::int64_t>>> truth;
  auto sim = scenario::run_scenario(
      *config, dir, {}, [&](const ObsEpoch& epoch, const scenario::GnssReceiverSim& rover) {
        auto& row = truth[epoch.time.ns() / 1'000'000];
        for (const SatObs& obs : epoch.view()) {
          if (obs.sat.system != GnssSystem::kGps)
            continue;
          const auto n1 = rover.ambiguity_cycles(obs.sat, SignalCode{1, 'C'});
          const auto n2 = rover.ambiguity_cycles(obs.sat, SignalCode{2, 'W'});
          if (n1 && n2)
            row[obs.sat.prn] = {*n1, *n2};
        }
      });
  ASSERT_TRUE(sim.ok()) << sim.error().message();
  auto reference = solution::read_pos_file(dir + "/truth.pos");
  ASSERT_TRUE(reference.ok()) << reference.error().message();
  std::map<std::int64_t, Eigen::Vector3d> ref;
  for (const NavSolution& r : reference->solutions)
    ref[r.time.ns() / 1'000'000] = r.position_ecef_m;

  pos::PosOptions ppp = ppp_options(dir, dir + "/ppp_ar.pos");
  ppp.ppp.ambiguity_resolution = true;
  int fixed_epochs = 0;
  int compared = 0;
  int wrong = 0;
  // The float solution to compare with: the same filter without AR (with AR
  // the held fixes make the filter's own float as good as the fix).
  std::map<std::int64_t, double> float_h;
  {
    const pos::PosOptions flt = ppp_options(dir, dir + "/ppp.pos");
    ASSERT_TRUE(pos::run(flt).ok());
    for (const auto& [t, h] : horizontal_errors(flt.output, dir, config->start))
      float_h[std::llround(t * 1000.0)] = h;
  }
  double sq_fixed = 0.0;
  double sq_float = 0.0;
  double first_fixed = -1.0;
  double first_float = -1.0;
  // Allocations inside the filter's update (with AR), after the first epoch.
  alloc::Mark mark;
  int epochs = 0;
  std::uint64_t allocations = 0;
  ppp.before_ppp_epoch = [&](GpsTime, const gnss::SppSolution&) -> Status {
    mark.reset();
    return Status::success();
  };
  ppp.after_ppp_epoch = [&](const gnss::PppSolution& s) {
    if (epochs++ > 0)
      allocations += mark.thread_allocations();
    if (s.status != gnss::PppStatus::kFixed)
      return;
    const std::int64_t key = s.time.ns() / 1'000'000;
    const auto t = truth.find(key);
    const auto r = ref.find(key);
    if (t == truth.end() || r == ref.end())
      return;
    ++fixed_epochs;
    for (int k = 0; k < s.num_fixed; ++k) {
      const gnss::PppFixedSd& sd = s.fixed[static_cast<std::size_t>(k)];
      const auto a = t->second.find(sd.sat.prn);
      const auto b = t->second.find(sd.reference.prn);
      if (a == t->second.end() || b == t->second.end()) {
        ++wrong;  // a fixed SD of a satellite the simulator did not track
        continue;
      }
      ++compared;
      const double n1 = static_cast<double>(a->second.first - b->second.first);
      const double n2 = static_cast<double>(a->second.second - b->second.second);
      if (sd.n1 != n1 || sd.n2 != n2)
        ++wrong;
    }
    const Geodetic g = ecef_to_geodetic(r->second);
    const auto h = [&](const Eigen::Vector3d& p) {
      return ecef_to_enu_vector(p - r->second, g).head<2>().squaredNorm();
    };
    const auto f = float_h.find(std::llround((s.time - config->start).to_seconds() * 1000.0));
    if (f == float_h.end())
      return;
    sq_fixed += h(s.position_ecef_m);
    sq_float += f->second * f->second;
    if (first_fixed < 0.0) {  // the first fix: its own epoch's float
      first_fixed = std::sqrt(h(s.position_ecef_m));
      first_float = std::sqrt(h(s.float_position_ecef_m));
    }
  };
  auto ran = pos::run(ppp);
  ASSERT_TRUE(ran.ok()) << ran.error().message();
  ASSERT_GT(fixed_epochs, 0);
  const double rms_fixed = std::sqrt(sq_fixed / fixed_epochs);
  const double rms_float = std::sqrt(sq_float / fixed_epochs);
  std::printf(
      "PPP-AR open sky: %d fixed epochs, %d fixed SDs compared, %d wrong; horizontal RMS "
      "at the fixed epochs: fixed %.4f m, float (without AR) %.4f m; first fix %.4f m, its "
      "float %.4f m\n",
      fixed_epochs, compared, wrong, rms_fixed, rms_float, first_fixed, first_float);
  // Measured: 1381 of 1817 epochs fixed (the first at 436 s), 7579 SDs (5.5
  // per epoch), none wrong; fixed 0.0069 m against float 0.0904 m. The run
  // is seeded; the bounds leave room for rounding differences between
  // platforms moving the first fix by some epochs, not for a wrong integer.
  EXPECT_GT(fixed_epochs, 1200);
  EXPECT_GT(compared, 4 * fixed_epochs);
  EXPECT_EQ(wrong, 0);
  EXPECT_LT(rms_fixed, 0.015);
  EXPECT_LT(rms_fixed, 0.2 * rms_float);
  EXPECT_LT(first_fixed, first_float);
  ASSERT_TRUE(alloc::hook_installed());
  EXPECT_EQ(allocations, 0U) << "PppSolver::update with AR allocated over " << epochs << " epochs";
  std::filesystem::remove_all(dir);
}

TEST(PppArSimulated,
     GivenTheOpenSkyDriveWhenAmbiguitiesAreFixedThenPppConvergesFarSoonerThanFloat) {
  if (!std::filesystem::exists(nav_file()))
    GTEST_SKIP() << nav_file() << " is absent";
  const std::string dir = temp_dir("gici_ppp_ar_conv");
  auto config = city_drive("open-sky");
  ASSERT_TRUE(config.ok()) << config.error().message();
  auto sim = scenario::run_scenario(*config, dir);
  ASSERT_TRUE(sim.ok()) << sim.error().message();
  const pos::PosOptions flt = ppp_options(dir, dir + "/ppp.pos");
  pos::PosOptions ar = ppp_options(dir, dir + "/ppp_ar.pos");
  ar.ppp.ambiguity_resolution = true;
  ASSERT_TRUE(pos::run(flt).ok());
  auto ran = pos::run(ar);
  ASSERT_TRUE(ran.ok()) << ran.error().message();
  EXPECT_EQ(ran->ppp.ar_guard_refused, 0U);
  const Series a = horizontal_errors(flt.output, dir, config->start);
  const Series b = horizontal_errors(ar.output, dir, config->start);
  const auto f10 = pos_convergence(a, 0.10), f5 = pos_convergence(a, 0.05);
  const auto r10 = pos_convergence(b, 0.10), r5 = pos_convergence(b, 0.05);
  ASSERT_TRUE(f10 && f5 && r10 && r5);
  std::printf(
      "open sky: below 10 cm / 5 cm after float %.0f / %.0f s, PPP-AR %.0f / %.0f s; "
      "PPP-AR horizontal RMS after it %.4f m\n",
      *f10, *f5, *r10, *r5, rms(b, *r5, 1e9));
  // Measured: float 804 / 1601 s, PPP-AR 436 / 436 s (the first fix, held),
  // 0.0069 m after it: ratios 0.54 and 0.27.
  EXPECT_LT(*r10, 0.65 * *f10);
  EXPECT_LT(*r5, 0.35 * *f5);
  EXPECT_LT(rms(b, *r5, 1e9), 0.02);
  std::filesystem::remove_all(dir);
}

TEST(PppArSimulated,
     GivenAPositionGuardTighterThanAnyFixWhenFixesAreFoundThenEachIsRefusedAndCounted) {
  if (!std::filesystem::exists(nav_file()))
    GTEST_SKIP() << nav_file() << " is absent";
  const std::string dir = temp_dir("gici_ppp_ar_guard");
  auto config = city_drive("open-sky");
  ASSERT_TRUE(config.ok()) << config.error().message();
  auto sim = scenario::run_scenario(*config, dir);
  ASSERT_TRUE(sim.ok()) << sim.error().message();
  // A fix moves the position from the float by some float sigmas (the
  // first fix of this drive 0.12 m -> 0.014 m); a guard of 1e-4 sigma
  // refuses every one, so nothing is fixed or held.
  pos::PosOptions ar = ppp_options(dir, dir + "/ppp_ar.pos");
  ar.ppp.ambiguity_resolution = true;
  ar.ppp.ar_guard_sigma = 1e-4;
  int fixed = 0;
  ar.after_ppp_epoch = [&](const gnss::PppSolution& s) {
    fixed += s.status == gnss::PppStatus::kFixed ? 1 : 0;
  };
  auto ran = pos::run(ar);
  ASSERT_TRUE(ran.ok()) << ran.error().message();
  const gnss::PppCounters& c = ran->ppp;
  std::printf("guard 1e-4 sigma: %llu refused, %llu fixed, %llu held\n",
              static_cast<unsigned long long>(c.ar_guard_refused),
              static_cast<unsigned long long>(c.ar_fixed),
              static_cast<unsigned long long>(c.ar_holds));
  EXPECT_EQ(fixed, 0);
  EXPECT_EQ(c.ar_fixed, 0U);
  EXPECT_EQ(c.ar_holds, 0U);
  EXPECT_GT(c.ar_guard_refused, 100U);
  EXPECT_EQ(c.ar_guard_refused + c.ar_wide_refused + c.ar_ratio_refused, c.ar_attempts);
  std::filesystem::remove_all(dir);
}

TEST(PppArSimulated,
     GivenTwoOutagesOnTheOpenSkyDriveWhenAmbiguitiesAreFixedThenPppTcReconvergesSoonerThanPpp) {
  if (!std::filesystem::exists(nav_file()))
    GTEST_SKIP() << nav_file() << " is absent";
  const std::string dir = temp_dir("gici_ppp_ar_outage");
  auto config = city_drive("open-sky");
  ASSERT_TRUE(config.ok()) << config.error().message();
  const std::pair<double, double> outages[2] = {{900.0, 930.0}, {1300.0, 1330.0}};
  for (const auto& w : outages)
    config->scene.outages.push_back(w);
  auto sim = scenario::run_scenario(*config, dir);
  ASSERT_TRUE(sim.ok()) << sim.error().message();
  pos::PosOptions ppp = ppp_options(dir, dir + "/ppp_ar.pos");
  ppp.ppp.ambiguity_resolution = true;
  auto ran = pos::run(ppp);
  ASSERT_TRUE(ran.ok()) << ran.error().message();
  pos::LcOptions tc;
  tc.coupling = pos::Coupling::kPppTight;
  tc.spp = ppp;
  tc.imu = dir + "/imu.csv";
  tc.output = dir + "/ppp_tc_ar.pos";
  tc.lc.lever_arm_body_m = config->lever_arm_b_m;
  auto tc_run = pos::run_lc(tc);
  ASSERT_TRUE(tc_run.ok()) << tc_run.error().message();
  const Series a = horizontal_errors(ppp.output, dir, config->start);
  const Series b = horizontal_errors(tc.output, dir, config->start);
  // Seconds from each outage's end until the error stays below 10 cm (up to
  // the next outage or the end). Measured: PPP-AR 315 / 256 s, PPP-TC-AR
  // 179 / 228 s: the INS holds the position through the outage, so the new
  // ambiguities' wide lanes and L1 fix sooner; the claim is the order.
  for (int i = 0; i < 2; ++i) {
    const double from = outages[i].second;
    const double to = i == 0 ? outages[1].first : 1e9;
    const auto pa = converged(a, from, to, 0.10);
    const auto pb = converged(b, from, to, 0.10);
    ASSERT_TRUE(pa && pb) << "outage " << i;
    std::printf(
        "after the outage ending at %.0f s: below 10 cm after PPP-AR %.0f s, PPP-TC-AR "
        "%.0f s\n",
        from, *pa - from, *pb - from);
    EXPECT_LT(*pb - from, *pa - from) << "outage " << i;
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace gici
