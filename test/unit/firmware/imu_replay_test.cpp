// HIL replay of a real IMU log (gins-drive) into the BMI088 register model:
// the driver reads the recorded values back through SPI, FIFO and interrupt.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "gici/bmi088/bmi088.hpp"
#include "gici/replay/imu_replay.hpp"
#include "gici/sim/sim_bmi088.hpp"
#include "gici/sim/sim_clock.hpp"
#include "gici/sim/sim_spi.hpp"

namespace gici::replay {
namespace {

const std::string kDir = std::string(GICI_SHARED_DATA_DIR) + "/gins-drive";

#define REQUIRE_GINS()                                                   \
  if (!std::filesystem::exists(kDir + "/imu_1934.csv")) {                \
    GTEST_SKIP() << "real data folder absent: " << kDir << " not found"; \
  }

TEST(ImuReplay, GivenTheGinsDriveLogThenTheModelIsConfiguredNearestToItsRate) {
  REQUIRE_GINS();
  auto rec = load_gins_imu(kDir + "/imu_1934.csv", kDir + "/imu_1934.csv.tag");
  ASSERT_TRUE(rec.ok()) << rec.error().message();
  EXPECT_GT(rec->records.size(), 54000u);
  EXPECT_NEAR(rec->rate_hz, 100.0, 1.0);
  const bmi088::Bmi088Config c = model_config_for(*rec);
  EXPECT_EQ(c.accel_odr_hz, 100.0);
  EXPECT_EQ(c.gyro_odr_hz, 100.0);
  EXPECT_EQ(c.gyro_watermark_frames, 5u);
  EXPECT_TRUE(bmi088::validate(c).ok());
}

// Over the first 60 s of the drive: every gyro value the driver delivers
// equals the record the hold rule gives at its time stamp to within one LSB.
// The driver delivers the accelerometer interpolated to the gyro time from
// its two neighbouring accel samples (extrapolated from the last two when the
// next is not read yet, bmi088.hpp): the accel values equal that rule applied
// to the records held at the accel die's own sample instants (taken from the
// model's truth calls), within one LSB (an extrapolated value within its
// rounding bound 0.5 (1 + 2 w / T) LSB, w the extrapolation span).
TEST(ImuReplay, GivenTheGinsDriveLogWhenReplayedIntoTheModelThenTheDriverReadsItBackWithinOneLsb) {
  REQUIRE_GINS();
  auto rec = load_gins_imu(kDir + "/imu_1934.csv", kDir + "/imu_1934.csv.tag");
  ASSERT_TRUE(rec.ok()) << rec.error().message();
  constexpr std::int64_t kBeginNs = 2'000'000'000;
  const std::int64_t offset = kBeginNs - rec->records.front().time.ns();
  const ImuReplayTruth truth(*rec, offset);
  sim::SimClock clock(sim::ClockMode::kMaxSpeed, 0);
  std::vector<std::int64_t> sampled;  // every instant either die sampled the truth
  sampled.reserve(40000);
  sim::SimBmi088 model(clock, [&truth, &sampled](std::int64_t t) {
    sampled.push_back(t);
    return truth.at(t);
  });
  sim::SimSpi accel("imu_accel", model.accel_model());
  sim::SimSpi gyro("imu_gyro", model.gyro_model());
  const bmi088::Bmi088Config config = model_config_for(*rec);
  auto imu =
      bmi088::Bmi088::probe(accel, gyro, model.accel_int1(), model.gyro_int3(), clock, config);
  ASSERT_TRUE(imu.ok()) << imu.error().message();
  auto values = bmi088::validate(config);
  ASSERT_TRUE(values.ok());
  const double acc_lsb = values->accel_m_s2_per_lsb;
  const double gyr_lsb = values->gyro_rad_s_per_lsb;

  std::array<ImuSample, bmi088::Bmi088::kMaxSamplesPerRead> out{};
  std::uint64_t checked = 0;
  std::uint64_t acc_bad = 0;
  std::uint64_t gyr_bad = 0;
  double acc_worst = 0.0;           // interpolated values against the rule
  double extrapolated_worst = 0.0;  // extrapolated values (bound 0.5 (1 + 2 w / T))
  std::uint64_t extrapolated_values = 0;
  double gyr_worst = 0.0;
  double held_worst = 0.0;  // accel against the record held at the gyro time
  std::size_t first_index = 0;
  std::size_t last_index = 0;
  std::vector<ImuSample> got;
  while (clock.now() < kBeginNs + 60'000'000'000) {
    auto n = (*imu)->read(out, 200'000'000);
    ASSERT_TRUE(n.ok()) << n.error().message();
    got.insert(got.end(), out.begin(), out.begin() + static_cast<std::ptrdiff_t>(*n));
  }
  ASSERT_FALSE(got.empty());
  // The accel die's instants: those off the gyro grid (a shared instant
  // gives the same value to both dies).
  const std::int64_t gyro_period = values->gyro_period_ns;
  const std::int64_t g0 = got.front().t.ns();
  std::vector<std::int64_t> acc_times;
  for (std::int64_t t : sampled) {
    if (((t - g0) % gyro_period + gyro_period) % gyro_period != 0)
      acc_times.push_back(t);
  }
  std::sort(acc_times.begin(), acc_times.end());
  acc_times.erase(std::unique(acc_times.begin(), acc_times.end()), acc_times.end());
  ASSERT_GT(acc_times.size(), 2u);
  const auto acc_value = [&](std::int64_t t, int k) {
    return truth.at(t).specific_force_m_s2[static_cast<std::size_t>(k)];
  };
  {
    for (std::size_t i = 0; i < got.size(); ++i) {
      ImuSample* o = &got[i];
      const std::int64_t t = o->t.ns();
      if (t < kBeginNs)
        continue;
      const std::size_t index = truth.index_at(t);
      if (checked == 0)
        first_index = index;
      last_index = index;
      const sim::ImuTruth want = truth.at(t);
      // Accel neighbours: a1 <= t < a2, and a0 before a1.
      const auto next = std::upper_bound(acc_times.begin(), acc_times.end(), t);
      ASSERT_GE(next - acc_times.begin(), 2);
      const bool have_next = next != acc_times.end();
      const std::int64_t a1 = *(next - 1);
      const std::int64_t a0 = *(next - 2);
      for (int k = 0; k < 3; ++k) {
        const double w = static_cast<double>(t - a1);
        const double extrapolated = acc_value(a1, k) + (acc_value(a1, k) - acc_value(a0, k)) * w /
                                                           static_cast<double>(a1 - a0);
        const double interpolated =
            have_next ? acc_value(a1, k) + (acc_value(*next, k) - acc_value(a1, k)) * w /
                                               static_cast<double>(*next - a1)
                      : extrapolated;
        // Rounding to the LSB (0.5 each) bounds the interpolated value to
        // 0.5 LSB of the rule; the extrapolated one to 0.5 (1 + 2 w / T).
        const double extrapolation_bound = 0.5 * (1.0 + 2.0 * w / static_cast<double>(a1 - a0));
        const double di = std::abs(o->accel_m_s2[k] - interpolated) / acc_lsb;
        const double de = std::abs(o->accel_m_s2[k] - extrapolated) / acc_lsb;
        const bool extrapolated_fits = de <= extrapolation_bound && de < di;
        const double da = extrapolated_fits ? 0.0 : di;  // di > 1 fails below
        if (extrapolated_fits) {
          ++extrapolated_values;
          extrapolated_worst = std::max(extrapolated_worst, de);
        }
        const double dg = std::abs(o->gyro_rad_s[k] - want.angular_rate_rad_s[k]) / gyr_lsb;
        held_worst = std::max(held_worst,
                              std::abs(o->accel_m_s2[k] - want.specific_force_m_s2[k]) / acc_lsb);
        acc_worst = std::max(acc_worst, da);
        gyr_worst = std::max(gyr_worst, dg);
        acc_bad += da > 1.0 ? 1 : 0;
        gyr_bad += dg > 1.0 ? 1 : 0;
      }
      ++checked;
    }
  }
  EXPECT_GT(checked, 5900u);
  EXPECT_LT(checked, 6100u);
  EXPECT_EQ(acc_bad, 0u) << "worst " << acc_worst << " LSB";
  EXPECT_EQ(gyr_bad, 0u) << "worst " << gyr_worst << " LSB";
  // The samples walk through the recording in order, about one record each.
  EXPECT_EQ(first_index, 0u);
  EXPECT_NEAR(static_cast<double>(last_index), static_cast<double>(checked), 60.0);
  EXPECT_EQ((*imu)->counters().fifo_overflows, 0u);
  std::printf(
      "imu replay: %llu samples, accel interpolated worst %.3f LSB, %llu values extrapolated "
      "worst %.3f LSB (%.3f LSB from the record held at the gyro time), gyro %.3f LSB\n",
      static_cast<unsigned long long>(checked), acc_worst,
      static_cast<unsigned long long>(extrapolated_values), extrapolated_worst, held_worst,
      gyr_worst);
}

TEST(ImuReplay, GivenAMissingTagFileThenTheErrorNamesIt) {
  auto rec = load_gins_imu("/nonexistent/imu.csv", "/nonexistent/imu.csv.tag");
  ASSERT_FALSE(rec.ok());
  EXPECT_NE(rec.error().message().find("/nonexistent/imu.csv"), std::string_view::npos)
      << rec.error().message();
}

}  // namespace
}  // namespace gici::replay
