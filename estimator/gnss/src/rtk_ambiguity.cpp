#include "rtk_ambiguity.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>

namespace gici::gnss {
namespace {

constexpr int kMaxSd = kRtkMaxGroups * kMaxDdGroupSize;
constexpr int kMaxJoint = 3 + kMaxSd;
using RowMat = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

}  // namespace

Status RtkAmbiguityStage::init(const RtkConfig& config) {
  ceres::Covariance::Options options;
  // Dense SVD would survive rank deficiency but costs O(n^3) on the whole
  // window; the problem is full rank (every SD ambiguity has a prior).
  options.algorithm_type = ceres::SPARSE_QR;
  options.num_threads = 1;
  options.apply_loss_function = true;
  covariance_ = std::make_unique<ceres::Covariance>(options);
  resolver_ = std::make_unique<AmbiguityResolver>(config.ar);
  wide_resolver_ = std::make_unique<AmbiguityResolver>(config.wide_lane_ar);
  conditioner_ = std::make_unique<GaussianConditioner>();
  sats_.resize(kMaxLaneRows);
  rows_.resize(kMaxLaneRows);
  cx_.resize(kMaxCascadeDim);
  cp_.resize(static_cast<std::size_t>(kMaxCascadeDim) * kMaxCascadeDim);
  cx_backup_.resize(kMaxCascadeDim);
  cp_backup_.resize(static_cast<std::size_t>(kMaxCascadeDim) * kMaxCascadeDim);
  sub_a_.resize(kMaxAmbiguities);
  sub_q_.resize(static_cast<std::size_t>(kMaxAmbiguities) * kMaxAmbiguities);
  sub_priority_.resize(kMaxAmbiguities);
  fix_value_.resize(kMaxAmbiguities);
  sub_index_.resize(kMaxAmbiguities);
  fix_index_.resize(kMaxAmbiguities);
  blocks_.reserve(kMaxJoint);
  q_.resize(kMaxJoint, kMaxJoint);
  d_.resize(kMaxAmbiguities, kMaxSd);
  q_dd_.resize(kMaxAmbiguities, kMaxAmbiguities);
  q_pd_.resize(3, kMaxAmbiguities);
  a_dd_.resize(kMaxAmbiguities);
  priority_.resize(kMaxAmbiguities);
  dd_group_.resize(kMaxAmbiguities);
  dd_sat_.resize(kMaxAmbiguities);
  return Status::success();
}

Status RtkAmbiguityStage::run(const RtkAmbiguityInput& in, const RtkConfig& config,
                              RtkCounters& counters, RtkAmbiguityOutput& out) {
  out = RtkAmbiguityOutput{};
  graph::Graph& g = *in.graph;
  blocks_.clear();
  blocks_.push_back(g.values(in.position));
  std::array<int, kRtkMaxGroups> offset{};
  for (int gi = 0; gi < in.num_groups; ++gi) {
    const auto& grp = in.groups[static_cast<std::size_t>(gi)];
    offset[static_cast<std::size_t>(gi)] = static_cast<int>(blocks_.size()) - 1;
    for (int k = 0; k < grp.count; ++k)
      blocks_.push_back(g.values(grp.blocks[static_cast<std::size_t>(k)]));
  }
  const int m = static_cast<int>(blocks_.size()) - 1;  // SD ambiguities
  const int joint = 3 + m;
  if (!covariance_->Compute(blocks_, &g.problem()))
    return make_error(Errc::kInternal, "rtk: covariance of the window not computable");
  Eigen::Map<RowMat> q(q_.data(), joint, joint);
  if (!covariance_->GetCovarianceMatrix(blocks_, q.data()))
    return make_error(Errc::kInternal, "rtk: covariance matrix not available");
  out.float_cov = q.topLeftCorner<3, 3>();
  if (!config.ambiguity_resolution || m == 0)
    return Status::success();
  if (config.frequencies >= 3 && config.wide_lane_cascade)
    return run_cascade(in, config, counters, m, offset, out);

  // Between-satellite differences against each group's reference.
  int n = 0;
  auto d = d_.topLeftCorner(kMaxAmbiguities, m);
  d.setZero();
  for (int gi = 0; gi < in.num_groups; ++gi) {
    const auto& grp = in.groups[static_cast<std::size_t>(gi)];
    const int o = offset[static_cast<std::size_t>(gi)];
    for (int k = 1; k < grp.count && n < kMaxAmbiguities; ++k) {
      if (grp.elevation[static_cast<std::size_t>(k)] < config.ar_min_elevation_rad)
        continue;
      d(n, o + k) = 1.0;
      d(n, o) = -1.0;
      priority_[static_cast<std::size_t>(n)] = grp.elevation[static_cast<std::size_t>(k)];
      dd_group_[static_cast<std::size_t>(n)] = gi;
      dd_sat_[static_cast<std::size_t>(n)] = k;
      ++n;
    }
  }
  out.num_candidates = n;
  if (n < config.ar.min_fixed)
    return Status::success();
  const auto dn = d.topRows(n);
  Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxSd, 1> a_sd(m);
  for (int i = 0; i < m; ++i)
    a_sd(i) = blocks_[static_cast<std::size_t>(i + 1)][0];
  auto a_dd = a_dd_.head(n);
  a_dd = dn * a_sd;
  auto q_dd = q_dd_.topLeftCorner(n, n);
  q_dd = dn * q.bottomRightCorner(m, m) * dn.transpose();
  q_dd = 0.5 * (q_dd + q_dd.transpose()).eval();
  auto q_pd = q_pd_.leftCols(n);
  q_pd = q.topRightCorner(3, m) * dn.transpose();

  // The resolver reads a contiguous row-major n x n block (symmetric).
  Eigen::Map<RowMat> q_dense(q_.data(), n, n);  // q is no longer needed past here
  const Eigen::Matrix3d q_pp = q.topLeftCorner<3, 3>();
  q_dense = q_dd;
  double a_float[kMaxAmbiguities];
  for (int i = 0; i < n; ++i)
    a_float[i] = a_dd(i);
  AmbiguityFix fix;
  ++counters.ar_attempts;
  const Status resolved = resolver_->resolve(
      std::span<const double>(a_float, static_cast<std::size_t>(n)), q_dense.data(), n,
      std::span<const double>(priority_.data(), static_cast<std::size_t>(n)), &fix);
  out.ratio = fix.ratio;
  if (!resolved.ok() || !fix.fixed) {
    ++counters.ar_failed;
    return Status::success();
  }

  // Conditional update with the fixed subset S.
  int s = 0;
  std::array<int, kMaxAmbiguities> idx{};
  for (int i = 0; i < n; ++i) {
    if (fix.used[static_cast<std::size_t>(i)])
      idx[static_cast<std::size_t>(s++)] = i;
  }
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxAmbiguities, kMaxAmbiguities> q_ss(
      s, s);
  Eigen::Matrix<double, 3, Eigen::Dynamic, 0, 3, kMaxAmbiguities> q_ps(3, s);
  Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxAmbiguities, 1> delta(s);
  for (int i = 0; i < s; ++i) {
    const int ii = idx[static_cast<std::size_t>(i)];
    delta(i) = a_dd(ii) - fix.value[static_cast<std::size_t>(ii)];
    q_ps.col(i) = q_pd.col(ii);
    for (int j = 0; j < s; ++j)
      q_ss(i, j) = q_dd(ii, idx[static_cast<std::size_t>(j)]);
  }
  Eigen::LLT<decltype(q_ss)> llt(q_ss);
  if (llt.info() != Eigen::Success) {
    ++counters.ar_failed;
    return Status::success();
  }
  const Eigen::Vector3d p_float(blocks_[0][0], blocks_[0][1], blocks_[0][2]);
  const Eigen::Vector3d p_fix = p_float - q_ps * llt.solve(delta);
  const Eigen::Matrix3d cov_fix = q_pp - q_ps * llt.solve(q_ps.transpose());

  // Check: DD phase residuals of the fixed ambiguities at the fixed position.
  double worst = 0.0;
  for (int gi = 0; gi < in.num_groups; ++gi) {
    const auto& grp = in.groups[static_cast<std::size_t>(gi)];
    double amb[kMaxDdGroupSize] = {};
    bool fixed_sat[kMaxDdGroupSize] = {};
    bool any = false;
    for (int i = 0; i < s; ++i) {
      const int ii = idx[static_cast<std::size_t>(i)];
      if (dd_group_[static_cast<std::size_t>(ii)] != gi)
        continue;
      const int k = dd_sat_[static_cast<std::size_t>(ii)];
      amb[k] = fix.value[static_cast<std::size_t>(ii)];
      fixed_sat[k] = true;
      any = true;
    }
    if (!any)
      continue;
    double e[kMaxDdGroupSize];
    grp.factor->group().errors(p_fix.data(), amb, e, nullptr);
    for (int k = 1; k < grp.count; ++k) {
      if (fixed_sat[k])
        worst = std::max(worst, std::abs(e[k - 1]));
    }
  }
  out.max_fixed_residual_m = worst;
  if (worst > config.fix_check_m) {
    ++counters.fix_check_rejected;
    return Status::success();
  }
  out.fixed = true;
  out.fixed_position = p_fix;
  out.fixed_cov = cov_fix;
  out.num_fixed = s;
  for (int i = 0; i < s; ++i) {
    const auto ii = static_cast<std::size_t>(idx[static_cast<std::size_t>(i)]);
    out.fixed_group[static_cast<std::size_t>(i)] = dd_group_[ii];
    out.fixed_sat[static_cast<std::size_t>(i)] = dd_sat_[ii];
    out.fixed_ref[static_cast<std::size_t>(i)] = 0;
    out.fixed_value[static_cast<std::size_t>(i)] = fix.value[ii];
  }
  return Status::success();
}

// --- The cascade: EWL, WL, then N1 ---------------------------------------------

Status RtkAmbiguityStage::run_cascade(const RtkAmbiguityInput& in, const RtkConfig& config,
                                      RtkCounters& counters, int m,
                                      const std::array<int, kRtkMaxGroups>& offset,
                                      RtkAmbiguityOutput& out) {
  out.cascade = true;
  const Eigen::Map<const RowMat> q(q_.data(), 3 + m, 3 + m);
  const auto group_at = [&](int gi) -> const RtkAmbiguityInput::Group& {
    return in.groups[static_cast<std::size_t>(gi)];
  };
  const auto find_k = [&](int gi, int sat) {
    const auto& grp = group_at(gi);
    for (int k = 0; k < grp.count; ++k) {
      if (grp.sat[static_cast<std::size_t>(k)] == sat)
        return k;
    }
    return -1;
  };

  // Satellites and their lanes, per system against one reference: the
  // satellite of the first slot's group seen on the most slots (then the
  // highest).
  num_sats_ = 0;
  num_rows_ = 0;
  for (std::size_t sys = 0; sys < kNumSystems; ++sys) {
    std::array<int, kLaneSlots> grp_of{-1, -1, -1};
    for (int gi = 0; gi < in.num_groups; ++gi) {
      const auto& grp = group_at(gi);
      if (static_cast<std::size_t>(grp.system) == sys && grp.slot < kLaneSlots)
        grp_of[static_cast<std::size_t>(grp.slot)] = gi;
    }
    if (grp_of[0] < 0)
      continue;
    const auto& g0 = group_at(grp_of[0]);
    int ref_k = -1;
    int ref_slots = 0;
    for (int k = 0; k < g0.count; ++k) {
      int slots = 1;
      for (int f = 1; f < kLaneSlots; ++f) {
        const int gf = grp_of[static_cast<std::size_t>(f)];
        if (gf >= 0 && find_k(gf, g0.sat[static_cast<std::size_t>(k)]) >= 0)
          ++slots;
      }
      if (ref_k < 0 || slots > ref_slots ||
          (slots == ref_slots && g0.elevation[static_cast<std::size_t>(k)] >
                                     g0.elevation[static_cast<std::size_t>(ref_k)])) {
        ref_k = k;
        ref_slots = slots;
      }
    }
    const int ref_sat = g0.sat[static_cast<std::size_t>(ref_k)];
    std::array<int, kLaneSlots> k_ref{ref_k, -1, -1};
    for (int f = 1; f < kLaneSlots; ++f) {
      const int gf = grp_of[static_cast<std::size_t>(f)];
      k_ref[static_cast<std::size_t>(f)] = gf >= 0 ? find_k(gf, ref_sat) : -1;
    }
    for (int k = 0; k < g0.count; ++k) {
      if (k == ref_k || g0.elevation[static_cast<std::size_t>(k)] < config.ar_min_elevation_rad)
        continue;
      CascadeSat cs;
      cs.elevation = g0.elevation[static_cast<std::size_t>(k)];
      for (int f = 0; f < kLaneSlots; ++f) {
        const auto fs = static_cast<std::size_t>(f);
        const int gf = grp_of[fs];
        const int kf =
            f == 0 ? k
                   : (gf >= 0 && k_ref[fs] >= 0 ? find_k(gf, g0.sat[static_cast<std::size_t>(k)])
                                                : -1);
        if (kf < 0)
          continue;
        cs.has[fs] = true;
        cs.group[fs] = gf;
        cs.k[fs] = kf;
        cs.k_ref[fs] = k_ref[fs];
      }
      cs.num_rows = lane_rows(cs.has, cs.rows);
      if (num_rows_ + cs.num_rows > kMaxLaneRows)
        break;
      for (int r = 0; r < cs.num_rows; ++r) {
        const LaneRow& lane = cs.rows[static_cast<std::size_t>(r)];
        CascadeRow row;
        row.kind = lane.kind;
        row.sat = num_sats_;
        for (int f = 0; f < kLaneSlots; ++f) {
          const auto fs = static_cast<std::size_t>(f);
          if (lane.coef[fs] == 0)
            continue;
          const int o = offset[static_cast<std::size_t>(cs.group[fs])];
          row.col[static_cast<std::size_t>(row.terms)] = o + cs.k[fs];
          row.coef[static_cast<std::size_t>(row.terms++)] = lane.coef[fs];
          row.col[static_cast<std::size_t>(row.terms)] = o + cs.k_ref[fs];
          row.coef[static_cast<std::size_t>(row.terms++)] = -lane.coef[fs];
        }
        cs.row_index[static_cast<std::size_t>(r)] = num_rows_;
        rows_[static_cast<std::size_t>(num_rows_++)] = row;
      }
      sats_[static_cast<std::size_t>(num_sats_++)] = cs;
    }
  }
  const int n = num_rows_;
  const int dim = 3 + n;
  if (n == 0)
    return Status::success();
  out.num_candidates = n;

  // x = [p, T a], P = [Q_pp, Q_pa T^T; T Q_ap, T Q_aa T^T] (T: a few terms a row).
  const auto sd = [&](int col) { return blocks_[static_cast<std::size_t>(col + 1)][0]; };
  Eigen::Map<RowMat> p(cp_.data(), dim, dim);
  for (int a = 0; a < 3; ++a) {
    cx_[static_cast<std::size_t>(a)] = blocks_[0][a];
    for (int b = 0; b < 3; ++b)
      p(a, b) = q(a, b);
  }
  for (int i = 0; i < n; ++i) {
    const CascadeRow& ri = rows_[static_cast<std::size_t>(i)];
    double v = 0.0;
    for (int t = 0; t < ri.terms; ++t)
      v += ri.coef[static_cast<std::size_t>(t)] * sd(ri.col[static_cast<std::size_t>(t)]);
    cx_[static_cast<std::size_t>(3 + i)] = v;
    for (int a = 0; a < 3; ++a) {
      double c = 0.0;
      for (int t = 0; t < ri.terms; ++t)
        c += ri.coef[static_cast<std::size_t>(t)] * q(a, 3 + ri.col[static_cast<std::size_t>(t)]);
      p(a, 3 + i) = c;
      p(3 + i, a) = c;
    }
    for (int j = 0; j <= i; ++j) {
      const CascadeRow& rj = rows_[static_cast<std::size_t>(j)];
      double c = 0.0;
      for (int t = 0; t < ri.terms; ++t) {
        for (int u = 0; u < rj.terms; ++u)
          c += ri.coef[static_cast<std::size_t>(t)] * rj.coef[static_cast<std::size_t>(u)] *
               q(3 + ri.col[static_cast<std::size_t>(t)], 3 + rj.col[static_cast<std::size_t>(u)]);
      }
      p(3 + i, 3 + j) = c;
      p(3 + j, 3 + i) = c;
    }
  }

  // Stages: a stage whose fixed lanes fail the residual check is undone and
  // ends the cascade.
  const auto backup = [&] {
    std::copy_n(cx_.begin(), dim, cx_backup_.begin());
    std::copy_n(cp_.begin(), static_cast<std::size_t>(dim) * dim, cp_backup_.begin());
  };
  const auto restore = [&](LaneKind kind) {
    std::copy_n(cx_backup_.begin(), dim, cx_.begin());
    std::copy_n(cp_backup_.begin(), static_cast<std::size_t>(dim) * dim, cp_.begin());
    for (int i = 0; i < n; ++i) {
      if (rows_[static_cast<std::size_t>(i)].kind == kind)
        rows_[static_cast<std::size_t>(i)].fixed = false;
    }
  };
  double ratio = 0.0;
  bool stopped = false;
  for (const LaneKind kind : {LaneKind::kExtraWide, LaneKind::kWide}) {
    const bool ewl = kind == LaneKind::kExtraWide;
    backup();
    const int fixed =
        cascade_stage(kind, *wide_resolver_, config.wide_lane_ar.min_fixed, dim, &ratio);
    if (fixed < 0)
      continue;  // no candidates of this kind
    ++(ewl ? counters.ewl_attempts : counters.wl_attempts);
    if (fixed == 0) {
      ++(ewl ? counters.ewl_rejected : counters.wl_rejected);
      continue;
    }
    if (lane_residual_cycles(in, kind, cx_.data()) > config.wide_lane_check_cycles) {
      ++counters.lane_check_rejected;
      restore(kind);
      stopped = true;
      break;
    }
    ++(ewl ? counters.ewl_fixed : counters.wl_fixed);
    (ewl ? out.num_extra_wide_fixed : out.num_wide_fixed) = fixed;
  }
  out.ratio = ratio;
  for (int i = 0; i < n && out.num_lanes < static_cast<int>(out.lanes.size()); ++i) {
    const CascadeRow& row = rows_[static_cast<std::size_t>(i)];
    if (!row.fixed || row.kind == LaneKind::kNarrow)
      continue;
    const CascadeSat& cs = sats_[static_cast<std::size_t>(row.sat)];
    const LaneRow* lane = nullptr;
    for (int r = 0; r < cs.num_rows; ++r) {
      if (cs.rows[static_cast<std::size_t>(r)].kind == row.kind)
        lane = &cs.rows[static_cast<std::size_t>(r)];
    }
    if (lane == nullptr)
      continue;
    RtkAmbiguityOutput::FixedLane& fl = out.lanes[static_cast<std::size_t>(out.num_lanes)];
    fl.kind = row.kind;
    fl.value = row.value;
    int t = 0;
    for (int f = 0; f < kLaneSlots && t < 4; ++f) {
      const auto fs = static_cast<std::size_t>(f);
      if (lane->coef[fs] == 0)
        continue;
      fl.group[static_cast<std::size_t>(t)] = cs.group[fs];
      fl.k[static_cast<std::size_t>(t)] = cs.k[fs];
      fl.coef[static_cast<std::size_t>(t++)] = lane->coef[fs];
      fl.group[static_cast<std::size_t>(t)] = cs.group[fs];
      fl.k[static_cast<std::size_t>(t)] = cs.k_ref[fs];
      fl.coef[static_cast<std::size_t>(t++)] = -lane->coef[fs];
    }
    if (t == 4)
      ++out.num_lanes;
  }
  if (out.num_wide_fixed > 0) {
    out.wide_lane_fixed = true;
    out.wide_lane_position = Eigen::Vector3d(cx_[0], cx_[1], cx_[2]);
    out.wide_lane_cov = p.topLeftCorner<3, 3>();
  }
  if (stopped)
    return Status::success();

  // N1 with the resolver of the direct path (partial AR).
  ++counters.ar_attempts;
  const int fixed = cascade_stage(LaneKind::kNarrow, *resolver_, config.ar.min_fixed, dim, &ratio);
  if (fixed != 0)
    out.ratio = ratio;
  if (fixed <= 0) {
    ++counters.ar_failed;
    return Status::success();
  }

  // Slot integers, then the check of every fixed DD phase residual.
  const Eigen::Vector3d p_fix(cx_[0], cx_[1], cx_[2]);
  compute_group_errors(in, p_fix.data());
  int s = 0;
  double worst = 0.0;
  for (int c = 0; c < num_sats_; ++c) {
    const CascadeSat& cs = sats_[static_cast<std::size_t>(c)];
    std::array<double, kLaneSlots> value{};
    std::array<bool, kLaneSlots> known{};
    for (int r = 0; r < cs.num_rows; ++r) {
      const CascadeRow& row =
          rows_[static_cast<std::size_t>(cs.row_index[static_cast<std::size_t>(r)])];
      value[static_cast<std::size_t>(r)] = row.value;
      known[static_cast<std::size_t>(r)] = row.fixed;
    }
    std::array<double, kLaneSlots> slot_value{};
    std::array<bool, kLaneSlots> slot_known{};
    lanes_to_slots(cs.has, cs.rows, cs.num_rows, value, known, slot_value, slot_known);
    for (int f = 0; f < kLaneSlots && s < kRtkMaxFixed; ++f) {
      const auto fs = static_cast<std::size_t>(f);
      if (!slot_known[fs])
        continue;
      const double lambda = group_at(cs.group[fs]).factor->group().wavelength_m();
      const double e = dd_error(cs.group[fs], cs.k[fs], cs.k_ref[fs]) - lambda * slot_value[fs];
      worst = std::max(worst, std::abs(e));
      const auto ss = static_cast<std::size_t>(s++);
      out.fixed_group[ss] = cs.group[fs];
      out.fixed_sat[ss] = cs.k[fs];
      out.fixed_ref[ss] = cs.k_ref[fs];
      out.fixed_value[ss] = slot_value[fs];
    }
  }
  out.max_fixed_residual_m = worst;
  if (worst > config.fix_check_m) {
    ++counters.fix_check_rejected;
    return Status::success();
  }
  out.fixed = true;
  out.fixed_position = p_fix;
  out.fixed_cov = p.topLeftCorner<3, 3>();
  out.num_fixed = s;
  return Status::success();
}

int RtkAmbiguityStage::cascade_stage(LaneKind kind, AmbiguityResolver& resolver, int min_count,
                                     int dim, double* ratio) {
  int cnt = 0;
  for (int i = 0; i < num_rows_ && cnt < kMaxAmbiguities; ++i) {
    const CascadeRow& row = rows_[static_cast<std::size_t>(i)];
    if (row.kind == kind && !row.fixed)
      sub_index_[static_cast<std::size_t>(cnt++)] = i;
  }
  if (cnt == 0 || cnt < min_count)
    return -1;
  for (int a = 0; a < cnt; ++a) {
    const int ia = 3 + sub_index_[static_cast<std::size_t>(a)];
    sub_a_[static_cast<std::size_t>(a)] = cx_[static_cast<std::size_t>(ia)];
    sub_priority_[static_cast<std::size_t>(a)] =
        sats_[static_cast<std::size_t>(rows_[static_cast<std::size_t>(ia - 3)].sat)].elevation;
    for (int b = 0; b < cnt; ++b) {
      const int ib = 3 + sub_index_[static_cast<std::size_t>(b)];
      sub_q_[static_cast<std::size_t>(a * cnt + b)] =
          cp_[static_cast<std::size_t>(ia) * static_cast<std::size_t>(dim) +
              static_cast<std::size_t>(ib)];
    }
  }
  AmbiguityFix fix;
  const Status resolved = resolver.resolve(
      std::span<const double>(sub_a_.data(), static_cast<std::size_t>(cnt)), sub_q_.data(), cnt,
      std::span<const double>(sub_priority_.data(), static_cast<std::size_t>(cnt)), &fix);
  *ratio = fix.ratio;
  if (!resolved.ok() || !fix.fixed)
    return 0;
  int s = 0;
  for (int a = 0; a < cnt; ++a) {
    if (!fix.used[static_cast<std::size_t>(a)])
      continue;
    fix_index_[static_cast<std::size_t>(s)] = 3 + sub_index_[static_cast<std::size_t>(a)];
    fix_value_[static_cast<std::size_t>(s++)] = fix.value[static_cast<std::size_t>(a)];
  }
  if (s == 0)
    return 0;
  const Status conditioned = conditioner_->condition(
      std::span<double>(cx_.data(), static_cast<std::size_t>(dim)),
      std::span<double>(cp_.data(), static_cast<std::size_t>(dim) * static_cast<std::size_t>(dim)),
      dim, std::span<const int>(fix_index_.data(), static_cast<std::size_t>(s)),
      std::span<const double>(fix_value_.data(), static_cast<std::size_t>(s)));
  if (!conditioned.ok())
    return 0;
  for (int i = 0; i < s; ++i) {
    CascadeRow& row = rows_[static_cast<std::size_t>(fix_index_[static_cast<std::size_t>(i)] - 3)];
    row.fixed = true;
    row.value = fix_value_[static_cast<std::size_t>(i)];
  }
  return s;
}

void RtkAmbiguityStage::compute_group_errors(const RtkAmbiguityInput& in, const double* p) {
  for (int gi = 0; gi < in.num_groups; ++gi) {
    const auto& grp = in.groups[static_cast<std::size_t>(gi)];
    auto& e = group_e_[static_cast<std::size_t>(gi)];
    e[0] = 0.0;
    grp.factor->group().errors(p, nullptr, e.data() + 1, nullptr);
  }
}

double RtkAmbiguityStage::dd_error(int group, int k, int k_ref) const {
  const auto& e = group_e_[static_cast<std::size_t>(group)];
  return e[static_cast<std::size_t>(k)] - e[static_cast<std::size_t>(k_ref)];
}

double RtkAmbiguityStage::lane_residual_cycles(const RtkAmbiguityInput& in, LaneKind kind,
                                               const double* p) {
  compute_group_errors(in, p);
  double worst = 0.0;
  for (int i = 0; i < num_rows_; ++i) {
    const CascadeRow& row = rows_[static_cast<std::size_t>(i)];
    if (row.kind != kind || !row.fixed)
      continue;
    const CascadeSat& cs = sats_[static_cast<std::size_t>(row.sat)];
    const LaneRow* lane = nullptr;
    for (int r = 0; r < cs.num_rows; ++r) {
      if (cs.rows[static_cast<std::size_t>(r)].kind == kind)
        lane = &cs.rows[static_cast<std::size_t>(r)];
    }
    if (lane == nullptr)
      continue;
    // sum over slots of coef * (DD phase minus geometry) / lambda, minus the integer.
    double cycles = -row.value;
    for (int f = 0; f < kLaneSlots; ++f) {
      const auto fs = static_cast<std::size_t>(f);
      if (lane->coef[fs] == 0)
        continue;
      const double lambda =
          in.groups[static_cast<std::size_t>(cs.group[fs])].factor->group().wavelength_m();
      cycles += lane->coef[fs] * dd_error(cs.group[fs], cs.k[fs], cs.k_ref[fs]) / lambda;
    }
    worst = std::max(worst, std::abs(cycles));
  }
  return worst;
}

}  // namespace gici::gnss
