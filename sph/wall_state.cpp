#include "sph/wall_state.hpp"

#include <cmath>
#include <vector>

namespace cc::sph {

void extrapolate_wall_state(const ParticleStateContext& ctx, const WallAcceleration& accel,
                            std::size_t first, std::size_t count) {
  constexpr auto kTool = static_cast<std::uint8_t>(Body::Tool);
  Particles& p = ctx.p;
  const NeighbourList& nl = ctx.neighbours;
  const KernelType kernel = ctx.kernel;
  const double h = ctx.h, K = ctx.K, rho0 = ctx.rho0;
  const double supp2 = 4.0 * h * h;
  const long nw = static_cast<long>(count);
  const bool three_d = !p.z.empty();  // 3D: r includes z; the prescribed motion is in-plane (a_z = 0)
#pragma omp parallel for schedule(static)
  for (long k = 0; k < nw; ++k) {
    const std::size_t i = first + static_cast<std::size_t>(k);
    double sw = 0, spw = 0, srx = 0, sry = 0;
    const std::uint32_t* nb = nl.list(i);
    const std::uint32_t nc = nl.count(i);
    for (std::uint32_t q = 0; q < nc; ++q) {
      const std::uint32_t j = nb[q];
      if (p.body[j] == kTool) continue;
      const double dx = p.x[i] - p.x[j], dy = p.y[i] - p.y[j];
      double r2 = dx * dx + dy * dy;
      if (three_d) {
        double dz = p.z[i] - p.z[j];
        if (ctx.lz > 0.0) dz -= ctx.lz * std::rint(dz / ctx.lz);  // periodic z: the image the list found
        r2 += dz * dz;
      }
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
    ctx.c[i] = std::sqrt(K / rho);
    ctx.vol[i] = p.m[i] / rho;
    ctx.sexx[i] = -pw;
    ctx.seyy[i] = -pw;
    if (three_d) {
      p.sxz[i] = p.syz[i] = 0.0;
      ctx.sezz[i] = -pw;
    }
  }
}

}  // namespace cc::sph
