// Steady-window statistics and the comparison table formats.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "drivers/comparison.hpp"

using namespace cc::drivers;

namespace {

std::vector<std::string> split_lines(const std::string& s) {
  std::vector<std::string> out;
  std::istringstream in(s);
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::string cur;
  for (char c : s) {
    if (c == sep) {
      out.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  out.push_back(cur);
  return out;
}

std::vector<ComparisonRow> sample_rows() {
  ComparisonRow sph;
  sph.model = "SPH.NO.F";
  sph.Fc_mean_N = 612.345;
  sph.Fc_std_N = 80.5;
  sph.Ff_mean_N = -150.25;
  sph.Ff_std_N = 40.0;
  sph.chip_thickness_mm = 0.412;
  sph.chip_length_mm = 1.234;
  sph.contact_length_mm = 0.5;
  sph.n_particles = 123456;
  sph.wall_s = 3600.0;
  sph.Fc_ci95_N = 12.5;
  sph.Fc_block_samples = 9;
  sph.Ff_block_samples = 7;
  ComparisonRow fe = sph;
  fe.model = "FE CF=0.17";
  fe.cf = 0.17;
  fe.T_interface_max_K = 612.5;  // a thermal run's peak tool-chip interface temperature [K]
  fe.max_penetration_um = 0.75;
  fe.Fc_slope_N_per_ms = 40.0;
  fe.steady = cc::drivers::Steadiness::yes;
  return {sph, fe};
}

}  // namespace

TEST(SteadyStats, KnownMeanAndPopulationStd) {
  // Values 1..5 at t = 0..4; window [1, 3] (inclusive) holds 2, 3, 4: mean 3,
  // population std sqrt(2/3). Exact arithmetic on small integers: tolerance 1e-15.
  const std::vector<double> t{0, 1, 2, 3, 4}, y{1, 2, 3, 4, 5};
  const auto s = steady_stats(t, y, 1.0, 3.0);
  EXPECT_EQ(s.n, 3u);
  EXPECT_NEAR(s.mean, 3.0, 1e-15);
  EXPECT_NEAR(s.stddev, std::sqrt(2.0 / 3.0), 1e-15);
}

TEST(SteadyStats, SineOverWholePeriodsIgnoringTransient) {
  // y = 600 + 100 sin(2 pi t / P) sampled 1000 times per period over 5 periods inside the window,
  // with a large start-up transient before t0 and garbage after t1 that must be ignored.
  // Uniform samples over whole periods: mean 600 and std 100/sqrt(2) up to round-off (1e-9).
  const double P = 1e-5, t0 = 2e-5, t1 = t0 + 5 * P;
  std::vector<double> t, y;
  for (int i = 0; i < 2000; ++i) {  // transient
    t.push_back(1e-8 * i);
    y.push_back(5000.0);
  }
  const int n = 5000;
  const double step = 5 * P / n;
  for (int i = 0; i < n; ++i) {  // t0 <= t < t1, exactly n samples on whole periods
    const double ti = t0 + (i + 0.5) * step;
    t.push_back(ti);
    y.push_back(600.0 + 100.0 * std::sin(2 * std::numbers::pi * (ti - t0) / P));
  }
  t.push_back(t1 + 1e-7);
  y.push_back(std::numeric_limits<double>::quiet_NaN());
  const auto s = steady_stats(t, y, t0, t1);
  EXPECT_EQ(s.n, static_cast<std::size_t>(n));
  EXPECT_NEAR(s.mean, 600.0, 1e-9);
  EXPECT_NEAR(s.stddev, 100.0 / std::sqrt(2.0), 1e-9);
}

TEST(SteadyStats, EmptyWindowAndArgumentChecks) {
  const std::vector<double> t{0, 1}, y{1, 2};
  const auto s = steady_stats(t, y, 5.0, 6.0);
  EXPECT_EQ(s.n, 0u);
  EXPECT_TRUE(std::isnan(s.mean));
  EXPECT_TRUE(std::isnan(s.stddev));
  EXPECT_THROW(steady_stats(t, std::vector<double>{1}, 0, 1), std::invalid_argument);
  EXPECT_THROW(steady_stats(t, y, 1, 0), std::invalid_argument);
  // A non-finite sample inside the window poisons the result (it is not silently dropped).
  const std::vector<double> yn{1, std::numeric_limits<double>::infinity()};
  EXPECT_FALSE(std::isfinite(steady_stats(t, yn, 0, 1).mean));
}

TEST(ComparisonTable, CsvHeaderUnitsAndValues) {
  const auto rows = sample_rows();
  const auto lines = split_lines(comparison_csv(rows));
  ASSERT_EQ(lines.size(), 3u);
  EXPECT_EQ(lines[0],
            "model,cf,Fc_mean_N,Fc_std_N,Ff_mean_N,Ff_std_N,chip_thickness_mm,chip_length_mm,"
            "contact_length_mm,max_penetration_um,n_particles,wall_s,Fc_ci95_N,Ff_ci95_N,ci_block_samples,"
            "depth_of_cut_error_um,rake_standoff_dx,T_interface_max_K,Fc_slope_N_per_ms,Fc_slope_ci95_N_per_ms,"
            "Ff_slope_N_per_ms,Ff_slope_ci95_N_per_ms,steady");
  const auto sph = split(lines[1], ','), fe = split(lines[2], ',');
  ASSERT_EQ(sph.size(), 23u);
  ASSERT_EQ(fe.size(), 23u);
  EXPECT_EQ(sph[22], "n/a");  // steadiness not set: unknown
  EXPECT_EQ(fe[22], "yes");
  EXPECT_EQ(std::stod(fe[18]), 40.0);  // Fc slope [N/ms]
  EXPECT_EQ(sph[17], "nan");  // no thermal mode: no interface temperature
  EXPECT_EQ(std::stod(fe[17]), 612.5);
  EXPECT_EQ(std::stod(sph[12]), 12.5);  // the confidence half-width and its block length
  EXPECT_EQ(sph[14], "9");
  EXPECT_EQ(sph[0], "SPH.NO.F");
  EXPECT_EQ(sph[1], "nan");  // no friction coefficient for the SPH tool
  EXPECT_EQ(std::stod(sph[2]), 612.345);  // %.10g round-trips these short decimals exactly
  EXPECT_EQ(std::stod(sph[4]), -150.25);
  EXPECT_EQ(sph[9], "nan");  // penetration not measured for the SPH tool
  EXPECT_EQ(sph[10], "123456");
  EXPECT_EQ(fe[0], "FE CF=0.17");
  EXPECT_EQ(std::stod(fe[1]), 0.17);
  EXPECT_EQ(std::stod(fe[9]), 0.75);
}

TEST(ComparisonTable, MarkdownAndTextLayout) {
  const auto rows = sample_rows();
  const auto md = split_lines(comparison_markdown(rows));
  ASSERT_EQ(md.size(), 4u);  // header, separator, 2 rows
  EXPECT_NE(md[0].find("Fc mean [N]"), std::string::npos);
  EXPECT_NE(md[0].find("chip thickness [mm]"), std::string::npos);
  EXPECT_NE(md[0].find("max penetration [um]"), std::string::npos);
  for (const auto& l : md) {
    EXPECT_EQ(split(l, '|').size(), 25u) << l;  // 23 cells between 24 pipes
  }
  EXPECT_NE(md[2].find("| SPH.NO.F | n/a | 612.3 |"), std::string::npos) << md[2];
  EXPECT_NE(md[3].find("| FE CF=0.17 | 0.17 |"), std::string::npos) << md[3];
  EXPECT_NE(md[3].find("| 40 | n/a | n/a | n/a | yes |"), std::string::npos) << md[3];  // slopes, steady last

  const auto txt = split_lines(comparison_text(rows));
  ASSERT_GE(txt.size(), 4u);  // header, rule, 2 rows, then footnotes and the legend
  EXPECT_EQ(txt[1].find_first_not_of('-'), std::string::npos);
  // Fixed width: header, rule and rows have the same length, columns right-aligned.
  EXPECT_EQ(txt[0].size(), txt[1].size());
  EXPECT_EQ(txt[2].size(), txt[1].size());
  EXPECT_EQ(txt[3].size(), txt[1].size());
  EXPECT_NE(txt[2].find("612.3 +- 12.5"), std::string::npos) << txt[2];  // the mean with its interval
}

// The console table is read in an 80-120 column terminal: at most 100 columns with the widest values the
// scenes give (forces of 4 digits with 3-digit intervals, a CF of 3 decimals, an hour of wall time), the
// columns no row has a value for left out, and a footnote that says why an interval is missing.
TEST(ComparisonTable, ConsoleTableFitsAndExplainsWhatIsMissing) {
  auto rows = sample_rows();
  rows[0].steady_samples = rows[1].steady_samples = 200;
  rows[0].Fc_ci95_N = std::numeric_limits<double>::quiet_NaN();
  rows[0].Fc_block_samples = 143;
  rows[0].Ff_mean_N = -1234.5;
  rows[0].Ff_ci95_N = 999.9;
  rows[1].model = "FE CF=0.175";
  rows[1].Fc_mean_N = 12345.6;
  rows[1].Fc_ci95_N = 999.9;
  rows[1].Ff_ci95_N = 88.8;
  rows[1].wall_s = 99999.9;
  rows[0].contact_length_mm = rows[1].contact_length_mm = std::numeric_limits<double>::quiet_NaN();
  const std::string text = comparison_text(rows);
  for (const auto& l : split_lines(text)) EXPECT_LE(l.size(), cc::drivers::kConsoleColumns) << l;
  const auto txt = split_lines(text);
  EXPECT_EQ(txt[0].find("contact"), std::string::npos) << txt[0];  // no row has a contact length
  EXPECT_NE(txt[0].find("chip [mm]"), std::string::npos) << txt[0];
  EXPECT_NE(txt[0].find("steady"), std::string::npos) << txt[0];
  EXPECT_NE(txt[2].find("612.3 [1]"), std::string::npos) << txt[2];
  EXPECT_NE(txt[2].find(" n/a "), std::string::npos) << txt[2];  // steadiness unknown for this row
  EXPECT_NE(txt[3].find(" yes "), std::string::npos) << txt[3];
  EXPECT_NE(text.find("[1] SPH.NO.F Fc: no interval: a block of 5 correlation times is 143 samples, and the"),
            std::string::npos) << text;
  EXPECT_NE(text.find("200 samples make fewer than the 4 blocks"), std::string::npos) << text;
  // the full table keeps every column
  EXPECT_NE(comparison_markdown(rows).find("contact length [mm]"), std::string::npos);
  // a run that ended before its window: the footnote says so
  rows[0].steady_samples = 0;
  EXPECT_NE(comparison_text(rows).find("no force sample in the steady window"), std::string::npos);
}

TEST(ComparisonTable, WritesFiles) {
  const auto dir = std::filesystem::temp_directory_path() /
                   ("cc_test_comparison_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const auto rows = sample_rows();
  cc::drivers::write_comparison_csv((dir / "t.csv").string(), rows);
  cc::drivers::write_comparison_markdown((dir / "t.md").string(), rows);
  std::ifstream c(dir / "t.csv"), m(dir / "t.md");
  std::stringstream cs, ms;
  cs << c.rdbuf();
  ms << m.rdbuf();
  EXPECT_EQ(cs.str(), comparison_csv(rows));
  EXPECT_EQ(ms.str(), comparison_markdown(rows));
  std::filesystem::remove_all(dir);
  EXPECT_THROW(cc::drivers::write_comparison_csv((dir / "missing" / "t.csv").string(), rows),
               std::runtime_error);
}

// The console summary of a run: numbers with their unit, or "n/a" with the reason, never "nan" (issue 15).
TEST(ComparisonTable, MeanForcesTextSaysNaWithTheReason) {
  ComparisonRow r;
  r.Fc_mean_N = 850.06;
  r.Ff_mean_N = -12.34;
  r.steady_samples = 40;
  EXPECT_EQ(cc::drivers::mean_forces_text(r), "Fc 850.1 N, Ff -12.3 N");
  // a run shorter than the start of its steady window: no sample, both means undefined
  const std::vector<double> t = {1e-6, 2e-6}, y = {1.0, 2.0};
  const auto s = steady_stats(t, y, 1e-4, 2e-4);
  ComparisonRow e;
  e.Fc_mean_N = e.Ff_mean_N = s.mean;
  e.steady_samples = s.n;
  const std::string none = cc::drivers::mean_forces_text(e);
  EXPECT_EQ(none.find("nan"), std::string::npos) << none;
  EXPECT_EQ(none, "Fc n/a, Ff n/a (no force sample in the steady window: the run ended before it starts)");
  // samples in the window but a non-finite one among them
  ComparisonRow b = r;
  b.Ff_mean_N = ComparisonRow::nan;
  EXPECT_EQ(cc::drivers::mean_forces_text(b), "Fc 850.1 N, Ff n/a (a non-finite force sample in the steady window)");
}
