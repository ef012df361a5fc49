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

// ---- the slope of a window and the steadiness rule (docs/numerics.md §5.5) ----
namespace {
using cc::drivers::linear_trend_interval;
using cc::drivers::Steadiness;
using cc::drivers::window_steadiness;

// A force-like window: 200 samples 0.5 us apart (the driver's 0.1 ms window), a linear trend
// mu + slope (t - t0) plus AR(1) noise.
struct Window {
  std::vector<double> t, y;
};
Window trend_window(std::mt19937_64& rng, double phi, double sigma, double mu, double slope_N_per_s,
                    std::size_t n = 200, double dt = 0.5e-6) {
  Window w;
  w.y = ar1(rng, phi, sigma, n, mu);
  for (std::size_t k = 0; k < n; ++k) {
    w.t.push_back(1e-4 + dt * static_cast<double>(k));
    w.y[k] += slope_N_per_s * dt * static_cast<double>(k);
  }
  return w;
}

// Coverage of the slope interval over 400 realisations: nominal 95 %; the issue asks >= 90 %.
double slope_coverage(double phi, std::uint64_t seed, double* mean_hw = nullptr, std::size_t* no_ci = nullptr) {
  std::mt19937_64 rng(seed);
  const double slope = 2.04e6;  // 204 N per 0.1 ms, the drift measured on the SPH.NO.F default
  std::size_t covered = 0, with = 0, without = 0;
  double hw = 0;
  for (int r = 0; r < 400; ++r) {
    const Window w = trend_window(rng, phi, 30.0, 1100.0, slope);
    const auto iv = linear_trend_interval(w.t, w.y);
    if (!std::isfinite(iv.half_width)) {
      ++without;
      continue;
    }
    ++with;
    hw += iv.half_width;
    if (std::fabs(iv.slope - slope) <= iv.half_width) ++covered;
  }
  if (mean_hw) *mean_hw = hw / static_cast<double>(std::max<std::size_t>(with, 1));
  if (no_ci) *no_ci = without;
  return static_cast<double>(covered) / static_cast<double>(std::max<std::size_t>(with, 1));
}
}  // namespace

TEST(TrendInterval, ExactLineAndWindowSelection) {
  std::vector<double> t, y;
  for (int k = 0; k < 50; ++k) t.push_back(1e-6 * k), y.push_back(5.0 + 3e5 * 1e-6 * k);
  const auto iv = linear_trend_interval(t, y);
  EXPECT_NEAR(iv.slope, 3e5, 1e-6);  // a straight line: its own slope to round-off
  EXPECT_NEAR(iv.span, 49e-6, 1e-18);
  EXPECT_NEAR(iv.mean, 5.0 + 3e5 * 24.5e-6, 1e-12);
  // only the samples inside [t0, t1] count: a jump outside changes nothing
  y[0] = 1e9;
  EXPECT_NEAR(linear_trend_interval(t, y, 1e-6, 1.0).slope, 3e5, 1e-6);
  EXPECT_TRUE(std::isnan(linear_trend_interval(t, y, 1e-6, 2e-6).slope));  // two samples: no fit
  y[10] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_TRUE(std::isnan(linear_trend_interval(t, y).slope));  // a non-finite sample poisons the fit
}

TEST(TrendInterval, SlopeIntervalCoversTheTrueSlopeOnAutocorrelatedNoise) {
  // tau_int = (1 + phi)/(1 - phi) = 9 and 19 samples in a 200-sample window (the FE and SPH.NO.F
  // forces at resolution 10 lie in this range): coverage >= 0.90 (the bar; nominal 0.95,
  // binomial sd 0.011 over 400 trials).
  double hw9 = 0;
  std::size_t none9 = 0, none19 = 0;
  EXPECT_GE(slope_coverage(0.8, 11, &hw9, &none9), 0.90);
  EXPECT_GE(slope_coverage(0.9, 13, nullptr, &none19), 0.90);
  EXPECT_EQ(none9, 0u);  // 200 / (2 x 9) = 11 correlation times: always an interval
  EXPECT_LT(none19, 40u);  // 200 / 38 = 5: nearly always one
  // the white-noise interval (ignoring the correlation) would be sqrt(tau) = 3 x narrower and cover
  // far less: the interval must be wider than 2 x that
  const double sd_white = 30.0 / std::sqrt(1 - 0.64) / std::sqrt(200.0 * 200.0 * 200.0 / 12.0) / 0.5e-6;
  EXPECT_GT(hw9, 2.0 * 1.97 * sd_white);
}

TEST(TrendInterval, StationarySeriesIsCalledSteadyAndTheMeasuredDriftIsNot) {
  std::mt19937_64 rng(2024);
  int quiet = 0, noisy = 0, drifting = 0;
  for (int r = 0; r < 200; ++r) {
    // a quiet stationary force (FE-like: 880 N, samples +- 5 N, tau_int 9): its drift estimate
    // (sd 3.7 N) stays under 2 % (17.6 N, 4.8 sd): the 2 % floor alone calls it steady
    const Window c = trend_window(rng, 0.8, 3.0, 880.0, 0.0), f = trend_window(rng, 0.8, 2.0, 300.0, 0.0);
    if (window_steadiness(linear_trend_interval(c.t, c.y), linear_trend_interval(f.t, f.y)) == Steadiness::yes)
      ++quiet;
    // a noisy stationary Fc (1100 N, samples +- 50 N): the drift estimate (sd ~ 37 N) is above 2 %
    // half the time, so the interval decides; it wrongly resolves a drift at its 1 - coverage
    // (4.4 % measured at tau_int 9)
    const Window n = trend_window(rng, 0.8, 30.0, 1100.0, 0.0);
    if (window_steadiness(linear_trend_interval(n.t, n.y), linear_trend_interval(f.t, f.y)) == Steadiness::yes)
      ++noisy;
    // the SPH.NO.F default's measured drift (+204 N per 0.1 ms on 1120 N, 18 %): never steady
    const Window d = trend_window(rng, 0.8, 30.0, 1100.0, 2.04e6);
    if (window_steadiness(linear_trend_interval(d.t, d.y), linear_trend_interval(f.t, f.y)) == Steadiness::yes)
      ++drifting;
  }
  EXPECT_GE(quiet, 199);
  EXPECT_GE(noisy, 184);  // >= 92 %: nominal 95 %, binomial sd 1.5 % over 200 trials
  EXPECT_LE(drifting, 2);
}

TEST(TrendInterval, SteadinessRuleThresholds) {
  using cc::drivers::component_steadiness;
  cc::drivers::TrendInterval c;
  c.mean = 1000, c.span = 1e-4, c.half_width = 1e4;  // drift interval +- 1 N
  c.slope = 1.9e5;  // drift 19 N = 1.9 % of 1000 N: below the 2 % threshold
  EXPECT_EQ(component_steadiness(c, 1000), Steadiness::yes);
  c.slope = 2.1e5;  // 21 N: above 2 % and resolved (interval 1 N)
  EXPECT_EQ(component_steadiness(c, 1000), Steadiness::no);
  c.half_width = 3e5;  // the same drift, not resolved (interval 30 N): steady by the rule
  EXPECT_EQ(component_steadiness(c, 1000), Steadiness::yes);
  c.half_width = std::numeric_limits<double>::quiet_NaN();  // above 2 %, no interval: unknown
  EXPECT_EQ(component_steadiness(c, 1000), Steadiness::unknown);
  c.slope = -2.1e5, c.half_width = 1e4;  // a falling force drifts just as well
  EXPECT_EQ(component_steadiness(c, 1000), Steadiness::no);
  // the scale is the force's magnitude: Ff near zero is judged against 2 % of |Fc|, not of itself
  cc::drivers::TrendInterval fc, ff;
  fc.mean = 1000, fc.slope = 0, fc.span = 1e-4, fc.half_width = 1e4;
  ff.mean = 5, ff.slope = 1.5e5, ff.span = 1e-4, ff.half_width = 1e4;  // drift 15 N < 20 N
  EXPECT_EQ(window_steadiness(fc, ff), Steadiness::yes);
  ff.slope = 2.5e5;  // 25 N > 20 N and resolved
  EXPECT_EQ(window_steadiness(fc, ff), Steadiness::no);
  fc.mean = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(window_steadiness(fc, ff), Steadiness::unknown);
}
