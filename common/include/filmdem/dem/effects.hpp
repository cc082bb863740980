#pragma once
// The effects a scene can name. The pair effects are the rows of the pair-term registry
// (pair_terms.hpp: capillary ... rolling, bits 0-15 in its order) and select the instantiation of
// the pair loop; the others switch whole loops on or off. --list-effects, the docs and the tests
// read the one registry (effect_registry()).
#include <string>
#include <vector>

namespace filmdem::dem {

namespace effect {
enum Effect : unsigned {
  // The pair terms' rows (pair_terms.hpp checks these against the registry).
  capillary = 1u << 0,
  solvation = 1u << 1,
  hertz = 1u << 2,
  damping = 1u << 3,
  sliding = 1u << 4,
  rolling = 1u << 5,
  // Whole loops.
  bridges = 1u << 16,
  walls = 1u << 17,
  drag = 1u << 18,
};
}  // namespace effect

struct EffectInfo {
  unsigned bit;
  const char* name;
  const char* description;
};

// The pair terms' rows, then bridges, walls and drag.
const std::vector<EffectInfo>& effect_registry();

// "capillary,hertz,..." or "all" / "none" -> bit set; throws std::invalid_argument on a bad name.
unsigned parse_effects(const std::string& list);
std::string effects_to_string(unsigned set);

}  // namespace filmdem::dem
