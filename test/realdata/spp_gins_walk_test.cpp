// SPP on gins-walk (u-blox RXM-RAWX + SFRBX, handheld, 536 epochs at 4 Hz)
// against gnss_1730_sf.pos. That track is the receiver's own RTK solution
// (NAV-PVT, see test/unit/drivers/ubx_walk_reference_test.cpp): relative to a
// correction base whose coordinates the data do not give, with heights above
// mean sea level (the receiver's geoid: ellipsoidal = MSL - 21.39 m here).
//
// The capture is decoded with drivers/ubx, written to RINEX 3.04 with
// drivers/rinex and run through gici-pos' pipeline. Independent satellite
// sets (GPS L1 C/A only; Galileo E1 only) both sit a near-constant ~8 m
// north-east of the track (scatter under 2 m while the walker turns), and
// RTKLIB's rnx2rtkp -p 0 on convbin's RINEX of the same file gives the same
// GPS offset (dN +3.92, dE +7.40 m, docs/formats.md): the 8-9 m are an
// offset of the reference frame of the track, not of the decoder.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include <unistd.h>

#include "gici/core/geodesy.hpp"
#include "gici/solution/pos_file.hpp"
#include "gins_walk_rinex.hpp"
#include "pos_pipeline.hpp"

namespace gici {
namespace {

namespace fs = std::filesystem;
const fs::path kDir = fs::path(GICI_SHARED_DATA_DIR) / "gins-walk";
constexpr std::int64_t kTenMs = 10 * kNsPerMs;
constexpr double kUndulation_m = -21.39;  // ellipsoidal - MSL height of NAV-PVT here

struct Offsets {
  std::size_t epochs = 0;
  double dn_mean = 0, de_mean = 0, du_mean = 0;  // SPP - reference (m), du vs ellipsoidal
  double dn_sd = 0, de_sd = 0;
};

class SppGinsWalk : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    if (!fs::exists(kDir / "gnss_1730.ubx")) {
      return;
    }
    const testing::WalkRinex files =
        testing::write_gins_walk_rinex(kDir / "gnss_1730.ubx", "gici_walk");
    ASSERT_TRUE(files.ok);
    obs_ = files.obs;
    nav_ = files.nav;
  }
  static void TearDownTestSuite() {
    std::error_code ec;
    fs::remove(obs_, ec);
    fs::remove(nav_, ec);
  }
  void SetUp() override {
    if (!fs::exists(kDir / "gnss_1730.ubx") || !fs::exists(kDir / "gnss_1730_sf.pos")) {
      GTEST_SKIP() << "real data folder missing: " << kDir;
    }
  }

  static Offsets run(const std::string& systems) {
    pos::PosOptions o;
    o.inputs = {obs_, nav_};
    o.output =
        (fs::temp_directory_path() / ("gici_walk_" + systems + std::to_string(::getpid()) + ".pos"))
            .string();
    o.spp.systems.fill(false);
    for (char ch : systems) {
      o.spp.systems[static_cast<std::size_t>(*system_from_rinex_letter(ch))] = true;
    }
    auto summary = pos::run(o);
    EXPECT_TRUE(summary.ok()) << summary.error().message();
    auto ours = solution::read_pos_file(o.output);
    auto ref = solution::read_pos_file((kDir / "gnss_1730_sf.pos").string());
    std::error_code ec;
    fs::remove(o.output, ec);
    Offsets f;
    if (!ours.ok() || !ref.ok()) {
      ADD_FAILURE() << "cannot read the solutions";
      return f;
    }
    std::map<std::int64_t, Geodetic> truth;
    for (const NavSolution& s : ref->solutions) {
      truth[(s.time.ns() + kTenMs / 2) / kTenMs] = ecef_to_geodetic(s.position_ecef_m);
    }
    std::vector<double> dn, de;
    for (const NavSolution& s : ours->solutions) {
      const auto it = truth.find((s.time.ns() + kTenMs / 2) / kTenMs);
      if (it == truth.end() || s.quality == SolutionQuality::kNone) {
        continue;
      }
      const Geodetic g = ecef_to_geodetic(s.position_ecef_m);
      const Geodetic& r = it->second;
      dn.push_back((g.lat_rad - r.lat_rad) * kWgs84Ellipsoid.a_m);
      de.push_back((g.lon_rad - r.lon_rad) * kWgs84Ellipsoid.a_m * std::cos(r.lat_rad));
      f.du_mean += g.h_m - (r.h_m + kUndulation_m);
    }
    f.epochs = dn.size();
    if (f.epochs == 0) {
      return f;
    }
    const auto mean_sd = [](const std::vector<double>& v, double& mean, double& sd) {
      mean = 0;
      for (double x : v)
        mean += x;
      mean /= static_cast<double>(v.size());
      sd = 0;
      for (double x : v)
        sd += (x - mean) * (x - mean);
      sd = std::sqrt(sd / static_cast<double>(v.size()));
    };
    mean_sd(dn, f.dn_mean, f.dn_sd);
    mean_sd(de, f.de_mean, f.de_sd);
    f.du_mean /= static_cast<double>(f.epochs);
    std::printf(
        "gins-walk SPP %s vs .pos: %zu epochs, dN %.2f (sd %.2f) dE %.2f (sd %.2f) "
        "dU %.2f m (ellipsoidal)\n",
        systems.c_str(), f.epochs, f.dn_mean, f.dn_sd, f.de_mean, f.de_sd, f.du_mean);
    return f;
  }

  static inline std::string obs_;
  static inline std::string nav_;
};

TEST_F(SppGinsWalk, GivenGpsOnlyThenTheOffsetFromTheTrackEqualsRtklibsAndIsNearlyConstant) {
  const Offsets f = run("G");
  EXPECT_GE(f.epochs, 520u);
  // rnx2rtkp -p 0 -sys G on convbin's RINEX: dN +3.92 (sd 0.73), dE +7.40 (sd 0.64).
  EXPECT_NEAR(f.dn_mean, 3.92, 0.5);
  EXPECT_NEAR(f.de_mean, 7.40, 0.5);
  EXPECT_LT(f.dn_sd, 1.0);
  EXPECT_LT(f.de_sd, 1.0);
}

TEST_F(SppGinsWalk, GivenGalileoOnlyThenOtherSatellitesShowTheSameOffset) {
  const Offsets f = run("E");
  EXPECT_GE(f.epochs, 520u);
  const double h = std::hypot(f.dn_mean, f.de_mean);
  EXPECT_GT(h, 6.0);
  EXPECT_LT(h, 9.0);
  EXPECT_GT(f.dn_mean, 0.0);
  EXPECT_GT(f.de_mean, 0.0);
  EXPECT_LT(f.dn_sd, 2.0);
  EXPECT_LT(f.de_sd, 2.0);
}

}  // namespace
}  // namespace gici
