#pragma once
// Cell-linked list over a fixed rectangular (2D) or box (3D) domain (docs/numerics.md §1.4). Cell size =
// support radius 2h, so every neighbour of a particle lies in its own or the 8 (3D: 26) surrounding cells.
// A 2D grid is the 3D one with a single layer of cells in z (nz = 1): the same cells, indices and order. Built by a stable
// counting sort, so the order of particles within a cell (and therefore every neighbour sum) is
// deterministic and independent of the thread count. A particle outside the domain is an error,
// never silently dropped.
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace cc::sph {

class ParticleOutsideGrid : public std::runtime_error {
 public:
  ParticleOutsideGrid(std::size_t particle, double x, double y, const std::string& msg)
      : std::runtime_error(msg), particle_(particle), x_(x), y_(y) {}
  std::size_t particle() const { return particle_; }
  double x() const { return x_; }
  double y() const { return y_; }

 private:
  std::size_t particle_;
  double x_, y_;
};

class NeighbourGrid {
 public:
  NeighbourGrid() = default;
  // Domain [xmin, xmax] x [ymin, ymax] [m] (2D), cell size >= support radius [m].
  NeighbourGrid(double xmin, double xmax, double ymin, double ymax, double cell_size);
  // Domain [xmin, xmax] x [ymin, ymax] x [zmin, zmax] [m] (3D). periodic_z: the domain is periodic in z with
  // period Lz = zmax - zmin (docs/numerics.md §11): nz = floor(Lz / cell_size) layers of cells of height
  // Lz / nz >= cell_size, the first and the last adjacent; nz >= 3 is required (else the three layers
  // around a particle would hold a cell twice), so Lz >= 3 cell_size, and the constructor refuses less.
  NeighbourGrid(double xmin, double xmax, double ymin, double ymax, double zmin, double zmax, double cell_size,
                bool periodic_z = false);

  // Sorts all particles into cells; throws ParticleOutsideGrid for a particle outside the domain
  // (or with a non-finite coordinate). z: the third coordinate, nullptr for a 2D grid (required for 3D).
  // Periodic z: a particle at any finite z lies in the layer of its image z - k Lz in [zmin, zmax).
  void build(const double* x, const double* y, const double* z, std::size_t n);
  void build(const double* x, const double* y, std::size_t n) { build(x, y, nullptr, n); }
  // The same for arrays of positions (any vector of doubles), n = x.size().
  template <class V> void build(const V& x, const V& y) { build(x.data(), y.data(), nullptr, x.size()); }
  template <class V> void build(const V& x, const V& y, const V& z) { build(x.data(), y.data(), z.data(), x.size()); }

  int dimension() const { return three_d_ ? 3 : 2; }
  int nx() const { return nx_; }
  int ny() const { return ny_; }
  int nz() const { return nz_; }
  double cell_size() const { return cell_; }
  double xmin() const { return xmin_; }
  double ymin() const { return ymin_; }
  double xmax() const { return xmin_ + nx_ * cell_; }
  double ymax() const { return ymin_ + ny_ * cell_; }
  double zmin() const { return zmin_; }
  double zmax() const { return zmin_ + nz_ * cell_z_; }
  // The period in z [m] (zmax - zmin) of a grid periodic in z, else 0.
  double period_z() const { return periodic_z_ ? nz_ * cell_z_ : 0.0; }
  // Cell index of particle i (valid after build).
  int cell_of(std::size_t i) const { return cell_of_[i]; }
  int cell_index(int ix, int iy, int iz = 0) const { return (iz * ny_ + iy) * nx_ + ix; }
  // Particles of cell c are sorted()[start(c) .. start(c+1)).
  std::uint32_t start(int c) const { return start_[static_cast<std::size_t>(c)]; }
  const std::vector<std::uint32_t>& sorted() const { return sorted_; }

  // Calls f(j) for every particle j in the 3x3 (3D: 3x3x3) block of cells around particle i (including i),
  // layer by layer in z, row by row in y, in the grid's order along x. Periodic z: the layers iz - 1, iz,
  // iz + 1 modulo nz, in that order (a particle j of a wrapped layer is a neighbour through its image).
  template <class F>
  void for_each_candidate(std::size_t i, F&& f) const {
    const int c = cell_of_[i];
    const int ix = c % nx_, iy = (c / nx_) % ny_, iz = c / (nx_ * ny_);
    const int x0 = ix > 0 ? ix - 1 : 0, x1 = ix + 1 < nx_ ? ix + 1 : ix;
    int layers[3], nl = 0;
    if (periodic_z_) {
      layers[0] = iz > 0 ? iz - 1 : nz_ - 1;
      layers[1] = iz;
      layers[2] = iz + 1 < nz_ ? iz + 1 : 0;
      nl = 3;
    } else {
      for (int jz = (iz > 0 ? iz - 1 : 0); jz <= (iz + 1 < nz_ ? iz + 1 : iz); ++jz) layers[nl++] = jz;
    }
    for (int l = 0; l < nl; ++l)
      for (int jy = (iy > 0 ? iy - 1 : 0); jy <= (iy + 1 < ny_ ? iy + 1 : iy); ++jy) {
        const int jz = layers[l];
        const int row = (jz * ny_ + jy) * nx_;
        const std::uint32_t b = start_[static_cast<std::size_t>(row + x0)];
        const std::uint32_t e = start_[static_cast<std::size_t>(row + x1 + 1)];
        for (std::uint32_t k = b; k < e; ++k) f(static_cast<std::size_t>(sorted_[k]));
      }
  }

  // Estimated memory in bytes for n particles (for up-front size checks).
  std::size_t bytes() const;

 private:
  double xmin_ = 0, ymin_ = 0, zmin_ = 0, cell_ = 1;
  double cell_z_ = 1;  // the cells' height in z: cell_, or Lz / nz when periodic in z
  int nx_ = 0, ny_ = 0, nz_ = 1;
  bool three_d_ = false, periodic_z_ = false;
  std::vector<int> cell_of_;
  std::vector<std::uint32_t> start_;   // size ncells + 1
  std::vector<std::uint32_t> sorted_;  // particle indices sorted by cell
  std::vector<std::uint32_t> fill_;    // scratch for the counting sort (kept to avoid allocation)
};

}  // namespace cc::sph
