#pragma once
// The benchmark problem shared by bench_solver.cpp and bench_material.cpp: an n x n aluminium block
// (with 3 fixed columns on its right) pushed at 20 m/s by an SPH wall of 3 columns on its left, the
// plastic zone established by 200 warm-up steps; and the process's peak memory.
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include "sph/rigid_motion.hpp"
#include "sph/solver.hpp"
#include "sph/sph_tool.hpp"

namespace cc::bench {

// Peak resident set size of this process so far [MiB] (VmHWM of /proc/self/status).
inline double vm_hwm_mib() {
  std::ifstream f("/proc/self/status");
  std::string line;
  while (std::getline(f, line))
    if (line.rfind("VmHWM:", 0) == 0) return std::stod(line.substr(6)) / 1024.0;
  return 0.0;
}

// Adds the pushing wall (3 columns of SPH tool particles left of x = 0 over the block height n dx, 20 m/s
// with a ramp of 20 h / c_p) to s, initialises s and runs the 200 warm-up steps. The block's particles
// must be in s already; m [kg/m] is their mass. Returns the wall (the solver does not own it).
inline std::unique_ptr<sph::SphTool> push_wall_and_warm_up(sph::Solver& s, int n, double dx, double m) {
  const sph::ElasticPlastic& mat = s.material();
  std::vector<double> X, Y;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < 3; ++i) {
      X.push_back(-(i + 0.5) * dx);
      Y.push_back((j + 0.5) * dx);
    }
  // 20 m/s wall with a short ramp: the first rows yield within ~100 steps (rho c v ~ 340 MPa + pile-up)
  auto wall = std::make_unique<sph::SphTool>(X, Y, sph::RigidMotion::translation(20.0, 0.0, 20 * s.h() / mat.c_p_wave()),
                                             m, mat.rho0, dx, s.h(), s.particles());
  s.add_tool(wall.get());
  s.initialize();
  for (int k = 0; k < 200; ++k) s.step();  // warm-up: plastic zone established
  return wall;
}

}  // namespace cc::bench
