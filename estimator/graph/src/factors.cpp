#include "gici/estimator/graph/factors.hpp"

namespace gici::graph {
namespace {

using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using Tangent3 = Eigen::Matrix<double, 3, 3, Eigen::RowMajor>;

Status check_block(BlockKind kind, int ambient, std::size_t values, const char* what) {
  if (ambient < 1 || ambient > kMaxBlockAmbient) {
    return make_error(Errc::kInvalidArgument, "graph: {}: block size {} outside 1..{}", what,
                      ambient, kMaxBlockAmbient);
  }
  if (kind == BlockKind::kQuaternion && ambient != 4) {
    return make_error(Errc::kInvalidArgument, "graph: {}: a quaternion block has 4 values, not {}",
                      what, ambient);
  }
  if (values != static_cast<std::size_t>(ambient)) {
    return make_error(Errc::kInvalidArgument, "graph: {}: {} values given for a block of {}", what,
                      values, ambient);
  }
  return Status::success();
}

}  // namespace

// ---------------------------------------------------------------------------
PseudoMeasurementFactor::PseudoMeasurementFactor() {
  mutable_parameter_block_sizes()->reserve(1);
  mutable_parameter_block_sizes()->push_back(1);
  set_num_residuals(1);
}

Status PseudoMeasurementFactor::set(BlockKind kind, int ambient, std::span<const double> z,
                                    const SqrtInformation& sqrt_information) noexcept {
  GICI_RETURN_IF_ERROR(check_block(kind, ambient, z.size(), "pseudo-measurement"));
  kind_ = kind;
  ambient_ = ambient;
  tangent_ = tangent_size(kind, ambient);
  for (int i = 0; i < ambient; ++i) {
    z_[i] = z[static_cast<std::size_t>(i)];
  }
  sqrt_info_ = sqrt_information;
  (*mutable_parameter_block_sizes())[0] = ambient;
  set_num_residuals(tangent_);
  return Status::success();
}

bool PseudoMeasurementFactor::Evaluate(double const* const* parameters, double* residuals,
                                       double** jacobians) const {
  const int t = tangent_;
  double e[kMaxBlockAmbient];
  block_minus(kind_, ambient_, parameters[0], z_, e);
  const auto w = sqrt_info_.topLeftCorner(t, t);
  Eigen::Map<Eigen::VectorXd>(residuals, t).noalias() = w * Eigen::Map<const Eigen::VectorXd>(e, t);
  if (jacobians != nullptr && jacobians[0] != nullptr) {
    double d[kMaxBlockAmbient * kMaxBlockAmbient];
    block_minus_jacobian(kind_, ambient_, parameters[0], z_, d);
    double jt[kMaxBlockAmbient * kMaxBlockAmbient];
    Eigen::Map<RowMatrix>(jt, t, t).noalias() = w * Eigen::Map<const RowMatrix>(d, t, t);
    tangent_to_ambient(kind_, ambient_, parameters[0], t, jt, jacobians[0]);
  }
  return true;
}

// ---------------------------------------------------------------------------
BetweenFactor::BetweenFactor() {
  mutable_parameter_block_sizes()->reserve(2);
  mutable_parameter_block_sizes()->push_back(1);
  mutable_parameter_block_sizes()->push_back(1);
  set_num_residuals(1);
}

Status BetweenFactor::set(BlockKind kind, int ambient, std::span<const double> delta,
                          const SqrtInformation& sqrt_information) noexcept {
  GICI_RETURN_IF_ERROR(check_block(kind, ambient, delta.size(), "between"));
  kind_ = kind;
  ambient_ = ambient;
  tangent_ = tangent_size(kind, ambient);
  for (int i = 0; i < ambient; ++i) {
    delta_[i] = delta[static_cast<std::size_t>(i)];
  }
  sqrt_info_ = sqrt_information;
  (*mutable_parameter_block_sizes())[0] = ambient;
  (*mutable_parameter_block_sizes())[1] = ambient;
  set_num_residuals(tangent_);
  return Status::success();
}

bool BetweenFactor::Evaluate(double const* const* parameters, double* residuals,
                             double** jacobians) const {
  const int t = tangent_;
  const auto w = sqrt_info_.topLeftCorner(t, t);
  const double* xi = parameters[0];
  const double* xj = parameters[1];
  if (kind_ == BlockKind::kVector) {
    double e[kMaxBlockAmbient];
    for (int k = 0; k < t; ++k) {
      e[k] = xj[k] - xi[k] - delta_[k];
    }
    Eigen::Map<Eigen::VectorXd>(residuals, t).noalias() =
        w * Eigen::Map<const Eigen::VectorXd>(e, t);
    if (jacobians != nullptr) {
      if (jacobians[0] != nullptr) {
        Eigen::Map<RowMatrix>(jacobians[0], t, t) = -w;
      }
      if (jacobians[1] != nullptr) {
        Eigen::Map<RowMatrix>(jacobians[1], t, t) = w;
      }
    }
    return true;
  }
  // Quaternion: e = Log(q_j * conj(d * q_i)).
  double dqi[4];
  quaternion_product(delta_, xi, dqi);
  double phi[3];
  block_minus(kind_, ambient_, xj, dqi, phi);
  Eigen::Map<Eigen::Vector3d> r(residuals);
  r.noalias() = w.topLeftCorner<3, 3>() * Eigen::Map<const Eigen::Vector3d>(phi);
  if (jacobians == nullptr) {
    return true;
  }
  const Tangent3 w3 = w.topLeftCorner<3, 3>();
  if (jacobians[1] != nullptr) {
    Tangent3 jl;
    so3_inverse_jacobian(phi, +1, jl.data());
    const Tangent3 jt = w3 * jl;
    tangent_to_ambient(kind_, ambient_, xj, 3, jt.data(), jacobians[1]);
  }
  if (jacobians[0] != nullptr) {
    // Exp(a) q_i: d * Exp(a) = Exp(R(d) a) * d, so e = Log(Exp(phi) Exp(-R(d) a)).
    Tangent3 jr;
    so3_inverse_jacobian(phi, -1, jr.data());
    Tangent3 rd;
    quaternion_to_rotation(delta_, rd.data());
    const Tangent3 jt = -w3 * jr * rd;
    tangent_to_ambient(kind_, ambient_, xi, 3, jt.data(), jacobians[0]);
  }
  return true;
}

// ---------------------------------------------------------------------------
MarginalPriorFactor::MarginalPriorFactor(int max_blocks, int max_dimension)
    : max_blocks_(max_blocks),
      max_dimension_(max_dimension),
      blocks_(static_cast<std::size_t>(max_blocks)),
      j_(Eigen::MatrixXd::Zero(max_dimension, max_dimension)),
      r0_(Eigen::VectorXd::Zero(max_dimension)),
      delta_(Eigen::VectorXd::Zero(max_dimension)),
      scratch_(max_dimension, kMaxBlockAmbient) {
  mutable_parameter_block_sizes()->reserve(static_cast<std::size_t>(max_blocks));
  set_num_residuals(0);
}

void MarginalPriorFactor::clear() noexcept {
  num_blocks_ = 0;
  dimension_ = 0;
  rows_ = 0;
  mutable_parameter_block_sizes()->clear();
  set_num_residuals(0);
}

Status MarginalPriorFactor::add_block(BlockKind kind, int ambient, const double* x0) noexcept {
  const int t = tangent_size(kind, ambient);
  if (num_blocks_ >= max_blocks_ || dimension_ + t > max_dimension_) {
    return make_error(Errc::kOverflow,
                      "graph: marginal prior: {} blocks / dimension {} exceed the capacity {} / {}",
                      num_blocks_ + 1, dimension_ + t, max_blocks_, max_dimension_);
  }
  Block& b = blocks_[static_cast<std::size_t>(num_blocks_)];
  b.kind = kind;
  b.ambient = ambient;
  b.tangent = t;
  b.offset = dimension_;
  for (int i = 0; i < ambient; ++i) {
    b.x0[i] = x0[i];
  }
  ++num_blocks_;
  dimension_ += t;
  mutable_parameter_block_sizes()->push_back(ambient);  // within the reserved capacity
  return Status::success();
}

Eigen::Map<Eigen::MatrixXd, 0, Eigen::OuterStride<>> MarginalPriorFactor::jacobian(
    int rows) noexcept {
  return {j_.data(), rows, dimension_, Eigen::OuterStride<>(j_.outerStride())};
}

Eigen::Map<Eigen::VectorXd> MarginalPriorFactor::residual(int rows) noexcept {
  return {r0_.data(), rows};
}

void MarginalPriorFactor::set_rows(int rows) noexcept {
  rows_ = rows;
  set_num_residuals(rows);
}

Status MarginalPriorFactor::shift_linearisation_point(int k,
                                                      std::span<const double> delta) noexcept {
  if (k < 0 || k >= num_blocks_)
    return make_error(Errc::kOutOfRange, "graph: marginal prior: block {} of {}", k, num_blocks_);
  Block& b = blocks_[static_cast<std::size_t>(k)];
  if (b.kind != BlockKind::kVector || static_cast<int>(delta.size()) != b.ambient)
    return make_error(
        Errc::kInvalidArgument, "graph: marginal prior: shift of {} values on a block of {} ({})",
        delta.size(), b.ambient, b.kind == BlockKind::kVector ? "vector" : "quaternion");
  for (int i = 0; i < b.ambient; ++i)
    b.x0[i] += delta[static_cast<std::size_t>(i)];
  return Status::success();
}

bool MarginalPriorFactor::Evaluate(double const* const* parameters, double* residuals,
                                   double** jacobians) const {
  for (int k = 0; k < num_blocks_; ++k) {
    const Block& b = blocks_[static_cast<std::size_t>(k)];
    block_minus(b.kind, b.ambient, parameters[k], b.x0, delta_.data() + b.offset);
  }
  const auto j = j_.topLeftCorner(rows_, dimension_);
  Eigen::Map<Eigen::VectorXd> r(residuals, rows_);
  r.noalias() = j * delta_.head(dimension_);
  r += r0_.head(rows_);
  if (jacobians == nullptr) {
    return true;
  }
  for (int k = 0; k < num_blocks_; ++k) {
    if (jacobians[k] == nullptr) {
      continue;
    }
    const Block& b = blocks_[static_cast<std::size_t>(k)];
    if (b.kind == BlockKind::kVector) {
      Eigen::Map<RowMatrix>(jacobians[k], rows_, b.ambient) = j.middleCols(b.offset, b.tangent);
      continue;
    }
    Tangent3 d;
    block_minus_jacobian(b.kind, b.ambient, parameters[k], b.x0, d.data());
    Eigen::Map<RowMatrix> jt(scratch_.data(), rows_, 3);
    jt.noalias() = j.middleCols(b.offset, 3) * d;
    tangent_to_ambient(b.kind, b.ambient, parameters[k], rows_, scratch_.data(), jacobians[k]);
  }
  return true;
}

}  // namespace gici::graph
