// gici-pos --mode lc on gins-drive: the real low-cost IMU and the RTK
// solution of the same car, GNSS withheld in seven 10 s windows (the peer's
// windows: 45, 110, 175, 240, 305, 370 and 435 s after the first epoch). The
// drive has no independent truth; the withheld fixed RTK epochs are the
// reference (data README). Peer figures (data README, KF-GINS, GNSS position
// only): median 3.2 m, max 12.4 m at the end of the 10 s gaps.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <string>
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
  o.mounting_rpy_deg = Eigen::Vector3d(180.0, -6.79, 185.35);
  o.lc.lever_arm_body_m = Eigen::Vector3d(0.0, -0.05, 0.0);
  o.outages = {{45, 55}, {110, 120}, {175, 185}, {240, 250}, {305, 315}, {370, 380}, {435, 445}};
  return o;
}

TEST(LcGinsDrive, GivenTenSecondOutagesThenTheBridgedErrorBeatsThePeerAndTheOffsetIsFound) {
  if (!std::filesystem::exists(data_dir()))
    GTEST_SKIP() << data_dir() << " is absent";
  const LcOptions o = drive_options();
  auto s = run_lc(o);
  ASSERT_TRUE(s.ok()) << s.error().message();
  // The logging offset: the README measures about -0.25 s by matching GNSS
  // course changes with the integrated yaw rate; estimated here at -0.237 s.
  EXPECT_TRUE(s->time_offset_estimated);
  EXPECT_GT(s->time_offset_s, -0.30);
  EXPECT_LT(s->time_offset_s, -0.20);
  EXPECT_EQ(s->counters.alignments, 1u);
  EXPECT_EQ(s->counters.imu_refused, 0u);
  // With GNSS the fused antenna track follows the fixes: 5.3 cm measured.
  EXPECT_LT(s->aided_horizontal_rms_m, 0.08);
  // Every window evaluated; the errors at their ends (2.2 m median, 6.8 m
  // max measured) below the peer's 3.2 m and 12.4 m.
  std::vector<double> errors;
  for (const OutageResult& r : s->outages) {
    EXPECT_TRUE(r.evaluated) << r.from_s;
    if (r.evaluated)
      errors.push_back(r.horizontal_error_m);
  }
  ASSERT_EQ(errors.size(), 7u);
  std::sort(errors.begin(), errors.end());
  EXPECT_LT(errors[3], 3.2);
  EXPECT_LT(errors.back(), 12.4);
  EXPECT_EQ(s->dead_reckoning, s->gnss_withheld);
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
