// The engine's pair loop against the composition it claims to run: on a small film of mixed radii
// with overlapping, nearby and distant pairs, random velocities, spins and carried contact
// history, the loop's force on every listed pair, its torque on j, the history it leaves and the
// contact flag equal PairTerms::evaluate's called here pair by pair, for every subset of the pair
// effects; the per-particle sums equal the pairs' loads summed here.
#include <cmath>
#include <map>
#include <random>
#include <utility>
#include <vector>

#include "check.hpp"
#include "dem_fixtures.hpp"
#include "filmdem/dem/adhesion_table.hpp"
#include "filmdem/film_keys.hpp"

using namespace filmdem;
using namespace filmdem::dem;

namespace {

// Without fused multiply-add the loop and this test round every operation alike: bit for bit.
// With it (FILMDEM_NATIVE on an FMA machine) the two may contract differently: a few ulps.
#ifdef __FMA__
constexpr double ulps = 1e-13;
#else
constexpr double ulps = 0;
#endif

bool same(const Vec3& a, const Vec3& b, double scale) {
  return ulps == 0 ? a == b : (a - b).norm() <= ulps * scale;
}

struct Scenario {
  Film film;
  std::map<std::pair<std::size_t, std::size_t>, Vec3> slip;  // the carried history, film indices
};

// 6 x 6 x 4 primaries of 8, 10 and 12 nm on a jittered 9.5 nm lattice, periodic in x and y.
Scenario scenario() {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1, 1);
  const double a = 9.5e-9, diameters[] = {8e-9, 10e-9, 12e-9};
  std::vector<fixtures::Sphere> sp;
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 6; ++j)
      for (int k = 0; k < 4; ++k)
        sp.push_back({Vec3((i + 0.5) * a + 1e-9 * u(rng), (j + 0.5) * a + 1e-9 * u(rng),
                           20e-9 + k * a + 1e-9 * u(rng)),
                      diameters[(i + 2 * j + k) % 3], static_cast<long>(sp.size()),
                      Vec3(0.5 * u(rng), 0.5 * u(rng), 0.5 * u(rng)),
                      Vec3(1e8 * u(rng), 1e8 * u(rng), 1e8 * u(rng))});
  Scenario s;
  s.film = fixtures::make_film(sp, 6 * a, true);
  // History rows for every pair within 2 nm of contact (the engine keeps those with a slot).
  const Scene scene;
  Film::Extra rows;
  for (std::size_t i = 0; i < sp.size(); ++i)
    for (std::size_t j = i + 1; j < sp.size(); ++j) {
      Vec3 d = s.film.position[i] - s.film.position[j];
      minimum_image(d, s.film.box);
      const double contact = 0.5 * (scene.sizes.contact_diameter(sp[i].diameter) +
                                    scene.sizes.contact_diameter(sp[j].diameter));
      if (d.norm() > contact + 2e-9) continue;
      const Vec3 slip(1e-10 * u(rng), 1e-10 * u(rng), 1e-10 * u(rng));
      s.slip[{i, j}] = slip;
      std::vector<double> row{
          static_cast<double>(i), static_cast<double>(j), slip.x(), slip.y(), slip.z(), 0.0};
      rows.values.insert(rows.values.end(), row.begin(), row.end());
    }
  rows.dims = {static_cast<std::int64_t>(rows.values.size() / 6), 6};
  rows.unit = "1";
  s.film.extras[key::contact_history] = rows;
  return s;
}

struct Tally {
  long pairs = 0, touching = 0, in_range = 0, slots = 0, differ = 0;
};

template <unsigned E>
void check_effect_set(const Scenario& sc, Tally& tally) {
  const Scene scene = fixtures::scene_with(E);
  const Engine e(sc.film, scene);
  const NeighbourList& list = e.neighbour_list();
  const Film& f = sc.film;
  const std::size_t n = f.position.size();

  // The setup the engine makes, made here from the scene.
  std::vector<double> diameters(n);
  for (std::size_t i = 0; i < n; ++i) diameters[i] = 2 * f.radius[i];
  const AdhesionTable table(scene.sizes, scene.capillary, scene.solvation, scene.table, diameters,
                            E & effect::capillary, E & effect::solvation);
  std::vector<double> hertz(static_cast<std::size_t>(table.classes() * (table.classes() + 1) / 2));
  for (std::size_t k = 0; k < hertz.size(); ++k)
    hertz[k] = hertz_constant(scene.params<HertzRepulsion>(),
                              table.contact_force(static_cast<int>(k)), scene.sizes.contact_offset);
  const PairSetup setup{&table, hertz.data(), scene.dt,
                        scene.params<SlidingFriction>().lever_arm_shift};
  const double cut_extra =
      (E & (effect::capillary | effect::solvation)) ? table.reach() : scene.sizes.contact_offset;

  std::vector<Vec3> force(n, Vec3::Zero()), torque(n, Vec3::Zero());
  double fscale = 0, tscale = 0;
  long differ = 0;
  for (std::size_t i = 0; i < n; ++i)
    for (std::uint32_t k = list.start[i]; k < list.start[i + 1]; ++k) {
      const std::size_t j = list.partner[k];
      const std::uint32_t s = list.slot[k];
      ++tally.pairs;
      const double ri = f.radius[i], rj = f.radius[j];
      const double rci = 0.5 * scene.sizes.contact_diameter(2 * ri),
                   rcj = 0.5 * scene.sizes.contact_diameter(2 * rj);
      std::vector<double> history(PairTerms::history_size, 0.0);
      if (s != NeighbourList::no_slot) {
        ++tally.slots;
        auto it = sc.slip.find({i, j});
        if (it != sc.slip.end())
          for (int c = 0; c < 3; ++c) history[static_cast<std::size_t>(c)] = it->second[c];
      }
      ContactHistory h{s == NeighbourList::no_slot ? nullptr : history.data()};
      Vec3 d = f.position[i] - f.position[j];
      minimum_image(d, f.box);
      const double contact = rci + rcj, range = std::max(ri + rj + cut_extra, contact);
      PairLoad load;
      bool touching = false;
      if (d.squaredNorm() < range * range) {
        ++tally.in_range;
        PairGeometry g;
        g.r = std::sqrt(d.squaredNorm());
        g.n = d / g.r;
        g.pair = table.pair_index(table.classify(2 * ri), table.classify(2 * rj));
        g.gap = g.r - ri - rj;
        g.overlap = contact - g.r;
        g.rci = rci;
        g.rcj = rcj;
        const PairBodies bodies{f.velocity[i], f.velocity[j], f.angular_velocity[i],
                                f.angular_velocity[j]};
        touching = PairTerms::evaluate<E>(scene.pair_terms, setup, g, bodies, h, load);
        load.force += load.fn * g.n;
      } else {
        PairTerms::open<E>(h);
      }
      tally.touching += touching;
      const double scale = load.force.norm() + load.tj.norm() + 1e-30;
      differ += !same(list.pair_force[k], load.force, scale);
      if (s != NeighbourList::no_slot) {
        differ += !same(list.torque_on_j[s], load.tj, scale);
        differ += list.in_contact[s] != touching;
        for (std::size_t v = 0; v < PairTerms::history_size; ++v)
          differ += ulps == 0 ? list.history_of(s)[v] != history[v]
                              : std::fabs(list.history_of(s)[v] - history[v]) >
                                    ulps * (std::fabs(history[v]) + 1e-30);
      } else {
        differ += !load.ti.isZero(0) || !load.tj.isZero(0);  // central forces only
      }
      force[i] += load.force;
      force[j] -= load.force;
      torque[i] += load.ti;
      torque[j] += load.tj;
      fscale = std::max(fscale, load.force.norm());
      tscale = std::max(tscale, std::max(load.ti.norm(), load.tj.norm()));
    }
  // The sums: the same loads added in another order, so to round-off.
  for (std::size_t i = 0; i < n; ++i) {
    differ += !((e.forces()[i] - force[i]).norm() <= 1e-12 * fscale);
    differ += !((e.torques()[i] - torque[i]).norm() <= 1e-12 * tscale + 1e-300);
  }
  if (differ != 0) std::printf("effect set %u: %ld values differ\n", E, differ);
  tally.differ += differ;
}

template <std::size_t... I>
void check_every_set(const Scenario& sc, Tally& tally, std::index_sequence<I...>) {
  (check_effect_set<static_cast<unsigned>(I)>(sc, tally), ...);
}

}  // namespace

TEST(the_pair_loop_computes_what_the_composition_says_for_every_effect_set) {
  const Scenario sc = scenario();
  Tally tally;
  check_every_set(sc, tally, std::make_index_sequence<effect::pair_effects + 1>{});
  CHECK_EQ(tally.differ, 0L);
  // The scene exercises each branch: pairs in contact, in range but apart, beyond the range with
  // a slot (their history forgotten), listed without a slot.
  const long sets = effect::pair_effects + 1;
  CHECK(tally.touching > 20 * sets);
  CHECK(tally.in_range > tally.touching);
  CHECK(tally.slots > tally.touching && tally.pairs > tally.slots);
  CHECK(sc.slip.size() > 50);
  std::printf(
      "%ld pairs listed, %ld with a slot, %ld in range, %ld touching over %ld effect sets; %zu "
      "carried histories\n",
      tally.pairs, tally.slots, tally.in_range, tally.touching, sets, sc.slip.size());
}
