#include "filmdem/dem/neighbour_list.hpp"

#include <omp.h>

#include <string>

#include "filmdem/memory_limit.hpp"

namespace filmdem::dem {

CellList::CellList(const std::vector<Vec3>& x, const Box& box, double cut, const std::uint8_t* mask,
                   const double* radius)
    : x_(x), box_(box) {
  const std::size_t n = x.size();
  Vec3 lo = Vec3::Constant(1e300), hi = -lo;
  for (std::size_t i = 0; i < n; ++i) {
    if (mask && !mask[i]) continue;
    lo = lo.cwiseMin(x[i]);
    hi = hi.cwiseMax(x[i]);
  }
  if (!(lo.x() <= hi.x())) lo = hi = Vec3::Zero();  // nothing to bin
  for (int k = 0; k < 3; ++k) {
    if (box.periodic[k]) {
      origin_[k] = box.offset[k];
      nc_[k] = std::max(1, static_cast<int>(box.edges[k] / cut));
      h_[k] = box.edges[k] / nc_[k];
    } else {
      origin_[k] = lo[k];
      // At most about 64 cells per particle along an open axis: a stray particle must not
      // make the grid explode.
      const double span = hi[k] - lo[k];
      nc_[k] =
          std::max(1, std::min(static_cast<int>(span / cut) + 1, static_cast<int>(64 * n + 1)));
      h_[k] = std::max(cut, span / nc_[k] + 1e-30);
    }
  }
  const double cells = static_cast<double>(nc_[0]) * nc_[1] * nc_[2];
  require_memory(4.0 * cells + 8.0 * static_cast<double>(n),
                 "the neighbour-search grid (" + std::to_string(cells) + " cells)");
  const std::size_t ncell = static_cast<std::size_t>(nc_[0]) * nc_[1] * nc_[2];
  start_.assign(ncell + 1, 0);
  std::vector<std::uint32_t> cell(n);
  std::size_t binned = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (mask && !mask[i]) continue;
    ++binned;
    cell[i] = static_cast<std::uint32_t>(
        (static_cast<std::size_t>(cell_of(x[i], 2)) * nc_[1] + cell_of(x[i], 1)) * nc_[0] +
        cell_of(x[i], 0));
    ++start_[cell[i] + 1];
  }
  for (std::size_t c = 0; c < ncell; ++c) start_[c + 1] += start_[c];
  items_.resize(binned);
  std::vector<std::uint32_t> fill(start_.begin(), start_.end() - 1);
  for (std::size_t i = 0; i < n; ++i)
    if (!mask || mask[i]) items_[fill[cell[i]]++] = static_cast<std::uint32_t>(i);
  // The positions in cell order: a search reads each cell's candidates from one run of memory
  // rather than gathering them across the film.
  sorted_x_.resize(binned);
  for (std::size_t q = 0; q < binned; ++q) sorted_x_[q] = x[items_[q]];
  if (radius) {
    sorted_r_.resize(binned);
    for (std::size_t q = 0; q < binned; ++q) sorted_r_[q] = radius[items_[q]];
  }
  cut2_ = cut * cut;
  // Positions are wrapped into the box before a build, but not every one need be (a caller's own
  // positions), and a wrap can round onto the far edge: one such particle keeps the minimum image
  // in every run, as do fewer than three cells along a periodic axis (each visited once, a pair's
  // nearest image may lie across the box).
  binned_in_box_ = true;
  for (int k = 0; k < 2; ++k)
    if (box.periodic[k] && nc_[k] < 3) binned_in_box_ = false;
  for (std::size_t i = 0; i < n && binned_in_box_; ++i) binned_in_box_ = in_box_cells(x[i]);
}

void NeighbourList::build(
    std::size_t n, const ThreadBlocks& rows,
    const std::function<void(std::size_t, std::vector<std::uint32_t>&)>& search) {
  // Each thread searches the rows of its chunks, each chunk into its own buffer, sorted by j and
  // with the near pairs counted; the rows then lie in the buffers in list order, and the list is
  // their concatenation.
  std::vector<std::uint32_t> new_start(n + 1, 0), slot_start(n + 1, 0);
  std::vector<std::vector<std::uint32_t>> found(rows.chunks());
  const bool old = built(n), carry = !start.empty();
  rows.for_each([&](std::size_t lo, std::size_t hi, std::size_t c, int) {
    auto& buf = found[c];
    buf.reserve(old ? start[hi] - start[lo] + (hi - lo) : hi - lo);
    for (std::size_t i = lo; i < hi; ++i) {
      const std::size_t first = buf.size();
      search(i, buf);
      std::sort(buf.begin() + static_cast<std::ptrdiff_t>(first), buf.end());
      std::uint32_t near = 0;
      for (std::size_t q = first; q < buf.size(); ++q) near += buf[q] & 1u;
      new_start[i + 1] = static_cast<std::uint32_t>(buf.size() - first);
      slot_start[i + 1] = near;
    }
  });
  for (std::size_t i = 0; i < n; ++i) {
    new_start[i + 1] += new_start[i];
    slot_start[i + 1] += slot_start[i];
  }
  std::vector<std::uint32_t> new_partner(new_start[n]), new_slot(new_start[n]);
  const std::size_t width = history_width;
  std::vector<double> new_history(std::size_t{slot_start[n]} * width, 0.0);
  rows.for_each([&](std::size_t lo, std::size_t hi, std::size_t c, int) {
    const std::uint32_t* entry = found[c].data();
    for (std::size_t i = lo; i < hi; ++i) {
      std::uint32_t next = slot_start[i];
      for (std::uint32_t k = new_start[i]; k < new_start[i + 1]; ++k, ++entry) {
        new_partner[k] = *entry >> 1;
        new_slot[k] = (*entry & 1u) ? next++ : no_slot;
      }
      if (!carry) continue;
      // Carry the history of pairs that stay in the list (both rows sorted by j).
      std::uint32_t a = start[i], b = new_start[i];
      while (a < start[i + 1] && b < new_start[i + 1]) {
        if (partner[a] < new_partner[b]) {
          ++a;
        } else if (partner[a] > new_partner[b]) {
          ++b;
        } else {
          if (slot[a] != no_slot && new_slot[b] != no_slot)
            std::copy_n(history.begin() + static_cast<std::ptrdiff_t>(slot[a] * width), width,
                        new_history.begin() + static_cast<std::ptrdiff_t>(new_slot[b] * width));
          ++a;
          ++b;
        }
      }
    }
    found[c] = {};  // freed as soon as copied, before the list arrays below grow
  });
  start = std::move(new_start);
  partner = std::move(new_partner);
  slot = std::move(new_slot);
  history = std::move(new_history);
  // Every pair's force and every slot's torque are written by each force evaluation: no fill.
  pair_force.resize(partner.size());
  torque_on_j.resize(slot_start[n]);
  in_contact.assign(slot_start[n], 0);
  build_transposed(n);
}

std::uint32_t NeighbourList::slot_of(std::size_t i, std::uint32_t j) const {
  const auto first = partner.begin() + start[i], last = partner.begin() + start[i + 1];
  const auto it = std::lower_bound(first, last, j);
  if (it == last || *it != j) return no_slot;
  return slot[static_cast<std::size_t>(it - partner.begin())];
}

void NeighbourList::append_row(std::vector<double>& rows, std::size_t gi, std::size_t gj,
                               std::uint32_t s) const {
  ContactHistoryRow{gi, gj, history_of(s), history_width, in_contact[s] != 0}.append_to(rows);
}

void NeighbourList::set_from_row(std::uint32_t s, const ContactHistoryRow& row) {
  std::copy_n(row.history, history_width, history_of(s));
  if (row.has_flag) in_contact[s] = row.in_contact;
}

void NeighbourList::build_transposed(std::size_t n) {
  // Pairs of each j in increasing i: each thread counts and then fills the pairs of its own
  // range of rows, after the ranges before it (fixed ranges: the fill order must follow the rows).
  const int threads = n >= 512 ? omp_get_max_threads() : 1;
  std::vector<std::uint32_t> count(static_cast<std::size_t>(threads) * (n + 1), 0);
  transposed_start.assign(n + 1, 0);
  transposed.resize(partner.size());
#pragma omp parallel num_threads(threads)
  {
    const int t = omp_get_thread_num(), nt = omp_get_num_threads();
    const std::size_t lo = n * t / nt, hi = n * (t + 1) / nt;
    std::uint32_t* mine = count.data() + static_cast<std::size_t>(t) * (n + 1);
    for (std::size_t k = start[lo]; k < start[hi]; ++k) ++mine[partner[k]];
#pragma omp barrier
#pragma omp single
    {
      for (std::size_t j = 0; j < n; ++j) {
        std::uint32_t at = transposed_start[j];
        for (int u = 0; u < nt; ++u) {
          std::uint32_t& c = count[static_cast<std::size_t>(u) * (n + 1) + j];
          const std::uint32_t here = c;
          c = at;
          at += here;
        }
        transposed_start[j + 1] = at;
      }
    }
    for (std::size_t i = lo; i < hi; ++i)
      for (std::uint32_t k = start[i]; k < start[i + 1]; ++k) transposed[mine[partner[k]]++] = k;
  }
}
}  // namespace filmdem::dem
