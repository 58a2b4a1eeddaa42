// gici-pos --mode lc on gins-drive: the real low-cost IMU and the RTK
// solution of the same car, GNSS withheld in windows over the drive: seven of
// 10 s (the peer's: 45, 110, 175, 240, 305, 370 and 435 s after the first
// epoch) and six of 30 s (60, 140, 220, 300, 380, 460 s). The drive has no
// independent truth; the withheld fixed RTK epochs are the reference (data
// README). Peer figures (data README, KF-GINS, GNSS position only, no motion
// constraints): 10 s gaps median 3.2 m, max 12.4 m; 30 s gaps median 25 m,
// max 57 m, at the end of the gaps.
//
// Mounting: the README gives (roll, pitch, yaw) = (180, -6.79, 185.35) deg;
// in this project's convention (body = Rz(yaw) Ry(pitch) Rx(roll) raw) the
// pitch is +6.79: with -6.79 the car's velocity in the body frame points
// 13.6 deg (twice the tilt) downwards while it drives on level roads, with
// +6.79 it lies along the body's forward axis to within 1 deg.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "lc_pipeline.hpp"

namespace gici::pos {
namespace {

std::string data_dir() {
  return std::string(GICI_SHARED_DATA_DIR) + "/gins-drive";
}

LcOptions drive_options() {
  LcOptions o;
  o.imu = data_dir() + "/imu_1934.csv";
  o.gnss = data_dir() + "/gnss_1934_sf.pos";
  o.output = std::string(GICI_BINARY_DIR) + "/lc_gins_drive_test.pos";
  // Mounting and lever arm as the data README gives them (IMU at (0, 0,
  // -0.65) m, antenna at (0, -0.05, -0.65) m, forward-right-down).
  o.mounting_rpy_deg = Eigen::Vector3d(180.0, 6.79, 185.35);
  o.lc.lever_arm_body_m = Eigen::Vector3d(0.0, -0.05, 0.0);
  return o;
}

const std::vector<std::pair<double, double>> kTenSecond = {
    {45, 55}, {110, 120}, {175, 185}, {240, 250}, {305, 315}, {370, 380}, {435, 445}};
const std::vector<std::pair<double, double>> kThirtySecond = {{60, 90},   {140, 170}, {220, 250},
                                                              {300, 330}, {380, 410}, {460, 490}};

// Median and max of the horizontal errors at the ends of the windows; every
// window must have been evaluated.
std::pair<double, double> median_max(const LcSummary& s) {
  std::vector<double> e;
  for (const OutageResult& r : s.outages) {
    EXPECT_TRUE(r.evaluated) << r.from_s;
    if (r.evaluated)
      e.push_back(r.horizontal_error_m);
  }
  if (e.empty())
    return {1e9, 1e9};
  std::sort(e.begin(), e.end());
  const std::size_t n = e.size();
  return {n % 2 ? e[n / 2] : 0.5 * (e[n / 2 - 1] + e[n / 2]), e.back()};
}

TEST(LcGinsDrive, GivenTenSecondOutagesThenTheBridgedErrorBeatsThePeerAndTheOffsetIsFound) {
  if (!std::filesystem::exists(data_dir()))
    GTEST_SKIP() << data_dir() << " is absent";
  LcOptions o = drive_options();
  o.outages = kTenSecond;
  auto s = run_lc(o);
  ASSERT_TRUE(s.ok()) << s.error().message();
  // The logging offset: the README measures about -0.25 s by matching GNSS
  // course changes with the integrated yaw rate; estimated here at -0.237 s.
  EXPECT_TRUE(s->time_offset_estimated);
  EXPECT_GT(s->time_offset_s, -0.30);
  EXPECT_LT(s->time_offset_s, -0.20);
  EXPECT_EQ(s->counters.alignments, 1u);
  EXPECT_EQ(s->counters.imu_refused, 0u);
  EXPECT_EQ(s->dead_reckoning, s->gnss_withheld);
  // With GNSS the fused antenna track follows the fixes: 5.2 cm measured.
  EXPECT_LT(s->aided_horizontal_rms_m, 0.08);
  // Without motion constraints, as the peer: 2.3 m median, 7.0 m max measured.
  const auto [median, max] = median_max(*s);
  EXPECT_LT(median, 3.2);
  EXPECT_LT(max, 12.4);
  // With the non-holonomic constraint: 0.62 m median, 4.8 m max measured (the
  // issue's aim: a median under 1 m).
  o.lc.non_holonomic = true;
  auto c = run_lc(o);
  ASSERT_TRUE(c.ok()) << c.error().message();
  const auto [median_c, max_c] = median_max(*c);
  EXPECT_LT(median_c, 1.0);
  EXPECT_LT(max_c, 6.0);
  EXPECT_GT(c->counters.non_holonomic, 1000u);
}

TEST(LcGinsDrive, GivenThirtySecondOutagesThenTheBridgedErrorBeatsThePeer) {
  if (!std::filesystem::exists(data_dir()))
    GTEST_SKIP() << data_dir() << " is absent";
  LcOptions o = drive_options();
  o.outages = kThirtySecond;
  o.lc.non_holonomic = true;
  auto s = run_lc(o);
  ASSERT_TRUE(s.ok()) << s.error().message();
  // 8.7 m median, 30.0 m max measured; the peer (no constraints) 25 m, 57 m.
  const auto [median, max] = median_max(*s);
  EXPECT_LT(median, 25.0);
  EXPECT_LT(max, 57.0);
}

TEST(LcGinsDrive, GivenABadOutageListOrAMissingFileThenTheErrorNamesIt) {
  auto bad = parse_outages("10:5");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message().find("10:5"), std::string::npos);
  auto overlap = parse_outages("10:20,15:30");
  ASSERT_FALSE(overlap.ok());
  EXPECT_NE(overlap.error().message().find("overlap"), std::string::npos);
  auto junk = parse_outages("45:55,110:12x");
  ASSERT_FALSE(junk.ok());
  EXPECT_NE(junk.error().message().find("12x"), std::string::npos);
  auto good = parse_outages("110:120,45:55");
  ASSERT_TRUE(good.ok());
  EXPECT_EQ(good->front().first, 45.0);
  LcOptions o = drive_options();
  o.imu = "/nonexistent/imu.csv";
  auto missing = run_lc(o);
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.error().message().find("/nonexistent/imu.csv"), std::string::npos)
      << missing.error().message();
}

}  // namespace
}  // namespace gici::pos
