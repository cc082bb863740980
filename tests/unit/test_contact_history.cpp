// Contact history as the terms declare it: a term with two history values, added outside the
// registry, gets its place in every contact slot, is carried through list builds, forgotten when
// the contact opens, written as contact-history rows to a film file and read back, and a run
// split there continues bit for bit as the unsplit run.
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include "check.hpp"
#include "filmdem/dem/neighbour_list.hpp"
#include "filmdem/dem/pair_terms.hpp"
#include "filmdem/film.hpp"
#include "filmdem/film_keys.hpp"

using namespace filmdem;
using namespace filmdem::dem;

namespace {

// Walton and Braun's (1986) hysteretic normal spring: loading k1 delta, unloading from the largest
// overlap reached k2 (delta - delta_0) with delta_0 = delta_max (1 - k1 / k2), never attractive;
// and the contact's age. Two values of history per contact: delta_max and the age.
struct WaltonBraunParams {
  double loading = 1.0;    // k1, N/m
  double unloading = 5.0;  // k2, N/m
  void declare(ParameterKeys& keys) {
    keys.add("k1", loading, "loading stiffness (N/m)");
    keys.add("k2", unloading, "unloading stiffness (N/m)");
  }
  void validate() const {
    if (!(loading > 0) || !(unloading >= loading))
      throw std::invalid_argument("walton_braun: k2 >= k1 > 0 required");
  }
};
struct WaltonBraun {
  static constexpr EffectRow effects[] = {{"walton_braun", "hysteretic normal spring"}};
  static constexpr PairReach reach = PairReach::contact;
  static constexpr bool uses_velocity = false, uses_spin = false, uses_area = false;
  static constexpr HistoryValue history[] = {{"largest_overlap", "m"}, {"contact_age", "s"}};
  using Params = WaltonBraunParams;
  static void evaluate(const Params& p, const PairSetup& s, const PairGeometry& g,
                       const PairKinematics&, ContactHistory& h, PairLoad& load) {
    double& largest = h.values[0];
    h.values[1] += s.dt;
    if (g.overlap >= largest) {
      largest = g.overlap;
      load.fn += p.loading * g.overlap;
    } else {
      const double rest = largest * (1 - p.loading / p.unloading);
      load.fn += std::max(0.0, p.unloading * (g.overlap - rest));
    }
  }
};
// Sliding friction's three values first, the toy's two after them.
using Terms = PairTermList<HertzRepulsion, SlidingFriction, WaltonBraun>;
constexpr unsigned all = Terms::all_bits;

// 27 primaries of 10 nm (contact radius 5.075 nm) on a slightly overlapping lattice, periodic in
// x and y, with random velocities and spins: contacts form, slide, open and close again.
struct Run {
  std::vector<Vec3> x, v, w;
  NeighbourList list{Terms::history_size};
  Box box;
  long step = 0;
  static constexpr double rc = 5.075e-9, radius = 5e-9, skin = 1e-9, dt = 5e-13;
  static constexpr double mass = 4230 * 4.0 / 3.0 * M_PI * rc * rc * rc,
                          inertia = 0.4 * mass * rc * rc;
  Terms::Params params;
  double hertz = 1e5;  // N / m^1.5
  PairSetup setup{nullptr, &hertz, dt, 0.0};
  long touching = 0, opened = 0;

  Run() {
    std::mt19937_64 rng(3);
    std::uniform_real_distribution<double> u(-1, 1);
    box.edges = Vec3(30.3e-9, 30.3e-9, 100e-9);
    box.periodic = {true, true, false};
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
        for (int k = 0; k < 3; ++k) {
          x.push_back(Vec3((i + 0.5) * 10.1e-9, (j + 0.5) * 10.1e-9, 30e-9 + k * 10.1e-9));
          v.push_back(Vec3(2 * u(rng), 2 * u(rng), 2 * u(rng)));
          w.push_back(Vec3(3e8 * u(rng), 3e8 * u(rng), 3e8 * u(rng)));
        }
  }
  void build() {
    const CellList cells(x, box, 2 * rc + skin);
    ThreadBlocks rows;
    std::vector<std::uint8_t> every(x.size(), 1);
    rows.make(every, 1, [](std::size_t) { return 1.0; });
    list.build(x.size(), rows, [&](std::size_t i, std::vector<std::uint32_t>& buf) {
      cells.visit_pairs_of(i, [&](std::size_t, std::size_t j, const Vec3&) {
        buf.push_back(static_cast<std::uint32_t>(j << 1) | 1u);
      });
    });
  }
  void advance(long steps) {
    for (long s = 0; s < steps; ++s, ++step) {
      if (step % 10 == 0) build();
      std::vector<Vec3> f(x.size(), Vec3::Zero()), t(x.size(), Vec3::Zero());
      for (std::size_t i = 0; i < x.size(); ++i)
        for (std::uint32_t k = list.start[i]; k < list.start[i + 1]; ++k) {
          const std::size_t j = list.partner[k];
          const std::uint32_t slot = list.slot[k];
          ContactHistory h{list.history_of(slot)};
          Vec3 d = x[i] - x[j];
          minimum_image(d, box);
          PairGeometry g;
          g.r = d.norm();
          g.n = d / g.r;
          g.rci = g.rcj = rc;
          g.gap = g.r - 2 * radius;
          g.overlap = 2 * rc - g.r;
          PairLoad load;
          const PairBodies bodies{v[i], v[j], w[i], w[j]};
          const bool was = list.in_contact[slot] != 0;
          const bool now = Terms::evaluate<all>(params, setup, g, bodies, h, load);
          list.in_contact[slot] = now;
          touching += now;
          opened += was && !now;
          const Vec3 fi = load.force + load.fn * g.n;
          f[i] += fi;
          f[j] -= fi;
          t[i] += load.ti;
          t[j] += load.tj;
        }
      for (std::size_t i = 0; i < x.size(); ++i) {
        v[i] += f[i] / mass * dt;
        w[i] += t[i] / inertia * dt;
        x[i] += v[i] * dt;
      }
    }
  }
  // What a checkpoint of this run holds: the primaries and the contact-history rows.
  Film checkpoint() const {
    Film film;
    film.box = box;
    for (std::size_t i = 0; i < x.size(); ++i) {
      film.position.push_back(x[i]);
      film.velocity.push_back(v[i]);
      film.angular_velocity.push_back(w[i]);
      film.radius.push_back(radius);
      film.aggregate.push_back(static_cast<std::int64_t>(i));
      film.id.push_back(static_cast<std::int64_t>(i) + 1);
    }
    film.step = step;
    Film::Extra rows;
    for (std::size_t i = 0; i < x.size(); ++i)
      for (std::uint32_t k = list.start[i]; k < list.start[i + 1]; ++k)
        if (list.has_history(list.slot[k]))
          list.append_row(rows.values, i, list.partner[k], list.slot[k]);
    rows.dims = {static_cast<std::int64_t>(rows.values.size() / list.row_columns()),
                 static_cast<std::int64_t>(list.row_columns())};
    rows.unit = "1";
    film.extras[key::contact_history] = rows;
    return film;
  }
  // A run continued from a checkpoint: the list built anew, the rows put into its slots.
  explicit Run(const Film& film) : Run() {
    x = film.position;
    v = film.velocity;
    w = film.angular_velocity;
    step = film.step;
    build();
    const Film::Extra& rows = film.extras.at(key::contact_history);
    const auto cols = static_cast<std::size_t>(rows.dims[1]);
    for (std::size_t r = 0; r + cols <= rows.values.size(); r += cols) {
      const ContactHistoryRow row =
          ContactHistoryRow::read(&rows.values[r], list.history_width, cols);
      const std::uint32_t s = list.slot_of(row.i, static_cast<std::uint32_t>(row.j));
      if (s != NeighbourList::no_slot) list.set_from_row(s, row);
    }
  }
};

}  // namespace

TEST(a_term_with_two_history_values_added_outside_the_registry_gets_its_place_in_each_slot) {
  static_assert(Terms::history_size == 5, "three values of slip, two of the toy term");
  static_assert(
      Terms::history_offset<SlidingFriction>() == 0 && Terms::history_offset<WaltonBraun>() == 3,
      "each term's history follows the one before it in the list");
  std::vector<std::string> names;
  Terms::for_each_history_value([&](const HistoryValue& v) { names.push_back(v.name); });
  CHECK((names ==
         std::vector<std::string>{"slip_x", "slip_y", "slip_z", "largest_overlap", "contact_age"}));
  CHECK_EQ(ContactHistoryRow::columns(Terms::history_size), std::size_t{8});
  // On a pair: loading sets delta_max and the age grows; the contact opens and both are zero.
  double slot[5] = {1e-11, 0, 0, 0, 0};
  ContactHistory h{slot};
  PairGeometry g;
  g.n = Vec3(0, 0, 1);
  g.rci = g.rcj = 5.075e-9;
  g.overlap = 0.1e-9;
  g.r = 2 * g.rci - g.overlap;
  const double C = 1e5;
  const PairSetup setup{nullptr, &C, 5e-13, 0.0};
  const Vec3 zero = Vec3::Zero();
  const PairBodies bodies{zero, zero, zero, zero};
  Terms::Params p;
  PairLoad load;
  CHECK(Terms::evaluate<all>(p, setup, g, bodies, h, load));
  CHECK(slot[3] == 0.1e-9 && slot[4] == 5e-13);
  CHECK_NEAR(load.fn, hertz_force_from_constant(C, 0.1e-9) + 1.0 * 0.1e-9, 1e-24);
  // Unloading to half the overlap: k2 (delta - delta_max (1 - k1/k2)) = 5 (0.05 - 0.08) < 0 -> 0.
  g.overlap = 0.05e-9;
  g.r = 2 * g.rci - g.overlap;
  load = PairLoad{};
  CHECK(Terms::evaluate<Terms::bits<WaltonBraun>()>(p, setup, g, bodies, h, load));
  CHECK(load.fn == 0 && slot[3] == 0.1e-9 && slot[4] == 1e-12);
  g.overlap = -0.01e-9;
  g.r = 2 * g.rci - g.overlap;
  CHECK(!Terms::evaluate<Terms::bits<WaltonBraun>()>(p, setup, g, bodies, h, load));
  CHECK(slot[3] == 0 && slot[4] == 0);
  CHECK(slot[0] == 1e-11);  // sliding is off in this set: its slip is left as it was
}

TEST(a_run_with_the_toy_term_split_at_a_checkpoint_file_continues_bit_for_bit) {
  Run whole;
  whole.advance(400);
  CHECK(whole.touching > 1000);  // contacts touched...
  CHECK(whole.opened > 5);       // ... and opened again, their history forgotten

  Run first;
  first.advance(235);  // not at a list build: the rows go into a list built for the resume
  const std::string path = "/tmp/filmdem_test_" + std::to_string(getpid()) + "_contact_history.h5";
  write_film(path, first.checkpoint());
  const Film read = read_film(path);
  std::remove(path.c_str());
  CHECK_EQ(read.extras.at(key::contact_history).dims[1], std::int64_t{8});
  CHECK(read.extras.at(key::contact_history).dims[0] > 10);
  Run second(read);
  second.advance(400 - 235);
  long differ = 0;
  for (std::size_t i = 0; i < whole.x.size(); ++i)
    differ +=
        !(whole.x[i] == second.x[i]) + !(whole.v[i] == second.v[i]) + !(whole.w[i] == second.w[i]);
  CHECK_EQ(differ, 0L);
  // Both lists were last built at step 390, from the same positions: the same slots, and every
  // history value (the contact age too, which no force reads) the same.
  CHECK(whole.list.partner == second.list.partner && whole.list.slot == second.list.slot);
  CHECK(whole.list.history == second.list.history);
  CHECK(whole.list.in_contact == second.list.in_contact);
  double oldest = 0;
  for (std::uint32_t s = 0; s < whole.list.slots(); ++s)
    oldest = std::max(oldest, whole.list.history_of(s)[4]);
  CHECK(oldest > 200 * Run::dt);  // contacts that lasted across the split
}
