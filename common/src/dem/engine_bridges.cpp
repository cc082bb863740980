#include <omp.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <utility>

#include "column_domain.hpp"
#include "filmdem/dem/cpu_clones.hpp"
#include "filmdem/dem/engine.hpp"
#include "filmdem/dem/sinter_bridge_lanes.hpp"
#include "filmdem/error.hpp"
#include "filmdem/film_keys.hpp"
#include "filmdem/memory_limit.hpp"
#include "filmdem/units.hpp"

namespace filmdem::dem {

namespace {
[[gnu::always_inline]] inline void clear_bridge_loads(Vec3* force, Vec3* torque_i, Vec3* torque_j,
                                                      std::uint32_t b) {
  force[b].setZero();
  torque_i[b].setZero();
  torque_j[b].setZero();
}

// The exact break test of a bridge that the bound (bridge_may_break) let through: where a rim
// stress reaches its strength, the bridge is marked broken at time `now` at `mid` (the middle of
// its axis) with the stresses that broke it. Returns whether it broke.
[[gnu::always_inline]] inline bool break_if_strength_reached(const SinterBridgeParams& bp,
                                                             SinterBridge& br, double tension,
                                                             double now, const Vec3& mid) {
  double sigma, tau;
  bridge_stresses(bp, br, tension, sigma, tau);
  const bool normal = sigma >= bp.tensile_strength, tangential = tau >= bp.shear_strength;
  if (!(normal || tangential)) return false;
  br.status = normal ? BridgeStatus::broken_normal : BridgeStatus::broken_tangential;
  br.break_time = now;
  br.break_position = mid;
  br.break_sigma = sigma;
  br.break_tau = tau;
  return true;
}
}  // namespace

void Engine::create_bridges(const Film& input, double rmax, const InitialRows* held,
                            const Communicator* comm) {
  const double f = d_.scene.bridge.create_factor;
  std::vector<std::vector<SinterBridge>> found(d_.n);
  long long coincident = -1;
  for_pairs_within(d_.particles.position, d_.film.box, 2 * f * rmax,
                   [&](std::size_t i, std::size_t j, const Vec3& d) {
                     const double r = d.norm();
                     if (r < 1e-3 * (d_.particles.radius[i] + d_.particles.radius[j])) {
#pragma omp critical
                       coincident = (static_cast<long long>(d_.film_index(i)) << 32) |
                                    static_cast<long long>(d_.film_index(j));
                     }
                     if (held && !held->owned[i]) return;  // its owner creates it
                     if (input.aggregate[i] != input.aggregate[j]) return;
                     if (r >= f * (d_.particles.radius[i] + d_.particles.radius[j]) ||
                         r < 1e-3 * (d_.particles.radius[i] + d_.particles.radius[j]))
                       return;
                     SinterBridge b;
                     b.i = static_cast<std::int64_t>(i);
                     b.j = static_cast<std::int64_t>(j);
                     b.rest_length = r;
                     b.bridge_radius = d_.scene.bridge.radius_factor *
                                       std::min(d_.particles.radius[i], d_.particles.radius[j]);
                     found[i].push_back(b);
                   });
  if (coincident >= 0)
    throw DataError("particles " + std::to_string(coincident >> 32) + " and " +
                    std::to_string(coincident & 0xffffffff) + " sit at nearly the same centre");
  std::size_t total = 0;
  for (const auto& list : found) total += list.size();
  // Each bridge's index in the film: bridges are numbered by first primary, then second, in film
  // order; on several ranks each owned primary's first number comes from the counts of all.
  std::vector<double> first;
  if (held) {
    first.assign(d_.film_size + 1, 0.0);
    for (std::size_t i = 0; i < d_.n; ++i)
      first[d_.film_index(i) + 1] = static_cast<double>(found[i].size());
    comm->sum(first);
    for (std::size_t g = 0; g < d_.film_size; ++g) first[g + 1] += first[g];
    d_.film_bridges = static_cast<std::size_t>(first[d_.film_size]);
  } else {
    d_.film_bridges = total;
  }
  d_.bridges.state.reserve(total);  // exactly: growth by doubling would leave up to half unused
  if (held) d_.maps.bperm.reserve(total);
  for (std::size_t i = 0; i < d_.n; ++i) {
    auto& list = found[i];
    std::sort(list.begin(), list.end(),
              [](const SinterBridge& a, const SinterBridge& b) { return a.j < b.j; });
    d_.bridges.state.insert(d_.bridges.state.end(), list.begin(), list.end());
    if (held)
      for (std::size_t k = 0; k < list.size(); ++k)
        d_.maps.bperm.push_back(static_cast<std::uint32_t>(first[d_.film_index(i)]) +
                                static_cast<std::uint32_t>(k));
  }
}

// The bridge loop under any of the authors' conventions (authors_conventions.hpp), one bridge at a
// time in batches of scalar passes.
FILMDEM_CPU_CLONES void Engine::bridge_block_conventions(std::size_t lo, std::size_t hi) {
  const PeriodicImage box(d_.film.box);
  const double dt = d_.scene.dt;
  const SinterBridgeParams& bp = d_.scene.bridge;
  // Each bridge is computed by the thread that owns its first particle (the pair loop's chunk),
  // on the rank that owns it. Locals, as in the pair loop: a bridge's status is a byte, whose
  // store may alias any member.
  const Vec3 *const position = d_.particles.position.data(),
                    *const velocity = d_.particles.velocity.data(),
                    *const spin = d_.particles.angular_velocity.data();
  const double *const radius = d_.particles.radius.data(), *const contact_radius =
                                                               d_.particles.contact_radius.data();
  SinterBridge* const bridges = d_.bridges.state.data();
  const BridgeStiffness* const stiffness = d_.bridges.stiffness.data();
  Vec3 *const force = d_.bridges.force.data(), *const torque_i = d_.bridges.torque_i.data(),
              *const torque_j = d_.bridges.torque_j.data();
  const std::uint32_t* const of_i = d_.bridges.of_i.data();
  const double now = time_;
  // The bridges in batches: first each one's axis, relative velocities and, in our update, its
  // re-projected loads (sinter_bridge_reproject), then each one's increments, break test and
  // loads. One bridge's chain of square roots and divisions (its length, axis, and the two
  // re-projections' lengths) was the loop's time while each bridge ran to its end before the
  // next began (perf annotate: the samples after sqrtsd and divsd); the first part of a batch
  // gives the core independent chains to overlap. Within a bridge the operations and their
  // order are sinter_bridge_step's.
  constexpr std::uint32_t batch = 16;
  struct Axis {
    Vec3 d, n, vt, wrel;
    double r, vn, li, lj;
  };
  Axis axes[batch];
  const bool reproject_first = !bp.incremental_loads;
  const std::uint32_t q_end = d_.bridges.of_i_start[hi];
  for (std::uint32_t q0 = d_.bridges.of_i_start[lo]; q0 < q_end; q0 += batch) {
    const std::uint32_t count = std::min(batch, q_end - q0);
    for (std::uint32_t m = 0; m < count; ++m) {
      const std::uint32_t b = of_i[q0 + m];
      SinterBridge& br = bridges[b];
      if (br.status != BridgeStatus::intact) continue;
      Axis& a = axes[m];
      const std::size_t i = static_cast<std::size_t>(br.i), j = static_cast<std::size_t>(br.j);
      a.d = position[i] - position[j];
      minimum_image(a.d, box);
      a.r = a.d.norm();
      a.n = a.d / a.r;
      double Ri = radius[i], Rj = radius[j];
      a.li = a.r * Ri / (Ri + Rj);  // contact point divides r by the radii
      a.lj = a.r - a.li;
      if (bp.dem_lever_arms) {
        a.li = contact_radius[i];
        a.lj = contact_radius[j];
      }
      if (bp.dem_radii_rotation) {
        Ri = contact_radius[i];
        Rj = contact_radius[j];
      }
      const Vec3 vrel = velocity[i] - velocity[j] - (a.li * spin[i] + a.lj * spin[j]).cross(a.n);
      a.vn = vrel.dot(a.n);
      a.vt = vrel - a.vn * a.n;
      a.wrel = bp.rotation == BridgeRotation::authors ? Vec3((Ri * spin[i] - Rj * spin[j]) / a.r)
                                                      : Vec3(spin[i] - spin[j]);
      if (reproject_first) sinter_bridge_reproject(stiffness[b], br, a.n, a.r);
    }
    for (std::uint32_t m = 0; m < count; ++m) {
      const std::uint32_t b = of_i[q0 + m];
      SinterBridge& br = bridges[b];
      // A bridge without loads this step (broken, or breaking now): zero force and torques, each
      // written once (the intact ones get theirs at the end).
      auto unloaded = [&] { clear_bridge_loads(force, torque_i, torque_j, b); };
      if (br.status != BridgeStatus::intact) {
        unloaded();
        continue;
      }
      const Axis& a = axes[m];
      const std::size_t i = static_cast<std::size_t>(br.i), j = static_cast<std::size_t>(br.j);
      const Vec3& n = a.n;
      const double r = a.r;
      BridgeUpdate update;
      if (bp.twist_gap_defect && r > contact_radius[i] + contact_radius[j]) update.axial_scale = r;
      update.incremental = bp.incremental_loads;
      if (reproject_first)
        sinter_bridge_increment(stiffness[b], br, n, a.vt, a.wrel, dt, update);
      else
        sinter_bridge_step(stiffness[b], br, n, r, a.vn, a.vt, a.wrel, dt, update);
      const double tension = stiffness[b].normal * (r - br.rest_length);
      if (bp.breakable && bridge_may_break(bp, br, tension) &&
          break_if_strength_reached(bp, br, tension, now, position[j] + 0.5 * a.d) &&
          !bp.force_on_break_step) {
        unloaded();
        continue;
      }
      force[b] = br.normal_force + br.shear_force;
      const Vec3 moment = br.twist_moment + br.bend_moment;
      torque_i[b] = moment + (-a.li * n).cross(br.shear_force);
      torque_j[b] = -moment - (a.lj * n).cross(br.shear_force);
    }
  }
}

// Our bridge law (no convention of the authors' code): each batch of bridges gathered into
// SinterBridgeLanes, its step computed lane by lane in vector registers
// (sinter_bridge_lanes_step), then the loads and the state scattered back. Only the bridges whose
// bound reaches a strength (rare) take the exact break test here, one by one.
FILMDEM_CPU_CLONES void Engine::bridge_block(std::size_t lo, std::size_t hi) {
  const PeriodicImage box(d_.film.box);
  const SinterBridgeParams& bp = d_.scene.bridge;
  const Vec3 *const position = d_.particles.position.data(),
                    *const velocity = d_.particles.velocity.data(),
                    *const spin = d_.particles.angular_velocity.data();
  const double* const radius = d_.particles.radius.data();
  SinterBridge* const bridges = d_.bridges.state.data();
  const BridgeStiffness* const stiffness = d_.bridges.stiffness.data();
  Vec3 *const force = d_.bridges.force.data(), *const torque_i = d_.bridges.torque_i.data(),
              *const torque_j = d_.bridges.torque_j.data();
  const std::uint32_t* const of_i = d_.bridges.of_i.data();
  const double now = time_;
  using Lanes = SinterBridgeLanes<16>;
  Lanes lanes;
  const std::uint32_t q_end = d_.bridges.of_i_start[hi];
  for (std::uint32_t q0 = d_.bridges.of_i_start[lo]; q0 < q_end; q0 += Lanes::size) {
    const std::uint32_t count = std::min<std::uint32_t>(Lanes::size, q_end - q0);
    for (std::uint32_t m = 0; m < Lanes::size; ++m) {
      if (m >= count || bridges[of_i[q0 + m]].status != BridgeStatus::intact) {
        lanes.pad(m);
        continue;
      }
      const std::uint32_t b = of_i[q0 + m];
      const SinterBridge& br = bridges[b];
      const std::size_t i = static_cast<std::size_t>(br.i), j = static_cast<std::size_t>(br.j);
      Vec3 d = position[i] - position[j];
      minimum_image(d, box);
      lanes.set_motion(m, d, velocity[i] - velocity[j], spin[i], spin[j], radius[i], radius[j]);
      lanes.load(m, br, stiffness[b]);
    }
    sinter_bridge_lanes_step(bp, lanes, d_.scene.dt);
    for (std::uint32_t m = 0; m < count; ++m) {
      const std::uint32_t b = of_i[q0 + m];
      SinterBridge& br = bridges[b];
      bool loaded = br.status == BridgeStatus::intact;  // broken ones carry no load
      if (loaded) {
        lanes.store(m, br);
        // Breaking now: no load from this step on.
        if (bp.breakable && lanes.may_break[m] != 0 &&
            break_if_strength_reached(bp, br, lanes.tension[m], now,
                                      position[static_cast<std::size_t>(br.j)] + 0.5 * lanes.d(m)))
          loaded = false;
      }
      if (loaded) {
        force[b] = lanes.force(m);
        torque_i[b] = lanes.torque_i(m);
        torque_j[b] = lanes.torque_j(m);
      } else {
        clear_bridge_loads(force, torque_i, torque_j, b);
      }
    }
  }
}

double Engine::bridge_energy() const {
  std::vector<double> v = {d_.bridges.energy(d_.particles.owned)};
  domain_->sum(v);
  return v[0];
}

}  // namespace filmdem::dem
