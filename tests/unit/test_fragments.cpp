// fragments on hand-built bridge graphs.
#include "check.hpp"
#include "filmdem/error.hpp"
#include "filmdem/fragments.hpp"

using namespace filmdem;

namespace {
Film chain_film(int n) {
  Film f;
  f.box.edges = Vec3(1e-6, 1e-6, 1e-6);
  f.box.periodic = {true, true, false};
  for (int i = 0; i < n; ++i) {
    f.position.emplace_back(1e-8 * i, 0, 1e-8);
    f.radius.push_back(5e-9);
    f.aggregate.push_back(0);
    f.id.push_back(i);
  }
  return f;
}
SinterBridge bridge(int i, int j, BridgeStatus s = BridgeStatus::intact, double z = 0) {
  SinterBridge b;
  b.i = i;
  b.j = j;
  b.rest_length = 1e-8;
  b.bridge_radius = 2e-9;
  b.status = s;
  b.break_position = Vec3(0, 0, z);
  return b;
}
}  // namespace

TEST(chain_cut_in_the_middle_splits_in_two) {
  Film f = chain_film(10);
  for (int i = 0; i < 9; ++i)
    f.bridges.push_back(
        bridge(i, i + 1, i == 4 ? BridgeStatus::broken_normal : BridgeStatus::intact, 7e-9));
  const auto s = fragment_statistics(f, "chain");
  CHECK(s.sizes_before.size() == 1 && s.sizes_before[0] == 10);
  CHECK(s.sizes_after.size() == 2 && s.sizes_after[0] == 5 && s.sizes_after[1] == 5);
  CHECK(s.broken_normal == 1 && s.broken_tangential == 0 && s.bridges_initial == 9);
  CHECK(s.broken_z.size() == 1 && s.broken_z[0] == 7e-9);
  CHECK(s.median_after == 5 && s.single_fraction_after == 0);
}

TEST(ring_cut_once_stays_whole) {
  Film f = chain_film(8);
  for (int i = 0; i < 8; ++i)
    f.bridges.push_back(
        bridge(i, (i + 1) % 8, i == 3 ? BridgeStatus::broken_tangential : BridgeStatus::intact));
  const auto s = fragment_statistics(f, "ring");
  CHECK(s.sizes_after.size() == 1 && s.sizes_after[0] == 8);
  CHECK(s.broken_tangential == 1);
}

TEST(star_losing_a_leaf_leaves_a_single) {
  Film f = chain_film(6);
  for (int i = 1; i < 6; ++i)
    f.bridges.push_back(bridge(0, i, i == 5 ? BridgeStatus::broken_normal : BridgeStatus::intact));
  // A second, untouched pair of particles.
  f.position.emplace_back(5e-7, 0, 1e-8);
  f.position.emplace_back(5.1e-7, 0, 1e-8);
  for (int k = 0; k < 2; ++k) {
    f.radius.push_back(5e-9);
    f.aggregate.push_back(1);
    f.id.push_back(6 + k);
  }
  f.bridges.push_back(bridge(6, 7));
  const auto s = fragment_statistics(f, "star");
  CHECK(s.sizes_before.size() == 2);
  CHECK(s.sizes_after.size() == 3);
  CHECK_NEAR(s.single_fraction_after, 1.0 / 3.0, 1e-12);
  CHECK_NEAR(s.single_primary_fraction, 1.0 / 8.0, 1e-12);
  CHECK(s.median_before == 2 && s.median_after == 2);  // sizes {5, 1, 2} and {6, 2}: lower medians
}

TEST(film_without_bridges_is_an_error) {
  Film f = chain_film(3);
  CHECK_THROWS(fragment_statistics(f, "none"), DataError);
}
