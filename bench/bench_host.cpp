// What the host charges for OpenMP synchronisation, and how a per-particle pass of the solver's width
// scales with threads, without any solver code (issue 18: the per-particle passes do not halve on 2
// threads at the scenes' sizes; is it the code or the host?).
//   BM_Region   one parallel region whose threads each write one cache line [us per region]
//   BM_Barrier  one barrier inside a running region [us per barrier]
//   BM_Stream   a pass like the predictor: save 10 arrays, update 10 others from 10 rates (30 arrays of
//               doubles, each 64 bytes further into a page than the last, so that no two streams alias
//               in the L1 cache), schedule(static), one region per pass [ns per element]
//   BM_FlopRoof<lanes, fused>  the arithmetic roof: 16 independent chains a = a m + c of `lanes` doubles
//               per thread (8 lanes = one 512-bit vector with the x86-64-v4 build, 4 = one 256-bit
//               vector), as one fused multiply-add (std::fma, 2 flop) or as a product and a sum (2 flop
//               in 2 instructions, what -ffp-contract=off leaves where the source writes no fma)
//               [GFLOP/s, all threads together]
//   BM_LineHandoff  one cache line written by two threads in turn (each waits for the other's write, so
//               every write moves the line to the other core): what a line costs that two passes with
//               different thread ranges hand between the cores [ns per one-way hand-off]; 2 threads
// Arg 0: elements (Stream only); last Arg: OpenMP threads. Compare the wait policies by the environment,
// e.g. OMP_WAIT_POLICY=passive bench_host vs bench_host (libgomp's default spin):
//   build/bench/bench_host --benchmark_min_time=0.2
#include <benchmark/benchmark.h>
#include <omp.h>

#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <memory>
#include <vector>

namespace {

using Clock = std::chrono::steady_clock;

// scale x (wall time per iteration [s]) since t0, as a plain number
double per_iteration(const benchmark::State& state, Clock::time_point t0, double scale) {
  return std::chrono::duration<double>(Clock::now() - t0).count() / static_cast<double>(state.iterations()) * scale;
}

struct alignas(64) Line {
  volatile std::int64_t v;
};

void BM_Region(benchmark::State& state) {
  const int threads = static_cast<int>(state.range(0));
  std::vector<Line> lines(static_cast<std::size_t>(threads));
  omp_set_num_threads(threads);
  std::int64_t r = 0;
  const auto t0 = Clock::now();
  for (auto _ : state) {
    const std::int64_t value = ++r;  // read, not written, in the region (no race)
#pragma omp parallel
    lines[static_cast<std::size_t>(omp_get_thread_num())].v = value;
  }
  state.counters["us_per_region"] = per_iteration(state, t0, 1e6);
}

void BM_Barrier(benchmark::State& state) {
  const int threads = static_cast<int>(state.range(0));
  const long reps = 1000;
  std::vector<Line> lines(static_cast<std::size_t>(threads));
  omp_set_num_threads(threads);
  const auto t0 = Clock::now();
  for (auto _ : state) {
#pragma omp parallel
    for (long r = 0; r < reps; ++r) {
#pragma omp barrier
      lines[static_cast<std::size_t>(omp_get_thread_num())].v = r;
    }
  }
  state.counters["us_per_barrier"] = per_iteration(state, t0, 1e6 / static_cast<double>(reps));
}

void BM_Stream(benchmark::State& state) {
  const long n = state.range(0);
  const int threads = static_cast<int>(state.range(1));
  constexpr int kArrays = 30;
  // one block per array, each array starting 64 bytes later within its page than the one before
  const std::size_t stride = ((static_cast<std::size_t>(n) * sizeof(double) + 4096 * 2) / 4096) * 4096;
  std::unique_ptr<double[]> raw(new double[stride / sizeof(double) * kArrays + 8 * kArrays]);
  double* p[kArrays];
  for (int k = 0; k < kArrays; ++k) {
    p[k] = raw.get() + k * (stride / sizeof(double) + 8);
    for (long i = 0; i < n; ++i) p[k][i] = 1.0 + 1e-3 * k;
  }
  omp_set_num_threads(threads);
  const auto t0 = Clock::now();
  for (auto _ : state) {
#pragma omp parallel for schedule(static)
    for (long i = 0; i < n; ++i) {
      for (int k = 0; k < 10; ++k) p[k + 10][i] = p[k][i];      // save y^n
      for (int k = 0; k < 10; ++k) p[k][i] += 1e-9 * p[k + 20][i];  // y += dt/2 f
    }
    benchmark::ClobberMemory();
  }
  state.counters["ns_per_element"] = per_iteration(state, t0, 1e9 / static_cast<double>(n));
}

template <int Lanes, bool Fused>
void BM_FlopRoof(benchmark::State& state) {
  const int threads = static_cast<int>(state.range(0));
  constexpr int kChains = 16;
  constexpr long kReps = 1L << 18;
  omp_set_num_threads(threads);
  double sink = 0;
  const auto t0 = Clock::now();
  for (auto _ : state) {
#pragma omp parallel reduction(+ : sink)
    {
      alignas(64) double a[kChains][Lanes];
      for (int c = 0; c < kChains; ++c)
        for (int l = 0; l < Lanes; ++l) a[c][l] = 1.0 + 1e-6 * (c * Lanes + l + omp_get_thread_num());
      const double m = 0.999999999, k = 1e-9;
      for (long r = 0; r < kReps; ++r)
        for (int c = 0; c < kChains; ++c)
#pragma omp simd
          for (int l = 0; l < Lanes; ++l) a[c][l] = Fused ? std::fma(a[c][l], m, k) : a[c][l] * m + k;
      for (int c = 0; c < kChains; ++c)
        for (int l = 0; l < Lanes; ++l) sink += a[c][l];
    }
  }
  benchmark::DoNotOptimize(sink);
  const double flop = 2.0 * kChains * Lanes * static_cast<double>(kReps) * threads;
  state.counters["GFLOP_s"] = flop / per_iteration(state, t0, 1.0) / 1e9;
}

void BM_LineHandoff(benchmark::State& state) {
  const long reps = 20000;
  Line turn{0};
  omp_set_num_threads(2);
  int team = 0;
#pragma omp parallel
  {
#pragma omp single
    team = omp_get_num_threads();
  }
  if (team != 2) {
    state.SkipWithError("needs a team of 2 threads");
    return;
  }
  const auto t0 = Clock::now();
  for (auto _ : state) {
    turn.v = 0;
#pragma omp parallel
    {
      const std::int64_t me = omp_get_thread_num(), parts = omp_get_num_threads();
      if (parts == 2)
        for (std::int64_t k = me; k < 2 * reps; k += 2) {
          while (turn.v != k) {
          }
          turn.v = k + 1;
        }
    }
  }
  state.counters["ns_per_handoff"] = per_iteration(state, t0, 1e9 / (2.0 * static_cast<double>(reps)));
}

}  // namespace

BENCHMARK(BM_LineHandoff)->UseRealTime();
BENCHMARK_TEMPLATE(BM_FlopRoof, 8, true)->ArgName("threads")->Arg(1)->Arg(2)->UseRealTime();
BENCHMARK_TEMPLATE(BM_FlopRoof, 8, false)->ArgName("threads")->Arg(1)->Arg(2)->UseRealTime();
BENCHMARK_TEMPLATE(BM_FlopRoof, 4, true)->ArgName("threads")->Arg(1)->Arg(2)->UseRealTime();
BENCHMARK(BM_Region)->ArgName("threads")->Arg(1)->Arg(2)->UseRealTime();
BENCHMARK(BM_Barrier)->ArgName("threads")->Arg(1)->Arg(2)->UseRealTime();
BENCHMARK(BM_Stream)
    ->ArgNames({"n", "threads"})
    ->ArgsProduct({{2000, 5000, 8000, 10600, 30000, 101752}, {1, 2}})
    ->UseRealTime();

BENCHMARK_MAIN();
