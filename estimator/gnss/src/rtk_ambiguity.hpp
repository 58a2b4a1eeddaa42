// The ambiguity-resolution stage of RtkSolver (private to rtk.cpp): the
// float covariance of the newest position and the SD ambiguities of the
// epoch, their between-satellite differences, AmbiguityResolver, the
// conditional update of the position and the check of the fixed residuals.
#pragma once

#include <ceres/covariance.h>

#include <Eigen/Core>
#include <array>
#include <memory>
#include <vector>

#include "gici/core/result.hpp"
#include "gici/estimator/gnss/ambiguity.hpp"
#include "gici/estimator/gnss/double_difference.hpp"
#include "gici/estimator/gnss/rtk.hpp"
#include "gici/estimator/gnss/wide_lane.hpp"
#include "gici/estimator/graph/graph.hpp"

namespace gici::gnss {

inline constexpr int kRtkMaxGroups = kNumSystems * kRtkMaxFrequencies;
// Fixed DDs of one epoch: per frequency slot, up to kMaxAmbiguities each.
inline constexpr int kRtkMaxFixed = kRtkMaxFrequencies * kMaxAmbiguities;

struct RtkAmbiguityInput {
  struct Group {
    int count = 0;  // satellites, [0] the reference
    const DdPhaseFactor* factor = nullptr;
    GnssSystem system = GnssSystem::kGps;
    int slot = 0;  // frequency slot (rtk_band)
    std::array<graph::BlockId, kMaxDdGroupSize> blocks{};
    std::array<double, kMaxDdGroupSize> elevation{};
    std::array<int, kMaxDdGroupSize> sat{};  // sat_index()
  };
  graph::Graph* graph = nullptr;
  graph::BlockId position;
  int num_groups = 0;
  std::array<Group, kRtkMaxGroups> groups{};
};

struct RtkAmbiguityOutput {
  Eigen::Matrix3d float_cov = Eigen::Matrix3d::Zero();
  bool fixed = false;
  Eigen::Vector3d fixed_position = Eigen::Vector3d::Zero();
  Eigen::Matrix3d fixed_cov = Eigen::Matrix3d::Zero();
  int num_fixed = 0;
  int num_candidates = 0;
  double ratio = 0.0;
  double max_fixed_residual_m = 0.0;
  // The fixed DDs: group (index into the input), satellite k against the
  // satellite k_ref of the same group (0, the group's reference, unless the
  // cascade chose another), integer value (cycles).
  std::array<int, kRtkMaxFixed> fixed_group{};
  std::array<int, kRtkMaxFixed> fixed_sat{};
  std::array<int, kRtkMaxFixed> fixed_ref{};
  std::array<double, kRtkMaxFixed> fixed_value{};
  // The cascade (frequencies == 3): extra-wide and wide lanes fixed, and the
  // position conditioned on them (valid when wide_lane_fixed: at least one
  // wide lane fixed and its residual check passed), used as the float
  // solution when the first-frequency stage does not fix.
  bool cascade = false;
  // The lanes that passed their check (the first term is the satellite on
  // the lane's first slot; then its reference, the second slot and its
  // reference): sum_t coef_t a_t = value over SD ambiguity (group, k).
  struct FixedLane {
    LaneKind kind = LaneKind::kWide;
    std::array<int, 4> group{};
    std::array<int, 4> k{};
    std::array<double, 4> coef{};
    double value = 0.0;
  };
  std::array<FixedLane, 2 * kMaxAmbiguities> lanes{};
  int num_lanes = 0;
  int num_extra_wide_fixed = 0;
  int num_wide_fixed = 0;
  bool wide_lane_fixed = false;
  Eigen::Vector3d wide_lane_position = Eigen::Vector3d::Zero();
  Eigen::Matrix3d wide_lane_cov = Eigen::Matrix3d::Zero();
};

class RtkAmbiguityStage {
 public:
  Status init(const RtkConfig& config);
  // Fills out.float_cov always (when the covariance is computable), the
  // fix when config.ambiguity_resolution and the resolver validates one.
  Status run(const RtkAmbiguityInput& in, const RtkConfig& config, RtkCounters& counters,
             RtkAmbiguityOutput& out);

 private:
  // One satellite of the cascade: its DDs per slot against the system's
  // cascade reference (group index, satellite and reference within it).
  struct CascadeSat {
    std::array<bool, kLaneSlots> has{};
    std::array<int, kLaneSlots> group{};
    std::array<int, kLaneSlots> k{};
    std::array<int, kLaneSlots> k_ref{};
    std::array<LaneRow, kLaneSlots> rows{};
    std::array<int, kLaneSlots> row_index{};  // into the cascade vector
    int num_rows = 0;
    double elevation = 0.0;
  };
  // A lane of the cascade vector: sum of coef * SD ambiguity (SD columns).
  struct CascadeRow {
    LaneKind kind = LaneKind::kNarrow;
    int sat = 0;  // into sats_
    int terms = 0;
    std::array<int, 2 * kLaneSlots> col{};
    std::array<double, 2 * kLaneSlots> coef{};
    bool fixed = false;
    double value = 0.0;
  };
  Status run_cascade(const RtkAmbiguityInput& in, const RtkConfig& config, RtkCounters& counters,
                     int m, const std::array<int, kRtkMaxGroups>& offset, RtkAmbiguityOutput& out);
  // One stage: resolve the unfixed lanes of `kind`, condition on the fixed
  // ones. Returns how many were fixed (0: none validated).
  // -1: fewer than min_count candidates (not attempted).
  int cascade_stage(LaneKind kind, AmbiguityResolver& resolver, int min_count, int dim,
                    double* ratio);
  // DD phase minus geometry (m, no ambiguity) of every group at p, then of
  // satellite k against satellite k_ref of a group.
  void compute_group_errors(const RtkAmbiguityInput& in, const double* p);
  [[nodiscard]] double dd_error(int group, int k, int k_ref) const;
  // Largest |residual| (cycles of its combination) of the fixed lanes of
  // `kind` at position p.
  double lane_residual_cycles(const RtkAmbiguityInput& in, LaneKind kind, const double* p);

  std::unique_ptr<ceres::Covariance> covariance_;
  std::unique_ptr<AmbiguityResolver> resolver_;
  std::unique_ptr<AmbiguityResolver> wide_resolver_;
  std::unique_ptr<GaussianConditioner> conditioner_;
  std::vector<CascadeSat> sats_;
  std::vector<CascadeRow> rows_;
  int num_sats_ = 0;
  int num_rows_ = 0;
  std::vector<double> cx_;  // [p, lanes]
  std::vector<double> cp_;  // their covariance, row-major
  std::vector<double> cx_backup_, cp_backup_;
  std::array<std::array<double, kMaxDdGroupSize>, kRtkMaxGroups> group_e_{};
  std::vector<double> sub_a_, sub_q_, sub_priority_, fix_value_;
  std::vector<int> sub_index_, fix_index_;
  std::vector<const double*> blocks_;
  Eigen::MatrixXd q_;     // [p, a] joint covariance
  Eigen::MatrixXd d_;     // DD operator on the ambiguities
  Eigen::MatrixXd q_dd_;  // DD covariance
  Eigen::MatrixXd q_pd_;  // position - DD covariance
  Eigen::VectorXd a_dd_;
  std::vector<double> priority_;
  std::vector<int> dd_group_, dd_sat_;
};

}  // namespace gici::gnss
