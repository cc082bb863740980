#include <omp.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <utility>

#include "filmdem/dem/cpu_clones.hpp"
#include "filmdem/dem/engine.hpp"
#include "filmdem/dem/pair_lanes.hpp"
#include "filmdem/error.hpp"
#include "filmdem/film_keys.hpp"
#include "filmdem/memory_limit.hpp"
#include "filmdem/units.hpp"

namespace filmdem::dem {

template <unsigned E>
void Engine::pair_forces(BridgeBlock bridges) {
  const AdhesionTable& table = *table_;
  const PairTerms::Params& terms = d_.scene.pair_terms;
  const PairSetup setup{table_.get(), hertz_coef_.data(), d_.scene.dt,
                        d_.scene.params<SlidingFriction>().lever_arm_shift};
  d_.for_blocks([&, setup](std::size_t lo, std::size_t hi, std::size_t, int) FILMDEM_CPU_CLONES {
    // The arrays and constants the loop reads, as locals: a store through the byte array in_contact
    // may alias any object, so what the loop read through `this` or the closure would be loaded
    // again after each one.
    const PeriodicImage box(d_.film.box);
    const double cut_extra = d_.list_cut_extra;
    const Vec3 *const position = d_.particles.position.data(),
                      *const velocity = d_.particles.velocity.data(),
                      *const spin = d_.particles.angular_velocity.data();
    const double *const radius = d_.particles.radius.data(), *const contact_radius =
                                                                 d_.particles.contact_radius.data();
    const int* const size_class = d_.particles.size_class.data();
    const std::uint32_t *const start = d_.list.start.data(),
                               *const partner = d_.list.partner.data(),
                               *const slot = d_.list.slot.data();
    double* const history = d_.list.history.data();
    constexpr std::size_t width = PairTerms::history_size;
    Vec3 *const pair_force = d_.list.pair_force.data(),
                *const torque_on_j = d_.list.torque_on_j.data(),
                *const force = d_.particles.force.data(),
                *const torque = d_.particles.torque.data();
    std::uint8_t* const in_contact = d_.list.in_contact.data();
    // The chunk's list entries in batches of lanes (pair_lanes.hpp): each batch gathered (the
    // entries of consecutive rows), evaluated in vector lanes, then applied in list order: each
    // row's share of f_i and t_i summed in row order (the order compute_forces adds the other
    // rows' shares after it), each entry's force and each slot's torque on j and history stored.
    using Lanes = PairLanes<16>;
    Lanes lanes;
    const AdhesionTable::Lookup lookup = table.lookup();
    const double* const hertz_constant = setup.hertz_constant;
    constexpr bool motion = (E & (effect::damping | effect::sliding | effect::rolling)) != 0;
    constexpr bool slip = (E & effect::sliding) != 0;
    constexpr std::size_t slip_at = PairTerms::history_offset<SlidingFriction>();
    const std::uint32_t k_end = start[hi];
    std::size_t row_in = lo, row_out = lo;
    Vec3 f_row = Vec3::Zero(), t_row = Vec3::Zero();
    auto finish_row = [&] {
      force[row_out] = f_row;
      torque[row_out] = t_row;
      f_row.setZero();
      t_row.setZero();
      ++row_out;
    };
    // Only the entries within range go into the lanes: one beyond it gets no load (its force
    // zero, its slot's torque zero and history forgotten) here, and adds nothing to its row's sums
    // (adding +0 to a sum that started at +0 changes no bit).
    std::uint32_t lane_entry[Lanes::size];
    std::uint32_t k = start[lo];
    while (k < k_end) {
      std::uint32_t count = 0;
      for (; k < k_end && count < Lanes::size; ++k) {
        while (k >= start[row_in + 1]) ++row_in;
        const std::size_t i = row_in;
        const std::uint32_t j = partner[k], s = slot[k];
        Vec3 d = position[i] - position[j];
        minimum_image(d, box);
        const double contact = contact_radius[i] + contact_radius[j];
        const double range = std::max(radius[j] + radius[i] + cut_extra, contact);
        if (!(d.squaredNorm() < range * range)) {
          pair_force[k].setZero();
          if (s != no_slot) {
            if constexpr (slip) {
              double* const h = history + std::size_t{s} * width + slip_at;
              h[0] = h[1] = h[2] = 0.0;
            }
            torque_on_j[s].setZero();
            in_contact[s] = 0;
          }
          continue;
        }
        const std::uint32_t m = count++;
        lane_entry[m] = k;
        const int pair = table.pair_index(size_class[i], size_class[j]);
        lanes.set_pair(m, d, radius[i], radius[j], contact_radius[i], contact_radius[j],
                       hertz_constant[pair], static_cast<std::int64_t>(pair) * lookup.points);
        if constexpr (motion) {
          if (s != no_slot)
            lanes.set_motion(m, velocity[i] - velocity[j], spin[i], spin[j]);
          else
            lanes.clear_motion(m);
        }
        if constexpr (slip) {
          if (s != no_slot)
            lanes.set_slip(m, history + std::size_t{s} * width + slip_at);
          else
            lanes.clear_slip(m);
        }
      }
      if (count == 0) break;
      for (std::uint32_t m = count; m < Lanes::size; ++m) lanes.pad(m);
      pair_lanes_step<E>(terms, setup, lookup, cut_extra, lanes);
      for (std::uint32_t m = 0; m < count; ++m) {
        const std::uint32_t e = lane_entry[m];
        while (e >= start[row_out + 1]) finish_row();
        const std::size_t i = row_out;
        const std::uint32_t j = partner[e], s = slot[e];
        const bool touching = lanes.touching[m] != 0;
        if (lanes.r[m] < 1e-3 * (contact_radius[i] + contact_radius[j])) {
#pragma omp critical
          bad_pair_ = (static_cast<long long>(d_.film_index(i)) << 32) | d_.film_index(j);
          continue;
        }
        if (touching && s == no_slot) {  // cannot happen while the list is rebuilt in time
#pragma omp critical
          bad_slot_ = (static_cast<long long>(d_.film_index(i)) << 32) | d_.film_index(j);
          continue;
        }
        if constexpr (slip) {
          if (s != no_slot) {
            double* const h = history + std::size_t{s} * width + slip_at;
            h[0] = lanes.slipx[m], h[1] = lanes.slipy[m], h[2] = lanes.slipz[m];
          }
        }
        const Vec3 f = lanes.force(m);
        pair_force[e] = f;
        f_row += f;
        if (s != no_slot) {
          t_row += lanes.torque_i(m);
          torque_on_j[s] = lanes.torque_j(m);
          in_contact[s] = touching;
        }
      }
    }
    while (row_out < hi) finish_row();
    if (bridges) (this->*bridges)(lo, hi);
  });
}

template <std::size_t... I>
std::array<void (Engine::*)(Engine::BridgeBlock), sizeof...(I)> Engine::pair_table(
    std::index_sequence<I...>) {
  return {{&Engine::pair_forces<static_cast<unsigned>(I)>...}};
}

void Engine::dispatch_pair_forces(BridgeBlock bridges) {
  // One instantiation of the pair loop per subset of the pair effects (the registry's bits).
  static const auto table = pair_table(std::make_index_sequence<effect::pair_effects + 1>{});
  bad_pair_ = bad_slot_ = -1;
  (this->*table[d_.scene.effects & effect::pair_effects])(bridges);
  if (bad_slot_ >= 0)
    throw DataError("step " + std::to_string(d_.step) + ": internal error: particles " +
                    std::to_string(bad_slot_ >> 32) + " and " +
                    std::to_string(bad_slot_ & 0xffffffff) +
                    " touch without a contact slot (the neighbour list was not rebuilt in time)");
  if (bad_pair_ >= 0)
    throw DataError("step " + std::to_string(d_.step) + ": particles " +
                    std::to_string(bad_pair_ >> 32) + " and " +
                    std::to_string(bad_pair_ & 0xffffffff) + " sit at nearly the same centre");
}

namespace {

// The walls' loads on primary i, added to its force and torque sum (in the per-particle sums'
// pass: the same additions in the same order as a pass of their own after it, without a second
// pass over the forces or a second parallel region per step). Locals, as in the pair loop.
class WallLoads {
 public:
  explicit WallLoads(EngineData& d)
      : wall_(d.scene.wall),
        dt_(d.scene.dt),
        lower_(d.walls.lower),
        upper_(d.walls.upper),
        upper_speed_(d.walls.velocity),
        position_(d.particles.position.data()),
        velocity_(d.particles.velocity.data()),
        spin_(d.particles.angular_velocity.data()),
        contact_radius_(d.particles.contact_radius.data()),
        mass_(d.particles.mass.data()),
        history_lower_(d.particles.wall_history_lower.data()),
        history_upper_(d.particles.wall_history_upper.data()),
        force_lower_(d.particles.wall_force_lower.data()),
        force_upper_(d.particles.wall_force_upper.data()) {}

  // Always inlined (one_wall too), into the sums' pass and its instruction-set clones
  // (cpu_clones.hpp), which GCC would otherwise call one baseline copy from.
  [[gnu::always_inline]] inline void add(std::size_t i, Vec3& f, Vec3& t) const {
    const double R = contact_radius_[i], z = position_[i].z();
    one_wall(i, R - (z - lower_), Vec3::UnitZ(), 0.0, history_lower_[i], force_lower_[i], f, t);
    one_wall(i, R - (upper_ - z), -Vec3::UnitZ(), upper_speed_, history_upper_[i], force_upper_[i],
             f, t);
  }

 private:
  // One wall: `depth` the overlap, `nrm` the wall's normal into the film, `speed` the wall's
  // velocity along z. (Subtracting a zero velocity for the fixed wall is exact.)
  [[gnu::always_inline]] inline void one_wall(std::size_t i, double depth, const Vec3& nrm,
                                              double speed, WallHistory& h, double& fn, Vec3& f,
                                              Vec3& t) const {
    if (depth <= 0) {
      // Off the wall: history and force zero. Written only where they are not zero already:
      // most primaries never touch a wall, and clearing every one at every step was most of
      // the walls' memory traffic (112 bytes a primary).
      if (!all_bits_zero(h)) h = {};
      if (!all_bits_zero(fn)) fn = 0;
      return;
    }
    Vec3 wall_force, wall_torque;
    fn = wall_contact(wall_, contact_radius_[i], mass_[i], depth, nrm,
                      velocity_[i] - Vec3(0, 0, speed), spin_[i], dt_, h, wall_force, wall_torque);
    f += wall_force;
    t += wall_torque;
  }
  const WallParams& wall_;
  const double dt_, lower_, upper_, upper_speed_;
  const Vec3 *const position_, *const velocity_, *const spin_;
  const double *const contact_radius_, *const mass_;
  WallHistory *const history_lower_, *const history_upper_;
  double *const force_lower_, *const force_upper_;
};

}  // namespace

void Engine::compute_forces() {
  BridgeBlock bridges = nullptr;
  if (d_.scene.effects & effect::bridges)
    bridges = d_.scene.bridge.any_convention() ? &Engine::bridge_block_conventions
                                               : &Engine::bridge_block;
  dispatch_pair_forces(bridges);
  domain_->exchange_forces();
  const bool bridge_sums = !d_.bridges.state.empty() && (d_.scene.effects & effect::bridges);
  const bool walls = d_.scene.effects & effect::walls;
  d_.for_blocks([&](std::size_t lo, std::size_t hi, std::size_t, int) FILMDEM_CPU_CLONES {
    const WallLoads wall_loads(d_);
    const std::uint32_t *const by_j_start = d_.list.transposed_start.data(),
                               *const by_j = d_.list.transposed.data(),
                               *const slot = d_.list.slot.data();
    const Vec3 *const pair_force = d_.list.pair_force.data(), *const torque_on_j =
                                                                  d_.list.torque_on_j.data();
    const std::uint32_t *const of_i_start = d_.bridges.of_i_start.data(),
                               *const of_i = d_.bridges.of_i.data(),
                               *const of_j_start = d_.bridges.of_j_start.data(),
                               *const of_j = d_.bridges.of_j.data();
    const Vec3 *const bridge_force = d_.bridges.force.data(),
                      *const bridge_torque_i = d_.bridges.torque_i.data(),
                      *const bridge_torque_j = d_.bridges.torque_j.data();
    for (std::size_t i = lo; i < hi; ++i) {
      Vec3 f = d_.particles.force[i], t = d_.particles.torque[i];  // row i's pairs (pair_forces)
      for (std::uint32_t q = by_j_start[i]; q < by_j_start[i + 1]; ++q) {
        const std::uint32_t k = by_j[q];
        f -= pair_force[k];
        if (slot[k] != no_slot) t += torque_on_j[slot[k]];
      }
      if (bridge_sums) {
        for (std::uint32_t q = of_i_start[i]; q < of_i_start[i + 1]; ++q) {
          f += bridge_force[of_i[q]];
          t += bridge_torque_i[of_i[q]];
        }
        for (std::uint32_t q = of_j_start[i]; q < of_j_start[i + 1]; ++q) {
          f -= bridge_force[of_j[q]];
          t += bridge_torque_j[of_j[q]];
        }
      }
      if (drag_ > 0) {
        f -= drag_ * d_.particles.velocity[i];
        t -= drag_ * d_.particles.contact_radius[i] * d_.particles.contact_radius[i] *
             d_.particles.angular_velocity[i];
      }
      if (walls) wall_loads.add(i, f, t);
      d_.particles.force[i] = f;
      d_.particles.torque[i] = t;
    }
  });
  for (const auto& [g, fe] : external_) {
    const std::size_t i = d_.engine_index(g);
    if (i < d_.n && d_.particles.owned[i]) d_.particles.force[i] += fe;
  }
}

void Engine::set_external_force(std::size_t i, const Vec3& f) {
  for (auto& e : external_)
    if (e.first == i) {
      e.second = f;
      return;
    }
  external_.push_back({i, f});
}

}  // namespace filmdem::dem
