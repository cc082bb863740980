#pragma once
// Small geometric helpers shared by the generators: random directions and rotations, sphere-sphere
// intersection circles, minimum-image differences.
#include <Eigen/Geometry>
#include <cmath>

#include "filmdem/film.hpp"
#include "filmdem/rng.hpp"

namespace filmdem {

inline Vec3 random_unit_vector(CounterRng& rng) {
  const double z = rng.uniform(-1.0, 1.0), phi = rng.uniform(0.0, 2 * M_PI);
  const double s = std::sqrt(std::max(0.0, 1 - z * z));
  return Vec3(s * std::cos(phi), s * std::sin(phi), z);
}

// Uniformly distributed rotation (Shoemake, Graphics Gems III, 1992).
inline Eigen::Quaterniond random_rotation(CounterRng& rng) {
  const double u1 = rng.uniform(), u2 = rng.uniform(0, 2 * M_PI), u3 = rng.uniform(0, 2 * M_PI);
  const double a = std::sqrt(1 - u1), b = std::sqrt(u1);
  return Eigen::Quaterniond(b * std::cos(u3), a * std::sin(u2), a * std::cos(u2), b * std::sin(u3));
}

// A point on the circle where sphere(c1, r1) meets sphere(c2, r2), at angle `angle` around the axis
// c1 -> c2. Returns false if the spheres do not meet.
inline bool sphere_intersection_point(const Vec3& c1, double r1, const Vec3& c2, double r2,
                                      double angle, Vec3& out) {
  const Vec3 d = c2 - c1;
  const double dist = d.norm();
  if (dist <= 0 || dist > r1 + r2 || dist < std::fabs(r1 - r2)) return false;
  const Vec3 u = d / dist;
  const double along = (dist * dist + r1 * r1 - r2 * r2) / (2 * dist);
  const double h = std::sqrt(std::max(0.0, r1 * r1 - along * along));
  const Vec3 helper = std::fabs(u.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY();
  const Vec3 v = u.cross(helper).normalized(), w = u.cross(v);
  out = c1 + along * u + h * (std::cos(angle) * v + std::sin(angle) * w);
  return true;
}

// The nearest image of a difference d of two positions inside the box (|d| < the box edge along
// a periodic axis, so one shift suffices), in place: the engine's form, a compare instead of a
// division. z is never periodic for films. PeriodicImage holds what the tests need, taken once
// per pass by the hot loops instead of loading the flag and the edge and halving it every pair
// (an open axis gets an infinite half edge, which no difference exceeds).
struct PeriodicImage {
  double edge[2], half[2];
  explicit PeriodicImage(const Box& box) {
    for (int k = 0; k < 2; ++k) {
      edge[k] = box.edges[k];
      half[k] = box.periodic[k] ? 0.5 * box.edges[k] : HUGE_VAL;
    }
  }
};
inline void minimum_image(Vec3& d, const PeriodicImage& image) {
  for (int k = 0; k < 2; ++k) {
    if (d[k] > image.half[k])
      d[k] -= image.edge[k];
    else if (d[k] < -image.half[k])
      d[k] += image.edge[k];
  }
}
inline void minimum_image(Vec3& d, const Box& box) {
  minimum_image(d, PeriodicImage(box));
}

// Minimum-image difference a - b in a box with the given periodic axes, for any a and b.
inline Vec3 minimum_image(const Vec3& a, const Vec3& b, const Box& box) {
  Vec3 d = a - b;
  for (int k = 0; k < 3; ++k)
    if (box.periodic[k]) d[k] -= box.edges[k] * std::round(d[k] / box.edges[k]);
  return d;
}

}  // namespace filmdem
