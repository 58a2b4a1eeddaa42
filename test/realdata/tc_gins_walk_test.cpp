// SPP tight coupling on gins-walk (u-blox RXM-RAWX, handheld, 4 Hz, with
// the gins IMU log) against the receiver's own RTK-fixed track
// gnss_1730_sf.pos, and SPP alone on the same epochs.
//
// The track's frame is offset from the broadcast-orbit frame by several
// metres (spp_gins_walk_test.cpp: RTKLIB's SPP shows the same offset), so
// both solutions are compared after removing one common offset: the mean
// of SPP's differences over the compared epochs. The IMU mounting
// (180, 0, -90) deg and the 5 cm lever arm are the data set's; the handheld
// IMU trembles, so rest is judged with a 0.4 m/s^2 accelerometer scatter,
// and the heading is set once the walker moves at 0.8 m/s.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <map>
#include <set>
#include <string>

#include "gici/core/geodesy.hpp"
#include "gici/solution/pos_file.hpp"
#include "gins_walk_rinex.hpp"
#include "lc_pipeline.hpp"

namespace gici {
namespace {

namespace fs = std::filesystem;
const fs::path kDir = fs::path(GICI_SHARED_DATA_DIR) / "gins-walk";
constexpr std::int64_t kTenMs = 10 * kNsPerMs;

// Horizontal differences (north, east; m) from the fixed epochs of the track.
std::map<std::int64_t, Eigen::Vector2d> differences(const std::string& path,
                                                    const std::vector<NavSolution>& reference) {
  std::map<std::int64_t, const NavSolution*> ref;
  for (const NavSolution& s : reference) {
    if (s.quality == SolutionQuality::kFix)
      ref[(s.time.ns() + kTenMs / 2) / kTenMs] = &s;
  }
  std::map<std::int64_t, Eigen::Vector2d> out;
  auto sol = solution::read_pos_file(path);
  if (!sol.ok()) {
    ADD_FAILURE() << sol.error().message();
    return out;
  }
  for (const NavSolution& s : sol->solutions) {
    const std::int64_t key = (s.time.ns() + kTenMs / 2) / kTenMs;
    const auto it = ref.find(key);
    if (it == ref.end() || s.quality == SolutionQuality::kNone)
      continue;
    const Geodetic r = ecef_to_geodetic(it->second->position_ecef_m);
    const Eigen::Vector3d d =
        ecef_to_enu_vector(s.position_ecef_m - it->second->position_ecef_m, r);
    out[key] = Eigen::Vector2d(d.y(), d.x());
  }
  return out;
}

TEST(TcGinsWalk, GivenTheRawUbxAndTheImuThenSppTcIsFarCloserToTheRtkTrackThanSppAlone) {
  if (!fs::exists(kDir / "gnss_1730.ubx") || !fs::exists(kDir / "imu_1730.csv") ||
      !fs::exists(kDir / "gnss_1730_sf.pos"))
    GTEST_SKIP() << "real data folder missing: " << kDir;
  const testing::WalkRinex files =
      testing::write_gins_walk_rinex(kDir / "gnss_1730.ubx", "gici_tc_walk");
  ASSERT_TRUE(files.ok);

  pos::LcOptions o;
  o.coupling = pos::Coupling::kSppTight;
  o.spp.inputs = {files.obs, files.nav};
  o.imu = (kDir / "imu_1730.csv").string();
  o.output = (fs::temp_directory_path() / ("gici_tc_walk_" + std::to_string(::getpid()) + ".pos"))
                 .string();
  o.mounting_rpy_deg = Eigen::Vector3d(180.0, 0.0, -90.0);
  o.imu_time_offset_s = 0.0;  // "no logging offset applied upstream"
  o.lc.tight_coupling = true;
  o.lc.lever_arm_body_m = Eigen::Vector3d(0.0, -0.05, 0.0);
  o.lc.heading_min_speed_m_s = 0.8;
  o.lc.alignment.max_accel_std_m_s2 = 0.4;
  auto run = pos::run_lc(o);
  ASSERT_TRUE(run.ok()) << run.error().message();

  auto ref = solution::read_pos_file((kDir / "gnss_1730_sf.pos").string());
  ASSERT_TRUE(ref.ok());
  const auto spp = differences(run->spp_output, ref->solutions);
  const auto tc = differences(o.output, ref->solutions);
  std::set<std::int64_t> common;
  for (const auto& [k, d] : tc) {
    if (spp.count(k) > 0)
      common.insert(k);
  }
  ASSERT_GT(common.size(), 250u);  // of 349 fixed epochs; TC starts once the heading is set
  Eigen::Vector2d offset = Eigen::Vector2d::Zero();
  for (const std::int64_t k : common)
    offset += spp.at(k);
  offset /= static_cast<double>(common.size());
  double spp_sq = 0.0, tc_sq = 0.0;
  for (const std::int64_t k : common) {
    spp_sq += (spp.at(k) - offset).squaredNorm();
    tc_sq += (tc.at(k) - offset).squaredNorm();
  }
  const double spp_rms = std::sqrt(spp_sq / static_cast<double>(common.size()));
  const double tc_rms = std::sqrt(tc_sq / static_cast<double>(common.size()));
  std::printf(
      "gins-walk, %zu fixed epochs, common offset N %.2f E %.2f m removed: horizontal RMS SPP "
      "%.3f m, SPP-TC %.3f m; %llu pseudorange / %llu range-rate factors, %llu / %llu screened\n",
      common.size(), offset.x(), offset.y(), spp_rms, tc_rms,
      static_cast<unsigned long long>(run->counters.pseudoranges),
      static_cast<unsigned long long>(run->counters.range_rates),
      static_cast<unsigned long long>(run->counters.pseudoranges_screened),
      static_cast<unsigned long long>(run->counters.range_rates_screened));
  // Measured: SPP 1.64 m, SPP-TC 0.49 m.
  EXPECT_GT(spp_rms, 1.2);
  EXPECT_LT(tc_rms, 0.6);
  EXPECT_LT(tc_rms, 0.4 * spp_rms);
  std::error_code ec;
  for (const std::string& p : {files.obs, files.nav, o.output, run->spp_output})
    fs::remove(p, ec);
}

}  // namespace
}  // namespace gici
