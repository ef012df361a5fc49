#pragma once
// Cache-aligned storage for the particle arrays. A std::vector<double> from malloc starts 16 bytes into a
// cache line, so every 64-byte (AVX-512) load of the vectorised passes spanned two lines, and a thread range
// cut at a multiple of 16 particles still shared a line with its neighbour's range. Aligned to 128 bytes
// (a pair of lines, the adjacent-line prefetch unit) the loads stay in one line and the cuts on line-pair
// boundaries (docs/performance.md, session 9: res 20 FE 4.16 -> 4.44 M particle-steps/s on one thread, 6.65-6.78 ->
// 7.33-7.34 on two).
#include <cstddef>
#include <new>
#include <vector>

namespace cc::sph {

inline constexpr std::size_t kArrayAlignment = 128;  // bytes

template <class T>
struct AlignedAllocator {
  using value_type = T;
  AlignedAllocator() = default;
  template <class U> AlignedAllocator(const AlignedAllocator<U>&) {}
  T* allocate(std::size_t n) {
    return static_cast<T*>(::operator new(n * sizeof(T), std::align_val_t{kArrayAlignment}));
  }
  void deallocate(T* p, std::size_t) { ::operator delete(p, std::align_val_t{kArrayAlignment}); }
  template <class U> bool operator==(const AlignedAllocator<U>&) const { return true; }
};

// A per-particle array of the solver (positions, rates, ...), aligned to kArrayAlignment.
template <class T>
using AlignedVector = std::vector<T, AlignedAllocator<T>>;
using Field = AlignedVector<double>;

}  // namespace cc::sph
