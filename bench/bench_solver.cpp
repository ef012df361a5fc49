// Full Solver::step() throughput on an elastic-plastic aluminium block compressed by a moving SPH
// tool wall against three fixed columns (plasticity active at the wall). Arg 0: particles per side of
// the square block (70 -> ~5 000, 100 -> ~10 000, 316 -> ~100 000, 447 -> ~200 000); Arg 1: OpenMP
// threads; Arg 2: Verlet skin in units of h x 100 (20 = the default 0.2 h; 0 = list rebuilt every
// step); Arg 3: particle order in memory (0 = row by row, the scenes' order before 2026-12-22; 1 = shuffled
// with a fixed seed, the worst case; 2 = Morton (Z) order of the cells of side 2h, what sorting by cell
// gives; 3 = tiles of 4 x 2 sites, row by row inside a tile, as the scenes are built); Arg 4: pair list (0 = full list, gather, the default: each particle sums over all its neighbours;
// 1 = half list, each pair once with Newton's third law; 2 = cluster list, the gather over clusters of 8
// consecutive particles; SolverConfig::pair_list); Arg 5: precision of the pair terms (0 = double, 1 = mixed:
// float pair terms, double sums, SolverConfig::precision, issue 35). Counters: particle_steps/s (all particles x steps / wall time), the share of the step in
// each solver phase (Solver::phase_times), list builds per step, solver bytes per particle, and (cluster list) the
// share of the list entries that the last step's pair loop skipped as outside the support (clusters_skipped).
// VmHWM is the peak RSS of the whole benchmark process so far (largest case run before it).
#include <benchmark/benchmark.h>
#include <omp.h>

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <limits>
#include <numeric>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "compressed_block.hpp"

using namespace cc::sph;

namespace {

// interleaves the bits of the cell coordinates: Morton (Z-order) key
std::uint64_t morton(std::uint32_t cx, std::uint32_t cy) {
  std::uint64_t k = 0;
  for (int b = 0; b < 32; ++b)
    k |= (static_cast<std::uint64_t>((cx >> b) & 1u) << (2 * b)) |
         (static_cast<std::uint64_t>((cy >> b) & 1u) << (2 * b + 1));
  return k;
}

void BM_SolverStep(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  omp_set_num_threads(static_cast<int>(state.range(1)));
  const ElasticPlastic mat;
  SolverConfig cfg;
  cfg.health_every = 10;
  cfg.neighbour_skin = static_cast<double>(state.range(2)) / 100.0;
  cfg.pair_list = state.range(4) == 1 ? PairList::Half : state.range(4) == 2 ? PairList::Cluster : PairList::Full;
  cfg.precision = state.range(5) == 1 ? Precision::Mixed : Precision::Double;
  const double dx = 1e-5, h = cfg.h_over_dx * dx, L = n * dx;
  Solver s(cfg, mat, dx, -10 * dx, L + 10 * dx, -10 * dx, L + 10 * dx);
  auto& p = s.particles();
  const double m = mat.rho0 * dx * dx;
  struct Site { double x, y; Body b; };
  std::vector<Site> sites;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n + 3; ++i)
      sites.push_back({(i + 0.5) * dx, (j + 0.5) * dx, i >= n ? Body::Fixed : Body::Workpiece});
  const long order = state.range(3);
  if (order == 1) {
    std::mt19937_64 rng(12345);
    std::shuffle(sites.begin(), sites.end(), rng);
  } else if (order == 2) {
    const double cell = 2.0 * h;
    const auto key = [&](const Site& q) {
      return morton(static_cast<std::uint32_t>((q.x + 10 * dx) / cell), static_cast<std::uint32_t>((q.y + 10 * dx) / cell));
    };
    std::stable_sort(sites.begin(), sites.end(), [&](const Site& a, const Site& b) { return key(a) < key(b); });
  } else if (order == 3) {  // tiles of 4 x 2 sites, as the scenes build their lattice (drivers/scene.hpp)
    const auto key = [&](const Site& q) {
      const long i = static_cast<long>(q.x / dx), j = static_cast<long>(q.y / dx);
      return std::pair<long, long>{j / 2, i / 4};
    };
    std::stable_sort(sites.begin(), sites.end(), [&](const Site& a, const Site& b) { return key(a) < key(b); });
  }
  for (const Site& q : sites) p.add(q.x, q.y, m, mat.rho0, q.b);
  const auto wall = cc::bench::push_wall_and_warm_up(s, n, dx, m);
  const long builds0 = s.neighbour_builds();
  s.reset_phase_times();
  for (auto _ : state) s.step();
  const PhaseTimes& ph = s.phase_times();
  const double tot = ph.total();
  state.counters["share_pair_loop"] = ph.pair_loop / tot;
  state.counters["share_neighbours"] = ph.neighbours / tot;
  state.counters["share_prepare"] = ph.prepare / tot;
  state.counters["share_update"] = (ph.predictor + ph.corrector) / tot;
  state.counters["share_tools"] = ph.tools / tot;
  state.counters["share_budgets_health"] = ph.budgets_health / tot;
  // absolute cost of each update loop [ns per particle-step] (shares hide whether a loop scales with threads)
  const double per = 1e9 / (static_cast<double>(p.size()) * static_cast<double>(state.iterations()));
  state.counters["ns_predictor"] = ph.predictor * per;
  state.counters["ns_corrector"] = ph.corrector * per;
  state.counters["ns_pair_loop"] = ph.pair_loop * per;
  state.counters["ns_prepare"] = ph.prepare * per;
  state.counters["ns_neighbours"] = ph.neighbours * per;
  state.counters["ns_tools"] = ph.tools * per;
  state.counters["ns_budgets_health"] = ph.budgets_health * per;
  state.counters["list_builds_per_step"] =
      static_cast<double>(s.neighbour_builds() - builds0) / static_cast<double>(state.iterations());
  long plastic = 0;
  for (std::size_t i = 0; i < p.size(); ++i) plastic += p.eps_p[i] > 0;
  state.counters["particles"] = static_cast<double>(p.size());
  // cluster list: the share of the list entries that the last step's pair loop skipped
  state.counters["clusters_skipped"] = s.cluster_skip_fraction();
  state.counters["particle_steps/s"] =
      benchmark::Counter(static_cast<double>(p.size()) * state.iterations(), benchmark::Counter::kIsRate);
  state.counters["plastic_particles"] = static_cast<double>(plastic);
  state.counters["VmHWM_MiB"] = cc::bench::vm_hwm_mib();
  state.counters["solver_bytes_per_particle"] = static_cast<double>(s.memory_bytes()) / p.size();
}

// 3D (issue 33): a cube of side n (Arg 0: 22 -> 10 648 particles, 46 -> 97 336) of elastic-plastic aluminium
// with a random velocity field of +-5 m/s and one face held by three layers of fixed particles, in double
// (no tool); Arg 1: threads; Arg 2: the pair list (1: cluster, the default; 0: full); Arg 3: the storage
// order (0: row by row along x, so a cluster of 8 is a strip; 1: the scenes' tiles of 2 x 2 x 2, a cube).
// The same counters as above.
void BM_SolverStep3D(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  omp_set_num_threads(static_cast<int>(state.range(1)));
  const ElasticPlastic mat;
  SolverConfig cfg;
  cfg.pair_list = state.range(2) != 0 ? PairList::Cluster : PairList::Full;
  cfg.xsph_eps = 0.5;
  const double dx = 1e-5, L = n * dx;
  Solver s(cfg, mat, dx, -10 * dx, L + 10 * dx, -10 * dx, L + 10 * dx, -10 * dx, L + 10 * dx);
  auto& p = s.particles();
  const double m = mat.rho0 * dx * dx * dx;
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-5.0, 5.0);
  const auto add_site = [&](int i, int j, int k) {
    const std::size_t q = p.add((i + 0.5) * dx, (j + 0.5) * dx, (k + 0.5) * dx, m, mat.rho0,
                                i >= n ? Body::Fixed : Body::Workpiece);
    if (i < n) {
      p.vx[q] = u(rng);
      p.vy[q] = u(rng);
      p.vz[q] = u(rng);
    }
  };
  const int nx = n + 3, t = 2;  // x: the cube and its three fixed layers; t: the scenes' tile edge
  if (state.range(3) == 0) {
    for (int k = 0; k < n; ++k)
      for (int j = 0; j < n; ++j)
        for (int i = 0; i < nx; ++i) add_site(i, j, k);
  } else {  // the scenes' order (drivers/scene.hpp, SceneSetup::add_block): tiles of 2 x 2 x 2
    for (int jt = 0; jt < n; jt += t)
      for (int it = 0; it < nx; it += t)
        for (int kt = 0; kt < n; kt += t)
          for (int k = kt; k < std::min(n, kt + t); ++k)
            for (int j = jt; j < std::min(n, jt + t); ++j)
              for (int i = it; i < std::min(nx, it + t); ++i) add_site(i, j, k);
  }
  s.initialize();
  for (int w = 0; w < 5; ++w) s.step();  // warm-up: the first list build and the first rates
  s.reset_phase_times();
  for (auto _ : state) s.step();
  const PhaseTimes& ph = s.phase_times();
  const double per = 1e9 / (static_cast<double>(p.size()) * static_cast<double>(state.iterations()));
  state.counters["ns_pair_loop"] = ph.pair_loop * per;
  state.counters["ns_total"] = ph.total() * per;
  state.counters["particles"] = static_cast<double>(p.size());
  std::size_t mid = 0;  // the particle nearest the cube's centre
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t q = 0; q < p.size(); ++q) {
    const double ex = p.x[q] - 0.5 * L, ey = p.y[q] - 0.5 * L, ez = p.z[q] - 0.5 * L;
    const double d2 = ex * ex + ey * ey + ez * ez;
    if (d2 < best) best = d2, mid = q;
  }
  state.counters["neighbours_centre"] = static_cast<double>(s.neighbours(mid));
  state.counters["particle_steps/s"] =
      benchmark::Counter(static_cast<double>(p.size()) * state.iterations(), benchmark::Counter::kIsRate);
  state.counters["VmHWM_MiB"] = cc::bench::vm_hwm_mib();
  state.counters["solver_bytes_per_particle"] = static_cast<double>(s.memory_bytes()) / p.size();
}

}  // namespace

BENCHMARK(BM_SolverStep)
    ->ArgsProduct({{70, 100, 200, 316, 447}, {1, 2}, {20}, {0}, {0}, {0}})
    ->Args({100, 1, 0, 0, 0, 0})
    ->Args({100, 2, 0, 0, 0, 0})
    ->ArgsProduct({{100, 447}, {1, 2}, {20}, {1, 2}, {0}, {0}})  // memory order: shuffled, Morton
    ->ArgsProduct({{100, 316}, {1, 2}, {20}, {0}, {1, 2}, {0}})  // half list, cluster list
    ->ArgsProduct({{100, 316}, {1, 2}, {20}, {3}, {1, 2}, {0, 1}})  // tiles (the scenes' order), double and mixed
    ->ArgsProduct({{57}, {1, 2}, {20}, {3}, {2}, {0, 1}})  // ~3 500 particles, the FE scene's size at resolution 20
    ->ArgNames({"side", "threads", "skin_pct", "order", "pairs", "precision"})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(BM_SolverStep3D)
    ->ArgsProduct({{22, 46}, {1, 2}, {1, 0}, {0}})
    ->ArgsProduct({{22, 46}, {1, 2}, {1}, {1}})
    ->ArgNames({"side", "threads", "cluster", "order"})
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime()  // CPU: all threads of the process (with 2 threads, not the main thread's alone)
    ->UseRealTime();

BENCHMARK_MAIN();
