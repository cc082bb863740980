// NeighbourList: rows in increasing partner order, slots for the near pairs only, the transposed
// index, contact history carried across rebuilds for the pairs that stay; the cell search; the
// thread blocks the rows run in.
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <set>
#include <utility>
#include <vector>

#include "check.hpp"
#include "filmdem/dem/neighbour_list.hpp"

using namespace filmdem;
using namespace filmdem::dem;

namespace {

struct Pair {
  std::uint32_t i, j;
  bool near;
};

// Builds the list of n rows from explicit pairs, handed to the list in scrambled order.
void build(NeighbourList& list, std::size_t n, std::vector<Pair> pairs) {
  std::reverse(pairs.begin(), pairs.end());
  std::vector<std::uint8_t> all(n, 1);
  ThreadBlocks rows;
  rows.make(all, 1, [](std::size_t) { return 1.0; });
  list.build(n, rows, [&](std::size_t i, std::vector<std::uint32_t>& buf) {
    for (const Pair& p : pairs)
      if (p.i == i) buf.push_back((p.j << 1) | (p.near ? 1u : 0u));
  });
}

// The slot of pair (i, j), or no_slot; -1 if the pair is not listed.
long slot_of(const NeighbourList& l, std::uint32_t i, std::uint32_t j) {
  for (std::uint32_t k = l.start[i]; k < l.start[i + 1]; ++k)
    if (l.partner[k] == j)
      return l.slot[k] == NeighbourList::no_slot ? -2L : static_cast<long>(l.slot[k]);
  return -1;
}

}  // namespace

TEST(rows_are_in_increasing_partner_order_and_only_near_pairs_own_slots) {
  NeighbourList l(2);
  build(l, 5, {{0, 3, true}, {0, 1, false}, {0, 4, true}, {1, 2, true}, {3, 4, false}});
  CHECK(l.built(5));
  CHECK(std::vector<std::uint32_t>(l.start.begin(), l.start.end()) ==
        (std::vector<std::uint32_t>{0, 3, 4, 4, 5, 5}));
  CHECK(l.partner == (std::vector<std::uint32_t>{1, 3, 4, 2, 4}));
  CHECK_EQ(slot_of(l, 0, 1), -2L);
  CHECK_EQ(slot_of(l, 3, 4), -2L);
  std::set<long> slots{slot_of(l, 0, 3), slot_of(l, 0, 4), slot_of(l, 1, 2)};
  CHECK(slots == (std::set<long>{0, 1, 2}));  // three near pairs, three distinct slots
  CHECK_EQ(l.slots(), std::size_t{3});
  CHECK_EQ(l.history.size(), std::size_t{6});  // two values a slot
  CHECK_EQ(l.pair_force.size(), l.partner.size());
  CHECK_EQ(l.torque_on_j.size(), l.slots());
  CHECK_EQ(l.slot_of(0, 3), static_cast<std::uint32_t>(slot_of(l, 0, 3)));
  CHECK_EQ(l.slot_of(0, 1), NeighbourList::no_slot);  // listed, not near
  CHECK_EQ(l.slot_of(0, 2), NeighbourList::no_slot);  // not listed
}

TEST(the_transposed_index_lists_each_partners_entries_in_increasing_row) {
  NeighbourList l;
  build(l, 5, {{0, 4, true}, {2, 4, false}, {1, 4, true}, {0, 2, true}, {3, 4, true}});
  // Entries of partner 4, in rows 0, 1, 2, 3; of partner 2, row 0.
  std::vector<std::pair<std::uint32_t, std::uint32_t>> of4;
  for (std::uint32_t q = l.transposed_start[4]; q < l.transposed_start[5]; ++q) {
    const std::uint32_t k = l.transposed[q];
    const auto row = static_cast<std::uint32_t>(
        std::upper_bound(l.start.begin(), l.start.end(), k) - l.start.begin() - 1);
    of4.push_back({row, l.partner[k]});
  }
  CHECK(of4 ==
        (std::vector<std::pair<std::uint32_t, std::uint32_t>>{{0, 4}, {1, 4}, {2, 4}, {3, 4}}));
  CHECK_EQ(l.transposed_start[3] - l.transposed_start[2], 1u);
  CHECK_EQ(l.transposed_start[1] - l.transposed_start[0], 0u);
}

TEST(a_rebuild_carries_the_history_of_pairs_that_stay_near_and_drops_the_others) {
  NeighbourList l(3);
  build(l, 4, {{0, 1, true}, {0, 2, true}, {1, 3, true}});
  auto set = [&](std::uint32_t i, std::uint32_t j, Vec3 v) {
    double* h = l.history_of(static_cast<std::uint32_t>(slot_of(l, i, j)));
    for (int c = 0; c < 3; ++c) h[c] = v[c];
  };
  auto get = [&](std::uint32_t i, std::uint32_t j) {
    const double* h = l.history_of(static_cast<std::uint32_t>(slot_of(l, i, j)));
    return Vec3(h[0], h[1], h[2]);
  };
  set(0, 1, Vec3(1e-10, 0, 0));
  set(0, 2, Vec3(0, 2e-10, 0));
  set(1, 3, Vec3(0, 0, 3e-10));
  l.in_contact.assign(l.slots(), 1);
  // (0, 1) stays near, (0, 2) moves out of contact reach, (1, 3) leaves, (2, 3) arrives.
  build(l, 4, {{0, 1, true}, {0, 2, false}, {2, 3, true}});
  CHECK(get(0, 1) == Vec3(1e-10, 0, 0));
  CHECK_EQ(slot_of(l, 0, 2), -2L);
  CHECK_EQ(slot_of(l, 1, 3), -1L);
  CHECK(get(2, 3) == Vec3::Zero());
  for (std::uint8_t c : l.in_contact) CHECK_EQ(static_cast<int>(c), 0);  // starts at 0
  CHECK(l.has_history(static_cast<std::uint32_t>(slot_of(l, 0, 1))));
  CHECK(!l.has_history(static_cast<std::uint32_t>(slot_of(l, 2, 3))));
}

TEST(a_slot_written_as_a_row_and_read_back_is_the_same_history) {
  NeighbourList a(2), b(2);
  build(a, 3, {{0, 2, true}, {1, 2, true}});
  build(b, 3, {{1, 2, true}, {0, 2, true}, {0, 1, true}});
  const std::uint32_t s = a.slot_of(1, 2);
  a.history_of(s)[0] = 0.1 + 1e-17;  // not a round number: the row keeps every bit
  a.history_of(s)[1] = -3e-11;
  a.in_contact[s] = 1;
  std::vector<double> rows;
  a.append_row(rows, 1, 2, s);
  CHECK_EQ(rows.size(), a.row_columns());
  CHECK_EQ(a.row_columns(), std::size_t{5});
  const ContactHistoryRow row = ContactHistoryRow::read(rows.data(), 2, rows.size());
  CHECK(row.i == 1 && row.j == 2 && row.has_flag && row.in_contact);
  const std::uint32_t t = b.slot_of(1, 2);
  b.set_from_row(t, row);
  CHECK(b.history_of(t)[0] == a.history_of(s)[0] && b.history_of(t)[1] == -3e-11);
  CHECK_EQ(static_cast<int>(b.in_contact[t]), 1);
  // A row without the flag (older files) leaves the flag as it is.
  const ContactHistoryRow old = ContactHistoryRow::read(rows.data(), 2, rows.size() - 1);
  CHECK(!old.has_flag && !old.in_contact);
  const std::uint32_t u = b.slot_of(0, 1);
  b.set_from_row(u, old);
  CHECK_EQ(static_cast<int>(b.in_contact[u]), 0);
  CHECK(b.history_of(u)[0] == a.history_of(s)[0]);
}

TEST(the_cell_search_finds_every_pair_in_range_and_no_other) {
  // CellList::visit_in_range_of against all pairs: mixed radii (one ten times the smallest),
  // a periodic box in x and y (4 and 3 cells) with primaries on and just inside its edges, some
  // not binned. Independent expectation: the minimum-image distance of every pair, by brute
  // force, to the bit. Four films: every coordinate inside the box (runs without a wrap skip the
  // minimum image), one on the box's far edge (the same place as 0), one a rounding bins there
  // (the last double below the edge: (y - 0) / h rounds to the cell count) and one just outside
  // the box (all three keep it everywhere).
  Box box;
  box.edges = Vec3(60e-9, 45e-9, 80e-9);
  box.periodic = {true, true, false};
  std::vector<Vec3> x;
  std::vector<double> r;
  std::uint64_t state = 99;
  auto uniform = [&] {
    state ^= state << 13;
    state ^= state >> 7;
    state ^= state << 17;
    return static_cast<double>(state >> 11) / 9007199254740992.0;
  };
  for (int p = 0; p < 600; ++p) {
    x.emplace_back(uniform() * box.edges.x(), uniform() * box.edges.y(), uniform() * 30e-9);
    r.push_back(p % 37 == 0 ? 6e-9 : 0.6e-9 + 2.4e-9 * uniform());
  }
  x[1].x() = 0;
  x[2].x() = box.edges.x() * (1 - 1e-12);
  x[3].y() = box.edges.y() * (1 - 1e-12);
  x[4] = x[1] + Vec3(0, 0, 1e-9);
  std::vector<std::uint8_t> binned(x.size(), 1);
  for (std::size_t p = 5; p < x.size(); p += 7) binned[p] = 0;
  const double beyond = 1.5e-9, skin = 1e-9;
  double rmax = 0;
  for (double v : r) rmax = std::max(rmax, v);
  const PeriodicImage image(box);
  auto check_search = [&](const std::vector<Vec3>& y, bool skips_minimum_image) {
    const CellList cells(y, box, 2 * rmax + beyond + skin, binned.data(), r.data());
    CHECK(cells.skips_minimum_image() == skips_minimum_image);
    long found = 0;
    for (std::size_t i = 0; i < y.size(); ++i) {
      std::set<std::uint32_t> expected, got;
      for (std::size_t j = i + 1; j < y.size(); ++j) {
        if (!binned[j]) continue;
        Vec3 d = y[i] - y[j];
        minimum_image(d, image);
        const double range = r[i] + r[j] + beyond + skin;
        if (d.squaredNorm() < range * range) expected.insert(static_cast<std::uint32_t>(j));
      }
      cells.visit_in_range_of(i, r[i], beyond, skin, [&](std::uint32_t j, double r2) {
        Vec3 d = y[i] - y[j];
        minimum_image(d, image);
        CHECK(r2 == d.squaredNorm());
        CHECK(got.insert(j).second);  // each pair once
      });
      CHECK(got == expected);
      found += static_cast<long>(expected.size());
    }
    CHECK(found > 600);  // the test sees pairs: about 3 a primary
  };
  check_search(x, true);
  std::vector<Vec3> on_edge = x, rounded = x, outside = x;
  on_edge[2].x() = box.edges.x();  // a wrap that rounds up gives this
  check_search(on_edge, false);
  rounded[3].y() = std::nextafter(box.edges.y(), 0.0);
  check_search(rounded, false);
  outside[6].y() = -0.5e-9;
  check_search(outside, false);
}

TEST(thread_blocks_run_every_chunk_once_whoever_takes_it) {
  // ThreadBlocks::for_each: each chunk exactly once and the chunks' rows covering the masked
  // rows once each, with the first block's owner held in its first chunk until another thread
  // has helped it (from its far end), and with one thread granted for several blocks (a nested
  // region without nesting), where that thread must take all of them.
  std::vector<std::uint8_t> mask(5000, 1);
  for (std::size_t i = 700; i < 900; ++i) mask[i] = 0;  // a gap: runs of rows, as on a rank
  // With two blocks of equal work the first ends at row 2,600 (2,400 rows set): rows below
  // 2,500 lie in it.
  for (const int blocks : {1, 2, 3}) {
    ThreadBlocks rows;
    rows.make(mask, blocks, [](std::size_t) { return 1.0; });
    for (const bool nested : {false, true}) {
      std::vector<int> runs(rows.chunks(), 0), covered(mask.size(), 0);
      std::vector<int> thread_of(rows.chunks(), -1);
      int helped = 0, threads = 1;
      auto pass = [&] {
        rows.for_each([&](std::size_t lo, std::size_t hi, std::size_t c, int t) {
          if (blocks == 2 && c == 0 && t == 0 && omp_get_num_threads() >= 2) {
            // Wait for the other thread, which exists, to take a chunk of this block (at most a
            // minute: a machine that busy has other problems).
            const double until = omp_get_wtime() + 60;
            for (int seen = 0; seen == 0 && omp_get_wtime() < until;) {
#pragma omp atomic read
              seen = helped;
            }
          }
          if (t != 0 && lo < 2500) {
#pragma omp atomic write
            helped = 1;
          }
          if (lo < 2500)  // the first block's chunks take 0.2 ms each: the threads overlap there
            for (const double until = omp_get_wtime() + 2e-4; omp_get_wtime() < until;) {
            }
#pragma omp critical
          threads = std::max(threads, omp_get_num_threads());
#pragma omp atomic
          ++runs[c];
          for (std::size_t i = lo; i < hi; ++i) {
#pragma omp atomic
            ++covered[i];
          }
          thread_of[c] = t;
        });
      };
      if (nested) {
#pragma omp parallel num_threads(2)
        {
#pragma omp single
          pass();
        }
      } else {
        pass();
      }
      for (int r : runs) CHECK_EQ(r, 1);
      for (std::size_t i = 0; i < mask.size(); ++i) CHECK_EQ(covered[i], mask[i] ? 1 : 0);
      if (blocks == 2 && !nested && threads == 2) {
        // The helper took the first block's chunks from its end: its owner's chunks (if it
        // got any before the helper took them all) come first, the helper's after them.
        bool helper_seen = false, owner_after_helper = false;
        for (std::size_t c = 0; c < rows.chunks() && rows.lo(c) < 2500; ++c) {
          if (thread_of[c] != 0) helper_seen = true;
          if (thread_of[c] == 0 && helper_seen) owner_after_helper = true;
        }
        CHECK(helper_seen);
        CHECK(!owner_after_helper);
      }
    }
  }
}
