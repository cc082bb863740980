#include "filmdem/dem/scene.hpp"

#include <boost/program_options.hpp>
#include <sstream>
#include <stdexcept>

#include "filmdem/error.hpp"

namespace filmdem::dem {

namespace po = boost::program_options;

namespace {

// "a,b,..." or "all" / "none" -> the bits of the named registry entries.
template <class Registry>
unsigned parse_names(const std::string& list, const Registry& registry, unsigned all,
                     const char* what, const char* listing) {
  if (list == "all") return all;
  unsigned set = 0;
  std::stringstream ss(list);
  std::string name;
  while (std::getline(ss, name, ',')) {
    name.erase(0, name.find_first_not_of(" \t"));
    name.erase(name.find_last_not_of(" \t") + 1);
    if (name.empty() || name == "none") continue;
    bool found = false;
    for (const auto& e : registry)
      if (name == e.name) {
        set |= e.bit;
        found = true;
      }
    if (!found)
      throw std::invalid_argument("unknown " + std::string(what) + " '" + name + "' (see " +
                                  listing + ")");
  }
  return set;
}

template <class Registry>
std::string names_of(unsigned set, const Registry& registry) {
  std::string s;
  for (const auto& e : registry)
    if (set & e.bit) s += (s.empty() ? "" : ",") + std::string(e.name);
  return s.empty() ? "none" : s;
}

}  // namespace

unsigned parse_effects(const std::string& list) {
  return parse_names(list, effect_registry(), effect::all_effects, "effect", "--list-effects");
}

std::string effects_to_string(unsigned set) {
  return names_of(set, effect_registry());
}

unsigned parse_conventions(const std::string& list) {
  return parse_names(list, convention_registry(), authors_convention::all, "convention",
                     "--list-effects");
}

std::string conventions_to_string(unsigned set) {
  return names_of(set, convention_registry());
}

void Scene::apply_conventions() {
  using namespace authors_convention;
  const unsigned c = authors_conventions;
  bridge.twist_gap_defect = c & bridge_twist_gap;
  bridge.dem_lever_arms = c & bridge_dem_arms;
  bridge.dem_radii_rotation = c & bridge_dem_radii_rotation;
  bridge.incremental_loads = c & bridge_incremental;
  bridge.force_on_break_step = c & bridge_force_on_break_step;
  sliding.lever_arm_shift = (c & contact_point_arms) ? 0.5 : 0.0;
  wall.lever_arm_shift = (c & contact_point_arms) ? 0.5 : 0.0;
  wall.clamp_normal_force = !(c & wall_unclamped);
}

void Scene::add_options(po::options_description& d) {
  po::options_description s("Scene (INI sections [particles], [capillary], ...; SI units)");
  s.add_options()("effects", po::value(&effects_text_)->default_value(effects_text_),
                  "comma-separated effects (see --list-effects), all, none")(
      "dt", po::value(&dt)->default_value(dt), "time step (s)")(
      "skin", po::value(&skin)->default_value(skin), "neighbour-list skin (m)")(
      "max-overlap", po::value(&max_overlap)->default_value(max_overlap),
      "stop beyond this overlap / smaller radius")("max-speed",
                                                   po::value(&max_speed)->default_value(max_speed),
                                                   "stop when a particle is faster (m/s)")(
      "particles.contact_offset",
      po::value(&sizes.contact_offset)->default_value(sizes.contact_offset), "d' - d (m)")(
      "particles.core_offset", po::value(&sizes.core_offset)->default_value(sizes.core_offset),
      "d - d_c (m)")("particles.density", po::value(&sizes.density)->default_value(sizes.density),
                     "density (kg/m3)")(
      "particles.relative_humidity",
      po::value(&sizes.relative_humidity)->default_value(sizes.relative_humidity),
      "RH")("capillary.gamma", po::value(&capillary.gamma_override)->default_value(0),
            "surface tension (N/m); 0: by size class (RH 0.5)")(
      "solvation.period", po::value(&solvation.period)->default_value(solvation.period), "s (m)")(
      "table.class_width", po::value(&table.class_width)->default_value(table.class_width),
      "diameter class width (m)")(
      "table.points", po::value(&table.points)->default_value(table.points), "table points")(
      "table.exact_classes", po::value(&table.exact_classes)->default_value(table.exact_classes),
      "at most this many distinct diameters: one class each")(
      "table.s_min", po::value(&table.s_min)->default_value(table.s_min),
      "table start, separation from nominal contact (m)")(
      "table.s_max", po::value(&table.s_max)->default_value(table.s_max), "table end (m)")(
      "hertz.stiffness_scale", po::value(&hertz.stiffness_scale)->default_value(1.0),
      "multiplies k_n")("damping.g_n",
                        po::value(&damping.coefficient)->default_value(damping.coefficient),
                        "g_n (N s/m3)")(
      "sliding.tau_s", po::value(&sliding.shear_strength)->default_value(sliding.shear_strength),
      "tau_s (Pa)")("sliding.slip_length",
                    po::value(&sliding.slip_length)->default_value(sliding.slip_length),
                    "slip at F_max (m)")(
      "rolling.tau_r",
      po::value(&rolling.rolling_strength)->default_value(rolling.rolling_strength), "tau_r (Pa)")(
      "rolling.w0", po::value(&rolling.regularisation)->default_value(rolling.regularisation),
      "regularisation (rad/s)")(
      "bridges.E", po::value(&bridge.youngs_modulus)->default_value(bridge.youngs_modulus),
      "E_B (Pa)")("bridges.nu",
                  po::value(&bridge.poisson_ratio)->default_value(bridge.poisson_ratio), "nu_B")(
      "bridges.sigma", po::value(&bridge.tensile_strength)->default_value(bridge.tensile_strength),
      "sigma_B (Pa)")("bridges.tau",
                      po::value(&bridge.shear_strength)->default_value(bridge.shear_strength),
                      "tau_B (Pa)")(
      "bridges.lambda", po::value(&bridge.radius_factor)->default_value(bridge.radius_factor),
      "R_B / min(R_i, R_j)")("bridges.f_create",
                             po::value(&bridge.create_factor)->default_value(bridge.create_factor),
                             "creation distance factor")(
      "bridges.model", po::value(&model_)->default_value(model_),
      "elastic (sinter bridges), rigid (rigid aggregates) or none (single primaries)")(
      "bridges.breakable", po::value(&bridge.breakable)->default_value(true), "bridges can break")(
      "bridges.break_mode", po::value(&break_mode_)->default_value(break_mode_),
      "magnitude, tension or signed")(
      "bridges.rotation", po::value(&rotation_)->default_value(rotation_), "authors or pc")(
      "authors.conventions", po::value(&conventions_text_)->default_value(conventions_text_),
      "the authors' code's conventions to reproduce (see --list-effects): a list, all or none")(
      "walls.Y", po::value(&wall.youngs_modulus)->default_value(wall.youngs_modulus), "Y (Pa)")(
      "walls.nu", po::value(&wall.poisson_ratio)->default_value(wall.poisson_ratio), "nu")(
      "walls.restitution", po::value(&wall.restitution)->default_value(wall.restitution), "e")(
      "walls.friction", po::value(&wall.friction)->default_value(wall.friction), "mu")(
      "walls.tangential_damping",
      po::value(&wall.tangential_damping)->default_value(wall.tangential_damping),
      "tangential damping while sticking (LIGGGHTS default)")(
      "walls.rolling_friction",
      po::value(&wall.rolling_friction)->default_value(wall.rolling_friction),
      "mu_r")("walls.lower", po::value(&wall_lower)->default_value(0),
              "lower wall height (m); 0 and upper 0: around the film")(
      "walls.upper", po::value(&wall_upper)->default_value(0), "upper wall height (m)")(
      "walls.upper_velocity", po::value(&wall_upper_velocity)->default_value(0),
      "upper wall velocity (m/s)")("drag.c",
                                   po::value(&drag_coefficient)->default_value(drag_coefficient),
                                   "drag coefficient (N s/m)");
  d.add(s);
}

void Scene::resolve(const po::variables_map&) {
  try {
    effects = parse_effects(effects_text_);
  } catch (const std::invalid_argument& e) {
    throw UsageError(std::string("--effects: ") + e.what());
  }
  if (break_mode_ == "magnitude")
    bridge.break_mode = BreakMode::magnitude;
  else if (break_mode_ == "tension")
    bridge.break_mode = BreakMode::tension;
  else if (break_mode_ == "signed")
    bridge.break_mode = BreakMode::signed_tension;
  else
    throw UsageError("bridges.break_mode must be magnitude, tension or signed");
  if (model_ == "elastic")
    aggregate_model = AggregateModel::elastic;
  else if (model_ == "rigid")
    aggregate_model = AggregateModel::rigid;
  else if (model_ == "none")
    aggregate_model = AggregateModel::none;
  else
    throw UsageError("bridges.model must be elastic, rigid or none");
  if (aggregate_model != AggregateModel::elastic) effects &= ~effect::bridges;
  if (rotation_ == "authors")
    bridge.rotation = BridgeRotation::authors;
  else if (rotation_ == "pc")
    bridge.rotation = BridgeRotation::potyondy_cundall;
  else
    throw UsageError("bridges.rotation must be authors or pc");
  try {
    authors_conventions = parse_conventions(conventions_text_);
  } catch (const std::invalid_argument& e) {
    throw UsageError(std::string("authors.conventions: ") + e.what());
  }
  apply_conventions();
  validate();
}

void Scene::validate() const {
  try {
    if (!(dt > 0)) throw std::invalid_argument("dt must be > 0");
    if (!(skin > 0)) throw std::invalid_argument("skin must be > 0");
    if (!(max_overlap > 0 && max_overlap < 1))
      throw std::invalid_argument("max-overlap must lie in (0, 1)");
    if (!(max_speed > 0)) throw std::invalid_argument("max-speed must be > 0");
    sizes.validate();
    if (effects & effect::capillary) capillary.validate(sizes.relative_humidity);
    solvation.validate();
    table.validate();
    hertz.validate();
    damping.validate();
    sliding.validate();
    rolling.validate();
    bridge.validate();
    wall.validate();
    if (drag_coefficient < 0) throw std::invalid_argument("drag.c must be >= 0");
    if ((wall_lower != 0 || wall_upper != 0) && !(wall_upper > wall_lower))
      throw std::invalid_argument("walls.upper must lie above walls.lower");
  } catch (const std::invalid_argument& e) {
    throw UsageError(std::string("scene: ") + e.what());
  }
}

}  // namespace filmdem::dem
