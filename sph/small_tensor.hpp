#pragma once
// Small vectors and tensors of one particle or one pair, for Dim = 2 (plane strain) and Dim = 3 (issue 33,
// docs/numerics.md §11). Named members (x, y[, z]; xx, yy, xy ...) as the pair loops use them, so that the
// compiler keeps them in registers; every operation that the terms need is written once for both
// dimensions, with the fused association of the 2D terms (a.b = fma(a_x, b_x, a_y b_y) in 2D and
// fma(a_x, b_x, fma(a_y, b_y, a_z b_z)) in 3D), so that the 2D instantiation is today's expression.
// R: the scalar type (double; float for the pair terms of --precision mixed, docs/numerics.md §10).
#include <algorithm>
#include <cmath>
#include <type_traits>

namespace cc::sph {

template <int Dim>
concept SpaceDim = Dim == 2 || Dim == 3;

// Vectors.
template <class R>
struct Vec2T {
  R x, y;
};
template <class R>
struct Vec3T {
  R x, y, z;
};
template <class R, int Dim>
  requires SpaceDim<Dim>
using VecT = std::conditional_t<Dim == 2, Vec2T<R>, Vec3T<R>>;

// Symmetric tensors: the momentum pair tensor A_ij, the stress sigma = S - p I, the artificial stress R.
// 2D: the in-plane components (xx, yy, xy); 3D: all six.
template <class R>
struct Sym2T {
  R xx, yy, xy;
};
template <class R>
struct Sym3T {
  R xx, yy, zz, xy, xz, yz;
};
template <class R, int Dim>
  requires SpaceDim<Dim>
using SymT = std::conditional_t<Dim == 2, Sym2T<R>, Sym3T<R>>;

// General tensors a (x) b, row by row (L_ab = dv_a/dx_b: the velocity gradient, the correction matrix N).
template <class R>
struct Tensor2T {
  R xx, xy, yx, yy;
};
template <class R>
struct Tensor3T {
  R xx, xy, xz, yx, yy, yz, zx, zy, zz;
};
template <class R, int Dim>
  requires SpaceDim<Dim>
using TensorT = std::conditional_t<Dim == 2, Tensor2T<R>, Tensor3T<R>>;

// a . b, fused as the 2D terms have always been: fma(a_x, b_x, a_y b_y), and in 3D fma(a_x, b_x, fma(a_y, b_y, a_z b_z)).
template <class R>
[[gnu::always_inline]] inline R dot(const Vec2T<R>& a, const Vec2T<R>& b) {
  return std::fma(a.x, b.x, a.y * b.y);
}
template <class R>
[[gnu::always_inline]] inline R dot(const Vec3T<R>& a, const Vec3T<R>& b) {
  return std::fma(a.x, b.x, std::fma(a.y, b.y, a.z * b.z));
}

// Row a of a symmetric tensor, as a vector (row x of (xx, yy, xy) is (xx, xy)).
template <int Row, class R>
[[gnu::always_inline]] inline Vec2T<R> row(const Sym2T<R>& s) {
  static_assert(Row == 0 || Row == 1);
  if constexpr (Row == 0) return {s.xx, s.xy};
  else return {s.xy, s.yy};
}
template <int Row, class R>
[[gnu::always_inline]] inline Vec3T<R> row(const Sym3T<R>& s) {
  static_assert(Row >= 0 && Row <= 2);
  if constexpr (Row == 0) return {s.xx, s.xy, s.xz};
  else if constexpr (Row == 1) return {s.xy, s.yy, s.yz};
  else return {s.xz, s.yz, s.zz};
}

// S v (S symmetric), one dot product per row.
template <class R>
[[gnu::always_inline]] inline Vec2T<R> mul(const Sym2T<R>& s, const Vec2T<R>& v) {
  return {dot(row<0>(s), v), dot(row<1>(s), v)};
}
template <class R>
[[gnu::always_inline]] inline Vec3T<R> mul(const Sym3T<R>& s, const Vec3T<R>& v) {
  return {dot(row<0>(s), v), dot(row<1>(s), v), dot(row<2>(s), v)};
}

// w a (x) b: the tensor of entries (w a_a) b_b.
template <class R>
[[gnu::always_inline]] inline Tensor2T<R> weighted_outer(R w, const Vec2T<R>& a, const Vec2T<R>& b) {
  return {w * a.x * b.x, w * a.x * b.y, w * a.y * b.x, w * a.y * b.y};
}
template <class R>
[[gnu::always_inline]] inline Tensor3T<R> weighted_outer(R w, const Vec3T<R>& a, const Vec3T<R>& b) {
  return {w * a.x * b.x, w * a.x * b.y, w * a.x * b.z, w * a.y * b.x, w * a.y * b.y,
          w * a.y * b.z, w * a.z * b.x, w * a.z * b.y, w * a.z * b.z};
}

// Trace, determinant, inverse and product of the general tensors.
template <class R> inline R trace(const Tensor2T<R>& t) { return t.xx + t.yy; }
template <class R> inline R trace(const Tensor3T<R>& t) { return t.xx + t.yy + t.zz; }
template <class R> inline R determinant(const Tensor2T<R>& t) { return t.xx * t.yy - t.xy * t.yx; }
template <class R>
inline R determinant(const Tensor3T<R>& t) {
  return t.xx * (t.yy * t.zz - t.yz * t.zy) - t.xy * (t.yx * t.zz - t.yz * t.zx) +
         t.xz * (t.yx * t.zy - t.yy * t.zx);
}
// t^-1 by cofactors (t invertible).
template <class R>
inline Tensor2T<R> inverse(const Tensor2T<R>& t) {
  const R det = determinant(t);
  return {t.yy / det, -t.xy / det, -t.yx / det, t.xx / det};
}
template <class R>
inline Tensor3T<R> inverse(const Tensor3T<R>& t) {
  const R d = R(1) / determinant(t);
  return {(t.yy * t.zz - t.yz * t.zy) * d, (t.xz * t.zy - t.xy * t.zz) * d, (t.xy * t.yz - t.xz * t.yy) * d,
          (t.yz * t.zx - t.yx * t.zz) * d, (t.xx * t.zz - t.xz * t.zx) * d, (t.xz * t.yx - t.xx * t.yz) * d,
          (t.yx * t.zy - t.yy * t.zx) * d, (t.xy * t.zx - t.xx * t.zy) * d, (t.xx * t.yy - t.xy * t.yx) * d};
}
// a b.
template <class R>
inline Tensor2T<R> mul(const Tensor2T<R>& a, const Tensor2T<R>& b) {
  return {a.xx * b.xx + a.xy * b.yx, a.xx * b.xy + a.xy * b.yy, a.yx * b.xx + a.yy * b.yx, a.yx * b.xy + a.yy * b.yy};
}
template <class R>
inline Tensor3T<R> mul(const Tensor3T<R>& a, const Tensor3T<R>& b) {
  return {a.xx * b.xx + a.xy * b.yx + a.xz * b.zx, a.xx * b.xy + a.xy * b.yy + a.xz * b.zy,
          a.xx * b.xz + a.xy * b.yz + a.xz * b.zz, a.yx * b.xx + a.yy * b.yx + a.yz * b.zx,
          a.yx * b.xy + a.yy * b.yy + a.yz * b.zy, a.yx * b.xz + a.yy * b.yz + a.yz * b.zz,
          a.zx * b.xx + a.zy * b.yx + a.zz * b.zx, a.zx * b.xy + a.zy * b.yy + a.zz * b.zy,
          a.zx * b.xz + a.zy * b.yz + a.zz * b.zz};
}
// a + theta (b - a), entry by entry.
template <class R>
inline Tensor2T<R> lerp(const Tensor2T<R>& a, const Tensor2T<R>& b, R theta) {
  return {a.xx + theta * (b.xx - a.xx), a.xy + theta * (b.xy - a.xy), a.yx + theta * (b.yx - a.yx),
          a.yy + theta * (b.yy - a.yy)};
}
template <class R>
inline Tensor3T<R> lerp(const Tensor3T<R>& a, const Tensor3T<R>& b, R theta) {
  const auto f = [theta](R p, R q) { return p + theta * (q - p); };
  return {f(a.xx, b.xx), f(a.xy, b.xy), f(a.xz, b.xz), f(a.yx, b.yx), f(a.yy, b.yy),
          f(a.yz, b.yz), f(a.zx, b.zx), f(a.zy, b.zy), f(a.zz, b.zz)};
}
// acc += t, entry by entry (a sum over neighbours).
template <class R>
inline void add_to(Tensor3T<R>& acc, const Tensor3T<R>& t) {
  acc.xx += t.xx; acc.xy += t.xy; acc.xz += t.xz;
  acc.yx += t.yx; acc.yy += t.yy; acc.yz += t.yz;
  acc.zx += t.zx; acc.zy += t.zy; acc.zz += t.zz;
}
// The symmetric part (t + t^T) / 2 (3D: lambda_min of N; the 2D closed form needs none).
template <class R>
inline Sym3T<R> symmetric_part(const Tensor3T<R>& t) {
  return {t.xx, t.yy, t.zz, R(0.5) * (t.xy + t.yx), R(0.5) * (t.xz + t.zx), R(0.5) * (t.yz + t.zy)};
}

// The symmetric 3x3 eigenproblem by cyclic Jacobi rotations (Golub & Van Loan, Matrix Computations, §8.5):
// each rotation in the (p, q) plane zeroes the entry a_pq, with t = tan phi the smaller root of
// t^2 + 2 theta t - 1 = 0, theta = (a_qq - a_pp) / (2 a_pq), c = 1 / sqrt(1 + t^2), s = t c; then
// a_pp -= t a_pq, a_qq += t a_pq, a_pq = 0, and the other entries of rows p, q and the eigenvectors' columns
// p, q turn by (c, s). A fixed count of sweeps (rotations (0,1), (0,2), (1,2)) and no branch (a_pq = 0
// gives t = 0), so that a loop over particles vectorises and each particle's result depends on nothing but
// its tensor. Sweeps: measured on 10^6 rotated tensors with eigenvalue gaps from 0.1 down to 1e-12 of their
// size, a near-zero eigenvalue and random ones, 4 sweeps reach the converged rotations (off-diagonal below
// 1e-15 of the norm) to 1.4e-15 of the artificial stress's size and 3 sweeps do not (8e-6); kJacobiSweeps
// = 5 keeps one sweep of margin.
inline constexpr int kJacobiSweeps = 5;
struct JacobiEigen3 {
  double a00, a11, a22, a01, a02, a12;            // the rotated tensor: eigenvalues on the diagonal
  double v00, v01, v02, v10, v11, v12, v20, v21, v22;  // v_kp: component k of the eigenvector of a_pp
};
// (p, q) <- (c p - s q, s p + c q)
[[gnu::always_inline]] inline void jacobi_turn(double c, double s, double& p, double& q) {
  const double rp = p, rq = q;
  p = c * rp - s * rq;
  q = s * rp + c * rq;
}
// One rotation in the (p, q) plane; r is the third index: arp = a_rp, arq = a_rq; vkp, vkq: column p, q.
[[gnu::always_inline]] inline void jacobi_rotation(double& app, double& aqq, double& apq, double& arp, double& arq,
                                                   double& v0p, double& v0q, double& v1p, double& v1q,
                                                   double& v2p, double& v2q) {
  const bool zero = !(std::abs(apq) > 0.0);
  const double theta = (aqq - app) / (zero ? 1.0 : 2.0 * apq);
  // an overflowing theta^2 gives t = 0, the rotation a_pq that small needs
  const double t_root = std::copysign(1.0, theta) / (std::abs(theta) + std::sqrt(std::fma(theta, theta, 1.0)));
  const double t = zero ? 0.0 : t_root;
  const double c = 1.0 / std::sqrt(std::fma(t, t, 1.0)), s = t * c;
  app = app - t * apq;
  aqq = aqq + t * apq;
  apq = 0.0;
  jacobi_turn(c, s, arp, arq);
  jacobi_turn(c, s, v0p, v0q);
  jacobi_turn(c, s, v1p, v1q);
  jacobi_turn(c, s, v2p, v2q);
}
[[gnu::always_inline]] inline JacobiEigen3 jacobi_eigen(const Sym3T<double>& t) {
  JacobiEigen3 m{t.xx, t.yy, t.zz, t.xy, t.xz, t.yz, 1, 0, 0, 0, 1, 0, 0, 0, 1};
#pragma GCC unroll 8
  for (int sweep = 0; sweep < kJacobiSweeps; ++sweep) {
    jacobi_rotation(m.a00, m.a11, m.a01, m.a02, m.a12, m.v00, m.v01, m.v10, m.v11, m.v20, m.v21);
    jacobi_rotation(m.a00, m.a22, m.a02, m.a01, m.a12, m.v00, m.v02, m.v10, m.v12, m.v20, m.v22);
    jacobi_rotation(m.a11, m.a22, m.a12, m.a01, m.a02, m.v01, m.v02, m.v11, m.v12, m.v21, m.v22);
  }
  return m;
}

// Eigenvalues s[0] >= s[1] >= s[2] and unit eigenvectors (columns e[k] = (e[k][0], e[k][1], e[k][2])) of a
// symmetric 3x3 tensor: jacobi_eigen, sorted.
struct SymmetricEigen3 {
  double s[3];
  double e[3][3];
};
inline SymmetricEigen3 symmetric_eigen(const Sym3T<double>& t) {
  const JacobiEigen3 m = jacobi_eigen(t);
  const double d[3] = {m.a00, m.a11, m.a22};
  const double v[3][3] = {{m.v00, m.v01, m.v02}, {m.v10, m.v11, m.v12}, {m.v20, m.v21, m.v22}};
  int order[3] = {0, 1, 2};
  std::sort(order, order + 3, [&](int i, int j) { return d[i] > d[j]; });
  SymmetricEigen3 r{};
  for (int k = 0; k < 3; ++k) {
    r.s[k] = d[order[k]];
    for (int c = 0; c < 3; ++c) r.e[k][c] = v[c][order[k]];
  }
  return r;
}

}  // namespace cc::sph
