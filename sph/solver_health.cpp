// The health checks of a run (docs/numerics.md §3.5): density-ratio bounds, non-finite values and
// speeds, scanned in index order per thread range, the first failing particle reported as UnstableError.
#include "sph/solver.hpp"
#include "sph/solver_internal.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <sstream>
#include <string>

#include <omp.h>

namespace cc::sph {

using namespace solver_internal;

// The checks over particles [i0, i1) in index order, up to the first failing particle: what the checks
// record (the smallest density ratio with its first particle, the largest ratio, the largest speed) as
// far as the scan got, and the failing particle and its check (fail_i < 0: none).
Solver::HealthScan Solver::health_scan(std::size_t i0, std::size_t i1) const {
  const double rho0 = mat_.rho0, sy = mat_.sigma_y;
  HealthScan r;
  for (std::size_t i = i0; i < i1; ++i) {
    if (!(finite(p_.x[i]) && finite(p_.y[i]) && finite(p_.vx[i]) && finite(p_.vy[i]) &&
          finite(p_.rho[i]) && finite(p_.p[i]) && finite(p_.sxx[i]) && finite(p_.syy[i]) &&
          finite(p_.sxy[i]) && finite(p_.szz[i]) && finite(p_.e[i]) &&
          (!three_d_ || (finite(p_.z[i]) && finite(p_.vz[i]) && finite(p_.sxz[i]) && finite(p_.syz[i]))))) {
      r.fail_i = static_cast<long>(i);
      r.fail = HealthScan::NonFinite;
      return r;
    }
    if (p_.body[i] == kTool) continue;
    const double ratio = p_.rho[i] / rho0;
    // Failed JC material (D >= 1) carries no tension, so it may expand freely: no lower density bound.
    const bool failed = !p_.damage.empty() && p_.damage[i] >= 1.0;
    if (!failed && ratio < r.min_ratio) {
      r.min_ratio = ratio;
      r.particle_min = static_cast<long>(i);
    }
    r.max_ratio = std::max(r.max_ratio, ratio);
    const bool density = (ratio < cfg_.rho_ratio_min && !failed) || ratio > cfg_.rho_ratio_max;
    if (density || std::abs(p_.sxx[i] + p_.syy[i] + p_.szz[i]) > 1e-8 * sy) {
      r.fail_i = static_cast<long>(i);
      r.fail = density ? HealthScan::Density : HealthScan::Trace;
      return r;
    }
    r.vmax = std::max(r.vmax, three_d_ ? std::hypot(p_.vx[i], p_.vy[i], p_.vz[i]) : std::hypot(p_.vx[i], p_.vy[i]));
  }
  return r;
}

// Each thread scans its range of the step (thread_range, as every other pass: it reads its own
// particles); the ranges' results are taken in range order up to the first one that failed, so the
// recorded extremes and the reported particle are those of one pass in index order that stops at the
// first failure, on any thread count.
void Solver::check_health() {
  std::vector<HealthScan>& parts = health_parts_;
#pragma omp parallel
  {
#pragma omp single
    parts.assign(static_cast<std::size_t>(omp_get_num_threads()), HealthScan{});
    // implicit barrier of single: parts is sized
    const std::pair<long, long> range = thread_range(ranges_, p_.size());
    parts[static_cast<std::size_t>(omp_get_thread_num())] =
        health_scan(static_cast<std::size_t>(range.first), static_cast<std::size_t>(range.second));
  }
  HealthScan all;
  for (const HealthScan& r : parts) {
    if (r.min_ratio < all.min_ratio) {  // strict: the first particle of the smallest ratio
      all.min_ratio = r.min_ratio;
      all.particle_min = r.particle_min;
    }
    all.max_ratio = std::max(all.max_ratio, r.max_ratio);
    all.vmax = std::max(all.vmax, r.vmax);
    if (r.fail_i >= 0) {  // the ranges after it lie beyond the first failure
      all.fail_i = r.fail_i;
      all.fail = r.fail;
      break;
    }
  }
  if (all.min_ratio < rho_ext_.min_ratio) {
    rho_ext_.min_ratio = all.min_ratio;
    rho_ext_.t_min_s = t_;
    rho_ext_.particle_min = all.particle_min;
  }
  rho_ext_.max_ratio = std::max(rho_ext_.max_ratio, all.max_ratio);
  if (all.fail_i >= 0) {
    const std::size_t i = static_cast<std::size_t>(all.fail_i);
    std::ostringstream d;
    const char* check = "NaN/Inf";
    if (all.fail == HealthScan::NonFinite) {
      d << "non-finite state";
    } else if (all.fail == HealthScan::Density) {
      check = "density ratio";
      d << "density ratio " << p_.rho[i] / mat_.rho0 << " outside [" << cfg_.rho_ratio_min << ", "
        << cfg_.rho_ratio_max << "]";
    } else {
      check = "stress trace";
      d << "deviatoric trace " << p_.sxx[i] + p_.syy[i] + p_.szz[i] << " Pa exceeds 1e-8 sigma_y";
    }
    std::ostringstream os;
    os << "health check '" << check << "' failed at step " << step_ << " (t = " << t_ << " s), particle " << i
       << " (body " << int(p_.body[i]) << ", x = " << p_.x[i] << " m, y = " << p_.y[i] << " m): " << d.str();
    throw UnstableError(check, all.fail_i, step_, os.str());
  }
  // The step must stay below twice the configured CFL number with the current speeds.
  const double courant = dt_ * (mat_.c_p_wave() + all.vmax) / h_;
  if (courant > 2.0 * cfg_.cfl + 1e-12 && cfg_.dt_override <= 0) {
    std::ostringstream os;
    os << "health check 'CFL' failed at step " << step_ << ": max |v| = " << all.vmax
       << " m/s gives a Courant number " << courant << " > 2 x cfl = " << 2.0 * cfg_.cfl;
    throw UnstableError("CFL", -1, step_, os.str());
  }
}

}  // namespace cc::sph
