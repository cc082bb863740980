// The pair lanes (pair_lanes.hpp) against the pair loop's scalar form (PairTerms::evaluate_range /
// evaluate_contact / open and the load's fn n, as the loop composed them one entry at a time):
// every output bit for bit on random pairs of three sizes, touching, in range and out of range,
// for subsets of the terms, with and without the authors' lever-arm shift. The lanes run in the
// processor's vector clone here (FILMDEM_CPU_CLONES), as in the engine.
#include <cstdint>
#include <vector>

#include "cases.hpp"
#include "check.hpp"
#include "filmdem/dem/cpu_clones.hpp"
#include "filmdem/dem/pair_lanes.hpp"
#include "filmdem/dem/scene.hpp"

using check::same_bits;
using namespace filmdem;
using namespace filmdem::dem;
using Vec3 = Eigen::Vector3d;

namespace {

constexpr std::size_t lanes_size = 16;
using Lanes = PairLanes<lanes_size>;

template <unsigned E>
FILMDEM_CPU_CLONES void lanes_step(const PairTerms::Params& p, const PairSetup& s,
                                   const AdhesionTable::Lookup& t, double cut_extra, Lanes& x) {
  pair_lanes_step<E>(p, s, t, cut_extra, x);
}

struct Entry {
  Vec3 d, vi, vj, wi, wj, slip;
  double ri, rj, rci, rcj;
  int pair;
};

struct Outcome {
  bool in = false, touching = false;
  PairLoad load;
  Vec3 slip;
};

// One list entry as the pair loop computed it.
template <unsigned E>
Outcome scalar_entry(const PairTerms::Params& p, const PairSetup& s, double cut_extra, Entry e) {
  Outcome o;
  ContactHistory h{e.slip.data()};
  const double r2 = e.d.squaredNorm();
  const double contact = e.rci + e.rcj;
  const double range = std::max(e.rj + e.ri + cut_extra, contact);
  if (r2 < range * range) {
    o.in = true;
    PairGeometry g;
    g.r = std::sqrt(r2);
    g.n = e.d / g.r;
    g.pair = e.pair;
    g.gap = g.r - e.ri - e.rj;
    g.overlap = contact - g.r;
    g.rci = e.rci;
    g.rcj = e.rcj;
    PairTerms::evaluate_range<E>(p, s, g, o.load);
    if (g.overlap > 0) {
      const PairBodies bodies{e.vi, e.vj, e.wi, e.wj};
      PairTerms::evaluate_contact<E>(p, s, g, bodies, h, o.load);
      o.touching = true;
    } else {
      PairTerms::open<E>(h);
    }
    o.load.force += o.load.fn * g.n;
  } else {
    PairTerms::open<E>(h);
  }
  o.slip = e.slip;
  return o;
}

struct Counts {
  long compared = 0, differing = 0, touching = 0, in_range = 0, out = 0, slipping = 0;
};

template <unsigned E>
void compare(const Scene& scene, const AdhesionTable& table, const std::vector<double>& constants,
             double shift, Counts& c) {
  check::Xorshift uniform(77 + E);
  auto direction = [&] { return uniform.direction(); };
  const double diameters[] = {6e-9, 9e-9, 14e-9};
  const double offset = 0.075e-9, cut_extra = table.reach() + 1e-9;
  const PairSetup setup{&table, constants.data(), 5e-13, shift};
  const AdhesionTable::Lookup lookup = table.lookup();
  for (int batch = 0; batch < 300; ++batch) {
    Entry entries[lanes_size];
    Lanes x;
    for (std::size_t m = 0; m < lanes_size; ++m) {
      Entry& e = entries[m];
      const int a = static_cast<int>(3 * uniform()), b = static_cast<int>(3 * uniform());
      e.ri = diameters[a] / 2, e.rj = diameters[b] / 2;
      e.rci = e.ri + offset, e.rcj = e.rj + offset;
      e.pair = table.pair_index(table.classify(diameters[a]), table.classify(diameters[b]));
      // Centre distances from deep overlap to beyond the cut-off.
      const double r = (e.ri + e.rj) * (0.97 + 0.65 * uniform() * uniform());
      e.d = r * direction();
      e.vi = 2 * uniform() * direction(), e.vj = 2 * uniform() * direction();
      e.wi = 1e9 * uniform() * direction(), e.wj = 1e9 * uniform() * direction();
      // Slips from none to beyond the limit (slip length 0.5 nm), tangential or not.
      e.slip = m % 3 == 0 ? Vec3::Zero() : Vec3(0.8e-9 * uniform() * direction());
      x.set_pair(m, e.d, e.ri, e.rj, e.rci, e.rcj, constants[static_cast<std::size_t>(e.pair)],
                 static_cast<std::int64_t>(e.pair) * lookup.points);
      x.set_motion(m, e.vi - e.vj, e.wi, e.wj);
      x.set_slip(m, e.slip.data());
    }
    lanes_step<E>(scene.pair_terms, setup, lookup, cut_extra, x);
    for (std::size_t m = 0; m < lanes_size; ++m) {
      const Outcome o = scalar_entry<E>(scene.pair_terms, setup, cut_extra, entries[m]);
      constexpr bool sliding = (E & effect::sliding) != 0;
      bool equal = (x.in_range[m] != 0) == o.in && (x.touching[m] != 0) == o.touching &&
                   same_bits(x.force(m), o.load.force) && same_bits(x.torque_i(m), o.load.ti) &&
                   same_bits(x.torque_j(m), o.load.tj);
      if (sliding) equal = equal && same_bits(Vec3(x.slipx[m], x.slipy[m], x.slipz[m]), o.slip);
      ++c.compared;
      c.differing += !equal;
      c.touching += o.touching;
      c.in_range += o.in && !o.touching;
      c.out += !o.in;
      c.slipping += sliding && o.touching && o.slip == Vec3::Zero() && !(entries[m].slip == o.slip);
    }
  }
}

template <unsigned... E>
void compare_all(const Scene& scene, const AdhesionTable& table,
                 const std::vector<double>& constants, double shift, Counts& c) {
  (compare<E>(scene, table, constants, shift, c), ...);
}

}  // namespace

TEST(pair_lanes_give_the_pair_loops_bits) {
  const Scene scene;
  const ParticleSizes sizes;
  const AdhesionTable table(sizes, scene.capillary, scene.solvation, scene.table,
                            std::vector<double>{6e-9, 9e-9, 14e-9}, true, true);
  std::vector<double> constants;
  for (int k = 0; k < table.classes() * (table.classes() + 1) / 2; ++k)
    constants.push_back(hertz_constant(scene.params<HertzRepulsion>(), table.contact_force(k),
                                       sizes.contact_offset));
  using namespace effect;
  constexpr unsigned all = pair_effects;
  for (double shift : {0.0, 0.5}) {
    Counts c;
    compare_all<all, hertz | damping | sliding | rolling, capillary | solvation | hertz, hertz,
                capillary | solvation, hertz | sliding, hertz | rolling, hertz | damping,
                sliding | rolling, capillary | hertz | sliding, solvation | damping | rolling, 0u>(
        scene, table, constants, shift, c);
    CHECK_EQ(c.differing, 0L);
    CHECK_EQ(c.compared, 12L * 300 * static_cast<long>(lanes_size));
    // Every outcome occurs: touching, within range apart, beyond range, and contacts that slip.
    CHECK(c.touching > 5000 && c.in_range > 5000 && c.out > 5000);
    CHECK(c.slipping > 100);
  }
}
