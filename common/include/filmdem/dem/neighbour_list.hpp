#pragma once
// The half neighbour list and the cell search that builds it. Row i lists its partners j > i
// within reach, in increasing j; pairs that may touch before the next build own a contact slot,
// which holds the pair's contact history between steps (contact_history.hpp). A transposed index
// lists each j's entries in increasing i, the order the per-particle sums read them in.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <type_traits>
#include <vector>

#include "filmdem/dem/contact_history.hpp"
#include "filmdem/dem/thread_blocks.hpp"
#include "filmdem/film.hpp"
#include "filmdem/geometry.hpp"

namespace filmdem::dem {

// Cell list over the particles for pair searches up to `cut`: visit(i, j, d) for each j > i with
// |d| < cut, d = x_i - x_j (minimum image), in a fixed order for each i.
class CellList {
 public:
  // Only the particles with mask[i] set (all without a mask) are binned and visited. With
  // `radius`, each binned particle's radius is kept in cell order beside its position, for
  // visit_in_range_of.
  CellList(const std::vector<Vec3>& x, const Box& box, double cut,
           const std::uint8_t* mask = nullptr, const double* radius = nullptr);

  // visit(j, r2) for each j > i with r2 = |d|^2 < range^2, range = (r_i + r_j + beyond) + skin
  // (the list's pair range, in the engine's order of the sums), d = x_i - x_j (minimum image),
  // in the order visit_pairs_of gives. The cell list must keep radii. The pair test comes before
  // anything else is read: candidates out of range (most of the cells' contents) cost only their
  // distance, and the index test, whose outcome is random, shares its branch with it.
  template <class Visit>
  [[gnu::always_inline]] inline void visit_in_range_of(std::size_t i, double ri, double beyond,
                                                       double skin, Visit&& visit) const {
    const double* const sorted_r = sorted_r_.data();
    scan_cells(i, [&](std::uint32_t q, std::uint32_t j, const Vec3& d) {
      const double r2 = d.squaredNorm();
      const double range = ri + sorted_r[q] + beyond + skin;
      if ((r2 < range * range) & (j > i)) visit(j, r2);
    });
  }

  // Whether the scans skip the minimum image in runs of cells without a wrap (every particle in
  // its own cell's image, at least three cells along each periodic axis); the same visits and
  // bits either way.
  bool skips_minimum_image() const { return binned_in_box_; }

  template <class Visit>
  void visit_pairs_of(std::size_t i, Visit&& visit) const {
    const double cut2 = cut2_;
    scan_cells(i, [&](std::uint32_t, std::uint32_t j, const Vec3& d) {
      if (j > i && d.squaredNorm() < cut2) visit(i, j, d);
    });
  }

 private:
  // candidate(q, j, d) for every binned particle j (at q in cell order) of the cells around i's,
  // d = x_i - x_j (minimum image), the cells in z, y, x order and each cell's particles in index
  // order. Always inlined (visit_in_range_of too): into the search's row function, whose
  // instruction-set clones (cpu_clones.hpp) GCC would otherwise call one baseline copy from.
  template <class Candidate>
  [[gnu::always_inline]] inline void scan_cells(std::size_t i, Candidate&& candidate) const {
    const int c[3] = {cell_of(x_[i], 0), cell_of(x_[i], 1), cell_of(x_[i], 2)};
    int span[3][2];
    for (int k = 0; k < 3; ++k) {
      span[k][0] = c[k] - 1;
      span[k][1] = c[k] + 1;
      if (nc_[k] < 3) {  // few cells: visit each once
        span[k][0] = 0;
        span[k][1] = nc_[k] - 1;
      } else if (!box_.periodic[k]) {
        span[k][0] = std::max(span[k][0], 0);
        span[k][1] = std::min(span[k][1], nc_[k] - 1);
      }
    }
    // The spans reach at most one cell beyond the grid: wrapping is one add or subtract (an
    // integer modulo per visited cell cost more than the distance tests).
    auto wrap_cell = [](int a, int n) { return a < 0 ? a + n : (a >= n ? a - n : a); };
    // Locals for what the loop reads: a visit that stores (a push_back) could otherwise change
    // the members as far as the compiler knows, and they would be loaded again per candidate.
    const Vec3 xi = x_[i];
    const PeriodicImage box(box_);
    const int nc[3] = {nc_[0], nc_[1], nc_[2]};
    const std::uint32_t *const cell_start = start_.data(), *const items = items_.data();
    const Vec3* const sorted_x = sorted_x_.data();
    for (int az = span[2][0]; az <= span[2][1]; ++az) {
      const std::size_t wz = static_cast<std::size_t>(wrap_cell(az, nc[2]));
      for (int ay = span[1][0]; ay <= span[1][1]; ++ay) {
        const std::size_t row = (wz * nc[1] + static_cast<std::size_t>(wrap_cell(ay, nc[1]))) *
                                static_cast<std::size_t>(nc[0]);
        // The cells of a row that need no wrap are consecutive, and so are their particles: one
        // run of them (a loop per cell, of a few candidates each, cost more than their tests).
        // A run that wraps in no axis needs no minimum image where every binned coordinate lies
        // in its own cell's image (binned_in_box_): a pair within the cut then lies in cells
        // adjacent without a wrap, at a difference below half the box, which the minimum image
        // leaves as it is (the same bits); one farther than the cut is out of range either way.
        auto run = [&](auto with_image, std::size_t first_cell, std::size_t end_cell) {
          for (std::uint32_t q = cell_start[first_cell]; q < cell_start[end_cell]; ++q) {
            Vec3 d = xi - sorted_x[q];
            if constexpr (decltype(with_image)::value) minimum_image(d, box);
            candidate(q, items[q], d);
          }
        };
        const bool row_wrapped = static_cast<std::size_t>(az) != wz || ay != wrap_cell(ay, nc[1]);
        if (span[0][0] >= 0 && span[0][1] < nc[0]) {
          const std::size_t first = row + static_cast<std::size_t>(span[0][0]),
                            end = row + static_cast<std::size_t>(span[0][1]) + 1;
          if (binned_in_box_ && !row_wrapped)
            run(std::false_type{}, first, end);
          else
            run(std::true_type{}, first, end);
        } else {
          for (int ax = span[0][0]; ax <= span[0][1]; ++ax) {
            const std::size_t cc = row + static_cast<std::size_t>(wrap_cell(ax, nc[0]));
            run(std::true_type{}, cc, cc + 1);
          }
        }
      }
    }
  }

  // The cell p's coordinate falls in along k, before any wrap.
  int unwrapped_cell(const Vec3& p, int k) const {
    return static_cast<int>(std::floor((p[k] - origin_[k]) / h_[k]));
  }
  int cell_of(const Vec3& p, int k) const {
    int c = unwrapped_cell(p, k);
    if (box_.periodic[k]) c = ((c % nc_[k]) + nc_[k]) % nc_[k];
    return std::clamp(c, 0, nc_[k] - 1);
  }
  // Whether p's cell along every periodic axis is the one its coordinate falls in without a wrap
  // (not so for a coordinate outside the box, or one a rounding puts on the box's far edge).
  bool in_box_cells(const Vec3& p) const {
    for (int k = 0; k < 2; ++k) {
      if (!box_.periodic[k]) continue;
      const int c = unwrapped_cell(p, k);
      if (c < 0 || c >= nc_[k]) return false;
    }
    return true;
  }
  const std::vector<Vec3>& x_;
  const Box& box_;
  int nc_[3] = {1, 1, 1};
  double h_[3] = {0, 0, 0}, origin_[3] = {0, 0, 0}, cut2_ = 0;
  // Every particle (binned or searched from) in_box_cells: runs without a wrap skip the minimum
  // image.
  bool binned_in_box_ = false;
  std::vector<std::uint32_t> start_, items_;
  std::vector<Vec3> sorted_x_;    // x of items_[q]
  std::vector<double> sorted_r_;  // radius of items_[q], where kept
};

// visit(i, j, d) for every pair closer than cut, each pair once (j > i); rows in parallel.
template <class Visit>
void for_pairs_within(const std::vector<Vec3>& x, const Box& box, double cut, Visit&& visit) {
  const CellList cells(x, box, cut);
#pragma omp parallel for schedule(dynamic, 64)
  for (std::size_t i = 0; i < x.size(); ++i) cells.visit_pairs_of(i, visit);
}

// The list's arrays are the engine's hot data: read directly by the pair loop and the sums.
struct NeighbourList {
  static constexpr std::uint32_t no_slot = 0xffffffffu;
  // history_width: the values each contact slot keeps (the pair terms' history_size).
  explicit NeighbourList(std::size_t width = 0) : history_width(width) {}

  // Row i is entries [start[i], start[i + 1]), partner their j > i in increasing order;
  // transposed holds, for each j from transposed_start[j], the entries with that partner in
  // increasing i. Entries closer than contact + skin at the build own a slot (slot[k], else
  // no_slot): the others only ever feel central forces (36 bytes an entry instead of 85).
  std::vector<std::uint32_t> start, partner, transposed_start, transposed, slot;
  std::vector<Eigen::Vector3d> pair_force;   // per entry: the pair's force on i, each step
  std::vector<Eigen::Vector3d> torque_on_j;  // per slot: the pair's torque on j, each step
  // Contact history, per slot: history_width values (the terms' history, in registry order) and
  // whether the spheres touch.
  std::size_t history_width = 0;
  std::vector<double> history;
  std::vector<std::uint8_t> in_contact;

  bool built(std::size_t n) const { return start.size() == n + 1; }
  std::size_t slots() const { return in_contact.size(); }
  double* history_of(std::uint32_t s) { return history.data() + std::size_t{s} * history_width; }
  const double* history_of(std::uint32_t s) const {
    return history.data() + std::size_t{s} * history_width;
  }
  // A slot worth keeping: in contact, or with history left from a contact.
  bool has_history(std::uint32_t s) const {
    if (s == no_slot) return false;
    if (in_contact[s]) return true;
    const double* h = history_of(s);
    for (std::size_t v = 0; v < history_width; ++v)
      if (h[v] != 0) return true;
    return false;
  }
  // The slot of entry i-j (j > i), or no_slot (not listed, or listed without a slot).
  std::uint32_t slot_of(std::size_t i, std::uint32_t j) const;
  // Slot s as a ContactHistoryRow of pair (gi, gj) in film indices, appended to rows.
  void append_row(std::vector<double>& rows, std::size_t gi, std::size_t gj, std::uint32_t s) const;
  // A row's history into slot s (the flag too where the row has it).
  void set_from_row(std::uint32_t s, const ContactHistoryRow& row);
  // Columns of this list's rows.
  std::size_t row_columns() const { return ContactHistoryRow::columns(history_width); }

  // search(i, buf) appends row i's entries as (j << 1) | near, in any order. Rebuilds the list
  // over the rows of `rows` (n in all), carrying the history of pairs that stay; in_contact starts
  // at 0 and the per-step arrays are sized, not filled.
  void build(std::size_t n, const ThreadBlocks& rows,
             const std::function<void(std::size_t, std::vector<std::uint32_t>&)>& search);

 private:
  void build_transposed(std::size_t n);
};

}  // namespace filmdem::dem
