#include <omp.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <utility>

#include "filmdem/dem/engine.hpp"
#include "filmdem/error.hpp"
#include "filmdem/film_keys.hpp"
#include "filmdem/memory_limit.hpp"
#include "filmdem/units.hpp"

namespace filmdem::dem {

void Engine::build_bridge_incidence() {
  // Incidence lists: bridges where a particle is first (own) or second (transposed), each in
  // bridge order.
  bridges_of_i_start_.assign(n_ + 1, 0);
  bridges_of_j_start_.assign(n_ + 1, 0);
  for (const auto& b : bridges_) {
    ++bridges_of_i_start_[b.i + 1];
    ++bridges_of_j_start_[b.j + 1];
  }
  for (std::size_t i = 0; i < n_; ++i) {
    bridges_of_i_start_[i + 1] += bridges_of_i_start_[i];
    bridges_of_j_start_[i + 1] += bridges_of_j_start_[i];
  }
  bridges_of_i_.resize(bridges_.size());
  bridges_of_j_.resize(bridges_.size());
  std::vector<std::uint32_t> fa(bridges_of_i_start_.begin(), bridges_of_i_start_.end() - 1),
      fb(bridges_of_j_start_.begin(), bridges_of_j_start_.end() - 1);
  for (std::size_t b = 0; b < bridges_.size(); ++b) {
    bridges_of_i_[fa[bridges_[b].i]++] = static_cast<std::uint32_t>(b);
    bridges_of_j_[fb[bridges_[b].j]++] = static_cast<std::uint32_t>(b);
  }
}

void Engine::create_bridges() {
  double rmax = 0;
  for (double r : particles_.radius) rmax = std::max(rmax, r);
  const double f = scene_.bridge.create_factor;
  std::vector<std::vector<SinterBridge>> found(n_);
  long long coincident = -1;
  for_pairs_within(particles_.position, film_.box, 2 * f * rmax,
                   [&](std::size_t i, std::size_t j, const Vec3& d) {
                     const double r = d.norm();
                     if (r < 1e-3 * (particles_.radius[i] + particles_.radius[j])) {
#pragma omp critical
                       coincident = (static_cast<long long>(i) << 32) | j;
                     }
                     if (film_.aggregate[i] != film_.aggregate[j]) return;
                     if (r >= f * (particles_.radius[i] + particles_.radius[j]) ||
                         r < 1e-3 * (particles_.radius[i] + particles_.radius[j]))
                       return;
                     SinterBridge b;
                     b.i = static_cast<std::int64_t>(i);
                     b.j = static_cast<std::int64_t>(j);
                     b.rest_length = r;
                     b.bridge_radius = scene_.bridge.radius_factor *
                                       std::min(particles_.radius[i], particles_.radius[j]);
                     found[i].push_back(b);
                   });
  if (coincident >= 0)
    throw DataError("particles " + std::to_string(coincident >> 32) + " and " +
                    std::to_string(coincident & 0xffffffff) + " sit at nearly the same centre");
  std::size_t total = 0;
  for (const auto& list : found) total += list.size();
  bridges_.reserve(total);  // exactly: growth by doubling would leave up to half unused
  for (auto& list : found) {
    std::sort(list.begin(), list.end(),
              [](const SinterBridge& a, const SinterBridge& b) { return a.j < b.j; });
    bridges_.insert(bridges_.end(), list.begin(), list.end());
  }
}

template <bool Conventions>
void Engine::bridge_forces() {
  const Box& box = film_.box;
  const double dt = scene_.dt;
  const SinterBridgeParams& bp = scene_.bridge;
  // Each bridge is computed by the thread that owns its first particle (see for_blocks), on the
  // rank that owns it.
  for_blocks([&](std::size_t lo, std::size_t hi, std::size_t, int) {
    // Locals, as in the pair loop: a bridge's status is a byte, whose store may alias any member.
    const Vec3 *const position = particles_.position.data(),
                      *const velocity = particles_.velocity.data(),
                      *const spin = particles_.angular_velocity.data();
    const double *const radius = particles_.radius.data(), *const contact_radius =
                                                               particles_.contact_radius.data();
    SinterBridge* const bridges = bridges_.data();
    const BridgeStiffness* const stiffness = bridge_k_.data();
    Vec3 *const force = bridge_force_.data(), *const torque_i = bridge_torque_i_.data(),
                *const torque_j = bridge_torque_j_.data();
    const std::uint32_t* const of_i = bridges_of_i_.data();
    const double now = time_;
    for (std::uint32_t q = bridges_of_i_start_[lo]; q < bridges_of_i_start_[hi]; ++q) {
      const std::uint32_t b = of_i[q];
      SinterBridge& br = bridges[b];
      force[b].setZero();
      torque_i[b].setZero();
      torque_j[b].setZero();
      if (br.status != BridgeStatus::intact) continue;
      const std::size_t i = static_cast<std::size_t>(br.i), j = static_cast<std::size_t>(br.j);
      Vec3 d = position[i] - position[j];
      minimum_image(d, box);
      const double r = d.norm();
      const Vec3 n = d / r;
      double Ri = radius[i], Rj = radius[j];
      double li = r * Ri / (Ri + Rj), lj = r - li;  // contact point divides r by the radii
      BridgeUpdate update;
      if constexpr (Conventions) {
        const double Rci = contact_radius[i], Rcj = contact_radius[j];
        if (bp.dem_lever_arms) {
          li = Rci;
          lj = Rcj;
        }
        if (bp.dem_radii_rotation) {
          Ri = Rci;
          Rj = Rcj;
        }
        if (bp.twist_gap_defect && r > Rci + Rcj) update.axial_scale = r;
        update.incremental = bp.incremental_loads;
      }
      const Vec3 vrel = velocity[i] - velocity[j] - (li * spin[i] + lj * spin[j]).cross(n);
      const double vn = vrel.dot(n);
      const Vec3 vt = vrel - vn * n;
      const Vec3 wrel = bp.rotation == BridgeRotation::authors
                            ? Vec3((Ri * spin[i] - Rj * spin[j]) / r)
                            : Vec3(spin[i] - spin[j]);
      sinter_bridge_step(stiffness[b], br, n, r, vn, vt, wrel, dt, update);
      if (bp.breakable) {
        double sigma, tau;
        bridge_stresses(bp, br, stiffness[b].normal * (r - br.rest_length), sigma, tau);
        const bool normal = sigma >= bp.tensile_strength, tangential = tau >= bp.shear_strength;
        if (normal || tangential) {
          br.status = normal ? BridgeStatus::broken_normal : BridgeStatus::broken_tangential;
          br.break_time = now;
          Vec3 mid = position[j] + 0.5 * d;
          br.break_position = mid;
          br.break_sigma = sigma;
          br.break_tau = tau;
          if (!Conventions || !bp.force_on_break_step) continue;
        }
      }
      force[b] = br.normal_force + br.shear_force;
      const Vec3 moment = br.twist_moment + br.bend_moment;
      torque_i[b] = moment + (-li * n).cross(br.shear_force);
      torque_j[b] = -moment - (lj * n).cross(br.shear_force);
    }
  });
}

double Engine::bridge_energy() const {
  double e = 0;
  for (std::size_t b = 0; b < bridges_.size() && b < bridge_k_.size(); ++b) {
    const auto& br = bridges_[b];
    if (br.status != BridgeStatus::intact || !particles_.owned[static_cast<std::size_t>(br.i)])
      continue;
    const auto& k = bridge_k_[b];
    e += 0.5 * (br.normal_force.squaredNorm() / k.normal + br.shear_force.squaredNorm() / k.shear +
                br.twist_moment.squaredNorm() / k.twist + br.bend_moment.squaredNorm() / k.bend);
  }
  std::vector<double> v = {e};
  domain_->sum(v);
  return v[0];
}

template void Engine::bridge_forces<false>();
template void Engine::bridge_forces<true>();

}  // namespace filmdem::dem
