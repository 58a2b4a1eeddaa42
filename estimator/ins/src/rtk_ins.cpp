#include "gici/estimator/ins/rtk_ins.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

#include "gici/core/geodesy.hpp"
#include "gici/core/logging.hpp"
#include "gici/estimator/graph/factors.hpp"
#include "gici/estimator/ins/earth.hpp"
#include "gici/estimator/ins/gnss_factors.hpp"
#include "gici/estimator/ins/imu_factor.hpp"
#include "gici/estimator/ins/motion_factors.hpp"
#include "gici/estimator/ins/tight_factors.hpp"

namespace gici::ins {
namespace {

constexpr double kMaxStep_s = 0.05;  // longest piece a gap is integrated in
// Joined states remembered for state_for(): the RTK window (at most 64) and
// the state being added.
constexpr int kMaxJoined = 65;

Eigen::Vector3d to_vector(const std::array<double, 3>& a) noexcept {
  return {a[0], a[1], a[2]};
}

bool same_state(graph::StateId a, graph::StateId b) noexcept {
  return a.index == b.index && a.generation == b.generation;
}

}  // namespace

const char* to_string(RtkInsStatus status) noexcept {
  switch (status) {
    case RtkInsStatus::kAligning:
      return "aligning";
    case RtkInsStatus::kHeadingPending:
      return "heading-pending";
    case RtkInsStatus::kCoupled:
      return "coupled";
  }
  return "unknown";
}

struct RtkInsMotion::Impl {
  explicit Impl(const RtkInsConfig& c)
      : config(c),
        pending(c.preintegration),
        head(c.preintegration),
        tail(c.preintegration),
        scratch(c.preintegration),
        imu_pool(16),
        link_pool(16),
        prior_pool(8),
        nhc_pool(16) {
    align_buffer.reserve(2048);
  }

  RtkInsConfig config;
  RtkInsCounters counters;
  RtkInsStatus stage = RtkInsStatus::kAligning;

  bool have_imu = false;
  ImuSample last_imu;
  std::vector<ImuSample> align_buffer;
  bool have_latitude = false;
  double latitude_rad = 0.0;

  // Steps since pending_start (the newest joined state, or the time of
  // `attitude` while the heading is pending), linearised at pending's bias.
  Preintegration pending, head, tail;
  Preintegration scratch;
  BoardTime pending_start;
  Eigen::Matrix3d attitude = Eigen::Matrix3d::Identity();  // heading pending: body -> ECEF
  ImuBias aligned_bias;

  // The chain of joined states.
  bool chained = false;  // `newest` is alive and joined
  graph::StateId newest;
  graph::BlockId np, nq, nsb;
  // The newest joined state as last solved (re-starts the chain).
  bool have_cached = false;
  RtkInsState cached;

  graph::FactorPool<ImuFactor> imu_pool;
  graph::FactorPool<AntennaLinkFactor> link_pool;
  graph::FactorPool<graph::PseudoMeasurementFactor> prior_pool;
  graph::FactorPool<NonHolonomicFactor> nhc_pool;

  // Host of a StateAugment: the solver's graph, the augment, and the joined
  // states (a ring, newest at joined_head - 1).
  graph::Graph* graph = nullptr;
  StateAugment* augment = nullptr;
  struct Joined {
    graph::StateId state;
    graph::BlockId p, q;  // the antenna position, the INS attitude
    BoardTime t;
    bool given = false;
  };
  std::array<Joined, kMaxJoined> joined{};
  int joined_head = 0;
  int joined_count = 0;

  void remember_joined(const graph::Graph& g, graph::StateId state, graph::BlockId pa,
                       graph::BlockId q) noexcept {
    const auto t = g.state_time(state);
    if (!t)
      return;
    joined[static_cast<std::size_t>(joined_head)] = Joined{state, pa, q, *t, false};
    joined_head = (joined_head + 1) % kMaxJoined;
    joined_count = std::min(joined_count + 1, kMaxJoined);
  }

  // --- IMU ---------------------------------------------------------------------------
  void try_align() {
    if (!have_latitude || align_buffer.empty())
      return;
    const double span = (align_buffer.back().t - align_buffer.front().t).to_seconds();
    if (span < config.static_alignment_s && align_buffer.size() < align_buffer.capacity())
      return;
    auto aligned = align_static(align_buffer, latitude_rad, std::nullopt, config.alignment);
    if (!aligned) {
      ++counters.alignment_retries;
      align_buffer.erase(align_buffer.begin(), align_buffer.begin() + static_cast<std::ptrdiff_t>(
                                                                          align_buffer.size() / 2));
      return;
    }
    ++counters.alignments;
    Geodetic geo;
    geo.lat_rad = latitude_rad;
    geo.lon_rad = longitude_rad;
    attitude = rotation_ecef_to_enu(geo).transpose() * aligned->r_nb;
    aligned_bias = ImuBias{aligned->gyro_bias_rad_s, Eigen::Vector3d::Zero()};
    pending_start = align_buffer.back().t;
    pending.reset(aligned_bias);
    align_buffer.clear();
    stage = RtkInsStatus::kHeadingPending;
  }
  double longitude_rad = 0.0;

  // Heading pending: carry the attitude to `cut` and keep the rest.
  void fold_attitude(BoardTime cut) noexcept {
    split_preintegration(pending, (cut - pending_start).to_seconds(), aligned_bias, &head, &tail);
    attitude = earth_rotation_over(head.duration_s()).transpose() * attitude * head.delta_r();
    pending_start = cut;
    pending.reset(aligned_bias);
    for (const Preintegration::Step& st : tail.steps())
      (void)pending.add(st.dt, st.accel, st.gyro);
  }

  // Coupled, storage full: the chain's state carried to `cut`, re-started
  // from there at the next epoch.
  void carry_forward(BoardTime cut) noexcept {
    if (!have_cached)
      return;
    split_preintegration(pending, (cut - pending_start).to_seconds(), pending.linearisation_bias(),
                         &head, &tail);
    cached.state = head.predict(cached.state, cached.bias);
    cached.t = cut;
    pending_start = cut;
    pending.reset(cached.bias);
    for (const Preintegration::Step& st : tail.steps())
      (void)pending.add(st.dt, st.accel, st.gyro);
    chained = false;
  }

  Status on_imu(const ImuSample& s) {
    Status valid = check_imu_sample(s, have_imu ? &last_imu : nullptr, "RTK-TC");
    if (!valid.ok()) {
      ++counters.imu_refused;
      return valid;
    }
    ++counters.imu_samples;
    if (stage == RtkInsStatus::kAligning) {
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
        if (stage == RtkInsStatus::kHeadingPending) {
          fold_attitude(cut);
        } else {
          carry_forward(cut);
          ++counters.restarts;
        }
      }
      GICI_RETURN_IF_ERROR(pending.add(dt / pieces, a, w));
    }
    // Heading pending: keep the interval short (the attitude is carried).
    if (stage == RtkInsStatus::kHeadingPending && pending.duration_s() > 2.0)
      fold_attitude(pending_start + Duration::from_seconds(1.0));
    return Status::success();
  }

  // --- Graph -------------------------------------------------------------------------
  Status add_prior(graph::Graph& g, graph::BlockId block, graph::BlockKind kind, int ambient,
                   const double* z, std::initializer_list<double> sigmas) {
    graph::PseudoMeasurementFactor* f = prior_pool.acquire();
    if (f == nullptr)
      return make_error(Errc::kOverflow, "RTK-TC: prior factors exhausted");
    graph::SqrtInformation w = graph::SqrtInformation::Zero();
    int i = 0;
    for (const double sigma : sigmas) {
      w(i, i) = 1.0 / sigma;
      ++i;
    }
    GICI_RETURN_IF_ERROR(
        f->set(kind, ambient, std::span<const double>(z, static_cast<std::size_t>(ambient)), w));
    const graph::BlockId ids[1] = {block};
    auto r = g.add_residual(f, nullptr, ids, &prior_pool);
    if (!r) {
      prior_pool.release(f);
      return r.error();
    }
    return Status::success();
  }

  // The INS blocks of `state` at s, b, with the antenna link (and NHC).
  Status add_ins_blocks(graph::Graph& g, graph::StateId state, const NavState& s, const ImuBias& b,
                        const Eigen::Vector3d& gyro, graph::BlockId pa, graph::BlockId va) {
    double p[3], q[4], sb[9];
    pack_state(s, b, p, q, sb);
    auto bp = g.add_block(state, graph::BlockKind::kVector, std::span<const double>(p, 3));
    auto bq = g.add_block(state, graph::BlockKind::kQuaternion, std::span<const double>(q, 4));
    auto bsb = g.add_block(state, graph::BlockKind::kVector, std::span<const double>(sb, 9));
    if (!bp || !bq || !bsb)
      return make_error(Errc::kOverflow, "RTK-TC: graph blocks exhausted");
    AntennaLinkFactor* link = link_pool.acquire();
    if (link == nullptr)
      return make_error(Errc::kOverflow, "RTK-TC: link factors exhausted");
    Status st = link->set(config.lever_arm_body_m, gyro, config.link_position_sigma_m,
                          config.link_velocity_sigma_m_s);
    if (!st.ok()) {
      link_pool.release(link);
      return st;
    }
    const graph::BlockId ids[5] = {*bp, *bq, *bsb, pa, va};
    auto r = g.add_residual(link, nullptr, ids, &link_pool);
    if (!r) {
      link_pool.release(link);
      return r.error();
    }
    if (config.non_holonomic) {
      NonHolonomicFactor* f = nhc_pool.acquire();
      if (f != nullptr &&
          f->set(config.nhc_lateral_sigma_m_s, config.nhc_vertical_sigma_m_s).ok()) {
        const graph::BlockId nids[2] = {*bq, *bsb};
        if (g.add_residual(f, nullptr, nids, &nhc_pool).ok()) {
          ++counters.non_holonomic;
        } else {
          nhc_pool.release(f);
        }
      } else if (f != nullptr) {
        nhc_pool.release(f);
      }
    }
    newest = state;
    np = *bp;
    nq = *bq;
    nsb = *bsb;
    chained = true;
    remember_joined(g, state, pa, *bq);
    return Status::success();
  }

  // The first joined state (or a re-start): priors on attitude, velocity, biases.
  Status start_chain(graph::Graph& g, graph::StateId state, const NavState& s, const ImuBias& b,
                     const Eigen::Vector3d& gyro, graph::BlockId pa, graph::BlockId va) {
    GICI_RETURN_IF_ERROR(add_ins_blocks(g, state, s, b, gyro, pa, va));
    double p[3], q[4], sb[9];
    pack_state(s, b, p, q, sb);
    const double att = 0.5 * config.initial_attitude_sigma_rad;  // tangent: half the angle
    const double vs = config.initial_velocity_sigma_m_s;
    const double gs = config.initial_gyro_bias_sigma_rad_s;
    const double as = config.initial_accel_bias_sigma_m_s2;
    GICI_RETURN_IF_ERROR(add_prior(g, nq, graph::BlockKind::kQuaternion, 4, q, {att, att, att}));
    GICI_RETURN_IF_ERROR(
        add_prior(g, nsb, graph::BlockKind::kVector, 9, sb, {vs, vs, vs, gs, gs, gs, as, as, as}));
    return Status::success();
  }

  bool chain_alive(const graph::Graph& g) const noexcept {
    if (!chained)
      return false;
    return g.state_time(newest).ok();
  }

  void read_newest(const graph::Graph& g, NavState* s, ImuBias* b) const noexcept {
    unpack_state(g.values(np), g.values(nq), g.values(nsb), s, b);
  }

  bool predict(const graph::Graph& g, BoardTime t, Eigen::Vector3d* position,
               Eigen::Vector3d* velocity) {
    if (stage != RtkInsStatus::kCoupled || !have_cached)
      return false;
    NavState s;
    ImuBias b;
    BoardTime t0;
    if (chain_alive(g)) {
      read_newest(g, &s, &b);
      t0 = g.state_time(newest).value();
    } else {
      s = cached.state;
      b = cached.bias;
      t0 = cached.t;
    }
    const double dt = (t - t0).to_seconds();
    Eigen::Vector3d gyro =
        last_imu.t > t0 ? to_vector(last_imu.gyro_rad_s) : Eigen::Vector3d::Zero();
    if (dt > kPreintegrationSplitTolerance_s) {
      gyro = split_preintegration(pending, dt, pending.linearisation_bias(), &scratch, nullptr);
      s = scratch.predict(s, b);
    }
    antenna_motion(s, b, gyro, config.lever_arm_body_m, position, velocity);
    return true;
  }

  Result<bool> link(graph::Graph& g, graph::StateId state, BoardTime t, graph::BlockId pa,
                    graph::BlockId va) {
    if (stage != RtkInsStatus::kCoupled || !have_cached)
      return false;
    if (last_imu.t < t) {
      ++counters.not_linked_imu_behind;
      return false;
    }
    const bool alive = chain_alive(g);
    const BoardTime t0 = alive ? g.state_time(newest).value() : cached.t;
    const double dt = (t - t0).to_seconds();
    if (!(dt > kPreintegrationSplitTolerance_s))
      return false;
    const Eigen::Vector3d gyro =
        split_preintegration(pending, dt, pending.linearisation_bias(), &head, &tail);
    if (head.sample_count() == 0)
      return false;
    if (alive) {
      NavState si;
      ImuBias bi;
      read_newest(g, &si, &bi);
      const graph::BlockId pi = np, qi = nq, sbi = nsb;
      const NavState sj = head.predict(si, bi);
      GICI_RETURN_IF_ERROR(add_ins_blocks(g, state, sj, bi, gyro, pa, va));
      ImuFactor* f = imu_pool.acquire();
      if (f == nullptr)
        return make_error(Errc::kOverflow, "RTK-TC: IMU factors exhausted");
      Status st = f->set(head);
      if (!st.ok()) {
        imu_pool.release(f);
        return st.error();
      }
      const graph::BlockId ids[6] = {pi, qi, sbi, np, nq, nsb};
      auto r = g.add_residual(f, nullptr, ids, &imu_pool);
      if (!r) {
        imu_pool.release(f);
        return r.error();
      }
    } else {
      // Re-start from the propagated state.
      ++counters.restarts;
      const NavState sj = head.predict(cached.state, cached.bias);
      GICI_RETURN_IF_ERROR(start_chain(g, state, sj, cached.bias, gyro, pa, va));
    }
    ++counters.linked;
    pending_start = t;
    pending.reset(pending.linearisation_bias());
    for (const Preintegration::Step& st : tail.steps())
      (void)pending.add(st.dt, st.accel, st.gyro);
    return true;
  }

  Status solved(graph::Graph& g, graph::StateId state, graph::BlockId pa, graph::BlockId va) {
    const Eigen::Map<const Eigen::Vector3d> p_ant(g.values(pa));
    const Eigen::Map<const Eigen::Vector3d> v_ant(g.values(va));
    const Geodetic geo = ecef_to_geodetic(p_ant);
    if (!have_latitude) {
      have_latitude = true;
      latitude_rad = geo.lat_rad;
      longitude_rad = geo.lon_rad;
      try_align();
    }
    const BoardTime t = g.state_time(state).value();
    if (stage == RtkInsStatus::kHeadingPending) {
      if (t < pending_start || t > last_imu.t)
        return Status::success();
      const Eigen::Vector3d gyro = split_preintegration(pending, (t - pending_start).to_seconds(),
                                                        aligned_bias, &head, &tail);
      const Eigen::Matrix3d r_eb =
          earth_rotation_over(head.duration_s()).transpose() * attitude * head.delta_r();
      const auto turned = heading_from_velocity(r_eb, v_ant, geo, config.heading_min_speed_m_s);
      if (!turned)
        return Status::success();
      // The IMU state whose antenna is the solved one.
      NavState s0;
      s0.r_eb = *turned;
      Eigen::Vector3d arm_p, arm_v;
      antenna_motion(s0, aligned_bias, gyro, config.lever_arm_body_m, &arm_p, &arm_v);
      s0.p_m = p_ant - arm_p;
      s0.v_m_s = v_ant - arm_v;
      GICI_RETURN_IF_ERROR(start_chain(g, state, s0, aligned_bias, gyro, pa, va));
      stage = RtkInsStatus::kCoupled;
      pending_start = t;
      pending.reset(aligned_bias);
      for (const Preintegration::Step& st : tail.steps())
        (void)pending.add(st.dt, st.accel, st.gyro);
    }
    if (stage != RtkInsStatus::kCoupled || !chain_alive(g) || !same_state(newest, state))
      return Status::success();
    cache_newest(g, t);
    return Status::success();
  }

  // The newest joined state (at t) as solved; the open interval again at its bias.
  void cache_newest(const graph::Graph& g, BoardTime t) noexcept {
    read_newest(g, &cached.state, &cached.bias);
    cached.t = t;
    have_cached = true;
    split_preintegration(pending, 0.0, cached.bias, nullptr, &tail);
    pending.reset(cached.bias);
    for (const Preintegration::Step& st : tail.steps())
      (void)pending.add(st.dt, st.accel, st.gyro);
  }

  // --- Host of a StateAugment ----------------------------------------------------
  // The newest joined state is in the window and was solved.
  bool newest_solved() const noexcept {
    if (graph == nullptr || stage != RtkInsStatus::kCoupled || !have_cached || !chain_alive(*graph))
      return false;
    return graph->state_time(newest).value() == cached.t;
  }
  // ... and is the RTK solver's newest state.
  bool navigating() const noexcept {
    return newest_solved() && same_state(newest, graph->state_at(graph->num_states() - 1));
  }

  Result<AugmentState> state_for(BoardTime t) {
    const double t_s = t.since_epoch().to_seconds();
    if (graph == nullptr) {
      ++counters.augment_refused;
      return make_error(Errc::kOutOfRange,
                        "RTK-TC: state at {:.3f} s asked without the RTK solver's graph", t_s);
    }
    if (stage != RtkInsStatus::kCoupled) {
      ++counters.augment_refused;
      return make_error(Errc::kOutOfRange,
                        "RTK-TC: state at {:.3f} s asked before the heading is set", t_s);
    }
    const double max_gap = config.max_augment_gap_s;
    double newest_s = 0.0;
    bool have_newest = false;
    for (int k = 1; k <= joined_count; ++k) {
      Joined& j = joined[static_cast<std::size_t>((joined_head - k + kMaxJoined) % kMaxJoined)];
      if (!graph->state_time(j.state).ok() || !graph->alive(j.p) || !graph->alive(j.q))
        break;  // marginalised: so are the older ones
      if (!have_newest) {
        newest_s = j.t.since_epoch().to_seconds();
        have_newest = true;
      }
      const double gap = (t - j.t).to_seconds();
      if (gap > max_gap)
        break;  // the older states are farther still
      if (gap < -max_gap)
        continue;
      if (j.given) {
        ++counters.augment_refused;
        return make_error(Errc::kOutOfRange,
                          "RTK-TC: state at {:.3f} s: the epoch state at {:.3f} s was already "
                          "given",
                          t_s, j.t.since_epoch().to_seconds());
      }
      j.given = true;
      // The augment's factors read the attitude as a unit quaternion.
      Eigen::Map<Eigen::Vector4d> q(graph->values(j.q));
      q.normalize();
      ++counters.augment_states;
      return AugmentState{j.state, j.p, j.q, j.t};
    }
    ++counters.augment_refused;
    if (!have_newest)
      return make_error(Errc::kOutOfRange,
                        "RTK-TC: state at {:.3f} s: no joined epoch state in the window", t_s);
    return make_error(Errc::kOutOfRange,
                      "RTK-TC: state at {:.3f} s: no joined epoch state within {:.3f} s (newest "
                      "{:.3f} s)",
                      t_s, max_gap, newest_s);
  }

  void before_marginalize(graph::StateId oldest) noexcept {
    if (augment == nullptr)
      return;
    const Status a = augment->before_marginalize(oldest);
    if (!a.ok()) {
      ++counters.augment_errors;
      GICI_LOG_WARN("RTK-TC: state augment before marginalisation: {}", a.error().message());
    }
  }

  void solve_now() {
    if (!config.augment_solve_now || graph == nullptr || stage != RtkInsStatus::kCoupled)
      return;
    (void)graph->solve();
    ++counters.augment_solves;
    if (newest_solved())
      cache_newest(*graph, cached.t);
  }
};

RtkInsMotion::RtkInsMotion(const RtkInsConfig& config) : impl_(std::make_unique<Impl>(config)) {}
RtkInsMotion::~RtkInsMotion() = default;

Result<std::unique_ptr<RtkInsMotion>> RtkInsMotion::create(const RtkInsConfig& config) {
  if (config.preintegration.max_samples < 100)
    return make_error(Errc::kInvalidArgument,
                      "RTK-TC: preintegration.max_samples {} (at least 100)",
                      config.preintegration.max_samples);
  if (!(config.static_alignment_s > 0.0) || !(config.heading_min_speed_m_s > 0.0))
    return make_error(Errc::kInvalidArgument,
                      "RTK-TC: static_alignment_s and heading_min_speed_m_s must be positive");
  if (!(config.link_position_sigma_m > 0.0) || !(config.link_velocity_sigma_m_s > 0.0))
    return make_error(Errc::kInvalidArgument, "RTK-TC: link sigmas must be positive");
  if (!(config.max_augment_gap_s >= 0.0) || !std::isfinite(config.max_augment_gap_s) ||
      config.augment_blocks < 0 || config.augment_residuals < 0)
    return make_error(Errc::kInvalidArgument,
                      "RTK-TC: max_augment_gap_s {} (finite, not negative), augment_blocks {} and "
                      "augment_residuals {} (not negative)",
                      config.max_augment_gap_s, config.augment_blocks, config.augment_residuals);
  return std::unique_ptr<RtkInsMotion>(new RtkInsMotion(config));
}

Status RtkInsMotion::add_imu(const ImuSample& sample) {
  return impl_->on_imu(sample);
}
bool RtkInsMotion::predict(const graph::Graph& g, BoardTime t, Eigen::Vector3d* position,
                           Eigen::Vector3d* velocity) {
  return impl_->predict(g, t, position, velocity);
}
Result<bool> RtkInsMotion::link(graph::Graph& g, graph::StateId state, BoardTime t,
                                graph::BlockId p, graph::BlockId v) {
  return impl_->link(g, state, t, p, v);
}
Status RtkInsMotion::solved(graph::Graph& g, graph::StateId state, graph::BlockId p,
                            graph::BlockId v) {
  return impl_->solved(g, state, p, v);
}
RtkInsStatus RtkInsMotion::status() const noexcept {
  return impl_->stage;
}
bool RtkInsMotion::newest(RtkInsState* out) const noexcept {
  if (!impl_->have_cached)
    return false;
  *out = impl_->cached;
  return true;
}
const RtkInsCounters& RtkInsMotion::counters() const noexcept {
  return impl_->counters;
}

int RtkInsMotion::extra_blocks() const noexcept {
  return impl_->config.augment_blocks;
}
int RtkInsMotion::extra_residuals() const noexcept {
  return impl_->config.augment_residuals;
}
void RtkInsMotion::bind(graph::Graph* g) noexcept {
  impl_->graph = g;
  impl_->joined_count = 0;
  if (g != nullptr && impl_->augment != nullptr)
    impl_->augment->attach(*g);
}
void RtkInsMotion::before_marginalize(graph::Graph& /*g*/, graph::StateId oldest) noexcept {
  impl_->before_marginalize(oldest);
}
AugmentRoom RtkInsMotion::augment_room() const noexcept {
  const int states = impl_->graph != nullptr ? impl_->graph->config().window_size : 0;
  return {states, impl_->config.augment_blocks, impl_->config.augment_residuals};
}
void RtkInsMotion::set_augment(StateAugment* augment) noexcept {
  impl_->augment = augment;
  if (augment != nullptr && impl_->graph != nullptr)
    augment->attach(*impl_->graph);
}
bool RtkInsMotion::has_attitude() const noexcept {
  return impl_->stage == RtkInsStatus::kCoupled;
}
bool RtkInsMotion::navigating() const noexcept {
  return impl_->navigating();
}
Result<AugmentState> RtkInsMotion::state_for(BoardTime t) {
  return impl_->state_for(t);
}
Eigen::Vector3d RtkInsMotion::position_point_body() const noexcept {
  return impl_->config.lever_arm_body_m;
}
void RtkInsMotion::solve() {
  impl_->solve_now();
}

}  // namespace gici::ins
