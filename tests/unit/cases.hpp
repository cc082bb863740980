#pragma once
// What the unit tests with random cases share (test_bridge_lanes.cpp, test_pair_lanes.cpp,
// test_dem_terms.cpp): a reproducible uniform generator and exact comparisons of doubles by their
// bits (a NaN equals the same NaN, +0 differs from -0: what the engine's bitwise checks compare).
#include <Eigen/Core>
#include <cstdint>
#include <cstring>

namespace check {

// Marsaglia's xorshift64 (J. Stat. Softw. 8(14), 2003), its top 53 bits as a double in [0, 1).
class Xorshift {
 public:
  explicit Xorshift(std::uint64_t seed) : state_(seed) {}
  double operator()() {
    state_ ^= state_ << 13;
    state_ ^= state_ >> 7;
    state_ ^= state_ << 17;
    return static_cast<double>(state_ >> 11) / 9007199254740992.0;
  }
  // A direction: a random point of the cube [-0.5, 0.5)^3, normalised. It covers every
  // orientation, not evenly (the cube's corners weigh more): enough for cases, not for sampling.
  Eigen::Vector3d direction() {
    const double x = (*this)() - 0.5, y = (*this)() - 0.5, z = (*this)() - 0.5;
    return Eigen::Vector3d(x, y, z).normalized();
  }

 private:
  std::uint64_t state_;
};

inline bool same_bits(double a, double b) {
  return std::memcmp(&a, &b, sizeof a) == 0;
}
inline bool same_bits(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return same_bits(a.x(), b.x()) && same_bits(a.y(), b.y()) && same_bits(a.z(), b.z());
}

}  // namespace check
