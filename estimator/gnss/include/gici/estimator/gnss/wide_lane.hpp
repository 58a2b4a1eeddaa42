// The pieces of the wide-lane / extra-wide-lane ambiguity cascade of RTK
// with three frequencies (rtk_ambiguity.cpp uses them; docs/architecture.md,
// "Ambiguity resolution").
//
// Lane transform. For one satellite with double-difference ambiguities
// (a_0, a_1, a_2) on the three frequency slots (GPS/QZSS L1 L2 L5, Galileo
// E1 E5b E5a, BeiDou B1I B2I B3I), the integer unimodular transform
//
//   [EWL]   [0  1 -1] [a_0]        a_0 = N1
//   [WL ] = [1 -1  0] [a_1],       a_1 = N1 - WL
//   [N1 ]   [1  0  0] [a_2]        a_2 = N1 - WL - EWL
//
// (det = 1) maps them to the extra-wide lane (slot 1 minus slot 2: GPS L2-L5
// 5.86 m, Galileo E5b-E5a 9.77 m, BeiDou B2I-B3I 4.88 m), the wide lane
// (slot 0 minus slot 1: 0.86 m, 0.81 m, 0.85 m) and the first-frequency
// ambiguity. With only slots 0 and 1: (WL, N1); with only slots 0 and 2 the
// wide lane is a_0 - a_2 (GPS L1-L5 0.75 m); with slot 0 alone: N1. Each of
// these is unimodular too, so the transform of a whole DD vector (block
// diagonal over satellites) is, and integers map back to integers.
//
// Conditional update. For a Gaussian vector x with covariance P, fixing the
// entries S to integers z gives
//
//   x' = x - P_xS P_SS^-1 (x_S - z),   P' = P - P_xS P_SS^-1 P_Sx,
//
// the estimate of every other entry (position, lanes not yet fixed) given
// the fixed ones. The cascade applies it once per stage (EWL, then WL, then
// N1). GaussianConditioner holds its work space at fixed maximum sizes;
// condition() allocates nothing.
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <span>

#include "gici/core/result.hpp"
#include "gici/estimator/gnss/ambiguity.hpp"

namespace gici::gnss {

inline constexpr int kLaneSlots = 3;

enum class LaneKind : std::uint8_t { kExtraWide, kWide, kNarrow };

// One transformed ambiguity: sum over slots of coef[slot] * a_slot.
struct LaneRow {
  LaneKind kind = LaneKind::kNarrow;
  std::array<int, kLaneSlots> coef{};
};

// The rows for a satellite whose DD ambiguities exist on the slots `has`
// (slot 0 is needed: without it no row). Order: EWL, WL, N1 as present.
// Returns the number of rows (0..3).
int lane_rows(const std::array<bool, kLaneSlots>& has, std::array<LaneRow, kLaneSlots>& rows);

// The slot integers from the rows' integers: value[r] for row r, known[r]
// when it was fixed. slot_value/slot_known: the slots that follow (a_0 from
// N1; a_1 from N1 and WL; a_2 from those and the EWL, or from N1 and the
// L1-L5 wide lane).
void lanes_to_slots(const std::array<bool, kLaneSlots>& has,
                    const std::array<LaneRow, kLaneSlots>& rows, int num_rows,
                    const std::array<double, kLaneSlots>& value,
                    const std::array<bool, kLaneSlots>& known,
                    std::array<double, kLaneSlots>& slot_value,
                    std::array<bool, kLaneSlots>& slot_known);

// Dimension bounds of the cascade: position plus up to three lanes per DD.
inline constexpr int kMaxLaneRows = kLaneSlots * kMaxAmbiguities;
inline constexpr int kMaxCascadeDim = 3 + kMaxLaneRows;

class GaussianConditioner {
 public:
  // x: dim values; p: dim x dim row-major symmetric covariance; idx: the
  // entries fixed to value (distinct, < dim, at most kMaxAmbiguities).
  // Errors: dim outside 1..kMaxCascadeDim, bad indices, P_SS not positive
  // definite. On success the fixed entries hold their values exactly and
  // their rows and columns of p are zero.
  Status condition(std::span<double> x, std::span<double> p, int dim, std::span<const int> idx,
                   std::span<const double> value);

 private:
  using SMat =
      Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxAmbiguities, kMaxAmbiguities>;
  SMat pss_;
  Eigen::LLT<SMat> llt_;
  // P_SS^-1 P_Sx, s x dim.
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxAmbiguities, kMaxCascadeDim> gain_;
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxAmbiguities, kMaxCascadeDim> psx_;
  Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxAmbiguities, 1> innovation_;
};

}  // namespace gici::gnss
