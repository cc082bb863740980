#pragma once
// Every per-particle array of the DEM engine, in the engine's order (in a distributed run only the
// primaries held on the rank, in film order, see engine.hpp). Each array is named once, in
// for_each(), with its field (name, unit, role, whether only scenes with walls hold it, whether
// checkpoints carry it); sizing, checkpoints and their restore, the reorder of distributed runs,
// migration to another rank and the gather to rank 0 all go through that list, so that a new
// array is one member and one line there (a hand-kept list per operation is a bug that shows only
// on several ranks, or only after a resume).
#include <cstdint>
#include <stdexcept>
#include <string>
#include <tuple>
#include <type_traits>
#include <vector>

#include "filmdem/dem/wall_contact.hpp"
#include "filmdem/geometry.hpp"

namespace filmdem::dem {

// What an array holds, which decides which operations carry it.
enum class ParticleRole {
  property,  // fixed by the film and the scene, the same on every rank (permuted only)
  state,     // integrated state and history, current on the owner: migrated and gathered
  output,    // per-step results (and the list build's reference positions): gathered for files
  rank,      // this rank's bookkeeping (ownership): permuted only
};

// One array's entry in the list.
struct ParticleField {
  const char* name;
  const char* unit;
  ParticleRole role;
  bool walls_only = false;    // held only in a scene with walls (empty otherwise)
  bool checkpointed = false;  // not in the film: a checkpoint carries it as /filmdem/engine_NAME
};

struct ParticleStore {
  // state
  std::vector<Vec3> position, velocity, angular_velocity;           // m, m/s, rad/s
  std::vector<WallHistory> wall_history_lower, wall_history_upper;  // empty without walls
  std::vector<double> wall_force_lower, wall_force_upper;           // N; empty without walls
  // output
  std::vector<Vec3> force, torque;      // N, N m
  std::vector<Vec3> position_at_build;  // m, at the last neighbour-list build
  // property
  std::vector<double> radius, contact_radius;  // nominal and contact (DEM) radius, m
  std::vector<double> mass;                    // kg
  // A half kick's factors, dt / (2 m) and dt / (2 I): the velocity and spin change per unit of
  // force and torque, computed once (they are what the kicks divided out at every step, the same
  // bits) rather than four divisions per primary and step.
  std::vector<double> kick_per_force, kick_per_torque;  // s kg-1, s kg-1 m-2
  std::vector<int> size_class;                          // adhesion-table class
  std::vector<std::uint8_t> frozen;  // keeps its velocities (supports, driven parts)
  // rank
  std::vector<std::uint8_t> owned, local;  // owned: integrated here; local: owned or ghost

  // visit(array, field) for every array, in a fixed order (the order of migration and gather
  // messages: both sides walk the same list).
  template <class Visit>
  void for_each(Visit&& visit) {
    each(*this, visit);
  }
  template <class Visit>
  void for_each(Visit&& visit) const {
    each(*this, visit);
  }

  // Every array sized for n particles and zeroed (the wall arrays only with walls, else empty);
  // the engine then fills what the film and the scene give.
  void size_for(std::size_t n, bool walls) {
    for_each([&](auto& a, const ParticleField& f) {
      using T = typename std::decay_t<decltype(a)>::value_type;
      a.assign(f.walls_only && !walls ? 0 : n, zero<T>());
    });
  }

  // Moment of inertia of primary i, kg m^2: a solid sphere of its contact radius (computed where
  // it is needed, outside the steps, rather than held: the kicks use kick_per_torque).
  double inertia(std::size_t i) const {
    return 0.4 * mass[i] * contact_radius[i] * contact_radius[i];
  }

  static constexpr unsigned bit(ParticleRole r) { return 1u << static_cast<unsigned>(r); }

  // Whether array `a` holds every one of the n particles. An array either does or is empty (the
  // wall arrays of a scene without walls); any other size is a bug that would silently drop the
  // array from a migration or reorder, so it is refused.
  template <class V>
  static bool holds_every(const V& a, std::size_t n) {
    if (a.size() == n) return true;
    if (a.empty()) return false;
    throw std::logic_error("ParticleStore: an array of " + std::to_string(a.size()) +
                           " elements among arrays of " + std::to_string(n));
  }

  // Particle i's elements of the arrays with the given roles (bits of bit()), in for_each's order,
  // to put(element) / from get(element&): one message layout for both sides. Empty arrays are
  // skipped on both.
  template <class Put>
  void pack(std::size_t i, unsigned roles, Put&& put) const {
    const std::size_t n = position.size();
    for_each([&](auto& a, const ParticleField& f) {
      if ((roles & bit(f.role)) && holds_every(a, n)) put(a[i]);
    });
  }
  template <class Get>
  void unpack(std::size_t i, unsigned roles, Get&& get) {
    const std::size_t n = position.size();
    for_each([&](auto& a, const ParticleField& f) {
      if ((roles & bit(f.role)) && holds_every(a, n)) get(a[i]);
    });
  }

  // Only the arrays with the given roles sized for n particles and zeroed, the others empty (rank
  // 0's gathered film holds what the output reads, not the properties).
  void size_roles(std::size_t n, bool walls, unsigned roles) {
    for_each([&](auto& a, const ParticleField& f) {
      using T = typename std::decay_t<decltype(a)>::value_type;
      a.assign((f.walls_only && !walls) || !(roles & bit(f.role)) ? 0 : n, zero<T>());
    });
  }

  // Reorders every array: element k gets the one at from[k] (empty arrays stay empty). The
  // targets are kept between calls, one per element type, so that a reorder neither allocates
  // nor page-faults.
  void permute(const std::vector<std::uint32_t>& from) { reorder(from, nullptr, 0); }

  // Into from.size() rows from two stores: element k from this store's row from[k], or (with
  // `other_bit` set in from[k]) from `other`'s row from[k] without it. `other` holds the same
  // arrays (sized alike, walls or not).
  void remap(const std::vector<std::uint32_t>& from, const ParticleStore& other,
             std::uint32_t other_bit) {
    reorder(from, &other, other_bit);
  }
  // One zeroed row more in every array the scene holds (walls-only arrays only with walls).
  void append_row(bool walls) {
    for_each([&](auto& a, const ParticleField& f) {
      using T = typename std::decay_t<decltype(a)>::value_type;
      if (!f.walls_only || walls) a.push_back(zero<T>());
    });
  }

  // permute()'s targets: with the listed arrays, the store's only member (a test checks that the
  // arrays for_each visits and this fill the store, so that no array is left out of the list).
  using Scratch = std::tuple<std::vector<Vec3>, std::vector<double>, std::vector<int>,
                             std::vector<std::uint8_t>, std::vector<WallHistory>>;

 private:
  void reorder(const std::vector<std::uint32_t>& from, const ParticleStore* other,
               std::uint32_t other_bit) {
    std::vector<const void*> theirs;
    if (other) other->for_each([&](const auto& a, const ParticleField&) { theirs.push_back(&a); });
    const std::size_t rows = position.size(), n = from.size();
    std::size_t f = 0;
    for_each([&](auto& a, const ParticleField&) {
      using V = std::decay_t<decltype(a)>;
      const V* b = other ? static_cast<const V*>(theirs[f++]) : nullptr;  // the same member
      if (!holds_every(a, rows)) return;
      auto& out = std::get<V>(scratch_);
      out.resize(n);
      for (std::size_t k = 0; k < n; ++k)
        out[k] = (from[k] & other_bit) ? (*b)[from[k] & ~other_bit] : a[from[k]];
      a.swap(out);  // `out` now holds the old order: the target of the next array of its type
      // A target far larger than the rows (a distributed run's first build, from the whole film
      // to the rows held) is let go.
      if (out.capacity() > 2 * n + 4096) V().swap(out);
    });
  }

  template <class Self, class Visit>
  static void each(Self& s, Visit& visit) {
    using R = ParticleRole;
    visit(s.position, ParticleField{"position", "m", R::state});
    visit(s.velocity, ParticleField{"velocity", "m s-1", R::state});
    visit(s.angular_velocity, ParticleField{"angular_velocity", "s-1", R::state});
    visit(s.wall_history_lower, ParticleField{"wall_history_lower", "m, N m", R::state, true});
    visit(s.wall_history_upper, ParticleField{"wall_history_upper", "m, N m", R::state, true});
    visit(s.wall_force_lower, ParticleField{"wall_force_lower", "N", R::state, true});
    visit(s.wall_force_upper, ParticleField{"wall_force_upper", "N", R::state, true});
    visit(s.force, ParticleField{"force", "N", R::output, false, true});
    visit(s.torque, ParticleField{"torque", "N m", R::output, false, true});
    visit(s.position_at_build, ParticleField{"position_at_build", "m", R::output, false, true});
    visit(s.radius, ParticleField{"radius", "m", R::property});
    visit(s.contact_radius, ParticleField{"contact_radius", "m", R::property});
    visit(s.mass, ParticleField{"mass", "kg", R::property});
    visit(s.kick_per_force, ParticleField{"kick_per_force", "s kg-1", R::property});
    visit(s.kick_per_torque, ParticleField{"kick_per_torque", "s kg-1 m-2", R::property});
    visit(s.size_class, ParticleField{"size_class", "1", R::property});
    visit(s.frozen, ParticleField{"frozen", "1", R::property});
    visit(s.owned, ParticleField{"owned", "1", R::rank});
    visit(s.local, ParticleField{"local", "1", R::rank});
  }
  template <class T>
  static T zero() {
    if constexpr (std::is_same_v<T, Vec3>)
      return Vec3::Zero();
    else
      return T{};
  }
  Scratch scratch_;
};

}  // namespace filmdem::dem
