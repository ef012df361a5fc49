#pragma once
// 95 % confidence interval of the mean of an autocorrelated, equally spaced series by block
// averaging (batch means; Flyvbjerg & Petersen 1989, J. Chem. Phys. 91:461).
//
// The series y_0..y_{N-1} (e.g. the force samples of the steady window) is cut into n_b = floor(N/b)
// consecutive blocks of b samples (the last N - n_b b samples are dropped); the block means are
// nearly independent when b is long against the correlation time, so
//   half-width = t_{0.975, n_b - 1} * s_b / sqrt(n_b),   s_b = sample std of the block means.
// Block length: b = ceil(5 tau_int), tau_int the integrated autocorrelation time in samples,
//   tau_int = 1 + 2 sum_{k=1}^{K} rho_k,  K the smallest lag with K >= 5 tau_int(K) (Sokal's window;
//   Sokal 1997, "Monte Carlo methods in statistical mechanics", NATO ASI Ser. B 361:131).
// Why 5 tau_int: the variance of a block mean is underestimated by a relative O(tau_int / b); at
// b = 5 tau_int the bias of the interval is about 10 %, and the 0.5 us force samples of a 0.1 ms
// window (200 samples, tau_int of a few samples) still give tens of blocks.
// Fewer than 4 blocks: no interval (NaN); a constant series gives a zero half-width.
#include <cstddef>
#include <limits>
#include <span>

namespace cc::drivers {

// The block averaging's two numbers (above; validation/cutlib.py CI_BLOCK_TAUS, CI_MIN_BLOCKS): block length in
// integrated autocorrelation times, and the fewest blocks that give an interval.
inline constexpr double kBlockCorrelationTimes = 5.0;
inline constexpr std::size_t kMinBlocks = 4;
// linear_trend_interval counts this many tau_int per independent piece (validation's FIT_TAU_SAFETY).
inline constexpr double kTrendTauSafety = 2.0;

struct MeanInterval {
  double mean = std::numeric_limits<double>::quiet_NaN();
  double half_width = std::numeric_limits<double>::quiet_NaN();  // 95 %: mean +- half_width
  double tau_int = std::numeric_limits<double>::quiet_NaN();     // integrated autocorrelation time [samples]
  std::size_t block_length = 0;                                   // b [samples]
  std::size_t n_blocks = 0;
  std::size_t n = 0;                                              // samples used for the mean
};

// Integrated autocorrelation time of y [samples] (>= 1 unless the series is constant: then 1).
double integrated_autocorrelation_time(std::span<const double> y);
// Two-sided 97.5 % quantile of Student's t with `dof` degrees of freedom (dof >= 1; table to 30,
// then the Cornish-Fisher expansion), to 1e-3 relative.
double student_t975(std::size_t dof);
// The interval of the mean of y (all samples; the caller selects the window). Any non-finite sample:
// everything NaN.
MeanInterval block_mean_interval(std::span<const double> y);
// The interval of the samples with t0 <= t <= t1 (as steady_stats selects them).
MeanInterval block_mean_interval(std::span<const double> t, std::span<const double> y, double t0, double t1);

// Least-squares slope of y(t) with a 95 % interval for autocorrelated residuals (the same estimator as
// validation/cutlib.py ls_interval, docs/numerics.md §5.5): fit y = a + b (t - t_mean), residuals r,
//   tau = 2 tau_int(r)  (the factor makes up for the low bias of tau_int, about 10 tau^2 / N),
//   n_c = floor(N / tau) whole correlation times (nearly independent pieces),
//   sigma^2 = r.r / (N - 2 tau),  var(b) = sigma^2 (N / n_c) / sum (t - t_mean)^2,
//   half-width = t_{0.975, n_c - 2} sqrt(var(b)).
// No interval (NaN) when n_c < 3; any non-finite sample or fewer than 3 samples: everything NaN.
struct TrendInterval {
  double slope = std::numeric_limits<double>::quiet_NaN();       // [unit of y per unit of t]
  double half_width = std::numeric_limits<double>::quiet_NaN();  // 95 %: slope +- half_width
  double mean = std::numeric_limits<double>::quiet_NaN();        // mean of y
  double span = std::numeric_limits<double>::quiet_NaN();        // t_last - t_first [unit of t]
  double tau_int = std::numeric_limits<double>::quiet_NaN();     // of the residuals [samples]
  std::size_t n = 0;                                              // samples
  std::size_t n_corr = 0;                                         // n_c
};
TrendInterval linear_trend_interval(std::span<const double> t, std::span<const double> y);
// The same over the samples with t0 <= t <= t1.
TrendInterval linear_trend_interval(std::span<const double> t, std::span<const double> y, double t0, double t1);

// Is a window mean a steady value? (docs/numerics.md §5.5) A component drifts when its drift over the
// window, |slope| x span, is larger than BOTH kSteadyDriftFraction of `scale` (the force's magnitude,
// max(|mean Fc|, |mean Ff|)) AND its own 95 % interval (half_width x span), i.e. the drift is both
// material and resolved. unknown: not drifting by the estimate, but larger than the fraction with no
// interval to judge it. The window is steady (yes) when no component drifts or is unknown.
enum class Steadiness { yes, no, unknown };
inline constexpr double kSteadyDriftFraction = 0.02;
const char* steadiness_text(Steadiness s);  // "yes", "no", "n/a"
Steadiness component_steadiness(const TrendInterval& c, double scale);
Steadiness window_steadiness(const TrendInterval& fc, const TrendInterval& ff);

}  // namespace cc::drivers
