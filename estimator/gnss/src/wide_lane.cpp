#include "gici/estimator/gnss/wide_lane.hpp"

#include <cmath>

namespace gici::gnss {

int lane_rows(const std::array<bool, kLaneSlots>& has, std::array<LaneRow, kLaneSlots>& rows) {
  if (!has[0])
    return 0;
  int n = 0;
  if (has[1] && has[2])
    rows[static_cast<std::size_t>(n++)] = LaneRow{LaneKind::kExtraWide, {0, 1, -1}};
  if (has[1]) {
    rows[static_cast<std::size_t>(n++)] = LaneRow{LaneKind::kWide, {1, -1, 0}};
  } else if (has[2]) {
    rows[static_cast<std::size_t>(n++)] = LaneRow{LaneKind::kWide, {1, 0, -1}};
  }
  rows[static_cast<std::size_t>(n++)] = LaneRow{LaneKind::kNarrow, {1, 0, 0}};
  return n;
}

void lanes_to_slots(const std::array<bool, kLaneSlots>& has,
                    const std::array<LaneRow, kLaneSlots>& rows, int num_rows,
                    const std::array<double, kLaneSlots>& value,
                    const std::array<bool, kLaneSlots>& known,
                    std::array<double, kLaneSlots>& slot_value,
                    std::array<bool, kLaneSlots>& slot_known) {
  slot_value = {};
  slot_known = {};
  int ewl = -1, wl = -1, n1 = -1;
  for (int r = 0; r < num_rows; ++r) {
    const auto& row = rows[static_cast<std::size_t>(r)];
    if (row.kind == LaneKind::kExtraWide)
      ewl = r;
    else if (row.kind == LaneKind::kWide)
      wl = r;
    else
      n1 = r;
  }
  const auto fixed = [&](int r) { return r >= 0 && known[static_cast<std::size_t>(r)]; };
  const auto val = [&](int r) { return value[static_cast<std::size_t>(r)]; };
  if (!has[0] || !fixed(n1))
    return;
  slot_value[0] = val(n1);
  slot_known[0] = true;
  if (!fixed(wl))
    return;
  // The wide lane pairs slot 0 with slot 1 when it is there, else with slot 2.
  const int second = rows[static_cast<std::size_t>(wl)].coef[1] != 0 ? 1 : 2;
  const auto s = static_cast<std::size_t>(second);
  slot_value[s] = val(n1) - val(wl);
  slot_known[s] = has[s];
  if (second == 1 && has[2] && fixed(ewl)) {
    slot_value[2] = slot_value[1] - val(ewl);
    slot_known[2] = true;
  }
}

Status GaussianConditioner::condition(std::span<double> x, std::span<double> p, int dim,
                                      std::span<const int> idx, std::span<const double> value) {
  const int s = static_cast<int>(idx.size());
  if (dim < 1 || dim > kMaxCascadeDim)
    return make_error(Errc::kInvalidArgument, "conditional update: dimension {} (1..{})", dim,
                      kMaxCascadeDim);
  if (s < 1 || s > kMaxAmbiguities || value.size() < idx.size())
    return make_error(Errc::kInvalidArgument, "conditional update: {} fixed entries (1..{})", s,
                      kMaxAmbiguities);
  if (x.size() < static_cast<std::size_t>(dim) ||
      p.size() < static_cast<std::size_t>(dim) * static_cast<std::size_t>(dim))
    return make_error(Errc::kInvalidArgument, "conditional update: buffers shorter than {}", dim);
  for (int i = 0; i < s; ++i) {
    const int ii = idx[static_cast<std::size_t>(i)];
    if (ii < 0 || ii >= dim)
      return make_error(Errc::kInvalidArgument, "conditional update: index {} outside 0..{}", ii,
                        dim - 1);
    for (int j = 0; j < i; ++j) {
      if (idx[static_cast<std::size_t>(j)] == ii)
        return make_error(Errc::kInvalidArgument, "conditional update: index {} twice", ii);
    }
  }
  using RowMap = Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>;
  RowMap pm(p.data(), dim, dim);
  Eigen::Map<Eigen::VectorXd> xm(x.data(), dim);
  pss_.resize(s, s);
  psx_.resize(s, dim);
  innovation_.resize(s);
  for (int i = 0; i < s; ++i) {
    const int ii = idx[static_cast<std::size_t>(i)];
    innovation_(i) = xm(ii) - value[static_cast<std::size_t>(i)];
    psx_.row(i) = pm.row(ii);
    for (int j = 0; j < s; ++j)
      pss_(i, j) = pm(ii, idx[static_cast<std::size_t>(j)]);
  }
  llt_.compute(pss_);
  if (llt_.info() != Eigen::Success)
    return make_error(Errc::kInvalidArgument,
                      "conditional update: covariance of the fixed entries not positive definite");
  gain_ = llt_.solve(psx_);  // P_SS^-1 P_Sx
  xm.noalias() -= gain_.transpose() * innovation_;
  pm.noalias() -= psx_.transpose() * gain_;
  for (int i = 0; i < s; ++i) {
    const int ii = idx[static_cast<std::size_t>(i)];
    xm(ii) = value[static_cast<std::size_t>(i)];
    pm.row(ii).setZero();
    pm.col(ii).setZero();
  }
  // Keep it symmetric against rounding.
  for (int i = 0; i < dim; ++i) {
    for (int j = i + 1; j < dim; ++j) {
      const double m = 0.5 * (pm(i, j) + pm(j, i));
      pm(i, j) = m;
      pm(j, i) = m;
    }
  }
  return Status::success();
}

}  // namespace gici::gnss
