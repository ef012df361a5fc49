// Block-averaging confidence interval of an autocorrelated mean (drivers/block_stats.hpp) on a
// synthetic AR(1) signal y_k = phi y_{k-1} + e_k, e_k ~ N(0, sigma^2), whose statistics are known:
// variance sigma^2 / (1 - phi^2), integrated autocorrelation time tau = (1 + phi) / (1 - phi), and
// variance of the mean of N samples -> sigma^2 tau / ((1 - phi^2) N) for N >> tau.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "drivers/block_stats.hpp"

namespace {
using cc::drivers::block_mean_interval;

std::vector<double> ar1(std::mt19937_64& rng, double phi, double sigma, std::size_t n, double mean) {
  std::normal_distribution<double> e(0.0, sigma);
  std::vector<double> y(n);
  double x = e(rng) / std::sqrt(1.0 - phi * phi);  // stationary start
  for (std::size_t k = 0; k < n; ++k) {
    x = phi * x + e(rng);
    y[k] = mean + x;
  }
  return y;
}

TEST(BlockStats, IntegratedAutocorrelationTimeOfAr1) {
  std::mt19937_64 rng(7);
  const double phi = 0.8;  // tau = 9
  const auto y = ar1(rng, phi, 1.0, 200000, 0.0);
  // statistical error of tau at N = 2e5 is ~ tau sqrt(2 (2K+1)/N) ~ 2 %; 8 % leaves room for the
  // window's truncation bias
  EXPECT_NEAR(cc::drivers::integrated_autocorrelation_time(y), (1 + phi) / (1 - phi), 0.08 * 9.0);
  // white noise: tau = 1
  const auto w = ar1(rng, 0.0, 1.0, 200000, 0.0);
  EXPECT_NEAR(cc::drivers::integrated_autocorrelation_time(w), 1.0, 0.05);
}

TEST(BlockStats, Ar1IntervalHasNominalCoverageAndWidth) {
  // 400 independent realisations of N = 2000 samples (phi = 0.8: tau = 9, blocks of 45, 44 blocks).
  std::mt19937_64 rng(12345);
  const double phi = 0.8, sigma = 50.0, mu = 1000.0;  // force-like numbers [N]
  const std::size_t N = 2000, M = 400;
  const double var_x = sigma * sigma / (1 - phi * phi);
  const double tau = (1 + phi) / (1 - phi);
  const double sd_mean = std::sqrt(var_x * tau / N);  // asymptotic standard deviation of the mean
  std::size_t covered = 0;
  double mean_hw = 0, mean_b = 0;
  for (std::size_t r = 0; r < M; ++r) {
    const auto iv = block_mean_interval(ar1(rng, phi, sigma, N, mu));
    ASSERT_TRUE(std::isfinite(iv.half_width));
    mean_b += static_cast<double>(iv.block_length) / M;
    if (std::fabs(iv.mean - mu) <= iv.half_width) ++covered;
    mean_hw += iv.half_width / M;
  }
  // block length 5 tau = 45, estimated from each series itself (sd of one estimate ~ 13 at
  // N = 2000): the mean over the realisations within 20 %
  EXPECT_NEAR(mean_b, 45.0, 9.0);
  // coverage: nominal 0.95; binomial sd over 400 trials 0.011, the block bias costs ~0.01
  const double cov = static_cast<double>(covered) / M;
  EXPECT_GT(cov, 0.91);
  EXPECT_LT(cov, 0.99);
  // the half-width estimates t_{0.975} sd_mean (t_{43} = 2.017): within 12 %
  EXPECT_NEAR(mean_hw / (2.017 * sd_mean), 1.0, 0.12);
  // ignoring the correlation (the naive sd/sqrt(N)) would give a width 3 x too small: the test can
  // tell the difference
  EXPECT_GT(mean_hw, 2.0 * 1.96 * std::sqrt(var_x / N));
}

TEST(BlockStats, WindowSelectionConstantAndShortSeries) {
  std::vector<double> t, y;
  for (int k = 0; k < 100; ++k) t.push_back(k), y.push_back(k < 50 ? 1e9 : 3.0);
  const auto iv = block_mean_interval(t, y, 50, 99);
  EXPECT_EQ(iv.n, 50u);
  EXPECT_DOUBLE_EQ(iv.mean, 3.0);
  EXPECT_DOUBLE_EQ(iv.half_width, 0.0);  // constant series
  const std::vector<double> three{1, 2, 3};
  EXPECT_TRUE(std::isnan(block_mean_interval(three).half_width));  // fewer than 4 blocks
  EXPECT_NEAR(cc::drivers::student_t975(1), 12.706, 1e-3);
  EXPECT_NEAR(cc::drivers::student_t975(40), 2.021, 2e-3);
  EXPECT_NEAR(cc::drivers::student_t975(120), 1.980, 2e-3);
}

}  // namespace
