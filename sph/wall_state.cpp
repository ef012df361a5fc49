#include "sph/wall_state.hpp"

#include <cmath>
#include <vector>

namespace cc::sph {

void extrapolate_wall_state(Particles& p, const NeighbourList& nl, KernelType kernel, double h, double K,
                            double rho0, const WallAcceleration& accel, const WallDerived& out,
                            std::vector<std::size_t>& walls) {
  constexpr auto kTool = static_cast<std::uint8_t>(Body::Tool);
  const double supp2 = 4.0 * h * h;
  if (walls.empty())
    for (std::size_t i = 0; i < p.size(); ++i)
      if (p.body[i] == kTool) walls.push_back(i);
  const long nw = static_cast<long>(walls.size());
#pragma omp parallel for schedule(static)
  for (long k = 0; k < nw; ++k) {
    const std::size_t i = walls[static_cast<std::size_t>(k)];
    double sw = 0, spw = 0, srx = 0, sry = 0;
    const std::uint32_t* nb = nl.list(i);
    const std::uint32_t nc = nl.count(i);
    for (std::uint32_t q = 0; q < nc; ++q) {
      const std::uint32_t j = nb[q];
      if (p.body[j] == kTool) continue;
      const double dx = p.x[i] - p.x[j], dy = p.y[i] - p.y[j];
      const double r2 = dx * dx + dy * dy;
      if (!(r2 < supp2)) continue;
      const double w = kernel_W(kernel, h, std::sqrt(r2));
      sw += w;
      spw += p.p[j] * w;
      srx += p.rho[j] * dx * w;
      sry += p.rho[j] * dy * w;
    }
    double ax = 0, ay = 0;
    if (sw > 0) accel(i, ax, ay);
    const double pw = extrapolated_wall_pressure(spw, sw, ax, ay, srx, sry);
    const double rho = rho0 * (1.0 + pw / K);  // inverse of p = K (rho/rho0 - 1)
    p.p[i] = pw;
    p.rho[i] = rho;
    p.sxx[i] = p.syy[i] = p.sxy[i] = p.szz[i] = 0.0;
    out.c[i] = std::sqrt(K / rho);
    out.vol[i] = p.m[i] / rho;
    out.sexx[i] = -pw;
    out.seyy[i] = -pw;
  }
}

}  // namespace cc::sph
