#include "gici/replay/imu_replay.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <system_error>

#include "gici/imu_log/gici_csv.hpp"
#include "gici/imu_log/gins_csv.hpp"
#include "gici/imu_log/rtklib_tag.hpp"

namespace gici::replay {
namespace {

Status finish(ImuRecording& r) {
  if (r.records.size() < 2)
    return make_error(Errc::kInvalidArgument, "{}: fewer than two IMU samples", r.source);
  std::vector<std::int64_t> dt;
  dt.reserve(r.records.size() - 1);
  for (std::size_t i = 1; i < r.records.size(); ++i) {
    const std::int64_t d = (r.records[i].time - r.records[i - 1].time).ns();
    if (d <= 0) {
      return make_error(Errc::kInvalidArgument, "{}: sample {} is not later than the one before it",
                        r.source, i + 1);
    }
    dt.push_back(d);
  }
  std::nth_element(dt.begin(), dt.begin() + static_cast<std::ptrdiff_t>(dt.size() / 2), dt.end());
  r.rate_hz = 1e9 / static_cast<double>(dt[dt.size() / 2]);
  for (const ImuRecord& s : r.records) {
    for (int k = 0; k < 3; ++k) {
      r.peak_accel_m_s2 = std::max(r.peak_accel_m_s2, std::abs(s.accel_m_s2[k]));
      r.peak_gyro_rad_s = std::max(r.peak_gyro_rad_s, std::abs(s.gyro_rad_s[k]));
    }
  }
  return Status::success();
}

template <typename T, std::size_t N>
T nearest_on_log_scale(double rate_hz, const std::array<T, N>& choices) {
  T best = choices[0];
  double best_d = 1e300;
  for (const T& c : choices) {
    const double d = std::abs(std::log(c.odr_hz / rate_hz));
    if (d < best_d) {
      best_d = d;
      best = c;
    }
  }
  return best;
}

struct OdrChoice {
  double odr_hz;
  double bw_hz;
};

}  // namespace

Result<ImuRecording> load_gici_imu(const std::string& path) {
  auto csv = imu_log::read_gici_imu_csv(path);
  if (!csv.ok())
    return csv.error();
  ImuRecording r;
  r.source = path;
  r.records.reserve(csv->samples.size());
  for (const auto& s : csv->samples)
    r.records.push_back({s.time, s.accel_m_s2, s.gyro_rad_s});
  GICI_RETURN_IF_ERROR(finish(r));
  return r;
}

Result<ImuRecording> load_gins_imu(const std::string& csv_path, const std::string& tag_path) {
  auto tag = imu_log::read_rtklib_tag(tag_path);
  if (!tag.ok())
    return tag.error();
  if (tag->records.empty())
    return make_error(Errc::kInvalidArgument, "{}: no time-tag records", tag_path);
  std::error_code ec;
  const auto csv_size = std::filesystem::file_size(csv_path, ec);
  if (ec)
    return make_error(Errc::kIo, "{}: {}", csv_path, ec.message());
  imu_log::ParseOptions parse;
  // The logger counted CRLF line ends; a copy with LF only is shorter.
  parse.logged_with_crlf = tag->records.back().file_size > csv_size;
  auto log = imu_log::read_gins_imu_csv(csv_path, parse);
  if (!log.ok())
    return log.error();
  auto fit = imu_log::fit_counter_to_gps(*log, *tag);
  if (!fit.ok())
    return fit.error();
  ImuRecording r;
  r.source = csv_path;
  r.dropped_lines = log->dropped_lines;
  r.records.reserve(log->samples.size());
  for (const ImuSample& s : log->samples) {
    const GpsTime t = fit->to_gps(s.t);
    if (!r.records.empty() && t <= r.records.back().time) {
      ++r.dropped_lines;  // a repeated counter value
      continue;
    }
    r.records.push_back({t, s.accel_m_s2, s.gyro_rad_s});
  }
  GICI_RETURN_IF_ERROR(finish(r));
  return r;
}

bmi088::Bmi088Config model_config_for(const ImuRecording& recording, double watermark_s) {
  using bmi088::AccelRange;
  using bmi088::GyroRange;
  static constexpr std::array<OdrChoice, 8> kAccel{
      {{12.5, 0}, {25, 0}, {50, 0}, {100, 0}, {200, 0}, {400, 0}, {800, 0}, {1600, 0}}};
  static constexpr std::array<OdrChoice, 5> kGyro{
      {{100, 32}, {200, 64}, {400, 47}, {1000, 116}, {2000, 230}}};
  bmi088::Bmi088Config c;
  const double rate = recording.rate_hz > 0.0 ? recording.rate_hz : 400.0;
  c.accel_odr_hz = nearest_on_log_scale(rate, kAccel).odr_hz;
  const OdrChoice g = nearest_on_log_scale(rate, kGyro);
  c.gyro_odr_hz = g.odr_hz;
  c.gyro_bandwidth_hz = g.bw_hz;
  const double a = 1.05 * recording.peak_accel_m_s2 / 9.80665;
  c.accel_range = a <= 3.0    ? AccelRange::k3g
                  : a <= 6.0  ? AccelRange::k6g
                  : a <= 12.0 ? AccelRange::k12g
                              : AccelRange::k24g;
  const double w = 1.05 * recording.peak_gyro_rad_s * 180.0 / 3.14159265358979323846;
  c.gyro_range = w <= 125.0    ? GyroRange::k125dps
                 : w <= 250.0  ? GyroRange::k250dps
                 : w <= 500.0  ? GyroRange::k500dps
                 : w <= 1000.0 ? GyroRange::k1000dps
                               : GyroRange::k2000dps;
  c.gyro_watermark_frames =
      static_cast<std::uint32_t>(std::clamp(std::lround(c.gyro_odr_hz * watermark_s), 1L, 80L));
  // A replayed recording repeats a record on all axes at once (a parked car,
  // the hold rule): the driver's stuck-axis check flags only one axis
  // repeating while the others change, so it stays on (the default limit).
  return c;
}

ImuReplayTruth::ImuReplayTruth(const ImuRecording& recording, std::int64_t offset_ns)
    : recording_(&recording), offset_ns_(offset_ns) {}

std::size_t ImuReplayTruth::index_at(std::int64_t board_ns) const noexcept {
  const auto& r = recording_->records;
  if (r.empty())
    return 0;
  const std::int64_t gps_ns = board_ns - offset_ns_;
  // The first record later than t, then one back.
  const auto it =
      std::upper_bound(r.begin(), r.end(), gps_ns,
                       [](std::int64_t t, const ImuRecord& rec) { return t < rec.time.ns(); });
  if (it == r.begin())
    return 0;
  return static_cast<std::size_t>(it - r.begin()) - 1;
}

sim::ImuTruth ImuReplayTruth::at(std::int64_t board_ns) const noexcept {
  sim::ImuTruth t;
  t.temperature_c = 25.0;
  if (recording_->records.empty())
    return t;
  const ImuRecord& r = recording_->records[index_at(board_ns)];
  t.specific_force_m_s2 = r.accel_m_s2;
  t.angular_rate_rad_s = r.gyro_rad_s;
  return t;
}

std::int64_t ImuReplayTruth::begin_board_ns() const noexcept {
  return recording_->records.empty() ? 0 : board_ns(recording_->records.front());
}

std::int64_t ImuReplayTruth::end_board_ns() const noexcept {
  return recording_->records.empty() ? 0 : board_ns(recording_->records.back());
}

}  // namespace gici::replay
