#include "gici/estimator/graph/block_math.hpp"

#include <cmath>

namespace gici::graph {
namespace {

void skew(const double* v, double* m) noexcept {
  m[0] = 0.0;
  m[1] = -v[2];
  m[2] = v[1];
  m[3] = v[2];
  m[4] = 0.0;
  m[5] = -v[0];
  m[6] = -v[1];
  m[7] = v[0];
  m[8] = 0.0;
}

void quaternion_exp(const double* d, double* q) noexcept {
  const double norm = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
  if (norm == 0.0) {
    q[0] = 1.0;
    q[1] = q[2] = q[3] = 0.0;
    return;
  }
  const double s = std::sin(norm) / norm;
  q[0] = std::cos(norm);
  q[1] = s * d[0];
  q[2] = s * d[1];
  q[3] = s * d[2];
}

void quaternion_log(const double* q, double* d) noexcept {
  const double v_norm = std::sqrt(q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  if (v_norm == 0.0) {
    d[0] = d[1] = d[2] = 0.0;
    return;
  }
  const double theta = std::atan2(v_norm, q[0]);
  const double s = theta / v_norm;
  d[0] = s * q[1];
  d[1] = s * q[2];
  d[2] = s * q[3];
}

}  // namespace

void quaternion_product(const double* a, const double* b, double* ab) noexcept {
  const double w = a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3];
  const double x = a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2];
  const double y = a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1];
  const double z = a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0];
  ab[0] = w;
  ab[1] = x;
  ab[2] = y;
  ab[3] = z;
}

void quaternion_conjugate(const double* q, double* q_conj) noexcept {
  q_conj[0] = q[0];
  q_conj[1] = -q[1];
  q_conj[2] = -q[2];
  q_conj[3] = -q[3];
}

void quaternion_to_rotation(const double* q, double* r) noexcept {
  const double w = q[0], x = q[1], y = q[2], z = q[3];
  r[0] = 1.0 - 2.0 * (y * y + z * z);
  r[1] = 2.0 * (x * y - w * z);
  r[2] = 2.0 * (x * z + w * y);
  r[3] = 2.0 * (x * y + w * z);
  r[4] = 1.0 - 2.0 * (x * x + z * z);
  r[5] = 2.0 * (y * z - w * x);
  r[6] = 2.0 * (x * z - w * y);
  r[7] = 2.0 * (y * z + w * x);
  r[8] = 1.0 - 2.0 * (x * x + y * y);
}

void so3_inverse_jacobian(const double* phi, int sign, double* jacobian) noexcept {
  const double theta_v[3] = {2.0 * phi[0], 2.0 * phi[1], 2.0 * phi[2]};
  const double theta2 = theta_v[0] * theta_v[0] + theta_v[1] * theta_v[1] + theta_v[2] * theta_v[2];
  const double theta = std::sqrt(theta2);
  // Coefficient of [theta]x^2: 1/theta^2 - (1 + cos)/(2 theta sin); 1/12 + theta^2/720 near 0.
  double c = 0.0;
  if (theta < 1e-4) {
    c = 1.0 / 12.0 + theta2 / 720.0;
  } else {
    c = 1.0 / theta2 - (1.0 + std::cos(theta)) / (2.0 * theta * std::sin(theta));
  }
  double k[9];
  skew(theta_v, k);
  double k2[9];
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      k2[3 * i + j] = k[3 * i] * k[j] + k[3 * i + 1] * k[3 + j] + k[3 * i + 2] * k[6 + j];
    }
  }
  const double half = sign > 0 ? -0.5 : 0.5;
  for (int i = 0; i < 9; ++i) {
    jacobian[i] = half * k[i] + c * k2[i] + ((i % 4) == 0 ? 1.0 : 0.0);
  }
}

void block_plus(BlockKind kind, int ambient, const double* x, const double* d,
                double* x_plus_d) noexcept {
  if (kind == BlockKind::kQuaternion) {
    double q_delta[4];
    quaternion_exp(d, q_delta);
    quaternion_product(q_delta, x, x_plus_d);
    return;
  }
  for (int i = 0; i < ambient; ++i) {
    x_plus_d[i] = x[i] + d[i];
  }
}

void block_minus(BlockKind kind, int ambient, const double* y, const double* x,
                 double* y_minus_x) noexcept {
  if (kind == BlockKind::kQuaternion) {
    double x_conj[4];
    quaternion_conjugate(x, x_conj);
    double delta[4];
    quaternion_product(y, x_conj, delta);
    quaternion_log(delta, y_minus_x);
    return;
  }
  for (int i = 0; i < ambient; ++i) {
    y_minus_x[i] = y[i] - x[i];
  }
}

void block_minus_jacobian(BlockKind kind, int ambient, const double* y, const double* x,
                          double* jacobian) noexcept {
  if (kind == BlockKind::kQuaternion) {
    // minus(Exp(d) y, x) = Log(Exp(d) Exp(phi)) with phi = minus(y, x).
    double phi[3];
    block_minus(kind, ambient, y, x, phi);
    so3_inverse_jacobian(phi, +1, jacobian);
    return;
  }
  for (int i = 0; i < ambient; ++i) {
    for (int j = 0; j < ambient; ++j) {
      jacobian[i * ambient + j] = i == j ? 1.0 : 0.0;
    }
  }
}

void block_plus_jacobian(BlockKind kind, int ambient, const double* x, double* jacobian) noexcept {
  if (kind == BlockKind::kQuaternion) {
    // d (Exp(d) * x) / dd at 0 = [0; d] * x, column by column.
    const double w = x[0], a = x[1], b = x[2], c = x[3];
    const double p[12] = {-a, -b, -c,  //
                          w,  c,  -b,  //
                          -c, w,  a,   //
                          b,  -a, w};
    for (int i = 0; i < 12; ++i) {
      jacobian[i] = p[i];
    }
    return;
  }
  for (int i = 0; i < ambient; ++i) {
    for (int j = 0; j < ambient; ++j) {
      jacobian[i * ambient + j] = i == j ? 1.0 : 0.0;
    }
  }
}

void tangent_to_ambient(BlockKind kind, int ambient, const double* x, int rows,
                        const double* jacobian_tangent, double* jacobian_ambient) noexcept {
  if (kind == BlockKind::kQuaternion) {
    double p[12];
    block_plus_jacobian(kind, ambient, x, p);
    for (int r = 0; r < rows; ++r) {
      const double* jt = jacobian_tangent + 3 * r;
      double* ja = jacobian_ambient + 4 * r;
      for (int i = 0; i < 4; ++i) {
        ja[i] = jt[0] * p[3 * i] + jt[1] * p[3 * i + 1] + jt[2] * p[3 * i + 2];
      }
    }
    return;
  }
  for (int i = 0; i < rows * ambient; ++i) {
    jacobian_ambient[i] = jacobian_tangent[i];
  }
}

}  // namespace gici::graph
