#include "gici/estimator/ins/propagator.hpp"

#include <algorithm>
#include <cmath>

namespace gici::ins {
namespace {

// As the estimator's own intervals (loose_coupling.cpp): longer steps are
// integrated in equal pieces of at most this.
constexpr double kMaxStep_s = 0.05;

Eigen::Vector3d to_vector(const std::array<double, 3>& a) noexcept {
  return {a[0], a[1], a[2]};
}

bool finite(const LcSnapshot& s) noexcept {
  auto ok = [](const auto& a) {
    return std::all_of(a.begin(), a.end(), [](double x) { return std::isfinite(x); });
  };
  return ok(s.p_m) && ok(s.v_m_s) && ok(s.r_eb) && ok(s.gyro_bias_rad_s) && ok(s.accel_bias_m_s2) &&
         ok(s.interval_gyro_bias_rad_s) && ok(s.interval_accel_bias_m_s2) && ok(s.lever_arm_body_m);
}

}  // namespace

Propagator::Propagator(const PropagatorConfig& config)
    : config_(config),
      history_(static_cast<std::size_t>(config.history_samples)),
      interval_(config.preintegration) {}

Result<Propagator> Propagator::create(const PropagatorConfig& config) {
  if (config.history_samples < 2 || config.history_samples > 1'000'000)
    return make_error(Errc::kInvalidArgument, "propagator: history_samples {} (2 .. 1000000)",
                      config.history_samples);
  if (config.preintegration.max_samples < 2)
    return make_error(Errc::kInvalidArgument, "propagator: preintegration.max_samples {} (>= 2)",
                      config.preintegration.max_samples);
  return Propagator(config);
}

const ImuSample& Propagator::history_at(std::size_t i) const noexcept {
  return history_[(history_head_ + i) % history_.size()];
}

void Propagator::push_history(const ImuSample& sample) noexcept {
  if (history_count_ == history_.size()) {
    history_[history_head_] = sample;
    history_head_ = (history_head_ + 1) % history_.size();
  } else {
    history_[(history_head_ + history_count_) % history_.size()] = sample;
    ++history_count_;
  }
}

Status Propagator::set_snapshot(const LcSnapshot& snapshot) noexcept {
  if (!finite(snapshot)) {
    ++counters_.snapshots_refused;
    return make_error(Errc::kInvalidArgument, "propagator: snapshot at {} ns is not finite",
                      snapshot.t_ns);
  }
  if (have_base_ && snapshot.t_ns < snapshot_.t_ns) {
    ++counters_.snapshots_refused;
    return make_error(Errc::kOutOfRange,
                      "propagator: snapshot at {} ns is older than the base at {} ns",
                      snapshot.t_ns, snapshot_.t_ns);
  }
  if (history_count_ == 0 || snapshot.t_ns > history_at(history_count_ - 1).t.ns()) {
    ++counters_.snapshots_waiting;
    waiting_ = snapshot;
    return Status::success();
  }
  return apply(snapshot);
}

Status Propagator::apply(const LcSnapshot& snapshot) noexcept {
  // The newest kept sample at or before the snapshot's time.
  std::size_t first = history_count_;
  for (std::size_t i = history_count_; i-- > 0;) {
    if (history_at(i).t.ns() <= snapshot.t_ns) {
      first = i;
      break;
    }
  }
  if (first == history_count_) {
    ++counters_.snapshots_refused;
    return make_error(Errc::kOutOfRange,
                      "propagator: snapshot at {} ns is older than the history (oldest sample "
                      "{} ns, {} kept)",
                      snapshot.t_ns, history_at(0).t.ns(), history_count_);
  }
  ++counters_.snapshots;
  have_base_ = true;
  snapshot_ = snapshot;
  base_t_ = BoardTime::from_ns(snapshot.t_ns);
  for (int i = 0; i < 3; ++i) {
    const auto k = static_cast<std::size_t>(i);
    base_.p_m(i) = snapshot.p_m[k];
    base_.v_m_s(i) = snapshot.v_m_s[k];
    for (int j = 0; j < 3; ++j)
      base_.r_eb(i, j) = snapshot.r_eb[k * 3 + static_cast<std::size_t>(j)];
  }
  bias_ = ImuBias{to_vector(snapshot.gyro_bias_rad_s), to_vector(snapshot.accel_bias_m_s2)};
  interval_.reset(ImuBias{to_vector(snapshot.interval_gyro_bias_rad_s),
                          to_vector(snapshot.interval_accel_bias_m_s2)});
  for (std::size_t i = first + 1; i < history_count_; ++i) {
    const Status s = step_to(history_at(i - 1), history_at(i));
    if (!s.ok())
      return s;
    ++counters_.replayed_steps;
  }
  update_output();
  return Status::success();
}

Status Propagator::step_to(const ImuSample& from, const ImuSample& to) noexcept {
  const std::int64_t start_ns = std::max(from.t.ns(), base_t_.ns());
  const double dt = (to.t - BoardTime::from_ns(start_ns)).to_seconds();
  if (!(dt > 0.0))
    return Status::success();  // the base sits on `to`
  const Eigen::Vector3d a = 0.5 * (to_vector(from.accel_m_s2) + to_vector(to.accel_m_s2));
  const Eigen::Vector3d w = 0.5 * (to_vector(from.gyro_rad_s) + to_vector(to.gyro_rad_s));
  const int pieces = std::max(static_cast<int>(std::ceil(dt / kMaxStep_s - 1e-9)), 1);
  for (int i = 0; i < pieces; ++i) {
    if (interval_.sample_count() >= interval_.capacity())
      rebase();
    const Status s = interval_.add(dt / pieces, a, w);
    if (!s.ok())
      return s;
  }
  return Status::success();
}

void Propagator::rebase() noexcept {
  // The state at the end of the full interval becomes the base.
  base_ = interval_.predict(base_, bias_);
  base_t_ = base_t_ + Duration::from_seconds(interval_.duration_s());
  interval_.reset(bias_);
  ++counters_.rebases;
}

Status Propagator::add_sample(const ImuSample& sample) noexcept {
  for (std::size_t i = 0; i < 3; ++i) {
    if (!std::isfinite(sample.accel_m_s2[i]) || !std::isfinite(sample.gyro_rad_s[i])) {
      ++counters_.samples_refused;
      return make_error(Errc::kInvalidArgument, "propagator: IMU sample at {} ns is not finite",
                        sample.t.ns());
    }
  }
  if (history_count_ > 0 && !(sample.t > history_at(history_count_ - 1).t)) {
    ++counters_.samples_refused;
    return make_error(Errc::kInvalidArgument,
                      "propagator: IMU sample at {} ns is not after the previous one ({} ns)",
                      sample.t.ns(), history_at(history_count_ - 1).t.ns());
  }
  ++counters_.samples;
  const bool have_previous = history_count_ > 0;
  const ImuSample previous = have_previous ? history_at(history_count_ - 1) : sample;
  push_history(sample);
  if (waiting_ && waiting_->t_ns <= sample.t.ns()) {
    const LcSnapshot w = *waiting_;
    waiting_.reset();
    return apply(w);
  }
  if (!have_base_ || !have_previous || sample.t < base_t_)
    return Status::success();
  const Status s = step_to(previous, sample);
  update_output();
  return s;
}

void Propagator::update_output() noexcept {
  if (!have_base_ || history_count_ == 0)
    return;
  const ImuSample& newest = history_at(history_count_ - 1);
  if (newest.t < base_t_)
    return;
  output_.t = newest.t;
  output_.state = interval_.sample_count() > 0 ? interval_.predict(base_, bias_) : base_;
  output_.bias = bias_;
  output_.antenna_position_ecef_m =
      output_.state.p_m + output_.state.r_eb * to_vector(snapshot_.lever_arm_body_m);
  output_.since_gnss_s = (newest.t - BoardTime::from_ns(snapshot_.newest_gnss_t_ns)).to_seconds();
  output_.snapshot_age_s = (newest.t - BoardTime::from_ns(snapshot_.t_ns)).to_seconds();
  output_.status = snapshot_.status;
  if (output_.since_gnss_s > snapshot_.gnss_timeout_s)
    output_.status = LcStatus::kDeadReckoning;
  output_.base_version = counters_.snapshots;
  have_output_ = true;
}

bool Propagator::current(PropagatedState* out) const noexcept {
  if (!have_output_)
    return false;
  *out = output_;
  return true;
}

}  // namespace gici::ins
