#include "gici/estimator/ins/loose_coupling.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <optional>
#include <vector>

#include <ceres/loss_function.h>

#include "gici/core/geodesy.hpp"
#include "gici/core/logging.hpp"
#include "gici/estimator/graph/factors.hpp"
#include "gici/estimator/ins/earth.hpp"
#include "gici/estimator/ins/gnss_factors.hpp"
#include "gici/estimator/ins/imu_factor.hpp"
#include "gici/estimator/ins/so3.hpp"

namespace gici::ins {
namespace {

constexpr double kSplitTolerance_s = kPreintegrationSplitTolerance_s;
// Longest piece a long IMU step (a gap) is integrated in.
constexpr double kMaxStep_s = 0.05;
// GNSS epochs kept while the IMU has not reached them (an IMU silence, e.g.
// a FIFO overflow, of up to this many epochs loses none).
constexpr std::size_t kMaxQueuedFixes = 4;

Eigen::Vector3d to_vector(const std::array<double, 3>& a) noexcept {
  return {a[0], a[1], a[2]};
}

graph::SqrtInformation diagonal_sqrt_information(std::initializer_list<double> sigmas) {
  graph::SqrtInformation w = graph::SqrtInformation::Zero();
  int i = 0;
  for (const double s : sigmas) {
    w(i, i) = 1.0 / s;
    ++i;
  }
  return w;
}

constexpr double kOmegaOverC = gps::kEarthRotation_rad_s / kSpeedOfLight_m_s;

// The median of v[0..n) (n > 0), reordering v.
double median_of(double* v, int n) noexcept {
  std::nth_element(v, v + n / 2, v + n);
  const double hi = v[n / 2];
  if (n % 2 == 1)
    return hi;
  return 0.5 * (hi + *std::max_element(v, v + n / 2));
}

// Residuals of satellite k's measurements at the antenna state, clock left out.
double pseudorange_residual(const RawSatellite& m, const Eigen::Vector3d& ra) noexcept {
  const Eigen::Vector3d& rs = m.sat_position_m;
  return m.pseudorange_m - (rs - ra).norm() - kOmegaOverC * (rs.x() * ra.y() - rs.y() * ra.x());
}
double range_rate_residual(const RawSatellite& m, const Eigen::Vector3d& ra,
                           const Eigen::Vector3d& va) noexcept {
  const Eigen::Vector3d& rs = m.sat_position_m;
  const Eigen::Vector3d& vs = m.sat_velocity_m_s;
  const Eigen::Vector3d u = (rs - ra).normalized();
  const double sagnac_rate =
      kOmegaOverC * (vs.x() * ra.y() + rs.x() * va.y() - vs.y() * ra.x() - rs.y() * va.x());
  return m.range_rate_m_s - u.dot(vs - va) - sagnac_rate;
}

// The receiver clock the measurements give at an antenna state: per clock
// group the median pseudorange residual, the drift the median range-rate
// residual.
struct ClockGuess {
  std::array<double, kTcClockBlockSize> value{};
  std::array<bool, kTcClockBlockSize> have{};
};
ClockGuess guess_clock(const RawGnss& raw, const Eigen::Vector3d& ra,
                       const Eigen::Vector3d& va) noexcept {
  ClockGuess g;
  std::array<double, kMaxRawSatellites> buf{};
  for (int k = 0; k < kTcClockGroups; ++k) {
    int n = 0;
    for (int i = 0; i < raw.count; ++i) {
      const RawSatellite& m = raw.sats[static_cast<std::size_t>(i)];
      if (m.clock == k)
        buf[static_cast<std::size_t>(n++)] = pseudorange_residual(m, ra);
    }
    if (n > 0) {
      g.value[static_cast<std::size_t>(k)] = median_of(buf.data(), n);
      g.have[static_cast<std::size_t>(k)] = true;
    }
  }
  int n = 0;
  for (int i = 0; i < raw.count; ++i) {
    const RawSatellite& m = raw.sats[static_cast<std::size_t>(i)];
    if (m.has_range_rate)
      buf[static_cast<std::size_t>(n++)] = range_rate_residual(m, ra, va);
  }
  if (n > 0) {
    g.value[kTcClockGroups] = median_of(buf.data(), n);
    g.have[kTcClockGroups] = true;
  }
  return g;
}

Eigen::Matrix3d floored(const Eigen::Matrix3d& cov, double sigma_floor) {
  Eigen::Matrix3d c = 0.5 * (cov + cov.transpose());
  for (int i = 0; i < 3; ++i)
    c(i, i) = std::max(c(i, i), sigma_floor * sigma_floor);
  return c;
}

}  // namespace

const char* to_string(LcStatus status) noexcept {
  switch (status) {
    case LcStatus::kAligning:
      return "aligning";
    case LcStatus::kHeadingPending:
      return "heading-pending";
    case LcStatus::kConverging:
      return "converging";
    case LcStatus::kNavigating:
      return "navigating";
    case LcStatus::kDeadReckoning:
      return "dead-reckoning";
  }
  return "unknown";
}

struct LcEstimator::Impl {
  enum class Stage : std::uint8_t { kAligning, kHeadingPending, kGraph };

  explicit Impl(const LcConfig& c)
      : config(c),
        pending(c.preintegration),
        head(c.preintegration),
        tail(c.preintegration),
        scratch(c.preintegration),
        imu_pool(c.window_size + 4),
        position_pool(c.window_size + 4),
        velocity_pool(c.window_size + 4),
        prior_pool(8),
        nhc_pool(c.window_size + 4),
        zero_velocity_pool(c.window_size + 4),
        zero_rate_pool(c.window_size + 4),
        pseudorange_pool(c.tight_coupling ? (c.window_size + 2) * kMaxRawSatellites : 1),
        range_rate_pool(c.tight_coupling ? (c.window_size + 2) * kMaxRawSatellites : 1),
        clock_pool(c.window_size + 4),
        huber(c.raw_huber_threshold > 0.0 ? c.raw_huber_threshold : 1.0) {
    align_buffer.reserve(static_cast<std::size_t>(c.preintegration.max_samples));
    recent.resize(kRecent);
    slots.resize(static_cast<std::size_t>(c.window_size) + 1);
    intervals.reserve(static_cast<std::size_t>(c.window_size) + 1);
    position_blocks.reserve(static_cast<std::size_t>(c.window_size) + 1);
    for (int i = 0; i <= c.window_size; ++i)
      intervals.emplace_back(c.preintegration);
  }

  // Per graph state slot: the IMU factor into the state and its steps (for
  // splitting it when a late epoch falls inside), whether GNSS constrains it,
  // the IMU rate at its time.
  struct Slot {
    graph::ResidualId imu_in;
    graph::ResidualId clock_in;  // tight coupling: the clock factor into the state
    bool has_gnss = false;
    Eigen::Vector3d gyro = Eigen::Vector3d::Zero();
    GnssPositionFactor* position = nullptr;  // the GNSS position factor on the state, if any
  };
  std::vector<Slot> slots;
  std::vector<Preintegration> intervals;
  Slot& slot(graph::StateId s) noexcept { return slots[static_cast<std::size_t>(s.index)]; }
  static void copy_steps(const Preintegration& from, Preintegration& to) noexcept {
    to.reset(from.linearisation_bias());
    for (const Preintegration::Step& st : from.steps())
      (void)to.add(st.dt, st.accel, st.gyro);
  }

  // The newest IMU samples (a ring) for the rest detector.
  static constexpr std::size_t kRecent = 1024;
  std::vector<ImuSample> recent;
  std::size_t recent_next = 0, recent_count = 0;
  void remember(const ImuSample& s) noexcept {
    recent[recent_next] = s;
    recent_next = (recent_next + 1) % kRecent;
    recent_count = std::min(recent_count + 1, kRecent);
  }
  // At rest over [t - rest_window_s, t]: every axis' standard deviation
  // below the alignment thresholds. Gives the mean gyro reading.
  bool at_rest(BoardTime t, Eigen::Vector3d* mean_gyro, double* gyro_sigma) const noexcept {
    Eigen::Vector3d sa = Eigen::Vector3d::Zero(), saa = Eigen::Vector3d::Zero();
    Eigen::Vector3d sg = Eigen::Vector3d::Zero(), sgg = Eigen::Vector3d::Zero();
    int n = 0;
    BoardTime oldest = t;
    const BoardTime from = t - Duration::from_seconds(config.rest_window_s);
    for (std::size_t i = 0; i < recent_count; ++i) {
      const ImuSample& s = recent[(recent_next + kRecent - 1 - i) % kRecent];
      if (s.t > t)
        continue;
      if (s.t < from)
        break;
      const Eigen::Vector3d a = to_vector(s.accel_m_s2), g = to_vector(s.gyro_rad_s);
      sa += a;
      saa += a.cwiseProduct(a);
      sg += g;
      sgg += g.cwiseProduct(g);
      oldest = s.t;
      ++n;
    }
    if (n < 10 || (t - oldest).to_seconds() < 0.9 * config.rest_window_s)
      return false;
    const Eigen::Vector3d ma = sa / n, mg = sg / n;
    const Eigen::Vector3d va = (saa / n - ma.cwiseProduct(ma)).cwiseMax(0.0);
    const Eigen::Vector3d vg = (sgg / n - mg.cwiseProduct(mg)).cwiseMax(0.0);
    const double a_std = std::sqrt(va.maxCoeff()), g_std = std::sqrt(vg.maxCoeff());
    if (a_std > config.alignment.max_accel_std_m_s2 || g_std > config.alignment.max_gyro_std_rad_s)
      return false;
    *mean_gyro = mg;
    *gyro_sigma = std::max(g_std / std::sqrt(static_cast<double>(n)), 1e-4);
    return true;
  }

  // The motion constraints of the newest state; true if any was added.
  bool add_motion_constraints(BoardTime t) {
    const Blocks b = blocks_of(newest);
    bool added = false;
    if (config.non_holonomic) {
      NonHolonomicFactor* f = nhc_pool.acquire();
      if (f != nullptr &&
          f->set(config.nhc_lateral_sigma_m_s, config.nhc_vertical_sigma_m_s).ok()) {
        const graph::BlockId ids[2] = {b.q, b.sb};
        if (graph->add_residual(f, nullptr, ids, &nhc_pool).ok()) {
          ++counters.non_holonomic;
          added = true;
        }
      } else if (f != nullptr) {
        nhc_pool.release(f);
      }
    }
    Eigen::Vector3d mean_gyro;
    double gyro_sigma = 0.0;
    if (config.zero_velocity && at_rest(t, &mean_gyro, &gyro_sigma)) {
      ZeroVelocityFactor* zv = zero_velocity_pool.acquire();
      ZeroRateFactor* zr = zero_rate_pool.acquire();
      if (zv != nullptr && zr != nullptr && zv->set(config.zero_velocity_sigma_m_s).ok() &&
          zr->set(mean_gyro, gyro_sigma).ok()) {
        const graph::BlockId v_ids[1] = {b.sb};
        const graph::BlockId r_ids[2] = {b.q, b.sb};
        const bool ok_v = graph->add_residual(zv, nullptr, v_ids, &zero_velocity_pool).ok();
        const bool ok_r = graph->add_residual(zr, nullptr, r_ids, &zero_rate_pool).ok();
        if (!ok_v)
          zero_velocity_pool.release(zv);
        if (!ok_r)
          zero_rate_pool.release(zr);
        if (ok_v || ok_r) {
          ++counters.zero_velocity;
          added = true;
        }
      } else {
        if (zv != nullptr)
          zero_velocity_pool.release(zv);
        if (zr != nullptr)
          zero_rate_pool.release(zr);
      }
    }
    return added;
  }

  LcConfig config;
  LcCounters counters;
  Stage stage = Stage::kAligning;
  std::unique_ptr<graph::Graph> graph;

  // IMU.
  bool have_imu = false;
  ImuSample last_imu;
  std::vector<ImuSample> align_buffer;
  // Steps since `pending_start` (the newest state, or in kHeadingPending the
  // time of `attitude`), linearised at pending's bias.
  Preintegration pending, head, tail;
  mutable Preintegration scratch;
  BoardTime pending_start;

  // kHeadingPending: attitude (body -> ECEF) at pending_start, gyro bias.
  Eigen::Matrix3d attitude = Eigen::Matrix3d::Identity();
  ImuBias aligned_bias;

  // GNSS.
  std::array<GnssFix, kMaxQueuedFixes> queued{};  // oldest first
  std::size_t queued_count = 0;
  std::optional<GnssFix> last_fix;  // for the latitude of the alignment
  bool have_gnss_state = false;
  BoardTime newest_gnss_t;
  std::uint64_t gnss_states = 0;

  // Graph.
  graph::StateId newest;
  graph::FactorPool<ImuFactor> imu_pool;
  graph::FactorPool<GnssPositionFactor> position_pool;
  graph::FactorPool<GnssVelocityFactor> velocity_pool;
  graph::FactorPool<graph::PseudoMeasurementFactor> prior_pool;
  graph::FactorPool<NonHolonomicFactor> nhc_pool;
  graph::FactorPool<ZeroVelocityFactor> zero_velocity_pool;
  graph::FactorPool<ZeroRateFactor> zero_rate_pool;
  graph::FactorPool<PseudorangeFactor> pseudorange_pool;
  graph::FactorPool<RangeRateFactor> range_rate_pool;
  graph::FactorPool<ClockFactor> clock_pool;
  ceres::HuberLoss huber;
  ceres::LossFunction* raw_loss() noexcept {
    return config.raw_huber_threshold > 0.0 ? &huber : nullptr;
  }

  Status init_graph() {
    graph::GraphConfig g;
    g.window_size = config.window_size;
    g.max_satellites = 1;
    g.max_frequencies = 1;
    g.max_blocks_per_state = config.tight_coupling ? 4 : 3;
    g.extra_blocks = config.augment_blocks;
    g.max_residuals =
        (config.tight_coupling ? (config.window_size + 2) * (2 * kMaxRawSatellites + 8) + 8
                               : config.window_size * 7 + 8) +
        config.augment_residuals;
    g.max_priors = 2;
    g.max_marginal_dimension = config.tight_coupling ? 96 : 64;
    g.max_residual_size = 15;
    g.max_blocks_per_residual = config.augment_residuals > 0 ? 8 : 6;
    g.max_iterations = config.max_iterations;
    g.max_solver_time_s = config.max_solver_time_s;
    g.linear_solver = ceres::SPARSE_NORMAL_CHOLESKY;
    auto created = graph::Graph::create(g);
    if (!created)
      return created.error();
    graph = std::move(*created);
    return Status::success();
  }

  // --- Blocks of a state -------------------------------------------------------
  struct Blocks {
    graph::BlockId p, q, sb, clk;
  };
  Blocks blocks_of(graph::StateId s) const noexcept {
    const auto b = graph->state_blocks(s);
    return {b[0], b[1], b[2], b.size() > 3 ? b[3] : graph::BlockId{}};
  }
  void read_state(graph::StateId s, NavState* state, ImuBias* bias) const noexcept {
    const Blocks b = blocks_of(s);
    unpack_state(graph->values(b.p), graph->values(b.q), graph->values(b.sb), state, bias);
  }

  // --- Receiver clock (tight coupling) ----------------------------------------------
  // The clock block of a new state: `value`, or the clock of `from`
  // carried forward by its drift.
  Status add_clock_block(graph::StateId st, const double* value) {
    auto b = graph->add_block(st, graph::BlockKind::kVector,
                              std::span<const double>(value, kTcClockBlockSize));
    if (!b)
      return make_error(Errc::kOverflow, "TC: graph blocks exhausted (clock)");
    return Status::success();
  }
  void carried_clock(graph::StateId from, BoardTime t, double* out) const noexcept {
    const double* c = graph->values(blocks_of(from).clk);
    const double dt = (t - graph->state_time(from).value()).to_seconds();
    for (int k = 0; k < kTcClockGroups; ++k)
      out[k] = c[k] + c[kTcClockGroups] * dt;
    out[kTcClockGroups] = c[kTcClockGroups];
  }
  Result<graph::ResidualId> add_clock_factor(graph::StateId from, graph::StateId to) {
    ClockFactor* f = clock_pool.acquire();
    if (f == nullptr)
      return make_error(Errc::kOverflow, "TC: clock factors exhausted");
    const double dt =
        (graph->state_time(to).value() - graph->state_time(from).value()).to_seconds();
    Status s =
        f->set(std::max(dt, 1e-6), config.clock_bias_noise_m2_s, config.clock_drift_noise_m2_s3);
    if (!s.ok()) {
      clock_pool.release(f);
      return s.error();
    }
    const graph::BlockId ids[2] = {blocks_of(from).clk, blocks_of(to).clk};
    auto r = graph->add_residual(f, nullptr, ids, &clock_pool);
    if (!r)
      return r.error();
    return *r;
  }

  // One pseudorange and one range-rate factor per satellite of the epoch
  // at state `at`, screened against the state's current (predicted) value.
  Status add_raw_factors(graph::StateId at, const RawGnss& raw, const Eigen::Vector3d& gyro) {
    const Blocks b = blocks_of(at);
    NavState st;
    ImuBias bias;
    read_state(at, &st, &bias);
    Eigen::Vector3d ra, va;
    antenna_motion(st, bias, gyro, config.lever_arm_body_m, &ra, &va);
    double* clk = graph->values(b.clk);
    // The clock's share of the residuals; a group far off re-starts.
    const ClockGuess g = guess_clock(raw, ra, va);
    bool jumped = false;
    for (int k = 0; k < kTcClockBlockSize; ++k) {
      if (!g.have[static_cast<std::size_t>(k)])
        continue;
      const double off = g.value[static_cast<std::size_t>(k)] - clk[k];
      if (k < kTcClockGroups && std::abs(off) > config.clock_jump_m) {
        clk[k] = g.value[static_cast<std::size_t>(k)];
        jumped = true;
      }
    }
    if (jumped) {
      ++counters.clock_jumps;
      if (slot(at).clock_in.valid()) {
        (void)graph->remove_residual(slot(at).clock_in);
        slot(at).clock_in = {};
      }
    }
    int added = 0;
    for (int i = 0; i < raw.count; ++i) {
      const RawSatellite& m = raw.sats[static_cast<std::size_t>(i)];
      if (m.clock < 0 || m.clock >= kTcClockGroups)
        continue;
      const double sigma = std::max(m.pseudorange_sigma_m, config.pseudorange_sigma_floor_m);
      const double e = pseudorange_residual(m, ra) - g.value[static_cast<std::size_t>(m.clock)];
      if (std::abs(e) > std::max(config.pseudorange_screen_min_m, config.screen_sigmas * sigma)) {
        ++counters.pseudoranges_screened;
        continue;
      }
      PseudorangeFactor* f = pseudorange_pool.acquire();
      if (f == nullptr)
        return make_error(Errc::kOverflow, "TC: pseudorange factors exhausted");
      if (!f->set(m.sat_position_m, m.pseudorange_m, sigma, m.clock, config.lever_arm_body_m)
               .ok()) {
        pseudorange_pool.release(f);
        continue;
      }
      const graph::BlockId ids[3] = {b.p, b.q, b.clk};
      auto r = graph->add_residual(f, raw_loss(), ids, &pseudorange_pool);
      if (!r)
        return r.error();
      ++counters.pseudoranges;
      ++added;
    }
    for (int i = 0; config.use_velocity && i < raw.count; ++i) {
      const RawSatellite& m = raw.sats[static_cast<std::size_t>(i)];
      if (!m.has_range_rate)
        continue;
      const double sigma = std::max(m.range_rate_sigma_m_s, config.range_rate_sigma_floor_m_s);
      const double e = range_rate_residual(m, ra, va) - g.value[kTcClockGroups];
      if (std::abs(e) > std::max(config.range_rate_screen_min_m_s, config.screen_sigmas * sigma)) {
        ++counters.range_rates_screened;
        continue;
      }
      RangeRateFactor* f = range_rate_pool.acquire();
      if (f == nullptr)
        return make_error(Errc::kOverflow, "TC: range-rate factors exhausted");
      if (!f->set(m.sat_position_m, m.sat_velocity_m_s, m.range_rate_m_s, sigma,
                  config.lever_arm_body_m, gyro)
               .ok()) {
        range_rate_pool.release(f);
        continue;
      }
      const graph::BlockId ids[4] = {b.p, b.q, b.sb, b.clk};
      auto r = graph->add_residual(f, raw_loss(), ids, &range_rate_pool);
      if (!r)
        return r.error();
      ++counters.range_rates;
    }
    if (added == 0)
      ++counters.raw_epochs_too_few;
    return Status::success();
  }

  // --- Alignment -----------------------------------------------------------------
  void try_align() {
    if (align_buffer.empty() || !last_fix)
      return;
    const double span = (align_buffer.back().t - align_buffer.front().t).to_seconds();
    if (span < config.static_alignment_s && align_buffer.size() < align_buffer.capacity())
      return;
    const Geodetic geo = ecef_to_geodetic(last_fix->position_ecef_m);
    auto aligned = align_static(align_buffer, geo.lat_rad, std::nullopt, config.alignment);
    if (!aligned) {
      // Moving: slide the window by half.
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
    stage = Stage::kHeadingPending;
  }

  // Carries the heading-pending attitude forward when its interval is long.
  // Carries the heading-pending attitude forward to `cut` (inside the
  // pending interval) when the interval grows long.
  void fold_attitude(BoardTime cut) noexcept {
    const double dt = (cut - pending_start).to_seconds();
    split_preintegration(pending, dt, aligned_bias, &head, &tail);
    attitude = earth_rotation_over(head.duration_s()).transpose() * attitude * head.delta_r();
    pending_start = cut;
    pending.reset(aligned_bias);
    for (const Preintegration::Step& st : tail.steps())
      (void)pending.add(st.dt, st.accel, st.gyro);
  }

  // Where an interval without GNSS is cut: max_imu_interval_s after its
  // start, so that an epoch up to max_gnss_delay_s late still finds its
  // interval open; the end of the interval when the storage is full.
  BoardTime interval_cut(bool storage_full) const noexcept {
    if (storage_full)
      return last_imu.t;
    return pending_start + Duration::from_seconds(config.max_imu_interval_s);
  }
  bool interval_due() const noexcept {
    return pending.duration_s() >= config.max_imu_interval_s + config.max_gnss_delay_s;
  }

  // --- IMU -------------------------------------------------------------------------
  Status add_step(const ImuSample& from, const ImuSample& to) {
    const double dt = (to.t - from.t).to_seconds();
    const Eigen::Vector3d a = 0.5 * (to_vector(from.accel_m_s2) + to_vector(to.accel_m_s2));
    const Eigen::Vector3d w = 0.5 * (to_vector(from.gyro_rad_s) + to_vector(to.gyro_rad_s));
    const int pieces = static_cast<int>(std::ceil(dt / kMaxStep_s - 1e-9));
    if (pieces > 1)
      ++counters.imu_gaps;
    for (int i = 0; i < std::max(pieces, 1); ++i) {
      if (pending.sample_count() >= pending.capacity()) {
        if (stage == Stage::kHeadingPending) {
          fold_attitude(interval_cut(true));
        } else {
          Status s = add_imu_only_state(interval_cut(true));
          if (!s.ok())
            return s;
        }
      }
      const Status s = pending.add(dt / std::max(pieces, 1), a, w);
      if (!s.ok())
        return s;
    }
    return Status::success();
  }

  Status on_imu(const ImuSample& sample) {
    Status valid = check_imu_sample(sample, have_imu ? &last_imu : nullptr, "LC");
    if (!valid.ok()) {
      ++counters.imu_refused;
      return valid;
    }
    ++counters.imu_samples;
    if (stage == Stage::kAligning) {
      if (align_buffer.size() >= align_buffer.capacity())
        align_buffer.erase(align_buffer.begin());
      align_buffer.push_back(sample);
      last_imu = sample;
      have_imu = true;
      try_align();
      return Status::success();
    }
    const ImuSample previous = last_imu;
    last_imu = sample;
    have_imu = true;
    remember(sample);
    Status s = add_step(previous, sample);
    if (!s.ok())
      return s;
    if (stage == Stage::kHeadingPending) {
      if (interval_due() && queued_count == 0)
        fold_attitude(interval_cut(false));
    } else if (interval_due() && queued_count == 0) {
      s = add_imu_only_state(interval_cut(false));
      if (!s.ok())
        return s;
    }
    while (queued_count > 0 && !(queued[0].t > last_imu.t)) {
      const GnssFix fix = queued[0];
      std::move(queued.begin() + 1, queued.begin() + static_cast<std::ptrdiff_t>(queued_count),
                queued.begin());
      --queued_count;
      s = process_fix(fix);
      if (!s.ok())
        return s;
    }
    return Status::success();
  }

  // An epoch ahead of the IMU waits, in time order, until the IMU passes it.
  Status queue_fix(const GnssFix& fix) {
    std::size_t at = queued_count;
    while (at > 0 && queued[at - 1].t > fix.t)
      --at;
    if (at > 0 && queued[at - 1].t == fix.t) {
      ++counters.gnss_too_old;
      return make_error(Errc::kOutOfRange, "LC: GNSS epoch at {:.3f} s repeats one waiting",
                        fix.t.since_epoch().to_seconds());
    }
    if (queued_count == kMaxQueuedFixes) {
      // Full: the oldest of them and the new epoch is given up (counted).
      ++counters.gnss_too_old;
      if (at == 0)
        return make_error(Errc::kOutOfRange,
                          "LC: GNSS epoch at {:.3f} s is older than {} epochs waiting for the IMU",
                          fix.t.since_epoch().to_seconds(), kMaxQueuedFixes);
      const double dropped_s = queued[0].t.since_epoch().to_seconds();
      std::move(queued.begin() + 1, queued.end(), queued.begin());
      --queued_count;
      --at;
      std::move_backward(queued.begin() + static_cast<std::ptrdiff_t>(at),
                         queued.begin() + static_cast<std::ptrdiff_t>(queued_count),
                         queued.begin() + static_cast<std::ptrdiff_t>(queued_count + 1));
      queued[at] = fix;
      ++queued_count;
      ++counters.gnss_ahead_of_imu;
      return make_error(Errc::kOutOfRange,
                        "LC: GNSS epoch at {:.3f} s given up: {} newer ones wait for the IMU",
                        dropped_s, kMaxQueuedFixes);
    }
    std::move_backward(queued.begin() + static_cast<std::ptrdiff_t>(at),
                       queued.begin() + static_cast<std::ptrdiff_t>(queued_count),
                       queued.begin() + static_cast<std::ptrdiff_t>(queued_count + 1));
    queued[at] = fix;
    ++queued_count;
    ++counters.gnss_ahead_of_imu;
    return Status::success();
  }

  // --- GNSS ------------------------------------------------------------------------
  Status on_gnss(const GnssFix& fix) {
    ++counters.gnss_epochs;
    if (!fix.has_position && !(config.tight_coupling && fix.raw.count > 0))
      return make_error(Errc::kInvalidArgument,
                        "LC: GNSS epoch at {:.3f} s has neither a position nor raw measurements",
                        fix.t.since_epoch().to_seconds());
    if (fix.raw.count < 0 || fix.raw.count > kMaxRawSatellites)
      return make_error(Errc::kInvalidArgument, "TC: GNSS epoch at {:.3f} s has {} satellites",
                        fix.t.since_epoch().to_seconds(), fix.raw.count);
    if (!fix.has_position && stage != Stage::kGraph) {
      ++counters.gnss_before_heading;  // no position: of no use before the states exist
      return Status::success();
    }
    if ((fix.has_position && !fix.position_ecef_m.allFinite()) ||
        !fix.position_cov_m2.allFinite() ||
        (fix.has_velocity &&
         (!fix.velocity_ecef_m_s.allFinite() || !fix.velocity_cov_m2_s2.allFinite())))
      return make_error(Errc::kInvalidArgument, "LC: GNSS epoch at {:.3f} s is not finite",
                        fix.t.since_epoch().to_seconds());
    if (stage == Stage::kAligning) {
      last_fix = fix;
      ++counters.gnss_before_heading;
      try_align();
      return Status::success();
    }
    if (stage == Stage::kGraph && !(fix.t > graph->state_time(newest).value()))
      return place_in_window(fix);
    if (stage == Stage::kHeadingPending && fix.t < pending_start) {
      ++counters.gnss_too_old;
      return make_error(Errc::kOutOfRange, "LC: GNSS epoch at {:.3f} s is older than the attitude",
                        fix.t.since_epoch().to_seconds());
    }
    if (fix.t > last_imu.t)
      return queue_fix(fix);
    return process_fix(fix);
  }

  // An epoch at or before the newest state: it joins a state of its time
  // that has no GNSS yet, or a state is inserted for it by splitting the IMU
  // interval it falls in.
  Status place_in_window(const GnssFix& fix) {
    auto refuse = [&](const char* why) {
      ++counters.gnss_too_old;
      return make_error(Errc::kOutOfRange, "LC: GNSS epoch at {:.3f} s {}",
                        fix.t.since_epoch().to_seconds(), why);
    };
    int after = -1;
    for (int i = 0; i < graph->num_states(); ++i) {
      const graph::StateId st = graph->state_at(i);
      const BoardTime ts = graph->state_time(st).value();
      if (ts == fix.t) {
        if (slot(st).has_gnss)
          return refuse("repeats an epoch already used");
        last_fix = fix;
        Status s = add_gnss_factors_at(st, fix, slot(st).gyro);
        if (!s.ok())
          return s;
        if (st.index != newest.index || st.generation != newest.generation) {
          last_position = {};
          last_velocity = {};
        }
        mark_gnss_state(fix.t, st);
        ++counters.gnss_joined;
        solve();
        screen_outliers();
        refresh_pending();
        return Status::success();
      }
      if (ts > fix.t) {
        after = i;
        break;
      }
    }
    if (after <= 0)
      return refuse("is older than the window");
    if (graph->full()) {
      // Room for the new state; the epoch must still fall inside the window.
      Status m = marginalize_oldest();
      if (!m.ok())
        return m;
      --after;
      if (after <= 0)
        return refuse("is older than the window");
    }
    const graph::StateId a = graph->state_at(after - 1);
    const graph::StateId b = graph->state_at(after);
    const BoardTime ta = graph->state_time(a).value();
    Preintegration& interval = intervals[static_cast<std::size_t>(b.index)];
    if (!slot(b).imu_in.valid() || interval.sample_count() == 0)
      return refuse("falls in an interval without IMU steps");
    NavState sa;
    ImuBias ba;
    read_state(a, &sa, &ba);
    const Eigen::Vector3d gyro =
        split_preintegration(interval, (fix.t - ta).to_seconds(), ba, &head, &tail);
    if (head.sample_count() == 0 || tail.sample_count() == 0)
      return refuse("falls at the edge of an IMU interval");
    Status s = graph->remove_residual(slot(b).imu_in);
    if (!s.ok())
      return s;
    auto k = graph->insert_state(fix.t);
    if (!k)
      return k.error();
    const NavState sk = head.predict(sa, ba);
    double p[3], q[4], sb[9];
    pack_state(sk, ba, p, q, sb);
    auto bp = graph->add_block(*k, graph::BlockKind::kVector, std::span<const double>(p, 3));
    auto bq = graph->add_block(*k, graph::BlockKind::kQuaternion, std::span<const double>(q, 4));
    auto bsb = graph->add_block(*k, graph::BlockKind::kVector, std::span<const double>(sb, 9));
    if (!bp || !bq || !bsb)
      return make_error(Errc::kOverflow, "LC: graph blocks exhausted");
    graph::ResidualId clock_ak, clock_kb;
    if (config.tight_coupling) {
      double clk[kTcClockBlockSize];
      carried_clock(a, fix.t, clk);
      GICI_RETURN_IF_ERROR(add_clock_block(*k, clk));
      if (slot(b).clock_in.valid())
        GICI_RETURN_IF_ERROR(graph->remove_residual(slot(b).clock_in));
      auto r1 = add_clock_factor(a, *k);
      auto r2 = add_clock_factor(*k, b);
      if (!r1 || !r2)
        return make_error(Errc::kOverflow, "TC: clock factors exhausted");
      clock_ak = *r1;
      clock_kb = *r2;
    }
    const Blocks blk_a = blocks_of(a), blk_b = blocks_of(b);
    ImuFactor* f_ak = imu_pool.acquire();
    ImuFactor* f_kb = imu_pool.acquire();
    if (f_ak == nullptr || f_kb == nullptr)
      return make_error(Errc::kOverflow, "LC: IMU factors exhausted");
    if (!f_ak->set(head).ok() || !f_kb->set(tail).ok()) {
      imu_pool.release(f_ak);
      imu_pool.release(f_kb);
      return make_error(Errc::kInternal, "LC: split IMU interval not usable");
    }
    const graph::BlockId ids_ak[6] = {blk_a.p, blk_a.q, blk_a.sb, *bp, *bq, *bsb};
    const graph::BlockId ids_kb[6] = {*bp, *bq, *bsb, blk_b.p, blk_b.q, blk_b.sb};
    auto r_ak = graph->add_residual(f_ak, nullptr, ids_ak, &imu_pool);
    auto r_kb = graph->add_residual(f_kb, nullptr, ids_kb, &imu_pool);
    if (!r_ak || !r_kb)
      return make_error(Errc::kOverflow, "LC: residual blocks exhausted");
    slot(*k) = Slot{*r_ak, clock_ak, false, gyro, nullptr};
    copy_steps(head, intervals[static_cast<std::size_t>(k->index)]);
    slot(b).imu_in = *r_kb;
    if (config.tight_coupling)
      slot(b).clock_in = clock_kb;
    copy_steps(tail, interval);
    last_fix = fix;
    s = add_gnss_factors_at(*k, fix, gyro);
    if (!s.ok())
      return s;
    last_position = {};
    last_velocity = {};
    (void)add_motion_constraints(fix.t);
    mark_gnss_state(fix.t, *k);
    ++counters.gnss_inserted;
    solve();
    refresh_pending();
    return Status::success();
  }

  Status process_fix(const GnssFix& fix) {
    last_fix = fix;
    if (stage == Stage::kHeadingPending)
      return try_heading(fix);
    return add_gnss_state(fix);
  }

  Status try_heading(const GnssFix& fix) {
    ++counters.gnss_before_heading;
    if (!fix.has_velocity)
      return Status::success();
    // Attitude at the epoch, turned onto the velocity.
    const double dt = (fix.t - pending_start).to_seconds();
    const Eigen::Vector3d gyro = split_preintegration(pending, dt, aligned_bias, &head, &tail);
    const Eigen::Matrix3d r_eb =
        earth_rotation_over(head.duration_s()).transpose() * attitude * head.delta_r();
    const auto turned =
        heading_from_velocity(r_eb, fix.velocity_ecef_m_s, ecef_to_geodetic(fix.position_ecef_m),
                              config.heading_min_speed_m_s);
    if (!turned)
      return Status::success();
    NavState s0;
    s0.r_eb = *turned;
    s0.p_m = fix.position_ecef_m - s0.r_eb * config.lever_arm_body_m;
    s0.v_m_s = fix.velocity_ecef_m_s;
    const ImuBias b0 = aligned_bias;

    // First state with its priors.
    auto state = graph->append_state(fix.t);
    if (!state)
      return state.error();
    newest = *state;
    double p[3], q[4], sb[9];
    pack_state(s0, b0, p, q, sb);
    auto bp = graph->add_block(newest, graph::BlockKind::kVector, std::span<const double>(p, 3));
    auto bq =
        graph->add_block(newest, graph::BlockKind::kQuaternion, std::span<const double>(q, 4));
    auto bsb = graph->add_block(newest, graph::BlockKind::kVector, std::span<const double>(sb, 9));
    if (!bp || !bq || !bsb)
      return make_error(Errc::kOverflow, "LC: graph blocks exhausted");
    const double att = 0.5 * config.initial_attitude_sigma_rad;  // tangent is half the angle
    const double vs = config.initial_velocity_sigma_m_s;
    const double gs = config.initial_gyro_bias_sigma_rad_s;
    const double as = config.initial_accel_bias_sigma_m_s2;
    Status s = add_prior(*bq, graph::BlockKind::kQuaternion, 4, q,
                         diagonal_sqrt_information({att, att, att}));
    if (!s.ok())
      return s;
    s = add_prior(*bsb, graph::BlockKind::kVector, 9, sb,
                  diagonal_sqrt_information({vs, vs, vs, gs, gs, gs, as, as, as}));
    if (!s.ok())
      return s;
    if (config.tight_coupling) {
      Eigen::Vector3d ra, va;
      antenna_motion(s0, b0, gyro, config.lever_arm_body_m, &ra, &va);
      const ClockGuess g = guess_clock(fix.raw, ra, va);
      double clk[kTcClockBlockSize];
      graph::SqrtInformation w = graph::SqrtInformation::Zero();
      for (int k = 0; k < kTcClockBlockSize; ++k) {
        clk[k] = g.value[static_cast<std::size_t>(k)];
        const bool drift = k == kTcClockGroups;
        const double sigma = g.have[static_cast<std::size_t>(k)] ? (drift ? 10.0 : 100.0) : 1e5;
        w(k, k) = 1.0 / sigma;
      }
      GICI_RETURN_IF_ERROR(add_clock_block(newest, clk));
      s = add_prior(blocks_of(newest).clk, graph::BlockKind::kVector, kTcClockBlockSize, clk, w);
      if (!s.ok())
        return s;
    }
    slot(newest) = Slot{graph::ResidualId{}, graph::ResidualId{}, false, gyro, nullptr};
    s = add_gnss_factors(fix, gyro);
    if (!s.ok())
      return s;
    stage = Stage::kGraph;
    pending_start = fix.t;
    pending.reset(b0);
    for (const Preintegration::Step& st : tail.steps())
      (void)pending.add(st.dt, st.accel, st.gyro);
    intervals[static_cast<std::size_t>(newest.index)].reset(b0);
    gnss_states = 0;
    mark_gnss_state(fix.t, newest);
    solve();
    return Status::success();
  }

  Status add_prior(graph::BlockId block, graph::BlockKind kind, int ambient, const double* z,
                   const graph::SqrtInformation& w) {
    graph::PseudoMeasurementFactor* f = prior_pool.acquire();
    if (f == nullptr)
      return make_error(Errc::kOverflow, "LC: prior factors exhausted");
    Status s =
        f->set(kind, ambient, std::span<const double>(z, static_cast<std::size_t>(ambient)), w);
    if (!s.ok())
      return s;
    const graph::BlockId ids[1] = {block};
    auto r = graph->add_residual(f, nullptr, ids, &prior_pool);
    if (!r)
      return r.error();
    return Status::success();
  }

  graph::ResidualId last_position, last_velocity;

  Status add_gnss_factors(const GnssFix& fix, const Eigen::Vector3d& gyro) {
    return add_gnss_factors_at(newest, fix, gyro);
  }
  // The fix's position and (when enabled and present) velocity factor at
  // state `at`; with_position / with_velocity false leave one out.
  Status add_gnss_factors_at(graph::StateId at, const GnssFix& fix, const Eigen::Vector3d& gyro,
                             bool with_position = true, bool with_velocity = true) {
    const Blocks b = blocks_of(at);
    last_position = {};
    last_velocity = {};
    last_position_factor = nullptr;
    last_velocity_factor = nullptr;
    if (config.tight_coupling && fix.raw.count > 0)
      return add_raw_factors(at, fix.raw, gyro);
    if (with_position) {
      Status s = add_position_factor(at, fix);
      if (!s.ok())
        return s;
    }
    if (!with_velocity || !config.use_velocity || !fix.has_velocity ||
        fix.velocity_for_heading_only)
      return Status::success();
    GnssVelocityFactor* vf = velocity_pool.acquire();
    if (vf == nullptr)
      return make_error(Errc::kOverflow, "LC: velocity factors exhausted");
    Status s = vf->set(fix.velocity_ecef_m_s,
                       floored(fix.velocity_cov_m2_s2, config.velocity_sigma_floor_m_s),
                       config.lever_arm_body_m, gyro);
    if (!s.ok()) {
      velocity_pool.release(vf);
      return s;
    }
    const graph::BlockId vids[2] = {b.q, b.sb};
    auto rv = graph->add_residual(vf, nullptr, vids, &velocity_pool);
    if (!rv)
      return rv.error();
    last_velocity = *rv;
    last_velocity_factor = vf;
    return Status::success();
  }

  Status add_position_factor(graph::StateId at, const GnssFix& fix) {
    const Blocks b = blocks_of(at);
    GnssPositionFactor* pf = position_pool.acquire();
    if (pf == nullptr)
      return make_error(Errc::kOverflow, "LC: position factors exhausted");
    Status s =
        pf->set(fix.position_ecef_m, floored(fix.position_cov_m2, config.position_sigma_floor_m),
                config.lever_arm_body_m);
    if (!s.ok()) {
      position_pool.release(pf);
      return s;
    }
    const graph::BlockId pids[2] = {b.p, b.q};
    auto rp = graph->add_residual(pf, nullptr, pids, &position_pool);
    if (!rp)
      return rp.error();
    last_position = *rp;
    last_position_factor = pf;
    slot(at).position = pf;
    return Status::success();
  }

  // A new state at newest + head.duration, joined to the newest by `head`.
  Status append_from(const Preintegration& interval, BoardTime t) {
    if (graph->full()) {
      Status m = marginalize_oldest();
      if (!m.ok())
        return m;
    }
    NavState si;
    ImuBias bi;
    read_state(newest, &si, &bi);
    const Blocks b_i = blocks_of(newest);
    const NavState sj = interval.predict(si, bi);
    auto state = graph->append_state(t);
    if (!state)
      return state.error();
    double p[3], q[4], sb[9];
    pack_state(sj, bi, p, q, sb);
    auto bp = graph->add_block(*state, graph::BlockKind::kVector, std::span<const double>(p, 3));
    auto bq =
        graph->add_block(*state, graph::BlockKind::kQuaternion, std::span<const double>(q, 4));
    auto bsb = graph->add_block(*state, graph::BlockKind::kVector, std::span<const double>(sb, 9));
    if (!bp || !bq || !bsb)
      return make_error(Errc::kOverflow, "LC: graph blocks exhausted");
    graph::ResidualId clock_in;
    if (config.tight_coupling) {
      double clk[kTcClockBlockSize];
      carried_clock(newest, t, clk);
      GICI_RETURN_IF_ERROR(add_clock_block(*state, clk));
      auto rc = add_clock_factor(newest, *state);
      if (!rc)
        return rc.error();
      clock_in = *rc;
    }
    ImuFactor* f = imu_pool.acquire();
    if (f == nullptr)
      return make_error(Errc::kOverflow, "LC: IMU factors exhausted");
    Status s = f->set(interval);
    if (!s.ok()) {
      imu_pool.release(f);
      return s;
    }
    const graph::BlockId ids[6] = {b_i.p, b_i.q, b_i.sb, *bp, *bq, *bsb};
    auto r = graph->add_residual(f, nullptr, ids, &imu_pool);
    if (!r)
      return r.error();
    newest = *state;
    slot(newest) = Slot{
        *r, clock_in, false,
        interval.steps().empty() ? Eigen::Vector3d::Zero() : interval.steps().back().gyro, nullptr};
    copy_steps(interval, intervals[static_cast<std::size_t>(newest.index)]);
    return Status::success();
  }

  Status add_imu_only_state(BoardTime cut) {
    const double dt = (cut - pending_start).to_seconds();
    const ImuBias bias = pending.linearisation_bias();
    (void)split_preintegration(pending, dt, bias, &head, &tail);
    if (head.sample_count() == 0)
      return Status::success();
    Status s = append_from(head, cut);
    if (!s.ok())
      return s;
    ++counters.imu_only_states;
    if (add_motion_constraints(cut))
      solve();
    pending_start = cut;
    NavState sn;
    ImuBias bn;
    read_state(newest, &sn, &bn);
    pending.reset(bn);
    for (const Preintegration::Step& st : tail.steps())
      (void)pending.add(st.dt, st.accel, st.gyro);
    return Status::success();
  }

  Status add_gnss_state(const GnssFix& fix) {
    const double dt = (fix.t - pending_start).to_seconds();
    const ImuBias bias = pending.linearisation_bias();
    const Eigen::Vector3d gyro = split_preintegration(pending, dt, bias, &head, &tail);
    if (head.sample_count() == 0)
      return make_error(Errc::kOutOfRange, "LC: GNSS epoch at {:.3f} s has no IMU interval",
                        fix.t.since_epoch().to_seconds());
    Status s = append_from(head, fix.t);
    if (!s.ok())
      return s;
    NavState sn;
    ImuBias bn;
    read_state(newest, &sn, &bn);  // the INS prediction at the fix
    if (gate_fix(fix, sn, bn, gyro) == Verdict::kHold) {
      const bool velocity = velocity_within_gate(fix, sn, bn, gyro);
      if (!velocity && fix.has_velocity)
        ++counters.jump_velocity_held;
      s = add_gnss_factors_at(newest, fix, gyro, false, velocity);
      if (!s.ok())
        return s;
      (void)add_motion_constraints(fix.t);
    } else {
      s = add_gnss_factors(fix, gyro);
      if (!s.ok())
        return s;
      (void)add_motion_constraints(fix.t);
      mark_gnss_state(fix.t, newest);
    }
    solve();
    screen_outliers();
    read_state(newest, &sn, &bn);
    pending_start = fix.t;
    pending.reset(bn);
    for (const Preintegration::Step& st : tail.steps())
      (void)pending.add(st.dt, st.accel, st.gyro);
    return Status::success();
  }

  void mark_gnss_state(BoardTime t, graph::StateId at) noexcept {
    ++counters.gnss_used;
    ++gnss_states;
    if (!have_gnss_state || t > newest_gnss_t)
      newest_gnss_t = t;
    have_gnss_state = true;
    slot(at).has_gnss = true;
  }

  // The interval since the newest state, integrated again at its new bias.
  void refresh_pending() noexcept {
    NavState sn;
    ImuBias bn;
    read_state(newest, &sn, &bn);
    split_preintegration(pending, 0.0, bn, nullptr, &tail);
    pending.reset(bn);
    for (const Preintegration::Step& st : tail.steps())
      (void)pending.add(st.dt, st.accel, st.gyro);
  }

  // The augment is told first (its failure is counted and logged, and the
  // marginalisation goes on).
  StateAugment* augment = nullptr;
  Status marginalize_oldest() {
    if (augment != nullptr) {
      Status a = augment->before_marginalize(graph->state_at(0));
      if (!a.ok()) {
        ++counters.augment_errors;
        GICI_LOG_WARN("LC: state augment before marginalisation: {}", a.error().message());
      }
    }
    return graph->marginalize_oldest();
  }

  Result<graph::StateId> add_state_at(BoardTime t) {
    if (stage != Stage::kGraph)
      return make_error(Errc::kOutOfRange, "LC: state at {:.3f} s asked before the heading is set",
                        t.since_epoch().to_seconds());
    if (!(t > pending_start) || !(t <= last_imu.t))
      return make_error(Errc::kOutOfRange,
                        "LC: state at {:.3f} s outside (newest state {:.3f} s, newest IMU "
                        "sample {:.3f} s]",
                        t.since_epoch().to_seconds(), pending_start.since_epoch().to_seconds(),
                        last_imu.t.since_epoch().to_seconds());
    const ImuBias bias = pending.linearisation_bias();
    (void)split_preintegration(pending, (t - pending_start).to_seconds(), bias, &head, &tail);
    if (head.sample_count() == 0)
      return make_error(Errc::kOutOfRange, "LC: state at {:.3f} s has no IMU interval",
                        t.since_epoch().to_seconds());
    GICI_RETURN_IF_ERROR(append_from(head, t));
    // The augment's factors read the attitude block as a unit quaternion
    // (block_math quaternion_to_rotation); the prediction's may not be.
    Eigen::Map<Eigen::Vector4d> q(graph->values(blocks_of(newest).q));
    q.normalize();
    ++counters.augment_states;
    (void)add_motion_constraints(t);
    pending_start = t;
    NavState sn;
    ImuBias bn;
    read_state(newest, &sn, &bn);
    pending.reset(bn);
    for (const Preintegration::Step& st : tail.steps())
      (void)pending.add(st.dt, st.accel, st.gyro);
    return newest;
  }

  void solve() {
    const graph::SolveReport report = graph->solve();
    ++counters.solves;
    if (report.stop == graph::SolveStop::kFailed)
      ++counters.solve_failures;
  }

  void screen_outliers() {
    const Blocks b = blocks_of(newest);
    bool removed = false;
    if (last_position.valid()) {
      const double* params[2] = {graph->values(b.p), graph->values(b.q)};
      double r[3];
      last_position_factor_eval(params, r);
      const double norm = Eigen::Map<const Eigen::Vector3d>(r).norm();
      if (config.position_outlier_chi > 0.0 && norm > config.position_outlier_chi) {
        (void)graph->remove_residual(last_position);
        last_position = {};
        slot(newest).position = nullptr;
        ++counters.position_outliers;
        removed = true;
      }
    }
    if (last_velocity.valid()) {
      const double* params[2] = {graph->values(b.q), graph->values(b.sb)};
      double r[3];
      last_velocity_factor_eval(params, r);
      const double norm = Eigen::Map<const Eigen::Vector3d>(r).norm();
      if (config.velocity_outlier_chi > 0.0 && norm > config.velocity_outlier_chi) {
        (void)graph->remove_residual(last_velocity);
        last_velocity = {};
        ++counters.velocity_outliers;
        removed = true;
      }
    }
    if (removed)
      solve();
  }

  // --- Innovation gate and re-anchoring ---------------------------------------------
  enum class Verdict : std::uint8_t { kUse, kHold };
  struct HeldFix {
    Eigen::Vector3d innovation_m = Eigen::Vector3d::Zero();
    Eigen::Matrix3d cov_m2 = Eigen::Matrix3d::Identity();
  };
  std::array<HeldFix, kMaxJumpRun> held{};  // ring: the newest jump_reset_epochs held fixes
  std::size_t held_next = 0;
  std::uint64_t held_run = 0;                   // held fixes in a row
  std::uint64_t beyond_run = 0;                 // fixes beyond the gate in a row
  BoardTime held_since;                         // the first fix of the held run
  std::vector<graph::BlockId> position_blocks;  // re-anchoring scratch (reserved)
  log::RateLimitedLog gate_log{10'000'000'000};

  static double whitened_norm(const Eigen::Vector3d& v, const Eigen::Matrix3d& cov) noexcept {
    return std::sqrt(std::max(0.0, v.dot(cov.ldlt().solve(v))));
  }

  // The fix's position against the INS prediction `predicted` at its time
  // (counted); with jump_handling, kHold when it is to be held out. A run of
  // held fixes ends here, rejected or re-anchored.
  Verdict gate_fix(const GnssFix& fix, const NavState& predicted, const ImuBias& bias,
                   const Eigen::Vector3d& gyro) {
    if (!fix.has_position || (config.tight_coupling && fix.raw.count > 0))
      return Verdict::kUse;
    Eigen::Vector3d ra, va;
    antenna_motion(predicted, bias, gyro, config.lever_arm_body_m, &ra, &va);
    const Eigen::Matrix3d cov = floored(fix.position_cov_m2, config.position_sigma_floor_m);
    const Eigen::Vector3d v = fix.position_ecef_m - ra;
    const double chi = whitened_norm(v, cov);
    ++counters.fixes_gated;
    counters.innovation_max_m = std::max(counters.innovation_max_m, v.norm());
    if (!(chi > config.jump_gate_sigmas)) {
      beyond_run = 0;
      if (held_run > 0) {
        counters.jump_rejected += held_run;
        GICI_LOG_RATE_LIMITED(gate_log, fix.t.ns(), log::Level::kWarn,
                              "LC: {} GNSS fixes from {:.3f} s beyond {:.1f} sigma of the INS "
                              "rejected as outliers (the fix at {:.3f} s agrees again)",
                              held_run, held_since.since_epoch().to_seconds(),
                              config.jump_gate_sigmas, fix.t.since_epoch().to_seconds());
        held_run = 0;
      }
      return Verdict::kUse;
    }
    ++counters.fixes_beyond_gate;
    ++beyond_run;
    counters.beyond_gate_run_max = std::max(counters.beyond_gate_run_max, beyond_run);
    if (!config.jump_handling)
      return Verdict::kUse;
    ++counters.jump_held;
    if (held_run == 0)
      held_since = fix.t;
    ++held_run;
    const auto n = static_cast<std::size_t>(config.jump_reset_epochs);
    held[held_next] = HeldFix{v, cov};
    held_next = (held_next + 1) % n;
    Eigen::Vector3d delta;
    if (held_run < n || !held_agree(&delta))
      return Verdict::kHold;
    reanchor(delta, fix.t);
    return Verdict::kUse;  // the fix completing the run, now consistent
  }

  // The newest jump_reset_epochs held fixes agree: each innovation within
  // the gate (its own covariance) of their mean, which is *mean.
  bool held_agree(Eigen::Vector3d* mean) const noexcept {
    const auto n = static_cast<std::size_t>(config.jump_reset_epochs);
    Eigen::Vector3d m = Eigen::Vector3d::Zero();
    for (std::size_t i = 0; i < n; ++i)
      m += held[i].innovation_m;
    m /= static_cast<double>(n);
    for (std::size_t i = 0; i < n; ++i) {
      if (whitened_norm(held[i].innovation_m - m, held[i].cov_m2) > config.jump_gate_sigmas)
        return false;
    }
    *mean = m;
    return true;
  }

  // Moves the window by delta onto the displaced antenna (see the header).
  // The IMU factors are translation-invariant: pre-integration is relative,
  // and the gravitation they evaluate at the states' positions changes by
  // about 2 g d / R = 3e-6 m/s^2 per metre moved (6e-5 m/s^2 for 20 m: 8 um
  // of position over a 0.5 s interval), far below the accelerometer's noise.
  void reanchor(const Eigen::Vector3d& delta, BoardTime t) {
    position_blocks.clear();  // within its reserved capacity
    for (int i = 0; i < graph->num_states(); ++i)
      position_blocks.push_back(blocks_of(graph->state_at(i)).p);
    const Status s = graph->translate_blocks(position_blocks, delta);
    if (!s.ok()) {
      GICI_LOG_WARN("LC: re-anchoring at {:.3f} s failed: {}", t.since_epoch().to_seconds(),
                    s.error().message());
      return;
    }
    for (int i = 0; i < graph->num_states(); ++i) {
      Slot& sl = slot(graph->state_at(i));
      if (sl.position != nullptr)
        sl.position->translate(delta);
    }
    ++counters.jump_reanchors;
    GICI_LOG_WARN(
        "LC: re-anchored at {:.3f} s: {} GNSS fixes in a row from {:.3f} s agreed "
        "{:.2f} m from the INS; window moved by that",
        t.since_epoch().to_seconds(), held_run, held_since.since_epoch().to_seconds(),
        delta.norm());
    held_run = 0;
    beyond_run = 0;
  }

  // A held fix's velocity against the predicted antenna velocity, whitened
  // by its (floored) covariance, within the gate.
  bool velocity_within_gate(const GnssFix& fix, const NavState& predicted, const ImuBias& bias,
                            const Eigen::Vector3d& gyro) const noexcept {
    if (!fix.has_velocity)
      return false;
    Eigen::Vector3d ra, va;
    antenna_motion(predicted, bias, gyro, config.lever_arm_body_m, &ra, &va);
    const Eigen::Matrix3d cov = floored(fix.velocity_cov_m2_s2, config.velocity_sigma_floor_m_s);
    return !(whitened_norm(fix.velocity_ecef_m_s - va, cov) > config.jump_gate_sigmas);
  }

  const GnssPositionFactor* last_position_factor = nullptr;
  const GnssVelocityFactor* last_velocity_factor = nullptr;
  void last_position_factor_eval(const double** params, double* r) const {
    if (last_position_factor != nullptr)
      last_position_factor->Evaluate(params, r, nullptr);
  }
  void last_velocity_factor_eval(const double** params, double* r) const {
    if (last_velocity_factor != nullptr)
      last_velocity_factor->Evaluate(params, r, nullptr);
  }

  // --- Output ---------------------------------------------------------------------------
  LcStatus status() const noexcept {
    switch (stage) {
      case Stage::kAligning:
        return LcStatus::kAligning;
      case Stage::kHeadingPending:
        return LcStatus::kHeadingPending;
      case Stage::kGraph:
        break;
    }
    if (have_imu && (last_imu.t - newest_gnss_t).to_seconds() > config.gnss_timeout_s)
      return LcStatus::kDeadReckoning;
    return gnss_states >= static_cast<std::uint64_t>(config.window_size) ? LcStatus::kNavigating
                                                                         : LcStatus::kConverging;
  }

  bool state_at(BoardTime t, LcOutput* out) const noexcept {
    if (stage != Stage::kGraph)
      return false;
    const BoardTime t0 = graph->state_time(newest).value();
    if (t < t0 || t > last_imu.t)
      return false;
    NavState s;
    ImuBias b;
    read_state(newest, &s, &b);
    const double dt = (t - t0).to_seconds();
    if (dt > kSplitTolerance_s) {
      split_preintegration(pending, dt, pending.linearisation_bias(), &scratch, nullptr);
      s = scratch.predict(s, b);
    }
    out->t = t;
    out->state = s;
    out->bias = b;
    out->antenna_position_ecef_m = s.p_m + s.r_eb * config.lever_arm_body_m;
    out->since_gnss_s = (t - newest_gnss_t).to_seconds();
    out->status = status();
    if (out->since_gnss_s > config.gnss_timeout_s)
      out->status = LcStatus::kDeadReckoning;
    return true;
  }

  bool window_state_at(BoardTime t, LcOutput* out) const noexcept {
    if (stage != Stage::kGraph)
      return false;
    for (int i = 0; i < graph->num_states(); ++i) {
      const graph::StateId st = graph->state_at(i);
      if (graph->state_time(st).value() != t)
        continue;
      NavState s;
      ImuBias b;
      read_state(st, &s, &b);
      out->t = t;
      out->state = s;
      out->bias = b;
      out->antenna_position_ecef_m = s.p_m + s.r_eb * config.lever_arm_body_m;
      out->since_gnss_s = slots[static_cast<std::size_t>(st.index)].has_gnss
                              ? 0.0
                              : std::max(0.0, (t - newest_gnss_t).to_seconds());
      out->status = status();
      return true;
    }
    return false;
  }
};

LcEstimator::LcEstimator(const LcConfig& config)
    : config_(config), impl_(std::make_unique<Impl>(config)) {}
LcEstimator::~LcEstimator() = default;

Result<std::unique_ptr<LcEstimator>> LcEstimator::create(const LcConfig& config) {
  if (config.window_size < 2)
    return make_error(Errc::kInvalidArgument, "LC: window_size {} (at least 2)",
                      config.window_size);
  if (!(config.max_imu_interval_s > 0.0) || config.max_imu_interval_s > 10.0)
    return make_error(Errc::kInvalidArgument, "LC: max_imu_interval_s {} (in (0, 10])",
                      config.max_imu_interval_s);
  if (!(config.static_alignment_s > 0.0) || !(config.heading_min_speed_m_s > 0.0))
    return make_error(Errc::kInvalidArgument,
                      "LC: static_alignment_s and heading_min_speed_m_s must be positive");
  if (!(config.jump_gate_sigmas > 0.0) || !std::isfinite(config.jump_gate_sigmas))
    return make_error(Errc::kInvalidArgument, "LC: jump_gate_sigmas {} (positive, finite)",
                      config.jump_gate_sigmas);
  if (config.jump_reset_epochs < 2 || config.jump_reset_epochs > kMaxJumpRun)
    return make_error(Errc::kInvalidArgument, "LC: jump_reset_epochs {} (in [2, {}])",
                      config.jump_reset_epochs, kMaxJumpRun);
  if (config.preintegration.max_samples < 10)
    return make_error(Errc::kInvalidArgument, "LC: preintegration.max_samples {} (at least 10)",
                      config.preintegration.max_samples);
  std::unique_ptr<LcEstimator> e(new LcEstimator(config));
  Status s = e->impl_->init_graph();
  if (!s.ok())
    return s.error();
  return e;
}

Status LcEstimator::add_imu(const ImuSample& sample) {
  return impl_->on_imu(sample);
}
Status LcEstimator::add_gnss(const GnssFix& fix) {
  return impl_->on_gnss(fix);
}
LcStatus LcEstimator::status() const noexcept {
  return impl_->status();
}
bool LcEstimator::state_at(BoardTime t, LcOutput* out) const noexcept {
  return impl_->state_at(t, out);
}
bool LcEstimator::window_state_at(BoardTime t, LcOutput* out) const noexcept {
  return impl_->window_state_at(t, out);
}
bool LcEstimator::latest(LcOutput* out) const noexcept {
  return impl_->have_imu && impl_->state_at(impl_->last_imu.t, out);
}
void LcEstimator::set_augment(StateAugment* augment) noexcept {
  impl_->augment = augment;
  if (augment != nullptr)
    augment->attach(*impl_->graph);
}
Result<graph::StateId> LcEstimator::add_state_at(BoardTime t) {
  return impl_->add_state_at(t);
}

Result<AugmentState> LcEstimator::state_for(BoardTime t) {
  auto state = impl_->add_state_at(t);
  if (!state)
    return state.error();
  const std::span<const graph::BlockId> blocks = impl_->graph->state_blocks(*state);
  return AugmentState{*state, blocks[0], blocks[1], t};
}

bool LcEstimator::has_attitude() const noexcept {
  const LcStatus s = status();
  return s != LcStatus::kAligning && s != LcStatus::kHeadingPending;
}

bool LcEstimator::navigating() const noexcept {
  return status() == LcStatus::kNavigating;
}
void LcEstimator::solve() {
  if (impl_->stage != Impl::Stage::kGraph)
    return;
  impl_->solve();
  impl_->refresh_pending();
}
const LcCounters& LcEstimator::counters() const noexcept {
  return impl_->counters;
}
const graph::Graph& LcEstimator::graph() const noexcept {
  return *impl_->graph;
}

bool LcEstimator::snapshot(LcSnapshot* out) const noexcept {
  const Impl& m = *impl_;
  if (m.stage != Impl::Stage::kGraph)
    return false;
  NavState s;
  ImuBias b;
  m.read_state(m.newest, &s, &b);
  const ImuBias& ib = m.pending.linearisation_bias();
  out->t_ns = m.graph->state_time(m.newest).value().ns();
  out->newest_gnss_t_ns = m.newest_gnss_t.ns();
  out->status = m.gnss_states >= static_cast<std::uint64_t>(m.config.window_size)
                    ? LcStatus::kNavigating
                    : LcStatus::kConverging;
  out->gnss_timeout_s = m.config.gnss_timeout_s;
  for (int i = 0; i < 3; ++i) {
    const auto k = static_cast<std::size_t>(i);
    out->p_m[k] = s.p_m(i);
    out->v_m_s[k] = s.v_m_s(i);
    out->gyro_bias_rad_s[k] = b.gyro_rad_s(i);
    out->accel_bias_m_s2[k] = b.accel_m_s2(i);
    out->interval_gyro_bias_rad_s[k] = ib.gyro_rad_s(i);
    out->interval_accel_bias_m_s2[k] = ib.accel_m_s2(i);
    out->lever_arm_body_m[k] = m.config.lever_arm_body_m(i);
    for (int j = 0; j < 3; ++j)
      out->r_eb[k * 3 + static_cast<std::size_t>(j)] = s.r_eb(i, j);
  }
  return true;
}

}  // namespace gici::ins
