#include "sph/sph_tool.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace cc::sph {

namespace {
constexpr std::size_t kParallelDiagnostics = 8192;  // particles from which the diagnostics pass runs in parallel
}  // namespace

SphTool::SphTool(const std::vector<double>& X, const std::vector<double>& Y, RigidMotion motion,
                 double mass, double rho0, double dx, double h, Particles& p)
    : motion_(motion), X_(X), Y_(Y), dx_(dx), h_(h) {
  if (X.size() != Y.size() || X.empty())
    throw std::invalid_argument("SphTool: needs at least one particle and equal X/Y sizes");
  first_ = p.size();
  for (std::size_t k = 0; k < X_.size(); ++k) p.add(X_[k], Y_[k], mass, rho0, Body::Tool);
  refX_ = motion_.is_rotation() ? motion_.center_x() : X_[0];
  refY_ = motion_.is_rotation() ? motion_.center_y() : Y_[0];
  build_reference_grid();
}

SphTool::SphTool(const std::vector<double>& X, const std::vector<double>& Y, const std::vector<double>& Z,
                 RigidMotion motion, double mass, double rho0, double dx, double h, Particles& p)
    : motion_(motion), X_(X), Y_(Y), three_d_(true), dx_(dx), h_(h) {
  if (X.size() != Y.size() || X.size() != Z.size() || X.empty())
    throw std::invalid_argument("SphTool: needs at least one particle and equal X/Y/Z sizes");
  if (p.z.size() != p.size()) throw std::invalid_argument("SphTool: a 3D tool needs 3D particles (added with z)");
  first_ = p.size();
  for (std::size_t k = 0; k < X_.size(); ++k) p.add(X_[k], Y_[k], Z[k], mass, rho0, Body::Tool);
  refX_ = motion_.is_rotation() ? motion_.center_x() : X_[0];
  refY_ = motion_.is_rotation() ? motion_.center_y() : Y_[0];
  build_reference_grid();
}

void SphTool::build_reference_grid() {
  const auto [xmin, xmax] = std::minmax_element(X_.begin(), X_.end());
  const auto [ymin, ymax] = std::minmax_element(Y_.begin(), Y_.end());
  gcell_ = 2.0 * h_;
  gx0_ = *xmin - gcell_;
  gy0_ = *ymin - gcell_;
  gnx_ = static_cast<int>((*xmax - gx0_) / gcell_) + 2;
  gny_ = static_cast<int>((*ymax - gy0_) / gcell_) + 2;
  std::vector<int> cell(X_.size());
  gstart_.assign(static_cast<std::size_t>(gnx_) * gny_ + 1, 0);
  for (std::size_t k = 0; k < X_.size(); ++k) {
    const int ix = static_cast<int>((X_[k] - gx0_) / gcell_), iy = static_cast<int>((Y_[k] - gy0_) / gcell_);
    cell[k] = iy * gnx_ + ix;
    ++gstart_[static_cast<std::size_t>(cell[k]) + 1];
  }
  for (std::size_t c = 1; c < gstart_.size(); ++c) gstart_[c] += gstart_[c - 1];
  std::vector<std::size_t> fill(gstart_.begin(), gstart_.end() - 1);
  gidx_.resize(X_.size());
  for (std::size_t k = 0; k < X_.size(); ++k) gidx_[fill[static_cast<std::size_t>(cell[k])]++] = k;
}

double SphTool::nearest_tool_distance(double X, double Y) const {
  const int ix = static_cast<int>(std::floor((X - gx0_) / gcell_));
  const int iy = static_cast<int>(std::floor((Y - gy0_) / gcell_));
  double best2 = std::numeric_limits<double>::infinity();
  for (int jy = std::max(0, iy - 1); jy <= std::min(gny_ - 1, iy + 1); ++jy)
    for (int jx = std::max(0, ix - 1); jx <= std::min(gnx_ - 1, ix + 1); ++jx) {
      const std::size_t c = static_cast<std::size_t>(jy) * gnx_ + jx;
      for (std::size_t k = gstart_[c]; k < gstart_[c + 1]; ++k) {
        const double dx = X - X_[gidx_[k]], dy = Y - Y_[gidx_[k]];
        best2 = std::min(best2, dx * dx + dy * dy);
      }
    }
  return std::sqrt(best2);
}

void SphTool::move_to(double t, Particles& p) {
  t_ = t;
  bxmin_ = bymin_ = std::numeric_limits<double>::infinity();
  bxmax_ = bymax_ = -std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < X_.size(); ++k) {
    const std::size_t i = first_ + k;
    motion_.place(t, X_[k], Y_[k], p.x[i], p.y[i]);
    motion_.velocity(t, p.x[i], p.y[i], p.vx[i], p.vy[i]);
    bxmin_ = std::min(bxmin_, p.x[i]);
    bxmax_ = std::max(bxmax_, p.x[i]);
    bymin_ = std::min(bymin_, p.y[i]);
    bymax_ = std::max(bymax_, p.y[i]);
  }
}

void SphTool::update_particle_state(const ParticleStateContext& ctx) {
  if (wall_state_ != ToolWallState::Extrapolated) return;  // rule A1: the solver's state stands
  extrapolate_wall_state(ctx, [this](std::size_t i, double& ax, double& ay) { particle_acceleration(i - first_, ax, ay); },
                         first_, X_.size());
}

void SphTool::particle_acceleration(std::size_t k, double& ax, double& ay) const {
  const double tau = 1e-9;
  double xp, yp, xm, ym, vxp, vyp, vxm, vym;
  motion_.place(t_ + tau, X_[k], Y_[k], xp, yp);
  motion_.place(t_ - tau, X_[k], Y_[k], xm, ym);
  motion_.velocity(t_ + tau, xp, yp, vxp, vyp);
  motion_.velocity(t_ - tau, xm, ym, vxm, vym);
  ax = (vxp - vxm) / (2.0 * tau);
  ay = (vyp - vym) / (2.0 * tau);
}

SphTool::ContactScan SphTool::contact_scan(const Particles& p, double t, std::size_t i0, std::size_t i1) const {
  const double s = 2.0 * h_;
  const double x0 = bxmin_ - s, x1 = bxmax_ + s, y0 = bymin_ - s, y1 = bymax_ + s;
  ContactScan r;
  for (std::size_t i = i0; i < i1; ++i) {
    if (p.body[i] != static_cast<std::uint8_t>(Body::Workpiece)) continue;
    if (p.x[i] < x0 || p.x[i] > x1 || p.y[i] < y0 || p.y[i] > y1) continue;
    double X, Y;
    motion_.to_reference(t, p.x[i], p.y[i], X, Y);
    const double dist = nearest_tool_distance(X, Y);
    if (dist < s) {
      ++r.contacts;
      if (p.has_temperature()) r.t_iface = std::max(r.t_iface, p.T[i]);
    }
    r.min_dist = std::min(r.min_dist, dist);
  }
  return r;
}

void SphTool::add_contribution(Particles& p, double t, double /*dt*/) {
  // Reaction: the solver's gather already gave each tool particle the sum of its pair forces with
  // non-tool neighbours; summed in index order, so the result is independent of the thread count.
  double cx, cy;
  if (motion_.is_rotation()) {
    cx = motion_.center_x();
    cy = motion_.center_y();
  } else {
    motion_.place(t, refX_, refY_, cx, cy);
  }
  double fx = 0, fy = 0, fz = 0, mz = 0, pw = 0;
  for (std::size_t k = 0; k < X_.size(); ++k) {
    const std::size_t i = first_ + k;
    const double f_x = p.m[i] * p.ax[i], f_y = p.m[i] * p.ay[i];
    fx += f_x;
    fy += f_y;
    mz += (p.x[i] - cx) * f_y - (p.y[i] - cy) * f_x;
    pw -= f_x * p.vx[i] + f_y * p.vy[i];  // work rate of the tool on the workpiece
    if (three_d_) fz += p.m[i] * p.az[i];  // (v_z = 0: no work)
  }
  fx_ = fx;
  fy_ = fy;
  fz_ = fz;
  mz_ = mz;
  power_ = pw;
  // heat (thermal modes): the flow into the tool particles, summed in index order (any thread count), and
  // the hottest of them; NaN without a temperature
  const double nan = std::numeric_limits<double>::quiet_NaN();
  double q = 0, tmax = -std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < X_.size(); ++k) {
    if (p.has_heat_flow()) q += p.qdot[first_ + k];
    if (p.has_temperature()) tmax = std::max(tmax, p.T[first_ + k]);
  }
  q_in_ = q;
  T_tool_ = p.has_temperature() ? tmax : nan;
  // Diagnostics over workpiece particles inside the tool's AABB inflated by the support (contact_scan),
  // over all particles in one pass, in parallel ranges from kParallelDiagnostics particles on (serially
  // it took ~2 % of a step at 10 600 particles on 2 threads; below, a parallel region costs more than
  // the pass). A count, a minimum and a maximum: combined exactly, whatever the split.
  const double s = 2.0 * h_;
  ToolDiagnostics d;
  const std::size_t n = p.size();
  ContactScan all;
  if (n < kParallelDiagnostics) {
    all = contact_scan(p, t, 0, n);
  } else {
#pragma omp parallel
    {
      const std::size_t parts = static_cast<std::size_t>(omp_get_num_threads());
      const std::size_t part = static_cast<std::size_t>(omp_get_thread_num());
      const ContactScan mine = contact_scan(p, t, n * part / parts, n * (part + 1) / parts);
#pragma omp critical(cc_sph_tool_scan)
      all.add(mine);
    }
  }
  d.contacts = all.contacts;
  d.min_distance_m = all.min_dist;
  if (!std::isfinite(d.min_distance_m)) d.min_distance_m = s;
  d.min_distance_m = std::min(d.min_distance_m, s);
  d.max_penetration_m = std::max(0.0, 0.5 * dx_ - d.min_distance_m);
  diag_ = d;
  T_iface_ = std::isfinite(all.t_iface) ? all.t_iface : nan;  // none within 2h, or no temperature
}

}  // namespace cc::sph
