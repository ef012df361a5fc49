#pragma once
// Smoothing kernels with support 2h in 2D and 3D (docs/numerics.md §1). Each is a tiny struct with W(r) and dW/dr(r),
// so the pair loop can be instantiated once per kernel and the choice stays a run-time switch.
#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

namespace cc::sph {

enum class KernelType { CubicSpline, WendlandC2 };

inline const char* to_string(KernelType k) {
  return k == KernelType::CubicSpline ? "cubic" : "wendland";
}
inline KernelType kernel_from_string(const std::string& s) {
  if (s == "cubic") return KernelType::CubicSpline;
  if (s == "wendland") return KernelType::WendlandC2;
  throw std::invalid_argument("kernel must be 'cubic' or 'wendland', got '" + s + "'");
}

// Cubic spline M4 (Monaghan 1992), sigma_2D = 10/(7 pi h^2), sigma_3D = 1/(pi h^3), docs/numerics.md §1.1. Written branch-free
// with t2 = max(0, 2-q), t1 = max(0, 1-q): W = sigma/4 (t2^3 - 4 t1^3), the same piecewise
// polynomial (1 - 3/2 q^2 + 3/4 q^3 for q < 1, (2-q)^3/4 for 1 <= q < 2, 0 beyond), so that the
// pair loop vectorises. R: the scalar type of the evaluation (double; float for the pair terms of
// --precision mixed, docs/numerics.md §10); the constants are formed in double and then rounded to R.
// Dim: the space dimension (2 or 3), which sets only the normalisation sigma.
template <class R, int Dim = 2>
struct CubicSplineT {
  static_assert(Dim == 2 || Dim == 3, "kernels are 2D or 3D");
  using Scalar = R;
  R h, inv_h, sigma;
  explicit CubicSplineT(double h_)
      : h(static_cast<R>(h_)), inv_h(static_cast<R>(1.0 / h_)),
        sigma(static_cast<R>(Dim == 2 ? 10.0 / (7.0 * std::numbers::pi * h_ * h_)
                                      : 1.0 / (std::numbers::pi * h_ * h_ * h_))) {}
  R W(R r) const {
    const R q = r * inv_h;
    const R t2 = std::max(R(0), R(2) - q), t1 = std::max(R(0), R(1) - q);
    return R(0.25) * sigma * std::fma(R(-4) * t1 * t1, t1, t2 * t2 * t2);  // fused: see sph/pair_terms.hpp
  }
  R dWdr(R r) const {
    const R q = r * inv_h;
    const R t2 = std::max(R(0), R(2) - q), t1 = std::max(R(0), R(1) - q);
    return sigma * inv_h * std::fma(R(3) * t1, t1, R(-0.75) * t2 * t2);
  }
};
using CubicSpline = CubicSplineT<double>;

// Wendland C2 (Wendland 1995; Dehnen & Aly 2012), sigma_2D = 7/(4 pi h^2), sigma_3D = 21/(16 pi h^3),
// docs/numerics.md §1.2 (the same polynomial is C2 and positive definite in 2D and 3D).
template <class R, int Dim = 2>
struct WendlandC2T {
  static_assert(Dim == 2 || Dim == 3, "kernels are 2D or 3D");
  using Scalar = R;
  R h, inv_h, sigma;
  explicit WendlandC2T(double h_)
      : h(static_cast<R>(h_)), inv_h(static_cast<R>(1.0 / h_)),
        sigma(static_cast<R>(Dim == 2 ? 7.0 / (4.0 * std::numbers::pi * h_ * h_)
                                      : 21.0 / (16.0 * std::numbers::pi * h_ * h_ * h_))) {}
  R W(R r) const {
    const R q = r * inv_h;
    const R a = std::max(R(0), R(1) - R(0.5) * q);  // branch-free: a = 0 beyond the support
    return sigma * a * a * a * a * std::fma(R(2), q, R(1));
  }
  R dWdr(R r) const {
    const R q = r * inv_h;
    const R a = std::max(R(0), R(1) - R(0.5) * q);
    return R(-5) * sigma * inv_h * q * a * a * a;
  }
};
using WendlandC2 = WendlandC2T<double>;

// Value and derivative of the kernel chosen at run time (for set-up code and tests, not hot loops), in
// dimension dim (2 or 3).
inline double kernel_W(KernelType k, double h, double r, int dim = 2) {
  if (dim == 3) return k == KernelType::CubicSpline ? CubicSplineT<double, 3>(h).W(r) : WendlandC2T<double, 3>(h).W(r);
  return k == KernelType::CubicSpline ? CubicSpline(h).W(r) : WendlandC2(h).W(r);
}
inline double kernel_dWdr(KernelType k, double h, double r, int dim = 2) {
  if (dim == 3)
    return k == KernelType::CubicSpline ? CubicSplineT<double, 3>(h).dWdr(r) : WendlandC2T<double, 3>(h).dWdr(r);
  return k == KernelType::CubicSpline ? CubicSpline(h).dWdr(r) : WendlandC2(h).dWdr(r);
}

}  // namespace cc::sph
