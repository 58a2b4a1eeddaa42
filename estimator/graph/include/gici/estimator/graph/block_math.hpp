// Manifold arithmetic of the parameter blocks of the factor graph.
//
// Two kinds of block:
//   kVector      R^n, plus(x, d) = x + d, minus(y, x) = y - x.
//   kQuaternion  unit quaternion [w, x, y, z] with the convention of
//                ceres::QuaternionManifold: plus(x, d) = Exp(d) * x (left
//                perturbation), Exp(d) = [cos|d|, sin|d| d / |d|], and
//                minus(y, x) = Log(y * conj(x)) with Log the inverse of Exp.
//                The tangent vector is half the rotation vector.
//
// Every function works on raw arrays (no allocation) so that factors and the
// marginaliser can call it inside Ceres' Evaluate(). Jacobians are row-major.
#pragma once

#include <cstdint>

namespace gici::graph {

enum class BlockKind : std::uint8_t { kVector, kQuaternion };

inline constexpr int kMaxBlockAmbient = 16;  // largest parameter block (doubles)

// Tangent size of a block of `ambient` doubles (ambient 4 for quaternions).
[[nodiscard]] constexpr int tangent_size(BlockKind kind, int ambient) noexcept {
  return kind == BlockKind::kQuaternion ? 3 : ambient;
}

// x_plus_d = plus(x, d).
void block_plus(BlockKind kind, int ambient, const double* x, const double* d,
                double* x_plus_d) noexcept;

// y_minus_x = minus(y, x) (tangent size).
void block_minus(BlockKind kind, int ambient, const double* y, const double* x,
                 double* y_minus_x) noexcept;

// d/dd minus(plus(y, d), x) at d = 0: tangent x tangent, row-major. The
// identity for vectors; the inverse left Jacobian of SO(3) for quaternions.
void block_minus_jacobian(BlockKind kind, int ambient, const double* y, const double* x,
                          double* jacobian) noexcept;

// d plus(x, d) / dd at d = 0: ambient x tangent, row-major (the identity for
// vectors). Its columns are orthonormal for a unit quaternion, so an ambient
// Jacobian J_a = J_t * P^T gives back J_t = J_a * P, which is what Ceres
// computes from the ambient Jacobian a cost function returns.
void block_plus_jacobian(BlockKind kind, int ambient, const double* x, double* jacobian) noexcept;

// Converts a tangent Jacobian (rows x tangent) into the ambient Jacobian
// (rows x ambient) Ceres expects: J_a = J_t * P(x)^T. Both row-major.
void tangent_to_ambient(BlockKind kind, int ambient, const double* x, int rows,
                        const double* jacobian_tangent, double* jacobian_ambient) noexcept;

// Quaternion helpers ([w, x, y, z]).
void quaternion_product(const double* a, const double* b, double* ab) noexcept;
void quaternion_conjugate(const double* q, double* q_conj) noexcept;
// 3x3 rotation matrix (row-major) of a unit quaternion.
void quaternion_to_rotation(const double* q, double* rotation) noexcept;
// Inverse left (sign +1) or right (sign -1) Jacobian of SO(3) in half-angle
// units: d/da Log(Exp(a) * Exp(phi)) = J_l^-1(2 phi) for sign +1 and
// d/da Log(Exp(phi) * Exp(a)) = J_r^-1(2 phi) for sign -1.
void so3_inverse_jacobian(const double* phi, int sign, double* jacobian) noexcept;

}  // namespace gici::graph
