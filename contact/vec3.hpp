#pragma once
// A minimal 3D vector for the contact laws in 3D (issue 33; plain aggregate, no allocation), with the
// operations of contact/vec2.hpp, so that a law written once for a vector type V serves both.
#include <cmath>

namespace cc::contact {

struct Vec3 {
  double x = 0.0;
  double y = 0.0;
  double z = 0.0;
};

inline Vec3 operator+(Vec3 a, Vec3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
inline Vec3 operator-(Vec3 a, Vec3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
inline Vec3 operator-(Vec3 a) { return {-a.x, -a.y, -a.z}; }
inline Vec3 operator*(double s, Vec3 a) { return {s * a.x, s * a.y, s * a.z}; }
inline Vec3 operator*(Vec3 a, double s) { return {s * a.x, s * a.y, s * a.z}; }
// dot product a.b
inline double dot(Vec3 a, Vec3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
// cross product a x b
inline Vec3 cross(Vec3 a, Vec3 b) { return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x}; }
// Euclidean length |a|
inline double norm(Vec3 a) { return std::hypot(a.x, a.y, a.z); }
// a/|a| (a must be non-zero)
inline Vec3 normalized(Vec3 a) {
  const double l = norm(a);
  return {a.x / l, a.y / l, a.z / l};
}

}  // namespace cc::contact
