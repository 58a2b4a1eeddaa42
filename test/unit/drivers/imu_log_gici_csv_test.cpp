// The gici IMU CSV reader: the documented layout, and bad input answered
// with the file, the line and the reason.
#include <gtest/gtest.h>

#include <string>

#include "gici/imu_log/gici_csv.hpp"

namespace gici::imu_log {
namespace {

const char* kGood =
    "# gici IMU CSV: gps_week,gps_tow_s,ax,ay,az,gx,gy,gz\r\n"
    "gps_week,gps_tow_s,ax_m_s2,ay_m_s2,az_m_s2,gx_rad_s,gy_rad_s,gz_rad_s\r\n"
    "2176,282600.000000,-0.06272493,0.02315398,-9.80528366,0.0005071338,0.0006469557,0."
    "0030239722\r\n"
    "2176,282600.010000,-0.07145338,0.02424444,-9.79453562,-0.0011428813,0.0003507014,-2.4e-4\n";

TEST(GiciImuCsv, GivenTheDocumentedLayoutWhenParsedThenSamplesCarryGpsTimeAndSiUnits) {
  auto csv = parse_gici_imu_csv(kGood, "imu.csv");
  ASSERT_TRUE(csv.ok()) << csv.error().message();
  ASSERT_EQ(csv->samples.size(), 2U);
  ASSERT_EQ(csv->comments.size(), 1U);
  EXPECT_EQ(csv->samples[0].time, GpsTime::from_week_tow(2176, 282600.0));
  EXPECT_EQ(csv->samples[1].time - csv->samples[0].time, Duration::from_ms(10));
  EXPECT_DOUBLE_EQ(csv->samples[0].accel_m_s2[2], -9.80528366);
  EXPECT_DOUBLE_EQ(csv->samples[1].gyro_rad_s[2], -2.4e-4);
}

std::string error_of(const std::string& text) {
  auto csv = parse_gici_imu_csv(text, "imu.csv");
  return csv.ok() ? std::string("no error") : std::string(csv.error().message());
}

TEST(GiciImuCsv, GivenBadLinesWhenParsedThenTheErrorNamesFileLineAndReason) {
  const std::string head = "gps_week,gps_tow_s,ax,ay,az,gx,gy,gz\n";
  const std::string ok = "2176,1.0,0,0,-9.8,0,0,0\n";
  EXPECT_EQ(error_of(head + ok + "2176,2.0,0,0,-9.8,0,0\n"),
            "imu.csv:3: 7 fields, expected 8 (gps_week,gps_tow_s,ax,ay,az,gx,gy,gz)");
  EXPECT_EQ(error_of(head + "2176,2.0,0,0,-9.8,0,0,0,1\n"),
            "imu.csv:2: more than 8 fields (gps_week,gps_tow_s,ax,ay,az,gx,gy,gz)");
  EXPECT_EQ(error_of(ok + "2176,2.0,0,x,-9.8,0,0,0\n"),
            "imu.csv:2: field 4 is not a finite number");
  EXPECT_EQ(error_of(ok + "2176,2.0,0,0,nan,0,0,0\n"), "imu.csv:2: field 5 is not a finite number");
  EXPECT_EQ(error_of("2176.5,2.0,0,0,-9.8,0,0,0\n"),
            "imu.csv:1: GPS week must be a whole number in 0..9999");
  EXPECT_EQ(error_of("2176,604800,0,0,-9.8,0,0,0\n"),
            "imu.csv:1: GPS seconds of week outside [0, 604800)");
  EXPECT_EQ(error_of("2176,1,0,0,-9.8e4,0,0,0\n"), "imu.csv:1: specific force beyond +-2000 m/s^2");
  EXPECT_EQ(error_of("2176,1,0,0,-9.8,0,0,1000\n"), "imu.csv:1: angular rate beyond +-100 rad/s");
  EXPECT_EQ(error_of(ok + ok), "imu.csv:2: time does not increase");
  EXPECT_EQ(error_of(head), "imu.csv: no samples");
  EXPECT_EQ(error_of(ok + "2176,2.0,0,0,-9.8,0,0,"), "imu.csv:2: field 8 is not a finite number");
  EXPECT_EQ(error_of(""), "imu.csv: no samples");
}

TEST(GiciImuCsv, GivenAMissingFileThenTheErrorNamesIt) {
  auto csv = read_gici_imu_csv("/nonexistent/imu.csv");
  ASSERT_FALSE(csv.ok());
  EXPECT_EQ(std::string(csv.error().message()), "/nonexistent/imu.csv: cannot open");
}

}  // namespace
}  // namespace gici::imu_log
