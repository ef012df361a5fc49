// Neighbour search cost on a jittered square lattice of side^2 particles, h = 1.5 dx, list radius
// 2h + skin = 2.2 h and grid cells of that size (as the solver builds them; the list refuses a radius
// beyond the cell): the cell-grid build (counting sort), the Verlet list (two passes over the 3 x 3 cells)
// and the cluster rows (PairList::Cluster, the scenes' default; one pass, the particles in tiles of
// 4 x 2 sites as the scenes order them, drivers/scene.hpp). Arg 0: particles per side; Arg 1: OpenMP
// threads. Reported per particle [ns] via kIsRate inverse.
#include <benchmark/benchmark.h>
#include <omp.h>

#include <algorithm>
#include <cstdint>
#include <random>
#include <utility>
#include <vector>

#include "sph/neighbour_grid.hpp"
#include "sph/neighbour_list.hpp"

using namespace cc::sph;

namespace {

struct Lattice {
  std::vector<double> x, y;
  int side = 0;
  double dx = 1e-5, h = 1.5e-5;
  explicit Lattice(int n_side) : side(n_side) {
    std::mt19937 rng(42);
    std::uniform_real_distribution<double> jit(-0.05, 0.05);
    for (int j = 0; j < side; ++j)
      for (int i = 0; i < side; ++i) {
        x.push_back((i + 0.5 + jit(rng)) * dx);
        y.push_back((j + 0.5 + jit(rng)) * dx);
      }
  }
  double radius() const { return 2.2 * h; }
  NeighbourGrid grid() const {
    return NeighbourGrid(-2 * dx, (side + 2) * dx, -2 * dx, (side + 2) * dx, radius());
  }
  // the same sites in tiles of 4 x 2, tile rows from the bottom, row by row inside a tile
  Lattice tiled() const {
    std::vector<std::size_t> order(x.size());
    for (std::size_t k = 0; k < order.size(); ++k) order[k] = k;
    const auto tile = [&](std::size_t k) {
      const long i = static_cast<long>(k % side), j = static_cast<long>(k / side);
      return std::pair<long, long>{j / 2, i / 4};
    };
    std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return tile(a) < tile(b); });
    Lattice t = *this;
    for (std::size_t k = 0; k < order.size(); ++k) t.x[k] = x[order[k]], t.y[k] = y[order[k]];
    return t;
  }
};

void count_particles(benchmark::State& state, std::size_t n) {
  state.counters["particles"] = static_cast<double>(n);
  state.counters["ns_per_particle"] = benchmark::Counter(static_cast<double>(n) * state.iterations() * 1e-9,
                                                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

const auto never = [](std::size_t, std::size_t) { return false; };

void BM_GridBuild(benchmark::State& state) {
  const Lattice l(static_cast<int>(state.range(0)));
  NeighbourGrid g = l.grid();
  for (auto _ : state) g.build(l.x, l.y);
  count_particles(state, l.x.size());
}

// Clusters = false: the Verlet list of the lattice; true: the cluster rows of the tiled lattice.
template <bool Clusters>
void list_build(benchmark::State& state) {
  omp_set_num_threads(static_cast<int>(state.range(1)));
  const Lattice lat(static_cast<int>(state.range(0)));
  const Lattice l = Clusters ? lat.tiled() : lat;
  NeighbourGrid g = l.grid();
  g.build(l.x, l.y);
  NeighbourList nl;
  for (auto _ : state) {
    if constexpr (Clusters) nl.build_clusters(g, l.x.data(), l.y.data(), l.x.size(), l.radius(), never);
    else nl.build(g, l.x.data(), l.y.data(), l.x.size(), l.radius(), never);
  }
  count_particles(state, l.x.size());
  state.counters[Clusters ? "clusters_per_row" : "entries_per_particle"] = static_cast<double>(nl.total()) / l.x.size();
}

void BM_ListBuild(benchmark::State& state) { list_build<false>(state); }
void BM_ClusterListBuild(benchmark::State& state) { list_build<true>(state); }

}  // namespace

BENCHMARK(BM_GridBuild)->Arg(100)->Arg(316)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_ListBuild)->ArgsProduct({{100, 316}, {1, 2}})->Unit(benchmark::kMicrosecond)->UseRealTime();
BENCHMARK(BM_ClusterListBuild)->ArgsProduct({{100, 316}, {1, 2}})->Unit(benchmark::kMicrosecond)->UseRealTime();
BENCHMARK_MAIN();
