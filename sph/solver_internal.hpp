#pragma once
// What the solver's translation units (sph/solver.cpp and sph/solver_*.cpp, one phase of the step each)
// share: the body codes as bytes, the budget blocks, the lists' body rules and each thread's particle range
// of a step. Private to sph/.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <utility>

#include <omp.h>

#include "sph/particles.hpp"
#include "sph/thread_ranges.hpp"

namespace cc::sph::solver_internal {

// per-particle work of the pair loop outside its neighbour loop, in list entries (loads, reductions,
// Jaumann rate, stores), for splitting the loop between threads; a rough figure, it only moves the split
constexpr std::uint32_t kPairLoopParticleCost = 8;
constexpr std::uint8_t kWp = static_cast<std::uint8_t>(Body::Workpiece);
constexpr std::uint8_t kFixed = static_cast<std::uint8_t>(Body::Fixed);
constexpr std::uint8_t kTool = static_cast<std::uint8_t>(Body::Tool);
constexpr std::size_t kRebalanceSteps = 20;  // steps between updates of the threads' shares (ThreadRanges)
constexpr long kBudgetBlock = 16;  // particles per block of the budget sums; the thread ranges are multiples of it
constexpr long kBudgetChunk = 16;  // budget blocks per chunk: blocks are added per chunk, then the chunks in order
constexpr long kBudgetValues = 6;    // per block: kinetic, internal, px, py, heat content, plastic heat

inline bool finite(double v) { return std::isfinite(v); }

// |x_i - x_j|^2 of a listed pair (the serial passes over the lists: tool share, tool conduction pairs): in
// 3D with dz's minimum image where z is periodic (lz > 0, the image the list found); 2D: dx^2 + dy^2.
inline double pair_distance2(const Particles& p, std::size_t i, std::size_t j, bool three_d, double lz) {
  const double dx = p.x[i] - p.x[j], dy = p.y[i] - p.y[j];
  double r2 = dx * dx + dy * dy;
  if (three_d) {
    double dz = p.z[i] - p.z[j];
    if (lz > 0.0) dz -= lz * std::rint(dz / lz);
    r2 += dz * dz;
  }
  return r2;
}
// The lists' body rules: tool particles are rigid, so tool-tool pairs are never listed; tool rows are the
// rows a wall-state rule reads.
struct ToolToolPair {
  const std::uint8_t* B;
  bool operator()(std::size_t i, std::size_t j) const { return B[i] == kTool && B[j] == kTool; }
};
struct IsTool {
  const std::uint8_t* B;
  bool operator()(std::size_t i) const { return B[i] == kTool; }
};

// This thread's particles [begin, end) of the step's ranges (Solver::refresh_ranges before the region);
// a team of another size than the ranges' (not expected: the team is omp_get_max_threads()) cuts evenly.
// Callers copy the pair into two variables: Clang 14 cannot capture a structured binding in an omp simd loop.
inline std::pair<long, long> thread_range(const ThreadRanges& r, std::size_t n) {
  const std::size_t parts = static_cast<std::size_t>(omp_get_num_threads());
  const std::size_t part = static_cast<std::size_t>(omp_get_thread_num());
  if (r.parts() == parts && r.size() == n) return {static_cast<long>(r.begin(part)), static_cast<long>(r.end(part))};
  // the even cut rounded down to whole budget blocks (so whole clusters too, see cluster_boxes)
  const auto cut = [&](std::size_t k) {
    return k == parts ? static_cast<long>(n) : static_cast<long>(n * k / parts) / kBudgetBlock * kBudgetBlock;
  };
  return {cut(part), cut(part + 1)};
}

}  // namespace cc::sph::solver_internal
