#pragma once
// The engine's own rows of a checkpoint film (docs/file-format.md): its continuation state
// (`/filmdem/engine_state`) and the wall history of the primaries touching a wall
// (`/filmdem/engine_wall_history`). Each is written and read here only, by name, as
// contact_history.hpp does for the contacts.
#include <cstddef>
#include <vector>

#include "filmdem/dem/wall_contact.hpp"
#include "filmdem/geometry.hpp"

namespace filmdem::dem {

// What the step loop needs besides the particles to continue exactly.
struct EngineContinuation {
  static constexpr std::size_t columns = 4;  // step, drag, lower wall, upper wall
  long step = 0;
  double drag = 0;        // N s/m, the drag coefficient the stored forces include
  double wall_lower = 0;  // m
  double wall_upper = 0;  // m

  std::vector<double> values() const {
    return {static_cast<double>(step), drag, wall_lower, wall_upper};
  }
  // False for a row of another length (not a continuation of this engine).
  static bool read(const std::vector<double>& v, EngineContinuation& c) {
    if (v.size() != columns) return false;
    c.step = static_cast<long>(v[0]);
    c.drag = v[1];
    c.wall_lower = v[2];
    c.wall_upper = v[3];
    return true;
  }
};

// One primary's history on one wall: its normal force and the wall contact's history.
struct WallHistoryRow {
  // i (film index), side (0 lower, 1 upper), normal force (N), slip x, y, z (m), rolling
  // torque x, y, z (N m).
  static constexpr std::size_t columns = 9;
  std::size_t i = 0;
  int side = 0;
  double normal_force = 0;
  WallHistory history;

  void append_to(std::vector<double>& rows) const {
    rows.insert(rows.end(),
                {static_cast<double>(i), static_cast<double>(side), normal_force, history.slip.x(),
                 history.slip.y(), history.slip.z(), history.rolling_torque.x(),
                 history.rolling_torque.y(), history.rolling_torque.z()});
  }
  static WallHistoryRow read(const double* r) {
    WallHistoryRow row;
    row.i = static_cast<std::size_t>(r[0]);
    row.side = r[1] == 0 ? 0 : 1;
    row.normal_force = r[2];
    row.history.slip = Vec3(r[3], r[4], r[5]);
    row.history.rolling_torque = Vec3(r[6], r[7], r[8]);
    return row;
  }
};

}  // namespace filmdem::dem
