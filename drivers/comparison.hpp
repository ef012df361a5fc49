#pragma once
// Comparison table of the tool models (SPH tool vs FE tool at several friction coefficients).
//
// steady_stats(): statistics of a sampled series over the steady window t0 <= t <= t1 (both ends
// inclusive): arithmetic mean of the samples and their POPULATION standard deviation
// sqrt(sum (y - mean)^2 / n) (divide by n, like numpy.std's default), so Python checks agree.
// Samples are weighted equally (the force series is sampled at a fixed interval). NaN, n = 0 if
// no sample lies in the window; any non-finite sample in the window makes mean and std NaN.
//
// Table formats (units in the column names):
//   CSV       header: model,cf,Fc_mean_N,Fc_std_N,Ff_mean_N,Ff_std_N,chip_thickness_mm,
//             chip_length_mm,contact_length_mm,max_penetration_um,n_particles,wall_s,Fc_ci95_N,Ff_ci95_N,
//             ci_block_samples,depth_of_cut_error_um,rake_standoff_dx,T_interface_max_K,Fc_slope_N_per_ms,
//             Fc_slope_ci95_N_per_ms,Ff_slope_N_per_ms,Ff_slope_ci95_N_per_ms,steady (ci95: mean +- this is
//             the 95 % confidence interval; ci_block_samples: the larger of the Fc and Ff block lengths;
//             T_interface_max_K: the hottest workpiece particle in contact with the tool over the run, thermal
//             runs only; slopes: least-squares drift of the force over the steady window [N/ms] with its 95 %
//             half-width; steady: yes / no / n/a by the rule of docs/numerics.md §5.5)
//             NaN is written as "nan" (cf of the SPH tool, metrics not measured).
//   Markdown  "| model | CF | Fc mean [N] | Fc std [N] | ... |", NaN shown as "n/a".
//   text      the short form for stdout (comparison_text below), NaN shown as "-".
#include "drivers/block_stats.hpp"

#include <cstddef>
#include <limits>
#include <span>
#include <string>

namespace cc::drivers {

struct SeriesStats {
  double mean = std::numeric_limits<double>::quiet_NaN();
  double stddev = std::numeric_limits<double>::quiet_NaN();  // population std
  std::size_t n = 0;  // samples in the window
};

// Throws std::invalid_argument if t and y differ in length or t0 > t1.
SeriesStats steady_stats(std::span<const double> t, std::span<const double> y, double t0,
                         double t1);

struct ComparisonRow {
  static constexpr double nan = std::numeric_limits<double>::quiet_NaN();
  std::string model;             // e.g. "SPH.NO.F", "FE CF=0"
  double cf = nan;               // Coulomb friction coefficient; NaN for the SPH tool
  double Fc_mean_N = nan, Fc_std_N = nan;
  double Ff_mean_N = nan, Ff_std_N = nan;
  double chip_thickness_mm = nan;
  double chip_length_mm = nan;
  double contact_length_mm = nan;
  double max_penetration_um = nan;
  double T_interface_max_K = nan;  // peak tool-chip interface temperature [K] (thermal runs; NaN otherwise)
  long n_particles = 0;
  double wall_s = nan;
  std::size_t steady_samples = 0;  // force samples in the steady window (0: the means are undefined)
  // 95 % confidence half-widths of the window means (block averaging, drivers/block_stats.hpp) and
  // the block length [samples]; depth-of-cut error [um] and rake stand-off [dx] (orthogonal)
  double Fc_ci95_N = nan, Ff_ci95_N = nan;
  long Fc_block_samples = 0, Ff_block_samples = 0;
  double depth_of_cut_error_um = nan;
  double rake_standoff_dx = nan;
  // Stationarity of the steady window (drivers/block_stats.hpp linear_trend_interval, docs/numerics.md
  // §5.5): least-squares slopes of Fc and Ff over the window with their 95 % half-widths [N/ms], and the
  // verdict: is the window mean a steady value?
  double Fc_slope_N_per_ms = nan, Fc_slope_ci95_N_per_ms = nan;
  double Ff_slope_N_per_ms = nan, Ff_slope_ci95_N_per_ms = nan;
  Steadiness steady = Steadiness::unknown;
};

// The run's summary of the mean forces for the console, e.g. "Fc 850.1 N, Ff 12.3 N", or, where a
// mean is undefined, "Fc n/a, Ff n/a (<reason>)": no force sample in the steady window (the run ended
// before the window starts), or a non-finite force sample in it.
std::string mean_forces_text(const ComparisonRow& row);

std::string comparison_csv(std::span<const ComparisonRow> rows);
std::string comparison_markdown(std::span<const ComparisonRow> rows);
// The console's short form: model, Fc and Ff with their 95 % intervals, chip thickness, contact length,
// steady, wall time; a column no row has a value for is left out, a missing interval gets a footnote with
// the reason. At most kConsoleColumns wide for rows of the driver's models and the scenes' force ranges.
inline constexpr std::size_t kConsoleColumns = 100;
std::string comparison_text(std::span<const ComparisonRow> rows);
// Write the CSV / Markdown form to `path` (replacing it). Throws std::runtime_error on failure.
void write_comparison_csv(const std::string& path, std::span<const ComparisonRow> rows);
void write_comparison_markdown(const std::string& path, std::span<const ComparisonRow> rows);

}  // namespace cc::drivers
