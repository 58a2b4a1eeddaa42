#include "gici/estimator/ins/ppp_ins.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <vector>

#include "gici/core/geodesy.hpp"
#include "gici/estimator/ins/earth.hpp"
#include "gici/estimator/ins/so3.hpp"

namespace gici::ins {
namespace {

constexpr double kMaxStep_s = 0.05;  // longest piece a gap is integrated in

Eigen::Vector3d to_vector(const std::array<double, 3>& a) noexcept {
  return {a[0], a[1], a[2]};
}

BoardTime board(GpsTime t) noexcept {
  return BoardTime::from_ns(t.ns());
}

}  // namespace

const char* to_string(PppInsStatus status) noexcept {
  switch (status) {
    case PppInsStatus::kAligning:
      return "aligning";
    case PppInsStatus::kHeadingPending:
      return "heading-pending";
    case PppInsStatus::kCoupled:
      return "coupled";
  }
  return "unknown";
}

void ins_transition(const Preintegration& interval, const NavState& i, const ImuBias& bias,
                    gnss::PppMatrix15* phi, gnss::PppMatrix15* q, NavState* j) noexcept {
  *j = interval.predict(i, bias);
  ImuResidualJacobians jac;
  (void)imu_residual(interval.increments(), i, bias, *j, bias, &jac);
  // Columns in the filter's order p, theta, v, bg, ba.
  gnss::PppMatrix15 ji, jj;
  ji << jac.p_i, jac.theta_i, jac.v_i, jac.bg_i, jac.ba_i;
  jj << jac.p_j, jac.theta_j, jac.v_j, jac.bg_j, jac.ba_j;
  const Eigen::PartialPivLU<gnss::PppMatrix15> lu(jj);
  *phi = -lu.solve(ji);
  const gnss::PppMatrix15 g = lu.inverse();
  *q = g * interval.covariance() * g.transpose();
  *q = 0.5 * (*q + q->transpose());
}

struct PppInsMotion::Impl {
  explicit Impl(const PppInsConfig& c)
      : config(c), pending(c.preintegration), head(c.preintegration), tail(c.preintegration) {
    align_buffer.reserve(2048);
  }

  PppInsConfig config;
  PppInsCounters counters;
  PppInsStatus stage = PppInsStatus::kAligning;

  bool have_imu = false;
  ImuSample last_imu;
  std::vector<ImuSample> align_buffer;
  bool have_geo = false;
  Geodetic geo;
  bool have_velocity = false;
  GpsTime gnss_time;
  Eigen::Vector3d gnss_velocity = Eigen::Vector3d::Zero();

  // Steps since pending_start (the newest epoch's state, or the time of
  // `attitude` while the heading is pending), linearised at pending's bias.
  Preintegration pending, head, tail;
  BoardTime pending_start;
  Eigen::Matrix3d attitude = Eigen::Matrix3d::Identity();  // heading pending: body -> ECEF
  ImuBias aligned_bias;

  // Coupled: the state at pending_start, and the prediction of the epoch.
  NavState state;
  ImuBias bias;
  bool have_prediction = false;
  GpsTime predicted_time;
  NavState predicted;

  void try_align() {
    if (!have_geo || align_buffer.empty())
      return;
    const double span = (align_buffer.back().t - align_buffer.front().t).to_seconds();
    if (span < config.static_alignment_s && align_buffer.size() < align_buffer.capacity())
      return;
    auto aligned = align_static(align_buffer, geo.lat_rad, std::nullopt, config.alignment);
    if (!aligned) {
      ++counters.alignment_retries;
      align_buffer.erase(align_buffer.begin(), align_buffer.begin() + static_cast<std::ptrdiff_t>(
                                                                          align_buffer.size() / 2));
      return;
    }
    ++counters.alignments;
    attitude = rotation_ecef_to_enu(geo).transpose() * aligned->r_nb;
    aligned_bias = ImuBias{aligned->gyro_bias_rad_s, Eigen::Vector3d::Zero()};
    pending_start = align_buffer.back().t;
    pending.reset(aligned_bias);
    align_buffer.clear();
    stage = PppInsStatus::kHeadingPending;
  }

  // Moves the steps after `cut` into a fresh pending interval at `b`.
  void keep_tail(BoardTime cut, const ImuBias& b) noexcept {
    pending_start = cut;
    pending.reset(b);
    for (const Preintegration::Step& st : tail.steps())
      (void)pending.add(st.dt, st.accel, st.gyro);
  }

  // Heading pending: carry the attitude to `cut`.
  void fold_attitude(BoardTime cut) noexcept {
    split_preintegration(pending, (cut - pending_start).to_seconds(), aligned_bias, &head, &tail);
    attitude = earth_rotation_over(head.duration_s()).transpose() * attitude * head.delta_r();
    keep_tail(cut, aligned_bias);
  }

  // Coupled, storage full: the state carried to `cut`.
  void carry_forward(BoardTime cut) noexcept {
    split_preintegration(pending, (cut - pending_start).to_seconds(), bias, &head, &tail);
    state = head.predict(state, bias);
    keep_tail(cut, bias);
  }

  Status on_imu(const ImuSample& s) {
    Status valid = check_imu_sample(s, have_imu ? &last_imu : nullptr, "PPP-TC");
    if (!valid.ok()) {
      ++counters.imu_refused;
      return valid;
    }
    ++counters.imu_samples;
    if (stage == PppInsStatus::kAligning) {
      if (align_buffer.size() >= align_buffer.capacity())
        align_buffer.erase(align_buffer.begin());
      align_buffer.push_back(s);
      last_imu = s;
      have_imu = true;
      try_align();
      return Status::success();
    }
    const ImuSample previous = last_imu;
    last_imu = s;
    const double dt = (s.t - previous.t).to_seconds();
    const Eigen::Vector3d a = 0.5 * (to_vector(previous.accel_m_s2) + to_vector(s.accel_m_s2));
    const Eigen::Vector3d w = 0.5 * (to_vector(previous.gyro_rad_s) + to_vector(s.gyro_rad_s));
    const int pieces = std::max(1, static_cast<int>(std::ceil(dt / kMaxStep_s - 1e-9)));
    for (int i = 0; i < pieces; ++i) {
      if (pending.sample_count() >= pending.capacity()) {
        const BoardTime cut = pending_start + Duration::from_seconds(pending.duration_s());
        if (stage == PppInsStatus::kHeadingPending) {
          fold_attitude(cut);
        } else {
          carry_forward(cut);
          ++counters.restarts;
        }
      }
      GICI_RETURN_IF_ERROR(pending.add(dt / pieces, a, w));
    }
    if (stage == PppInsStatus::kHeadingPending && pending.duration_s() > 2.0)
      fold_attitude(pending_start + Duration::from_seconds(1.0));
    return Status::success();
  }

  // Back to heading-pending with the state's attitude and bias.
  void uncouple() noexcept {
    attitude = state.r_eb;
    aligned_bias = bias;
    pending.reintegrate(aligned_bias);
    have_prediction = false;
    stage = PppInsStatus::kHeadingPending;
  }

  // The IMU covers t.
  [[nodiscard]] bool covers(GpsTime t) const noexcept {
    return (board(t) - pending_start).to_seconds() <= pending.duration_s() + 1e-9;
  }
};

PppInsMotion::PppInsMotion(const PppInsConfig& config) : impl_(std::make_unique<Impl>(config)) {}
PppInsMotion::~PppInsMotion() = default;

Result<std::unique_ptr<PppInsMotion>> PppInsMotion::create(const PppInsConfig& config) {
  if (config.preintegration.max_samples < 10)
    return make_error(Errc::kInvalidArgument, "PPP-TC: pre-integration storage below 10 steps");
  if (!(config.initial_attitude_sigma_rad > 0.0) || !(config.initial_velocity_sigma_m_s > 0.0) ||
      !(config.initial_gyro_bias_sigma_rad_s > 0.0) ||
      !(config.initial_accel_bias_sigma_m_s2 > 0.0))
    return make_error(Errc::kInvalidArgument,
                      "PPP-TC: initial standard deviations must be positive");
  if (!config.lever_arm_body_m.allFinite())
    return make_error(Errc::kInvalidArgument, "PPP-TC: lever arm not finite");
  return std::unique_ptr<PppInsMotion>(new PppInsMotion(config));
}

Status PppInsMotion::add_imu(const ImuSample& sample) {
  return impl_->on_imu(sample);
}

void PppInsMotion::set_gnss(GpsTime t, const Eigen::Vector3d& position_ecef_m,
                            const Eigen::Vector3d& velocity_ecef_m_s, bool has_velocity) noexcept {
  Impl& m = *impl_;
  if (!position_ecef_m.allFinite() || position_ecef_m.norm() < 6.0e6)
    return;
  m.geo = ecef_to_geodetic(position_ecef_m);
  m.have_geo = true;
  m.have_velocity = has_velocity && velocity_ecef_m_s.allFinite();
  m.gnss_time = t;
  m.gnss_velocity = velocity_ecef_m_s;
  if (m.stage == PppInsStatus::kAligning)
    m.try_align();
}

bool PppInsMotion::predict(GpsTime t, gnss::PppMotionStep* step) {
  Impl& m = *impl_;
  m.have_prediction = false;
  if (m.stage != PppInsStatus::kCoupled)
    return false;
  if (!m.covers(t)) {  // the IMU is behind: start again later
    ++m.counters.imu_behind;
    m.uncouple();
    return false;
  }
  const double span = (board(t) - m.pending_start).to_seconds();
  split_preintegration(m.pending, span, m.bias, &m.head, &m.tail);
  ins_transition(m.head, m.state, m.bias, &step->phi, &step->q, &m.predicted);
  step->position_m = m.predicted.p_m;
  step->lever_ecef_m = m.predicted.r_eb * m.config.lever_arm_body_m;
  m.have_prediction = true;
  m.predicted_time = t;
  ++m.counters.predictions;
  return true;
}

bool PppInsMotion::corrected(GpsTime t, bool predicted, const gnss::PppSolution& solution,
                             const gnss::PppVector15& dx, gnss::PppMotionStart* start) {
  Impl& m = *impl_;
  if (predicted) {
    if (!m.have_prediction || m.predicted_time != t)
      return false;
    NavState s = m.predicted;
    s.p_m += dx.segment<3>(0);
    s.r_eb = so3_exp(dx.segment<3>(3)) * s.r_eb;
    s.v_m_s += dx.segment<3>(6);
    m.bias.gyro_rad_s += dx.segment<3>(9);
    m.bias.accel_m_s2 += dx.segment<3>(12);
    m.state = s;
    m.keep_tail(board(t), m.bias);
    m.have_prediction = false;
    return false;
  }
  // Start: heading from the GNSS velocity at a solved epoch the IMU covers.
  if (m.stage != PppInsStatus::kHeadingPending || !solution.ok() || start == nullptr ||
      !m.have_velocity || m.gnss_time != t || !m.covers(t))
    return false;
  m.fold_attitude(board(t));
  const Geodetic geo = ecef_to_geodetic(solution.position_ecef_m);
  const auto r_eb =
      heading_from_velocity(m.attitude, m.gnss_velocity, geo, m.config.heading_min_speed_m_s);
  if (!r_eb)
    return false;
  m.state.r_eb = *r_eb;
  m.state.p_m = solution.position_ecef_m - *r_eb * m.config.lever_arm_body_m;
  m.state.v_m_s = m.gnss_velocity;
  m.bias = m.aligned_bias;
  m.pending.reintegrate(m.bias);
  m.stage = PppInsStatus::kCoupled;
  ++m.counters.starts;
  start->lever_ecef_m = *r_eb * m.config.lever_arm_body_m;
  for (int k = 0; k < 3; ++k) {
    start->sigma(k) = m.config.initial_attitude_sigma_rad;
    start->sigma(3 + k) = m.config.initial_velocity_sigma_m_s;
    start->sigma(6 + k) = m.config.initial_gyro_bias_sigma_rad_s;
    start->sigma(9 + k) = m.config.initial_accel_bias_sigma_m_s2;
  }
  return true;
}

void PppInsMotion::lost() {
  if (impl_->stage != PppInsStatus::kCoupled)
    return;
  ++impl_->counters.losses;
  impl_->uncouple();
}

PppInsStatus PppInsMotion::status() const noexcept {
  return impl_->stage;
}

bool PppInsMotion::newest(RtkInsState* out) const noexcept {
  if (impl_->stage != PppInsStatus::kCoupled)
    return false;
  out->t = impl_->pending_start;
  out->state = impl_->state;
  out->bias = impl_->bias;
  return true;
}

const PppInsCounters& PppInsMotion::counters() const noexcept {
  return impl_->counters;
}

}  // namespace gici::ins
