// Heat (docs/numerics.md §2.7-2.8, sph/thermal.hpp): the fixed conduction pairs between rigid tool particles, the
// heat the tools exchange with their particles, and the conduction half and full steps of the temperature.
#include "sph/solver.hpp"
#include "sph/solver_internal.hpp"
#include "sph/pair_terms.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>

#include <omp.h>

namespace cc::sph {

using namespace solver_internal;

const char* to_string(ThermalMode m) {
  return m == ThermalMode::Conduction ? "conduction" : m == ThermalMode::Adiabatic ? "adiabatic" : "off";
}

// Tool particles are rigid (Body::Tool, moved by their tool): the pairs between them, and every factor of
// their conduction term but the temperatures, are fixed. Found once, at the initial positions, by the same
// cell-grid search as the Verlet list (tool-tool pairs j > i within 2h), in its deterministic order.
void Solver::build_tool_heat_pairs() {
  thi_.clear();
  thj_.clear();
  thg_.clear();
  if (!conduct_) return;
  const std::uint8_t* B = p_.body.data();
  NeighbourList pairs;
  const auto skip = [B](std::size_t i, std::size_t j) { return !(B[i] == kTool && B[j] == kTool && j > i); };
  if (three_d_) pairs.build(grid_, p_.x.data(), p_.y.data(), p_.z.data(), p_.size(), 2.0 * h_, skip);
  else pairs.build(grid_, p_.x.data(), p_.y.data(), p_.size(), 2.0 * h_, skip);
  const double eta2 = cfg_.heat.eta * cfg_.heat.eta * h_ * h_, k2 = 2.0 * cfg_.heat.k_tool, lz = grid_.period_z();
  const int dim = three_d_ ? 3 : 2;  // the kernel's normalisation
  for (std::size_t i = 0; i < p_.size(); ++i)
    for (std::uint32_t k = 0; k < pairs.count(i); ++k) {
      const std::uint32_t j = pairs.list(i)[k];
      const double r2 = pair_distance2(p_, i, j, three_d_, lz);
      if (r2 <= 1e-24 * 4.0 * h_ * h_) continue;  // coincident: no direction (as the pair loops' mask)
      const double r = std::sqrt(r2);
      const double F = kernel_dWdr(cfg_.kernel, h_, r, dim) / r;
      const double vi = p_.m[i] / mat_.rho0, vj = p_.m[j] / mat_.rho0;  // the tool's fixed volumes
      thi_.push_back(static_cast<std::uint32_t>(i));
      thj_.push_back(j);
      thg_.push_back(pair::conduction_heat_flow(vi, vj, k2, 1.0, 0.0, F, r2, eta2));  // Q_ij per kelvin
    }
}

// Conduction between the rigid tool's own particles (the pair loop's lists leave tool-tool pairs out):
// serial over the fixed pair list, so the sums are the same for any thread count.
void Solver::tool_heat_pairs() {
  double* __restrict Q = p_.qdot.data();
  const double* __restrict T = p_.T.data();
  for (std::size_t k = 0; k < thg_.size(); ++k) {
    const double q = thg_[k] * (T[thi_[k]] - T[thj_[k]]);
    Q[thi_[k]] += q;
    Q[thj_[k]] -= q;
  }
}

// Conduction integrates T like density and stress: T^{n+1/2} = T^n + dt/2 qdot^{n-1/2} / (m c) (keeping T^n),
// then T^{n+1} = T^n + dt qdot^{n+1/2} / (m c) in the corrector, before the step's plastic heat is added.
void Solver::conduct_half_step() {
  const long n = static_cast<long>(p_.size());
  const double half = 0.5 * dt_;
  double* __restrict T = p_.T.data();
  double* __restrict T0 = T0_.data();
  const double* __restrict Q = p_.qdot.data();
  const double* __restrict IMC = inv_mc_.data();
#pragma omp parallel
  {
    const std::pair<long, long> range = thread_range(ranges_, static_cast<std::size_t>(n));
    const long i0 = range.first, i1 = range.second;
#pragma omp simd
    for (long i = i0; i < i1; ++i) {
      T0[i] = T[i];
      T[i] = T[i] + half * Q[i] * IMC[i];
    }
  }
}

void Solver::conduct_full_step() {
  const long n = static_cast<long>(p_.size());
  const double dt = dt_;
  double* __restrict T = p_.T.data();
  const double* __restrict T0 = T0_.data();
  const double* __restrict Q = p_.qdot.data();
  const double* __restrict IMC = inv_mc_.data();
#pragma omp parallel
  {
    const std::pair<long, long> range = thread_range(ranges_, static_cast<std::size_t>(n));
    const long i0 = range.first, i1 = range.second;
#pragma omp simd
    for (long i = i0; i < i1; ++i) T[i] = T0[i] + dt * Q[i] * IMC[i];
  }
}

}  // namespace cc::sph
