#pragma once
// 2D smoothing kernels with support 2h (docs/numerics.md §1). Each is a tiny struct with W(r) and dW/dr(r),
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

// Cubic spline M4 (Monaghan 1992), sigma_2D = 10/(7 pi h^2), docs/numerics.md §1.1. Written branch-free
// with t2 = max(0, 2-q), t1 = max(0, 1-q): W = sigma/4 (t2^3 - 4 t1^3), the same piecewise
// polynomial (1 - 3/2 q^2 + 3/4 q^3 for q < 1, (2-q)^3/4 for 1 <= q < 2, 0 beyond), so that the
// pair loop vectorises.
struct CubicSpline {
  double h, inv_h, sigma;
  explicit CubicSpline(double h_) : h(h_), inv_h(1.0 / h_), sigma(10.0 / (7.0 * std::numbers::pi * h_ * h_)) {}
  double W(double r) const {
    const double q = r * inv_h;
    const double t2 = std::max(0.0, 2.0 - q), t1 = std::max(0.0, 1.0 - q);
    return 0.25 * sigma * std::fma(-4.0 * t1 * t1, t1, t2 * t2 * t2);  // fused: see sph/pair_terms.hpp
  }
  double dWdr(double r) const {
    const double q = r * inv_h;
    const double t2 = std::max(0.0, 2.0 - q), t1 = std::max(0.0, 1.0 - q);
    return sigma * inv_h * std::fma(3.0 * t1, t1, -0.75 * t2 * t2);
  }
};

// Wendland C2 (Wendland 1995; Dehnen & Aly 2012), sigma_2D = 7/(4 pi h^2), docs/numerics.md §1.2.
struct WendlandC2 {
  double h, inv_h, sigma;
  explicit WendlandC2(double h_) : h(h_), inv_h(1.0 / h_), sigma(7.0 / (4.0 * std::numbers::pi * h_ * h_)) {}
  double W(double r) const {
    const double q = r * inv_h;
    const double a = std::max(0.0, 1.0 - 0.5 * q);  // branch-free: a = 0 beyond the support
    return sigma * a * a * a * a * std::fma(2.0, q, 1.0);
  }
  double dWdr(double r) const {
    const double q = r * inv_h;
    const double a = std::max(0.0, 1.0 - 0.5 * q);
    return -5.0 * sigma * inv_h * q * a * a * a;
  }
};

// Value and derivative of the kernel chosen at run time (for set-up code and tests, not hot loops).
inline double kernel_W(KernelType k, double h, double r) {
  return k == KernelType::CubicSpline ? CubicSpline(h).W(r) : WendlandC2(h).W(r);
}
inline double kernel_dWdr(KernelType k, double h, double r) {
  return k == KernelType::CubicSpline ? CubicSpline(h).dWdr(r) : WendlandC2(h).dWdr(r);
}

}  // namespace cc::sph
