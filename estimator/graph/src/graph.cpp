#include "gici/estimator/graph/graph.hpp"

#include <ceres/loss_function.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <string_view>

namespace gici::graph {
namespace {

constexpr int kMaxStateBlocks = 16;
constexpr int kEigenBucket = 16;  // eigen solvers exist for sizes 16, 32, ... (zero padded)

using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

}  // namespace

struct Graph::State {
  bool used = false;
  std::uint32_t generation = 0;
  std::int64_t t_ns = 0;
  int num_blocks = 0;
  std::array<BlockId, kMaxStateBlocks> blocks{};
};

struct Graph::Block {
  bool used = false;
  bool constant = false;
  std::uint32_t generation = 0;
  BlockKind kind = BlockKind::kVector;
  int ambient = 0;
  int tangent = 0;
  int owner = -1;     // state slot, -1 stateless
  int residuals = 0;  // residual blocks touching it
  int mark = -1;      // marginalisation: -1 none, 0 marginalised (M), 1 kept (K)
  int offset = 0;     // marginalisation: tangent offset in [M, K]
  alignas(16) double values[kMaxBlockAmbient] = {};
};

struct Graph::Residual {
  bool used = false;
  std::uint32_t generation = 0;
  ceres::ResidualBlockId id = nullptr;
  ceres::CostFunction* factor = nullptr;
  ceres::LossFunction* loss = nullptr;
  FactorReleaser* releaser = nullptr;
  int* blocks = nullptr;  // block slots, into the graph's storage
  int num_blocks = 0;
  int capacity = 0;
};

// Work space of marginalisation, sized once.
struct Graph::Marginalizer {
  explicit Marginalizer(const GraphConfig& c, int capacity, int max_residuals, int prior_blocks)
      : capacity(capacity),
        h(Eigen::MatrixXd::Zero(capacity, capacity)),
        b(Eigen::VectorXd::Zero(capacity)),
        work(Eigen::MatrixXd::Zero(capacity, capacity)),
        hmm_inv(Eigen::MatrixXd::Zero(capacity, capacity)),
        pad(Eigen::MatrixXd::Zero(round_up(capacity), round_up(capacity))),
        vec(Eigen::VectorXd::Zero(capacity)) {
    // Reserved first: a solver built with a size only has no valid state to copy
    // (Eigen leaves its info field unset), so it must never be relocated.
    solvers.reserve(static_cast<std::size_t>(round_up(capacity) / kEigenBucket));
    for (int n = kEigenBucket; n <= round_up(capacity); n += kEigenBucket) {
      solvers.emplace_back(n);
    }
    residual_list.reserve(static_cast<std::size_t>(max_residuals));
    m_list.reserve(static_cast<std::size_t>(capacity + 64));
    k_list.reserve(static_cast<std::size_t>(capacity + 64));
    const int rows = std::max(c.max_residual_size, capacity);
    const int blocks = std::max(c.max_blocks_per_residual, prior_blocks);
    residual_buffer.resize(static_cast<std::size_t>(rows));
    jacobian_ambient.resize(static_cast<std::size_t>(rows) *
                            static_cast<std::size_t>(std::max(
                                c.max_blocks_per_residual * kMaxBlockAmbient, 2 * capacity)));
    jacobian_tangent.resize(static_cast<std::size_t>(rows) * static_cast<std::size_t>(capacity));
    jacobian_ptrs.resize(static_cast<std::size_t>(blocks));
    param_ptrs.resize(static_cast<std::size_t>(blocks));
    tangent_offset.resize(static_cast<std::size_t>(blocks));
  }
  static int round_up(int n) { return (n + kEigenBucket - 1) / kEigenBucket * kEigenBucket; }

  // Eigen-decomposes the top-left n x n of `sym` (zero padded to a bucket size).
  // Returns the solver and the first kept column (eigenvalues are ascending);
  // kept are those above threshold * largest.
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>& decompose(const Eigen::MatrixXd& sym, int n,
                                                                  double threshold, int& first_kept,
                                                                  std::uint64_t& dropped) {
    const int nb = round_up(std::max(n, 1));
    pad.topLeftCorner(nb, nb).setZero();
    pad.topLeftCorner(n, n) = sym.topLeftCorner(n, n);
    auto& solver = solvers[static_cast<std::size_t>(nb / kEigenBucket - 1)];
    solver.compute(pad.topLeftCorner(nb, nb));
    const auto& values = solver.eigenvalues();
    const double largest = values(nb - 1);
    first_kept = nb;
    if (largest > 0.0) {
      const double floor_value = threshold * largest;
      for (int i = nb - 1; i >= 0 && values(i) > floor_value; --i) {
        first_kept = i;
      }
    }
    first_kept = std::max(first_kept, nb - n);  // the padding carries no information
    const int kept = nb - first_kept;
    if (n > kept) {
      dropped += static_cast<std::uint64_t>(n - kept);
    }
    return solver;
  }

  int capacity;
  Eigen::MatrixXd h;
  Eigen::VectorXd b;
  Eigen::MatrixXd work;
  Eigen::MatrixXd hmm_inv;
  Eigen::MatrixXd pad;
  Eigen::VectorXd vec;
  std::vector<Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>> solvers;
  std::vector<int> residual_list;
  std::vector<int> m_list;
  std::vector<int> k_list;
  std::vector<double> residual_buffer;
  std::vector<double> jacobian_ambient;
  std::vector<double> jacobian_tangent;
  std::vector<double*> jacobian_ptrs;
  std::vector<const double*> param_ptrs;
  std::vector<int> tangent_offset;
};

namespace {

Status validate(const GraphConfig& c) {
  auto bad = [](std::string_view field, int value) {
    return make_error(Errc::kInvalidArgument, "graph config: {} = {} is out of range", field,
                      value);
  };
  if (c.window_size < 1 || c.window_size > 100000) {
    return bad("window_size", c.window_size);
  }
  if (c.max_satellites < 0 || c.max_frequencies < 0) {
    return bad("max_satellites/max_frequencies", c.max_satellites * 1000 + c.max_frequencies);
  }
  if (c.max_blocks_per_state < 1 || c.max_blocks_per_state > kMaxStateBlocks) {
    return bad("max_blocks_per_state", c.max_blocks_per_state);
  }
  if (c.max_priors < 1 || c.max_residual_size < 1 || c.max_blocks_per_residual < 1) {
    return bad("max_priors/max_residual_size/max_blocks_per_residual", c.max_priors);
  }
  if (c.solve_time_history < 1 || c.solve_time_history > 1000000) {
    return bad("solve_time_history", c.solve_time_history);
  }
  if (c.max_iterations < 1) {
    return bad("max_iterations", c.max_iterations);
  }
  if (!(c.max_solver_time_s > 0.0)) {
    return make_error(Errc::kInvalidArgument, "graph config: max_solver_time_s = {} is not > 0",
                      c.max_solver_time_s);
  }
  if (!(c.eigen_threshold > 0.0 && c.eigen_threshold < 1.0)) {
    return make_error(Errc::kInvalidArgument, "graph config: eigen_threshold = {} not in (0, 1)",
                      c.eigen_threshold);
  }
  return Status::success();
}

}  // namespace

Result<std::unique_ptr<Graph>> Graph::create(const GraphConfig& config) {
  GICI_RETURN_IF_ERROR(validate(config));
  GraphConfig c = config;
  const int ambiguities = c.max_satellites * c.max_frequencies;
  if (c.max_residuals <= 0) {
    c.max_residuals = c.window_size * (2 * ambiguities + 8) + c.max_priors;
  }
  if (c.max_marginal_dimension <= 0) {
    c.max_marginal_dimension = 2 * c.max_blocks_per_state * 8 + ambiguities;
  }
  return std::unique_ptr<Graph>(new Graph(c));
}

Graph::Graph(const GraphConfig& config) : config_(config) {
  ceres::Problem::Options options;
  options.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  options.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  options.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  options.enable_fast_removal = true;
  problem_ = std::make_unique<ceres::Problem>(options);

  solver_options_.linear_solver_type = config_.linear_solver;
  solver_options_.max_num_iterations = config_.max_iterations;
  solver_options_.max_solver_time_in_seconds = config_.max_solver_time_s;
  solver_options_.function_tolerance = config_.function_tolerance;
  solver_options_.gradient_tolerance = config_.gradient_tolerance;
  solver_options_.parameter_tolerance = config_.parameter_tolerance;
  solver_options_.initial_trust_region_radius = config_.initial_trust_region_radius;
  solver_options_.use_nonmonotonic_steps = false;  // every accepted step lowers the cost
  solver_options_.num_threads = 1;
  solver_options_.logging_type = ceres::SILENT;
  solver_options_.minimizer_progress_to_stdout = false;

  const int window = config_.window_size;
  states_.resize(static_cast<std::size_t>(window));
  order_.resize(static_cast<std::size_t>(window));
  free_states_.reserve(static_cast<std::size_t>(window));
  for (int i = window - 1; i >= 0; --i) {
    free_states_.push_back(i);
  }

  const int max_blocks = window * config_.max_blocks_per_state +
                         config_.max_satellites * config_.max_frequencies + config_.extra_blocks;
  blocks_.resize(static_cast<std::size_t>(max_blocks));
  free_blocks_.reserve(static_cast<std::size_t>(max_blocks));
  for (int i = max_blocks - 1; i >= 0; --i) {
    free_blocks_.push_back(i);
  }

  // Residual slots: the last max_priors are for marginal priors (many blocks).
  const int prior_blocks = max_blocks;
  const int normal = config_.max_residuals;
  const int total = normal + config_.max_priors;
  residuals_.resize(static_cast<std::size_t>(total));
  residual_storage_.resize(
      static_cast<std::size_t>(normal) * static_cast<std::size_t>(config_.max_blocks_per_residual) +
      static_cast<std::size_t>(config_.max_priors) * static_cast<std::size_t>(prior_blocks));
  int* next = residual_storage_.data();
  for (int i = 0; i < total; ++i) {
    Residual& r = residuals_[static_cast<std::size_t>(i)];
    r.capacity = i < normal ? config_.max_blocks_per_residual : prior_blocks;
    r.blocks = next;
    next += r.capacity;
  }
  free_residuals_.reserve(static_cast<std::size_t>(normal));
  for (int i = normal - 1; i >= 0; --i) {
    free_residuals_.push_back(i);
  }
  free_prior_slots_.reserve(static_cast<std::size_t>(config_.max_priors));
  for (int i = total - 1; i >= normal; --i) {
    free_prior_slots_.push_back(i);
  }
  param_scratch_.resize(static_cast<std::size_t>(prior_blocks));
  param_block_ids_.resize(static_cast<std::size_t>(prior_blocks));
  solve_times_.resize(static_cast<std::size_t>(config_.solve_time_history));
  solve_times_sorted_.resize(static_cast<std::size_t>(config_.solve_time_history));

  priors_ = std::make_unique<FactorPool<MarginalPriorFactor>>(config_.max_priors, prior_blocks,
                                                              config_.max_marginal_dimension);
  marg_ =
      std::make_unique<Marginalizer>(config_, config_.max_marginal_dimension, total, prior_blocks);
}

Graph::~Graph() {
  // The problem refers to our blocks and factors: destroy it first.
  problem_.reset();
}

// ---------------------------------------------------------------------------
// States

Graph::State* Graph::state(StateId id) noexcept {
  if (id.index < 0 || id.index >= static_cast<int>(states_.size())) {
    return nullptr;
  }
  State& s = states_[static_cast<std::size_t>(id.index)];
  return s.used && s.generation == id.generation ? &s : nullptr;
}

const Graph::State* Graph::state(StateId id) const noexcept {
  return const_cast<Graph*>(this)->state(id);
}

StateId Graph::state_at(int i) const noexcept {
  if (i < 0 || i >= num_states_) {
    return {};
  }
  const int slot = order_[static_cast<std::size_t>(i)];
  return {slot, states_[static_cast<std::size_t>(slot)].generation};
}

Result<BoardTime> Graph::state_time(StateId id) const {
  const State* s = state(id);
  if (s == nullptr) {
    return make_error(Errc::kNotFound, "graph: state {} is not in the window", id.index);
  }
  return BoardTime::from_ns(s->t_ns);
}

StateId Graph::find_state(BoardTime t) const noexcept {
  for (int i = 0; i < num_states_; ++i) {
    const int slot = order_[static_cast<std::size_t>(i)];
    if (states_[static_cast<std::size_t>(slot)].t_ns == t.ns()) {
      return {slot, states_[static_cast<std::size_t>(slot)].generation};
    }
  }
  return {};
}

std::span<const BlockId> Graph::state_blocks(StateId id) const noexcept {
  const State* s = state(id);
  if (s == nullptr) {
    return {};
  }
  return {s->blocks.data(), static_cast<std::size_t>(s->num_blocks)};
}

Result<StateId> Graph::place_state(BoardTime t, int position) {
  if (free_states_.empty()) {
    return make_error(Errc::kOverflow,
                      "graph: window full ({} states): marginalise a state before adding t={} ns",
                      config_.window_size, t.ns());
  }
  const int slot = free_states_.back();
  free_states_.pop_back();
  State& s = states_[static_cast<std::size_t>(slot)];
  s.used = true;
  ++s.generation;
  s.t_ns = t.ns();
  s.num_blocks = 0;
  for (int i = num_states_; i > position; --i) {
    order_[static_cast<std::size_t>(i)] = order_[static_cast<std::size_t>(i - 1)];
  }
  order_[static_cast<std::size_t>(position)] = slot;
  ++num_states_;
  return StateId{slot, s.generation};
}

Result<StateId> Graph::append_state(BoardTime t) {
  if (num_states_ > 0) {
    const auto newest = states_[static_cast<std::size_t>(order_[num_states_ - 1])].t_ns;
    if (t.ns() <= newest) {
      return make_error(Errc::kInvalidArgument,
                        "graph: append: t={} ns is not after the newest state ({} ns)", t.ns(),
                        newest);
    }
  }
  auto id = place_state(t, num_states_);
  if (id.ok()) {
    ++counters_.states_appended;
  }
  return id;
}

Result<StateId> Graph::insert_state(BoardTime t) {
  if (num_states_ < 2) {
    return make_error(Errc::kInvalidArgument,
                      "graph: insert: needs two states to insert between, the window has {}",
                      num_states_);
  }
  int position = -1;
  for (int i = 1; i < num_states_; ++i) {
    const auto before = states_[static_cast<std::size_t>(order_[i - 1])].t_ns;
    const auto after = states_[static_cast<std::size_t>(order_[i])].t_ns;
    if (t.ns() > before && t.ns() < after) {
      position = i;
      break;
    }
  }
  if (position < 0) {
    return make_error(Errc::kInvalidArgument,
                      "graph: insert: t={} ns is not strictly between two states of the window",
                      t.ns());
  }
  auto id = place_state(t, position);
  if (id.ok()) {
    ++counters_.states_inserted;
  }
  return id;
}

Result<StateId> Graph::prepend_state(BoardTime t) {
  if (num_states_ > 0) {
    const auto oldest = states_[static_cast<std::size_t>(order_[0])].t_ns;
    if (t.ns() >= oldest) {
      return make_error(Errc::kInvalidArgument,
                        "graph: prepend: t={} ns is not before the oldest state ({} ns)", t.ns(),
                        oldest);
    }
  }
  auto id = place_state(t, 0);
  if (id.ok()) {
    ++counters_.states_prepended;
  }
  return id;
}

// ---------------------------------------------------------------------------
// Blocks

Graph::Block* Graph::block(BlockId id) noexcept {
  if (id.index < 0 || id.index >= static_cast<int>(blocks_.size())) {
    return nullptr;
  }
  Block& b = blocks_[static_cast<std::size_t>(id.index)];
  return b.used && b.generation == id.generation ? &b : nullptr;
}

const Graph::Block* Graph::block(BlockId id) const noexcept {
  return const_cast<Graph*>(this)->block(id);
}

bool Graph::alive(BlockId id) const noexcept {
  return block(id) != nullptr;
}

double* Graph::values(BlockId id) noexcept {
  Block* b = block(id);
  return b != nullptr ? b->values : nullptr;
}

const double* Graph::values(BlockId id) const noexcept {
  const Block* b = block(id);
  return b != nullptr ? b->values : nullptr;
}

int Graph::residual_count(BlockId id) const noexcept {
  const Block* b = block(id);
  return b != nullptr ? b->residuals : -1;
}

Result<BlockId> Graph::add_block(StateId owner, BlockKind kind, std::span<const double> initial) {
  const int ambient = static_cast<int>(initial.size());
  if (ambient < 1 || ambient > kMaxBlockAmbient ||
      (kind == BlockKind::kQuaternion && ambient != 4)) {
    return make_error(Errc::kInvalidArgument, "graph: add_block: {} values for a {} block", ambient,
                      kind == BlockKind::kQuaternion ? "quaternion" : "vector");
  }
  State* s = nullptr;
  if (owner.valid()) {
    s = state(owner);
    if (s == nullptr) {
      return make_error(Errc::kNotFound, "graph: add_block: state {} is not in the window",
                        owner.index);
    }
    if (s->num_blocks >= config_.max_blocks_per_state) {
      return make_error(Errc::kOverflow, "graph: add_block: state t={} ns already has {} blocks",
                        s->t_ns, s->num_blocks);
    }
  }
  if (free_blocks_.empty()) {
    return make_error(Errc::kOverflow, "graph: add_block: all {} parameter blocks in use",
                      blocks_.size());
  }
  const int slot = free_blocks_.back();
  free_blocks_.pop_back();
  Block& b = blocks_[static_cast<std::size_t>(slot)];
  b.used = true;
  b.constant = false;
  ++b.generation;
  b.kind = kind;
  b.ambient = ambient;
  b.tangent = tangent_size(kind, ambient);
  b.owner = s != nullptr ? owner.index : -1;
  b.residuals = 0;
  b.mark = -1;
  std::copy(initial.begin(), initial.end(), b.values);
  problem_->AddParameterBlock(b.values, ambient,
                              kind == BlockKind::kQuaternion ? &quaternion_manifold_ : nullptr);
  const BlockId id{slot, b.generation};
  if (s != nullptr) {
    s->blocks[static_cast<std::size_t>(s->num_blocks++)] = id;
  }
  ++num_blocks_;
  counters_.blocks_high_water = std::max(counters_.blocks_high_water, num_blocks_);
  return id;
}

Status Graph::set_constant(BlockId id, bool constant) {
  Block* b = block(id);
  if (b == nullptr) {
    return make_error(Errc::kNotFound, "graph: set_constant: block {} is not alive", id.index);
  }
  b->constant = constant;
  if (constant) {
    problem_->SetParameterBlockConstant(b->values);
  } else {
    problem_->SetParameterBlockVariable(b->values);
  }
  return Status::success();
}

void Graph::remove_residual_slot(int index) noexcept {
  Residual& r = residuals_[static_cast<std::size_t>(index)];
  problem_->RemoveResidualBlock(r.id);
  for (int k = 0; k < r.num_blocks; ++k) {
    --blocks_[static_cast<std::size_t>(r.blocks[k])].residuals;
  }
  if (r.releaser != nullptr) {
    r.releaser->release(r.factor);
  }
  r = Residual{false, r.generation, nullptr, nullptr, nullptr, nullptr, r.blocks, 0, r.capacity};
  if (index >= config_.max_residuals) {
    free_prior_slots_.push_back(index);
  } else {
    free_residuals_.push_back(index);
  }
  --num_residuals_;
}

void Graph::remove_block_slot(int index) noexcept {
  Block& b = blocks_[static_cast<std::size_t>(index)];
  // Residuals still touching it go first.
  for (int i = 0; i < static_cast<int>(residuals_.size()) && b.residuals > 0; ++i) {
    const Residual& r = residuals_[static_cast<std::size_t>(i)];
    if (r.used && std::find(r.blocks, r.blocks + r.num_blocks, index) != r.blocks + r.num_blocks) {
      remove_residual_slot(i);
    }
  }
  problem_->RemoveParameterBlock(b.values);
  if (b.owner >= 0) {
    State& s = states_[static_cast<std::size_t>(b.owner)];
    for (int k = 0; k < s.num_blocks; ++k) {
      if (s.blocks[static_cast<std::size_t>(k)].index == index) {
        for (int j = k + 1; j < s.num_blocks; ++j) {
          s.blocks[static_cast<std::size_t>(j - 1)] = s.blocks[static_cast<std::size_t>(j)];
        }
        --s.num_blocks;
        break;
      }
    }
  }
  b.used = false;
  b.mark = -1;
  b.owner = -1;
  free_blocks_.push_back(index);
  --num_blocks_;
}

Status Graph::remove_block(BlockId id) {
  if (block(id) == nullptr) {
    return make_error(Errc::kNotFound, "graph: remove_block: block {} is not alive", id.index);
  }
  remove_block_slot(id.index);
  return Status::success();
}

// ---------------------------------------------------------------------------
// Residuals

Result<ResidualId> Graph::add_residual(ceres::CostFunction* factor, ceres::LossFunction* loss,
                                       std::span<const BlockId> blocks, FactorReleaser* releaser) {
  if (factor == nullptr) {
    return make_error(Errc::kInvalidArgument, "graph: add_residual: no factor");
  }
  const auto& sizes = factor->parameter_block_sizes();
  if (sizes.size() != blocks.size()) {
    return make_error(Errc::kInvalidArgument,
                      "graph: add_residual: the factor takes {} blocks, {} given", sizes.size(),
                      blocks.size());
  }
  const bool prior = releaser == priors_.get();
  const int limit =
      prior ? static_cast<int>(param_scratch_.size()) : config_.max_blocks_per_residual;
  if (static_cast<int>(blocks.size()) > limit || blocks.empty()) {
    return make_error(Errc::kInvalidArgument, "graph: add_residual: {} blocks (1..{} allowed)",
                      blocks.size(), limit);
  }
  if (!prior && factor->num_residuals() > config_.max_residual_size) {
    return make_error(Errc::kInvalidArgument,
                      "graph: add_residual: {} residuals exceed max_residual_size {}",
                      factor->num_residuals(), config_.max_residual_size);
  }
  for (std::size_t k = 0; k < blocks.size(); ++k) {
    const Block* b = block(blocks[k]);
    if (b == nullptr) {
      return make_error(Errc::kNotFound, "graph: add_residual: block {} is not alive",
                        blocks[k].index);
    }
    if (b->ambient != sizes[k]) {
      return make_error(Errc::kInvalidArgument,
                        "graph: add_residual: block {} has {} values, the factor expects {}", k,
                        b->ambient, sizes[k]);
    }
    for (std::size_t j = 0; j < k; ++j) {
      if (blocks[j].index == blocks[k].index) {
        return make_error(Errc::kInvalidArgument, "graph: add_residual: block {} given twice",
                          blocks[k].index);
      }
    }
    param_scratch_[k] = blocks_[static_cast<std::size_t>(blocks[k].index)].values;
  }
  auto& pool = prior ? free_prior_slots_ : free_residuals_;
  if (pool.empty()) {
    return make_error(Errc::kOverflow, "graph: add_residual: all {} residual slots in use",
                      prior ? config_.max_priors : config_.max_residuals);
  }
  const int slot = pool.back();
  pool.pop_back();
  Residual& r = residuals_[static_cast<std::size_t>(slot)];
  r.used = true;
  ++r.generation;
  r.factor = factor;
  r.loss = loss;
  r.releaser = releaser;
  r.num_blocks = static_cast<int>(blocks.size());
  for (int k = 0; k < r.num_blocks; ++k) {
    r.blocks[k] = blocks[static_cast<std::size_t>(k)].index;
    ++blocks_[static_cast<std::size_t>(r.blocks[k])].residuals;
  }
  r.id = problem_->AddResidualBlock(factor, loss, param_scratch_.data(), r.num_blocks);
  ++num_residuals_;
  counters_.residuals_high_water = std::max(counters_.residuals_high_water, num_residuals_);
  return ResidualId{slot, r.generation};
}

Status Graph::remove_residual(ResidualId id) {
  if (id.index < 0 || id.index >= static_cast<int>(residuals_.size()) ||
      !residuals_[static_cast<std::size_t>(id.index)].used ||
      residuals_[static_cast<std::size_t>(id.index)].generation != id.generation) {
    return make_error(Errc::kNotFound, "graph: remove_residual: residual {} is not alive",
                      id.index);
  }
  remove_residual_slot(id.index);
  return Status::success();
}

Status Graph::translate_blocks(std::span<const BlockId> ids, const Eigen::Vector3d& delta) {
  for (const BlockId id : ids) {
    const Block* b = block(id);
    if (b == nullptr) {
      return make_error(Errc::kNotFound, "graph: translate_blocks: block {} is not alive",
                        id.index);
    }
    if (b->kind != BlockKind::kVector || b->ambient != 3) {
      return make_error(Errc::kInvalidArgument,
                        "graph: translate_blocks: block {} is not a 3-value vector block",
                        id.index);
    }
  }
  if (!delta.allFinite()) {
    return make_error(Errc::kInvalidArgument, "graph: translate_blocks: delta is not finite");
  }
  const double d[3] = {delta.x(), delta.y(), delta.z()};
  for (const BlockId id : ids) {
    double* v = block(id)->values;
    for (int i = 0; i < 3; ++i) {
      v[i] += d[i];
    }
  }
  for (const Residual& r : residuals_) {
    if (!r.used || r.releaser != priors_.get()) {
      continue;
    }
    auto* prior = static_cast<MarginalPriorFactor*>(r.factor);
    for (int k = 0; k < r.num_blocks; ++k) {
      for (const BlockId id : ids) {
        if (r.blocks[k] == id.index) {
          // Checked above: a 3-value vector block, so the shift cannot fail.
          (void)prior->shift_linearisation_point(k, std::span<const double>(d, 3));
        }
      }
    }
  }
  return Status::success();
}

int Graph::num_priors() const noexcept {
  return config_.max_priors - static_cast<int>(free_prior_slots_.size());
}

// ---------------------------------------------------------------------------
// Marginalisation

Status Graph::marginalize_state(StateId id) {
  State* s = state(id);
  if (s == nullptr) {
    return make_error(Errc::kNotFound, "graph: marginalize_state: state {} is not in the window",
                      id.index);
  }
  for (int k = 0; k < s->num_blocks; ++k) {
    blocks_[static_cast<std::size_t>(s->blocks[static_cast<std::size_t>(k)].index)].mark = 0;
  }
  GICI_RETURN_IF_ERROR(marginalize_marked());
  // The state's blocks are gone; free the state.
  int position = 0;
  while (position < num_states_ && order_[static_cast<std::size_t>(position)] != id.index) {
    ++position;
  }
  for (int i = position + 1; i < num_states_; ++i) {
    order_[static_cast<std::size_t>(i - 1)] = order_[static_cast<std::size_t>(i)];
  }
  --num_states_;
  s->used = false;
  s->num_blocks = 0;
  free_states_.push_back(id.index);
  return Status::success();
}

Status Graph::marginalize_blocks(std::span<const BlockId> ids) {
  for (const BlockId& id : ids) {
    if (block(id) == nullptr) {
      for (Block& b : blocks_) {
        b.mark = -1;
      }
      return make_error(Errc::kNotFound, "graph: marginalize_blocks: block {} is not alive",
                        id.index);
    }
    blocks_[static_cast<std::size_t>(id.index)].mark = 0;
  }
  return marginalize_marked();
}

Status Graph::marginalize_marked() {
  Marginalizer& m = *marg_;
  m.residual_list.clear();
  m.m_list.clear();
  m.k_list.clear();
  auto unmark = [&] {
    for (int i : m.m_list) {
      blocks_[static_cast<std::size_t>(i)].mark = -1;
    }
    for (int i : m.k_list) {
      blocks_[static_cast<std::size_t>(i)].mark = -1;
    }
  };
  // M: the marked blocks; constant ones carry no state to keep.
  int m_dim = 0;
  for (int i = 0; i < static_cast<int>(blocks_.size()); ++i) {
    Block& b = blocks_[static_cast<std::size_t>(i)];
    if (b.used && b.mark == 0) {
      m.m_list.push_back(i);
      b.offset = m_dim;
      if (!b.constant) {
        m_dim += b.tangent;
      }
    }
  }
  int unconnected = 0;  // blocks of M without any residual: nothing to keep
  for (int i : m.m_list) {
    unconnected += blocks_[static_cast<std::size_t>(i)].residuals == 0 ? 1 : 0;
  }
  // The residuals touching M, and the kept blocks K they touch.
  for (int i = 0; i < static_cast<int>(residuals_.size()); ++i) {
    const Residual& r = residuals_[static_cast<std::size_t>(i)];
    if (!r.used) {
      continue;
    }
    bool touches = false;
    for (int k = 0; k < r.num_blocks && !touches; ++k) {
      touches = blocks_[static_cast<std::size_t>(r.blocks[k])].mark == 0;
    }
    if (touches) {
      m.residual_list.push_back(i);
    }
  }
  int k_dim = 0;
  for (int i : m.residual_list) {
    const Residual& r = residuals_[static_cast<std::size_t>(i)];
    for (int k = 0; k < r.num_blocks; ++k) {
      Block& b = blocks_[static_cast<std::size_t>(r.blocks[k])];
      if (b.mark == -1 && !b.constant) {
        b.mark = 1;
        b.offset = m_dim + k_dim;
        k_dim += b.tangent;
        m.k_list.push_back(r.blocks[k]);
      }
    }
  }
  if (m_dim + k_dim > m.capacity) {
    unmark();
    return make_error(Errc::kOverflow,
                      "graph: marginalisation of {} blocks: dimension {} + {} exceeds "
                      "max_marginal_dimension {}",
                      m.m_list.size(), m_dim, k_dim, m.capacity);
  }
  int priors_consumed = 0;
  for (int i : m.residual_list) {
    priors_consumed += i >= config_.max_residuals ? 1 : 0;
  }
  if (k_dim > 0 && priors_->available() + priors_consumed == 0) {
    unmark();
    return make_error(Errc::kOverflow, "graph: marginalisation: all {} priors in use",
                      config_.max_priors);
  }
  Status built = Status::success();
  if (k_dim > 0 && m_dim > 0) {
    built = build_prior(static_cast<int>(m.k_list.size()), m_dim, k_dim);
  }
  if (!built.ok()) {
    unmark();
    return built;
  }
  ++counters_.marginalizations;
  counters_.blocks_marginalized += m.m_list.size();
  counters_.blocks_dropped_unconnected += static_cast<std::uint64_t>(unconnected);
  for (int i : m.m_list) {
    blocks_[static_cast<std::size_t>(i)].mark = -1;
    remove_block_slot(i);
  }
  for (int i : m.k_list) {
    blocks_[static_cast<std::size_t>(i)].mark = -1;
  }
  drop_unconnected_stateless_blocks();
  return Status::success();
}

// Builds H, b over [M, K] from the residuals in residual_list, forms the
// Schur complement, removes those residuals and adds the prior.
Status Graph::build_prior(int kept_blocks, int m_dim, int k_dim) {
  Marginalizer& m = *marg_;
  const int n = m_dim + k_dim;
  m.h.topLeftCorner(n, n).setZero();
  m.b.head(n).setZero();
  for (int index : m.residual_list) {
    const Residual& r = residuals_[static_cast<std::size_t>(index)];
    const int rows = r.factor->num_residuals();
    if (rows > static_cast<int>(m.residual_buffer.size())) {
      return make_error(Errc::kOverflow, "graph: marginalisation: a factor has {} residuals", rows);
    }
    std::size_t used = 0;
    for (int k = 0; k < r.num_blocks; ++k) {
      const Block& b = blocks_[static_cast<std::size_t>(r.blocks[k])];
      m.param_ptrs[static_cast<std::size_t>(k)] = b.values;
      m.jacobian_ptrs[static_cast<std::size_t>(k)] = m.jacobian_ambient.data() + used;
      used += static_cast<std::size_t>(rows) * static_cast<std::size_t>(b.ambient);
      if (used > m.jacobian_ambient.size()) {
        return make_error(Errc::kOverflow,
                          "graph: marginalisation: a factor's Jacobian is "
                          "larger than the work space");
      }
    }
    double* res = m.residual_buffer.data();
    if (!r.factor->Evaluate(m.param_ptrs.data(), res, m.jacobian_ptrs.data())) {
      return make_error(
          Errc::kInternal,
          "graph: marginalisation: a factor failed to evaluate at the current values");
    }
    Eigen::Map<Eigen::VectorXd> rv(res, rows);
    double scale = 1.0;
    if (r.loss != nullptr) {
      // First-order robust weighting: residual and Jacobian scaled by sqrt(rho').
      double rho[3];
      r.loss->Evaluate(rv.squaredNorm(), rho);
      scale = std::sqrt(std::max(rho[1], 0.0));
      rv *= scale;
    }
    // Tangent Jacobians of every non-constant block, side by side.
    int cols = 0;
    for (int k = 0; k < r.num_blocks; ++k) {
      const Block& b = blocks_[static_cast<std::size_t>(r.blocks[k])];
      m.tangent_offset[static_cast<std::size_t>(k)] = -1;
      if (b.constant) {
        continue;
      }
      m.tangent_offset[static_cast<std::size_t>(k)] = cols;
      cols += b.tangent;
    }
    Eigen::Map<Eigen::MatrixXd> jt(m.jacobian_tangent.data(), rows, cols);
    for (int k = 0; k < r.num_blocks; ++k) {
      const Block& b = blocks_[static_cast<std::size_t>(r.blocks[k])];
      const int c = m.tangent_offset[static_cast<std::size_t>(k)];
      if (c < 0) {
        continue;
      }
      Eigen::Map<const RowMatrix> ja(m.jacobian_ptrs[static_cast<std::size_t>(k)], rows, b.ambient);
      if (b.kind == BlockKind::kVector) {
        jt.middleCols(c, b.tangent) = scale * ja;
      } else {
        Eigen::Matrix<double, 4, 3, Eigen::RowMajor> p;
        block_plus_jacobian(b.kind, b.ambient, b.values, p.data());
        jt.middleCols(c, 3).noalias() = scale * ja * p;
      }
    }
    for (int k = 0; k < r.num_blocks; ++k) {
      const Block& bk = blocks_[static_cast<std::size_t>(r.blocks[k])];
      const int ck = m.tangent_offset[static_cast<std::size_t>(k)];
      if (ck < 0) {
        continue;
      }
      m.b.segment(bk.offset, bk.tangent).noalias() +=
          jt.middleCols(ck, bk.tangent).transpose() * rv;
      for (int l = 0; l < r.num_blocks; ++l) {
        const Block& bl = blocks_[static_cast<std::size_t>(r.blocks[l])];
        const int cl = m.tangent_offset[static_cast<std::size_t>(l)];
        if (cl < 0) {
          continue;
        }
        m.h.block(bk.offset, bl.offset, bk.tangent, bl.tangent).noalias() +=
            jt.middleCols(ck, bk.tangent).transpose() * jt.middleCols(cl, bl.tangent);
      }
    }
  }

  // H_mm^+ from its eigen-decomposition.
  int first = 0;
  {
    m.work.topLeftCorner(m_dim, m_dim) = m.h.topLeftCorner(m_dim, m_dim);
    const auto& es =
        m.decompose(m.work, m_dim, config_.eigen_threshold, first, counters_.eigenvalues_dropped);
    const int nb = static_cast<int>(es.eigenvalues().size());
    const int kept = nb - first;
    auto v = es.eigenvectors().block(0, first, m_dim, kept);
    auto scaled = m.work.topLeftCorner(m_dim, kept);
    scaled.noalias() = v * es.eigenvalues().tail(kept).cwiseInverse().asDiagonal();
    m.hmm_inv.topLeftCorner(m_dim, m_dim).noalias() = scaled * v.transpose();
  }
  // A = H_km H_mm^+ (k x m) in work; H* = H_kk - A H_mk into h's K corner; b* likewise.
  auto a = m.work.topLeftCorner(k_dim, m_dim);
  a.noalias() = m.h.block(m_dim, 0, k_dim, m_dim) * m.hmm_inv.topLeftCorner(m_dim, m_dim);
  m.h.block(m_dim, m_dim, k_dim, k_dim).noalias() -= a * m.h.block(0, m_dim, m_dim, k_dim);
  m.b.segment(m_dim, k_dim).noalias() -= a * m.b.head(m_dim);

  // Kept blocks with no information left: leave them out of the prior.
  // (Diagonal of H* at or below threshold * largest diagonal.)
  double largest_diagonal = 0.0;
  for (int i = 0; i < k_dim; ++i) {
    largest_diagonal = std::max(largest_diagonal, m.h(m_dim + i, m_dim + i));
  }
  const double informative = config_.eigen_threshold * largest_diagonal;
  int compact = 0;  // dimension of the prior
  int prior_blocks = 0;
  for (int kb = 0; kb < kept_blocks; ++kb) {
    Block& b = blocks_[static_cast<std::size_t>(m.k_list[static_cast<std::size_t>(kb)])];
    bool has_information = false;
    for (int i = 0; i < b.tangent; ++i) {
      has_information = has_information || m.h(b.offset + i, b.offset + i) > informative;
    }
    if (!has_information) {
      b.offset = -1;
      continue;
    }
    // Move the block's rows and columns to the compact position (never forward).
    const int from = b.offset - m_dim;
    if (from != compact) {
      // Row by row, column by column (towards lower indices): never overlapping.
      for (int i = 0; i < b.tangent; ++i) {
        m.h.row(m_dim + compact + i).segment(m_dim, k_dim) =
            m.h.row(m_dim + from + i).segment(m_dim, k_dim);
      }
      for (int i = 0; i < b.tangent; ++i) {
        m.h.col(m_dim + compact + i).segment(m_dim, k_dim) =
            m.h.col(m_dim + from + i).segment(m_dim, k_dim);
      }
      for (int i = 0; i < b.tangent; ++i) {
        m.b(m_dim + compact + i) = m.b(m_dim + from + i);
      }
    }
    b.offset = m_dim + compact;
    compact += b.tangent;
    ++prior_blocks;
  }
  if (compact == 0) {
    // Nothing is known about K from these residuals: remove them, no prior.
    while (!m.residual_list.empty()) {
      remove_residual_slot(m.residual_list.back());
      m.residual_list.pop_back();
    }
    return Status::success();
  }
  m.work.topLeftCorner(compact, compact) = m.h.block(m_dim, m_dim, compact, compact);
  const auto& es =
      m.decompose(m.work, compact, config_.eigen_threshold, first, counters_.eigenvalues_dropped);
  const int nb = static_cast<int>(es.eigenvalues().size());
  const int rows = nb - first;

  // From here on nothing can fail: the residuals go, the prior takes their place.
  while (!m.residual_list.empty()) {
    remove_residual_slot(m.residual_list.back());
    m.residual_list.pop_back();
  }
  if (rows == 0) {
    return Status::success();
  }
  MarginalPriorFactor* prior = priors_->acquire();
  if (prior == nullptr) {
    return make_error(Errc::kInternal, "graph: marginalisation: no prior free after the check");
  }
  prior->clear();
  int blocks_in_prior = 0;
  for (int kb = 0; kb < kept_blocks; ++kb) {
    const int slot = m.k_list[static_cast<std::size_t>(kb)];
    const Block& b = blocks_[static_cast<std::size_t>(slot)];
    if (b.offset < 0) {
      continue;
    }
    Status added = prior->add_block(b.kind, b.ambient, b.values);
    if (!added.ok()) {
      priors_->release(prior);
      return added;
    }
    param_block_ids_[static_cast<std::size_t>(blocks_in_prior++)] = BlockId{slot, b.generation};
  }
  {
    auto v = es.eigenvectors().block(0, first, compact, rows);
    const auto lambda = es.eigenvalues().tail(rows);
    auto j = prior->jacobian(rows);
    j.noalias() = lambda.cwiseSqrt().asDiagonal() * v.transpose();
    auto r0 = prior->residual(rows);
    r0.noalias() = lambda.cwiseSqrt().cwiseInverse().asDiagonal() *
                   (v.transpose() * m.b.segment(m_dim, compact));
  }
  prior->set_rows(rows);
  auto added = add_residual(
      prior, nullptr,
      std::span<const BlockId>(param_block_ids_.data(), static_cast<std::size_t>(blocks_in_prior)),
      priors_.get());
  if (!added.ok()) {
    priors_->release(prior);
    return added.error();
  }
  return Status::success();
}

void Graph::drop_unconnected_stateless_blocks() noexcept {
  for (int i = 0; i < static_cast<int>(blocks_.size()); ++i) {
    const Block& b = blocks_[static_cast<std::size_t>(i)];
    if (b.used && b.owner < 0 && b.residuals == 0) {
      remove_block_slot(i);
      ++counters_.blocks_dropped_unconnected;
    }
  }
}

// ---------------------------------------------------------------------------
// Solving

SolveReport Graph::solve() {
  SolveReport report;
  if (num_residuals_ == 0) {
    return report;
  }
  ceres::Solver::Summary summary;
  const auto start = std::chrono::steady_clock::now();
  ceres::Solve(solver_options_, problem_.get(), &summary);
  const auto stop = std::chrono::steady_clock::now();
  report.solve_time_s = std::chrono::duration<double>(stop - start).count();
  report.iterations = static_cast<int>(summary.iterations.size()) - 1;
  report.initial_cost = summary.initial_cost;
  report.final_cost = summary.final_cost;
  switch (summary.termination_type) {
    case ceres::CONVERGENCE:
    case ceres::USER_SUCCESS:
      report.stop = SolveStop::kConverged;
      break;
    case ceres::NO_CONVERGENCE:
      report.stop = std::string_view(summary.message).starts_with("Maximum solver time")
                        ? SolveStop::kTimeLimit
                        : SolveStop::kIterationLimit;
      break;
    default:
      report.stop = SolveStop::kFailed;
      break;
  }
  ++counters_.solves;
  counters_.solves_over_time += report.stop == SolveStop::kTimeLimit ? 1 : 0;
  counters_.solves_at_iteration_limit += report.stop == SolveStop::kIterationLimit ? 1 : 0;
  counters_.solves_failed += report.stop == SolveStop::kFailed ? 1 : 0;
  counters_.last_solve_time_s = report.solve_time_s;
  counters_.max_solve_time_s = std::max(counters_.max_solve_time_s, report.solve_time_s);
  counters_.total_solve_time_s += report.solve_time_s;
  solve_times_[static_cast<std::size_t>(solve_times_next_)] = report.solve_time_s;
  solve_times_next_ = (solve_times_next_ + 1) % static_cast<int>(solve_times_.size());
  solve_times_count_ = std::min(solve_times_count_ + 1, static_cast<int>(solve_times_.size()));
  return report;
}

SolveTimeStats Graph::solve_time_stats() const noexcept {
  SolveTimeStats stats;
  stats.samples = solve_times_count_;
  if (solve_times_count_ == 0) {
    return stats;
  }
  const auto n = static_cast<std::size_t>(solve_times_count_);
  std::copy(solve_times_.begin(), solve_times_.begin() + static_cast<std::ptrdiff_t>(n),
            solve_times_sorted_.begin());
  const auto first = solve_times_sorted_.begin();
  const auto last = first + static_cast<std::ptrdiff_t>(n);
  std::sort(first, last);
  // Nearest rank: the ceil(p n)-th smallest.
  auto rank = [n](double p) {
    const auto r = static_cast<std::size_t>(std::ceil(p * static_cast<double>(n)));
    return std::min(n, std::max<std::size_t>(r, 1)) - 1;
  };
  stats.median_s = solve_times_sorted_[rank(0.5)];
  stats.p99_s = solve_times_sorted_[rank(0.99)];
  stats.max_s = solve_times_sorted_[n - 1];
  return stats;
}

void Graph::snapshot_newest(LatestState& out) const noexcept {
  out.num_blocks = 0;
  if (num_states_ == 0) {
    return;
  }
  const State& s = states_[static_cast<std::size_t>(order_[num_states_ - 1])];
  out.t_ns = s.t_ns;
  out.solve_time_s = counters_.last_solve_time_s;
  for (int k = 0; k < s.num_blocks && k < kMaxPublishedBlocks; ++k) {
    const Block& b = blocks_[static_cast<std::size_t>(s.blocks[static_cast<std::size_t>(k)].index)];
    out.ambient[static_cast<std::size_t>(k)] = b.ambient;
    std::copy(b.values, b.values + b.ambient, out.values[static_cast<std::size_t>(k)].begin());
    ++out.num_blocks;
  }
}

}  // namespace gici::graph
