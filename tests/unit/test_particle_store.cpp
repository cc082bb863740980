// ParticleStore: the one list of per-particle arrays that migration, reorder and gather walk.
#include <cstring>
#include <set>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include "check.hpp"
#include "filmdem/dem/particle_store.hpp"

using namespace filmdem;
using namespace filmdem::dem;

namespace {

// A store of n particles whose every element differs (wall arrays only with `walls`).
ParticleStore numbered(std::size_t n, bool walls) {
  ParticleStore s;
  for (std::size_t i = 0; i < n; ++i) {
    const double x = static_cast<double>(i);
    s.position.push_back(Vec3(x, x + 0.1, x + 0.2));
    s.velocity.push_back(Vec3(-x, 1, 2));
    s.angular_velocity.push_back(Vec3(3, -x, 4));
    s.force.push_back(Vec3(5, 6, x));
    s.torque.push_back(Vec3(x, 7, 8));
    s.position_at_build.push_back(Vec3(9, x, 10));
    s.radius.push_back(1 + x);
    s.contact_radius.push_back(2 + x);
    s.mass.push_back(3 + x);
    s.kick_per_force.push_back(4 + x);
    s.kick_per_torque.push_back(5 + x);
    s.size_class.push_back(static_cast<int>(i % 3));
    s.frozen.push_back(static_cast<std::uint8_t>(i % 2));
    s.owned.push_back(1);
    s.local.push_back(static_cast<std::uint8_t>(i % 2));
    if (walls) {
      s.wall_history_lower.push_back({Vec3(x, 0, 0), Vec3(0, x, 0)});
      s.wall_history_upper.push_back({Vec3(0, 0, x), Vec3(x, x, 0)});
      s.wall_force_lower.push_back(11 + x);
      s.wall_force_upper.push_back(12 + x);
    }
  }
  return s;
}

// Element i of every array with the given roles, as bytes (the layout of a migration message).
std::vector<char> packed(ParticleStore& s, std::size_t i, unsigned roles) {
  std::vector<char> bytes;
  s.pack(i, roles, [&](const auto& v) {
    const char* p = reinterpret_cast<const char*>(&v);
    bytes.insert(bytes.end(), p, p + sizeof v);
  });
  return bytes;
}

// Every array of two stores, element for element (bytes), restricted to the given roles.
bool same_arrays(ParticleStore& a, ParticleStore& b, unsigned roles) {
  std::vector<std::vector<char>> arrays_a, arrays_b;
  auto collect = [roles](std::vector<std::vector<char>>& out) {
    return [&out, roles](auto& arr, const ParticleField& f) {
      if (!(roles & ParticleStore::bit(f.role))) return;
      const char* p = reinterpret_cast<const char*>(arr.data());
      out.emplace_back(p, p + arr.size() * sizeof(arr[0]));
    };
  };
  a.for_each(collect(arrays_a));
  b.for_each(collect(arrays_b));
  return arrays_a == arrays_b;
}

const unsigned all_roles =
    ParticleStore::bit(ParticleRole::state) | ParticleStore::bit(ParticleRole::output) |
    ParticleStore::bit(ParticleRole::property) | ParticleStore::bit(ParticleRole::rank);

}  // namespace

TEST(pack_then_unpack_moves_every_array_of_the_roles_and_nothing_else) {
  for (bool walls : {false, true}) {
    ParticleStore from = numbered(6, walls), to = numbered(6, walls);
    const unsigned migrated =
        ParticleStore::bit(ParticleRole::state) | ParticleStore::bit(ParticleRole::property);
    // Particle 4 of `from` into place 1 of `to`.
    const std::vector<char> msg = packed(from, 4, migrated);
    std::size_t at = 0;
    to.unpack(1, migrated, [&](auto& v) {
      std::memcpy(static_cast<void*>(&v), msg.data() + at, sizeof v);  // trivially copyable data
      at += sizeof v;
    });
    CHECK_EQ(at, msg.size());
    // The message holds 3 Vec3 of state, 5 doubles (radius, contact radius, mass, the two kick
    // factors), an int and a byte of properties, and the wall state (2 histories, 2 forces) only
    // where the scene has walls.
    const std::size_t expect = 3 * sizeof(Vec3) + 5 * sizeof(double) + sizeof(int) + 1 +
                               (walls ? 2 * sizeof(WallHistory) + 2 * sizeof(double) : 0);
    CHECK_EQ(msg.size(), expect);
    CHECK(packed(to, 1, migrated) == packed(from, 4, migrated));
    // The output and rank arrays stay as they were.
    CHECK(to.force[1] == numbered(6, walls).force[1]);
    CHECK_EQ(static_cast<int>(to.local[1]), 1);
  }
}

TEST(permute_and_its_inverse_restore_every_array) {
  ParticleStore s = numbered(7, true);
  const ParticleStore original = numbered(7, true);
  const std::vector<std::uint32_t> from{3, 0, 6, 1, 5, 2, 4};
  std::vector<std::uint32_t> back(from.size());
  for (std::uint32_t k = 0; k < from.size(); ++k) back[from[k]] = k;
  s.permute(from);
  CHECK(s.position[0] == original.position[3]);
  CHECK_EQ(s.mass[2], original.mass[6]);
  CHECK(s.wall_history_upper[4].rolling_torque == original.wall_history_upper[5].rolling_torque);
  s.permute(back);
  ParticleStore copy = original;
  CHECK(same_arrays(s, copy, all_roles));
}

TEST(remap_from_two_stores_takes_each_row_from_where_it_is_told_in_every_array) {
  // A distributed run's list build: rows that stay (some dropped), and rows that come in from a
  // second store (arrivals, new ghosts), in a new order; every array, walls or not.
  for (bool walls : {false, true}) {
    ParticleStore s = numbered(6, walls), in = numbered(4, walls);
    for (auto& r : in.radius) r += 100;  // rows told apart from the first store's
    constexpr std::uint32_t other = 0x80000000u;
    const std::vector<std::uint32_t> from{0, 2 | other, 3, 5, 0 | other};
    const ParticleStore s0 = s, in0 = in;
    s.remap(from, in, other);
    CHECK_EQ(s.position.size(), from.size());
    for (std::size_t k = 0; k < from.size(); ++k) {
      ParticleStore a = (from[k] & other) ? in0 : s0, b = s;
      CHECK(packed(b, k, all_roles) == packed(a, from[k] & ~other, all_roles));
    }
    CHECK_EQ(s.radius[1], in0.radius[2]);
    CHECK_EQ(s.wall_force_upper.size(), walls ? from.size() : std::size_t{0});
  }
}

TEST(append_row_adds_a_zeroed_row_to_the_arrays_the_scene_holds) {
  for (bool walls : {false, true}) {
    ParticleStore s;
    s.size_for(2, walls);
    s.append_row(walls);
    s.for_each([&](const auto& a, const ParticleField& f) {
      CHECK_EQ(a.size(), f.walls_only && !walls ? std::size_t{0} : std::size_t{3});
    });
    s.mass[2] = 1;  // the row is there and writable
    CHECK_EQ(s.mass[2], 1.0);
  }
}

TEST(an_array_of_the_wrong_size_is_refused_not_skipped) {
  ParticleStore s = numbered(5, false);
  s.kick_per_force.pop_back();  // a forgotten resize
  CHECK_THROWS(packed(s, 0, ParticleStore::bit(ParticleRole::property)), std::logic_error);
  CHECK_THROWS(s.permute({0, 1, 2, 3, 4}), std::logic_error);
  // An array outside the roles packed is not looked at.
  CHECK(packed(s, 0, ParticleStore::bit(ParticleRole::state)).size() == 3 * sizeof(Vec3));
}

TEST(size_for_sizes_and_zeroes_every_listed_array_and_the_wall_arrays_only_with_walls) {
  for (bool walls : {false, true}) {
    ParticleStore s = numbered(3, true);  // other sizes and values before
    s.size_for(5, walls);
    std::set<std::string> names;
    long arrays = 0, zeroed = 0, checkpointed = 0;
    std::size_t listed_bytes = 0;
    s.for_each([&](auto& a, const ParticleField& f) {
      ++arrays;
      listed_bytes += sizeof(a);
      names.insert(f.name);
      CHECK(f.unit != nullptr && *f.unit != 0);
      CHECK_EQ(a.size(), f.walls_only && !walls ? std::size_t{0} : std::size_t{5});
      const char* p = reinterpret_cast<const char*>(a.data());
      bool zero = true;
      for (std::size_t b = 0; b < a.size() * sizeof(a[0]); ++b) zero = zero && p[b] == 0;
      zeroed += zero;
      checkpointed += f.checkpointed;
      // A checkpoint carries 3-vectors (Engine::checkpoint_state writes them as [n][3]).
      if (f.checkpointed) CHECK((std::is_same_v<std::decay_t<decltype(a)>, std::vector<Vec3>>));
    });
    // Every member is listed: the listed arrays and permute's scratch fill the store.
    CHECK_EQ(listed_bytes + sizeof(ParticleStore::Scratch), sizeof(ParticleStore));
    CHECK_EQ(zeroed, arrays);
    CHECK_EQ(static_cast<long>(names.size()), arrays);  // each named once: a dataset name each
    CHECK_EQ(checkpointed, 3L);                         // force, torque, position_at_build
  }
}
