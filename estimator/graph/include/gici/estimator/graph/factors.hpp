// Residual blocks of the factor graph: ceres::CostFunctions with analytic
// Jacobians, built once (pools) and re-armed with set() each time they are
// used, so arming one allocates nothing. Residuals are whitened: a factor
// holds the square root of its information, r = W * e.
//
//   PseudoMeasurementFactor  one block:  e = minus(x, z)
//   BetweenFactor            two blocks: e = x_j - x_i - d (vector)
//                                        e = minus(q_j, d * q_i) (quaternion)
//   MarginalPriorFactor      n blocks:   r = J * [minus(x_k, x0_k)]_k + r0
//                                        (made by marginalisation)
//
// Ceres asks for Jacobians in the ambient space of each block; the factors
// compute them in the tangent space and convert with tangent_to_ambient().
#pragma once

#include <ceres/cost_function.h>

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <new>
#include <span>
#include <vector>

#include "gici/core/result.hpp"
#include "gici/estimator/graph/block_math.hpp"

namespace gici::graph {

// Gives a cost function back to the pool it came from once the graph has
// removed its residual block.
class FactorReleaser {
 public:
  virtual void release(ceres::CostFunction* factor) noexcept = 0;

 protected:
  ~FactorReleaser() = default;
};

using SqrtInformation = Eigen::Matrix<double, kMaxBlockAmbient, kMaxBlockAmbient, Eigen::RowMajor>;

class PseudoMeasurementFactor final : public ceres::CostFunction {
 public:
  PseudoMeasurementFactor();
  // z: ambient values of the measurement; sqrt_information: tangent x tangent
  // (row-major, its top-left corner is used).
  Status set(BlockKind kind, int ambient, std::span<const double> z,
             const SqrtInformation& sqrt_information) noexcept;
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;

 private:
  BlockKind kind_ = BlockKind::kVector;
  int ambient_ = 0;
  int tangent_ = 0;
  double z_[kMaxBlockAmbient] = {};
  SqrtInformation sqrt_info_ = SqrtInformation::Zero();
};

class BetweenFactor final : public ceres::CostFunction {
 public:
  BetweenFactor();
  // delta: ambient values (a vector difference, or the rotation d with
  // q_j = d * q_i); parameter order (x_i, x_j).
  Status set(BlockKind kind, int ambient, std::span<const double> delta,
             const SqrtInformation& sqrt_information) noexcept;
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;

 private:
  BlockKind kind_ = BlockKind::kVector;
  int ambient_ = 0;
  int tangent_ = 0;
  double delta_[kMaxBlockAmbient] = {};
  SqrtInformation sqrt_info_ = SqrtInformation::Zero();
};

// The linear prior left by marginalisation. Capacity (blocks, tangent
// dimension) fixed at construction; set_* re-arms it without allocating.
class MarginalPriorFactor final : public ceres::CostFunction {
 public:
  MarginalPriorFactor(int max_blocks, int max_dimension);

  // Starts a new prior over no block.
  void clear() noexcept;
  // Appends a block with its linearisation point x0.
  Status add_block(BlockKind kind, int ambient, const double* x0) noexcept;
  // J (rows x tangent dimension) and r0 (rows); rows <= tangent dimension.
  [[nodiscard]] Eigen::Map<Eigen::MatrixXd, 0, Eigen::OuterStride<>> jacobian(int rows) noexcept;
  [[nodiscard]] Eigen::Map<Eigen::VectorXd> residual(int rows) noexcept;
  void set_rows(int rows) noexcept;
  // Adds delta (as many values as the block has) to the linearisation point
  // of vector block k: with the block's value moved by the same delta the
  // residual is unchanged (Graph::translate_blocks).
  Status shift_linearisation_point(int k, std::span<const double> delta) noexcept;

  [[nodiscard]] int num_blocks() const noexcept { return num_blocks_; }
  [[nodiscard]] int dimension() const noexcept { return dimension_; }
  [[nodiscard]] int rows() const noexcept { return rows_; }
  [[nodiscard]] int max_blocks() const noexcept { return max_blocks_; }
  [[nodiscard]] int max_dimension() const noexcept { return max_dimension_; }

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;

 private:
  struct Block {
    BlockKind kind = BlockKind::kVector;
    int ambient = 0;
    int tangent = 0;
    int offset = 0;  // in the tangent vector
    double x0[kMaxBlockAmbient] = {};
  };
  int max_blocks_;
  int max_dimension_;
  int num_blocks_ = 0;
  int dimension_ = 0;
  int rows_ = 0;
  std::vector<Block> blocks_;
  Eigen::MatrixXd j_;   // max_dimension x max_dimension, top-left rows_ x dimension_ used
  Eigen::VectorXd r0_;  // max_dimension
  mutable Eigen::VectorXd delta_;  // scratch: tangent offsets
  mutable Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> scratch_;
};

// A fixed pool of factors of one type, built once. acquire() hands out a free
// one (nullptr when exhausted); the graph calls release() when it removes the
// residual block that used it.
template <typename Factor>
class FactorPool final : public FactorReleaser {
 public:
  template <typename... Args>
  explicit FactorPool(int capacity, const Args&... args)
      : capacity_(capacity > 0 ? capacity : 0),
        items_(static_cast<Factor*>(
            ::operator new(sizeof(Factor) * static_cast<std::size_t>(capacity_),
                           std::align_val_t(alignof(Factor))))) {
    free_.reserve(static_cast<std::size_t>(capacity_));
    for (int i = 0; i < capacity_; ++i) {
      new (items_ + i) Factor(args...);
    }
    for (int i = capacity_ - 1; i >= 0; --i) {
      free_.push_back(i);
    }
  }
  ~FactorPool() {
    for (int i = 0; i < capacity_; ++i) {
      items_[i].~Factor();
    }
    ::operator delete(items_, std::align_val_t(alignof(Factor)));
  }
  FactorPool(const FactorPool&) = delete;
  FactorPool& operator=(const FactorPool&) = delete;

  [[nodiscard]] Factor* acquire() noexcept {
    if (free_.empty()) {
      return nullptr;
    }
    const int index = free_.back();
    free_.pop_back();
    return items_ + index;
  }
  void release(ceres::CostFunction* factor) noexcept override {
    const auto* item = static_cast<const Factor*>(factor);
    const auto index = item - items_;
    if (index >= 0 && index < capacity_ && free_.size() < static_cast<std::size_t>(capacity_)) {
      free_.push_back(static_cast<int>(index));
    }
  }
  [[nodiscard]] int capacity() const noexcept { return capacity_; }
  [[nodiscard]] int available() const noexcept { return static_cast<int>(free_.size()); }

 private:
  int capacity_;
  Factor* items_;
  std::vector<int> free_;
};

}  // namespace gici::graph
