#pragma once
// What a contact carries from step to step, and to a file or another rank: its stored tangential
// displacement (sliding_friction.hpp) and whether the contact spheres overlapped at the last
// force evaluation (the coordination of the observables). The neighbour list keeps both per
// contact slot (NeighbourList::slip, in_contact); the torque on j is a per-step output of the pair
// loop, not history. This is the one serialisation of that history: a row of the film's
// `/filmdem/contact_history` dataset, of a migration message and of the gather.
#include <cstddef>
#include <vector>

#include "filmdem/geometry.hpp"

namespace filmdem::dem {

struct ContactHistoryRow {
  // i, j (film indices), slip x, y, z (m), in contact (0 or 1).
  static constexpr std::size_t columns = 6;
  // Files written before the contact flag existed have the first five.
  static constexpr std::size_t columns_without_flag = 5;

  std::size_t i = 0, j = 0;
  Vec3 slip = Vec3::Zero();
  bool in_contact = false;
  bool has_flag = true;  // false for a row read from a five-column file

  void append_to(std::vector<double>& rows) const {
    rows.insert(rows.end(), {static_cast<double>(i), static_cast<double>(j), slip.x(), slip.y(),
                             slip.z(), in_contact ? 1.0 : 0.0});
  }
  // The row at r, of `cols` columns (columns or columns_without_flag).
  static ContactHistoryRow read(const double* r, std::size_t cols) {
    ContactHistoryRow row;
    row.i = static_cast<std::size_t>(r[0]);
    row.j = static_cast<std::size_t>(r[1]);
    row.slip = Vec3(r[2], r[3], r[4]);
    row.has_flag = cols == columns;
    row.in_contact = row.has_flag && r[5] != 0;
    return row;
  }
};

}  // namespace filmdem::dem
