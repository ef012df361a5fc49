// The pair loops of the solver (docs/numerics.md §9): the fused gathers over the full Verlet list and over
// the clusters, the half list with its Newton's-third-law scatter, and their dispatch by kernel, precision
// and switches. The pair terms themselves are in sph/pair_terms.hpp; the rest of the step in sph/solver.cpp
// and sph/solver_*.cpp.
#include "sph/solver.hpp"

#include "sph/pair_terms.hpp"
#include "sph/solver_internal.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <type_traits>

#include <omp.h>

namespace cc::sph {

using namespace solver_internal;

// Everything the two pair loops read and write, gathered once per call (docs/numerics.md §9).
// The constants of the pair terms in their scalar type R (pair_core): the PairView's doubles for double, and
// for float (--precision mixed) those doubles rounded once per pair loop (PairView::kf), not per pair.
template <class R>
struct PairConsts {
  R h, supp2, tiny2, av, tool_av, alpha, beta, eta2h2, as, as_n, inv_wdx;
};

struct Solver::PairView {
  double h, supp2, tiny2;
  double av, tool_av, alpha, beta, eta2h2;  // artificial viscosity: on/off, factor on tool pairs, parameters
  double as, as_n, inv_wdx;                 // artificial stress: on/off, exponent, 1 / W(dx)
  double xe, G;                             // XSPH epsilon, shear modulus [Pa]
  double k2_wp, k2_tool, k_mix, eta2;       // conduction: pair conductivities 2k (same body), Cleary-Monaghan
                                            //   value across workpiece-tool, (eta h)^2 [W/(m K)], [m^2]
  bool mass_form;
  double gc_lo, gc_hi;  // gradient-correction guard: lambda_min(N) of no and of full correction (§3.4)
  double gc_share_off;  //   and the tool share of the support with no correction
  const double* TSH;    //   the tool share per particle (gradient correction with tool particles, else nullptr)
  const double *X, *Y, *VX, *VY, *RHO, *M, *VOL, *SEXX, *SEYY, *SXX, *SYY, *SXY, *C, *RXX, *RYY, *RXY, *WP, *TL;
  const std::uint8_t* B;
  const double* CBOX;      // cluster list with the skip: the clusters' bounding boxes (Solver::cluster_boxes),
  std::uint32_t* CSKIP;    //   and per particle the clusters of its row the last pair loop skipped; else nullptr
  const double* T;  // temperature [K] (conduction only, else nullptr)
  double *DRHO, *AX, *AY, *DE, *XSX, *XSY, *DSXX, *DSYY, *DSXY, *DSZZ;
  double* QDOT;     // heat flow [W/m] (conduction only)
  int* NNB;
  PairConsts<float> kf;  // h ... inv_wdx above, rounded to float (set by pair_view())
  // 3D only (else nullptr): z, v_z, S_zz - p, S_xz, S_yz, the artificial stress's zz, xz, yz, and the rates
  const double *Z = nullptr, *VZ = nullptr, *SEZZ = nullptr, *SXZ = nullptr, *SYZ = nullptr, *RZZ = nullptr,
               *RXZ = nullptr, *RYZ = nullptr, *SZZ = nullptr;
  double *AZ = nullptr, *XSZ = nullptr, *DSXZ = nullptr, *DSYZ = nullptr;
  double lz = 0.0, inv_lz = 0.0;  // 3D periodic in z (SolverConfig::periodic_z): the period Lz [m] and 1 / Lz; else 0
  double box_z = 1.0;             // 1: the cluster boxes' z bounds enter the skip test; 0 (periodic z): only x, y
};

Solver::PairView Solver::pair_view() {
  const double h = h_;
  PairView v{h, 4.0 * h * h, 1e-24 * 4.0 * h * h,
                  cfg_.artificial_viscosity ? 1.0 : 0.0, cfg_.tool_viscosity ? 1.0 : 0.0, cfg_.av_alpha,
                  cfg_.av_beta, cfg_.av_eta * cfg_.av_eta * h * h,
                  cfg_.artificial_stress ? 1.0 : 0.0, cfg_.as_n, 1.0 / w_dx_,
                  cfg_.xsph_eps, mat_.G(),
                  2.0 * cfg_.heat.k_wp, 2.0 * cfg_.heat.k_tool, pair::pair_conductivity(cfg_.heat.k_wp, cfg_.heat.k_tool),
                  cfg_.heat.eta * cfg_.heat.eta * h * h,
                  cfg_.continuity == ContinuityForm::Mass,
                  cfg_.gradient_correction_lambda_off, cfg_.gradient_correction_lambda_full,
                  cfg_.gradient_correction_tool_share_off, tool_share_.empty() ? nullptr : tool_share_.data(),
                  p_.x.data(), p_.y.data(), p_.vx.data(), p_.vy.data(), p_.rho.data(), p_.m.data(), vol_.data(),
                  sexx_.data(), seyy_.data(), p_.sxx.data(), p_.syy.data(), p_.sxy.data(), c_.data(), rxx_.data(),
                  ryy_.data(), rxy_.data(), wp_.data(), tl_.data(),
                  p_.body.data(), cluster_box_.empty() ? nullptr : cluster_box_.data(),
                  cluster_skips_.empty() ? nullptr : cluster_skips_.data(),
                  conduct_ ? p_.T.data() : nullptr,
                  p_.drho.data(), p_.ax.data(), p_.ay.data(), p_.de.data(), dxdt_.data(), dydt_.data(),
                  dsxx_.data(), dsyy_.data(), dsxy_.data(), dszz_.data(), conduct_ ? p_.qdot.data() : nullptr,
                  nnb_.data(), {}};
  const auto f = [](double a) { return static_cast<float>(a); };
  v.kf = {f(v.h), f(v.supp2), f(v.tiny2), f(v.av), f(v.tool_av), f(v.alpha), f(v.beta), f(v.eta2h2), f(v.as), f(v.as_n),
          f(v.inv_wdx)};
  if (three_d_) {
    v.Z = p_.z.data();
    v.VZ = p_.vz.data();
    v.SEZZ = sezz_.data();
    v.SXZ = p_.sxz.data();
    v.SYZ = p_.syz.data();
    v.SZZ = p_.szz.data();
    v.RZZ = rzz_.data();
    v.RXZ = rxz_.data();
    v.RYZ = ryz_.data();
    v.AZ = p_.az.data();
    v.XSZ = dzdt_.data();
    v.DSXZ = dsxz_.data();
    v.DSYZ = dsyz_.data();
    if (grid_.period_z() > 0.0) {
      v.lz = grid_.period_z();
      v.inv_lz = 1.0 / v.lz;
      v.box_z = 0.0;
    }
  }
  return v;
}

namespace {
// The state of particle i that a pair loop holds while it visits i's neighbours. R: the scalar type of the
// pair terms (double, or float for --precision mixed, docs/numerics.md §10); position and velocity stay
// double, so that r_ij and v_j - v_i are formed in double and only then rounded to R. Dim: 2 (plane
// strain) or 3 (docs/numerics.md §11); the 2D instantiation is the 2D code before the template, bit for bit.
template <class R, int Dim>
struct PairI {
  VecT<double, Dim> x, v;  // position [m], velocity [m/s]
  R rho, inv_rho, c, wp;
  SymT<R, Dim> sig, r;  // S - p I and the artificial stress tensor R
  bool tool;
};

// sigma_j = S_j - p_j I and the artificial stress R_j of particle j, in R (2D: xx, yy, xy; 3D: all six).
template <class R, int Dim, class View>
[[gnu::always_inline]] inline SymT<R, Dim> load_sigma(const View& v, std::size_t j) {
  if constexpr (Dim == 2) {
    return {static_cast<R>(v.SEXX[j]), static_cast<R>(v.SEYY[j]), static_cast<R>(v.SXY[j])};
  } else {
    return {static_cast<R>(v.SEXX[j]), static_cast<R>(v.SEYY[j]), static_cast<R>(v.SEZZ[j]),
            static_cast<R>(v.SXY[j]),  static_cast<R>(v.SXZ[j]),  static_cast<R>(v.SYZ[j])};
  }
}
template <class R, int Dim, class View>
[[gnu::always_inline]] inline SymT<R, Dim> load_artificial_stress(const View& v, std::size_t j) {
  if constexpr (Dim == 2) {
    return {static_cast<R>(v.RXX[j]), static_cast<R>(v.RYY[j]), static_cast<R>(v.RXY[j])};
  } else {
    return {static_cast<R>(v.RXX[j]), static_cast<R>(v.RYY[j]), static_cast<R>(v.RZZ[j]),
            static_cast<R>(v.RXY[j]), static_cast<R>(v.RXZ[j]), static_cast<R>(v.RYZ[j])};
  }
}

template <class R, int Dim, class View>
inline PairI<R, Dim> load_pair_i(const View& v, std::size_t i) {
  if constexpr (Dim == 2) {
    return PairI<R, 2>{{v.X[i], v.Y[i]}, {v.VX[i], v.VY[i]}, static_cast<R>(v.RHO[i]),
                       static_cast<R>(1.0 / v.RHO[i]), static_cast<R>(v.C[i]), static_cast<R>(v.WP[i]),
                       load_sigma<R, 2>(v, i), load_artificial_stress<R, 2>(v, i), v.B[i] == kTool};
  } else {
    return PairI<R, 3>{{v.X[i], v.Y[i], v.Z[i]}, {v.VX[i], v.VY[i], v.VZ[i]}, static_cast<R>(v.RHO[i]),
                       static_cast<R>(1.0 / v.RHO[i]), static_cast<R>(v.C[i]), static_cast<R>(v.WP[i]),
                       load_sigma<R, 3>(v, i), load_artificial_stress<R, 3>(v, i), v.B[i] == kTool};
  }
}

// r_ij = x_i - x_j and v_j - v_i: each component's difference in double, then rounded to R. 3D periodic in
// z: dz is the minimum image dz - Lz rint(dz / Lz), in double (with Lz = 0 and 1 / Lz = 0 when not
// periodic, that is dz - 0 = dz); every pair of the list lies within Lz / 3 (NeighbourGrid), so this is the
// image the list found.
template <class R, class View>
[[gnu::always_inline]] inline Vec2T<R> position_difference(const View& v, const Vec2T<double>& xi, std::size_t j) {
  return {static_cast<R>(xi.x - v.X[j]), static_cast<R>(xi.y - v.Y[j])};
}
template <class R, class View>
[[gnu::always_inline]] inline Vec3T<R> position_difference(const View& v, const Vec3T<double>& xi, std::size_t j) {
  const double dz = xi.z - v.Z[j];
  return {static_cast<R>(xi.x - v.X[j]), static_cast<R>(xi.y - v.Y[j]),
          static_cast<R>(dz - v.lz * std::rint(dz * v.inv_lz))};
}
template <class R, class View>
[[gnu::always_inline]] inline Vec2T<R> velocity_difference(const View& v, const Vec2T<double>& vi, std::size_t j) {
  return {static_cast<R>(v.VX[j] - vi.x), static_cast<R>(v.VY[j] - vi.y)};
}
template <class R, class View>
[[gnu::always_inline]] inline Vec3T<R> velocity_difference(const View& v, const Vec3T<double>& vi, std::size_t j) {
  return {static_cast<R>(v.VX[j] - vi.x), static_cast<R>(v.VY[j] - vi.y), static_cast<R>(v.VZ[j] - vi.z)};
}
// s a, component by component.
template <class R>
[[gnu::always_inline]] inline Vec2T<R> scaled(R s, const Vec2T<R>& a) { return {s * a.x, s * a.y}; }
template <class R>
[[gnu::always_inline]] inline Vec3T<R> scaled(R s, const Vec3T<R>& a) { return {s * a.x, s * a.y, s * a.z}; }
// -a, component by component.
template <class R>
[[gnu::always_inline]] inline Vec2T<R> negated(const Vec2T<R>& a) { return {-a.x, -a.y}; }
template <class R>
[[gnu::always_inline]] inline Vec3T<R> negated(const Vec3T<R>& a) { return {-a.x, -a.y, -a.z}; }

// What both loops need of the pair (i, j): geometry, kernel gradient, relative velocity and the momentum
// term A_ij grad_i W_ij (paper Eq. (14) + AV + artificial stress), computed in one place, in R.
template <class R, int Dim>
struct PairCore {
  VecT<R, Dim> d;   // r_ij = x_i - x_j [m]
  R mk;             // 1 inside the support and not coincident, else 0
  VecT<R, Dim> g;   // grad_i W_ij [1/m^3 in 2D, 1/m^4 in 3D]
  VecT<R, Dim> dv;  // v_j - v_i [m/s]
  R w;              // W_ij [1/m^2 in 2D, 1/m^3 in 3D]
  R F, r2;          // W'(r)/r (masked) and r^2 [m^2] (conduction)
  R mj, volj, rhoj;
  VecT<R, Dim> f;  // A_ij grad_i W_ij
};

// The view's constants in the pair terms' scalar type R (PairConsts).
template <class R, class View>
[[gnu::always_inline]] inline PairConsts<R> pair_consts(const View& v) {
  if constexpr (std::is_same_v<R, double>) {
    return {v.h, v.supp2, v.tiny2, v.av, v.tool_av, v.alpha, v.beta, v.eta2h2, v.as, v.as_n, v.inv_wdx};
  } else {  // member by member: a copy of the whole struct inside the lane loop stops GCC 12 vectorising it
    const PairConsts<float>& k = v.kf;
    return {k.h, k.supp2, k.tiny2, k.av, k.tool_av, k.alpha, k.beta, k.eta2h2, k.as, k.as_n, k.inv_wdx};
  }
}

// Always inlined (as the other per-pair functions below): an out-of-line call in a simd loop runs it lane
// by lane (GCC 12 stopped inlining it into the cluster loop's many instantiations).
// MaskToolPairs: i is a tool particle and the caller's candidates include tool particles (the cluster
// lanes), whose pairs with i get mask 0 (the lists leave tool-tool pairs out).
// R = double: the reference evaluation; R = float (--precision mixed): r_ij and v_j - v_i are differences
// of the double positions and velocities rounded to float, every other input is rounded to float as read,
// and the kernel, the pair tensor and the pair force are float (docs/numerics.md §10). For double every
// static_cast<R> is the identity, so the double instantiation is the code before the template.
// Dim = 3: the same terms on 3-vectors and the six-component tensors (dot: fma(x, x, fma(y, y, z z))).
template <class R, int Dim, class K, bool AsN4, bool MaskToolPairs = false, class View>
[[gnu::always_inline]] inline PairCore<R, Dim> pair_core(const K& kern, const View& v, const PairI<R, Dim>& pi,
                                                         std::size_t j) {
  static_assert(std::is_same_v<typename K::Scalar, R>, "the kernel is evaluated in the pair terms' scalar type");
  // the view's constants in R, read unconditionally (a load under the tool-pair condition below is a
  // masked load of an invariant that GCC 12 cannot vectorise)
  const PairConsts<R> c = pair_consts<R>(v);
  const R supp2 = c.supp2, tiny2 = c.tiny2, tool_av = c.tool_av;
  PairCore<R, Dim> q;
  q.d = position_difference<R>(v, pi.x, j);
  const R r2 = dot(q.d, q.d);  // 2D: fmadd(dx, dx, dy dy)
  // inside the support and not coincident (coincident particles have no defined direction)
  q.mk = (r2 < supp2 && r2 > tiny2) ? R(1) : R(0);
  if constexpr (MaskToolPairs) q.mk *= R(1) - static_cast<R>(v.TL[j]);  // i is a tool particle (TL: 1 or 0, so exact)
  const R r = std::sqrt(r2 > tiny2 ? r2 : tiny2);
  const R dw = pair::kernel_gradient_factor(kern, r, q.mk);
  q.F = dw;
  q.r2 = r2;
  q.g = scaled(dw, q.d);
  q.mj = static_cast<R>(v.M[j]);
  q.rhoj = static_cast<R>(v.RHO[j]);
  q.volj = static_cast<R>(v.VOL[j]);
  q.dv = velocity_difference<R>(v, pi.v, j);
  q.w = kern.W(r);
  const R inv_rr = pair::inverse_density_product(q.volj, pi.inv_rho, q.mj);
  const R f_as =
      pair::artificial_stress_weight<AsN4>(q.w * c.inv_wdx, c.as_n) * c.as;
  const R vr = -dot(q.dv, q.d);  // v_ij . r_ij
  const R avij = (pi.tool || v.TL[j] != 0.0) ? tool_av : R(1);  // --sph-tool-viscosity
  const R visc = c.av * avij *
                 pair::artificial_viscosity(vr, r2, c.h, c.eta2h2, c.alpha, c.beta, R(0.5) * (pi.c + static_cast<R>(v.C[j])),
                                            R(0.5) * (pi.rho + q.rhoj));
  const SymT<R, Dim> sig_j = load_sigma<R, Dim>(v, j);
  const SymT<R, Dim> r_j = load_artificial_stress<R, Dim>(v, j);
  const SymT<R, Dim> a = pair::momentum_pair_tensor(pi.sig, sig_j, inv_rr, f_as, pi.r, r_j, visc);
  q.f = pair::pair_force(a, q.g);
  return q;
}

// Where each sum of one particle over its pairs sits in PairSums (and in the cluster loop's lane sums):
// the velocity gradient L (paper Eq. (16)) and the correction matrix N (docs/numerics.md §2.1) row by row
// (L_ab at kL + Dim a + b), the acceleration, de/dt, the XSPH sum, the mass-form drho/dt, the neighbour
// count and the heat flow [W/m] (2D, conduction). 2D: 16 sums, 3D: 28.
template <int Dim>
struct SumIndex {
  static constexpr int kL = 0, kN = Dim * Dim, kA = 2 * Dim * Dim, kDe = kA + Dim, kXs = kDe + 1,
                       kDrho = kXs + Dim, kCnt = kDrho + 1, kQd = kCnt + 1, kCount = kQd + 1;
};
template <int Dim>
struct PairSums {
  double s[SumIndex<Dim>::kCount];
  double& operator[](int q) { return s[q]; }
  double operator[](int q) const { return s[q]; }
};

// The general tensor whose entries start at p, row by row (SumIndex's L and N).
inline Tensor2T<double> tensor_at(const double* p, std::integral_constant<int, 2>) { return {p[0], p[1], p[2], p[3]}; }
inline Tensor3T<double> tensor_at(const double* p, std::integral_constant<int, 3>) {
  return {p[0], p[1], p[2], p[3], p[4], p[5], p[6], p[7], p[8]};
}

// Heat flow from j into i [W/m in 2D, W in 3D] (sph/thermal.hpp): the pair conductivity by the bodies of i and j. Always
// double: with R = float it is formed from the float kernel factor, r^2 and V_j.
template <class R, int Dim, class View>
[[gnu::always_inline]] inline double pair_heat(const View& v, const PairI<R, Dim>& pi, double vol_i, double T_i,
                                               std::size_t j, const PairCore<R, Dim>& q) {
  const bool tool_j = v.TL[j] != 0.0;
  const double kij = pi.tool != tool_j ? v.k_mix : (pi.tool ? v.k2_tool : v.k2_wp);
  return pair::conduction_heat_flow(vol_i, static_cast<double>(q.volj), kij, T_i, v.T[j], static_cast<double>(q.F),
                                    static_cast<double>(q.r2), v.eta2);
}

// add(base + Dim a + b, u_a, g_b) for every entry of u (x) g: the terms of a sum u (x) grad_i W_ij.
template <class R, class Add>
[[gnu::always_inline]] inline void add_outer(Add& add, int base, const Vec2T<R>& u, const Vec2T<R>& g) {
  add(base + 0, u.x, g.x);
  add(base + 1, u.x, g.y);
  add(base + 2, u.y, g.x);
  add(base + 3, u.y, g.y);
}
template <class R, class Add>
[[gnu::always_inline]] inline void add_outer(Add& add, int base, const Vec3T<R>& u, const Vec3T<R>& g) {
  add(base + 0, u.x, g.x);
  add(base + 1, u.x, g.y);
  add(base + 2, u.x, g.z);
  add(base + 3, u.y, g.x);
  add(base + 4, u.y, g.y);
  add(base + 5, u.y, g.z);
  add(base + 6, u.z, g.x);
  add(base + 7, u.z, g.y);
  add(base + 8, u.z, g.z);
}
// add(base + c, s, u_c) for every component of u: the terms of a vector sum s u.
template <class R, class Add>
[[gnu::always_inline]] inline void add_scaled(Add& add, int base, R s, const Vec2T<R>& u) {
  add(base + 0, s, u.x);
  add(base + 1, s, u.y);
}
template <class R, class Add>
[[gnu::always_inline]] inline void add_scaled(Add& add, int base, R s, const Vec3T<R>& u) {
  add(base + 0, s, u.x);
  add(base + 1, s, u.y);
  add(base + 2, s, u.z);
}

// What pair (i, j) adds to the sums of i in a gather (the full list and the cluster lanes): each
// PairSums member's term a b, with the sign it is summed with, handed to add(q, a, b), which adds it
// to the double sum with pair::accumulate (double: one fused multiply-add, s_q + a b rounded once; float:
// the float product added in double; q a compile-time constant once inlined).
template <class R, int Dim, class K, bool AsN4, bool Corr, bool Heat, bool MaskToolPairs, class View, class Add>
[[gnu::always_inline]] inline void add_pair_terms(const K& kern, const View& v, const PairI<R, Dim>& pi, double voli,
                                                  double Ti, std::size_t j, Add&& add) {
  using S = SumIndex<Dim>;
  const PairCore<R, Dim> q = pair_core<R, Dim, K, AsN4, MaskToolPairs>(kern, v, pi, j);
  // velocity gradient, paper Eq. (16): V_j (v_j - v_i) (x) grad_i W_ij (as pair::weighted_outer)
  add_outer(add, S::kL, scaled(q.volj, q.dv), q.g);
  // N_i = sum_j V_j (x_j - x_i) (x) grad_i W_ij, docs/numerics.md §2.1
  if constexpr (Corr) add_outer(add, S::kN, negated(scaled(q.volj, q.d)), q.g);
  // continuity in mass form, paper Eq. (10): -m_j times pair::continuity_mass_term's factor; used if mass form
  add(S::kDrho, -q.mj, pair::relative_velocity_divergence(q.dv, q.g));
  add_scaled(add, S::kA, q.mj, q.f);  // paper Eq. (14)
  const R wpj = static_cast<R>(v.WP[j]);
  add(S::kDe, pair::conjugate_energy_share(pi.wp, wpj) * q.mj, pair::pair_work(q.dv, q.f));
  // XSPH over workpiece neighbours of workpiece particles only, docs/numerics.md §3.3
  const R wk = pair::xsph_weight(q.mk * wpj * q.w * q.mj, pi.rho, q.rhoj);
  add_scaled(add, S::kXs, wk, q.dv);
  add(S::kCnt, q.mk, R(1));
  if constexpr (Heat) add(S::kQd, pair_heat(v, pi, voli, Ti, j, q), 1.0);  // conduction, Cleary & Monaghan (1999)
}

// The deviatoric stress of particle i (2D: S_xz = S_yz = 0, the out-of-plane S_zz does not enter the rate).
template <int Dim, class View>
inline Deviator<Dim> deviator_of(const View& v, std::size_t i) {
  if constexpr (Dim == 2) return {v.SXX[i], v.SYY[i], v.SXY[i], 0.0};
  else return {v.SXX[i], v.SYY[i], v.SZZ[i], v.SXY[i], v.SXZ[i], v.SYZ[i]};
}

// The per-particle rates from the pair sums: corrected L, Jaumann stress rate (docs/numerics.md §2.5;
// jaumann_rate<3> on all six components in 3D), continuity, acceleration, energy rate, the XSPH correction
// and (Heat) the heat flow. Tool particles carry no deviatoric stress.
template <bool Corr, bool Heat, int Dim, class View>
inline void finish_particle(const View& v, std::size_t i, const PairSums<Dim>& s) {
  using S = SumIndex<Dim>;
  using Tensor = TensorT<double, Dim>;
  constexpr std::integral_constant<int, Dim> dim{};
  const bool tool_i = v.B[i] == kTool;
  Tensor l = tensor_at(s.s + S::kL, dim);
  if (Corr && !tool_i) {  // L N^-1 where N is well conditioned, L where the support is cut or holds the tool
    const double wt = v.TSH != nullptr ? pair::tool_share_weight(v.TSH[i], v.gc_share_off) : 1.0;  // (§3.4)
    l = pair::guarded_corrected_gradient<Tensor>(l, tensor_at(s.s + S::kN, dim), v.gc_lo, v.gc_hi, wt);
  }
  const Deviator<Dim> sr = jaumann_rate<Dim>(v.G, l, deviator_of<Dim>(v, i));
  v.DSXX[i] = tool_i ? 0.0 : sr.xx;
  v.DSYY[i] = tool_i ? 0.0 : sr.yy;
  v.DSXY[i] = tool_i ? 0.0 : sr.xy;
  v.DSZZ[i] = tool_i ? 0.0 : sr.zz;
  if constexpr (Dim == 3) {
    v.DSXZ[i] = tool_i ? 0.0 : sr.xz;
    v.DSYZ[i] = tool_i ? 0.0 : sr.yz;
  }
  v.NNB[i] = static_cast<int>(s[S::kCnt]);
  // continuity: volume form -rho_i tr(L_i) (docs/numerics.md §2.2, default) or mass form (paper Eq. (10))
  v.DRHO[i] = v.mass_form ? s[S::kDrho] : -v.RHO[i] * trace(l);
  v.AX[i] = s[S::kA];
  v.AY[i] = s[S::kA + 1];
  if constexpr (Dim == 3) v.AZ[i] = s[S::kA + 2];
  v.DE[i] = s[S::kDe];
  const double wpi = v.WP[i];
  v.XSX[i] = v.xe * wpi * s[S::kXs];  // XSPH velocity correction, docs/numerics.md §3.3
  v.XSY[i] = v.xe * wpi * s[S::kXs + 1];
  if constexpr (Dim == 3) v.XSZ[i] = v.xe * wpi * s[S::kXs + 2];
  if constexpr (Heat) v.QDOT[i] = s[S::kQd];
}
}  // namespace

namespace {
// Runs gather(i) for every particle, each thread over its range of the step (equal list work: the rows
// differ between the bulk, the free surface and the rigid particles, so equal particle counts would leave
// one thread waiting). Each particle is gathered by one thread, so any split gives the same sums.
template <class Gather>
void for_each_particle_in_ranges(ThreadRanges& r, std::size_t n, Gather&& gather) {
#pragma omp parallel
  {
    const double t0 = omp_get_wtime();
    const std::pair<long, long> range = thread_range(r, n);
    const long i0 = range.first, i1 = range.second;
    for (long i = i0; i < i1; ++i) gather(static_cast<std::size_t>(i));
    r.add_busy(static_cast<std::size_t>(omp_get_thread_num()), omp_get_wtime() - t0);
  }
}
}  // namespace

// The fused gather loop over the Verlet list: every particle i sums over its neighbours j and
// writes only its own rates, so the result does not depend on the thread count. The inner loop is
// branch-free (list entries beyond 2h, and coincident particles, get a zero mask) so that it
// vectorises; each list keeps its build order, so the sums are reproducible run to run. 2D reduces 16
// named sums (the simd reduction whose vector partial sums the 2D results' bits are), 3D the 28 of
// SumIndex<3> as one array.
template <class R, class K, bool AsN4, bool Corr, bool Heat, int Dim>
void Solver::pair_loop(const K& kern) {
  if (nlist_.size() != p_.size()) throw std::logic_error("Solver::pair_loop: neighbour list out of date");
  const PairView v = pair_view();
  const NeighbourList& nl = nlist_;
  for_each_particle_in_ranges(ranges_, p_.size(), [&](std::size_t i) {
    const PairI<R, Dim> pi = load_pair_i<R, Dim>(v, i);
    const double voli = v.VOL[i], Ti = Heat ? v.T[i] : 0.0;
    const std::uint32_t* __restrict nb = nl.list(i);
    const int nc = static_cast<int>(nl.count(i));
    if constexpr (Dim == 2) {
      double lxx = 0, lxy = 0, lyx = 0, lyy = 0;
      double nxx = 0, nxy = 0, nyx = 0, nyy = 0;
      double ax = 0, ay = 0, de = 0, xsx = 0, xsy = 0, drho_mass = 0, cnt = 0, qd = 0;
#pragma omp simd reduction(+ : lxx, lxy, lyx, lyy, nxx, nxy, nyx, nyy, ax, ay, de, xsx, xsy, drho_mass, cnt, qd)
      for (int k = 0; k < nc; ++k) {
        add_pair_terms<R, 2, K, AsN4, Corr, Heat, false>(kern, v, pi, voli, Ti, nb[k], [&](int q, auto a, auto b) {
          double* const sums[SumIndex<2>::kCount] = {&lxx, &lxy, &lyx, &lyy, &nxx, &nxy, &nyx, &nyy,
                                                     &ax,  &ay,  &de,  &xsx, &xsy, &drho_mass, &cnt, &qd};
          *sums[q] = pair::accumulate(*sums[q], a, b);
        });
      }
      finish_particle<Corr, Heat, 2>(v, i, PairSums<2>{{lxx, lxy, lyx, lyy, nxx, nxy, nyx, nyy, ax, ay, de, xsx, xsy,
                                                        drho_mass, cnt, qd}});
    } else {
      constexpr int kCount = SumIndex<Dim>::kCount;
      PairSums<Dim> s{};
      double* const acc = s.s;
#pragma omp simd reduction(+ : acc[:kCount])
      for (int k = 0; k < nc; ++k) {
        add_pair_terms<R, Dim, K, AsN4, Corr, Heat, false>(kern, v, pi, voli, Ti, nb[k], [&](int q, auto a, auto b) {
          acc[q] = pair::accumulate(acc[q], a, b);
        });
      }
      finish_particle<Corr, Heat, Dim>(v, i, s);
    }
  });
}

namespace {
constexpr std::size_t kLanes = NeighbourList::kClusterLanes;

// One cluster's lanes j0, ..., j0 + m - 1 of particle i's gather: lane l adds pair (i, j0 + l) to its own
// running sums acc[.][l]. m = kLanes (a full cluster: a constant trip count, one vector per quantity) or,
// for the last and shorter cluster, Tail = true and m = nlanes.
template <class R, int Dim, class K, bool AsN4, bool Corr, bool Heat, bool MaskTool, bool Tail, class View>
[[gnu::always_inline]] inline void cluster_lanes(const K& kern, const View& v, const PairI<R, Dim>& pi, double voli,
                                                 double Ti, std::size_t j0, std::size_t nlanes,
                                                 double (&acc)[SumIndex<Dim>::kCount][kLanes]) {
  const std::size_t m = Tail ? nlanes : kLanes;
#pragma omp simd
  for (std::size_t l = 0; l < m; ++l) {
    add_pair_terms<R, Dim, K, AsN4, Corr, Heat, MaskTool>(kern, v, pi, voli, Ti, j0 + l, [&](int q, auto a, auto b) {
      acc[q][l] = pair::accumulate(acc[q][l], a, b);
    });
  }
}

// The numbers per cluster box (Solver::cluster_boxes): x_min, x_max, y_min, y_max (, z_min, z_max in 3D).
template <int Dim>
constexpr std::size_t kBoxSize = 2 * Dim;

// Whether a cluster's bounding box (kBoxSize numbers; Solver::cluster_boxes) lies outside i's
// support 2h, i.e. every lane of it: the box's squared distance from i, formed as pair_core forms a lane's
// r^2, is at most any lane's r^2 (each box offset is at most the lane's |x_i - x_j|, and the rounding is
// monotonic), so a lane inside the support never has its cluster skipped. A skipped cluster's lanes would
// all have mask 0 and add exact zeros to every sum, so the skip changes no bit of the result. The list's
// radius is 2h + skin: the box test skips ~14 % of a row's clusters in the orthogonal scene (a lane-exact test
// would skip ~21 % but costs more than it saves, docs/performance.md, session 10).
[[gnu::always_inline]] inline bool cluster_outside_support(const double* box, const Vec2T<double>& x, double supp2) {
  const double ex = std::max(0.0, std::max(box[0] - x.x, x.x - box[1]));
  const double ey = std::max(0.0, std::max(box[2] - x.y, x.y - box[3]));
  return !(pair::fmadd(ex, ex, ey * ey) < supp2);
}
// 3D: box_z = 0 leaves z out (periodic z: a box in raw z says nothing of the images; x and y alone give a
// smaller distance, so the test stays on the safe side).
[[gnu::always_inline]] inline bool cluster_outside_support(const double* box, const Vec3T<double>& x, double supp2,
                                                           double box_z) {
  const Vec3T<double> e{std::max(0.0, std::max(box[0] - x.x, x.x - box[1])),
                        std::max(0.0, std::max(box[2] - x.y, x.y - box[3])),
                        box_z * std::max(0.0, std::max(box[4] - x.z, x.z - box[5]))};
  return !(dot(e, e) < supp2);
}
[[gnu::always_inline]] inline bool cluster_outside_support(const double* box, const Vec2T<double>& x, double supp2,
                                                           double) {
  return cluster_outside_support(box, x, supp2);
}

// Particle i's row of clusters (MaskTool: i is a tool particle, so tool lanes are masked). The row is
// taken in chunks of up to kLiveChunk clusters; a chunk's clusters not outside the support
// (cluster_outside_support) are first listed in `live` (branch-free), then evaluated in row order, so a
// skip costs no mispredicted branch among the lane loops. Returns the number of clusters skipped.
constexpr std::uint32_t kLiveChunk = 64;
template <class R, int Dim, class K, bool AsN4, bool Corr, bool Heat, bool MaskTool, class View>
inline std::uint32_t cluster_row(const K& kern, const View& v, const PairI<R, Dim>& pi, double voli, double Ti,
                                 const std::uint32_t* __restrict row, std::uint32_t nc, std::size_t n,
                                 double (&acc)[SumIndex<Dim>::kCount][kLanes]) {
  std::uint32_t live[kLiveChunk];
  std::uint32_t evaluated = 0;
  for (std::uint32_t k0 = 0; k0 < nc; k0 += kLiveChunk) {
    const std::uint32_t k1 = std::min(nc, k0 + kLiveChunk);
    std::uint32_t m = 0;
    for (std::uint32_t k = k0; k < k1; ++k) {
      live[m] = row[k];
      m += (v.CBOX != nullptr &&
            cluster_outside_support(v.CBOX + kBoxSize<Dim> * std::size_t{row[k]}, pi.x, v.supp2, v.box_z)) ? 0u : 1u;
    }
    evaluated += m;
    for (std::uint32_t k = 0; k < m; ++k) {
      const std::size_t j0 = static_cast<std::size_t>(live[k]) * kLanes;
      if (j0 + kLanes <= n) {
        cluster_lanes<R, Dim, K, AsN4, Corr, Heat, MaskTool, false>(kern, v, pi, voli, Ti, j0, kLanes, acc);
      } else {
        cluster_lanes<R, Dim, K, AsN4, Corr, Heat, MaskTool, true>(kern, v, pi, voli, Ti, j0, n - j0, acc);
      }
    }
  }
  return nc - evaluated;
}
}  // namespace

// The gather over clusters (PairList::Cluster): particle i visits every lane of each cluster of its row
// (NeighbourList::build_clusters: kClusterLanes consecutive particles), so the neighbour values are
// contiguous vector loads instead of the list's indexed ones; lanes outside the support, i itself and
// tool-tool lanes get mask 0 (exact zeros). Each lane keeps its own running sums over the row, and the
// lanes are added in lane order at the end: every sum is formed in one order, whatever the thread count
// (i is gathered by one thread). The last cluster may be shorter than kClusterLanes.
template <class R, class K, bool AsN4, bool Corr, bool Heat, int Dim>
void Solver::pair_loop_cluster(const K& kern) {
  if (nlist_.size() != p_.size()) throw std::logic_error("Solver::pair_loop: neighbour list out of date");
  const PairView v = pair_view();
  const NeighbourList& nl = nlist_;
  const std::size_t n = p_.size();
  constexpr int kSums = SumIndex<Dim>::kCount;
  for_each_particle_in_ranges(ranges_, n, [&](std::size_t i) {  // work: clusters (+ 1 per particle)
    const PairI<R, Dim> pi = load_pair_i<R, Dim>(v, i);
    const double voli = v.VOL[i], Ti = Heat ? v.T[i] : 0.0;
    alignas(64) double acc[kSums][kLanes] = {};
    const std::uint32_t skipped =
        pi.tool ? cluster_row<R, Dim, K, AsN4, Corr, Heat, true>(kern, v, pi, voli, Ti, nl.list(i), nl.count(i), n, acc)
                : cluster_row<R, Dim, K, AsN4, Corr, Heat, false>(kern, v, pi, voli, Ti, nl.list(i), nl.count(i), n, acc);
    if (v.CSKIP != nullptr) v.CSKIP[i] = skipped;
    PairSums<Dim> sum;
    for (int q = 0; q < kSums; ++q) {
      double a = acc[q][0];
      for (std::size_t l = 1; l < kLanes; ++l) a += acc[q][l];
      sum[q] = a;
    }
    finish_particle<Corr, Heat, Dim>(v, i, sum);
  });
}

double Solver::cluster_skip_fraction() const {
  if (cluster_skips_.empty() || nlist_.size() != p_.size() || nlist_.total() == 0) return 0.0;
  std::size_t skipped = 0;
  for (const std::uint32_t k : cluster_skips_) skipped += k;
  return static_cast<double>(skipped) / static_cast<double>(nlist_.total());
}

// Each pair once (issue 18): the half list holds j > i only; the pair term is evaluated once and
// applied to both particles (Newton's third law: +m_j f to i, -m_i f to j; the symmetric terms with
// V_i, m_i for j). Deterministic for any thread count: the particles are cut into pair_blocks_.count()
// fixed blocks of equal work (a function of the list, not of the thread count); a block's pairs run in
// index order on one thread, scattering into its own range directly and into a slot per list entry
// where j lies beyond the block; the merge adds each particle's incoming slots in slot order. So every
// sum is formed in one order whatever the number of threads. The inner loop is branch-free and
// vectorises (the scatter targets of one particle are distinct).
template <class R, class K, bool AsN4, bool Corr, bool Heat>
void Solver::pair_loop_half(const K& kern) {
  if (nlist_.size() != p_.size()) throw std::logic_error("Solver::pair_loop: neighbour list out of date");
  const PairView v = pair_view();
  const NeighbourList& nl = nlist_;
  const PairBlocks& pb = pair_blocks_;
  const std::size_t n = p_.size();
  const std::uint32_t* __restrict DEST = pb.dest();
  const std::size_t st = pb.stride();
  double* __restrict A = pair_acc_.data();
  double* __restrict ALXX = A + 0 * st;
  double* __restrict ALXY = A + 1 * st;
  double* __restrict ALYX = A + 2 * st;
  double* __restrict ALYY = A + 3 * st;
  double* __restrict AAX = A + 4 * st;
  double* __restrict AAY = A + 5 * st;
  double* __restrict ADE = A + 6 * st;
  double* __restrict AXS = A + 7 * st;
  double* __restrict AYS = A + 8 * st;
  double* __restrict ADR = A + 9 * st;
  double* __restrict ACN = A + 10 * st;
  double* __restrict ANXX = A + (Corr ? 11 : 0) * st;
  double* __restrict ANXY = A + (Corr ? 12 : 0) * st;
  double* __restrict ANYX = A + (Corr ? 13 : 0) * st;
  double* __restrict ANYY = A + (Corr ? 14 : 0) * st;
  const std::size_t nq0 = Corr ? 15 : 11, nq = nq0 + (Heat ? 1 : 0);
  double* __restrict AQD = A + (Heat ? nq0 : 0) * st;
  const long nblk = static_cast<long>(pb.count());

#pragma omp parallel
  {
    // 1. pairs, block by block (static: contiguous blocks of equal work per thread)
#pragma omp for schedule(static)
    for (long b = 0; b < nblk; ++b) {
      const std::size_t i0 = pb.begin(static_cast<std::size_t>(b)), i1 = pb.begin(static_cast<std::size_t>(b) + 1);
      for (std::size_t q = 0; q < nq; ++q) std::fill(A + q * st + i0, A + q * st + i1, 0.0);
      for (std::size_t i = i0; i < i1; ++i) {
        const PairI<R, 2> pi = load_pair_i<R, 2>(v, i);
        const double voli = v.VOL[i], Ti = Heat ? v.T[i] : 0.0;
        const R mi = static_cast<R>(v.M[i]), voli_r = static_cast<R>(voli);  // (for double: v.M[i], voli)
        double lxx = 0, lxy = 0, lyx = 0, lyy = 0;
        double nxx = 0, nxy = 0, nyx = 0, nyy = 0;
        double ax = 0, ay = 0, de = 0, xsx = 0, xsy = 0, drho_mass = 0, cnt = 0, qd = 0;
        const std::uint32_t* __restrict nb = nl.list(i);
        const std::uint32_t* __restrict ds = DEST + (nb - nl.list(0));
        const int nc = static_cast<int>(nl.count(i));
#pragma omp simd reduction(+ : lxx, lxy, lyx, lyy, nxx, nxy, nyx, nyy, ax, ay, de, xsx, xsy, drho_mass, cnt, qd)
        for (int k = 0; k < nc; ++k) {
          const std::uint32_t j = nb[k], d = ds[k];
          const PairCore<R, 2> q = pair_core<R, 2, K, AsN4>(kern, v, pi, j);
          // velocity gradient, paper Eq. (16): the same product with V_i for j
          // ((v_i - v_j) (x) grad_j W_ji = (v_j - v_i) (x) grad_i W_ij)
          const pair::Tensor2T<R> li = pair::weighted_outer(q.volj, q.dv.x, q.dv.y, q.g.x, q.g.y);
          const pair::Tensor2T<R> lj = pair::weighted_outer(voli_r, q.dv.x, q.dv.y, q.g.x, q.g.y);
          lxx += li.xx;
          lxy += li.xy;
          lyx += li.yx;
          lyy += li.yy;
          ALXX[d] += lj.xx;
          ALXY[d] += lj.xy;
          ALYX[d] += lj.yx;
          ALYY[d] += lj.yy;
          if constexpr (Corr) {  // N_i = sum_j V_j (x_j - x_i) (x) grad_i W_ij, docs/numerics.md §2.1 (same for j)
            const pair::Tensor2T<R> ci = pair::weighted_outer(q.volj, q.d.x, q.d.y, q.g.x, q.g.y);
            const pair::Tensor2T<R> cj = pair::weighted_outer(voli_r, q.d.x, q.d.y, q.g.x, q.g.y);
            nxx -= ci.xx;
            nxy -= ci.xy;
            nyx -= ci.yx;
            nyy -= ci.yy;
            ANXX[d] -= cj.xx;
            ANXY[d] -= cj.xy;
            ANYX[d] -= cj.yx;
            ANYY[d] -= cj.yy;
          }
          // continuity, paper Eq. (10) (used if mass form), with m_i for j
          drho_mass -= pair::continuity_mass_term(q.mj, q.dv.x, q.dv.y, q.g.x, q.g.y);
          ADR[d] -= pair::continuity_mass_term(mi, q.dv.x, q.dv.y, q.g.x, q.g.y);
          ax += q.mj * q.f.x;  // a_i += m_j A_ij grad_i W_ij; a_j += m_i A_ij grad_j W_ji = -m_i f
          ay += q.mj * q.f.y;
          AAX[d] -= mi * q.f.x;
          AAY[d] -= mi * q.f.y;
          // conjugate energy: (v_i - v_j).(A grad_j W_ji) = (v_j - v_i).(A grad_i W_ij), so both sides share it
          const R wpj = static_cast<R>(v.WP[j]);
          const R pw = pair::pair_work(q.dv.x, q.dv.y, q.f);
          de += pair::conjugate_energy_share(pi.wp, wpj) * q.mj * pw;
          ADE[d] += pair::conjugate_energy_share(wpj, pi.wp) * mi * pw;
          // XSPH over workpiece neighbours of workpiece particles only, docs/numerics.md §3.3 (mass per side)
          const R wk = pair::xsph_weight(q.mk * q.w, pi.rho, q.rhoj);
          xsx += wpj * q.mj * wk * q.dv.x;
          xsy += wpj * q.mj * wk * q.dv.y;
          AXS[d] -= pi.wp * mi * wk * q.dv.x;
          AYS[d] -= pi.wp * mi * wk * q.dv.y;
          cnt += q.mk;
          ACN[d] += q.mk;
          if constexpr (Heat) {  // conduction, Cleary & Monaghan (1999): Q_ji = -Q_ij
            const double qij = pair_heat(v, pi, voli, Ti, j, q);
            qd += qij;
            AQD[d] -= qij;
          }
        }
        ALXX[i] += lxx;
        ALXY[i] += lxy;
        ALYX[i] += lyx;
        ALYY[i] += lyy;
        if constexpr (Corr) {
          ANXX[i] += nxx;
          ANXY[i] += nxy;
          ANYX[i] += nyx;
          ANYY[i] += nyy;
        }
        AAX[i] += ax;
        AAY[i] += ay;
        ADE[i] += de;
        AXS[i] += xsx;
        AYS[i] += xsy;
        ADR[i] += drho_mass;
        ACN[i] += cnt;
        if constexpr (Heat) AQD[i] += qd;
      }
    }
    // 2. merge (each particle adds its incoming slots in slot order, and clears them) and the
    // per-particle rates; any split gives the same sums (particle i is finished by one thread)
    const std::uint32_t* __restrict IOFF = pb.in_offset();
    const std::uint32_t* __restrict ISLOT = pb.in_slot();
#pragma omp for schedule(static)
    for (long ii = 0; ii < static_cast<long>(n); ++ii) {
      const std::size_t i = static_cast<std::size_t>(ii);
      using S = SumIndex<2>;
      PairSums<2> s{{ALXX[i], ALXY[i], ALYX[i], ALYY[i], 0, 0, 0, 0, AAX[i], AAY[i], ADE[i], AXS[i], AYS[i], ADR[i],
                     ACN[i], Heat ? AQD[i] : 0.0}};
      if constexpr (Corr) {
        s[S::kN + 0] = ANXX[i];
        s[S::kN + 1] = ANXY[i];
        s[S::kN + 2] = ANYX[i];
        s[S::kN + 3] = ANYY[i];
      }
      for (std::uint32_t q = IOFF[i]; q < IOFF[i + 1]; ++q) {
        const std::size_t t = n + ISLOT[q];
        s[S::kL + 0] += ALXX[t]; s[S::kL + 1] += ALXY[t]; s[S::kL + 2] += ALYX[t]; s[S::kL + 3] += ALYY[t];
        if constexpr (Corr) {
          s[S::kN + 0] += ANXX[t]; s[S::kN + 1] += ANXY[t]; s[S::kN + 2] += ANYX[t]; s[S::kN + 3] += ANYY[t];
          ANXX[t] = ANXY[t] = ANYX[t] = ANYY[t] = 0.0;
        }
        s[S::kA] += AAX[t]; s[S::kA + 1] += AAY[t]; s[S::kDe] += ADE[t]; s[S::kXs] += AXS[t];
        s[S::kXs + 1] += AYS[t]; s[S::kDrho] += ADR[t];
        s[S::kCnt] += ACN[t];
        if constexpr (Heat) {
          s[S::kQd] += AQD[t];
          AQD[t] = 0.0;
        }
        ALXX[t] = ALXY[t] = ALYX[t] = ALYY[t] = AAX[t] = AAY[t] = ADE[t] = AXS[t] = AYS[t] = ADR[t] = ACN[t] = 0.0;
      }
      finish_particle<Corr, Heat, 2>(v, i, s);
    }
  }
}

namespace {
// The dimension of a kernel type (CubicSplineT<R, Dim>, WendlandC2T<R, Dim>).
template <class K>
constexpr int kernel_dim = 2;
template <class R, int D>
constexpr int kernel_dim<CubicSplineT<R, D>> = D;
template <class R, int D>
constexpr int kernel_dim<WendlandC2T<R, D>> = D;
}  // namespace

void Solver::dispatch_pair_loop() {
  const bool n4 = cfg_.as_n == 4.0, corr = cfg_.gradient_correction;
  // the loop of the configured list, instantiated for the kernel (its scalar type and dimension) and the
  // compile-time switches
  auto loop = [&]<class Kern, bool N4, bool Corr, bool Heat>(const Kern& kern) {
    using R = typename Kern::Scalar;  // the pair terms' scalar type (--precision)
    constexpr int Dim = kernel_dim<Kern>;
    switch (cfg_.pair_list) {
      case PairList::Cluster: return pair_loop_cluster<R, Kern, N4, Corr, Heat, Dim>(kern);
      case PairList::Half:
        if constexpr (Dim == 2) return pair_loop_half<R, Kern, N4, Corr, Heat>(kern);
        else throw std::logic_error("Solver: the half pair list is 2D only (initialize() refuses it in 3D)");
      case PairList::Full: return pair_loop<R, Kern, N4, Corr, Heat, Dim>(kern);
    }
  };
  // the kernel in the pair terms' scalar type: double, or float for --precision mixed (docs/numerics.md §10)
  const bool mixed = cfg_.precision == Precision::Mixed;
  if (three_d_) {
    auto run3h = [&]<bool Heat, class Kern>(const Kern& kern) {
      if (n4 && !corr) loop.template operator()<Kern, true, false, Heat>(kern);
      else if (n4 && corr) loop.template operator()<Kern, true, true, Heat>(kern);
      else if (!n4 && !corr) loop.template operator()<Kern, false, false, Heat>(kern);
      else loop.template operator()<Kern, false, true, Heat>(kern);
    };
    auto run3 = [&](const auto& kern) {
      if (conduct_) run3h.template operator()<true>(kern);
      else run3h.template operator()<false>(kern);
    };
    if (cfg_.kernel == KernelType::CubicSpline) {
      if (mixed) run3(CubicSplineT<float, 3>(h_));
      else run3(CubicSplineT<double, 3>(h_));
    } else {
      if (mixed) run3(WendlandC2T<float, 3>(h_));
      else run3(WendlandC2T<double, 3>(h_));
    }
    return;
  }
  auto run_heat = [&]<bool Heat, class Kern>(const Kern& kern) {
    if (n4 && !corr) loop.template operator()<Kern, true, false, Heat>(kern);
    else if (n4 && corr) loop.template operator()<Kern, true, true, Heat>(kern);
    else if (!n4 && !corr) loop.template operator()<Kern, false, false, Heat>(kern);
    else loop.template operator()<Kern, false, true, Heat>(kern);
  };
  auto run = [&](const auto& kern) {
    if (conduct_) run_heat.template operator()<true>(kern);
    else run_heat.template operator()<false>(kern);
  };
  if (cfg_.kernel == KernelType::CubicSpline) {
    if (mixed) run(CubicSplineT<float>(h_));
    else run(CubicSpline(h_));
  } else {
    if (mixed) run(WendlandC2T<float>(h_));
    else run(WendlandC2(h_));
  }
}

}  // namespace cc::sph
