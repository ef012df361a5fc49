// Neighbour search cost: cell-grid build (counting sort) and Verlet-list build (two passes over the
// 3 x 3 cells, radius 2h + skin) on a jittered square lattice of side^2 particles, h = 1.5 dx.
// BM_ClusterListBuild: the cluster rows. Arg 0: particles per side; Arg 1: OpenMP threads. Reported per particle [ns] via kIsRate inverse.
#include <benchmark/benchmark.h>
#include <omp.h>

#include <algorithm>
#include <cstdint>
#include <utility>
#include <random>
#include <vector>

#include "sph/neighbour_grid.hpp"
#include "sph/neighbour_list.hpp"

using namespace cc::sph;

namespace {

struct Lattice {
  std::vector<double> x, y;
  double dx = 1e-5, h = 1.5e-5;
  explicit Lattice(int side) {
    std::mt19937 rng(42);
    std::uniform_real_distribution<double> jit(-0.05, 0.05);
    for (int j = 0; j < side; ++j)
      for (int i = 0; i < side; ++i) {
        x.push_back((i + 0.5 + jit(rng)) * dx);
        y.push_back((j + 0.5 + jit(rng)) * dx);
      }
  }
};

void BM_GridBuild(benchmark::State& state) {
  const int side = static_cast<int>(state.range(0));
  const Lattice l(side);
  NeighbourGrid g(-2 * l.dx, (side + 2) * l.dx, -2 * l.dx, (side + 2) * l.dx, 2 * l.h);
  for (auto _ : state) g.build(l.x, l.y);
  state.counters["particles"] = static_cast<double>(l.x.size());
  state.counters["ns_per_particle"] = benchmark::Counter(
      static_cast<double>(l.x.size()) * state.iterations() * 1e-9,
      benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

void BM_ListBuild(benchmark::State& state) {
  const int side = static_cast<int>(state.range(0));
  omp_set_num_threads(static_cast<int>(state.range(1)));
  const Lattice l(side);
  NeighbourGrid g(-2 * l.dx, (side + 2) * l.dx, -2 * l.dx, (side + 2) * l.dx, 2 * l.h);
  g.build(l.x, l.y);
  NeighbourList nl;
  const auto never = [](std::size_t, std::size_t) { return false; };
  for (auto _ : state) nl.build(g, l.x.data(), l.y.data(), l.x.size(), 2.2 * l.h, never);
  state.counters["particles"] = static_cast<double>(l.x.size());
  state.counters["entries_per_particle"] = static_cast<double>(nl.total()) / l.x.size();
  state.counters["ns_per_particle"] = benchmark::Counter(
      static_cast<double>(l.x.size()) * state.iterations() * 1e-9,
      benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

// The cluster rows (PairList::Cluster, the scenes' default) of the same lattice, radius 2.2 h, with the
// particles in tiles of 4 x 2 lattice sites as the scenes order them (drivers/scene.hpp).
void BM_ClusterListBuild(benchmark::State& state) {
  const int side = static_cast<int>(state.range(0));
  omp_set_num_threads(static_cast<int>(state.range(1)));
  const Lattice lat(side);
  std::vector<std::size_t> order(lat.x.size());
  for (std::size_t k = 0; k < order.size(); ++k) order[k] = k;
  const auto tile = [&](std::size_t k) {
    const long i = static_cast<long>(k % side), j = static_cast<long>(k / side);
    return std::pair<long, long>{j / 2, i / 4};
  };
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return tile(a) < tile(b); });
  Lattice l = lat;
  for (std::size_t k = 0; k < order.size(); ++k) l.x[k] = lat.x[order[k]], l.y[k] = lat.y[order[k]];
  NeighbourGrid g(-2 * l.dx, (side + 2) * l.dx, -2 * l.dx, (side + 2) * l.dx, 2.2 * l.h);
  g.build(l.x, l.y);
  NeighbourList nl;
  const auto never = [](std::size_t, std::size_t) { return false; };
  for (auto _ : state) nl.build_clusters(g, l.x.data(), l.y.data(), l.x.size(), 2.2 * l.h, never);
  state.counters["particles"] = static_cast<double>(l.x.size());
  state.counters["clusters_per_row"] = static_cast<double>(nl.total()) / l.x.size();
  state.counters["ns_per_particle"] = benchmark::Counter(
      static_cast<double>(l.x.size()) * state.iterations() * 1e-9,
      benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

}  // namespace

BENCHMARK(BM_GridBuild)->Arg(100)->Arg(316)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_ListBuild)->ArgsProduct({{100, 316}, {1, 2}})->Unit(benchmark::kMicrosecond)->UseRealTime();
BENCHMARK(BM_ClusterListBuild)->ArgsProduct({{100, 316}, {1, 2}})->Unit(benchmark::kMicrosecond)->UseRealTime();
BENCHMARK_MAIN();
