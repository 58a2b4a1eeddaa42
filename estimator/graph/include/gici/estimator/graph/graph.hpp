// The sliding-window factor graph every estimator builds on.
//
// States are keyed by board time and kept in a window of fixed capacity, in
// time order. Parameter blocks (position, velocity, clocks, attitude, ...)
// belong to a state or to no state (ambiguities, biases: blocks that live
// across states). Residual blocks join any blocks. Everything is drawn from
// pools sized once by GraphConfig; the one ceres::Problem lives as long as the
// graph and is updated in place (AddResidualBlock / RemoveResidualBlock /
// RemoveParameterBlock, fast removal on). Ceres owns nothing: cost functions,
// losses, manifolds and parameter memory are ours (pools).
//
// Marginalisation (marginalize_state / marginalize_blocks) removes a set of
// blocks M and every residual touching them, and leaves a MarginalPriorFactor
// on the kept blocks K those residuals touched: with H, b the Gauss-Newton
// information and gradient of the removed residuals at the current values
// (tangent space, ordering [M, K]),
//   H* = H_kk - H_km H_mm^+ H_mk,   b* = b_k - H_km H_mm^+ b_m,
// H_mm^+ the pseudo-inverse from the eigen-decomposition of H_mm keeping
// eigenvalues above eigen_threshold * (largest eigenvalue), and H* = V L V^T
// split the same way into J = L^1/2 V^T, r0 = L^-1/2 V^T b*. A block of M with
// no residual is simply removed; a block of K that ends with neither another
// residual nor information in the prior (its column of J is zero) is removed
// too. Both are counted (blocks_dropped_unconnected), never an error.
//
// Budget: solve() runs Ceres with max_iterations and max_solver_time_s. When
// Ceres stops on the time budget the values it leaves are kept (the trust
// region only accepts steps that lower the cost, so they are the best iterate
// reached); the solve is counted in solves_over_time and reported. The next
// solve starts from those values; nothing is re-done.
//
// Allocation: graph bookkeeping, factor arming, the marginalisation algebra
// and the prior allocate nothing after create(). ceres::Problem allocates one
// node per AddResidualBlock/AddParameterBlock (and frees it on removal), and
// Solve() allocates its internal program and summary: those are Ceres'.
#pragma once

#include <ceres/manifold.h>
#include <ceres/problem.h>
#include <ceres/solver.h>

#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "gici/core/result.hpp"
#include "gici/core/time.hpp"
#include "gici/estimator/graph/block_math.hpp"
#include "gici/estimator/graph/factors.hpp"
#include "gici/estimator/graph/latest_state.hpp"

namespace gici::graph {

struct GraphConfig {
  // Pool sizes.
  int window_size = 10;     // states in the window
  int max_satellites = 40;  // for the block and residual pools
  int max_frequencies = 3;
  int max_blocks_per_state = 6;     // position, velocity, clocks, attitude, ...
  int extra_blocks = 16;            // stateless blocks beyond satellites x frequencies
  int max_residuals = 0;            // 0: window * (2 * satellites * frequencies + 8) + priors
  int max_priors = 4;               // marginal priors alive at once
  int max_marginal_dimension = 0;   // tangent size of [M, K]; 0: derived (see graph.cpp)
  int max_residual_size = 32;       // rows of any factor other than a prior
  int max_blocks_per_residual = 4;  // for factors other than a prior
  // Budget.
  int max_iterations = 10;
  double max_solver_time_s = 0.05;
  int solve_time_history = 4096;  // solves kept for solve_time_stats()
  // Numerics.
  double eigen_threshold = 1e-12;  // relative to the largest eigenvalue
  ceres::LinearSolverType linear_solver = ceres::DENSE_QR;
  double function_tolerance = 1e-12;
  double gradient_tolerance = 1e-14;
  double parameter_tolerance = 1e-12;
  double initial_trust_region_radius = 1e4;
};

struct StateId {
  std::int32_t index = -1;
  std::uint32_t generation = 0;
  [[nodiscard]] bool valid() const noexcept { return index >= 0; }
};
struct BlockId {
  std::int32_t index = -1;
  std::uint32_t generation = 0;
  [[nodiscard]] bool valid() const noexcept { return index >= 0; }
};
struct ResidualId {
  std::int32_t index = -1;
  std::uint32_t generation = 0;
  [[nodiscard]] bool valid() const noexcept { return index >= 0; }
};

struct GraphCounters {
  std::uint64_t states_appended = 0;
  std::uint64_t states_inserted = 0;
  std::uint64_t states_prepended = 0;
  std::uint64_t marginalizations = 0;
  std::uint64_t blocks_marginalized = 0;
  std::uint64_t blocks_dropped_unconnected = 0;  // removed with no information to keep
  std::uint64_t eigenvalues_dropped = 0;         // below the threshold, H_mm and H*
  std::uint64_t solves = 0;
  std::uint64_t solves_over_time = 0;           // stopped by max_solver_time_s
  std::uint64_t solves_at_iteration_limit = 0;  // stopped by max_iterations
  std::uint64_t solves_failed = 0;              // Ceres FAILURE / USER_FAILURE
  double last_solve_time_s = 0.0;
  double max_solve_time_s = 0.0;
  double total_solve_time_s = 0.0;
  int residuals_high_water = 0;
  int blocks_high_water = 0;
};

enum class SolveStop : std::uint8_t { kConverged, kIterationLimit, kTimeLimit, kFailed, kEmpty };

// Over the last GraphConfig::solve_time_history solves (nearest-rank percentiles).
struct SolveTimeStats {
  int samples = 0;
  double median_s = 0.0;
  double p99_s = 0.0;
  double max_s = 0.0;
};

struct SolveReport {
  SolveStop stop = SolveStop::kEmpty;
  int iterations = 0;
  double solve_time_s = 0.0;  // wall time of Solve()
  double initial_cost = 0.0;
  double final_cost = 0.0;
};

class Graph {
 public:
  static Result<std::unique_ptr<Graph>> create(const GraphConfig& config);
  ~Graph();
  Graph(const Graph&) = delete;
  Graph& operator=(const Graph&) = delete;

  // --- States (time order kept; an equal time is an error) -----------------
  // After the newest state.
  Result<StateId> append_state(BoardTime t);
  // Strictly between the oldest and the newest state.
  Result<StateId> insert_state(BoardTime t);
  // Before the oldest state (a late measurement).
  Result<StateId> prepend_state(BoardTime t);

  [[nodiscard]] int num_states() const noexcept { return num_states_; }
  [[nodiscard]] bool full() const noexcept { return num_states_ == config_.window_size; }
  // i = 0 oldest .. num_states()-1 newest.
  [[nodiscard]] StateId state_at(int i) const noexcept;
  [[nodiscard]] Result<BoardTime> state_time(StateId state) const;
  [[nodiscard]] StateId find_state(BoardTime t) const noexcept;
  // Blocks of a state, in the order they were added.
  [[nodiscard]] std::span<const BlockId> state_blocks(StateId state) const noexcept;

  // --- Parameter blocks ------------------------------------------------------
  // owner: a state, or an invalid StateId for a stateless block.
  Result<BlockId> add_block(StateId owner, BlockKind kind, std::span<const double> initial);
  Status set_constant(BlockId block, bool constant);
  // Removes a block and every residual touching it (no prior kept).
  Status remove_block(BlockId block);
  [[nodiscard]] double* values(BlockId block) noexcept;
  [[nodiscard]] const double* values(BlockId block) const noexcept;
  [[nodiscard]] bool alive(BlockId block) const noexcept;
  [[nodiscard]] int num_blocks() const noexcept { return num_blocks_; }
  [[nodiscard]] int residual_count(BlockId block) const noexcept;

  // --- Residual blocks ------------------------------------------------------
  // `factor` (and `loss`, may be null) stay ours; `releaser` (may be null) gets
  // the factor back when the residual is removed or marginalised.
  Result<ResidualId> add_residual(ceres::CostFunction* factor, ceres::LossFunction* loss,
                                  std::span<const BlockId> blocks,
                                  FactorReleaser* releaser = nullptr);
  Status remove_residual(ResidualId residual);
  [[nodiscard]] int num_residuals() const noexcept { return num_residuals_; }
  [[nodiscard]] int num_priors() const noexcept;

  // --- Marginalisation ------------------------------------------------------
  // Removes the state and its blocks, keeping their information in a prior.
  Status marginalize_state(StateId state);
  Status marginalize_oldest() { return marginalize_state(state_at(0)); }
  // Removes any set of blocks the same way (e.g. ambiguities of a lost satellite).
  Status marginalize_blocks(std::span<const BlockId> blocks);

  // --- Translation ----------------------------------------------------------------
  // Moves 3-value vector blocks (positions) by delta: their values and, in
  // every marginal prior on them, their linearisation point x0, so that each
  // prior's residual is unchanged. The caller moves the measurements of its
  // own factors on those blocks (e.g. re-anchoring a window onto a displaced
  // antenna). Every block must be alive and a 3-value vector block, else
  // nothing moves (an error). Allocates nothing.
  Status translate_blocks(std::span<const BlockId> blocks, const Eigen::Vector3d& delta);

  // --- Solving ------------------------------------------------------------------
  SolveReport solve();
  // Copies the newest state's blocks (at most kMaxPublishedBlocks) into `out`.
  void snapshot_newest(LatestState& out) const noexcept;

  [[nodiscard]] const GraphCounters& counters() const noexcept { return counters_; }
  // Median, p99 and max of the recent solve times; allocates nothing.
  [[nodiscard]] SolveTimeStats solve_time_stats() const noexcept;
  [[nodiscard]] const GraphConfig& config() const noexcept { return config_; }
  [[nodiscard]] ceres::Problem& problem() noexcept { return *problem_; }

 private:
  struct State;
  struct Block;
  struct Residual;
  struct Marginalizer;

  explicit Graph(const GraphConfig& config);
  Result<StateId> place_state(BoardTime t, int position);
  Block* block(BlockId id) noexcept;
  const Block* block(BlockId id) const noexcept;
  State* state(StateId id) noexcept;
  const State* state(StateId id) const noexcept;
  void remove_residual_slot(int index) noexcept;
  void remove_block_slot(int index) noexcept;
  Status marginalize_marked();
  Status build_prior(int kept_blocks, int m_dim, int k_dim);
  void drop_unconnected_stateless_blocks() noexcept;

  GraphConfig config_;
  GraphCounters counters_;
  std::unique_ptr<ceres::Problem> problem_;
  ceres::Solver::Options solver_options_;
  ceres::QuaternionManifold quaternion_manifold_;

  std::vector<State> states_;
  std::vector<int> order_;  // state slot indices, oldest first
  int num_states_ = 0;
  std::vector<int> free_states_;

  std::vector<Block> blocks_;
  std::vector<int> free_blocks_;
  int num_blocks_ = 0;

  std::vector<Residual> residuals_;
  std::vector<int> free_residuals_;
  std::vector<int> free_prior_slots_;
  std::vector<int> residual_storage_;  // block slots of every residual
  int num_residuals_ = 0;
  std::vector<double*> param_scratch_;
  std::vector<BlockId> param_block_ids_;

  std::vector<double> solve_times_;  // ring of the recent solve times
  int solve_times_count_ = 0;
  int solve_times_next_ = 0;
  mutable std::vector<double> solve_times_sorted_;

  std::unique_ptr<FactorPool<MarginalPriorFactor>> priors_;
  std::unique_ptr<Marginalizer> marg_;
};

}  // namespace gici::graph
