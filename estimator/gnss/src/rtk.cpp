#include "gici/estimator/gnss/rtk.hpp"

#include <ceres/covariance.h>
#include <ceres/sized_cost_function.h>

#include <Eigen/Cholesky>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <vector>

#include "gici/core/constants.hpp"
#include "gici/core/geodesy.hpp"
#include "gici/estimator/gnss/atmosphere.hpp"
#include "gici/estimator/gnss/cycle_slip.hpp"
#include "gici/estimator/gnss/double_difference.hpp"
#include "rtk_ambiguity.hpp"

namespace gici::gnss {
namespace {

using graph::BlockId;
using graph::BlockKind;
using graph::ResidualId;
using graph::SqrtInformation;
using graph::StateId;
using Clock = std::chrono::steady_clock;

constexpr int kMaxGroups = kNumSystems * kRtkMaxFrequencies;
constexpr int kMaxMeas = static_cast<int>(kMaxSatsPerEpoch) * kRtkMaxFrequencies;
constexpr int kMaxSats = 48;  // satellites in the graph's pools
// Static mode: velocity held at zero and the process noise scaled down, by
// amounts that keep the information within ~1e10 of the weakest prior (the
// covariance's QR needs a reciprocal condition number above 1e-14).
constexpr double kStaticVelocitySigma = 0.01;  // m/s
constexpr double kStaticPsdScale = 1e-4;

double seconds_since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

}  // namespace

int rtk_band(GnssSystem system, int slot) noexcept {
  switch (system) {
    case GnssSystem::kGps:
    case GnssSystem::kQzss:
      return slot == 0 ? 1 : slot == 1 ? 2 : 5;
    case GnssSystem::kGalileo:
      return slot == 0 ? 1 : slot == 1 ? 7 : 5;
    case GnssSystem::kBeidou:
      return slot == 0 ? 2 : slot == 1 ? 7 : 6;
    default:
      return 0;
  }
}

namespace {

int band_of(GnssSystem system, int slot) noexcept {
  return rtk_band(system, slot);
}

Eigen::Vector3d pco_ecef(const RtkConfig::PcoTable& table, GnssSystem system, int slot,
                         const Geodetic& at) noexcept {
  const auto& d = table[static_cast<std::size_t>(system)][static_cast<std::size_t>(slot)];
  return rotation_ecef_to_enu(at).transpose() * Eigen::Vector3d(d[0], d[1], d[2]);
}

bool usable(const SignalObs& s, bool need_phase) noexcept {
  if (!s.has(SignalObs::kHasCode) || s.pseudorange_m <= 1e6 || s.pseudorange_m >= 1e8)
    return false;
  return !need_phase || (s.has(SignalObs::kHasPhase) && s.carrier_cycles != 0.0);
}

// The rover and base signals of one band: the same attribute when both have
// it, else the first usable one of each (phases of one band are aligned in
// RINEX 3, so the attribute may differ).
bool pick_pair(const SatObs& rover, const SatObs& base, int band, bool need_phase,
               const SignalObs*& r, const SignalObs*& b) noexcept {
  r = nullptr;
  b = nullptr;
  for (const SignalObs& s : rover.view()) {
    if (s.code.band != band || !usable(s, need_phase))
      continue;
    const SignalObs* same = base.find(s.code);
    if (same != nullptr && usable(*same, need_phase)) {
      r = &s;
      b = same;
      return true;
    }
    if (r == nullptr)
      r = &s;
  }
  if (r == nullptr)
    return false;
  for (const SignalObs& s : base.view()) {
    if (s.code.band == band && usable(s, need_phase)) {
      b = &s;
      return true;
    }
  }
  return false;
}

struct Meas {
  SatId sat;
  int slot = 0;
  int group = 0;
  double elevation = 0.0;
  double wavelength = 0.0;
  DdSatellite code;
  DdSatellite phase;
  bool lli = false;
  std::uint8_t slip = 0;  // CycleSlipDetector bits of the rover or the base signal
  // Rover Doppler of this signal (zero-difference factor; first slot only).
  bool has_doppler = false;
  double range_rate_m_s = 0.0;  // -lambda D
  Eigen::Vector3d sat_velocity = Eigen::Vector3d::Zero();
  double sat_drift_m_s = 0.0;
  bool excluded = false;
};

struct Ambiguity {
  BlockId block;
  GpsTime last_seen;
  bool alive = false;
  bool held = false;  // a hold constraint ties it to hold_to
  BlockId hold_to;
  // Lane holds (three frequencies; [0] extra-wide, [1] wide) kept on the
  // ambiguity of the lane's first term, with the four blocks they tie.
  std::array<bool, 2> lane_held{};
  std::array<std::array<BlockId, 4>, 2> lane_blocks{};
};

// A fixed lane fed back: r = (sum_t c_t a_t - N) / sigma over four SD
// ambiguity blocks (cycles of the lane).
class LaneHoldFactor final : public ceres::SizedCostFunction<1, 1, 1, 1, 1> {
 public:
  void set(const std::array<double, 4>& coef, double value, double sigma_cycles) noexcept {
    coef_ = coef;
    value_ = value;
    weight_ = 1.0 / sigma_cycles;
  }
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    double sum = -value_;
    for (std::size_t t = 0; t < 4; ++t)
      sum += coef_[t] * parameters[t][0];
    residuals[0] = weight_ * sum;
    if (jacobians != nullptr) {
      for (std::size_t t = 0; t < 4; ++t) {
        if (jacobians[t] != nullptr)
          jacobians[t][0] = weight_ * coef_[t];
      }
    }
    return true;
  }

 private:
  std::array<double, 4> coef_{};
  double value_ = 0.0;
  double weight_ = 1.0;
};

bool same_block(const BlockId& a, const BlockId& b) noexcept {
  return a.index == b.index && a.generation == b.generation;
}

struct GroupRecord {
  int group = 0;
  int count = 0;
  std::array<int, kMaxDdGroupSize> meas{};  // [0] reference
  ResidualId code;
  ResidualId phase;
  DdCodeFactor* code_factor = nullptr;
  DdPhaseFactor* phase_factor = nullptr;
};

struct EpochState {
  StateId state;
  BlockId p, v, drift;
  GpsTime time;
};

}  // namespace

struct RtkSolver::Impl {
  explicit Impl(const RtkConfig& c)
      : code_pool(64 * (c.window_size + 2)),
        phase_pool(64 * (c.window_size + 2)),
        doppler_pool(kMaxSats * (c.window_size + 2)),
        cv_pool(2 * (c.window_size + 2)),
        between_pool(4 * (c.window_size + 2) + kMaxSats * kRtkMaxFrequencies),
        prior_pool(2 * kMaxSats * kRtkMaxFrequencies + 8 * (c.window_size + 2)),
        lane_hold_pool(2 * kMaxSats) {
    meas.resize(kMaxMeas);
    ambiguities.resize(static_cast<std::size_t>(kMaxSatellites * kRtkMaxFrequencies));
    newest_residuals.reserve(256);
    groups.resize(kMaxGroups);
    scratch.reserve(kMaxDdGroupSize);
    epochs.reserve(static_cast<std::size_t>(c.window_size + 1));
  }

  std::unique_ptr<graph::Graph> graph;
  const SatelliteStateSource* states = nullptr;
  graph::FactorPool<DdCodeFactor> code_pool;
  graph::FactorPool<DdPhaseFactor> phase_pool;
  graph::FactorPool<DopplerFactor> doppler_pool;
  graph::FactorPool<ConstantVelocityFactor> cv_pool;
  graph::FactorPool<graph::BetweenFactor> between_pool;
  graph::FactorPool<graph::PseudoMeasurementFactor> prior_pool;
  graph::FactorPool<LaneHoldFactor> lane_hold_pool;

  std::vector<Meas> meas;
  int num_meas = 0;
  std::vector<Ambiguity> ambiguities;
  std::vector<ResidualId> newest_residuals;
  std::vector<GroupRecord> groups;
  int num_groups = 0;
  std::vector<DdSatellite> scratch;
  std::vector<EpochState> epochs;  // oldest first, mirrors the graph's window
  GpsTime previous_time;
  bool have_previous = false;
  RtkAmbiguityStage ar;
  CycleSlipDetector rover_slips;
  CycleSlipDetector base_slips;
  SlipFlags rover_flags;
  SlipFlags base_flags;
  bool have_base_time = false;
  GpsTime base_time;
  RtkMotion* motion = nullptr;

  Ambiguity& ambiguity(const Meas& m) {
    return ambiguities[static_cast<std::size_t>(sat_index(m.sat) * kRtkMaxFrequencies + m.slot)];
  }
};

RtkSolver::RtkSolver(const RtkConfig& config, const SatelliteStateSource& states, RtkMotion* motion)
    : config_(config), impl_(std::make_unique<Impl>(config)) {
  impl_->states = &states;
  impl_->motion = motion;
}

RtkSolver::~RtkSolver() {
  if (impl_ != nullptr && impl_->motion != nullptr)
    impl_->motion->bind(nullptr);  // the graph goes with the solver
}

const graph::Graph& RtkSolver::graph() const noexcept {
  return *impl_->graph;
}

Result<std::unique_ptr<RtkSolver>> RtkSolver::create(const RtkConfig& config,
                                                     const SatelliteStateSource& states,
                                                     RtkMotion* motion) {
  if (config.window_size < 2 || config.window_size > 64)
    return make_error(Errc::kInvalidArgument, "rtk: window_size {} (2..64)", config.window_size);
  if (config.frequencies < 1 || config.frequencies > kRtkMaxFrequencies)
    return make_error(Errc::kInvalidArgument, "rtk: frequencies {} (1..{})", config.frequencies,
                      kRtkMaxFrequencies);
  auto solver = std::unique_ptr<RtkSolver>(new RtkSolver(config, states, motion));
  const int motion_blocks = motion != nullptr ? motion->blocks_per_state() : 0;
  const int motion_residuals = motion != nullptr ? motion->residuals_per_state() : 0;
  const int hosted_blocks = motion != nullptr ? motion->extra_blocks() : 0;
  const int hosted_residuals = motion != nullptr ? motion->extra_residuals() : 0;
  if (hosted_blocks < 0 || hosted_residuals < 0)
    return make_error(Errc::kInvalidArgument,
                      "rtk: the motion model asks for {} extra blocks and {} extra residuals",
                      hosted_blocks, hosted_residuals);
  graph::GraphConfig g;
  g.window_size = config.window_size;
  g.max_satellites = kMaxSats;
  g.max_frequencies = kRtkMaxFrequencies;
  g.max_blocks_per_state = 3 + motion_blocks;
  g.extra_blocks = 16 + hosted_blocks;
  g.max_priors = 64;  // ambiguity marginalisations leave priors on stateless blocks too
  g.max_residuals = config.window_size * (2 * kMaxGroups + kMaxSats + 4) +
                    4 * kMaxSats * kRtkMaxFrequencies + 2 * kMaxSats + 16 +
                    (config.window_size + 2) * motion_residuals + hosted_residuals;
  g.max_marginal_dimension =
      (7 + 16 * motion_blocks) * (config.window_size + 1) + kMaxSats * kRtkMaxFrequencies + 16;
  g.max_residual_size = kMaxDdGroupSize;
  // A hosted residual may join 8 blocks (the visual window's reprojection
  // factor); a DD phase group already joins more.
  g.max_blocks_per_residual =
      hosted_residuals > 0 ? std::max(kMaxDdGroupSize + 1, 8) : kMaxDdGroupSize + 1;
  g.max_iterations = config.max_iterations;
  g.max_solver_time_s = config.max_solver_time_s;
  g.function_tolerance = 1e-10;
  g.parameter_tolerance = 1e-10;
  g.linear_solver = ceres::DENSE_NORMAL_CHOLESKY;  // ~100 parameters, a few hundred rows
  auto created = graph::Graph::create(g);
  if (!created.ok())
    return created.error();
  solver->impl_->graph = std::move(*created);
  GICI_RETURN_IF_ERROR(solver->impl_->ar.init(config));
  if (motion != nullptr)
    motion->bind(solver->impl_->graph.get());
  return solver;
}

Result<RtkSolution> RtkSolver::update(const ObsEpoch& rover, const ObsEpoch& base,
                                      const Eigen::Vector3d& base_position,
                                      const Eigen::Vector3d& approx_position) {
  const auto t_start = Clock::now();
  Impl& im = *impl_;
  graph::Graph& g = *im.graph;
  RtkSolution sol;
  sol.time = rover.time;
  sol.age_s = (rover.time - base.time).to_seconds();
  ++counters_.epochs;

  // Predicted rover position: from the newest state, else the approximation.
  Eigen::Vector3d p0 = approx_position;
  Eigen::Vector3d v0 = Eigen::Vector3d::Zero();
  double drift0 = 0.0;
  double dt = 0.0;
  if (im.have_previous && !im.epochs.empty()) {
    const EpochState& last = im.epochs.back();
    dt = (rover.time - last.time).to_seconds();
    if (dt <= 0.0)
      return make_error(Errc::kInvalidArgument, "rtk: epoch {} not after the previous one",
                        static_cast<double>(rover.time.ns()) * 1e-9);
    const Eigen::Map<const Eigen::Vector3d> p(g.values(last.p));
    const Eigen::Map<const Eigen::Vector3d> v(g.values(last.v));
    p0 = p + dt * v;
    v0 = v;
    drift0 = g.values(last.drift)[0];
    Eigen::Vector3d pm, vm;
    if (im.motion != nullptr &&
        im.motion->predict(g, BoardTime::from_ns(rover.time.ns()), &pm, &vm)) {
      p0 = pm;
      v0 = vm;
    }
    if ((p0 - approx_position).norm() > 100.0)
      p0 = approx_position;  // the window has drifted away from the code solution
  }
  Geodetic rover_geo = ecef_to_geodetic(p0);
  const Geodetic base_geo = ecef_to_geodetic(base_position);

  // --- Measurements ---------------------------------------------------------
  // The rover troposphere and elevations depend on where the rover is: the
  // measurements are built at p0 and built again at the solution when that
  // is far from p0 (the first epoch, seeded by SPP).
  // Slip detectors: each receiver's epoch once (a base epoch reused for a
  // later rover epoch is not tested again).
  im.rover_slips.update(rover, &im.rover_flags);
  const bool base_fresh = !im.have_base_time || base.time != im.base_time;
  if (base_fresh) {
    im.base_slips.update(base, &im.base_flags);
    im.have_base_time = true;
    im.base_time = base.time;
  }
  const auto build_measurements = [&](const Eigen::Vector3d& at) {
    rover_geo = ecef_to_geodetic(at);
    im.num_meas = 0;
    for (const SatObs& rs : rover.view()) {
      const GnssSystem system = rs.sat.system;
      if (system == GnssSystem::kGlonass || !config_.systems[static_cast<std::size_t>(system)] ||
          band_of(system, 0) == 0)
        continue;
      const SatObs* bs = base.find(rs.sat);
      if (bs == nullptr)
        continue;
      const SignalObs* r1 = nullptr;
      const SignalObs* b1 = nullptr;
      const SignalObs* first_r = nullptr;
      const SignalObs* first_b = nullptr;
      for (int slot = 0; slot < config_.frequencies && first_r == nullptr; ++slot) {
        if (pick_pair(rs, *bs, band_of(system, slot), config_.use_phase, r1, b1)) {
          first_r = r1;
          first_b = b1;
        }
      }
      if (first_r == nullptr)
        continue;
      std::array<Reception, 2> receptions{Reception{rover.time, first_r->pseudorange_m},
                                          Reception{base.time, first_b->pseudorange_m}};
      std::array<SatState, 2> st{};
      StateRequest request;
      request.sat = rs.sat;
      request.receptions = receptions;
      request.band1 = first_r->code.band;
      StateResult result;
      result.states = st;
      if (!im.states->states(request, result).ok()) {
        ++counters_.no_ephemeris;
        continue;
      }
      const AzEl azel = azimuth_elevation(st[0].position_m, at, rover_geo);
      if (azel.elevation_rad < config_.elevation_mask_rad)
        continue;
      const AzEl base_azel = azimuth_elevation(st[1].position_m, base_position, base_geo);
      const double tropo_r = tropo_delay_m(rover_geo, azel.elevation_rad, rover.time);
      const double tropo_b = tropo_delay_m(base_geo, base_azel.elevation_rad, base.time);
      const double base_range = (st[1].position_m - base_position).norm() +
                                sagnac_correction_m(st[1].position_m, base_position);
      const double sat_clock_sd = kSpeedOfLight_m_s * (st[0].clock_s - st[1].clock_s);
      const double sin_el = std::max(std::sin(azel.elevation_rad), 0.1);
      const double code_var =
          2.0 * (config_.code_sigma_a_m * config_.code_sigma_a_m +
                 config_.code_sigma_b_m * config_.code_sigma_b_m / (sin_el * sin_el));
      const double phase_var =
          2.0 * (config_.phase_sigma_a_m * config_.phase_sigma_a_m +
                 config_.phase_sigma_b_m * config_.phase_sigma_b_m / (sin_el * sin_el));
      for (int slot = 0; slot < config_.frequencies; ++slot) {
        const SignalObs* r = nullptr;
        const SignalObs* b = nullptr;
        const int band = band_of(system, slot);
        if (!pick_pair(rs, *bs, band, config_.use_phase, r, b))
          continue;
        const auto lambda = wavelength_m(system, band);
        if (!lambda.ok())
          continue;
        Meas& m = im.meas[static_cast<std::size_t>(im.num_meas++)];
        m = Meas{};
        m.sat = rs.sat;
        m.slot = slot;
        m.group = static_cast<int>(system) * kRtkMaxFrequencies + slot;
        m.elevation = azel.elevation_rad;
        m.wavelength = *lambda;
        m.code.sat_at_rover = st[0].position_m;
        m.code.base_range_m = base_range;
        // Antenna offsets: each receiver's observations referred to its ARP.
        const Eigen::Vector3d e_r = (st[0].position_m - at).normalized();
        const Eigen::Vector3d e_b = (st[1].position_m - base_position).normalized();
        const double pco_sd = e_r.dot(pco_ecef(config_.rover_pco_enu_m, system, slot, rover_geo)) -
                              e_b.dot(pco_ecef(config_.base_pco_enu_m, system, slot, base_geo));
        m.code.sd_observation_m =
            (r->pseudorange_m - b->pseudorange_m) + sat_clock_sd - (tropo_r - tropo_b) + pco_sd;
        m.code.sd_variance_m2 = code_var;
        m.phase = m.code;
        m.phase.sd_observation_m = *lambda * (r->carrier_cycles - b->carrier_cycles) +
                                   sat_clock_sd - (tropo_r - tropo_b) + pco_sd;
        m.phase.sd_variance_m2 = phase_var;
        m.lli = ((r->lli | b->lli) & kLliLossOfLock) != 0;
        if (slot == 0 && config_.use_doppler && r->has(SignalObs::kHasDoppler)) {
          m.has_doppler = true;
          m.range_rate_m_s = -*lambda * r->doppler_hz;
          m.sat_velocity = st[0].velocity_m_s;
          m.sat_drift_m_s = kSpeedOfLight_m_s * st[0].clock_drift_s_s;
        }
        m.slip =
            static_cast<std::uint8_t>(im.rover_flags.of(rover, rs.sat, r->code) |
                                      (base_fresh ? im.base_flags.of(base, rs.sat, b->code) : 0));
      }
    }
  };
  build_measurements(p0);

  // --- The new state ----------------------------------------------------------
  if (g.full()) {
    if (im.motion != nullptr)
      im.motion->before_marginalize(g, g.state_at(0));
    GICI_RETURN_IF_ERROR(g.marginalize_oldest());
    im.epochs.erase(im.epochs.begin());
  }
  const BoardTime bt = BoardTime::from_ns(rover.time.ns());
  auto state = g.append_state(bt);
  if (!state.ok())
    return state.error();
  EpochState es;
  es.state = *state;
  es.time = rover.time;
  {
    auto p = g.add_block(es.state, BlockKind::kVector, std::span<const double>(p0.data(), 3));
    auto v = g.add_block(es.state, BlockKind::kVector, std::span<const double>(v0.data(), 3));
    auto d = g.add_block(es.state, BlockKind::kVector, std::span<const double>(&drift0, 1));
    if (!p.ok())
      return p.error();
    if (!v.ok())
      return v.error();
    if (!d.ok())
      return d.error();
    es.p = *p;
    es.v = *v;
    es.drift = *d;
  }
  const auto add_prior = [&](BlockId block, int n, const double* z, double sigma) -> Status {
    auto* f = im.prior_pool.acquire();
    if (f == nullptr)
      return make_error(Errc::kOverflow, "rtk: prior factor pool exhausted");
    SqrtInformation w = SqrtInformation::Zero();
    for (int i = 0; i < n; ++i)
      w(i, i) = 1.0 / sigma;
    GICI_RETURN_IF_ERROR(
        f->set(BlockKind::kVector, n, std::span<const double>(z, static_cast<std::size_t>(n)), w));
    const BlockId blocks[1] = {block};
    auto r = g.add_residual(f, nullptr, blocks, &im.prior_pool);
    if (!r.ok()) {
      im.prior_pool.release(f);
      return r.error();
    }
    return Status::success();
  };
  if (!im.have_previous || im.epochs.empty()) {
    const double zero3[3] = {0.0, 0.0, 0.0};
    GICI_RETURN_IF_ERROR(
        add_prior(es.v, 3, zero3,
                  config_.kinematic ? config_.initial_velocity_sigma_m_s : kStaticVelocitySigma));
    GICI_RETURN_IF_ERROR(add_prior(es.drift, 1, zero3, config_.initial_drift_sigma_m_s));
  }
  bool motion_linked = false;
  if (im.motion != nullptr && im.have_previous && !im.epochs.empty()) {
    auto linked = im.motion->link(g, es.state, bt, es.p, es.v);
    if (!linked.ok())
      return linked.error();
    motion_linked = *linked;
    if (motion_linked)
      ++counters_.motion_linked;
  }
  if (!im.have_previous || im.epochs.empty()) {
    // First state: priors above.
  } else {
    const EpochState& last = im.epochs.back();
    auto* cv = motion_linked ? nullptr : im.cv_pool.acquire();
    if (cv == nullptr && !motion_linked)
      return make_error(Errc::kOverflow, "rtk: process factor pool exhausted");
    if (cv != nullptr) {
      const Eigen::Matrix3d r_enu = rotation_ecef_to_enu(rover_geo);
      Eigen::Matrix3d psd_enu = Eigen::Matrix3d::Zero();
      const double scale = config_.kinematic ? 1.0 : kStaticPsdScale;
      psd_enu(0, 0) = psd_enu(1, 1) = scale * config_.accel_psd_horizontal_m2_s3;
      psd_enu(2, 2) = scale * config_.accel_psd_vertical_m2_s3;
      GICI_RETURN_IF_ERROR(cv->set(dt, r_enu.transpose() * psd_enu * r_enu));
      const BlockId blocks[4] = {last.p, last.v, es.p, es.v};
      auto r = g.add_residual(cv, nullptr, blocks, &im.cv_pool);
      if (!r.ok()) {
        im.cv_pool.release(cv);
        return r.error();
      }
    }
    auto* drift = im.between_pool.acquire();
    if (drift == nullptr)
      return make_error(Errc::kOverflow, "rtk: drift factor pool exhausted");
    SqrtInformation w = SqrtInformation::Zero();
    w(0, 0) = 1.0 / std::sqrt(config_.drift_psd_m2_s3 * dt);
    const double zero = 0.0;
    GICI_RETURN_IF_ERROR(drift->set(BlockKind::kVector, 1, std::span<const double>(&zero, 1), w));
    const BlockId dblocks[2] = {last.drift, es.drift};
    auto rd = g.add_residual(drift, nullptr, dblocks, &im.between_pool);
    if (!rd.ok()) {
      im.between_pool.release(drift);
      return rd.error();
    }
    if (!config_.kinematic) {
      const double zero3[3] = {0.0, 0.0, 0.0};
      GICI_RETURN_IF_ERROR(add_prior(es.v, 3, zero3, kStaticVelocitySigma));
    }
  }
  im.epochs.push_back(es);

  // --- Ambiguities: resets (LLI, gap) and new blocks ---------------------------
  const auto reset = [&](Ambiguity& a) -> Status {
    if (!a.alive)
      return Status::success();
    a.alive = false;
    a.held = false;
    a.lane_held = {};
    // Holds on this block go with it.
    for (Ambiguity& other : im.ambiguities) {
      if (other.held && other.hold_to.index == a.block.index &&
          other.hold_to.generation == a.block.generation)
        other.held = false;
      for (std::size_t kind = 0; kind < 2; ++kind) {
        if (!other.lane_held[kind])
          continue;
        for (const BlockId& b : other.lane_blocks[kind]) {
          if (same_block(b, a.block))
            other.lane_held[kind] = false;
        }
      }
    }
    if (!g.alive(a.block))
      return Status::success();
    const BlockId blocks[1] = {a.block};
    if (g.residual_count(a.block) > 0)
      return g.marginalize_blocks(blocks);
    return g.remove_block(a.block);
  };
  for (int i = 0; i < im.num_meas; ++i) {
    Meas& m = im.meas[static_cast<std::size_t>(i)];
    Ambiguity& a = im.ambiguity(m);
    if (a.alive) {
      if (m.lli) {
        ++counters_.resets_lli;
        GICI_RETURN_IF_ERROR(reset(a));
      } else if (m.slip != 0) {
        ++counters_.resets_slip_detector;
        GICI_RETURN_IF_ERROR(reset(a));
      } else if ((rover.time - a.last_seen).to_seconds() > config_.max_gap_s) {
        ++counters_.resets_gap;
        GICI_RETURN_IF_ERROR(reset(a));
      }
    }
  }
  // Signals no longer tracked: marginalise their ambiguities.
  for (Ambiguity& a : im.ambiguities) {
    if (a.alive && (rover.time - a.last_seen).to_seconds() > config_.max_gap_s) {
      ++counters_.resets_gap;
      GICI_RETURN_IF_ERROR(reset(a));
    }
  }
  const auto ensure_ambiguity = [&](Meas& m) -> Status {
    Ambiguity& a = im.ambiguity(m);
    if (!a.alive) {
      const double init = (m.phase.sd_observation_m - m.code.sd_observation_m) / m.wavelength;
      auto block = g.add_block(StateId{}, BlockKind::kVector, std::span<const double>(&init, 1));
      if (!block.ok())
        return block.error();
      a.block = *block;
      a.alive = true;
      ++counters_.ambiguities_added;
      GICI_RETURN_IF_ERROR(
          add_prior(a.block, 1, &init, config_.ambiguity_prior_sigma_m / m.wavelength));
    }
    a.last_seen = rover.time;
    return Status::success();
  };

  // --- Factors of the epoch, then solve; outliers removed and solved again ------
  sol.solve_time_s = 0.0;
  im.newest_residuals.clear();  // the previous epoch's factors stay in the window
  for (int pass = 0;; ++pass) {
    for (int round = 0;; ++round) {
      for (const ResidualId r : im.newest_residuals)
        (void)g.remove_residual(r);
      im.newest_residuals.clear();
      im.num_groups = 0;
      int dd_code = 0;
      int dd_phase = 0;
      std::array<bool, kMaxSatellites> sat_used{};
      for (int group = 0; group < kMaxGroups; ++group) {
        GroupRecord& rec = im.groups[static_cast<std::size_t>(im.num_groups)];
        rec = GroupRecord{};
        rec.group = group;
        int ref = -1;
        for (int i = 0; i < im.num_meas; ++i) {
          const Meas& m = im.meas[static_cast<std::size_t>(i)];
          if (m.group != group || m.excluded)
            continue;
          if (rec.count < kMaxDdGroupSize)
            rec.meas[static_cast<std::size_t>(rec.count++)] = i;
          if (ref < 0 || m.elevation > im.meas[static_cast<std::size_t>(ref)].elevation)
            ref = i;
        }
        if (rec.count < 2)
          continue;
        for (int k = 0; k < rec.count; ++k) {
          if (rec.meas[static_cast<std::size_t>(k)] == ref)
            std::swap(rec.meas[0], rec.meas[static_cast<std::size_t>(k)]);
        }
        im.scratch.clear();
        for (int k = 0; k < rec.count; ++k)
          im.scratch.push_back(
              im.meas[static_cast<std::size_t>(rec.meas[static_cast<std::size_t>(k)])].code);
        rec.code_factor = im.code_pool.acquire();
        if (rec.code_factor == nullptr)
          return make_error(Errc::kOverflow, "rtk: DD code factor pool exhausted");
        GICI_RETURN_IF_ERROR(rec.code_factor->set(im.scratch));
        const BlockId pblock[1] = {es.p};
        auto rc = g.add_residual(rec.code_factor, nullptr, pblock, &im.code_pool);
        if (!rc.ok()) {
          im.code_pool.release(rec.code_factor);
          return rc.error();
        }
        rec.code = *rc;
        im.newest_residuals.push_back(*rc);
        dd_code += rec.count - 1;
        if (!config_.use_phase) {
          for (int k = 0; k < rec.count; ++k)
            sat_used[static_cast<std::size_t>(sat_index(
                im.meas[static_cast<std::size_t>(rec.meas[static_cast<std::size_t>(k)])].sat))] =
                true;
          ++im.num_groups;
          continue;
        }
        // Phase.
        std::array<BlockId, kMaxDdGroupSize + 1> blocks{};
        blocks[0] = es.p;
        im.scratch.clear();
        for (int k = 0; k < rec.count; ++k) {
          Meas& m = im.meas[static_cast<std::size_t>(rec.meas[static_cast<std::size_t>(k)])];
          GICI_RETURN_IF_ERROR(ensure_ambiguity(m));
          blocks[static_cast<std::size_t>(k + 1)] = im.ambiguity(m).block;
          im.scratch.push_back(m.phase);
          sat_used[static_cast<std::size_t>(sat_index(m.sat))] = true;
        }
        rec.phase_factor = im.phase_pool.acquire();
        if (rec.phase_factor == nullptr)
          return make_error(Errc::kOverflow, "rtk: DD phase factor pool exhausted");
        GICI_RETURN_IF_ERROR(rec.phase_factor->set(
            im.scratch, im.meas[static_cast<std::size_t>(rec.meas[0])].wavelength));
        auto rp = g.add_residual(
            rec.phase_factor, nullptr,
            std::span<const BlockId>(blocks.data(), static_cast<std::size_t>(rec.count + 1)),
            &im.phase_pool);
        if (!rp.ok()) {
          im.phase_pool.release(rec.phase_factor);
          return rp.error();
        }
        rec.phase = *rp;
        im.newest_residuals.push_back(*rp);
        dd_phase += rec.count - 1;
        ++im.num_groups;
      }
      // Zero-difference Doppler of the rover: velocity and clock drift.
      for (int i = 0; i < im.num_meas; ++i) {
        const Meas& m = im.meas[static_cast<std::size_t>(i)];
        if (!m.has_doppler || m.excluded)
          continue;
        auto* f = im.doppler_pool.acquire();
        if (f == nullptr)
          break;  // pool sized for kMaxSats per epoch: the rest is left out
        const double sin_el = std::max(std::sin(m.elevation), 0.1);
        if (!f->set(m.code.sat_at_rover, m.sat_velocity, m.sat_drift_m_s, m.range_rate_m_s,
                    config_.doppler_sigma_m_s / sin_el)
                 .ok()) {
          im.doppler_pool.release(f);
          continue;
        }
        const BlockId dblocks[3] = {es.p, es.v, es.drift};
        auto rd = g.add_residual(f, nullptr, dblocks, &im.doppler_pool);
        if (!rd.ok()) {
          im.doppler_pool.release(f);
          return rd.error();
        }
        im.newest_residuals.push_back(*rd);
      }
      sol.num_dd_code = dd_code;
      sol.num_dd_phase = dd_phase;
      sol.num_satellites = static_cast<int>(std::count(sat_used.begin(), sat_used.end(), true));
      if (dd_code < 4) {
        ++counters_.too_few;
        im.have_previous = true;
        if (motion_linked) {
          // The INS carries the state: solve with what there is, give float.
          const graph::SolveReport report = g.solve();
          sol.solve_time_s += report.solve_time_s;
          GICI_RETURN_IF_ERROR(im.motion->solved(g, es.state, es.p, es.v));
          ++counters_.motion_bridged;
          ++counters_.float_epochs;
          im.previous_time = rover.time;
          sol.status = RtkStatus::kFloat;
          sol.position_ecef_m = Eigen::Map<const Eigen::Vector3d>(g.values(es.p));
          sol.float_position_ecef_m = sol.position_ecef_m;
          sol.velocity_ecef_m_s = Eigen::Map<const Eigen::Vector3d>(g.values(es.v));
        }
        sol.epoch_time_s = seconds_since(t_start);
        return sol;  // kNone without a motion model: the state stays, held by the process model
      }
      const graph::SolveReport report = g.solve();
      sol.solve_time_s += report.solve_time_s;

      // Outlier check on the newest epoch (normalised by the DD sigma).
      const double* p = g.values(es.p);
      double worst = 0.0;
      int worst_meas = -1;
      bool worst_phase = false;
      for (int gi = 0; gi < im.num_groups; ++gi) {
        const GroupRecord& rec = im.groups[static_cast<std::size_t>(gi)];
        double e[kMaxDdGroupSize];
        double amb[kMaxDdGroupSize];
        rec.code_factor->group().errors(p, nullptr, e, nullptr);
        for (int k = 1; k < rec.count; ++k) {
          const double sigma = std::sqrt(rec.code_factor->group().dd_variance_m2(k));
          const double a = std::abs(e[k - 1]);
          const double score = a / sigma;
          if (a > config_.code_outlier_min_m && score > config_.code_outlier_sigma &&
              score > worst) {
            worst = score;
            worst_meas = rec.meas[static_cast<std::size_t>(k)];
            worst_phase = false;
          }
        }
        if (rec.phase_factor == nullptr)
          continue;  // code only
        for (int k = 0; k < rec.count; ++k) {
          const Meas& m = im.meas[static_cast<std::size_t>(rec.meas[static_cast<std::size_t>(k)])];
          amb[k] = g.values(im.ambiguity(m).block)[0];
        }
        rec.phase_factor->group().errors(p, amb, e, nullptr);
        for (int k = 1; k < rec.count; ++k) {
          const double sigma = std::sqrt(rec.phase_factor->group().dd_variance_m2(k));
          const double a = std::abs(e[k - 1]);
          const double score = a / sigma;
          if (a > config_.phase_outlier_min_m && score > config_.phase_outlier_sigma &&
              score > worst) {
            worst = score;
            worst_meas = rec.meas[static_cast<std::size_t>(k)];
            worst_phase = true;
          }
        }
      }
      if (worst_meas < 0 || round >= (config_.use_phase ? config_.max_outlier_rounds
                                                        : config_.code_only_outlier_rounds))
        break;
      Meas& bad = im.meas[static_cast<std::size_t>(worst_meas)];
      bad.excluded = true;
      if (worst_phase) {
        ++counters_.phase_outliers;
      } else {
        ++counters_.code_outliers;
      }
      // Remove the newest epoch's factors first so the reset keeps only the
      // older epochs' information on that ambiguity.
      for (const ResidualId r : im.newest_residuals)
        (void)g.remove_residual(r);
      im.newest_residuals.clear();
      im.num_groups = 0;
      if (worst_phase)
        GICI_RETURN_IF_ERROR(reset(im.ambiguity(bad)));
    }
    // Far from where the measurements were built: build them again there.
    const Eigen::Map<const Eigen::Vector3d> p_solved(g.values(es.p));
    if (pass >= 1 || (p_solved - p0).norm() < 0.5)
      break;
    p0 = p_solved;
    for (const ResidualId r : im.newest_residuals)
      (void)g.remove_residual(r);
    im.newest_residuals.clear();
    build_measurements(p0);
  }
  im.have_previous = true;
  im.previous_time = rover.time;

  if (im.motion != nullptr)
    GICI_RETURN_IF_ERROR(im.motion->solved(g, es.state, es.p, es.v));
  sol.status = RtkStatus::kFloat;
  sol.position_ecef_m = Eigen::Map<const Eigen::Vector3d>(g.values(es.p));
  sol.float_position_ecef_m = sol.position_ecef_m;
  sol.velocity_ecef_m_s = Eigen::Map<const Eigen::Vector3d>(g.values(es.v));

  // --- Covariance and ambiguity resolution -----------------------------------
  RtkAmbiguityInput input;
  input.graph = &g;
  input.position = es.p;
  // Code only: no ambiguity, the position's covariance alone.
  input.num_groups = config_.use_phase ? im.num_groups : 0;
  for (int gi = 0; gi < input.num_groups; ++gi) {
    const GroupRecord& rec = im.groups[static_cast<std::size_t>(gi)];
    RtkAmbiguityInput::Group& out = input.groups[static_cast<std::size_t>(gi)];
    out.count = rec.count;
    out.factor = rec.phase_factor;
    out.system = static_cast<GnssSystem>(rec.group / kRtkMaxFrequencies);
    out.slot = rec.group % kRtkMaxFrequencies;
    for (int k = 0; k < rec.count; ++k) {
      const Meas& m = im.meas[static_cast<std::size_t>(rec.meas[static_cast<std::size_t>(k)])];
      out.blocks[static_cast<std::size_t>(k)] = im.ambiguity(m).block;
      out.elevation[static_cast<std::size_t>(k)] = m.elevation;
      out.sat[static_cast<std::size_t>(k)] = sat_index(m.sat);
    }
  }
  RtkAmbiguityOutput ar_out;
  const Status ar_status = im.ar.run(input, config_, counters_, ar_out);
  if (!ar_status.ok()) {
    ++counters_.covariance_failed;
  } else {
    sol.position_cov_ecef_m2 = ar_out.float_cov;
    if (ar_out.fixed && config_.hold) {
      for (int i = 0; i < ar_out.num_fixed; ++i) {
        const RtkAmbiguityInput::Group& grp =
            input.groups[static_cast<std::size_t>(ar_out.fixed_group[static_cast<std::size_t>(i)])];
        const GroupRecord& rec =
            im.groups[static_cast<std::size_t>(ar_out.fixed_group[static_cast<std::size_t>(i)])];
        const int k = ar_out.fixed_sat[static_cast<std::size_t>(i)];
        const int k_ref = ar_out.fixed_ref[static_cast<std::size_t>(i)];
        Ambiguity& a =
            im.ambiguity(im.meas[static_cast<std::size_t>(rec.meas[static_cast<std::size_t>(k)])]);
        if (a.held)
          continue;
        auto* f = im.between_pool.acquire();
        if (f == nullptr)
          break;
        SqrtInformation w = SqrtInformation::Zero();
        w(0, 0) = 1.0 / config_.hold_sigma_cycles;
        const double n_fix = ar_out.fixed_value[static_cast<std::size_t>(i)];
        GICI_RETURN_IF_ERROR(f->set(BlockKind::kVector, 1, std::span<const double>(&n_fix, 1), w));
        const BlockId blocks[2] = {grp.blocks[static_cast<std::size_t>(k_ref)],
                                   grp.blocks[static_cast<std::size_t>(k)]};
        auto r = g.add_residual(f, nullptr, blocks, &im.between_pool);
        if (!r.ok()) {
          im.between_pool.release(f);
          return r.error();
        }
        a.held = true;
        a.hold_to = grp.blocks[static_cast<std::size_t>(k_ref)];
        ++counters_.holds_added;
      }
    }
    if (config_.hold && !ar_out.fixed) {
      // Lanes fixed without the first frequency: held like a fixed DD.
      for (int i = 0; i < ar_out.num_lanes; ++i) {
        const RtkAmbiguityOutput::FixedLane& fl = ar_out.lanes[static_cast<std::size_t>(i)];
        const std::size_t kind = fl.kind == LaneKind::kExtraWide ? 0 : 1;
        std::array<BlockId, 4> blocks{};
        for (std::size_t t = 0; t < 4; ++t)
          blocks[t] = input.groups[static_cast<std::size_t>(fl.group[t])]
                          .blocks[static_cast<std::size_t>(fl.k[t])];
        const GroupRecord& rec = im.groups[static_cast<std::size_t>(fl.group[0])];
        Ambiguity& a = im.ambiguity(
            im.meas[static_cast<std::size_t>(rec.meas[static_cast<std::size_t>(fl.k[0])])]);
        if (a.lane_held[kind])
          continue;
        auto* f = im.lane_hold_pool.acquire();
        if (f == nullptr)
          break;
        f->set(fl.coef, fl.value, config_.hold_sigma_cycles);
        auto r = g.add_residual(f, nullptr, blocks, &im.lane_hold_pool);
        if (!r.ok()) {
          im.lane_hold_pool.release(f);
          return r.error();
        }
        a.lane_held[kind] = true;
        a.lane_blocks[kind] = blocks;
        ++counters_.lane_holds_added;
      }
    }
    sol.num_extra_wide_fixed = ar_out.num_extra_wide_fixed;
    sol.num_wide_fixed = ar_out.num_wide_fixed;
    if (!ar_out.fixed && ar_out.wide_lane_fixed) {
      // The lanes fixed, the first frequency not: the float solution is the
      // one conditioned on the lanes.
      sol.wide_lane_fixed = true;
      sol.position_ecef_m = ar_out.wide_lane_position;
      sol.position_cov_ecef_m2 = ar_out.wide_lane_cov;
      ++counters_.wide_lane_float_epochs;
    }
    if (ar_out.fixed) {
      sol.status = RtkStatus::kFixed;
      sol.position_ecef_m = ar_out.fixed_position;
      sol.position_cov_ecef_m2 = ar_out.fixed_cov;
      sol.num_fixed = ar_out.num_fixed;
    }
    sol.ratio = std::min(ar_out.ratio, 999.9);  // the .pos column holds 5 digits
  }
  if (sol.status == RtkStatus::kFixed) {
    ++counters_.fixed_epochs;
  } else {
    ++counters_.float_epochs;
  }
  sol.epoch_time_s = seconds_since(t_start);
  return sol;
}

}  // namespace gici::gnss
