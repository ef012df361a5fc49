#pragma once
// Small set-up helpers shared by the SPH verification tests (tests/sph). Header-only.
#include <cmath>
#include <cstddef>
#include <random>
#include <vector>

#include "sph/neighbour_grid.hpp"
#include "sph/neighbour_list.hpp"
#include "sph/particles.hpp"
#include "sph/solver.hpp"

namespace cc::sph::testutil {

// An uneven list for the thread-split tests: 3 000 random particles of the unit square, the first 1 000
// in the sparse left half and the rest in the dense right half (fixed seed), listed within 0.06.
inline NeighbourList sparse_then_dense_list(std::vector<double>& x, std::vector<double>& y) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int i = 0; i < 3000; ++i) {
    const bool dense = i >= 1000;
    x.push_back(dense ? 0.5 + 0.5 * u(rng) : 0.5 * u(rng));
    y.push_back(u(rng));
  }
  NeighbourGrid g(0.0, 1.0, 0.0, 1.0, 0.06);
  g.build(x, y);
  NeighbourList nl;
  nl.build(g, x.data(), y.data(), x.size(), 0.06, [](std::size_t, std::size_t) { return false; });
  return nl;
}

// Adds an nx x ny lattice block of particles with spacing dx whose lower-left particle sits at
// (x0 + dx/2, y0 + dx/2), i.e. the block fills [x0, x0 + nx dx] x [y0, y0 + ny dx]. Returns the
// index of the first particle added.
inline std::size_t add_block(Particles& p, int nx, int ny, double dx, double x0, double y0,
                             double rho0, Body b) {
  const std::size_t first = p.size();
  const double m = rho0 * dx * dx;
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) p.add(x0 + (i + 0.5) * dx, y0 + (j + 0.5) * dx, m, rho0, b);
  return first;
}

// Reference positions of an nx x ny lattice of tool particles (same convention as add_block).
inline void tool_lattice(int nx, int ny, double dx, double x0, double y0, std::vector<double>& X,
                         std::vector<double>& Y) {
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      X.push_back(x0 + (i + 0.5) * dx);
      Y.push_back(y0 + (j + 0.5) * dx);
    }
}

// Sum of m v over the workpiece particles.
inline void workpiece_momentum(const Particles& p, double& px, double& py) {
  px = py = 0;
  for (std::size_t i = 0; i < p.size(); ++i)
    if (p.body_of(i) == Body::Workpiece) {
      px += p.m[i] * p.vx[i];
      py += p.m[i] * p.vy[i];
    }
}

// Aluminium of the paper (docs/numerics.md §0).
inline ElasticPlastic aluminium() { return ElasticPlastic{}; }

// A 10 x 10 aluminium block of spacing dx at rest, stress-free, filling [0, 10 dx]^2 inside a grid with a
// margin of 10 dx; initialize() already called.
struct RestingBlock {
  ElasticPlastic mat;
  Solver s;
  RestingBlock(SolverConfig cfg, double dx) : s(cfg, mat, dx, -10 * dx, 20 * dx, -10 * dx, 20 * dx) {
    add_block(s.particles(), 10, 10, dx, 0, 0, mat.rho0, Body::Workpiece);
    s.initialize();
  }
};

}  // namespace cc::sph::testutil
