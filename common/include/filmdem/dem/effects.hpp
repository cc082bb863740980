#pragma once
// The effects a scene can name. Pair effects select the instantiation of the pair loop; the others
// switch whole loops on or off. One registry: --list-effects, the docs and the tests use it.
#include <array>
#include <string>

namespace filmdem::dem {

namespace effect {
enum Effect : unsigned {
  capillary = 1u << 0,
  solvation = 1u << 1,
  hertz = 1u << 2,
  damping = 1u << 3,
  sliding = 1u << 4,
  rolling = 1u << 5,
  bridges = 1u << 6,
  walls = 1u << 7,
  drag = 1u << 8,
};
constexpr unsigned pair_effects = capillary | solvation | hertz | damping | sliding | rolling;
constexpr unsigned all_effects = pair_effects | bridges | walls | drag;
}  // namespace effect

struct EffectInfo {
  effect::Effect bit;
  const char* name;
  const char* description;
};

inline const std::array<EffectInfo, 9>& effect_registry() {
  static const std::array<EffectInfo, 9> r{{
      {effect::capillary, "capillary",
       "Kelvin-meniscus capillary attraction of the adsorbed water (tabulated)"},
      {effect::solvation, "solvation",
       "damped oscillatory solvation force between the particle cores (tabulated)"},
      {effect::hertz, "hertz",
       "Hertz repulsion of overlapping contact spheres, stiffness fitted to zero net force at "
       "contact"},
      {effect::damping, "damping",
       "viscous normal damping by the water in the contact, -g_n (2R*)^2 v_n"},
      {effect::sliding, "sliding",
       "stick-slip sliding friction, limit tau_s A_c, spring reaching it over 0.5 nm"},
      {effect::rolling, "rolling", "constant-torque rolling resistance tau_r A_c R*"},
      {effect::bridges, "bridges",
       "elastic breakable sinter bridges within aggregates (Potyondy-Cundall)"},
      {effect::walls, "walls",
       "two Hertz-Mindlin walls below and above the film (lower fixed, upper driven)"},
      {effect::drag, "drag",
       "viscous drag -c v (and -c R'^2 w) on every primary, for equilibration"},
  }};
  return r;
}

// "capillary,hertz,..." or "all" / "none" -> bit set; throws std::invalid_argument on a bad name.
unsigned parse_effects(const std::string& list);
std::string effects_to_string(unsigned set);

}  // namespace filmdem::dem
