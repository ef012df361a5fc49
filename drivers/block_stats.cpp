#include "drivers/block_stats.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

namespace cc::drivers {

double integrated_autocorrelation_time(std::span<const double> y) {
  const std::size_t n = y.size();
  if (n < 2) return 1.0;
  double mean = 0;
  for (double v : y) mean += v;
  mean /= static_cast<double>(n);
  double c0 = 0;
  for (double v : y) c0 += (v - mean) * (v - mean);
  if (!(c0 > 0)) return 1.0;
  // tau(K) = 1 + 2 sum_{k<=K} rho_k, rho_k = C(k)/C(0) with the biased estimator C(k) = sum/n;
  // stop at the first K >= 5 tau(K) (Sokal's automatic window).
  double tau = 1.0;
  for (std::size_t k = 1; k < n; ++k) {
    double ck = 0;
    for (std::size_t i = 0; i + k < n; ++i) ck += (y[i] - mean) * (y[i + k] - mean);
    tau += 2.0 * ck / c0;
    if (static_cast<double>(k) >= 5.0 * tau) break;
  }
  return std::max(tau, 1.0);
}

double student_t975(std::size_t dof) {
  if (dof < 1) throw std::invalid_argument("student_t975: dof must be >= 1");
  static const double table[31] = {0,      12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228,
                                   2.201,  2.179,  2.160, 2.145, 2.131, 2.120, 2.110, 2.101, 2.093, 2.086, 2.080,
                                   2.074,  2.069,  2.064, 2.060, 2.056, 2.052, 2.048, 2.045, 2.042};
  if (dof <= 30) return table[dof];
  // Cornish-Fisher expansion about the normal quantile z = 1.959964 (Abramowitz & Stegun 26.7.5)
  const double z = 1.959963985, v = static_cast<double>(dof);
  const double g1 = (z * z * z + z) / 4.0;
  const double g2 = (5 * std::pow(z, 5) + 16 * z * z * z + 3 * z) / 96.0;
  const double g3 = (3 * std::pow(z, 7) + 19 * std::pow(z, 5) + 17 * z * z * z - 15 * z) / 384.0;
  return z + g1 / v + g2 / (v * v) + g3 / (v * v * v);
}

MeanInterval block_mean_interval(std::span<const double> y) {
  MeanInterval r;
  r.n = y.size();
  for (double v : y)
    if (!std::isfinite(v)) return r;
  if (y.empty()) return r;
  double mean = 0;
  for (double v : y) mean += v;
  r.mean = mean / static_cast<double>(y.size());
  r.tau_int = integrated_autocorrelation_time(y);
  r.block_length = static_cast<std::size_t>(std::ceil(kBlockCorrelationTimes * r.tau_int));
  r.n_blocks = y.size() / r.block_length;
  if (r.n_blocks < kMinBlocks) return r;
  std::vector<double> bm(r.n_blocks, 0.0);
  for (std::size_t b = 0; b < r.n_blocks; ++b) {
    for (std::size_t i = 0; i < r.block_length; ++i) bm[b] += y[b * r.block_length + i];
    bm[b] /= static_cast<double>(r.block_length);
  }
  double m = 0;
  for (double v : bm) m += v;
  m /= static_cast<double>(bm.size());
  double s2 = 0;
  for (double v : bm) s2 += (v - m) * (v - m);
  s2 /= static_cast<double>(bm.size() - 1);
  r.half_width = student_t975(r.n_blocks - 1) * std::sqrt(s2 / static_cast<double>(r.n_blocks));
  return r;
}

MeanInterval block_mean_interval(std::span<const double> t, std::span<const double> y, double t0, double t1) {
  if (t.size() != y.size()) throw std::invalid_argument("block_mean_interval: t and y differ in length");
  std::vector<double> w;
  for (std::size_t i = 0; i < t.size(); ++i)
    if (t[i] >= t0 && t[i] <= t1) w.push_back(y[i]);
  return block_mean_interval(w);
}

TrendInterval linear_trend_interval(std::span<const double> t, std::span<const double> y) {
  if (t.size() != y.size()) throw std::invalid_argument("linear_trend_interval: t and y differ in length");
  TrendInterval r;
  const std::size_t n = y.size();
  r.n = n;
  for (std::size_t i = 0; i < n; ++i)
    if (!std::isfinite(t[i]) || !std::isfinite(y[i])) return r;
  if (n < 3) return r;
  double tm = 0, ym = 0;
  for (std::size_t i = 0; i < n; ++i) tm += t[i], ym += y[i];
  tm /= static_cast<double>(n);
  ym /= static_cast<double>(n);
  double sxx = 0, sxy = 0;
  for (std::size_t i = 0; i < n; ++i) sxx += (t[i] - tm) * (t[i] - tm), sxy += (t[i] - tm) * (y[i] - ym);
  r.mean = ym;
  r.span = t[n - 1] - t[0];
  if (!(sxx > 0)) return r;
  r.slope = sxy / sxx;
  std::vector<double> res(n);
  double rr = 0;
  for (std::size_t i = 0; i < n; ++i) {
    res[i] = y[i] - ym - r.slope * (t[i] - tm);
    rr += res[i] * res[i];
  }
  r.tau_int = integrated_autocorrelation_time(res);
  const double tau = kTrendTauSafety * r.tau_int;
  r.n_corr = static_cast<std::size_t>(std::floor(static_cast<double>(n) / tau));
  const double dof_samples = static_cast<double>(n) - 2.0 * tau;  // N - k tau, k = 2 fitted parameters
  if (r.n_corr < 3 || !(dof_samples > 0)) return r;
  const double s2 = rr / dof_samples;
  const double var = s2 * (static_cast<double>(n) / static_cast<double>(r.n_corr)) / sxx;
  r.half_width = student_t975(r.n_corr - 2) * std::sqrt(var);
  return r;
}

TrendInterval linear_trend_interval(std::span<const double> t, std::span<const double> y, double t0, double t1) {
  if (t.size() != y.size()) throw std::invalid_argument("linear_trend_interval: t and y differ in length");
  std::vector<double> tw, yw;
  for (std::size_t i = 0; i < t.size(); ++i)
    if (t[i] >= t0 && t[i] <= t1) tw.push_back(t[i]), yw.push_back(y[i]);
  return linear_trend_interval(tw, yw);
}

const char* steadiness_text(Steadiness s) {
  switch (s) {
    case Steadiness::yes: return "yes";
    case Steadiness::no: return "no";
    case Steadiness::unknown: break;
  }
  return "n/a";
}

Steadiness component_steadiness(const TrendInterval& c, double scale) {
  if (!std::isfinite(c.slope) || !std::isfinite(c.span) || !std::isfinite(scale)) return Steadiness::unknown;
  const double drift = std::abs(c.slope) * c.span;
  if (drift <= kSteadyDriftFraction * std::abs(scale)) return Steadiness::yes;
  if (!std::isfinite(c.half_width)) return Steadiness::unknown;
  return drift > c.half_width * c.span ? Steadiness::no : Steadiness::yes;
}

Steadiness window_steadiness(const TrendInterval& fc, const TrendInterval& ff) {
  if (!std::isfinite(fc.mean) || !std::isfinite(ff.mean)) return Steadiness::unknown;
  const double scale = std::max(std::abs(fc.mean), std::abs(ff.mean));
  const Steadiness a = component_steadiness(fc, scale), b = component_steadiness(ff, scale);
  if (a == Steadiness::no || b == Steadiness::no) return Steadiness::no;
  if (a == Steadiness::unknown || b == Steadiness::unknown) return Steadiness::unknown;
  return Steadiness::yes;
}

}  // namespace cc::drivers
