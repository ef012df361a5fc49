#include "drivers/comparison.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <vector>

#include "drivers/text.hpp"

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

namespace {

// The console table's footnotes: one number per distinct text, in the order they are first used.
class Footnotes {
 public:
  std::string mark(const std::string& text) {
    auto it = std::find(texts_.begin(), texts_.end(), text);
    if (it == texts_.end()) it = texts_.insert(texts_.end(), text);
    return std::string(" [").append(std::to_string(it - texts_.begin() + 1)).append("]");
  }
  const std::vector<std::string>& texts() const { return texts_; }

 private:
  std::vector<std::string> texts_;
};

// Why a window mean has no 95 % interval (block_stats.hpp: the blocks are kBlockCorrelationTimes
// correlation times long, and an interval needs kMinBlocks of them).
std::string missing_interval(const ComparisonRow& r, const char* force, double mean, long block_samples) {
  const std::string who = r.model + " " + force + ": ";
  if (r.steady_samples == 0) return who + "no force sample in the steady window (the run ended before it)";
  if (!std::isfinite(mean)) return who + "a non-finite force sample in the steady window";
  return who + "no interval: a block of " + fmt_fixed(kBlockCorrelationTimes, 0, "?") + " correlation times is " +
         std::to_string(block_samples) + " samples, and the steady window's " + std::to_string(r.steady_samples) +
         " samples make fewer than the " + std::to_string(kMinBlocks) + " blocks an interval needs";
}

std::string force_cell(const ComparisonRow& r, const char* force, double mean, double ci, long block,
                       Footnotes& notes) {
  const std::string m = fmt_fixed(mean, 1, "-");
  if (std::isfinite(mean) && std::isfinite(ci)) return m + " +- " + fmt_fixed(ci, 1, "-");
  return m + notes.mark(missing_interval(r, force, mean, block));
}

// A console column: its header, its cells, and whether any row has a value for it.
struct ConsoleColumn {
  const char* header;
  std::vector<std::string> cells;
  bool any = false;
  void add(std::string cell, bool has_value) {
    cells.push_back(std::move(cell));
    any = any || has_value;
  }
};

std::vector<ConsoleColumn> console_columns(std::span<const ComparisonRow> rows, Footnotes& notes) {
  std::vector<ConsoleColumn> cols;
  for (const char* h : {"model", "Fc [N]", "Ff [N]", "chip [mm]", "contact [mm]", "steady", "wall [s]"})
    cols.push_back({h, {}, false});
  const auto add_value = [](ConsoleColumn& c, double v, int precision) {
    c.add(fmt_fixed(v, precision, "-"), std::isfinite(v));
  };
  for (const ComparisonRow& r : rows) {
    cols[0].add(r.model, true);
    cols[1].add(force_cell(r, "Fc", r.Fc_mean_N, r.Fc_ci95_N, r.Fc_block_samples, notes), true);
    cols[2].add(force_cell(r, "Ff", r.Ff_mean_N, r.Ff_ci95_N, r.Ff_block_samples, notes), true);
    add_value(cols[3], r.chip_thickness_mm, 3);
    add_value(cols[4], r.contact_length_mm, 3);
    cols[5].add(steadiness_text(r.steady), r.steady != Steadiness::unknown);
    add_value(cols[6], r.wall_s, 1);
  }
  std::erase_if(cols, [](const ConsoleColumn& c) { return !c.any; });  // no row has a value for it
  return cols;
}

}  // namespace

std::string comparison_text(std::span<const ComparisonRow> rows) {
  Footnotes notes;
  const std::vector<ConsoleColumn> cols = console_columns(rows, notes);
  std::vector<std::size_t> width;
  for (const ConsoleColumn& c : cols) {
    std::size_t w = std::string(c.header).size();
    for (const std::string& v : c.cells) w = std::max(w, v.size());
    width.push_back(w);
  }
  const auto line = [&](const auto& cell) {
    std::string out;
    for (std::size_t i = 0; i < cols.size(); ++i) {
      const std::string c = cell(i);
      const std::string pad(width[i] - c.size(), ' ');
      out += (i ? "  " : "") + (i == 0 ? c + pad : pad + c);  // model left-aligned, the rest right-aligned
    }
    return out + "\n";
  };
  std::string out = line([&](std::size_t i) { return std::string(cols[i].header); });
  out += std::string(out.size() - 1, '-') + "\n";
  for (std::size_t k = 0; k < rows.size(); ++k) out += line([&](std::size_t i) { return cols[i].cells[k]; });
  std::string legend = "+- = 95 % interval of the mean over the steady window; chip = chip thickness, contact = "
                       "tool-chip contact length; steady = whether that mean is a steady value (docs/numerics.md "
                       "§5.5). Every column: the .md and .csv beside the run files.";
  for (std::size_t i = 0; i < notes.texts().size(); ++i) {
    const std::string mark = std::string(1, '[').append(std::to_string(i + 1)).append("] ");
    out.append(mark).append(wrap(notes.texts()[i], kConsoleColumns, mark.size(), mark.size())).append(1, '\n');
  }
  return out + wrap(legend, kConsoleColumns, 0) + "\n";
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
