#include "gici/fw/nav_stage.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <utility>

#include "gici/core/geodesy.hpp"
#include "gici/drivers/tersus/oem4_logs.hpp"

namespace gici::fw {
namespace {

bool fine(timing::ClockQuality q) noexcept {
  return q == timing::ClockQuality::kLocked || q == timing::ClockQuality::kHoldover;
}

}  // namespace

NavStage::NavStage(const NavStageConfig& config) : config_(config), clock_(config.clock) {}
NavStage::~NavStage() = default;

Result<std::unique_ptr<NavStage>> NavStage::create(const NavStageConfig& config) {
  if (!(config.max_time_sigma_ns > 0.0) || !std::isfinite(config.max_time_sigma_ns)) {
    return make_error(Errc::kInvalidArgument,
                      "navigation: max_time_sigma_ns must be positive and finite (got {})",
                      config.max_time_sigma_ns);
  }
  const double window_s =
      (config.lc.window_size - 2) * config.lc.max_imu_interval_s + config.lc.max_gnss_delay_s;
  if (!(config.max_gnss_lateness_s > 0.0) || config.max_gnss_lateness_s > window_s) {
    return make_error(Errc::kInvalidArgument,
                      "navigation: max_gnss_lateness_s {} s (above 0, at most the {} s the "
                      "estimator's window surely spans)",
                      config.max_gnss_lateness_s, window_s);
  }
  std::unique_ptr<NavStage> stage(new NavStage(config));
  auto lc = ins::LcEstimator::create(config.lc);
  if (!lc.ok())
    return lc.error().with_context("navigation");
  stage->lc_ = std::move(*lc);
  stage->history_.reserve(config.history);
  stage->publish_clock();
  return stage;
}

void NavStage::publish_clock() noexcept {
  clock_handover_.publish(clock_.snapshot());
}

void NavStage::on_pps_edge(const hal::PpsEdge& edge) noexcept {
  ++counts_.pps_edges;
  clock_.on_edge(edge.t_ns, edge.sequence);
  clock_.advance(edge.t_ns);
  publish_clock();
}

void NavStage::on_receiver_time(std::int64_t arrival_ns, GpsTime gps, std::uint8_t time_status,
                                double receiver_clock_offset_s, bool offset_valid) noexcept {
  ++counts_.time_messages;
  timing::ReceiverTime message;
  message.arrival_ns = arrival_ns;
  message.gps = gps;
  message.grade = timing::grade_of_novatel_time_status(time_status);
  if (offset_valid && std::isfinite(receiver_clock_offset_s))
    message.receiver_clock_offset_ns = std::llround(receiver_clock_offset_s * 1e9);
  clock_.on_receiver_time(message);
  clock_.advance(arrival_ns);
  publish_clock();
}

void NavStage::advance(std::int64_t now_ns) noexcept {
  clock_.advance(now_ns);
  publish_clock();
}

// An epoch more than max_gnss_lateness_s late: counted and logged, not fed.
bool NavStage::too_late(GpsTime time, std::int64_t board_ns, std::int64_t arrival_ns) noexcept {
  const std::int64_t lateness_ns = arrival_ns - board_ns;
  if (static_cast<double>(lateness_ns) <= config_.max_gnss_lateness_s * 1e9) {
    counts_.gnss_lateness_ns_max = std::max(counts_.gnss_lateness_ns_max, lateness_ns);
    if (board_ns < newest_fed_ns_)
      ++counts_.gnss_out_of_order;
    newest_fed_ns_ = std::max(newest_fed_ns_, board_ns);
    return false;
  }
  ++counts_.gnss_late_dropped;
  GICI_LOG_RATE_LIMITED(late_log_, arrival_ns, log::Level::kWarn,
                        "navigation: GNSS epoch week {} {:.3f} s GPST arrived {:.3f} s late "
                        "(limit {:.3f} s): dropped",
                        time.week(), static_cast<double>(time.tow_ns()) * 1e-9,
                        static_cast<double>(lateness_ns) * 1e-9, config_.max_gnss_lateness_s);
  return true;
}

void NavStage::on_spp_solution(const gnss::SppSolution& solution,
                               std::int64_t arrival_ns) noexcept {
  ++counts_.gnss_epochs;
  const timing::BoardConversion board = clock_.to_board(solution.time);
  if (!solution.ok()) {
    ++counts_.gnss_not_solved;
    if (fine(board.quality) && board.sigma_ns <= config_.max_time_sigma_ns) {
      if (too_late(solution.time, board.board_ns, arrival_ns))
        return;
      ++counts_.gnss_coasted;
      queue_pending(Pending{solution.time, board.board_ns, board.sigma_ns, board.quality, false});
      if (have_imu_)
        record_due(last_imu_ns_);
    }
    return;
  }
  if (!fine(board.quality) || !(board.sigma_ns <= config_.max_time_sigma_ns)) {
    ++counts_.gnss_without_time;
    return;
  }
  if (too_late(solution.time, board.board_ns, arrival_ns))
    return;
  ins::GnssFix fix;
  fix.t = BoardTime::from_ns(board.board_ns);
  fix.position_ecef_m = solution.position_ecef_m;
  fix.position_cov_m2 = solution.position_cov_ecef_m2;
  if (solution.has_velocity) {
    fix.has_velocity = true;
    fix.velocity_ecef_m_s = solution.velocity_ecef_m_s;
    fix.velocity_cov_m2_s2 = Eigen::Matrix3d::Identity() *
                             (config_.spp_velocity_sigma_m_s * config_.spp_velocity_sigma_m_s);
  }
  const auto t0 = std::chrono::steady_clock::now();
  const Status added = lc_->add_gnss(fix);
  const std::int64_t ns =
      std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now() - t0)
          .count();
  counts_.add_gnss_ns_total += ns;
  counts_.add_gnss_ns_max = std::max(counts_.add_gnss_ns_max, ns);
  counts_.add_gnss_time.add(ns);
  if (!added.ok()) {
    ++counts_.gnss_refused;
    return;
  }
  ++counts_.gnss_fed;
  queue_pending(Pending{solution.time, board.board_ns, board.sigma_ns, board.quality, true});
  ins::LcSnapshot snapshot;
  if (lc_->snapshot(&snapshot)) {
    handover_.publish(snapshot);
    ++counts_.snapshots_published;
  }
  if (have_imu_)
    record_due(last_imu_ns_);
}

void NavStage::on_imu(const ImuSample& sample) noexcept {
  ++counts_.imu_samples;
  if (!lc_->add_imu(sample).ok()) {
    ++counts_.imu_refused;
    return;
  }
  have_imu_ = true;
  last_imu_ns_ = sample.t.ns();
  ins::LcSnapshot snapshot;
  if (lc_->snapshot(&snapshot)) {
    handover_.publish(snapshot);
    ++counts_.snapshots_published;
  }
  record_due(sample.t.ns());
}

void NavStage::queue_pending(const Pending& p) noexcept {
  if (pending_count_ == kPendingSlots) {
    ++counts_.pending_full;
    return;
  }
  pending_[(pending_head_ + pending_count_) % kPendingSlots] = p;
  ++pending_count_;
}

// The solutions of the fed (and coasted) epochs the IMU has passed.
void NavStage::record_due(std::int64_t imu_t_ns) noexcept {
  while (pending_count_ > 0) {
    const Pending& p = pending_[pending_head_];
    if (p.board_ns > imu_t_ns)
      return;
    ins::LcOutput out;
    // Behind the newest state (it came after a newer epoch): the window's
    // estimate at its state.
    const bool late = !lc_->state_at(BoardTime::from_ns(p.board_ns), &out);
    if (late && !lc_->window_state_at(BoardTime::from_ns(p.board_ns), &out)) {
      ++counts_.epochs_unsolved;
    } else {
      counts_.epochs_late += late ? 1 : 0;
      ++counts_.epochs_solved;
      const auto status = static_cast<std::size_t>(out.status);
      if (status < counts_.by_status.size())
        ++counts_.by_status[status];
      if (history_.size() < config_.history) {
        NavEpoch e;
        e.time = p.time;
        e.board_ns = p.board_ns;
        e.time_sigma_ns = p.sigma_ns;
        e.time_quality = p.quality;
        e.status = out.status;
        e.gnss_used = p.gnss_used;
        e.late = late;
        e.antenna_position_ecef_m = out.antenna_position_ecef_m;
        e.velocity_ecef_m_s = out.state.v_m_s;
        const Eigen::Quaterniond q(out.state.r_eb);
        e.q_eb = Eigen::Vector4d(q.x(), q.y(), q.z(), q.w());
        history_.push_back(e);  // within the reserved capacity
      } else {
        ++counts_.history_full;
      }
    }
    pending_head_ = (pending_head_ + 1) % kPendingSlots;
    --pending_count_;
  }
}

void NavLogRouter::on_observations(const ObsEpoch& epoch, const drivers::tersus::Oem4Frame& frame) {
  spp_.on_observations(epoch, frame);
  if (nav_ != nullptr)
    nav_->on_spp_solution(spp_.last_solution(), stream_.current_chunk_t_ns());
  if (status_ != nullptr)
    status_->on_epoch(spp_.last_solution(), nav_);
}

void NavLogRouter::on_position(const drivers::tersus::Oem4Position& position,
                               const drivers::tersus::Oem4Frame& frame) {
  (void)frame;
  // Solution status 0 (SOL_COMPUTED): a fix; ellipsoidal height = MSL height + undulation.
  if (status_ == nullptr || position.solution_status != 0)
    return;
  constexpr double kDegToRad = 3.14159265358979323846 / 180.0;
  const Geodetic g{position.latitude_deg * kDegToRad, position.longitude_deg * kDegToRad,
                   position.height_msl_m + static_cast<double>(position.undulation_m)};
  status_->on_receiver_fix(position.time, geodetic_to_ecef(g));
}

void NavLogRouter::on_time(const drivers::tersus::Oem4Time& time,
                           const drivers::tersus::Oem4Frame& frame) {
  ++time_logs_;
  if (nav_ == nullptr)
    return;
  nav_->on_receiver_time(stream_.current_chunk_t_ns(), drivers::tersus::header_time(frame.header),
                         frame.header.time_status, time.receiver_clock_offset_s,
                         time.clock_status == 0);
}

}  // namespace gici::fw
