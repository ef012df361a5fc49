// The step's thread ranges (sph/thread_ranges.hpp): block-aligned contiguous cuts that cover every
// particle once, and shares of the work that follow the threads' measured speed.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "sph/neighbour_grid.hpp"
#include "sph/neighbour_list.hpp"
#include "sph/thread_ranges.hpp"
#include "sph_test_util.hpp"

using namespace cc::sph;

namespace {
using testutil::sparse_then_dense_list;

double work(const NeighbourList& nl, std::size_t lo, std::size_t hi, std::uint32_t c) {
  double w = 0;
  for (std::size_t i = lo; i < hi; ++i) w += nl.count(i) + c;
  return w;
}
}  // namespace

// Every cut but the last is a multiple of the block (so a budget block and every cache line of an
// array belong to one thread), the ranges are contiguous and cover [0, n), and with equal shares each
// range holds its share of the work to within what its two cuts can move: each cut is the equal-work
// index (exact to one particle) rounded to the nearest block multiple (half a block), so at most
// block/2 + 1 of the heaviest particles per cut, two cuts per range.
TEST(ThreadRanges, BlockAlignedCutsCoverAllWithEqualWork) {
  std::vector<double> x, y;
  const NeighbourList nl = sparse_then_dense_list(x, y);
  const std::uint32_t c = 8;
  const std::size_t block = 16, n = x.size();
  double max_particle = 0;
  for (std::size_t i = 0; i < n; ++i) max_particle = std::max(max_particle, double(nl.count(i) + c));
  const double total = work(nl, 0, n, c);
  for (std::size_t parts : {1u, 2u, 3u, 7u}) {
    ThreadRanges r;
    r.split(nl, n, parts, c, block);
    ASSERT_EQ(r.parts(), parts);
    EXPECT_EQ(r.begin(0), 0u);
    EXPECT_EQ(r.end(parts - 1), n);
    for (std::size_t k = 0; k < parts; ++k) {
      if (k + 1 < parts) {
        EXPECT_EQ(r.end(k) % block, 0u) << parts << " parts, cut " << k;
        EXPECT_EQ(r.end(k), r.begin(k + 1));
      }
      ASSERT_LE(r.begin(k), r.end(k));
      EXPECT_NEAR(work(nl, r.begin(k), r.end(k), c), total / parts, (block / 2 + 1) * max_particle * 2)
          << parts << " parts, part " << k;
    }
  }
}

// A thread that needs twice the time for its share gets less work: after a few rebalances (damped by
// half each time) the shares approach speed-proportional ones (2/3 and 1/3 for threads of speed 2 and 1),
// and a thread count keeps its shares while another count is in use (the governor's trials).
TEST(ThreadRanges, SharesFollowTheMeasuredSpeed) {
  std::vector<double> x, y;
  const NeighbourList nl = sparse_then_dense_list(x, y);
  const std::uint32_t c = 8;
  const std::size_t n = x.size(), every = 5;
  ThreadRanges r;
  r.split(nl, n, 2, c, 16);
  const std::size_t equal_cut = r.end(0);
  // thread 0 does work at speed 2, thread 1 at speed 1 (busy time = its work share / speed)
  for (int round = 0; round < 12; ++round) {
    const std::vector<double> f = r.shares_of(2);
    bool due = false;
    for (std::size_t s = 0; s < every && !due; ++s) {
      r.add_busy(0, f[0] / 2.0);
      r.add_busy(1, f[1] / 1.0);
      due = r.rebalance_due(every);
    }
    if (due) r.split(nl, n, 2, c, 16);
  }
  // each rebalance averages the old share with the speed-proportional 2/3: 12 halvings of the initial
  // 1/6 gap leave 4e-5
  EXPECT_NEAR(r.shares_of(2)[0], 2.0 / 3.0, 1e-3);
  EXPECT_GT(r.end(0), equal_cut);
  // the cut holds 2/3 of the work to within its rounding: 16 / 2 + 1 of the heaviest particles
  double max_particle = 0;
  for (std::size_t i = 0; i < n; ++i) max_particle = std::max(max_particle, double(nl.count(i) + c));
  EXPECT_NEAR(work(nl, 0, r.end(0), c) / work(nl, 0, n, c), 2.0 / 3.0, (16 / 2 + 1) * max_particle / work(nl, 0, n, c));
  // another thread count starts from equal shares, and the 2-thread shares survive it
  r.split(nl, n, 1, c, 16);
  EXPECT_EQ(r.end(0), n);
  r.split(nl, n, 3, c, 16);
  EXPECT_NEAR(r.shares_of(3)[0], 1.0 / 3.0, 1e-12);
  r.split(nl, n, 2, c, 16);
  EXPECT_NEAR(r.shares_of(2)[0], 2.0 / 3.0, 0.01);
}

// Equal speeds leave the cuts where they are: a rebalance that would move no cut by a whole block
// does not ask for a new split (each new split moves particles' data between the cores' caches).
TEST(ThreadRanges, EqualSpeedsAskForNoNewSplit) {
  std::vector<double> x, y;
  const NeighbourList nl = sparse_then_dense_list(x, y);
  ThreadRanges r;
  r.split(nl, x.size(), 2, 8, 16);
  for (int s = 0; s < 100; ++s) {
    r.add_busy(0, 1e-3 * (1.0 + 0.002 * (s % 3)));  // 0.2 % noise
    r.add_busy(1, 1e-3);
    EXPECT_FALSE(r.rebalance_due(5)) << "step " << s;
  }
}
