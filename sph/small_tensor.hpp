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

// Eigenvalues s[0] >= s[1] >= s[2] and unit eigenvectors (columns e[k] = (e[k][0], e[k][1], e[k][2])) of a
// symmetric 3x3 tensor, by cyclic Jacobi rotations (Golub & Van Loan, Matrix Computations, §8.5): each
// rotation zeroes one off-diagonal entry; the sweeps stop when the off-diagonal entries are below 1e-15 of
// the tensor's norm (quadratic convergence: 4-6 sweeps), at most 20. Deterministic: a fixed order of
// rotations, no iteration count that depends on anything but the input.
struct SymmetricEigen3 {
  double s[3];
  double e[3][3];
};
inline SymmetricEigen3 symmetric_eigen(const Sym3T<double>& t) {
  double a[3][3] = {{t.xx, t.xy, t.xz}, {t.xy, t.yy, t.yz}, {t.xz, t.yz, t.zz}};
  double v[3][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  double norm2 = 0;
  for (auto& r : a)
    for (const double x : r) norm2 += x * x;
  const double tol2 = 1e-30 * norm2;
  for (int sweep = 0; sweep < 20; ++sweep) {
    const double off2 = a[0][1] * a[0][1] + a[0][2] * a[0][2] + a[1][2] * a[1][2];
    if (!(off2 > tol2)) break;
    for (int p = 0; p < 2; ++p)
      for (int q = p + 1; q < 3; ++q) {
        if (a[p][q] == 0.0) continue;
        // the rotation (c, s) in the (p, q) plane that zeroes a[p][q]: tan 2 phi = 2 a_pq / (a_qq - a_pp)
        const double theta = (a[q][q] - a[p][p]) / (2.0 * a[p][q]);
        const double tt = (theta >= 0 ? 1.0 : -1.0) / (std::abs(theta) + std::sqrt(theta * theta + 1.0));
        const double c = 1.0 / std::sqrt(tt * tt + 1.0), s = tt * c;
        for (int k = 0; k < 3; ++k) {  // a <- a J (columns p, q)
          const double akp = a[k][p], akq = a[k][q];
          a[k][p] = c * akp - s * akq;
          a[k][q] = s * akp + c * akq;
        }
        for (int k = 0; k < 3; ++k) {  // a <- J^T a (rows p, q)
          const double apk = a[p][k], aqk = a[q][k];
          a[p][k] = c * apk - s * aqk;
          a[q][k] = s * apk + c * aqk;
        }
        for (int k = 0; k < 3; ++k) {  // v <- v J
          const double vkp = v[k][p], vkq = v[k][q];
          v[k][p] = c * vkp - s * vkq;
          v[k][q] = s * vkp + c * vkq;
        }
      }
  }
  int order[3] = {0, 1, 2};
  std::sort(order, order + 3, [&](int i, int j) { return a[i][i] > a[j][j]; });
  SymmetricEigen3 r{};
  for (int k = 0; k < 3; ++k) {
    r.s[k] = a[order[k]][order[k]];
    for (int d = 0; d < 3; ++d) r.e[k][d] = v[d][order[k]];
  }
  return r;
}

}  // namespace cc::sph
