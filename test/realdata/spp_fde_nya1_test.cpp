// Fault detection and exclusion on a real epoch of spp-nya1: a 30 m bias on
// one satellite's pseudoranges must be found, that satellite (and only it)
// excluded, and the position come back to the solution without it, within
// the clean solution's error against the truth.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>

#include "gici/core/geodesy.hpp"
#include "gici/estimator/gnss/ephemeris_store.hpp"
#include "gici/estimator/gnss/spp.hpp"
#include "gici/rinex/nav_reader.hpp"
#include "gici/rinex/obs_reader.hpp"

namespace gici {
namespace {

const std::string kData = std::string(GICI_SHARED_DATA_DIR) + "/spp-nya1/";

Eigen::Vector3d read_truth() {
  std::ifstream in(kData + "truth_NYA1_20240503.txt");
  std::string line;
  while (std::getline(in, line)) {
    double x = 0, y = 0, z = 0;
    if (!line.empty() && line[0] != '#' &&
        std::sscanf(line.c_str(), "%lf %lf %lf", &x, &y, &z) == 3)
      return {x, y, z};
  }
  return Eigen::Vector3d::Zero();
}

// Epoch number `index` (0-based) of the day's observation file.
std::unique_ptr<ObsEpoch> read_epoch(std::size_t index) {
  auto reader = rinex::ObsReader::open(kData + "NYA100NOR_S_20241240000_01D_30S_MO.crx.gz");
  EXPECT_TRUE(reader.ok());
  auto epoch = std::make_unique<ObsEpoch>();
  for (std::size_t i = 0; i <= index; ++i) {
    auto more = (*reader)->read_epoch(*epoch);
    EXPECT_TRUE(more.ok() && *more);
  }
  return epoch;
}

class SppFdeNya1 : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!std::filesystem::exists(kData + "NYA100NOR_S_20241240000_01D_30S_MO.crx.gz"))
      GTEST_SKIP() << "spp-nya1 data absent: " << kData;
    for (const char* name : {"GN", "EN", "CN"}) {
      auto nav = rinex::read_nav_file(kData + "NYA100NOR_S_20241240000_01D_" + name + ".rnx.gz");
      ASSERT_TRUE(nav.ok()) << nav.error().message();
      store_.add_all(nav->data);
      if (nav->data.iono_utc.gps_klobuchar)
        iono_.gps_klobuchar = nav->data.iono_utc.gps_klobuchar;
      if (nav->data.iono_utc.beidou_klobuchar)
        iono_.beidou_klobuchar = nav->data.iono_utc.beidou_klobuchar;
    }
    truth_ = read_truth();
    ASSERT_GT(truth_.norm(), 6e6);
  }

  static gnss::SppConfig config(const std::string& systems) {
    gnss::SppConfig cfg;
    cfg.systems.fill(false);
    for (char c : systems)
      cfg.systems[static_cast<std::size_t>(*system_from_rinex_letter(c))] = true;
    return cfg;
  }

  gnss::SppSolution solve(const ObsEpoch& epoch, const std::string& systems) {
    gnss::SppSolver solver(config(systems));  // fresh: no seed from another epoch
    return solver.solve(epoch, store_, iono_);
  }

  void check_epoch(std::size_t index, const std::string& systems, int min_trials) {
    const auto clean_epoch = read_epoch(index);
    const gnss::SppSolution clean = solve(*clean_epoch, systems);
    ASSERT_TRUE(clean.ok()) << gnss::to_string(clean.status);
    ASSERT_EQ(clean.num_excluded, 0) << "the clean epoch must pass the test";
    const double clean_error = (clean.position_ecef_m - truth_).norm();
    const EnuFrame frame = EnuFrame::from_ecef(truth_);
    std::printf("epoch %zu %s: %d satellites, clean 3D error %.2f m\n", index, systems.c_str(),
                clean.num_satellites, clean_error);
    int trials = 0;
    for (std::uint16_t i = 0; i < clean_epoch->num_sats; ++i) {
      const SatId sat = clean_epoch->sats[i].sat;
      if (systems.find(rinex_letter(sat.system)) == std::string::npos)
        continue;
      // Without it: the solution FDE should come back to.
      auto without = std::make_unique<ObsEpoch>(*clean_epoch);
      without->sats[i] = without->sats[without->num_sats - 1];
      --without->num_sats;
      const gnss::SppSolution reference = solve(*without, systems);
      if (!reference.ok() || reference.num_satellites != clean.num_satellites - 1)
        continue;  // the satellite was not used (mask, no ephemeris)
      auto biased = std::make_unique<ObsEpoch>(*clean_epoch);
      for (SignalObs& s : biased->sats[i].view())
        s.pseudorange_m += 30.0;
      const gnss::SppSolution fde = solve(*biased, systems);
      ++trials;
      SCOPED_TRACE(fmt::format("{} biased by 30 m", sat));
      ASSERT_TRUE(fde.ok()) << gnss::to_string(fde.status);
      ASSERT_EQ(fde.num_excluded, 1);
      EXPECT_EQ(fde.excluded[0], sat);
      EXPECT_EQ(fde.num_satellites, clean.num_satellites - 1);
      EXPECT_LT((fde.position_ecef_m - reference.position_ecef_m).norm(), 1e-3);
      // The error after exclusion stays within the clean solution's
      // protection levels (its error bound), and below that of the biased
      // solution without exclusion.
      const Eigen::Vector3d e = frame.to_enu(fde.position_ecef_m);
      EXPECT_LT(std::hypot(e.x(), e.y()), clean.hpl_m);
      EXPECT_LT(std::abs(e.z()), clean.vpl_m);
      gnss::SppConfig no_fde = config(systems);
      no_fde.fault_exclusion = false;
      const gnss::SppSolution unprotected = gnss::SppSolver(no_fde).solve(*biased, store_, iono_);
      const double error = e.norm();
      const double error_biased = (unprotected.position_ecef_m - truth_).norm();
      std::printf("  %s: error %.2f m biased, %.2f m after exclusion (HPL %.1f, VPL %.1f m)\n",
                  fmt::format("{}", sat).c_str(), error_biased, error, clean.hpl_m, clean.vpl_m);
      EXPECT_LT(error, error_biased);
    }
    EXPECT_GE(trials, min_trials);
  }

  gnss::EphemerisStore store_{64};
  IonoUtcParams iono_;
  Eigen::Vector3d truth_;
};

TEST_F(SppFdeNya1, GivenMultiGnssEpochWhenOneSatelliteBiased30mThenFdeExcludesExactlyIt) {
  check_epoch(1200, "GEC", 15);  // 10:00 GPST
}

TEST_F(SppFdeNya1, GivenGpsOnlyEpochWhenOneSatelliteBiased30mThenFdeExcludesExactlyIt) {
  check_epoch(600, "G", 7);  // 05:00 GPST
}

}  // namespace
}  // namespace gici
