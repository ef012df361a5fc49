#include "drivers/chip_metrics.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>
#include <utility>
#include <vector>

namespace cc::drivers {

ChipFrame orthogonal_chip_frame(double tip_x, double tip_y, double rake_angle_rad, double y_surface,
                                double dx) {
  ChipFrame f;
  f.tip_x = tip_x;
  f.tip_y = tip_y;
  f.r_x = -std::sin(rake_angle_rad);
  f.r_y = std::cos(rake_angle_rad);
  f.n_x = std::cos(rake_angle_rad);
  f.n_y = std::sin(rake_angle_rad);
  f.y_surface = y_surface;
  f.dx = dx;
  return f;
}

ChipMetrics compute_chip_metrics(std::span<const double> x, std::span<const double> y,
                                 std::span<const std::uint8_t> body, const ChipFrame& f,
                                 const ChipMetricOptions& options) {
  if (!(f.dx > 0.0) || !std::isfinite(f.dx)) {
    throw std::invalid_argument("compute_chip_metrics: dx must be positive");
  }
  constexpr double tol = 1e-6;
  if (std::abs(std::hypot(f.r_x, f.r_y) - 1.0) > tol ||
      std::abs(std::hypot(f.n_x, f.n_y) - 1.0) > tol ||
      std::abs(f.r_x * f.n_x + f.r_y * f.n_y) > tol) {
    throw std::invalid_argument(
        "compute_chip_metrics: r and n must be orthogonal unit vectors");
  }
  if (x.size() != y.size() || x.size() != body.size()) {
    throw std::invalid_argument("compute_chip_metrics: x, y, body differ in length");
  }
  const double dx = f.dx;
  const double y_min = f.y_surface + 0.5 * dx;
  const double d_min = -dx;
  const double r2max = options.max_distance_m * options.max_distance_m;

  // Rake stand-off: 2 dx bins along r of the workpiece particles facing the rake face.
  ChipMetrics m;
  {
    std::map<long, double> gap;  // bin -> min (d + dx/2)
    for (std::size_t i = 0; i < x.size(); ++i) {
      if (body[i] != static_cast<std::uint8_t>(cc::sph::Body::Workpiece)) continue;
      const double ex = x[i] - f.tip_x, ey = y[i] - f.tip_y;
      const double s = ex * f.r_x + ey * f.r_y, g = ex * f.n_x + ey * f.n_y + 0.5 * dx;
      if (!(s >= 0.0 && s <= options.rake_length_m && g > -dx && g < 6.0 * dx)) continue;
      const long k = static_cast<long>(std::floor(s / (2.0 * dx)));
      auto [it, inserted] = gap.try_emplace(k, g);
      if (!inserted) it->second = std::min(it->second, g);
    }
    m.n_standoff_bins = gap.size();
    if (!gap.empty()) {
      std::vector<double> w;
      for (const auto& [k, g] : gap) w.push_back(g);
      std::sort(w.begin(), w.end());
      const std::size_t h = w.size() / 2;
      m.rake_standoff_m = (w.size() % 2 == 1) ? w[h] : 0.5 * (w[h - 1] + w[h]);
      m.contact_standoff_m = w[(w.size() - 1) / 4];  // lower quartile
    }
  }
  // contact: within one spacing of the contact stand-off (1 dx, touching lattices, if unmeasured)
  const double standoff = std::isfinite(m.contact_standoff_m) ? m.contact_standoff_m : dx;
  const double d_contact = standoff + dx - 0.5 * dx;

  std::vector<std::pair<double, double>> sd;  // (s, d) of chip particles
  for (std::size_t i = 0; i < x.size(); ++i) {
    if (body[i] != static_cast<std::uint8_t>(cc::sph::Body::Workpiece)) continue;
    if (!(y[i] > y_min)) continue;
    const double ex = x[i] - f.tip_x, ey = y[i] - f.tip_y;
    const double d = ex * f.n_x + ey * f.n_y;
    if (!(d >= d_min)) continue;
    if (std::isfinite(r2max) && !(ex * ex + ey * ey <= r2max)) continue;
    sd.emplace_back(ex * f.r_x + ey * f.r_y, d);
  }

  m.n_chip_particles = sd.size();
  if (sd.empty()) return m;

  double s_min = sd.front().first, s_max = s_min;
  double contact = 0.0;
  for (const auto& [s, d] : sd) {
    s_min = std::min(s_min, s);
    s_max = std::max(s_max, s);
    if (d <= d_contact && s >= 0.0) contact = std::max(contact, s);
  }
  m.s_min_m = s_min;
  m.s_max_m = s_max;
  m.length_m = s_max - s_min + dx;
  m.contact_length_m = contact;

  // Thickness bins of width 2 dx along r: bin -> (min d, max d).
  const double w_bin = 2.0 * dx;
  std::map<long, std::pair<double, double>> bins;
  for (const auto& [s, d] : sd) {
    const long k = static_cast<long>(std::floor((s - s_min) / w_bin));
    auto [it, inserted] = bins.try_emplace(k, d, d);
    if (!inserted) {
      it->second.first = std::min(it->second.first, d);
      it->second.second = std::max(it->second.second, d);
    }
  }
  m.n_bins = bins.size();
  if (bins.size() >= 3) {
    std::vector<double> w;
    w.reserve(bins.size() - 2);
    auto it = std::next(bins.begin());
    const auto last = std::prev(bins.end());
    for (; it != last; ++it) w.push_back(it->second.second - it->second.first + dx);
    m.n_bins_used = w.size();
    std::sort(w.begin(), w.end());
    const std::size_t h = w.size() / 2;
    m.thickness_m = (w.size() % 2 == 1) ? w[h] : 0.5 * (w[h - 1] + w[h]);
  }
  return m;
}

ChipMetrics compute_chip_metrics(const cc::sph::Particles& p, const ChipFrame& frame,
                                 const ChipMetricOptions& options) {
  return compute_chip_metrics(p.x, p.y, p.body, frame, options);
}

}  // namespace cc::drivers
