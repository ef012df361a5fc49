// The energy, momentum and heat budgets of the workpiece (Solver::Budgets, docs/numerics.md §7): their
// block sums, in an order fixed by the particle order alone, and the errors derived from them.
#include "sph/solver.hpp"
#include "sph/solver_internal.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>

#include <omp.h>

namespace cc::sph {

using namespace solver_internal;

double Budgets::energy_error() const {
  const double e_tot = kinetic + internal + interface;
  const double scale = std::max({std::abs(energy0), std::abs(tool_work), std::abs(e_tot), 1e-300});
  return std::abs(e_tot - energy0 - tool_work) / scale;
}

double Budgets::heat_error() const {
  const double generated = heat_plastic + heat_from_tools;
  const double made = std::abs(heat_plastic) + std::abs(heat_from_tools);
  const double scale = made > 0 ? made : std::max(std::abs(heat_content0), 1e-300);  // nothing made: vs H0
  return std::abs(heat_content - heat_content0 - generated) / scale;
}

double Budgets::momentum_residual() const {
  const double rx = px - px0 - impulse_x, ry = py - py0 - impulse_y;
  const double scale = std::max({std::hypot(px, py), std::hypot(px0, py0),
                                 std::hypot(impulse_x, impulse_y), 1e-300});
  return std::hypot(rx, ry) / scale;
}

// Kinetic and internal energy and momentum of the workpiece. Summed in fixed blocks of
// kBudgetBlock particles, in parallel, and the block sums added in block order: the result depends
// on the particle order only, not on the thread count. step() computes the same block sums inside the
// corrector's pass (corrector_impl), in the same order, so both give the same bits.
void Solver::budget_block_sum(long k, long n) {
  const long end = std::min(n, (k + 1) * kBudgetBlock);
  const std::uint8_t* __restrict B = p_.body.data();
  const double* __restrict M = p_.m.data();
  const double* __restrict VX = p_.vx.data();
  const double* __restrict VY = p_.vy.data();
  const double* __restrict E = p_.e.data();
  double ke = 0, ie = 0, px = 0, py = 0;
  for (long i = k * kBudgetBlock; i < end; ++i) {
    const double w = B[i] == kWp ? M[i] : 0.0;
    ke += 0.5 * w * (VX[i] * VX[i] + VY[i] * VY[i]);
    ie += w * E[i];
    px += w * VX[i];
    py += w * VY[i];
  }
  if (three_d_) {  // 3D: the kinetic energy of v_z (a second loop: the 2D sums keep their bits)
    const double* __restrict VZ = p_.vz.data();
    for (long i = k * kBudgetBlock; i < end; ++i) ke += 0.5 * (B[i] == kWp ? M[i] : 0.0) * (VZ[i] * VZ[i]);
  }
  double hc = 0, hp = 0;  // heat content sum m c T and the step's plastic heat (thermal modes)
  if (heat_) {
    const double* __restrict T = p_.T.data();
    const double* __restrict IMC = inv_mc_.data();
    const double* __restrict DQ = dq_plastic_.data();
    for (long i = k * kBudgetBlock; i < end; ++i) {
      hc += T[i] / IMC[i];
      hp += DQ[i];
    }
  }
  double* S = budget_blocks_.data() + kBudgetValues * k;
  S[0] = ke;
  S[1] = ie;
  S[2] = px;
  S[3] = py;
  S[4] = hc;
  S[5] = hp;
}

// Sizes the chunk sums and their flags for nb budget blocks (all flags clear on a new size); returns the
// number of chunks.
long Solver::size_budget_chunks(long nb) {
  const long nc = (nb + kBudgetChunk - 1) / kBudgetChunk;
  if (static_cast<long>(budget_chunk_ready_.size()) != nc) {
    budget_chunk_ready_.assign(static_cast<std::size_t>(nc), 0);
    budget_chunks_.assign(static_cast<std::size_t>(kBudgetValues * nc), 0.0);
  }
  return nc;
}

// Chunk c's sums: its blocks' sums added in block order (blocks [c kBudgetChunk, (c + 1) kBudgetChunk)).
void Solver::budget_chunk_sum(long c) {
  const long nb = static_cast<long>(budget_blocks_.size() / kBudgetValues);
  const double* S = budget_blocks_.data();
  double v[kBudgetValues] = {};
  for (long k = c * kBudgetChunk; k < std::min(nb, (c + 1) * kBudgetChunk); ++k)
    for (long q = 0; q < kBudgetValues; ++q) v[q] += S[kBudgetValues * k + q];
  for (long q = 0; q < kBudgetValues; ++q) budget_chunks_[static_cast<std::size_t>(kBudgetValues * c + q)] = v[q];
}

// The workpiece sums: the chunks' sums in chunk order, each chunk the sum of its blocks in block order (a
// fixed tree over the particle order). A chunk wholly inside one thread's range was summed by that thread
// in the corrector (budget_chunk_ready_); the others are summed here.
void Solver::add_budget_blocks(bool step) {
  const long nb = static_cast<long>(budget_blocks_.size() / kBudgetValues);
  const long nc = size_budget_chunks(nb);
  double ke = 0, ie = 0, px = 0, py = 0, hc = 0, hp = 0;
  for (long c = 0; c < nc; ++c) {
    if (!budget_chunk_ready_[static_cast<std::size_t>(c)]) budget_chunk_sum(c);
    budget_chunk_ready_[static_cast<std::size_t>(c)] = 0;
    const double* b = budget_chunks_.data() + kBudgetValues * c;
    ke += b[0];
    ie += b[1];
    px += b[2];
    py += b[3];
    hc += b[4];
    hp += b[5];
  }
  budgets_.kinetic = ke;
  budgets_.internal = ie;
  budgets_.px = px;
  budgets_.py = py;
  budgets_.heat_content = hc;
  if (step) budgets_.heat_plastic += hp;  // the step's plastic heat (corrector_impl only)
}

void Solver::update_budgets() {
  const long n = static_cast<long>(p_.size());
  const long nb = (n + kBudgetBlock - 1) / kBudgetBlock;
  budget_blocks_.resize(static_cast<std::size_t>(kBudgetValues * nb));
#pragma omp parallel for schedule(static)
  for (long k = 0; k < nb; ++k) budget_block_sum(k, n);
  add_budget_blocks(false);
}

}  // namespace cc::sph
