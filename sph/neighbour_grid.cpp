#include "sph/neighbour_grid.hpp"

#include <cmath>
#include <sstream>

namespace cc::sph {

NeighbourGrid::NeighbourGrid(double xmin, double xmax, double ymin, double ymax, double cell_size)
    : NeighbourGrid(xmin, xmax, ymin, ymax, 0.0, cell_size, cell_size) {
  three_d_ = false;
}

NeighbourGrid::NeighbourGrid(double xmin, double xmax, double ymin, double ymax, double zmin, double zmax,
                             double cell_size, bool periodic_z)
    : xmin_(xmin), ymin_(ymin), zmin_(zmin), cell_(cell_size), cell_z_(cell_size), three_d_(true), periodic_z_(periodic_z) {
  if (!(cell_size > 0) || !(xmax > xmin) || !(ymax > ymin) || !(zmax > zmin))
    throw std::invalid_argument("neighbour grid: empty domain or non-positive cell size");
  const double nxd = std::ceil((xmax - xmin) / cell_size);
  const double nyd = std::ceil((ymax - ymin) / cell_size);
  const double nzd = std::ceil((zmax - zmin) / cell_size);
  if (nxd * nyd * nzd > 2.0e8) throw std::invalid_argument("neighbour grid: more than 2e8 cells");
  nx_ = static_cast<int>(std::max(1.0, nxd));
  ny_ = static_cast<int>(std::max(1.0, nyd));
  nz_ = static_cast<int>(std::max(1.0, nzd));
  if (periodic_z) {  // whole cells of height Lz / nz >= cell_size, at least 3 of them
    const double lz = zmax - zmin, layers = std::floor(lz / cell_size);
    if (!(layers >= 3.0)) {
      std::ostringstream os;
      os << "neighbour grid: periodic z needs a width of at least 3 cells of the list radius (2h + skin h): "
         << "width " << lz << " m < 3 x " << cell_size << " m = " << 3.0 * cell_size << " m";
      throw std::invalid_argument(os.str());
    }
    nz_ = static_cast<int>(layers);
    cell_z_ = lz / nz_;
  }
  start_.assign(static_cast<std::size_t>(nx_) * ny_ * nz_ + 1, 0);
}

void NeighbourGrid::build(const double* x, const double* y, const double* z, std::size_t n) {
  if (three_d_ && z == nullptr) throw std::invalid_argument("neighbour grid: a 3D grid needs z coordinates");
  if (!three_d_) z = nullptr;  // a 2D grid: one layer of cells, z not read
  cell_of_.resize(n);
  sorted_.resize(n);
  const double inv = 1.0 / cell_, inv_z = 1.0 / cell_z_;
  const double lz = period_z();
  const std::size_t ncell = static_cast<std::size_t>(nx_) * ny_ * nz_;
  std::fill(start_.begin(), start_.end(), 0u);
  for (std::size_t i = 0; i < n; ++i) {
    const double fx = (x[i] - xmin_) * inv, fy = (y[i] - ymin_) * inv;
    double fz = z != nullptr ? (z[i] - zmin_) * inv_z : 0.0;
    // periodic z: the layer of the image in [zmin, zmax) (a non-finite z stays non-finite)
    if (periodic_z_) fz = (z[i] - lz * std::floor((z[i] - zmin_) / lz) - zmin_) * inv_z;
    if (periodic_z_ && fz >= nz_) fz = 0.0;  // an image a rounding below zmax lies at zmin
    if (periodic_z_ && fz < 0.0) fz = 0.0;   //   and one a rounding below zmin at zmin
    // The negated comparisons also catch NaN coordinates.
    if (!(fx >= 0.0 && fx < nx_ && fy >= 0.0 && fy < ny_ && fz >= 0.0 && fz < nz_)) {
      std::ostringstream os;
      os << "particle " << i << " at (" << x[i] << ", " << y[i];
      if (z != nullptr) os << ", " << z[i];
      os << ") m left the neighbour grid [" << xmin_ << ", " << xmax() << "] x [" << ymin_ << ", " << ymax() << "]";
      if (z != nullptr) os << " x [" << zmin_ << ", " << zmax() << "]";
      os << " m";
      throw ParticleOutsideGrid(i, x[i], y[i], os.str());
    }
    const int c = (static_cast<int>(fz) * ny_ + static_cast<int>(fy)) * nx_ + static_cast<int>(fx);
    cell_of_[i] = c;
    ++start_[static_cast<std::size_t>(c) + 1];
  }
  for (std::size_t c = 0; c < ncell; ++c) start_[c + 1] += start_[c];
  // Stable placement: particles keep index order inside their cell.
  std::vector<std::uint32_t>& fill = fill_;
  fill.assign(start_.begin(), start_.end() - 1);
  for (std::size_t i = 0; i < n; ++i) sorted_[fill[static_cast<std::size_t>(cell_of_[i])]++] = static_cast<std::uint32_t>(i);
}

std::size_t NeighbourGrid::bytes() const {
  return start_.size() * sizeof(std::uint32_t) + cell_of_.capacity() * sizeof(int) +
         sorted_.capacity() * sizeof(std::uint32_t);
}

}  // namespace cc::sph
