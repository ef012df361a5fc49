// The time integration of a step (docs/numerics.md §4.2): the predictor, the per-particle preparation
// (EOS, artificial stress, the Verlet list's moved-particle check), the corrector with the radial return and
// the budget sums, and the cluster boxes of the pair loop's skip test.
#include "sph/solver.hpp"
#include "sph/solver_internal.hpp"
#include "sph/pair_terms.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstdint>

#include <omp.h>

namespace cc::sph {

using namespace solver_internal;

bool Solver::prepare_pass(long i0, long i1) {
  return p_.has_damage() ? prepare_pass_impl<true>(i0, i1) : prepare_pass_impl<false>(i0, i1);
}

// Damage is a template switch, not a runtime flag inside the loop: with `dmg && D[i] >= 1.0` GCC
// if-converts the load of D into an AVX-512 masked load, and a masked load whose whole mask is off but
// whose address lies on an unmapped page (D = nullptr without damage) takes a slow fault-suppression
// path on AMD Zen: the pass ran 3 x slower (docs/performance.md, session 9).
template <bool Dmg>
bool Solver::prepare_pass_impl(long i0, long i1) {
  // moved-particle check against the positions of the last list build (no build yet: nothing to check,
  // the list is rebuilt anyway); a NaN coordinate counts as moved
  const bool check = list_positions_saved();
  const double lim = 0.5 * cfg_.neighbour_skin * h_;
  const double lim2 = check ? lim * lim : std::numeric_limits<double>::infinity();
  const double* __restrict X = p_.x.data();
  const double* __restrict Y = p_.y.data();
  const double* __restrict XB = check ? xb_.data() : p_.x.data();
  const double* __restrict YB = check ? yb_.data() : p_.y.data();
  const double K = mat_.K(), rho0 = mat_.rho0;
  const double as = cfg_.artificial_stress ? 1.0 : 0.0;
  const double eps = cfg_.as_eps;
  const std::uint8_t* __restrict B = p_.body.data();
  const double* __restrict RHO = p_.rho.data();
  const double* __restrict M = p_.m.data();
  const double* __restrict D = Dmg ? p_.damage.data() : nullptr;
  double* __restrict P = p_.p.data();
  double* __restrict SXX = p_.sxx.data();
  double* __restrict SYY = p_.syy.data();
  double* __restrict SXY = p_.sxy.data();
  double* __restrict SZZ = p_.szz.data();
  double* __restrict C = c_.data();
  double* __restrict RXX = rxx_.data();
  double* __restrict RYY = ryy_.data();
  double* __restrict RXY = rxy_.data();
  double* __restrict VOL = vol_.data();
  double* __restrict SEXX = sexx_.data();
  double* __restrict SEYY = seyy_.data();
  int moved = 0;
#pragma omp simd reduction(| : moved)
  for (long i = i0; i < i1; ++i) {
    const double ddx = X[i] - XB[i], ddy = Y[i] - YB[i];
    moved |= !(ddx * ddx + ddy * ddy <= lim2) ? 1 : 0;
    const double rho = RHO[i];
    const bool tool = B[i] == kTool;
    // Tool particle state, rule A1 (docs/numerics.md §5.2): no tension (no adhesion), no deviatoric stress.
    // Failed workpiece material (JC damage D >= 1) is treated the same way.
    const bool no_dev = tool || (Dmg && D[i] >= 1.0);
    const double pl = pressure_linear(K, rho0, rho);  // linear EOS, docs/numerics.md §2.4
    const double pr = no_dev ? std::max(0.0, pl) : pl;
    const double sxx = no_dev ? 0.0 : SXX[i], syy = no_dev ? 0.0 : SYY[i], sxy = no_dev ? 0.0 : SXY[i];
    SXX[i] = sxx;
    SYY[i] = syy;
    SXY[i] = sxy;
    SZZ[i] = no_dev ? 0.0 : SZZ[i];
    P[i] = pr;
    C[i] = std::sqrt(K / rho);
    VOL[i] = M[i] / rho;
    SEXX[i] = sxx - pr;
    SEYY[i] = syy - pr;
    double rxx, ryy, rxy;
    pair::artificial_stress_tensor(eps, rho, sxx - pr, syy - pr, sxy, rxx, ryy, rxy);
    const double on = tool ? 0.0 : as;
    RXX[i] = on * rxx;
    RYY[i] = on * ryy;
    RXY[i] = on * rxy;
  }
  return moved != 0;
}

void Solver::corrector() {
  if (conduct_) conduct_full_step();  // T^{n+1} = T^n + dt qdot^{n+1/2} / (m c), before the plastic heat
  if (three_d_) {
    corrector_3d();
    return;
  }
  const double G = mat_.G();
  if (cfg_.material == MaterialModel::ElasticPerfectlyPlastic && heat_) {
    // EPP with a thermal mode: the same return, and its plastic work heats the particle (sph/thermal.hpp)
    const double sy = mat_.sigma_y, chi = cfg_.heat.chi, c = cfg_.heat.c_wp;
    double* __restrict EPS = p_.eps_p.data();
    double* __restrict T = p_.T.data();
    double* __restrict DQ = dq_plastic_.data();
    const double* __restrict RHO = p_.rho.data();
    const double* __restrict IMC = inv_mc_.data();
    corrector_impl([=](std::size_t i, bool active, double& sxx, double& syy, double& sxy, double& szz) {
      (void)active;
      const double d = radial_return_perfect(G, sy, sxx, syy, sxy, szz);
      EPS[i] += d;
      const double dT = plastic_heating(chi, sy, d, RHO[i], c);
      T[i] += dT;
      DQ[i] = dT / IMC[i];
    });
    return;
  }
  if (cfg_.material == MaterialModel::ElasticPerfectlyPlastic) {
    // von Mises radial return, elastic - perfectly plastic (docs/numerics.md §2.6)
    const double sy = mat_.sigma_y;
    double* __restrict EPS = p_.eps_p.data();
    corrector_impl([=](std::size_t i, bool active, double& sxx, double& syy, double& sxy, double& szz) {
      // a tool particle carries no deviator (S = 0 is elastic): the return leaves it unchanged
      (void)active;
      EPS[i] += radial_return_perfect(G, sy, sxx, syy, sxy, szz);
    });
    return;
  }
  // Johnson-Cook: safeguarded Newton return (T of the start of the step), adiabatic heating
  // (docs/numerics.md §2.7), optional JC damage with the triaxiality -p/sigma_eq of the returned state,
  // p from the EOS at rho^{n+1}.
  const bool dmg = p_.has_damage();
  corrector_impl([&](std::size_t i, bool active, double& sxx, double& syy, double& sxy, double& szz) {
    Deviator<2> S{sxx, syy, sxy, szz};
    jc_return<2>(i, active, dmg, S);
    sxx = S.xx;
    syy = S.yy;
    sxy = S.xy;
    szz = S.zz;
  });
}

// The Johnson-Cook update of particle i on its trial deviator S (2D: xx, yy, xy, zz; 3D: all six), the same
// rules in both dimensions: the safeguarded Newton return at the start-of-step T (sph/material_jc.hpp), the
// plastic strain and rate, adiabatic heating, and with damage (dmg) the JC damage increment at the
// triaxiality -p/sigma_eq of the returned state (p from the EOS at rho^{n+1}); failed material (D >= 1)
// carries no deviator and no longer flows. active: not a tool particle (no constitutive update).
template <int Dim>
void Solver::jc_return(std::size_t i, bool active, bool dmg, Deviator<Dim>& S) {
  dq_plastic_[i] = 0.0;
  if (!active) return;
  if (dmg && p_.damage[i] >= 1.0) {  // failed: no deviatoric stress, no further plastic flow
    S = Deviator<Dim>{};
    p_.epsdot_p[i] = 0.0;
    return;
  }
  // At T >= T_melt the JC flow stress is 0 (T* = 1): the return removes the whole deviator, the material
  // carries pressure only and does no plastic work, so it stops heating itself (no latent heat is modelled;
  // docs/numerics.md §2.8). Conduction may still heat or cool it.
  const JohnsonCookParams& jc = cfg_.jc;
  const double T = p_.T[i];
  const JcReturn r = radial_return_jc<Dim>(jc, mat_.G(), dt_, p_.eps_p[i], T, S);
  p_.epsdot_p[i] = r.d_eps * (1.0 / dt_);
  if (r.d_eps <= 0.0) return;
  p_.eps_p[i] += r.d_eps;
  const double dT = adiabatic_temperature_rise(jc, r.sigma_y, r.d_eps, p_.rho[i]);
  p_.T[i] = T + dT;
  dq_plastic_[i] = dT / inv_mc_[i];
  if (dmg) {
    const double pr = pressure_linear(mat_.K(), mat_.rho0, p_.rho[i]);
    p_.damage[i] += jc_damage_increment(cfg_.jc_damage, jc, r.d_eps, p_.epsdot_p[i], pr, r.sigma_y, T);
    if (p_.damage[i] >= 1.0) S = Deviator<Dim>{};
  }
}

// y^{n+1} = y^n + dt f^{n+1/2}, then the material's return on the trial deviator. One fused pass over
// __restrict arrays with selects instead of branches, so that it vectorises (the EPP return is
// branch-free too; the JC return is called per particle).
template <class Return>
void Solver::corrector_impl(const Return& plastic_return) {
  const long n = static_cast<long>(p_.size());
  const double dt = dt_, half = 0.5 * dt_;
  const std::uint8_t* __restrict B = p_.body.data();
  double* __restrict X = p_.x.data();
  double* __restrict Y = p_.y.data();
  double* __restrict VX = p_.vx.data();
  double* __restrict VY = p_.vy.data();
  double* __restrict RHO = p_.rho.data();
  double* __restrict SXX = p_.sxx.data();
  double* __restrict SYY = p_.syy.data();
  double* __restrict SXY = p_.sxy.data();
  double* __restrict SZZ = p_.szz.data();
  double* __restrict E = p_.e.data();
  const double* __restrict X0 = x0_.data();
  const double* __restrict Y0 = y0_.data();
  const double* __restrict VX0 = vx0_.data();
  const double* __restrict VY0 = vy0_.data();
  const double* __restrict RHO0 = rho0_.data();
  const double* __restrict SXX0 = sxx0_.data();
  const double* __restrict SYY0 = syy0_.data();
  const double* __restrict SXY0 = sxy0_.data();
  const double* __restrict SZZ0 = szz0_.data();
  const double* __restrict E0 = e0_.data();
  const double* __restrict DRHO = p_.drho.data();
  const double* __restrict DSXX = dsxx_.data();
  const double* __restrict DSYY = dsyy_.data();
  const double* __restrict DSXY = dsxy_.data();
  const double* __restrict DSZZ = dszz_.data();
  const double* __restrict AX = p_.ax.data();
  const double* __restrict AY = p_.ay.data();
  const double* __restrict DE = p_.de.data();
  const double* __restrict XSX = dxdt_.data();
  const double* __restrict XSY = dydt_.data();
  const long nb = (n + kBudgetBlock - 1) / kBudgetBlock;
  budget_blocks_.resize(static_cast<std::size_t>(kBudgetValues * nb));
  size_budget_chunks(nb);  // the corrector marks the chunks its threads sum
  // blocks of kBudgetBlock particles: the corrector over a block, then the block's budget sums while
  // its velocities and energies are still in cache (fused since issue 18: one pass less per step)
#pragma omp parallel
  {
  const double t0 = omp_get_wtime();
  const std::pair<long, long> range = thread_range(ranges_, p_.size());
  const long i0 = range.first, i1 = range.second;
  // the blocks that start in this thread's range (all of its particles: the cuts are block multiples)
  for (long k = (i0 + kBudgetBlock - 1) / kBudgetBlock; k < (i1 + kBudgetBlock - 1) / kBudgetBlock; ++k) {
  const long end = std::min(n, (k + 1) * kBudgetBlock);
#pragma omp simd
  for (long ii = k * kBudgetBlock; ii < end; ++ii) {
    const std::size_t i = static_cast<std::size_t>(ii);
    const std::uint8_t b = B[i];
    const bool tool = b == kTool, wp = b == kWp;  // tool: moved by the tool, no constitutive update
    RHO[i] = RHO0[i] + dt * DRHO[i];
    double sxx = tool ? SXX[i] : SXX0[i] + dt * DSXX[i];
    double syy = tool ? SYY[i] : SYY0[i] + dt * DSYY[i];
    double sxy = tool ? SXY[i] : SXY0[i] + dt * DSXY[i];
    double szz = tool ? SZZ[i] : SZZ0[i] + dt * DSZZ[i];
    // workpiece: kick with the mid-step acceleration, then the second half drift with the new
    // velocity; fixed: back to y^n at rest; tool: left as the tool placed it
    const double vx = wp ? VX0[i] + dt * AX[i] : (tool ? VX[i] : 0.0);
    const double vy = wp ? VY0[i] + dt * AY[i] : (tool ? VY[i] : 0.0);
    X[i] = wp ? X[i] + half * (vx + XSX[i]) : (tool ? X[i] : X0[i]);
    Y[i] = wp ? Y[i] + half * (vy + XSY[i]) : (tool ? Y[i] : Y0[i]);
    VX[i] = vx;
    VY[i] = vy;
    E[i] = wp ? E0[i] + dt * DE[i] : E[i];
    plastic_return(i, !tool, sxx, syy, sxy, szz);  // radial return of the configured material (corrector())
    SXX[i] = sxx;
    SYY[i] = syy;
    SXY[i] = sxy;
    SZZ[i] = szz;
  }
  budget_block_sum(k, n);
  }
  // the chunks of blocks wholly in this thread's blocks [kb0, kb1), summed while in its cache
  const long kb0 = (i0 + kBudgetBlock - 1) / kBudgetBlock, kb1 = (i1 + kBudgetBlock - 1) / kBudgetBlock;
  for (long c = (kb0 + kBudgetChunk - 1) / kBudgetChunk; c * kBudgetChunk < kb1 && std::min(nb, (c + 1) * kBudgetChunk) <= kb1;
       ++c) {
    budget_chunk_sum(c);
    budget_chunk_ready_[static_cast<std::size_t>(c)] = 1;
  }
  ranges_.add_busy(static_cast<std::size_t>(omp_get_thread_num()), omp_get_wtime() - t0);
  }
  add_budget_blocks(true);
}

// One parallel region for the predictor and the EOS/artificial-stress pass (with the list check): each
// thread takes its range of the step (thread_range: the pair loop's, a multiple of kBudgetBlock long) and runs both passes
// over it, so particle i is predicted and then prepared by the same thread and no barrier is needed
// between the passes; the region's end is the only synchronisation. The tools are moved before
// (predictor_pass leaves tool positions alone). Per-particle work only, so any split gives the same bits.
bool Solver::predict_and_prepare() {
  int moved = 0;
#pragma omp parallel reduction(| : moved)
  {
    const double t0 = omp_get_wtime();
    const std::pair<long, long> range = thread_range(ranges_, p_.size());
    const long i0 = range.first, i1 = range.second;
    predictor_pass(i0, i1);
    if (three_d_) {
      predictor_pass_z(i0, i1);
      moved |= prepare_pass_3d(i0, i1) ? 1 : 0;
    } else {
      moved |= prepare_pass(i0, i1) ? 1 : 0;
    }
    if (!cluster_box_.empty()) cluster_boxes(i0, i1);
    ranges_.add_busy(static_cast<std::size_t>(omp_get_thread_num()), omp_get_wtime() - t0);
  }
  return moved != 0;
}

// Each cluster's bounding box (NeighbourList::build_clusters' clusters: kClusterLanes consecutive
// particles; the last may be shorter), for the pair loop's skip test (cluster_outside_support):
// x_min, x_max, y_min, y_max, and in 3D z_min, z_max.
void Solver::cluster_boxes(long i0, long i1) {
  const long lanes = static_cast<long>(NeighbourList::kClusterLanes), n = static_cast<long>(p_.size());
  assert(i0 % lanes == 0 && (i1 % lanes == 0 || i1 == n));
  const double* __restrict X = p_.x.data();
  const double* __restrict Y = p_.y.data();
  for (long c = i0 / lanes; c * lanes < i1; ++c) {
    const long j0 = c * lanes, j1 = std::min(j0 + lanes, n);
    double x0 = X[j0], x1 = X[j0], y0 = Y[j0], y1 = Y[j0];
    for (long j = j0 + 1; j < j1; ++j) {
      x0 = std::min(x0, X[j]);
      x1 = std::max(x1, X[j]);
      y0 = std::min(y0, Y[j]);
      y1 = std::max(y1, Y[j]);
    }
    double* box = cluster_box_.data() + (three_d_ ? 6 : 4) * c;
    box[0] = x0;
    box[1] = x1;
    box[2] = y0;
    box[3] = y1;
    if (three_d_) {
      const double* __restrict Z = p_.z.data();
      double z0 = Z[j0], z1 = Z[j0];
      for (long j = j0 + 1; j < j1; ++j) {
        z0 = std::min(z0, Z[j]);
        z1 = std::max(z1, Z[j]);
      }
      box[4] = z0;
      box[5] = z1;
    }
  }
}

// Saves y^n and predicts y^{n+1/2} = y^n + dt/2 f^{n-1/2}: one vectorised pass, selects by body.
void Solver::predictor_pass(long i0, long i1) {
  const double half = 0.5 * dt_;
  const std::uint8_t* __restrict B = p_.body.data();
  double* __restrict X = p_.x.data();
  double* __restrict Y = p_.y.data();
  double* __restrict VX = p_.vx.data();
  double* __restrict VY = p_.vy.data();
  double* __restrict RHO = p_.rho.data();
  double* __restrict SXX = p_.sxx.data();
  double* __restrict SYY = p_.syy.data();
  double* __restrict SXY = p_.sxy.data();
  double* __restrict SZZ = p_.szz.data();
  double* __restrict E = p_.e.data();
  double* __restrict X0 = x0_.data();
  double* __restrict Y0 = y0_.data();
  double* __restrict VX0 = vx0_.data();
  double* __restrict VY0 = vy0_.data();
  double* __restrict RHO0 = rho0_.data();
  double* __restrict SXX0 = sxx0_.data();
  double* __restrict SYY0 = syy0_.data();
  double* __restrict SXY0 = sxy0_.data();
  double* __restrict SZZ0 = szz0_.data();
  double* __restrict E0 = e0_.data();
  const double* __restrict DRHO = p_.drho.data();
  const double* __restrict DSXX = dsxx_.data();
  const double* __restrict DSYY = dsyy_.data();
  const double* __restrict DSXY = dsxy_.data();
  const double* __restrict DSZZ = dszz_.data();
  const double* __restrict AX = p_.ax.data();
  const double* __restrict AY = p_.ay.data();
  const double* __restrict DE = p_.de.data();
  const double* __restrict XSX = dxdt_.data();
  const double* __restrict XSY = dydt_.data();
#pragma omp simd
  for (long ii = i0; ii < i1; ++ii) {
    const std::size_t i = static_cast<std::size_t>(ii);
    const std::uint8_t b = B[i];
    const bool tool = b == kTool, wp = b == kWp;
    const double x = X[i], y = Y[i], vx = VX[i], vy = VY[i], rho = RHO[i], e = E[i];
    const double sxx = SXX[i], syy = SYY[i], sxy = SXY[i], szz = SZZ[i];
    X0[i] = x;
    Y0[i] = y;
    VX0[i] = vx;
    VY0[i] = vy;
    RHO0[i] = rho;
    SXX0[i] = sxx;
    SYY0[i] = syy;
    SXY0[i] = sxy;
    SZZ0[i] = szz;
    E0[i] = e;
    RHO[i] = rho + half * DRHO[i];
    SXX[i] = tool ? sxx : sxx + half * DSXX[i];
    SYY[i] = tool ? syy : syy + half * DSYY[i];
    SXY[i] = tool ? sxy : sxy + half * DSXY[i];
    SZZ[i] = tool ? szz : szz + half * DSZZ[i];
    // workpiece: first half drift with the current velocity, then half kick (drift-kick-drift)
    X[i] = wp ? x + half * (vx + XSX[i]) : x;
    Y[i] = wp ? y + half * (vy + XSY[i]) : y;
    VX[i] = wp ? vx + half * AX[i] : vx;
    VY[i] = wp ? vy + half * AY[i] : vy;
    E[i] = wp ? e + half * DE[i] : e;
  }
}

// 3D (issue 33): the z parts of the predictor (predictor_pass does x, y, the in-plane stress, S_zz, rho and
// e): save z, v_z, S_xz, S_yz at t^n and predict them half a step, with the same rules by body.
void Solver::predictor_pass_z(long i0, long i1) {
  const double half = 0.5 * dt_;
  const std::uint8_t* __restrict B = p_.body.data();
  double* __restrict Z = p_.z.data();
  double* __restrict VZ = p_.vz.data();
  double* __restrict SXZ = p_.sxz.data();
  double* __restrict SYZ = p_.syz.data();
  double* __restrict Z0 = z0_.data();
  double* __restrict VZ0 = vz0_.data();
  double* __restrict SXZ0 = sxz0_.data();
  double* __restrict SYZ0 = syz0_.data();
  const double* __restrict DSXZ = dsxz_.data();
  const double* __restrict DSYZ = dsyz_.data();
  const double* __restrict AZ = p_.az.data();
  const double* __restrict XSZ = dzdt_.data();
#pragma omp simd
  for (long i = i0; i < i1; ++i) {
    const bool tool = B[i] == kTool, wp = B[i] == kWp;
    const double z = Z[i], vz = VZ[i], sxz = SXZ[i], syz = SYZ[i];
    Z0[i] = z;
    VZ0[i] = vz;
    SXZ0[i] = sxz;
    SYZ0[i] = syz;
    SXZ[i] = tool ? sxz : sxz + half * DSXZ[i];
    SYZ[i] = tool ? syz : syz + half * DSYZ[i];
    Z[i] = wp ? z + half * (vz + XSZ[i]) : z;
    VZ[i] = wp ? vz + half * AZ[i] : vz;
  }
}

// 3D: EOS, the stress sigma = S - p I with its zz and the 3D artificial stress tensor (sph/pair_terms.hpp)
// per particle, and the list's moved-particle check in 3D; the rules of prepare_pass_impl. The artificial
// stress is a second loop over the range, without branches, which vectorises (its Jacobi rotations were
// a quarter of a 3D step as a scalar loop: docs/performance.md, 3D).
bool Solver::prepare_pass_3d(long i0, long i1) {
  const bool check = list_positions_saved();
  const double lim = 0.5 * cfg_.neighbour_skin * h_;
  const double lim2 = check ? lim * lim : std::numeric_limits<double>::infinity();
  const double K = mat_.K(), rho0 = mat_.rho0;
  const bool dmg = p_.has_damage();
  int moved = 0;
  for (long i = i0; i < i1; ++i) {
    if (check) {
      const double ddx = p_.x[i] - xb_[i], ddy = p_.y[i] - yb_[i], ddz = p_.z[i] - zb_[i];
      moved |= !(ddx * ddx + ddy * ddy + ddz * ddz <= lim2) ? 1 : 0;
    }
    const double rho = p_.rho[i];
    // tool particles (rule A1, docs/numerics.md §5.2) and failed JC material (D >= 1): no tension, no deviator
    const bool no_dev = p_.body[i] == kTool || (dmg && p_.damage[i] >= 1.0);
    const double pl = pressure_linear(K, rho0, rho);  // linear EOS, docs/numerics.md §2.4
    const double pr = no_dev ? std::max(0.0, pl) : pl;
    if (no_dev) p_.sxx[i] = p_.syy[i] = p_.sxy[i] = p_.szz[i] = p_.sxz[i] = p_.syz[i] = 0.0;
    p_.p[i] = pr;
    c_[i] = std::sqrt(K / rho);
    vol_[i] = p_.m[i] / rho;
    sexx_[i] = p_.sxx[i] - pr;
    seyy_[i] = p_.syy[i] - pr;
    sezz_[i] = p_.szz[i] - pr;
  }
  artificial_stress_pass_3d(i0, i1);
  return moved != 0;
}

// 3D: the artificial stress tensor R of sigma (pair::artificial_stress_tensor), times 0 for tool particles
// and with --no-artificial-stress.
void Solver::artificial_stress_pass_3d(long i0, long i1) {
  const double eps = cfg_.as_eps, as = cfg_.artificial_stress ? 1.0 : 0.0;
  const double* __restrict RHO = p_.rho.data();
  const std::uint8_t* __restrict B = p_.body.data();
  const double* __restrict SXX = sexx_.data();
  const double* __restrict SYY = seyy_.data();
  const double* __restrict SZZ = sezz_.data();
  const double* __restrict SXY = p_.sxy.data();
  const double* __restrict SXZ = p_.sxz.data();
  const double* __restrict SYZ = p_.syz.data();
  double* __restrict RXX = rxx_.data();
  double* __restrict RYY = ryy_.data();
  double* __restrict RZZ = rzz_.data();
  double* __restrict RXY = rxy_.data();
  double* __restrict RXZ = rxz_.data();
  double* __restrict RYZ = ryz_.data();
#pragma omp simd
  for (long i = i0; i < i1; ++i) {
    const pair::Sym3 r =
        pair::artificial_stress_tensor(eps, RHO[i], pair::Sym3{SXX[i], SYY[i], SZZ[i], SXY[i], SXZ[i], SYZ[i]});
    const double on = B[i] == kTool ? 0.0 : as;
    RXX[i] = on * r.xx;
    RYY[i] = on * r.yy;
    RZZ[i] = on * r.zz;
    RXY[i] = on * r.xy;
    RXZ[i] = on * r.xz;
    RYZ[i] = on * r.yz;
  }
}

// 3D: y^{n+1} = y^n + dt f^{n+1/2} for every component, then the material's return on all six components of
// S (ret(i, active, S), active = not a tool particle), then the budget sums of each block (in block order:
// deterministic).
template <class Return>
void Solver::corrector_3d_impl(Return&& ret) {
  const long n = static_cast<long>(p_.size());
  const double dt = dt_, half = 0.5 * dt_;
  const long nb = (n + kBudgetBlock - 1) / kBudgetBlock;
  budget_blocks_.resize(static_cast<std::size_t>(kBudgetValues * nb));
  size_budget_chunks(nb);
#pragma omp parallel
  {
    const std::pair<long, long> range = thread_range(ranges_, p_.size());
    const long i0 = range.first, i1 = range.second;
    for (long k = (i0 + kBudgetBlock - 1) / kBudgetBlock; k < (i1 + kBudgetBlock - 1) / kBudgetBlock; ++k) {
      const long end = std::min(n, (k + 1) * kBudgetBlock);
      for (long i = k * kBudgetBlock; i < end; ++i) {
        const std::uint8_t b = p_.body[i];
        const bool tool = b == kTool, wp = b == kWp;
        p_.rho[i] = rho0_[i] + dt * p_.drho[i];
        Deviator<3> S{tool ? p_.sxx[i] : sxx0_[i] + dt * dsxx_[i], tool ? p_.syy[i] : syy0_[i] + dt * dsyy_[i],
                      tool ? p_.szz[i] : szz0_[i] + dt * dszz_[i], tool ? p_.sxy[i] : sxy0_[i] + dt * dsxy_[i],
                      tool ? p_.sxz[i] : sxz0_[i] + dt * dsxz_[i], tool ? p_.syz[i] : syz0_[i] + dt * dsyz_[i]};
        const double vx = wp ? vx0_[i] + dt * p_.ax[i] : (tool ? p_.vx[i] : 0.0);
        const double vy = wp ? vy0_[i] + dt * p_.ay[i] : (tool ? p_.vy[i] : 0.0);
        const double vz = wp ? vz0_[i] + dt * p_.az[i] : (tool ? p_.vz[i] : 0.0);
        p_.x[i] = wp ? p_.x[i] + half * (vx + dxdt_[i]) : (tool ? p_.x[i] : x0_[i]);
        p_.y[i] = wp ? p_.y[i] + half * (vy + dydt_[i]) : (tool ? p_.y[i] : y0_[i]);
        p_.z[i] = wp ? p_.z[i] + half * (vz + dzdt_[i]) : (tool ? p_.z[i] : z0_[i]);
        p_.vx[i] = vx;
        p_.vy[i] = vy;
        p_.vz[i] = vz;
        p_.e[i] = wp ? e0_[i] + dt * p_.de[i] : p_.e[i];
        ret(static_cast<std::size_t>(i), !tool, S);
        p_.sxx[i] = S.xx;
        p_.syy[i] = S.yy;
        p_.szz[i] = S.zz;
        p_.sxy[i] = S.xy;
        p_.sxz[i] = S.xz;
        p_.syz[i] = S.yz;
      }
      budget_block_sum(k, n);
    }
  }
  add_budget_blocks(true);
}

// 3D: the returns of corrector() on all six components (radial_return_perfect<3>, radial_return_jc<3>), with
// the same heating and damage rules (after the conduction step of corrector()).
void Solver::corrector_3d() {
  const double G = mat_.G(), sy = mat_.sigma_y;
  if (cfg_.material == MaterialModel::ElasticPerfectlyPlastic && !heat_) {
    corrector_3d_impl([&](std::size_t i, bool active, Deviator<3>& S) {
      if (active) p_.eps_p[i] += radial_return_perfect<3>(G, sy, S);  // von Mises, docs/numerics.md §2.6
    });
    return;
  }
  if (cfg_.material == MaterialModel::ElasticPerfectlyPlastic) {  // and adiabatic heating (sph/thermal.hpp)
    const double chi = cfg_.heat.chi, c = cfg_.heat.c_wp;
    corrector_3d_impl([&](std::size_t i, bool active, Deviator<3>& S) {
      dq_plastic_[i] = 0.0;
      if (!active) return;
      const double d = radial_return_perfect<3>(G, sy, S);
      p_.eps_p[i] += d;
      const double dT = plastic_heating(chi, sy, d, p_.rho[i], c);
      p_.T[i] += dT;
      dq_plastic_[i] = dT / inv_mc_[i];
    });
    return;
  }
  // Johnson-Cook (docs/numerics.md §2.7): jc_return on the 3D deviator
  const bool dmg = p_.has_damage();
  corrector_3d_impl([&](std::size_t i, bool active, Deviator<3>& S) { jc_return<3>(i, active, dmg, S); });
}

}  // namespace cc::sph
