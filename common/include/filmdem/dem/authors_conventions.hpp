#pragma once
// The authors' code's conventions, for reproducing its results (scene key `authors.conventions`,
// off by default). The reference is LIGGGHTS-NANO (github.com/UniHB-IWT/LIGGGHTS-NANO, commit
// c15b1427): src/cohesion_model_bond.h for the bridges, src/tangential_model_nano.h and
// LIGGGHTS' surface_model_default.h for the contact point, LIGGGHTS' normal_model_hertz.h for the
// walls. Each is one named switch, marked as a defect of the reference (physically wrong: ours
// differs on purpose) or a convention of it (a defensible choice other than ours). docs/model.md
// has the formulas.
#include <array>
#include <string>

namespace filmdem::dem {

namespace authors_convention {
enum Convention : unsigned {
  bridge_twist_gap = 1u << 0,
  bridge_dem_arms = 1u << 1,
  bridge_dem_radii_rotation = 1u << 2,
  bridge_incremental = 1u << 3,
  bridge_force_on_break_step = 1u << 4,
  contact_point_arms = 1u << 5,
  wall_unclamped = 1u << 6,
};
constexpr unsigned all = (1u << 7) - 1;
}  // namespace authors_convention

struct ConventionInfo {
  authors_convention::Convention bit;
  const char* name;
  bool defect;  // true: a defect of the reference; false: a convention of it
  const char* description;
};

inline const std::array<ConventionInfo, 7>& convention_registry() {
  using namespace authors_convention;
  static const std::array<ConventionInfo, 7> r{{
      {bridge_twist_gap, "bridge_twist_gap", true,
       "a bridge whose DEM spheres do not touch takes its twist rate as (w.d) n with d the "
       "unnormalised centre vector: no twist stiffness, no twist in the failure test"},
      {bridge_dem_arms, "bridge_dem_arms", true,
       "bridge shear lever arms are the DEM radii R'_i, R'_j (their sum is not r: a rigid "
       "rotation shears the bridge)"},
      {bridge_dem_radii_rotation, "bridge_dem_radii_rotation", false,
       "the rotation measure (R_i w_i - R_j w_j)/r uses the DEM radii, not the nominal ones"},
      {bridge_incremental, "bridge_incremental", false,
       "the normal force too is incremental (-k_n v_n dt); stored loads are projected on the new "
       "axis without keeping their length"},
      {bridge_force_on_break_step, "bridge_force_on_break_step", false,
       "a bridge's loads still act in the step it breaks"},
      {contact_point_arms, "contact_point_arms", false,
       "sliding and wall lever arms R' - delta/2 (the contact point), not R'"},
      {wall_unclamped, "wall_unclamped", false,
       "a wall's normal force may turn negative when its damping exceeds the Hertz force"},
  }};
  return r;
}

// "bridge_twist_gap,..." or "all" / "none" -> bit set; throws std::invalid_argument on a bad name.
unsigned parse_conventions(const std::string& list);
std::string conventions_to_string(unsigned set);

}  // namespace filmdem::dem
