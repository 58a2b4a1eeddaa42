// StatusLine and ReferenceTrack (status_line.hpp): the firmware's running
// status on the log. The SPP solutions here are built by hand (a known
// position and covariance), so the printed accuracy and errors have an exact
// expectation.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <string>

#include "gici/core/alloc_counter.hpp"
#include "gici/core/geodesy.hpp"
#include "gici/fw/status_line.hpp"
#include "gici/solution/pos_file.hpp"

namespace gici::fw {
namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

const Geodetic kSite{35.0 * kDeg, 139.5 * kDeg, 50.0};

GpsTime at(double seconds_of_week) {
  return GpsTime::from_week_tow(2176, seconds_of_week);
}

gnss::SppSolution solution(double sow, const Eigen::Vector3d& enu_offset_m) {
  gnss::SppSolution s;
  s.time = at(sow);
  s.status = gnss::SppStatus::kOk;
  const Eigen::Matrix3d r = rotation_ecef_to_enu(kSite);
  s.position_ecef_m = geodetic_to_ecef(kSite) + r.transpose() * enu_offset_m;
  // sd E 3, N 4 (H 5), U 2, in ENU; rotated to ECEF.
  const Eigen::Matrix3d enu = Eigen::Vector3d(9.0, 16.0, 4.0).asDiagonal();
  s.position_cov_ecef_m2 = r.transpose() * enu * r;
  s.num_satellites = 9;
  s.dops.hdop = 1.25;
  return s;
}

std::string line_of(const StatusLine& status, const gnss::SppSolution& s) {
  char buffer[StatusLine::kMaxLine + 1];
  const std::size_t n = status.format(s, nullptr, buffer, sizeof buffer);
  return std::string(buffer, n);
}

// A .pos track (the project's writer, ECEF columns) of the site moving 1 m
// east per second, 10 epochs.
std::string write_track() {
  const std::string path = (std::filesystem::temp_directory_path() /
                            ("gici_status_track_" + std::to_string(::getpid()) + ".pos"))
                               .string();
  solution::PosFormat format;
  format.coordinates = solution::PosCoordinates::kXyz;
  auto writer = solution::PosFileWriter::open(path, solution::PosHeader{}, format);
  EXPECT_TRUE(writer.ok()) << writer.error().message();
  const Eigen::Matrix3d r = rotation_ecef_to_enu(kSite);
  for (int k = 0; k < 10; ++k) {
    NavSolution s;
    s.time = at(100.0 + k);
    s.quality = SolutionQuality::kFix;
    s.position_ecef_m =
        geodetic_to_ecef(kSite) + r.transpose() * Eigen::Vector3d(static_cast<double>(k), 0, 0);
    EXPECT_TRUE(writer->write(s).ok());
  }
  EXPECT_TRUE(writer->close().ok());
  return path;
}

TEST(StatusLine, GivenAKnownCovarianceThenTheLineGivesItsHorizontalAndVerticalDeviation) {
  const StatusLine status(1.0, nullptr);
  const std::string line = line_of(status, solution(100.0, Eigen::Vector3d::Zero()));
  EXPECT_NE(line.find("SPP ok 9 sats HDOP 1.2 sd H 5.0 V 2.0 m"), std::string::npos) << line;
  EXPECT_NE(line.find("GPST"), std::string::npos) << line;
  EXPECT_LE(line.size(), StatusLine::kMaxLine);
}

TEST(StatusLine, GivenAFailedEpochThenTheLineSaysWhyAndGivesNoAccuracy) {
  const StatusLine status(1.0, nullptr);
  gnss::SppSolution s = solution(100.0, Eigen::Vector3d::Zero());
  s.status = gnss::SppStatus::kTooFewSatellites;
  const std::string line = line_of(status, s);
  EXPECT_NE(line.find("SPP too few satellites"), std::string::npos) << line;
  EXPECT_EQ(line.find("sd H"), std::string::npos) << line;
}

TEST(StatusLine, GivenAReferenceTrackThenTheErrorIsAgainstItsInterpolatedPosition) {
  const std::string path = write_track();
  auto track = ReferenceTrack::load(path);
  std::remove(path.c_str());
  ASSERT_TRUE(track.ok()) << track.error().message();
  EXPECT_EQ(track->size(), 10U);
  // At 104.5 s the track is 4.5 m east; the solution is 4.5 m east, 2 m north, 1 m up.
  const StatusLine status(1.0, &*track);
  const std::string line = line_of(status, solution(104.5, Eigen::Vector3d(4.5, 2.0, 1.0)));
  EXPECT_NE(line.find("SPP vs reference H 2.00 V 1.00 m"), std::string::npos) << line;
  // Outside the track: no comparison.
  const std::string outside = line_of(status, solution(120.0, Eigen::Vector3d::Zero()));
  EXPECT_EQ(outside.find("reference"), std::string::npos) << outside;
}

TEST(StatusLine, GivenAReceiverFixOfTheSameEpochThenTheLineGivesTheDifference) {
  StatusLine status(1.0, nullptr);
  const Eigen::Matrix3d r = rotation_ecef_to_enu(kSite);
  status.on_receiver_fix(at(99.0), geodetic_to_ecef(kSite));
  status.on_receiver_fix(at(100.0),
                         geodetic_to_ecef(kSite) + r.transpose() * Eigen::Vector3d(0, 3, 4));
  const std::string line = line_of(status, solution(100.0, Eigen::Vector3d::Zero()));
  EXPECT_NE(line.find("vs receiver fix H 3.00 V 4.00 m"), std::string::npos) << line;
  // A fix of another epoch is not compared.
  const std::string other = line_of(status, solution(101.0, Eigen::Vector3d::Zero()));
  EXPECT_EQ(other.find("receiver fix"), std::string::npos) << other;
}

TEST(StatusLine, GivenEpochsAt4HzThenOneLinePerIntervalIsWrittenAndNothingIsAllocated) {
  StatusLine status(1.0, nullptr);
  const gnss::SppSolution first = solution(200.0, Eigen::Vector3d::Zero());
  status.on_epoch(first, nullptr);  // the logger's first line may set up its thread state
  const alloc::Mark mark;
  for (int k = 1; k < 40; ++k)
    status.on_epoch(solution(200.0 + 0.25 * k, Eigen::Vector3d::Zero()), nullptr);
  EXPECT_EQ(mark.thread_allocations(), 0U);
  EXPECT_EQ(status.counts().epochs, 40U);
  EXPECT_EQ(status.counts().lines, 10U);  // 200, 201, ..., 209
}

TEST(StatusLine, GivenReceiverFixesWhenTheFixFollowsItsEpochThenTheLineWaitsForIt) {
  StatusLine status(1.0, nullptr);
  status.on_receiver_fix(at(299.0), geodetic_to_ecef(kSite));  // the stream carries fixes
  status.on_epoch(solution(300.0, Eigen::Vector3d::Zero()), nullptr);
  EXPECT_EQ(status.counts().lines, 0U);  // waiting for the fix of 300 s
  status.on_receiver_fix(at(300.0), geodetic_to_ecef(kSite));
  EXPECT_EQ(status.counts().lines, 1U);
  status.on_epoch(solution(301.0, Eigen::Vector3d::Zero()), nullptr);
  EXPECT_EQ(status.counts().lines, 1U);
  status.on_epoch(solution(302.0, Eigen::Vector3d::Zero()), nullptr);  // 301's fix never came
  EXPECT_EQ(status.counts().lines, 2U);
  status.flush();
  EXPECT_EQ(status.counts().lines, 3U);
}

TEST(ReferenceTrack, GivenAMissingFileThenTheErrorNamesIt) {
  auto track = ReferenceTrack::load("/nonexistent/truth.pos");
  ASSERT_FALSE(track.ok());
  EXPECT_NE(track.error().message().find("/nonexistent/truth.pos"), std::string::npos)
      << track.error().message();
}

}  // namespace
}  // namespace gici::fw
