// The pair-term registry and its composition: the effect rows and bits, one pair's load against
// the laws called one by one, the history a contact forgets when it opens, and a term added
// outside the registry (its header, a list entry and these tests are all it takes).
#include <cmath>
#include <set>
#include <string>
#include <vector>

#include "check.hpp"
#include "filmdem/dem/pair_terms.hpp"
#include "filmdem/dem/scene.hpp"

using namespace filmdem;
using namespace filmdem::dem;
using Vec3 = Eigen::Vector3d;

namespace {

// Sphere-sphere van der Waals attraction in the Derjaguin limit, F = -A R* / (6 D^2) with the
// surface separation D cut off at D_0 (Israelachvili, Intermolecular and Surface Forces, 3rd ed.,
// eq. 13.10): a stateless term written as a user would add one.
struct VanDerWaalsParams {
  double hamaker = 1e-19;    // A, J
  double cutoff = 0.165e-9;  // D_0, m
  void declare(ParameterKeys& keys) {
    keys.add("A", hamaker, "Hamaker constant (J)");
    keys.add("D0", cutoff, "separation cut-off (m)");
  }
  void validate() const {
    if (!(hamaker >= 0) || !(cutoff > 0)) throw std::invalid_argument("vdw: A >= 0, D_0 > 0");
  }
};
struct VanDerWaals {
  static constexpr EffectRow effects[] = {{"vdw", "van der Waals attraction, -A R*/(6 D^2)"}};
  static constexpr PairReach reach = PairReach::range;
  static constexpr bool uses_velocity = false, uses_spin = false, uses_area = false;
  using Params = VanDerWaalsParams;
  static void evaluate(const Params& p, const PairSetup&, const PairGeometry& g,
                       const PairKinematics&, ContactHistory&, PairLoad& load) {
    const double D = std::max(g.gap, p.cutoff);
    const double rstar = g.rci * g.rcj / (g.rci + g.rcj);
    load.fn -= p.hamaker * rstar / (6 * D * D);
  }
};
using Extended = PairTermList<HertzRepulsion, VanDerWaals>;

struct RecordedKeys final : ParameterKeys {
  std::vector<std::string> keys;
  std::string section;
  void add(const char* key, double&, const char* help) override { record(key, help); }
  void add(const char* key, int&, const char* help) override { record(key, help); }
  void add(const char* key, bool&, const char* help) override { record(key, help); }
  void record(const char* key, const char* help) {
    CHECK(help != nullptr && *help != 0);
    keys.push_back(section + "." + key);
  }
};

// A pair of 10 nm primaries (contact radii 5.075 nm) whose contact spheres overlap by delta.
PairGeometry touching_pair(double delta) {
  PairGeometry g;
  g.n = Vec3(0, 0, 1);
  g.rci = g.rcj = 5.075e-9;
  g.r = g.rci + g.rcj - delta;
  g.gap = g.r - 10e-9;
  g.overlap = delta;
  g.pair = 0;
  return g;
}

}  // namespace

TEST(effect_rows_are_the_registry_in_order_then_the_loops) {
  const auto& r = effect_registry();
  const std::vector<std::string> names{"capillary", "solvation", "hertz", "damping", "sliding",
                                       "rolling",   "bridges",   "walls", "drag"};
  CHECK(r.size() == names.size());
  std::set<unsigned> bits;
  for (std::size_t k = 0; k < r.size() && k < names.size(); ++k) {
    CHECK(r[k].name == names[k]);
    bits.insert(r[k].bit);
    CHECK(parse_effects(r[k].name) == r[k].bit);
  }
  CHECK(bits.size() == r.size());  // one bit each
  CHECK(effect::pair_effects == 0x3fu);
  CHECK(parse_effects("all") == effect::all_effects);
  CHECK(effects_to_string(effect::hertz | effect::walls) == "hertz,walls");
}

TEST(a_scene_declares_every_terms_option_keys_under_its_effect_name) {
  std::vector<std::string> keys;
  Scene scene;
  PairTerms::for_each_term(scene.pair_terms, [&](auto term, auto& p) {
    RecordedKeys k;
    k.section = decltype(term)::effects[0].name;
    p.declare(k);
    keys.insert(keys.end(), k.keys.begin(), k.keys.end());
  });
  const std::vector<std::string> expected{"hertz.stiffness_scale", "damping.g_n",   "sliding.tau_s",
                                          "sliding.slip_length",   "rolling.tau_r", "rolling.w0"};
  CHECK(keys == expected);
}

TEST(one_pairs_load_is_the_sum_of_the_laws_called_one_by_one) {
  const Scene scene;
  const ParticleSizes sizes;
  const AdhesionTable table(sizes, scene.capillary, scene.solvation, scene.table,
                            std::vector<double>{10e-9, 10e-9}, true, true);
  const double C =
      hertz_constant(scene.params<HertzRepulsion>(), table.contact_force(0), sizes.contact_offset);
  const PairSetup setup{&table, &C, 5e-13, 0.0};
  const Vec3 vi(0.3, -0.1, -0.8), vj(-0.2, 0.4, 0.5), wi(1e7, -3e7, 2e6), wj(-4e6, 1e7, 5e6);
  const PairBodies bodies{vi, vj, wi, wj};
  PairGeometry g = touching_pair(0.1e-9);
  Vec3 slip(0.05e-9, -0.02e-9, 0);
  Vec3 slip_expected = slip;
  static_assert(PairTerms::history_size == 3 && PairTerms::history_offset<SlidingFriction>() == 0,
                "the registry's history is sliding friction's slip");
  ContactHistory history{slip.data()};
  PairLoad load;
  constexpr unsigned all = effect::pair_effects;
  CHECK(PairTerms::evaluate<all>(scene.pair_terms, setup, g, bodies, history, load));

  // The same pair by hand, each law from its header.
  const double R = g.rci, reff = R / 2;
  const Vec3 n = g.n, vrel = vi - vj - (R * wi + R * wj).cross(n);
  const double vn = vrel.dot(n);
  const double area = contact_area(R, R, g.r);
  const double fn = table.force(0, g.gap) + hertz_force_from_constant(C, g.overlap) +
                    normal_damping_force(scene.params<NormalDamping>(), reff, vn);
  const Vec3 ft =
      sliding_force(scene.params<SlidingFriction>(), area, n, vrel - vn * n, 5e-13, slip_expected);
  const Vec3 m = rolling_torque(scene.params<RollingResistance>(), area, reff, n, wi - wj);
  CHECK_NEAR(load.fn, fn, 1e-12 * std::fabs(fn));
  CHECK((load.force - ft).norm() <= 1e-12 * ft.norm());
  CHECK((load.ti - ((-R * n).cross(ft) + m)).norm() <= 1e-12 * load.ti.norm());
  CHECK((load.tj - ((-R * n).cross(ft) - m)).norm() <= 1e-12 * load.tj.norm());
  CHECK((slip - slip_expected).norm() <= 1e-12 * slip.norm());
  CHECK_NEAR(g.area, area, 1e-12 * area);
}

TEST(a_disabled_term_adds_nothing_and_an_opened_contact_forgets_its_slip) {
  const Scene scene;
  const double C = 1.0;
  const PairSetup setup{nullptr, &C, 5e-13, 0.0};
  const Vec3 zero = Vec3::Zero();
  const PairBodies bodies{zero, zero, zero, zero};
  // Hertz alone on a touching pair: exactly C delta^1.5, no tangential force, no torque.
  PairGeometry g = touching_pair(0.2e-9);
  Vec3 slip(1e-10, 0, 0);
  ContactHistory history{slip.data()};
  PairLoad load;
  CHECK(PairTerms::evaluate<effect::hertz>(scene.pair_terms, setup, g, bodies, history, load));
  CHECK(load.fn == hertz_force_from_constant(C, 0.2e-9));
  CHECK(load.force.isZero(0) && load.ti.isZero(0) && load.tj.isZero(0));
  CHECK(slip.x() == 1e-10);  // sliding is off: its history is left alone
  // Apart, with sliding on: the slip resets; without a slot nothing is touched.
  g = touching_pair(-0.3e-9);
  CHECK(!PairTerms::evaluate<effect::hertz | effect::sliding>(scene.pair_terms, setup, g, bodies,
                                                              history, load));
  CHECK(slip.isZero(0));
  ContactHistory none;
  PairTerms::open<effect::sliding>(none);
}

TEST(a_term_added_outside_the_registry_gets_a_bit_keys_and_its_force_composed) {
  CHECK(Extended::bits<HertzRepulsion>() == 1u && Extended::bits<VanDerWaals>() == 2u);
  std::vector<std::string> rows;
  Extended::for_each_effect([&](const EffectRow& row, unsigned) { rows.push_back(row.name); });
  CHECK((rows == std::vector<std::string>{"hertz", "vdw"}));
  Extended::Params params;
  std::get<1>(params).hamaker = 2e-19;
  RecordedKeys k;
  k.section = "vdw";
  std::get<1>(params).declare(k);
  CHECK((k.keys == std::vector<std::string>{"vdw.A", "vdw.D0"}));

  const double C = 3e4;
  const PairSetup setup{nullptr, &C, 5e-13, 0.0};
  const Vec3 zero = Vec3::Zero();
  const PairBodies bodies{zero, zero, zero, zero};
  ContactHistory none;
  const double rstar = 5.075e-9 / 2;
  // Apart by 1 nm of nominal surface: attraction only, -A R*/(6 D^2).
  PairGeometry g = touching_pair(-1e-9 + 0.15e-9);
  PairLoad load;
  CHECK(!Extended::evaluate<3>(params, setup, g, bodies, none, load));
  const double D = g.gap;
  CHECK_NEAR(load.fn, -2e-19 * rstar / (6 * D * D), 1e-12 * 2e-19 * rstar / (6 * D * D));
  // In contact: the cut-off holds the attraction at D_0 and Hertz adds its repulsion.
  g = touching_pair(0.1e-9);
  load = PairLoad{};
  CHECK(Extended::evaluate<3>(params, setup, g, bodies, none, load));
  const double d0 = 0.165e-9;
  CHECK_NEAR(load.fn, hertz_force_from_constant(C, 0.1e-9) - 2e-19 * rstar / (6 * d0 * d0),
             1e-12 * std::fabs(load.fn));
  // Switched off (bit 1 clear), the same pair feels Hertz alone.
  load = PairLoad{};
  Extended::evaluate<1>(params, setup, g, bodies, none, load);
  CHECK(load.fn == hertz_force_from_constant(C, 0.1e-9));
}
