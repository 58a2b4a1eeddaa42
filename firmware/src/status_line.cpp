#include "gici/fw/status_line.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <climits>
#include <cmath>

#include "gici/core/geodesy.hpp"
#include "gici/core/logging.hpp"
#include "gici/fw/nav_stage.hpp"
#include "gici/solution/pos_file.hpp"

namespace gici::fw {
namespace {

// Horizontal (E, N) and vertical sizes of an ECEF vector or covariance at `at`.
struct HorizontalVertical {
  double h = 0.0;
  double v = 0.0;
};

HorizontalVertical split(const Eigen::Vector3d& d_ecef, const Eigen::Vector3d& at_ecef) {
  const Geodetic g = ecef_to_geodetic(at_ecef);
  const Eigen::Vector3d enu = rotation_ecef_to_enu(g) * d_ecef;
  return {std::hypot(enu.x(), enu.y()), std::abs(enu.z())};
}

HorizontalVertical sigmas(const Eigen::Matrix3d& cov_ecef, const Eigen::Vector3d& at_ecef) {
  const Geodetic g = ecef_to_geodetic(at_ecef);
  const Eigen::Matrix3d r = rotation_ecef_to_enu(g);
  const Eigen::Matrix3d enu = r * cov_ecef * r.transpose();
  return {std::sqrt(std::max(0.0, enu(0, 0) + enu(1, 1))), std::sqrt(std::max(0.0, enu(2, 2)))};
}

// Appends to a fixed buffer; output past the end is cut, never overflows.
class Line {
 public:
  Line(char* out, std::size_t capacity) : out_(out), capacity_(capacity) {}
  template <typename... Args>
  void add(fmt::format_string<Args...> f, Args&&... args) {
    if (used_ + 1 >= capacity_)
      return;
    const auto r =
        fmt::format_to_n(out_ + used_, capacity_ - 1 - used_, f, std::forward<Args>(args)...);
    used_ += std::min(r.size, capacity_ - 1 - used_);
  }
  std::size_t finish() {
    out_[used_] = '\0';
    return used_;
  }

 private:
  char* out_;
  std::size_t capacity_;
  std::size_t used_ = 0;
};

}  // namespace

Result<ReferenceTrack> ReferenceTrack::load(const std::string& path) {
  auto file = solution::read_pos_file(path);
  if (!file.ok())
    return file.error().with_context("reference track");
  ReferenceTrack track;
  track.source_ = path;
  track.times_.reserve(file->solutions.size());
  track.positions_.reserve(file->solutions.size());
  for (const NavSolution& s : file->solutions) {
    if (!track.times_.empty() && !(track.times_.back() < s.time)) {
      return make_error(Errc::kInvalidArgument,
                        "reference track {}: epochs not in time order (epoch {})", path,
                        track.times_.size() + 1);
    }
    track.times_.push_back(s.time);
    track.positions_.push_back(s.position_ecef_m);
  }
  if (track.times_.empty())
    return make_error(Errc::kInvalidArgument, "reference track {}: no epochs", path);
  return track;
}

bool ReferenceTrack::at(GpsTime t, Eigen::Vector3d* position_ecef_m) const noexcept {
  if (times_.empty() || t < times_.front() || times_.back() < t)
    return false;
  const auto hi = std::lower_bound(times_.begin(), times_.end(), t);
  const std::size_t k = static_cast<std::size_t>(hi - times_.begin());
  if (times_[k] == t || k == 0) {
    *position_ecef_m = positions_[k];
    return true;
  }
  const double span = (times_[k] - times_[k - 1]).to_seconds();
  const double f = (t - times_[k - 1]).to_seconds() / span;
  *position_ecef_m = positions_[k - 1] + f * (positions_[k] - positions_[k - 1]);
  return true;
}

StatusLine::StatusLine(double interval_s, const ReferenceTrack* reference) noexcept
    : interval_ns_(std::max<std::int64_t>(1, std::llround(interval_s * 1e9))),
      reference_(reference) {}

std::size_t StatusLine::format(const gnss::SppSolution& spp, const NavStage* nav, char* out,
                               std::size_t capacity) const noexcept {
  Line line(out, capacity);
  const CivilTime c = spp.time.to_civil();
  line.add("status {:04}-{:02}-{:02} {:02}:{:02}:{:02} GPST | SPP {}", c.year, c.month, c.day,
           c.hour, c.minute, c.second_ns / 1'000'000'000, gnss::to_string(spp.status));
  if (spp.ok()) {
    const HorizontalVertical sd = sigmas(spp.position_cov_ecef_m2, spp.position_ecef_m);
    line.add(" {} sats HDOP {:.1f} sd H {:.1f} V {:.1f} m", spp.num_satellites, spp.dops.hdop, sd.h,
             sd.v);
    if (spp.num_excluded > 0)
      line.add(", {} excluded", spp.num_excluded);
  }
  bool compared = false;
  if (nav != nullptr) {
    line.add(" | GNSS/INS {}, clock {}", ins::to_string(nav->estimator().status()),
             timing::to_string(nav->clock().quality()));
    if (reference_ != nullptr && !nav->history().empty()) {
      const NavEpoch& e = nav->history().back();
      Eigen::Vector3d ref;
      if (reference_->at(e.time, &ref)) {
        const HorizontalVertical err = split(e.antenna_position_ecef_m - ref, ref);
        line.add(" | GNSS/INS vs reference H {:.2f} V {:.2f} m", err.h, err.v);
        compared = true;
      }
    }
  }
  if (!compared && reference_ != nullptr && spp.ok()) {
    Eigen::Vector3d ref;
    if (reference_->at(spp.time, &ref)) {
      const HorizontalVertical err = split(spp.position_ecef_m - ref, ref);
      line.add(" | SPP vs reference H {:.2f} V {:.2f} m", err.h, err.v);
    }
  }
  if (!compared && reference_ == nullptr && spp.ok() && has_receiver_fix_ &&
      receiver_fix_time_ == spp.time) {
    const HorizontalVertical d =
        split(spp.position_ecef_m - receiver_fix_ecef_m_, receiver_fix_ecef_m_);
    line.add(" | vs receiver fix H {:.2f} V {:.2f} m", d.h, d.v);
  }
  return line.finish();
}

void StatusLine::on_epoch(const gnss::SppSolution& spp, const NavStage* nav) noexcept {
  ++counts_.epochs;
  const std::int64_t t = spp.time.ns();
  if (next_ns_ != INT64_MIN && t < next_ns_ && t >= next_ns_ - interval_ns_)
    return;
  next_ns_ = (t / interval_ns_ + 1) * interval_ns_;
  flush();
  if (reference_ == nullptr && has_receiver_fix_ && spp.ok()) {
    pending_spp_ = spp;
    pending_nav_ = nav;
    pending_ = true;
    return;
  }
  emit(spp, nav);
}

void StatusLine::on_receiver_fix(GpsTime time, const Eigen::Vector3d& position_ecef_m) noexcept {
  receiver_fix_time_ = time;
  receiver_fix_ecef_m_ = position_ecef_m;
  has_receiver_fix_ = true;
  if (pending_ && pending_spp_.time == time)
    flush();
}

void StatusLine::flush() noexcept {
  if (!pending_)
    return;
  pending_ = false;
  emit(pending_spp_, pending_nav_);
}

void StatusLine::emit(const gnss::SppSolution& spp, const NavStage* nav) noexcept {
  char buffer[kMaxLine + 1];
  const std::size_t n = format(spp, nav, buffer, sizeof buffer);
  ++counts_.lines;
  GICI_LOG_INFO("{}", std::string_view(buffer, n));
}

}  // namespace gici::fw
