// Cost of the workpiece material model per Solver::step(): the same compressed aluminium block as
// bench_solver.cpp (n x n particles pushed at 20 m/s by an SPH wall against 3 fixed columns, plastic
// zone established by 200 warm-up steps), run with
//   Arg 1 = 0: elastic - perfectly plastic (paper, 440 MPa; no T / epsdot_p / damage arrays)
//           1: Johnson-Cook + adiabatic heating (A2024-T351 defaults, validation/data/materials.csv)
//           2: Johnson-Cook + heating + JC damage
//           3: Johnson-Cook + --thermal conduction (issue 17: its cost over 1 is the conduction's)
// Arg 0: particles per side; Arg 2: OpenMP threads. The EPP row is directly comparable with
// BM_SolverStep/<n>/<threads> of bench_solver (same block, same steps).
#include <benchmark/benchmark.h>
#include <omp.h>

#include <vector>

#include "compressed_block.hpp"

using namespace cc::sph;

namespace {

void BM_MaterialStep(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const int model = static_cast<int>(state.range(1));
  omp_set_num_threads(static_cast<int>(state.range(2)));
  const ElasticPlastic mat;
  SolverConfig cfg;
  cfg.health_every = 10;
  if (model >= 1) cfg.material = MaterialModel::JohnsonCook;
  if (model == 2) cfg.damage = DamageModel::JohnsonCook;
  if (model == 3) cfg.thermal = ThermalMode::Conduction;
  const double dx = 1e-5, L = n * dx;
  Solver s(cfg, mat, dx, -10 * dx, L + 10 * dx, -10 * dx, L + 10 * dx);
  auto& p = s.particles();
  const double m = mat.rho0 * dx * dx;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n + 3; ++i)
      p.add((i + 0.5) * dx, (j + 0.5) * dx, m, mat.rho0, i >= n ? Body::Fixed : Body::Workpiece);
  const auto wall = cc::bench::push_wall_and_warm_up(s, n, dx, m);
  for (auto _ : state) s.step();
  long plastic = 0;
  double tmax = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    plastic += p.eps_p[i] > 0;
    if (p.has_temperature()) tmax = std::max(tmax, p.T[i]);
  }
  state.SetLabel(model == 0 ? "epp" : model == 1 ? "jc" : model == 2 ? "jc+damage" : "jc+conduction");
  state.counters["particles"] = static_cast<double>(p.size());
  state.counters["particle_steps/s"] =
      benchmark::Counter(static_cast<double>(p.size()) * state.iterations(), benchmark::Counter::kIsRate);
  state.counters["plastic_particles"] = static_cast<double>(plastic);
  state.counters["T_max_K"] = tmax;
  state.counters["solver_bytes_per_particle"] = static_cast<double>(s.memory_bytes()) / p.size();
}

}  // namespace

BENCHMARK(BM_MaterialStep)->ArgsProduct({{100, 316}, {0, 1, 2, 3}, {1, 2}})->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_MAIN();
