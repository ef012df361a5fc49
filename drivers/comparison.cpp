#include "drivers/comparison.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <vector>

namespace cc::drivers {

SeriesStats steady_stats(std::span<const double> t, std::span<const double> y, double t0,
                         double t1) {
  if (t.size() != y.size()) throw std::invalid_argument("steady_stats: t and y differ in length");
  if (t0 > t1) throw std::invalid_argument("steady_stats: window start after its end");
  SeriesStats s;
  double sum = 0.0;
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (t[i] >= t0 && t[i] <= t1) {
      sum += y[i];
      ++s.n;
    }
  }
  if (s.n == 0) return s;
  s.mean = sum / static_cast<double>(s.n);
  double sq = 0.0;  // two-pass: no cancellation for large means
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (t[i] >= t0 && t[i] <= t1) sq += (y[i] - s.mean) * (y[i] - s.mean);
  }
  s.stddev = std::sqrt(sq / static_cast<double>(s.n));
  return s;
}

namespace {

struct Column {
  const char* csv;    // CSV header
  const char* human;  // Markdown / text header
  int precision;      // decimals in Markdown / text
};

constexpr Column kColumns[] = {
    {"model", "model", 0},
    {"cf", "CF", 2},
    {"Fc_mean_N", "Fc mean [N]", 1},
    {"Fc_std_N", "Fc std [N]", 1},
    {"Ff_mean_N", "Ff mean [N]", 1},
    {"Ff_std_N", "Ff std [N]", 1},
    {"chip_thickness_mm", "chip thickness [mm]", 3},
    {"chip_length_mm", "chip length [mm]", 3},
    {"contact_length_mm", "contact length [mm]", 3},
    {"max_penetration_um", "max penetration [um]", 2},
    {"n_particles", "particles", 0},
    {"wall_s", "wall [s]", 1},
    {"Fc_ci95_N", "Fc 95% CI +- [N]", 1},
    {"Ff_ci95_N", "Ff 95% CI +- [N]", 1},
    {"ci_block_samples", "CI block [samples]", 0},
    {"depth_of_cut_error_um", "depth-of-cut error [um]", 1},
    {"rake_standoff_dx", "rake stand-off [dx]", 2},
    {"T_interface_max_K", "peak interface T [K]", 0},
    {"Fc_slope_N_per_ms", "Fc slope [N/ms]", 0},
    {"Fc_slope_ci95_N_per_ms", "Fc slope 95% CI +- [N/ms]", 0},
    {"Ff_slope_N_per_ms", "Ff slope [N/ms]", 0},
    {"Ff_slope_ci95_N_per_ms", "Ff slope 95% CI +- [N/ms]", 0},
    {"steady", "steady", 0},
};
// model first and steady last are text; the numeric columns lie between
constexpr std::size_t kNumericColumns = std::size(kColumns) - 2;
constexpr std::size_t kParticlesColumn = 9;  // index of n_particles among the numeric columns

std::vector<double> numeric_values(const ComparisonRow& r) {
  return {r.cf,
          r.Fc_mean_N,
          r.Fc_std_N,
          r.Ff_mean_N,
          r.Ff_std_N,
          r.chip_thickness_mm,
          r.chip_length_mm,
          r.contact_length_mm,
          r.max_penetration_um,
          static_cast<double>(r.n_particles),
          r.wall_s,
          r.Fc_ci95_N,
          r.Ff_ci95_N,
          static_cast<double>(std::max(r.Fc_block_samples, r.Ff_block_samples)),
          r.depth_of_cut_error_um,
          r.rake_standoff_dx,
          r.T_interface_max_K,
          r.Fc_slope_N_per_ms,
          r.Fc_slope_ci95_N_per_ms,
          r.Ff_slope_N_per_ms,
          r.Ff_slope_ci95_N_per_ms};
}

std::string fmt_fixed(double v, int precision, const char* nan_text) {
  if (!std::isfinite(v)) return std::isnan(v) ? nan_text : (v > 0 ? "inf" : "-inf");
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", precision, v);
  return buf;
}

// Human-readable cells (header row first).
std::vector<std::vector<std::string>> human_cells(std::span<const ComparisonRow> rows,
                                                  const char* nan_text) {
  std::vector<std::vector<std::string>> cells;
  std::vector<std::string> header;
  for (const Column& c : kColumns) header.emplace_back(c.human);
  cells.push_back(header);
  for (const ComparisonRow& r : rows) {
    std::vector<std::string> line{r.model};
    const std::vector<double> v = numeric_values(r);
    for (std::size_t i = 0; i < kNumericColumns; ++i) {
      line.push_back(fmt_fixed(v[i], kColumns[i + 1].precision, nan_text));
    }
    line.emplace_back(steadiness_text(r.steady));
    cells.push_back(line);
  }
  return cells;
}

void write_file(const std::string& path, const std::string& content) {
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) throw std::runtime_error("cannot write '" + path + "': " + std::strerror(errno));
  const bool ok = std::fwrite(content.data(), 1, content.size(), f) == content.size();
  if (std::fclose(f) != 0 || !ok) {
    throw std::runtime_error("cannot write '" + path + "': " + std::strerror(errno));
  }
}

std::string csv_quote(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) {
    if (c == '"') q += '"';
    q += c;
  }
  return q + "\"";
}

}  // namespace

std::string comparison_csv(std::span<const ComparisonRow> rows) {
  std::string out;
  for (std::size_t i = 0; i < std::size(kColumns); ++i) {
    if (i) out += ',';
    out += kColumns[i].csv;
  }
  out += '\n';
  char buf[64];
  for (const ComparisonRow& r : rows) {
    out += csv_quote(r.model);
    const std::vector<double> v = numeric_values(r);
    for (std::size_t i = 0; i < kNumericColumns; ++i) {
      if (i == kParticlesColumn) {  // n_particles: integer
        std::snprintf(buf, sizeof buf, ",%ld", r.n_particles);
      } else {
        std::snprintf(buf, sizeof buf, ",%.10g", v[i]);
      }
      out += buf;
    }
    out += ',';
    out += steadiness_text(r.steady);
    out += '\n';
  }
  return out;
}

std::string comparison_markdown(std::span<const ComparisonRow> rows) {
  const auto cells = human_cells(rows, "n/a");
  std::string out;
  for (std::size_t k = 0; k < cells.size(); ++k) {
    out += '|';
    for (const std::string& c : cells[k]) {
      std::string esc;
      for (char ch : c) {
        if (ch == '|') esc += '\\';
        esc += ch;
      }
      out += ' ' + esc + " |";
    }
    out += '\n';
    if (k == 0) {
      out += '|';
      for (std::size_t i = 0; i < cells[0].size(); ++i) out += i == 0 ? "---|" : "---:|";
      out += '\n';
    }
  }
  return out;
}

std::string comparison_text(std::span<const ComparisonRow> rows) {
  const auto cells = human_cells(rows, "-");
  std::vector<std::size_t> width(cells[0].size(), 0);
  for (const auto& line : cells) {
    for (std::size_t i = 0; i < line.size(); ++i) width[i] = std::max(width[i], line[i].size());
  }
  std::string out;
  for (std::size_t k = 0; k < cells.size(); ++k) {
    for (std::size_t i = 0; i < cells[k].size(); ++i) {
      const std::string& c = cells[k][i];
      const std::string pad(width[i] - c.size(), ' ');
      if (i) out += "  ";
      out += (i == 0) ? c + pad : pad + c;  // model left-aligned, numbers right-aligned
    }
    out += '\n';
    if (k == 0) {
      std::size_t total = 0;
      for (std::size_t i = 0; i < width.size(); ++i) total += width[i] + (i ? 2 : 0);
      out += std::string(total, '-') + '\n';
    }
  }
  return out;
}

std::string mean_forces_text(const ComparisonRow& r) {
  const std::string fc = fmt_fixed(r.Fc_mean_N, 1, "n/a"), ff = fmt_fixed(r.Ff_mean_N, 1, "n/a");
  std::string out = "Fc ";
  out += fc;
  if (fc != "n/a") out += " N";
  out += ", Ff ";
  out += ff;
  if (ff != "n/a") out += " N";
  if (std::isfinite(r.Fc_mean_N) && std::isfinite(r.Ff_mean_N)) return out;
  out += r.steady_samples == 0 ? " (no force sample in the steady window: the run ended before it starts)"
                               : " (a non-finite force sample in the steady window)";
  return out;
}

void write_comparison_csv(const std::string& path, std::span<const ComparisonRow> rows) {
  write_file(path, comparison_csv(rows));
}

void write_comparison_markdown(const std::string& path, std::span<const ComparisonRow> rows) {
  write_file(path, comparison_markdown(rows));
}

}  // namespace cc::drivers
