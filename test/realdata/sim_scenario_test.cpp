// The scenario simulator against the estimators: simulated data of the real
// satellites of rtk-kamakura/SEPT2650.21P read back through the project's
// readers and solved by its SPP and RTK (the same pipeline as gici-pos),
// against the simulator's own truth trajectory.
#include <gtest/gtest.h>
#include <unistd.h>

#include <sys/wait.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <string>
#include <vector>

#include "gici/core/constants.hpp"
#include "gici/core/geodesy.hpp"
#include "gici/estimator/gnss/broadcast_orbit.hpp"
#include "gici/estimator/gnss/cycle_slip.hpp"
#include "gici/estimator/gnss/ephemeris_store.hpp"
#include "gici/imu_log/gici_csv.hpp"
#include "gici/rinex/nav_reader.hpp"
#include "gici/rinex/obs_reader.hpp"
#include "gici/scenario/scenario.hpp"
#include "gici/solution/pos_file.hpp"
#include "pos_pipeline.hpp"

namespace gici {
namespace {

const std::string kNav = std::string(GICI_SHARED_DATA_DIR) + "/rtk-kamakura/SEPT2650.21P";

std::string temp_dir(const std::string& name) {
  return (std::filesystem::temp_directory_path() /
          ("gici_sim_" + name + "_" + std::to_string(::getpid())))
      .string();
}

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

scenario::ScenarioConfig noise_free() {
  scenario::ScenarioConfig c = scenario::default_scenario();
  c.nav_file = kNav;
  c.imu.enabled = false;
  c.gnss.noise = false;
  c.gnss.multipath = false;
  c.gnss.slip_rate_per_hour = 0.0;
  return c;
}

struct Solved {
  pos::RunSummary summary;
  std::vector<NavSolution> solutions;
};

Solved solve(pos::Mode mode, const std::string& dir, int frequencies = 1) {
  pos::PosOptions o;
  o.mode = mode;
  o.inputs = {dir + "/rover.obs"};
  if (mode != pos::Mode::kSpp)
    o.inputs.push_back(dir + "/base.obs");
  o.inputs.push_back(dir + "/nav.rnx");
  o.spp.systems.fill(false);
  o.rtk.systems.fill(false);
  for (GnssSystem s : {GnssSystem::kGps, GnssSystem::kGalileo, GnssSystem::kQzss}) {
    o.spp.systems[static_cast<std::size_t>(s)] = true;
    o.rtk.systems[static_cast<std::size_t>(s)] = true;
  }
  o.rtk.frequencies = frequencies;
  o.smoothing_s = 0.0;
  o.output = dir + "/solution.pos";
  Solved r;
  auto summary = pos::run(o);
  EXPECT_TRUE(summary.ok()) << summary.error().message();
  if (!summary.ok())
    return r;
  r.summary = *summary;
  auto file = solution::read_pos_file(o.output);
  EXPECT_TRUE(file.ok()) << file.error().message();
  if (file.ok())
    r.solutions = file->solutions;
  return r;
}

// 3D errors of the solutions against truth.pos (the rover antenna).
std::vector<double> errors_3d(const std::vector<NavSolution>& solutions, const std::string& dir,
                              std::vector<NavSolution>* fixed_only = nullptr) {
  auto truth = solution::read_pos_file(dir + "/truth.pos");
  EXPECT_TRUE(truth.ok());
  std::map<std::int64_t, Eigen::Vector3d> ref;
  if (truth.ok())
    for (const NavSolution& s : truth->solutions)
      ref[s.time.ns() / 1'000'000] = s.position_ecef_m;
  std::vector<double> e;
  for (const NavSolution& s : solutions) {
    auto it = ref.find(s.time.ns() / 1'000'000);
    if (it == ref.end())
      continue;
    e.push_back((s.position_ecef_m - it->second).norm());
    if (fixed_only != nullptr && s.quality == SolutionQuality::kFix)
      fixed_only->push_back(s);
  }
  return e;
}

double rms(const std::vector<double>& v) {
  double s = 0.0;
  for (double x : v)
    s += x * x;
  return v.empty() ? NAN : std::sqrt(s / static_cast<double>(v.size()));
}

std::vector<ObsEpoch> read_obs(const std::string& path) {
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

class SimScenario : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!std::filesystem::exists(kNav))
      GTEST_SKIP() << "real data folder " << std::filesystem::path(kNav).parent_path()
                   << " is absent";
  }
};

TEST_F(SimScenario, GivenOneSeedWhenRunTwiceThenEveryFileIsIdenticalAndAnotherSeedDiffers) {
  scenario::ScenarioConfig c = scenario::default_scenario();
  c.nav_file = kNav;
  c.imu.jitter_s = 2e-5;
  c.imu.gyro_scale_ppm = 500.0;
  c.scene = *scenario::scene_profile("urban");
  const std::string a = temp_dir("det_a"), b = temp_dir("det_b"), d = temp_dir("det_c");
  ASSERT_TRUE(scenario::run_scenario(c, a).ok());
  ASSERT_TRUE(scenario::run_scenario(c, b).ok());
  c.seed = 2;
  ASSERT_TRUE(scenario::run_scenario(c, d).ok());
  for (const char* f :
       {"rover.obs", "base.obs", "nav.rnx", "imu.csv", "truth.pos", "truth.csv", "scenario.yaml"}) {
    const std::string x = slurp(a + "/" + f);
    EXPECT_GT(x.size(), 1000U) << f;
    EXPECT_TRUE(x == slurp(b + "/" + f)) << f << " differs between two runs";
  }
  EXPECT_FALSE(slurp(a + "/rover.obs") == slurp(d + "/rover.obs"));
  EXPECT_FALSE(slurp(a + "/imu.csv") == slurp(d + "/imu.csv"));
  // The written scenario, loaded again, is the same scenario.
  auto again = scenario::load_scenario_yaml(a + "/scenario.yaml");
  ASSERT_TRUE(again.ok()) << again.error().message();
  c.seed = 1;
  EXPECT_EQ(scenario::format_scenario_yaml(*again), scenario::format_scenario_yaml(c));
  for (const std::string& dir : {a, b, d})
    std::filesystem::remove_all(dir);
}

TEST_F(SimScenario, GivenANoiseFreeRunThenImuCsvReadsBackAsTheTruthToItsPrintedDigits) {
  const std::string dir = temp_dir("imu");
  const scenario::ScenarioConfig c = noise_free();
  auto summary = scenario::run_scenario(c, dir);
  ASSERT_TRUE(summary.ok()) << summary.error().message();
  auto csv = imu_log::read_gici_imu_csv(dir + "/imu.csv");
  ASSERT_TRUE(csv.ok()) << csv.error().message();
  auto trajectory = scenario::Trajectory::create(c.trajectory);
  ASSERT_TRUE(trajectory.ok());
  ASSERT_EQ(csv->samples.size(), trajectory->grid_size());
  ASSERT_EQ(csv->samples.size(), summary->imu_samples);
  EXPECT_EQ(csv->samples.front().time, c.start);
  double worst_a = 0.0, worst_g = 0.0;
  for (std::size_t k = 0; k < csv->samples.size(); k += 7) {
    const scenario::TruthState t = trajectory->grid(k);
    for (int i = 0; i < 3; ++i) {
      const auto u = static_cast<std::size_t>(i);
      worst_a = std::max(worst_a, std::abs(csv->samples[k].accel_m_s2[u] - t.accel_m_s2[i]));
      worst_g = std::max(worst_g, std::abs(csv->samples[k].gyro_rad_s[u] - t.gyro_rad_s[i]));
    }
  }
  EXPECT_LE(worst_a, 0.5e-8 + 1e-12);   // 8 decimals
  EXPECT_LE(worst_g, 0.5e-10 + 1e-14);  // 10 decimals
  std::filesystem::remove_all(dir);
}

TEST_F(SimScenario, GivenNoiseFreeObservationsWhenSppThenItLandsOnTheTruthWithinCentimetres) {
  const std::string dir = temp_dir("spp");
  auto summary = scenario::run_scenario(noise_free(), dir);
  ASSERT_TRUE(summary.ok()) << summary.error().message();
  const Solved s = solve(pos::Mode::kSpp, dir);
  const std::vector<double> e = errors_3d(s.solutions, dir);
  ASSERT_GT(e.size(), 200U);
  const double worst = *std::max_element(e.begin(), e.end());
  std::printf("noise-free SPP: %zu epochs, 3D RMS %.3f m, max %.3f m\n", e.size(), rms(e), worst);
  // The simulator's and the estimator's models agree: what is left is the
  // estimator's first-order Sagnac term and RINEX rounding (measured: 2 mm
  // RMS, 4 mm at most).
  EXPECT_LT(rms(e), 0.02);
  EXPECT_LT(worst, 0.05);
  std::filesystem::remove_all(dir);
}

TEST_F(SimScenario, GivenNoiseFreeObservationsThenCodeMinusPhaseAndDopplerAreConsistent) {
  const std::string dir = temp_dir("consistency");
  auto summary = scenario::run_scenario(noise_free(), dir);
  ASSERT_TRUE(summary.ok()) << summary.error().message();
  const std::vector<ObsEpoch> rover = read_obs(dir + "/rover.obs");
  ASSERT_GT(rover.size(), 200U);

  // Ionosphere-free code minus ionosphere-free phase (metres) is constant
  // along an arc: geometry, clocks and troposphere cancel, the ionosphere
  // cancels to first order, ambiguities and group delays are constant.
  std::map<SatId, std::vector<double>> arcs;
  for (const ObsEpoch& ep : rover) {
    for (const SatObs& so : ep.view()) {
      if (so.num_signals < 2)
        continue;
      const SignalObs& s1 = so.signals[0];
      const SignalObs& s2 = so.signals[1];
      const double f1 = *carrier_frequency_hz(so.sat.system, s1.code.band);
      const double f2 = *carrier_frequency_hz(so.sat.system, s2.code.band);
      const double l1 = kSpeedOfLight_m_s / f1, l2 = kSpeedOfLight_m_s / f2;
      const double g = f1 * f1 / (f1 * f1 - f2 * f2);
      const double p_if = g * s1.pseudorange_m - (g - 1.0) * s2.pseudorange_m;
      const double l_if = g * l1 * s1.carrier_cycles - (g - 1.0) * l2 * s2.carrier_cycles;
      arcs[so.sat].push_back(p_if - l_if);
    }
  }
  double worst_spread = 0.0;
  for (const auto& [sat, v] : arcs) {
    const auto [lo, hi] = std::minmax_element(v.begin(), v.end());
    worst_spread = std::max(worst_spread, *hi - *lo);
  }
  std::printf("IF code - IF phase: worst spread along an arc %.4f m over %zu satellites\n",
              worst_spread, arcs.size());
  EXPECT_LT(worst_spread, 0.01);  // RINEX rounding (1 mm, amplified ~3x) and nothing else

  // Doppler against the range rate from the truth: -lambda D = d(rho)/dt +
  // c (d dt_r/dt - d dt_s/dt); the receiver clock drift is common to all
  // satellites of an epoch and removed with the epoch's median.
  auto nav = rinex::read_nav_file(dir + "/nav.rnx");
  ASSERT_TRUE(nav.ok());
  gnss::EphemerisStore store(64);
  store.add_all(nav->data);
  auto truth = solution::read_pos_file(dir + "/truth.pos");
  ASSERT_TRUE(truth.ok());
  std::map<std::int64_t, NavSolution> by_ms;
  for (const NavSolution& s : truth->solutions)
    by_ms[s.time.ns() / 1'000'000] = s;
  double worst_doppler = 0.0;
  std::size_t n_doppler = 0;
  for (const ObsEpoch& ep : rover) {
    auto it = by_ms.find(ep.time.ns() / 1'000'000);
    if (it == by_ms.end() || !it->second.velocity_ecef_m_s)
      continue;
    const Eigen::Vector3d p = it->second.position_ecef_m;
    const Eigen::Vector3d v = *it->second.velocity_ecef_m_s;
    std::vector<double> residuals;
    for (const SatObs& so : ep.view()) {
      const KeplerEphemeris* eph = store.select_kepler(so.sat, ep.time);
      ASSERT_NE(eph, nullptr);
      auto st = gnss::satellite_state(*eph, ep.time - Duration::from_ms(70));
      ASSERT_TRUE(st.ok());
      const Eigen::Vector3d los = (st->position_m - p).normalized();
      // Satellite velocity seen in the rotating frame plus the Sagnac rate.
      const double rate = los.dot(st->velocity_m_s - v) - kSpeedOfLight_m_s * st->clock_drift_s_s;
      const SignalObs& s1 = so.signals[0];
      const double lambda = *wavelength_m(so.sat.system, s1.code.band);
      residuals.push_back(-lambda * s1.doppler_hz - rate);
    }
    if (residuals.size() < 5)
      continue;
    std::vector<double> sorted = residuals;
    std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
    const double median = sorted[sorted.size() / 2];
    for (double r : residuals) {
      worst_doppler = std::max(worst_doppler, std::abs(r - median));
      ++n_doppler;
    }
  }
  std::printf("Doppler - range rate: worst %.4f m/s over %zu signals\n", worst_doppler, n_doppler);
  EXPECT_GT(n_doppler, 3000U);
  // Left out above: the Sagnac rate and the satellites' rotation during the
  // light time (a few mm/s), the ionosphere and troposphere rates (< 1 mm/s).
  EXPECT_LT(worst_doppler, 0.02);

  // No slips in the data: the estimator's slip detector flags nothing but
  // the LLI set on acquisition, on the static base; on the moving rover the
  // geometry-free and Melbourne-Wuebbena tests stay quiet too, while the
  // Doppler test (trapezoid integral of the Doppler, 0.5 cycle) also answers
  // to the car's jerk: counted and printed, not a slip.
  for (const char* which : {"base", "rover"}) {
    gnss::CycleSlipDetector detector;
    for (const ObsEpoch& ep : read_obs(dir + "/" + which + ".obs"))
      (void)detector.update(ep);
    const auto& by_test = detector.stats().flagged;
    std::printf(
        "%s slip tests on slip-free data: LLI %llu, lock %llu, gap %llu, GF %llu, MW %llu, "
        "Doppler %llu of %llu signals\n",
        which, static_cast<unsigned long long>(by_test[0]),
        static_cast<unsigned long long>(by_test[1]), static_cast<unsigned long long>(by_test[2]),
        static_cast<unsigned long long>(by_test[3]), static_cast<unsigned long long>(by_test[4]),
        static_cast<unsigned long long>(by_test[5]),
        static_cast<unsigned long long>(detector.stats().signals));
    EXPECT_EQ(by_test[1] + by_test[2] + by_test[3] + by_test[4], 0U) << which;
    if (std::string(which) == "base") {
      EXPECT_EQ(by_test[5], 0U);
    }
  }
  std::filesystem::remove_all(dir);
}

TEST_F(SimScenario, GivenAnOpenSkyDriveWhenRtkAgainstTheSimulatedBaseThenFixedWithinCentimetres) {
  const std::string dir = temp_dir("rtk");
  scenario::ScenarioConfig c = scenario::default_scenario();
  c.nav_file = kNav;
  auto summary = scenario::run_scenario(c, dir);
  ASSERT_TRUE(summary.ok()) << summary.error().message();
  const double baseline =
      (summary->base_position_ecef_m - geodetic_to_ecef(c.trajectory.start)).norm();
  const Solved s = solve(pos::Mode::kRtk, dir, 2);
  std::vector<NavSolution> fixed;
  const std::vector<double> e = errors_3d(s.solutions, dir, &fixed);
  ASSERT_GT(e.size(), 200U);
  const double fix_rate = static_cast<double>(fixed.size()) / static_cast<double>(e.size());
  const std::vector<double> ef = errors_3d(fixed, dir);
  const double worst = *std::max_element(ef.begin(), ef.end());
  std::printf(
      "open-sky RTK, %.1f km baseline: %zu epochs, fix rate %.1f %%, 3D RMS %.4f m, "
      "fixed 3D max %.4f m, first fix %s\n",
      baseline / 1000.0, e.size(), 100.0 * fix_rate, rms(e), worst,
      s.summary.first_fix ? "yes" : "no");
  EXPECT_GT(fix_rate, 0.95);
  EXPECT_LT(rms(ef), 0.03);
  EXPECT_LT(worst, 0.08);
  std::filesystem::remove_all(dir);
}

TEST_F(SimScenario, GivenUrbanScenesThenSatellitesAreBlockedNlosAppearsAndOutagesAreEmpty) {
  std::map<std::string, double> tracked, blocked, nlos, los;
  for (const char* name : {"open-sky", "tree-lined", "urban", "dense-urban"}) {
    const std::string dir = temp_dir(name);
    scenario::ScenarioConfig c = scenario::default_scenario();
    c.nav_file = kNav;
    c.scene = *scenario::scene_profile(name);
    c.scene.outages = {{100.0, 110.0}};
    auto summary = scenario::run_scenario(c, dir);
    ASSERT_TRUE(summary.ok()) << summary.error().message();
    double t = 0, b = 0, n = 0, l = 0, count = 0;
    std::size_t outage_epochs = 0;
    for (const scenario::EpochCounts& e : summary->rover_counts) {
      if (e.outage) {
        ++outage_epochs;
        EXPECT_EQ(e.tracked, 0);
        continue;
      }
      t += e.tracked;
      b += e.blocked;
      n += e.nlos;
      l += e.line_of_sight;
      ++count;
    }
    // 100 .. 109 s: the rover clock runs 0.3 ms behind, so the true time of
    // the 110-s epoch is just past the outage.
    EXPECT_EQ(outage_epochs, 10U) << name;
    EXPECT_EQ(summary->rover_epochs + outage_epochs, summary->rover_counts.size()) << name;
    tracked[name] = t / count;
    blocked[name] = b / count;
    nlos[name] = n / count;
    los[name] = l / count;
    std::printf(
        "%-12s satellites per epoch: tracked %.1f, line of sight %.1f, behind walls "
        "%.1f, NLOS %.1f\n",
        name, tracked[name], los[name], blocked[name], nlos[name]);
    std::filesystem::remove_all(dir);
  }
  EXPECT_EQ(blocked["open-sky"], 0.0);
  EXPECT_EQ(nlos["open-sky"], 0.0);
  EXPECT_LT(tracked["tree-lined"], tracked["open-sky"]);
  EXPECT_LT(tracked["urban"], 0.8 * tracked["open-sky"]);
  EXPECT_LT(tracked["dense-urban"], 0.8 * tracked["open-sky"]);
  EXPECT_LT(los["urban"], 0.7 * los["open-sky"]);
  EXPECT_LT(los["dense-urban"], los["urban"]);
  EXPECT_GT(nlos["urban"], 0.5);
  EXPECT_GT(nlos["dense-urban"], nlos["urban"]);
}

}  // namespace
}  // namespace gici

namespace gici {
namespace {

int run_command(const std::string& command) {
  const int status = std::system(command.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

TEST(SimCommand, GivenTheWrittenScenarioWhenGiciSimRunsItAgainThenTheFilesAreIdentical) {
  if (!std::filesystem::exists(kNav))
    GTEST_SKIP() << "real data folder " << std::filesystem::path(kNav).parent_path()
                 << " is absent";
  const std::string sim = std::string(GICI_BINARY_DIR) + "/tools/sim/gici-sim";
  const std::string a = temp_dir("cli_a"), b = temp_dir("cli_b");
  EXPECT_EQ(run_command(sim + " --help > /dev/null"), 0);
  EXPECT_EQ(run_command(sim + " -q --scene moon -o " + a + " 2> /dev/null"), 1);
  ASSERT_EQ(
      run_command(sim + " -q --nav " + kNav + " --scene urban --outage 50,60 --seed 3 -o " + a), 0);
  const std::string yaml = slurp(a + "/scenario.yaml");
  EXPECT_NE(yaml.find("seed: 3\n"), std::string::npos);
  EXPECT_NE(yaml.find("profile: \"urban\""), std::string::npos);
  EXPECT_NE(yaml.find("outages_s: [[50, 60]]"), std::string::npos);
  ASSERT_EQ(run_command(sim + " -q -c " + a + "/scenario.yaml -o " + b), 0);
  for (const char* f : {"rover.obs", "base.obs", "nav.rnx", "imu.csv", "truth.pos", "truth.csv"})
    EXPECT_TRUE(slurp(a + "/" + f) == slurp(b + "/" + f)) << f;
  std::filesystem::remove_all(a);
  std::filesystem::remove_all(b);
}

}  // namespace
}  // namespace gici
