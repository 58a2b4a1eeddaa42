// RTK with three frequencies on rtk-kamakura (rover Septentrio mosaic-X5:
// GPS L1C/L2W/L5Q, Galileo E1C/E5bQ/E5aQ, QZSS L1C/L2L/L5Q; base GSI 3034
// NetR9 at 5.3 km with L5X/5X): the slot-3 pipeline through gici-pos'
// run() against the DERIVED reference (RTKLIB EX 2.5.1 fwd/bwd
// fix-and-hold), the zero baseline with three frequencies, and the case the
// cascade is for: cold starts, where the extra-wide and wide lanes fix
// before the first frequency can.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "gici/core/geodesy.hpp"
#include "gici/estimator/gnss/ephemeris_store.hpp"
#include "gici/estimator/gnss/rtk.hpp"
#include "gici/estimator/gnss/satellite_states.hpp"
#include "gici/rinex/nav_reader.hpp"
#include "gici/rinex/obs_reader.hpp"
#include "gici/solution/pos_file.hpp"
#include "pos_config.hpp"
#include "pos_pipeline.hpp"

namespace gici {
namespace {

const std::string kData = std::string(GICI_SHARED_DATA_DIR) + "/rtk-kamakura/";
const Eigen::Vector3d kBase(-3959400.631, 3385704.533, 3667523.111);  // data README

std::map<std::int64_t, Eigen::Vector3d> reference_positions() {
  std::map<std::int64_t, Eigen::Vector3d> ref;
  auto reference = solution::read_pos_file(kData + "reference_rtklib_fwdbwd_fixhold.pos");
  EXPECT_TRUE(reference.ok());
  if (reference.ok()) {
    for (const NavSolution& s : reference->solutions)
      ref[s.time.ns() / 1'000'000] = s.position_ecef_m;
  }
  return ref;
}

struct PosRun {
  pos::RunSummary summary;
  std::vector<NavSolution> solutions;
};

PosRun run_pos(const std::string& rover, const std::string& base,
               std::optional<Eigen::Vector3d> base_position, bool antennas, int frequencies) {
  pos::PosOptions o;
  o.mode = pos::Mode::kRtk;
  o.inputs = {kData + rover, kData + base, kData + "SEPT2650.21P"};
  o.base_position = base_position;
  o.spp.systems.fill(false);
  o.rtk.systems.fill(false);
  for (GnssSystem s : {GnssSystem::kGps, GnssSystem::kGalileo, GnssSystem::kQzss}) {
    o.spp.systems[static_cast<std::size_t>(s)] = true;
    o.rtk.systems[static_cast<std::size_t>(s)] = true;
  }
  o.rtk.frequencies = frequencies;
  // Iterations alone stop the solves: the asserted figures are the
  // algorithm's, not the machine's (a 50 ms wall-time budget under ASan and
  // load cut solves short enough to lose fixes).
  o.rtk.max_solver_time_s = 1e3;
  if (antennas)
    o.receiver_antex = kData + "rcv_ant_rtk.atx";
  o.output = (std::filesystem::temp_directory_path() /
              ("gici_rtk_cascade_" + std::to_string(::getpid()) + ".pos"))
                 .string();
  PosRun r;
  auto summary = pos::run(o);
  EXPECT_TRUE(summary.ok()) << summary.error().message();
  if (!summary.ok())
    return r;
  r.summary = *summary;
  auto ours = solution::read_pos_file(o.output);
  std::filesystem::remove(o.output);
  EXPECT_TRUE(ours.ok()) << ours.error().message();
  if (ours.ok())
    r.solutions = ours->solutions;
  return r;
}

TEST(RtkCascadeOptions, GivenFrequencyNamesThenRtkGetsOneTwoOrThreeSlots) {
  for (const auto& [name, slots] : std::vector<std::pair<std::string, int>>{
           {"L1", 1}, {"1", 1}, {"L1L2", 2}, {"2", 2}, {"L1L2L5", 3}, {"3", 3}}) {
    pos::PosArgs a;
    a.mode = "rtk";
    a.frequencies = name;
    auto o = pos::to_options(a);
    ASSERT_TRUE(o.ok()) << name << ": " << o.error().message();
    EXPECT_EQ(o->rtk.frequencies, slots) << name;
    EXPECT_EQ(o->spp.frequencies,
              slots == 1 ? gnss::SppFrequencies::kSingle : gnss::SppFrequencies::kIonosphereFree)
        << name;
  }
  pos::PosArgs bad;
  bad.frequencies = "L5";
  auto o = pos::to_options(bad);
  ASSERT_FALSE(o.ok());
  EXPECT_NE(o.error().message().find("--frequencies"), std::string::npos) << o.error().message();
}

TEST(RtkCascadeKamakura,
     GivenThreeFrequenciesWhenKinematicRtkThenFixRateFirstFixAndRmsMeetTheTargets) {
  if (!std::filesystem::exists(kData))
    GTEST_SKIP() << "real data folder " << kData << " is absent";
  const PosRun r = run_pos("SEPT265G.21O", "3034265G.21O", kBase, true, 3);
  const auto ref = reference_positions();
  ASSERT_EQ(ref.size(), 360u);
  std::size_t matched = 0, fixed = 0, wrong = 0;
  double sum2 = 0.0, first_fix_s = -1.0;
  const GpsTime t0 = GpsTime::from_ns(ref.begin()->first * 1'000'000);
  for (const NavSolution& s : r.solutions) {
    const auto it = ref.find(s.time.ns() / 1'000'000);
    if (it == ref.end())
      continue;
    ++matched;
    const double e = (s.position_ecef_m - it->second).norm();
    sum2 += e * e;
    if (s.quality == SolutionQuality::kFix) {
      ++fixed;
      if (first_fix_s < 0.0)
        first_fix_s = (s.time - t0).to_seconds();
      if (e > 0.2)
        ++wrong;
    }
  }
  const double fix_rate = 100.0 * static_cast<double>(fixed) / 360.0;
  const double rms = std::sqrt(sum2 / static_cast<double>(std::max<std::size_t>(matched, 1)));
  const gnss::RtkCounters& c = r.summary.rtk;
  std::printf(
      "kamakura rtk 3 frequencies: %zu/360 solved, fix rate %.1f %%, first fix %.0f s, 3D RMS "
      "%.1f cm, wrong fixes %zu; EWL fixed %llu/%llu, WL fixed %llu/%llu, lane check rejected "
      "%llu, fix check rejected %llu\n",
      matched, fix_rate, first_fix_s, 100.0 * rms, wrong,
      static_cast<unsigned long long>(c.ewl_fixed), static_cast<unsigned long long>(c.ewl_attempts),
      static_cast<unsigned long long>(c.wl_fixed), static_cast<unsigned long long>(c.wl_attempts),
      static_cast<unsigned long long>(c.lane_check_rejected),
      static_cast<unsigned long long>(c.fix_check_rejected));
  EXPECT_EQ(matched, 360u);
  EXPECT_GE(fix_rate, 99.0);
  EXPECT_GE(first_fix_s, 0.0);
  EXPECT_LE(first_fix_s, 1.0);
  EXPECT_LE(rms, 0.030);
  // The one disputed epoch of the two-frequency run (282787 s, see
  // docs/architecture.md "RTK") is the only fixed epoch allowed off.
  EXPECT_LE(wrong, 1u);
  // The cascade ran: every epoch attempted both lanes and fixed them.
  EXPECT_EQ(c.ewl_attempts, 360u);
  EXPECT_GE(c.ewl_fixed, 355u);
  EXPECT_GE(c.wl_fixed, 355u);
}

TEST(RtkCascadeKamakura,
     GivenTheRoverFileAsItsOwnBaseWithThreeFrequenciesThenEveryAmbiguityIsFixed) {
  if (!std::filesystem::exists(kData))
    GTEST_SKIP() << "real data folder " << kData << " is absent";
  const Eigen::Vector3d approx(-3962108.2258, 3381309.0271, 3668678.5241);  // its header
  const PosRun r = run_pos("SEPT265G.21O", "SEPT265G.21O", std::nullopt, false, 3);
  ASSERT_EQ(r.solutions.size(), 360u);
  double worst = 0.0;
  std::size_t fixed = 0;
  for (const NavSolution& s : r.solutions) {
    worst = std::max(worst, (s.position_ecef_m - approx).norm());
    fixed += s.quality == SolutionQuality::kFix ? 1 : 0;
  }
  const gnss::RtkCounters& c = r.summary.rtk;
  std::printf(
      "zero baseline 3 frequencies: worst |baseline| %.4f mm, %zu/360 fixed, EWL %llu WL %llu, "
      "lane/fix check rejected %llu/%llu\n",
      1e3 * worst, fixed, static_cast<unsigned long long>(c.ewl_fixed),
      static_cast<unsigned long long>(c.wl_fixed),
      static_cast<unsigned long long>(c.lane_check_rejected),
      static_cast<unsigned long long>(c.fix_check_rejected));
  EXPECT_LT(worst, 1e-3);
  EXPECT_EQ(fixed, 360u);
  EXPECT_EQ(r.solutions.front().quality, SolutionQuality::kFix);
  EXPECT_EQ(c.ewl_fixed, 360u);
  EXPECT_EQ(c.wl_fixed, 360u);
  EXPECT_EQ(c.lane_check_rejected, 0u);
  EXPECT_EQ(c.fix_check_rejected, 0u);
  EXPECT_EQ(c.phase_outliers, 0u);
}

// --- Cold starts --------------------------------------------------------------

struct Drive {
  std::vector<ObsEpoch> rover, base;
  std::unique_ptr<gnss::EphemerisStore> store;
  std::unique_ptr<gnss::BroadcastStates> states;
};

std::vector<ObsEpoch> read_all(const std::string& path) {
  std::vector<ObsEpoch> out;
  auto reader = rinex::ObsReader::open(path);
  EXPECT_TRUE(reader.ok()) << reader.error().message();
  if (!reader.ok())
    return out;
  auto epoch = std::make_unique<ObsEpoch>();
  while (true) {
    auto more = (*reader)->read_epoch(*epoch);
    EXPECT_TRUE(more.ok()) << more.error().message();
    if (!more.ok() || !*more)
      break;
    out.push_back(*epoch);
  }
  return out;
}

const Drive& drive() {
  static const Drive d = [] {
    Drive out;
    out.rover = read_all(kData + "SEPT265G.21O");
    out.base = read_all(kData + "3034265G.21O");
    auto nav = rinex::read_nav_file(kData + "SEPT2650.21P");
    EXPECT_TRUE(nav.ok());
    out.store = std::make_unique<gnss::EphemerisStore>();
    if (nav.ok())
      out.store->add_all(nav->data);
    out.states = std::make_unique<gnss::BroadcastStates>(*out.store);
    return out;
  }();
  return d;
}

struct ColdStartFigures {
  int starts = 0;
  double mean_to_ewl_s = 0.0;    // first epoch with an extra-wide lane fixed
  double mean_to_lanes_s = 0.0;  // first epoch with the wide lanes (or all) fixed
  double mean_to_fix_s = 0.0;    // first fixed epoch
  int never_lanes = 0, never_fixed = 0;
  int fixed = 0, wrong_fixed = 0;        // fixed epochs, of them > 0.2 m off
  int lane_epochs = 0, wrong_lanes = 0;  // wide-lane float epochs, of them > 0.5 m off
  double lane_rms_m = 0.0;               // of the wide-lane float epochs
  double float_rms_m = 0.0;              // of the other float epochs
  unsigned long long lane_holds = 0;     // lane hold factors added (all arcs)
};

// The drive cut into arcs of `arc` epochs, a new solver (cold start: no
// ambiguity known) at the start of each; per arc the time to the first
// epoch with the wide lanes fixed and to the first fixed epoch (an arc
// that never gets there counts its length).
ColdStartFigures cold_starts(const gnss::RtkConfig& config, int arc) {
  const Drive& d = drive();
  const auto ref = reference_positions();
  ColdStartFigures f;
  double to_ewl = 0.0, to_lanes = 0.0, to_fix = 0.0, lane2 = 0.0, float2 = 0.0;
  int float_epochs = 0;
  const int n = static_cast<int>(d.rover.size());
  std::size_t b = 0;
  for (int start = 0; start + arc <= n; start += arc) {
    auto solver = gnss::RtkSolver::create(config, *d.states);
    EXPECT_TRUE(solver.ok());
    if (!solver.ok())
      return f;
    ++f.starts;
    const auto& t_ref = ref.find(d.rover[static_cast<std::size_t>(start)].time.ns() / 1'000'000);
    EXPECT_NE(t_ref, ref.end());
    if (t_ref == ref.end())
      return f;
    // Seed: the reference displaced by 20 m, an SPP-sized error.
    Eigen::Vector3d approx = t_ref->second + Eigen::Vector3d(12.0, -9.0, 13.0);
    int first_ewl = -1, first_lanes = -1, first_fix = -1;
    for (int i = start; i < start + arc; ++i) {
      const ObsEpoch& r = d.rover[static_cast<std::size_t>(i)];
      while (b + 1 < d.base.size() && d.base[b + 1].time <= r.time)
        ++b;
      auto sol = (*solver)->update(r, d.base[b], kBase, approx);
      EXPECT_TRUE(sol.ok());
      if (!sol.ok() || !sol->ok())
        continue;
      approx = sol->position_ecef_m;
      const auto it = ref.find(r.time.ns() / 1'000'000);
      if (it == ref.end())
        continue;
      const double e = (sol->position_ecef_m - it->second).norm();
      const bool fixed = sol->status == gnss::RtkStatus::kFixed;
      if (fixed) {
        ++f.fixed;
        f.wrong_fixed += e > 0.2 ? 1 : 0;
        if (first_fix < 0)
          first_fix = i - start;
      } else if (sol->wide_lane_fixed) {
        ++f.lane_epochs;
        f.wrong_lanes += e > 0.5 ? 1 : 0;
        lane2 += e * e;
      } else {
        ++float_epochs;
        float2 += e * e;
      }
      if (sol->num_extra_wide_fixed > 0 && first_ewl < 0)
        first_ewl = i - start;
      if ((fixed || sol->wide_lane_fixed) && first_lanes < 0)
        first_lanes = i - start;
    }
    f.lane_holds += (*solver)->counters().lane_holds_added;
    f.never_lanes += first_lanes < 0 ? 1 : 0;
    f.never_fixed += first_fix < 0 ? 1 : 0;
    to_ewl += first_ewl < 0 ? arc : first_ewl;
    to_lanes += first_lanes < 0 ? arc : first_lanes;
    to_fix += first_fix < 0 ? arc : first_fix;
  }
  f.mean_to_ewl_s = to_ewl / std::max(f.starts, 1);
  f.mean_to_lanes_s = to_lanes / std::max(f.starts, 1);
  f.mean_to_fix_s = to_fix / std::max(f.starts, 1);
  f.lane_rms_m = std::sqrt(lane2 / std::max(f.lane_epochs, 1));
  f.float_rms_m = std::sqrt(float2 / std::max(float_epochs, 1));
  return f;
}

gnss::RtkConfig base_config(int frequencies, bool cascade) {
  gnss::RtkConfig c;
  c.systems.fill(false);
  for (GnssSystem s : {GnssSystem::kGps, GnssSystem::kGalileo, GnssSystem::kQzss})
    c.systems[static_cast<std::size_t>(s)] = true;
  c.frequencies = frequencies;
  c.wide_lane_cascade = cascade;
  return c;
}

void print(const char* label, const ColdStartFigures& f) {
  std::printf(
      "cold starts %-34s %2d arcs: to EWL %.1f s, to lanes %.1f s, to fix %.1f s (never: %d, %d), "
      "fixed %d (%d > 0.2 m), lane-float epochs %d (%d > 0.5 m, RMS %.2f m), other float RMS "
      "%.2f m\n",
      label, f.starts, f.mean_to_ewl_s, f.mean_to_lanes_s, f.mean_to_fix_s, f.never_lanes,
      f.never_fixed, f.fixed, f.wrong_fixed, f.lane_epochs, f.wrong_lanes, f.lane_rms_m,
      f.float_rms_m);
}

TEST(RtkCascadeKamakura, GivenColdStartsOnGpsWithAWeakCodeModelThenTheCascadeFixesSooner) {
  if (!std::filesystem::exists(kData))
    GTEST_SKIP() << "real data folder " << kData << " is absent";
  constexpr int kArc = 30;
  gnss::RtkConfig cascade = base_config(3, true);
  gnss::RtkConfig direct = base_config(3, false);
  gnss::RtkConfig two = base_config(2, false);
  for (gnss::RtkConfig* c : {&cascade, &direct, &two}) {
    c->code_sigma_a_m *= 3.0;
    c->code_sigma_b_m *= 3.0;
    c->systems.fill(false);
    c->systems[static_cast<std::size_t>(GnssSystem::kGps)] = true;
  }
  const ColdStartFigures fc = cold_starts(cascade, kArc);
  const ColdStartFigures fd = cold_starts(direct, kArc);
  const ColdStartFigures f2 = cold_starts(two, kArc);
  print("GPS, code x3, cascade", fc);
  print("GPS, code x3, one MLAMBDA", fd);
  print("GPS, code x3, two frequencies", f2);
  // Measured: mean time to the first fix 4.0 s with the cascade (its first
  // extra-wide lane at 1.0 s), 9.2 s with one MLAMBDA over the three
  // frequencies (3 arcs never fixed), 19.1 s with two frequencies (4 never);
  // 312, 250 and 131 fixed epochs.
  ASSERT_EQ(fc.starts, 12);
  EXPECT_LE(fc.mean_to_fix_s, 0.6 * fd.mean_to_fix_s);
  EXPECT_LE(fc.mean_to_fix_s, 6.0);
  EXPECT_EQ(fc.never_fixed, 0);
  EXPECT_GE(fc.fixed, fd.fixed + 30);
  EXPECT_LE(fc.wrong_fixed, 1);
  EXPECT_LE(fd.mean_to_fix_s, f2.mean_to_fix_s);
}

TEST(RtkCascadeKamakura, GivenTheFirstFrequencyNeverValidatedThenTheLanesAloneImproveTheFloat) {
  if (!std::filesystem::exists(kData))
    GTEST_SKIP() << "real data folder " << kData << " is absent";
  constexpr int kArc = 30;
  gnss::RtkConfig cascade = base_config(3, true);
  gnss::RtkConfig direct = base_config(3, false);
  for (gnss::RtkConfig* c : {&cascade, &direct}) {
    c->ar.ratio_threshold = 1e12;  // unreachable: the first frequency never fixes
    c->ar.partial = false;
  }
  const ColdStartFigures fc = cold_starts(cascade, kArc);
  const ColdStartFigures fd = cold_starts(direct, kArc);
  print("first frequency off, cascade", fc);
  print("first frequency off, one MLAMBDA", fd);
  ASSERT_EQ(fc.starts, 12);
  EXPECT_EQ(fc.fixed, 0);
  EXPECT_EQ(fd.fixed, 0);
  // Measured: 357 of 360 epochs at the lane-conditioned position (the lanes
  // held from their first fix), RMS 7 cm against 28 cm for the float of one
  // MLAMBDA; the lanes fix at the first epoch of each arc.
  EXPECT_GE(fc.lane_epochs, 340);
  EXPECT_EQ(fc.wrong_lanes, 0);
  EXPECT_LE(fc.lane_rms_m, 0.12);
  EXPECT_LE(fc.lane_rms_m, 0.5 * fd.float_rms_m);
  EXPECT_LE(fc.mean_to_lanes_s, 1.0);
  std::printf("lane holds added: %llu over the 12 arcs\n", fc.lane_holds);
  EXPECT_GE(fc.lane_holds, 12u * 5u);  // at least a few lanes per arc are fed back
  EXPECT_EQ(fd.lane_holds, 0u);
}

}  // namespace
}  // namespace gici
