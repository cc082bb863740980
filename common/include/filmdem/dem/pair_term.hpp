#pragma once
// What every pair term sees and writes. The pair loop computes a pair's geometry once, then each
// term of the scene adds its force and torques to the pair's load (pair_terms.hpp composes them).
// A term is a struct with:
//   effects              the effects a scene names to switch it on, each a name and a description
//                        (usually one; the first name is the section of its option keys),
//   reach                PairReach::range (acts within the list's cut-off, e.g. a meniscus) or
//                        PairReach::contact (acts while the contact spheres overlap),
//   uses_velocity        needs PairKinematics' relative surface velocity at the contact,
//   uses_spin            needs PairKinematics' relative angular velocity,
//   uses_area            needs the contact circle's area,
//   Params               its parameter struct (SI, declare(keys) of its option keys, validate()),
//   evaluate(...)        adds to the load,
//   history (optional)   the values it keeps per contact from step to step, each a name and a unit
//                        (HistoryValue): its evaluate reads and writes them through
//                        ContactHistory::values, the neighbour list keeps them per contact slot and
//                        carries them through list builds, checkpoints, migration and the gather,
//                        and they are set to zero when the contact spheres part (a contact term's).
#include <Eigen/Core>

#include "filmdem/dem/parameter_keys.hpp"

// A term's evaluate is part of the pair loop's body: inlined always (left to its heuristics, GCC
// calls the largest, sliding friction's, out of line: measured, its call took 6% of a compacted
// film's full-model step).
#define FILMDEM_PAIR_INLINE inline __attribute__((always_inline))

namespace filmdem::dem {

class AdhesionTable;

enum class PairReach { range, contact };

struct EffectRow {
  const char* name;
  const char* description;
};

// A pair i-j within the list's cut-off. n points from j to i.
struct PairGeometry {
  Eigen::Vector3d n;
  double r = 0;             // centre distance, m
  double gap = 0;           // r - R_i - R_j: separation of the nominal surfaces, m
  double overlap = 0;       // R'_i + R'_j - r: overlap of the contact spheres (> 0: in contact), m
  double rci = 0, rcj = 0;  // contact radii R'
  double reff = 0;          // R* = R'_i R'_j / (R'_i + R'_j), set in contact
  double area = 0;          // contact circle's area, set in contact when a term uses it
  int pair = 0;             // index of the pair of size classes (AdhesionTable::pair_index)
};

// Relative motion at the contact, set in contact when a term uses it: v_rel = v_i - v_j -
// (a_i w_i + a_j w_j) x n with lever arms a = R' (or R' - shift delta, the authors' convention),
// and w_i - w_j.
struct PairKinematics {
  double arm_i = 0, arm_j = 0;
  Eigen::Vector3d vrel = Eigen::Vector3d::Zero();
  double vn = 0;                                   // v_rel . n (positive: apart)
  Eigen::Vector3d wrel = Eigen::Vector3d::Zero();  // w_i - w_j
};

// What the terms add up: the normal force magnitude along n (positive: repulsive), the other
// force on i (the pair loop adds fn n to it last), and the torques on i and j.
struct PairLoad {
  double fn = 0;
  Eigen::Vector3d force = Eigen::Vector3d::Zero();
  Eigen::Vector3d ti = Eigen::Vector3d::Zero(), tj = Eigen::Vector3d::Zero();
};

// One value a term keeps per contact: a column of the contact-history rows (contact_history.hpp).
struct HistoryValue {
  const char* name;
  const char* unit;
};

// A contact's history as a term sees it: its own values, in the order of its `history` row (the
// composition points each term at its part of the slot). A pair without a contact slot (not
// within contact + skin at the last list build) has none: values is null.
struct ContactHistory {
  double* values = nullptr;
};

// What the engine prepares from the film's size classes, shared by all pairs.
struct PairSetup {
  const AdhesionTable* table = nullptr;
  const double* hertz_constant = nullptr;  // per class pair (hertz_repulsion.hpp)
  double dt = 0;
  double lever_arm_shift = 0;  // PairKinematics' arms: R' - shift delta
};

// Parameters of a term that has none of its own.
struct NoParameters {
  void declare(ParameterKeys&) {}
  void validate() const {}
};

}  // namespace filmdem::dem
