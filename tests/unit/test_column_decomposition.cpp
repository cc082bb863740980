// The column decomposition of distributed runs: ownership, ghost ranks against an independent
// image-by-image distance, and load-balancing cuts against the weights they balance.
#include <algorithm>
#include <cmath>
#include <set>

#include "check.hpp"
#include "filmdem/dem/column_decomposition.hpp"
#include "filmdem/rng.hpp"

using namespace filmdem;
using namespace filmdem::dem;

namespace {
Box film_box(double lx, double ly) {
  Box b;
  b.offset = Vec3(-1e-7, 2e-7, 0);
  b.edges = Vec3(lx, ly, 1e-6);
  b.periodic = {true, true, false};
  return b;
}

// Distance from p to rank r's column over the nine periodic images (no modular arithmetic).
double image_distance(const ColumnDecomposition& d, const Box& box, const Vec3& p, int r) {
  double x0, x1, y0, y1, best = 1e300;
  d.column(r, x0, x1, y0, y1);
  for (int sx = -1; sx <= 1; ++sx)
    for (int sy = -1; sy <= 1; ++sy) {
      const double px = p.x() + sx * box.edges.x(), py = p.y() + sy * box.edges.y();
      const double dx = std::max({x0 - px, 0.0, px - x1}), dy = std::max({y0 - py, 0.0, py - y1});
      best = std::min(best, std::hypot(dx, dy));
    }
  return best;
}
}  // namespace

TEST(ranks_are_split_into_nearly_square_columns) {
  const ColumnDecomposition a(film_box(2e-6, 1e-6), 8, 4.6e-8);
  CHECK(a.px() == 4 && a.py() == 2);
  const ColumnDecomposition b(film_box(1e-6, 1e-6), 16, 4.6e-8);
  CHECK(b.px() == 4 && b.py() == 4);
  const ColumnDecomposition c(film_box(1e-6, 1e-6), 7, 4.6e-8);
  CHECK(c.ranks() == 7);
}

TEST(each_point_has_one_owner_and_the_ghost_ranks_within_reach) {
  const Box box = film_box(6e-7, 4e-7);
  const double w = 5e-8;
  ColumnDecomposition d(box, 6, w);
  CounterRng rng(11, 0, 0);
  long ghosts = 0;
  for (int k = 0; k < 4000; ++k) {
    const Vec3 p(box.offset.x() + rng.uniform() * box.edges.x(),
                 box.offset.y() + rng.uniform() * box.edges.y(), 0);
    const int o = d.owner(p);
    double x0, x1, y0, y1;
    d.column(o, x0, x1, y0, y1);
    CHECK(p.x() >= x0 && p.x() < x1 && p.y() >= y0 && p.y() < y1);
    std::vector<int> got;
    d.ghost_ranks(p, o, got);
    std::set<int> want;
    for (int r = 0; r < d.ranks(); ++r)
      if (r != o && image_distance(d, box, p, r) < w) want.insert(r);
    CHECK(std::set<int>(got.begin(), got.end()) == want);
    ghosts += static_cast<long>(got.size());
  }
  CHECK(ghosts > 100);  // the test covers points near boundaries and the seam
}

TEST(balancing_cuts_give_each_rank_its_share_of_the_weight) {
  const Box box = film_box(8e-7, 8e-7);
  ColumnDecomposition d(box, 4, 4e-8);
  // Weight piled up towards low x and high y (an uneven film).
  CounterRng rng(5, 0, 0);
  std::vector<Vec3> p(20000);
  for (auto& q : p)
    q = Vec3(box.offset.x() + std::pow(rng.uniform(), 3) * box.edges.x(),
             box.offset.y() + std::sqrt(rng.uniform()) * box.edges.y(), 0);
  std::vector<double> hx(d.x_bins(), 0.0);
  for (const auto& q : p) hx[d.x_bin(q.x())] += 1;
  d.balance_x(hx);
  std::vector<double> hy(static_cast<std::size_t>(d.px()) * d.y_bins(), 0.0);
  for (const auto& q : p)
    hy[d.slab(q.x()) * static_cast<std::size_t>(d.y_bins()) + d.y_bin(q.y())] += 1;
  d.balance_y(hy);
  std::vector<double> count(d.ranks(), 0.0);
  for (const auto& q : p) count[d.owner(q)] += 1;
  // Cuts fall on bin edges: a share can be off by about one bin of the densest column.
  for (double c : count) CHECK_REL(c, 5000.0, 0.08);
  // Uniform columns would have been far off.
  const ColumnDecomposition u(box, 4, 4e-8);
  std::vector<double> uc(4, 0.0);
  for (const auto& q : p) uc[u.owner(q)] += 1;
  CHECK(*std::max_element(uc.begin(), uc.end()) > 2 * 5000.0);
}

namespace {
// Two or more ranks under cuts that give each rank work in inverse proportion to its weight
// (equal work x weight, as balance_x/balance_y do); a rank's busy time is its work times its cost
// per unit of work. Returns the windows until the busy times agree to 1% (or `limit`).
int windows_to_balance(std::vector<double>& weight, const std::vector<double>& cost, int limit) {
  const std::size_t P = cost.size();
  for (int k = 0; k < limit; ++k) {
    double inverse = 0;
    for (double w : weight) inverse += 1 / w;
    std::vector<double> busy(P);
    for (std::size_t r = 0; r < P; ++r) busy[r] = (1 / weight[r]) / inverse * cost[r];
    const auto [lo, hi] = std::minmax_element(busy.begin(), busy.end());
    if (*hi / *lo < 1.01) return k;
    correct_rank_weights(weight, busy);
  }
  return limit;
}
}  // namespace

TEST(weights_by_time_follow_a_lasting_speed_ratio) {
  // The second rank a third slower per unit of work (as one core of the development machine in
  // its slow periods): the weights converge to the cost ratio, each window halving the error.
  std::vector<double> w{1, 1};
  const int k = windows_to_balance(w, {1.0, 4.0 / 3.0}, 50);
  CHECK(k >= 4 && k <= 6);  // log(4/3) / 2^5 < log(1.01)
  CHECK_REL(w[1] / w[0], 4.0 / 3.0, 0.01);
  CHECK_REL(w[0] + w[1], 2.0, 1e-12);  // normalised to a mean of 1
  // Four ranks of different speeds.
  std::vector<double> w4{1, 1, 1, 1};
  CHECK(windows_to_balance(w4, {1.0, 0.8, 1.5, 1.1}, 50) <= 8);
  CHECK_REL(w4[2] / w4[1], 1.5 / 0.8, 0.02);
}

TEST(weights_by_time_stay_put_when_balanced_or_unmeasured) {
  std::vector<double> w{1.2, 0.8};
  correct_rank_weights(w, {0.5, 0.5});  // equally busy: nothing to correct
  CHECK_REL(w[0], 1.2, 1e-12);
  CHECK_REL(w[1], 0.8, 1e-12);
  correct_rank_weights(w, {0.0, 0.7});  // a rank without a measurement: no change
  CHECK_REL(w[0], 1.2, 1e-12);
  // A single window 10% busier moves a weight by about 5%: damped, not chased.
  std::vector<double> u{1, 1};
  correct_rank_weights(u, {1.1, 1.0});
  CHECK_REL(u[0] / u[1], std::sqrt(1.1), 1e-12);
  // A rank 100 x slower: the fast rank's weight stays at a quarter of the mean at least.
  std::vector<double> s{1, 1};
  windows_to_balance(s, {1.0, 100.0}, 50);
  CHECK(s[0] >= 0.25 - 1e-12 && s[1] / s[0] < 8.01 && s[1] / s[0] > 7.5);
}
