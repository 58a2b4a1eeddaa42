#include "gici/estimator/ins/preintegration.hpp"

#include <Eigen/Geometry>
#include <cmath>

#include "gici/core/constants.hpp"
#include "gici/estimator/ins/earth.hpp"
#include "gici/estimator/ins/so3.hpp"

namespace gici::ins {
namespace {

bool finite(const Eigen::Vector3d& v) noexcept {
  return v.allFinite();
}

Eigen::Vector3d to_vector(const std::array<double, 3>& a) noexcept {
  return {a[0], a[1], a[2]};
}

// Keeps a long product of rotations orthonormal.
Eigen::Matrix3d orthonormalised(const Eigen::Matrix3d& r) noexcept {
  const Eigen::Quaterniond q(r);
  return q.normalized().toRotationMatrix();
}

}  // namespace

Preintegration::Preintegration(const PreintegrationConfig& config) : config_(config) {
  samples_.reserve(static_cast<std::size_t>(config_.max_samples > 0 ? config_.max_samples : 1));
  reset(ImuBias{});
}

void Preintegration::reset(const ImuBias& bias) {
  samples_.clear();
  clear_increments(bias);
}

void Preintegration::clear_increments(const ImuBias& bias) noexcept {
  inc_ = Increments{};
  inc_.bias = bias;
  steps_ = 0;
  covariance_.setZero();
}

Status Preintegration::add(double dt_s, const Eigen::Vector3d& accel_m_s2,
                           const Eigen::Vector3d& gyro_rad_s) {
  if (!(dt_s > 0.0) || dt_s > 1.0)
    return make_error(Errc::kInvalidArgument,
                      "IMU pre-integration: step of {} s (must be in (0, 1] s: time went backwards "
                      "or a gap)",
                      dt_s);
  if (!finite(accel_m_s2) || !finite(gyro_rad_s))
    return make_error(Errc::kInvalidArgument, "IMU pre-integration: non-finite sample");
  if (samples_.size() >= samples_.capacity())
    return make_error(Errc::kOverflow, "IMU pre-integration: more than {} samples in one interval",
                      samples_.capacity());
  const Step step{dt_s, accel_m_s2, gyro_rad_s};
  samples_.push_back(step);
  integrate(step);
  return {};
}

Status Preintegration::add(const ImuSample& from, const ImuSample& to) {
  const double dt = (to.t - from.t).to_seconds();
  return add(dt, 0.5 * (to_vector(from.accel_m_s2) + to_vector(to.accel_m_s2)),
             0.5 * (to_vector(from.gyro_rad_s) + to_vector(to.gyro_rad_s)));
}

void Preintegration::integrate(const Step& step) noexcept {
  const double dt = step.dt;
  const double dt2 = dt * dt;
  const Eigen::Vector3d a = step.accel - inc_.bias.accel_m_s2;
  const Eigen::Vector3d w = step.gyro - inc_.bias.gyro_rad_s;
  const Eigen::Vector3d phi = w * dt;
  const Eigen::Matrix3d dr = so3_exp(phi);
  const Eigen::Matrix3d jr = so3_right_jacobian(phi);
  const Eigen::Matrix3d ra = inc_.delta_r * skew(a);

  // Covariance of [dphi, dv, dp]: x_{k+1} = A x_k + B_g n_g + B_a n_a.
  Eigen::Matrix<double, 9, 9> a_mat = Eigen::Matrix<double, 9, 9>::Identity();
  a_mat.block<3, 3>(kRot, kRot) = dr.transpose();
  a_mat.block<3, 3>(kVel, kRot) = -ra * dt;
  a_mat.block<3, 3>(kPos, kRot) = -0.5 * ra * dt2;
  a_mat.block<3, 3>(kPos, kVel) = Eigen::Matrix3d::Identity() * dt;
  Eigen::Matrix<double, 9, 3> b_g = Eigen::Matrix<double, 9, 3>::Zero();
  b_g.block<3, 3>(kRot, 0) = jr * dt;
  Eigen::Matrix<double, 9, 3> b_a = Eigen::Matrix<double, 9, 3>::Zero();
  b_a.block<3, 3>(kVel, 0) = inc_.delta_r * dt;
  b_a.block<3, 3>(kPos, 0) = 0.5 * inc_.delta_r * dt2;
  // White noise of density s sampled over dt: variance s^2 / dt.
  const double var_g = config_.noise.gyro_noise_density * config_.noise.gyro_noise_density / dt;
  const double var_a = config_.noise.accel_noise_density * config_.noise.accel_noise_density / dt;
  auto cov9 = covariance_.topLeftCorner<9, 9>();
  const Eigen::Matrix<double, 9, 9> next = a_mat * cov9 * a_mat.transpose() +
                                           var_g * b_g * b_g.transpose() +
                                           var_a * b_a * b_a.transpose();
  cov9 = next;
  const double rw_g = config_.noise.gyro_bias_random_walk;
  const double rw_a = config_.noise.accel_bias_random_walk;
  covariance_.block<3, 3>(kBg, kBg).diagonal().array() += rw_g * rw_g * dt;
  covariance_.block<3, 3>(kBa, kBa).diagonal().array() += rw_a * rw_a * dt;

  // Bias Jacobians (with the increments before this step).
  inc_.dp_dba += inc_.dv_dba * dt - 0.5 * inc_.delta_r * dt2;
  inc_.dp_dbg += inc_.dv_dbg * dt - 0.5 * ra * inc_.dr_dbg * dt2;
  inc_.dv_dba -= inc_.delta_r * dt;
  inc_.dv_dbg -= ra * inc_.dr_dbg * dt;
  inc_.dr_dbg = dr.transpose() * inc_.dr_dbg - jr * dt;

  // Increments. With the rate constant over the step, the body turns by phi:
  // the specific force is rotated at the middle of the step for the velocity
  // and at a third of it for the position (the weights of the single and the
  // double integral of a linearly turning vector), which makes the scheme
  // second order in the step. The Jacobians and the covariance above keep the
  // start-of-step rotation: the difference is of order |w| dt (1e-3 at
  // 200 Hz and 0.3 rad/s) relative to the bias corrections themselves.
  const Eigen::Matrix3d r_half = inc_.delta_r * so3_exp(0.5 * phi);
  const Eigen::Matrix3d r_third = inc_.delta_r * so3_exp(phi / 3.0);
  inc_.delta_p += inc_.delta_v * dt + 0.5 * r_third * a * dt2;
  inc_.delta_v += r_half * a * dt;
  inc_.delta_r = inc_.delta_r * dr;
  if (++steps_ % 64 == 0)
    inc_.delta_r = orthonormalised(inc_.delta_r);
  inc_.dt_s += dt;
}

void Preintegration::reintegrate(const ImuBias& bias) {
  // The samples stay; the increments start again from them.
  const std::size_t n = samples_.size();
  clear_increments(bias);
  for (std::size_t k = 0; k < n; ++k)
    integrate(samples_[k]);
}

bool Preintegration::reintegrate_if_far(const ImuBias& bias) {
  const double dg = (bias.gyro_rad_s - inc_.bias.gyro_rad_s).norm();
  const double da = (bias.accel_m_s2 - inc_.bias.accel_m_s2).norm();
  if (dg <= config_.reintegrate_gyro_bias_rad_s && da <= config_.reintegrate_accel_bias_m_s2)
    return false;
  reintegrate(bias);
  return true;
}

namespace {

Eigen::Matrix3d corrected_r(const Increments& inc, const ImuBias& bias) noexcept {
  return inc.delta_r * so3_exp(inc.dr_dbg * (bias.gyro_rad_s - inc.bias.gyro_rad_s));
}
Eigen::Vector3d corrected_v(const Increments& inc, const ImuBias& bias) noexcept {
  return inc.delta_v + inc.dv_dbg * (bias.gyro_rad_s - inc.bias.gyro_rad_s) +
         inc.dv_dba * (bias.accel_m_s2 - inc.bias.accel_m_s2);
}
Eigen::Vector3d corrected_p(const Increments& inc, const ImuBias& bias) noexcept {
  return inc.delta_p + inc.dp_dbg * (bias.gyro_rad_s - inc.bias.gyro_rad_s) +
         inc.dp_dba * (bias.accel_m_s2 - inc.bias.accel_m_s2);
}

// The gravitation seen in the frame of t_i turns with the earth and changes
// along the path. Simpson's rule on its values at t_i, the middle (at the
// mean position) and t_j: the single integral is T (g_i + 4 g_m + g_j) / 6,
// the double integral (of (T - s) g(s)) T^2 (g_i + 2 g_m) / 6. With
// gradients, the derivatives of both terms on p_i and p_j.
struct Gravitation {
  Eigen::Vector3d velocity;
  Eigen::Vector3d position;
  Eigen::Matrix3d velocity_dp_i, velocity_dp_j, position_dp_i, position_dp_j;
};

// Point-mass gradient of the gravitation, d g / d p.
Eigen::Matrix3d gravitation_gradient(const Eigen::Vector3d& p) noexcept {
  const double r = p.norm();
  const Eigen::Vector3d u = p / r;
  return -wgs84::kGm_m3_s2 / (r * r * r) * (Eigen::Matrix3d::Identity() - 3.0 * u * u.transpose());
}

Gravitation gravitation_terms(double dt, const Eigen::Vector3d& p_i, const Eigen::Vector3d& p_j,
                              bool with_gradients) noexcept {
  const Eigen::Vector3d p_m = 0.5 * (p_i + p_j);
  const Eigen::Matrix3d e_m = earth_rotation_over(0.5 * dt);
  const Eigen::Matrix3d e_j = earth_rotation_over(dt);
  const Eigen::Vector3d g_i = gravitation_ecef(p_i);
  const Eigen::Vector3d g_m = e_m * gravitation_ecef(p_m);
  const Eigen::Vector3d g_j = e_j * gravitation_ecef(p_j);
  Gravitation g;
  g.velocity = (g_i + 4.0 * g_m + g_j) / 6.0;
  g.position = (g_i + 2.0 * g_m) / 3.0;
  if (with_gradients) {
    const Eigen::Matrix3d d_i = gravitation_gradient(p_i);
    const Eigen::Matrix3d d_m = e_m * gravitation_gradient(p_m) * 0.5;  // per p_i or p_j
    const Eigen::Matrix3d d_j = e_j * gravitation_gradient(p_j);
    g.velocity_dp_i = (d_i + 4.0 * d_m) / 6.0;
    g.velocity_dp_j = (4.0 * d_m + d_j) / 6.0;
    g.position_dp_i = (d_i + 2.0 * d_m) / 3.0;
    g.position_dp_j = 2.0 * d_m / 3.0;
  }
  return g;
}

}  // namespace

Eigen::Matrix3d Preintegration::corrected_delta_r(const ImuBias& bias) const noexcept {
  return corrected_r(inc_, bias);
}
Eigen::Vector3d Preintegration::corrected_delta_v(const ImuBias& bias) const noexcept {
  return corrected_v(inc_, bias);
}
Eigen::Vector3d Preintegration::corrected_delta_p(const ImuBias& bias) const noexcept {
  return corrected_p(inc_, bias);
}

NavState Preintegration::predict(const NavState& i, const ImuBias& bias) const noexcept {
  const double dt = inc_.dt_s;
  const Eigen::Matrix3d e = earth_rotation_over(dt);
  const Eigen::Vector3d w = earth_rotation_ecef();
  const Eigen::Vector3d dv = corrected_v(inc_, bias);
  const Eigen::Vector3d dp = corrected_p(inc_, bias);
  const Eigen::Vector3d v_inertial = i.v_m_s + w.cross(i.p_m);

  NavState j;
  j.r_eb = e.transpose() * i.r_eb * corrected_r(inc_, bias);
  // Gravitation at p_i first, then three times more with the predicted p_j.
  Eigen::Vector3d g_p = gravitation_ecef(i.p_m);
  Eigen::Vector3d g_v = g_p;
  for (int pass = 0; pass < 3; ++pass) {
    j.p_m = e.transpose() * (i.p_m + v_inertial * dt + i.r_eb * dp + 0.5 * g_p * dt * dt);
    const Gravitation g = gravitation_terms(dt, i.p_m, j.p_m, false);
    g_p = g.position;
    g_v = g.velocity;
  }
  j.p_m = e.transpose() * (i.p_m + v_inertial * dt + i.r_eb * dp + 0.5 * g_p * dt * dt);
  j.v_m_s = e.transpose() * (v_inertial + i.r_eb * dv + g_v * dt) - w.cross(j.p_m);
  return j;
}

Vector15 Preintegration::residual(const NavState& i, const ImuBias& bias_i, const NavState& j,
                                  const ImuBias& bias_j) const noexcept {
  return imu_residual(inc_, i, bias_i, j, bias_j, nullptr);
}

Vector15 imu_residual(const Increments& inc, const NavState& i, const ImuBias& bias_i,
                      const NavState& j, const ImuBias& bias_j,
                      ImuResidualJacobians* jac) noexcept {
  const double dt = inc.dt_s;
  const Eigen::Matrix3d e = earth_rotation_over(dt);
  const Eigen::Vector3d w = earth_rotation_ecef();
  const Gravitation g = gravitation_terms(dt, i.p_m, j.p_m, jac != nullptr);
  const Eigen::Vector3d v_inertial_i = i.v_m_s + w.cross(i.p_m);
  const Eigen::Matrix3d rt = i.r_eb.transpose();
  const Eigen::Vector3d dbg = bias_i.gyro_rad_s - inc.bias.gyro_rad_s;
  const Eigen::Matrix3d dr = inc.delta_r * so3_exp(inc.dr_dbg * dbg);
  // The three relations in the frame of t_i, before the rotation by R_i^T.
  const Eigen::Vector3d a_v = e * (j.v_m_s + w.cross(j.p_m)) - v_inertial_i - g.velocity * dt;
  const Eigen::Vector3d a_p = e * j.p_m - i.p_m - v_inertial_i * dt - 0.5 * g.position * dt * dt;
  const Eigen::Matrix3d m = dr.transpose() * rt * e * j.r_eb;
  Vector15 r;
  r.segment<3>(kRot) = so3_log(m);
  r.segment<3>(kVel) = rt * a_v - corrected_v(inc, bias_i);
  r.segment<3>(kPos) = rt * a_p - corrected_p(inc, bias_i);
  r.segment<3>(kBg) = bias_j.gyro_rad_s - bias_i.gyro_rad_s;
  r.segment<3>(kBa) = bias_j.accel_m_s2 - bias_i.accel_m_s2;
  if (jac == nullptr)
    return r;

  const Eigen::Matrix3d id = Eigen::Matrix3d::Identity();
  const Eigen::Matrix3d jr_inv = so3_right_jacobian_inverse(r.segment<3>(kRot));
  const Eigen::Matrix3d wx = skew(w);
  for (ImuResidualJacobians::Block* b :
       {&jac->p_i, &jac->theta_i, &jac->v_i, &jac->bg_i, &jac->ba_i, &jac->p_j, &jac->theta_j,
        &jac->v_j, &jac->bg_j, &jac->ba_j})
    b->setZero();
  // Attitude i: R_i <- Exp(theta) R_i turns R_i^T into R_i^T Exp(-theta).
  jac->theta_i.block<3, 3>(kRot, 0) = -jr_inv * j.r_eb.transpose() * e.transpose();
  jac->theta_i.block<3, 3>(kVel, 0) = rt * skew(a_v);
  jac->theta_i.block<3, 3>(kPos, 0) = rt * skew(a_p);
  // Attitude j: E Exp(theta) R_j = E R_j Exp(R_j^T theta).
  jac->theta_j.block<3, 3>(kRot, 0) = jr_inv * j.r_eb.transpose();
  // Positions (with the gravitation's gradient) and velocities.
  jac->p_i.block<3, 3>(kVel, 0) = rt * (-wx - g.velocity_dp_i * dt);
  jac->p_i.block<3, 3>(kPos, 0) = rt * (-id - wx * dt - 0.5 * g.position_dp_i * dt * dt);
  jac->p_j.block<3, 3>(kVel, 0) = rt * (e * wx - g.velocity_dp_j * dt);
  jac->p_j.block<3, 3>(kPos, 0) = rt * (e - 0.5 * g.position_dp_j * dt * dt);
  jac->v_i.block<3, 3>(kVel, 0) = -rt;
  jac->v_i.block<3, 3>(kPos, 0) = -rt * dt;
  jac->v_j.block<3, 3>(kVel, 0) = rt * e;
  // Biases: the first-order corrections, and the random walk.
  const Eigen::Vector3d phi_b = inc.dr_dbg * dbg;
  jac->bg_i.block<3, 3>(kRot, 0) = -jr_inv * m.transpose() * so3_right_jacobian(phi_b) * inc.dr_dbg;
  jac->bg_i.block<3, 3>(kVel, 0) = -inc.dv_dbg;
  jac->bg_i.block<3, 3>(kPos, 0) = -inc.dp_dbg;
  jac->bg_i.block<3, 3>(kBg, 0) = -id;
  jac->ba_i.block<3, 3>(kVel, 0) = -inc.dv_dba;
  jac->ba_i.block<3, 3>(kPos, 0) = -inc.dp_dba;
  jac->ba_i.block<3, 3>(kBa, 0) = -id;
  jac->bg_j.block<3, 3>(kBg, 0) = id;
  jac->ba_j.block<3, 3>(kBa, 0) = id;
  return r;
}

// Integrates the steps of `src` covering its first `duration` seconds into
// `head` and the rest into `tail` (either may be null), both linearised at
// `bias`; the step straddling the cut is split in two. Returns the gyro
// reading of the step at the cut.
Eigen::Vector3d split_preintegration(const Preintegration& src, double duration,
                                     const ImuBias& bias, Preintegration* head,
                                     Preintegration* tail) noexcept {
  if (head != nullptr)
    head->reset(bias);
  if (tail != nullptr)
    tail->reset(bias);
  Eigen::Vector3d cut_gyro = Eigen::Vector3d::Zero();
  bool have_cut = false;
  double acc = 0.0;
  for (const Preintegration::Step& s : src.steps()) {
    const double end = acc + s.dt;
    if (end <= duration + kPreintegrationSplitTolerance_s) {
      if (head != nullptr)
        (void)head->add(s.dt, s.accel, s.gyro);
      if (!have_cut && end >= duration - kPreintegrationSplitTolerance_s) {
        cut_gyro = s.gyro;
        have_cut = true;
      }
    } else if (acc < duration - kPreintegrationSplitTolerance_s) {
      if (head != nullptr)
        (void)head->add(duration - acc, s.accel, s.gyro);
      if (tail != nullptr)
        (void)tail->add(end - duration, s.accel, s.gyro);
      cut_gyro = s.gyro;
      have_cut = true;
    } else {
      if (tail != nullptr)
        (void)tail->add(s.dt, s.accel, s.gyro);
      if (!have_cut) {
        cut_gyro = s.gyro;
        have_cut = true;
      }
    }
    acc = end;
  }
  return cut_gyro;
}

}  // namespace gici::ins
