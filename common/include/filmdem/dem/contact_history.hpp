#pragma once
// What a contact carries from step to step, and to a file or another rank: the history values of
// the pair terms that keep some (each term's `history` row, pair_terms.hpp, in registry order) and
// whether the contact spheres overlapped at the last force evaluation (the coordination of the
// observables). The neighbour list keeps both per contact slot (NeighbourList::history,
// in_contact); the torque on j is a per-step output of the pair loop, not history. This is the one
// serialisation of that history: a row of the film's `/filmdem/contact_history` dataset, of a
// migration message and of the gather.
#include <cstddef>
#include <vector>

namespace filmdem::dem {

struct ContactHistoryRow {
  // i, j (film indices), the `width` history values, in contact (0 or 1).
  static constexpr std::size_t columns(std::size_t width) { return width + 3; }
  // Files written before the contact flag existed lack the last column.
  static constexpr std::size_t columns_without_flag(std::size_t width) { return width + 2; }

  std::size_t i = 0, j = 0;
  const double* history = nullptr;  // width values
  std::size_t width = 0;
  bool in_contact = false;
  bool has_flag = true;  // false for a row read from a file without the flag

  void append_to(std::vector<double>& rows) const {
    rows.push_back(static_cast<double>(i));
    rows.push_back(static_cast<double>(j));
    rows.insert(rows.end(), history, history + width);
    rows.push_back(in_contact ? 1.0 : 0.0);
  }
  // The row at r, of `cols` columns (columns(width) or columns_without_flag(width)); its history
  // points into r.
  static ContactHistoryRow read(const double* r, std::size_t width, std::size_t cols) {
    ContactHistoryRow row;
    row.i = static_cast<std::size_t>(r[0]);
    row.j = static_cast<std::size_t>(r[1]);
    row.history = r + 2;
    row.width = width;
    row.has_flag = cols == columns(width);
    row.in_contact = row.has_flag && r[2 + width] != 0;
    return row;
  }
};

}  // namespace filmdem::dem
