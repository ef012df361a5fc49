#pragma once
// The SPH terms of one particle pair (i, j), each a small inline function named after what it computes,
// with its equation and source. The fused pair loops of sph/solver_pairs.cpp (the gathers over the full list and
// the clusters, and the half list, docs/numerics.md §9) call them in the same order, so a change of a term is made here
// once. Conventions: r_ij = x_i - x_j, grad_i W_ij = W'(r) r_ij / r, v_ji = v_j - v_i; all SI units.
// Every expression's association and its fused multiply-adds are written out (the build contracts
// nothing itself, -ffp-contract=off), so the rounding is the source's on every compiler and ISA: do not
// "simplify" an expression without checking the regression goldens (docs/performance.md, "Floating-point
// contraction").
// The pair-level terms are templates on their scalar type R: double, or float for the pair terms of
// --precision mixed (docs/numerics.md §10). Their constants are written R(c), which is c itself for
// double, so the double instantiation is the expression it was before the template.
#include <cmath>
#include <cstdint>

#include "sph/small_tensor.hpp"

namespace cc::sph::pair {

// a b + c with one rounding (IEEE 754 fusedMultiplyAdd): the same bits on every machine; one instruction
// where the ISA has FMA (x86-64-v3 and up, the build's default), a library call elsewhere.
template <class R>
[[gnu::always_inline]] inline R fmadd(R a, R b, R c) { return std::fma(a, b, c); }

// s + a b into a double running sum s: for double one fused multiply-add (as fmadd); for float the
// product rounded once to float and then added in double (the sums over neighbours stay double).
[[gnu::always_inline]] inline double accumulate(double s, double a, double b) { return std::fma(a, b, s); }
[[gnu::always_inline]] inline double accumulate(double s, float a, float b) { return s + static_cast<double>(a * b); }

// The small vectors and tensors of sph/small_tensor.hpp (2D and 3D): stresses and the momentum pair tensor
// A_ij are symmetric (Sym2T: xx, yy, xy; Sym3T: all six), a (x) b terms such as the velocity gradient general.
using cc::sph::Sym2T;
using cc::sph::Sym3T;
using cc::sph::SymT;
using cc::sph::Tensor2T;
using cc::sph::Tensor3T;
using cc::sph::TensorT;
using cc::sph::Vec2T;
using cc::sph::Vec3T;
using cc::sph::VecT;
using Sym2 = Sym2T<double>;
using Sym3 = Sym3T<double>;
using Tensor2 = Tensor2T<double>;
using Tensor3 = Tensor3T<double>;
using Vec2 = Vec2T<double>;
using Vec3 = Vec3T<double>;

// Kernel gradient factor W'(r)/r, masked: grad_i W_ij = f r_ij. mask = 1 inside the support and not
// coincident, else 0 (docs/numerics.md §1).
template <class K, class R>
inline R kernel_gradient_factor(const K& kern, R r, R mask) {
  return mask * kern.dWdr(r) / r;
}

// w a (x) grad_i W_ij. Velocity gradient (paper Eq. (16)): w = V_j, a = v_j - v_i;
// correction matrix of Randles & Libersky (docs/numerics.md §2.1): w = V_j, a = x_i - x_j, subtracted.
// (cc::sph::weighted_outer of sph/small_tensor.hpp, for 2D and 3D vectors; this is its 2D form on components.)
template <class R>
inline Tensor2T<R> weighted_outer(R w, R ax, R ay, R gx, R gy) {
  return cc::sph::weighted_outer(w, Vec2T<R>{ax, ay}, Vec2T<R>{gx, gy});
}

// Smallest eigenvalue of the symmetric part of the correction matrix N_i (docs/numerics.md §3.4): how much of the
// kernel's second moment survives in the worst direction (1 in the bulk, 0.50 on a flat free surface, 0.24 at
// a 90 degree corner of a square lattice at h/dx = 1.5; lambda_min^-1 is the largest amplification of L N^-1).
// 2D: the closed form; 3D: the smallest eigenvalue by Jacobi rotations (sph/small_tensor.hpp).
inline double correction_matrix_lambda_min(const Tensor2& n) {
  const double mean = 0.5 * (n.xx + n.yy), half = 0.5 * (n.xx - n.yy), off = 0.5 * (n.xy + n.yx);
  return mean - std::sqrt(half * half + off * off);
}
inline double correction_matrix_lambda_min(const Tensor3& n) { return symmetric_eigen(symmetric_part(n)).s[2]; }

// Weight theta of the corrected velocity gradient, docs/numerics.md §3.4: 0 for lambda_min <= lo (a support cut
// more than by a flat free surface: corners, a particle carried at the edge of an FE tool), 1 for
// lambda_min >= hi, linear between (so L changes continuously as a particle's support shrinks).
inline double correction_weight(double lambda_min, double lo, double hi) {
  if (lambda_min >= hi) return 1.0;
  if (lambda_min <= lo) return 0.0;
  return (lambda_min - lo) / (hi - lo);
}

// Weight of the corrected velocity gradient by the tool's share of the support, docs/numerics.md §3.4:
// s = sum over rigid tool neighbours j of V_j W_ij (0 away from a particle tool, about 1 inside it);
// 1 - s / s_off, clamped to [0, 1]: no correction across the tool interface, where the velocity jumps and
// the linear field that N^-1 makes exact does not exist.
inline double tool_share_weight(double s, double s_off) {
  if (!(s > 0.0)) return 1.0;
  if (s >= s_off) return 0.0;
  return 1.0 - s / s_off;
}

// The Randles & Libersky (1996) / Bonet & Lok (1999) gradient blended with weight theta in [0, 1],
// docs/numerics.md §3.4: L + theta (L N^-1 - L); theta = 1 gives L N^-1 itself, theta = 0 gives L.
// N must be invertible where theta > 0 (the guard's lambda_min(N) > lo > 0).
// T: Tensor2 or Tensor3.
template <class T>
inline T blended_corrected_gradient(const T& l, const T& n, double theta) {
  if (theta <= 0.0) return l;
  const T c = mul(l, inverse(n));  // det N > 0: lambda_min(N) > lo > 0 where theta > 0
  if (theta >= 1.0) return c;
  return lerp(l, c, theta);
}

// The guarded gradient, docs/numerics.md §3.4: the blend with theta = correction_weight(lambda_min(N)) times
// tool_weight (tool_share_weight of the particle; 1 without tool particles).
template <class T>
inline T guarded_corrected_gradient(const T& l, const T& n, double lo, double hi, double tool_weight) {
  return blended_corrected_gradient(l, n, correction_weight(correction_matrix_lambda_min(n), lo, hi) * tool_weight);
}

// (v_j - v_i).grad_i W_ij, the velocity-divergence factor of the mass-form continuity term. Always inlined:
// the cluster lane loop calls it directly, and an out-of-line call there runs lane by lane (2.5 x slower).
template <class V>
[[gnu::always_inline]] inline auto relative_velocity_divergence(const V& dv, const V& g) {
  return dot(dv, g);
}
template <class R>
[[gnu::always_inline]] inline R relative_velocity_divergence(R dvx, R dvy, R gx, R gy) {
  return relative_velocity_divergence(Vec2T<R>{dvx, dvy}, Vec2T<R>{gx, gy});
}

// Continuity in mass form, paper Eq. (10): m_j (v_j - v_i).grad_i W_ij (drho_i/dt gets minus this).
template <class R>
inline R continuity_mass_term(R m_j, R dvx, R dvy, R gx, R gy) {
  return m_j * relative_velocity_divergence(dvx, dvy, gx, gy);
}

// 1 / (rho_i rho_j) of the momentum equation, from V_j = m_j / rho_j and 1 / rho_i (both precomputed).
template <class R>
inline R inverse_density_product(R vol_j, R inv_rho_i, R m_j) {
  return vol_j * inv_rho_i / m_j;
}

// Artificial-stress weight f_ij^n = (W_ij / W(dx))^n, Gray, Monaghan & Swift (2001), docs/numerics.md §3.2;
// n = 4 (the default) without pow. wr = W_ij / W(dx).
template <bool N4, class R>
inline R artificial_stress_weight(R wr, R n) {
  if constexpr (N4) return (wr * wr) * (wr * wr);
  else return std::pow(wr, n);
}

// Monaghan (1992) artificial viscosity Pi_ij for an approaching pair (vr = v_ij.r_ij < 0), docs/numerics.md §3.1.
template <class R>
inline R artificial_viscosity(R vr, R r2, R h, R eta2h2, R alpha, R beta, R c_ij, R rho_ij) {
  if (vr >= R(0)) return R(0);
  const R mu = h * vr / (r2 + eta2h2);
  return fmadd(-alpha * c_ij, mu, beta * mu * mu) / rho_ij;
}

// Momentum pair tensor A_ij = (sigma_i + sigma_j) / (rho_i rho_j) + f^n (R_i + R_j) - Pi_ij I, paper Eq. (14)
// with the artificial stress (docs/numerics.md §3.2) and viscosity (§3.1); sigma = S - p I, f_as = f^n times
// the on/off factor, pi = Pi_ij times its on/off factors.
// One component of A_ij without the viscosity: (sigma_i + sigma_j) inv_rr + f_as (R_i + R_j).
template <class R>
[[gnu::always_inline]] inline R momentum_pair_component(R sig_i, R sig_j, R inv_rr, R f_as, R r_i, R r_j) {
  return fmadd(sig_i + sig_j, inv_rr, f_as * (r_i + r_j));
}
template <class R>
inline Sym2T<R> momentum_pair_tensor(const Sym2T<R>& sig_i, const Sym2T<R>& sig_j, R inv_rr, R f_as,
                                     const Sym2T<R>& r_i, const Sym2T<R>& r_j, R pi) {
  return {momentum_pair_component(sig_i.xx, sig_j.xx, inv_rr, f_as, r_i.xx, r_j.xx) - pi,
          momentum_pair_component(sig_i.yy, sig_j.yy, inv_rr, f_as, r_i.yy, r_j.yy) - pi,
          momentum_pair_component(sig_i.xy, sig_j.xy, inv_rr, f_as, r_i.xy, r_j.xy)};
}
template <class R>
inline Sym3T<R> momentum_pair_tensor(const Sym3T<R>& sig_i, const Sym3T<R>& sig_j, R inv_rr, R f_as,
                                     const Sym3T<R>& r_i, const Sym3T<R>& r_j, R pi) {
  return {momentum_pair_component(sig_i.xx, sig_j.xx, inv_rr, f_as, r_i.xx, r_j.xx) - pi,
          momentum_pair_component(sig_i.yy, sig_j.yy, inv_rr, f_as, r_i.yy, r_j.yy) - pi,
          momentum_pair_component(sig_i.zz, sig_j.zz, inv_rr, f_as, r_i.zz, r_j.zz) - pi,
          momentum_pair_component(sig_i.xy, sig_j.xy, inv_rr, f_as, r_i.xy, r_j.xy),
          momentum_pair_component(sig_i.xz, sig_j.xz, inv_rr, f_as, r_i.xz, r_j.xz),
          momentum_pair_component(sig_i.yz, sig_j.yz, inv_rr, f_as, r_i.yz, r_j.yz)};
}

// A_ij grad_i W_ij: dv_i/dt = sum_j m_j A_ij grad_i W_ij, paper Eq. (14); the j side gets -m_i of it.
// S: Sym2T or Sym3T, V the vector of its dimension.
template <class S, class V>
[[gnu::always_inline]] inline V pair_force(const S& a, const V& g) { return mul(a, g); }
template <class R>
inline Vec2T<R> pair_force(const Sym2T<R>& a, R gx, R gy) { return pair_force(a, Vec2T<R>{gx, gy}); }

// Pair work rate (v_j - v_i).(A_ij grad_i W_ij), the same seen from i and from j.
template <class V>
[[gnu::always_inline]] inline auto pair_work(const V& dv, const V& f) { return dot(dv, f); }
template <class R>
inline R pair_work(R dvx, R dvy, const Vec2T<R>& f) { return pair_work(Vec2T<R>{dvx, dvy}, f); }

// Share of the pair work that the conjugate energy equation gives particle i (docs/numerics.md §7.1):
// 0 for rigid i, 1/2 between workpiece particles, 1 where j is rigid and stores no energy.
// wp = 1 for a workpiece particle, 0 for a tool or fixed one.
template <class R>
inline R conjugate_energy_share(R wp_i, R wp_j) { return wp_i * (R(1) - R(0.5) * wp_j); }

// XSPH weight m_j W_ij / rho_bar_ij of the velocity correction (Monaghan 1989), docs/numerics.md §3.3;
// mw = m_j W_ij (times its masks).
template <class R>
inline R xsph_weight(R mw, R rho_i, R rho_j) { return mw / (R(0.5) * (rho_i + rho_j)); }

// Artificial stress tensor R from the full in-plane stress (Gray, Monaghan & Swift 2001), docs/numerics.md §3.2:
// R = sum_k r_k n_k n_k^T over the principal directions, r_k = -eps s_k / rho^2 where s_k > 0, else 0.
// Written without trigonometry through the spectral projector P1 = (sigma - s2 I) / (s1 - s2), so
// that R = r2 I + (r1 - r2) P1 (for s1 = s2, r1 = r2 and R = r1 I), which vectorises. (A per-particle
// term, used by the pair loops through R_i + R_j.)
inline void artificial_stress_tensor(double eps, double rho, double sxx, double syy, double sxy, double& rxx,
                                     double& ryy, double& rxy) {
  const double mean = 0.5 * (sxx + syy), half = 0.5 * (sxx - syy);
  const double rad = std::sqrt(half * half + sxy * sxy);
  const double s1 = mean + rad, s2 = mean - rad;  // principal stresses, s1 >= s2
  const double inv_rho2 = 1.0 / (rho * rho);
  const double r1 = s1 > 0.0 ? -eps * s1 * inv_rho2 : 0.0;
  const double r2 = s2 > 0.0 ? -eps * s2 * inv_rho2 : 0.0;
  const double d = 2.0 * rad;  // s1 - s2
  const double k = d > 0.0 ? (r1 - r2) / d : 0.0;
  rxx = r2 + k * (sxx - s2);
  ryy = r2 + k * (syy - s2);
  rxy = k * sxy;
}
// The same in 3D from the six components of sigma: R = sum_k r_k e_k e_k^T over the eigenpairs of
// sph/small_tensor.hpp's Jacobi rotations (unsorted: the sum does not depend on their order). Branch-free
// and always inlined, so that the per-particle loop over it vectorises (docs/performance.md, 3D).
[[gnu::always_inline]] inline Sym3 artificial_stress_tensor(double eps, double rho, const Sym3& sigma) {
  const JacobiEigen3 m = jacobi_eigen(sigma);
  const double inv_rho2 = 1.0 / (rho * rho);
  const double s[3] = {m.a00, m.a11, m.a22};
  const double e0[3] = {m.v00, m.v01, m.v02}, e1[3] = {m.v10, m.v11, m.v12}, e2[3] = {m.v20, m.v21, m.v22};
  Sym3 r{0, 0, 0, 0, 0, 0};
#pragma GCC unroll 3
  for (int k = 0; k < 3; ++k) {  // e0[k], e1[k], e2[k]: the x, y, z components of eigenvector k
    const double rk = s[k] > 0.0 ? -eps * s[k] * inv_rho2 : 0.0;
    r.xx += rk * e0[k] * e0[k];
    r.yy += rk * e1[k] * e1[k];
    r.zz += rk * e2[k] * e2[k];
    r.xy += rk * e0[k] * e1[k];
    r.xz += rk * e0[k] * e2[k];
    r.yz += rk * e1[k] * e2[k];
  }
  return r;
}

}  // namespace cc::sph::pair
