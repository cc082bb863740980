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

// A term's option keys as `name.key` options of the scene's description.
class ProgramOptionKeys final : public ParameterKeys {
 public:
  ProgramOptionKeys(po::options_description& d, const char* section) : d_(d), section_(section) {}
  void add(const char* key, double& value, const char* help) override { put(key, value, help); }
  void add(const char* key, int& value, const char* help) override { put(key, value, help); }
  void add(const char* key, bool& value, const char* help) override { put(key, value, help); }

 private:
  template <class T>
  void put(const char* key, T& value, const char* help) {
    d_.add_options()((section_ + "." + key).c_str(), po::value(&value)->default_value(value), help);
  }
  po::options_description& d_;
  std::string section_;
};

}  // namespace

const std::vector<EffectInfo>& effect_registry() {
  static const std::vector<EffectInfo> r = [] {
    std::vector<EffectInfo> v;
    PairTerms::for_each_effect([&](const EffectRow& row, unsigned bit) {
      v.push_back({bit, row.name, row.description});
    });
    v.push_back({effect::bridges, "bridges",
                 "elastic breakable sinter bridges within aggregates (Potyondy-Cundall)"});
    v.push_back({effect::walls, "walls",
                 "two Hertz-Mindlin walls below and above the film (lower fixed, upper driven)"});
    v.push_back({effect::drag, "drag",
                 "viscous drag -c v (and -c R'^2 w) on every primary, for equilibration"});
    return v;
  }();
  return r;
}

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
  params<SlidingFriction>().lever_arm_shift = (c & contact_point_arms) ? 0.5 : 0.0;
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
                                                   "stop when a particle is faster (m/s)");
  // Each parameter struct declares its own keys (in its header), under its section.
  auto section = [&](const char* name, auto& params) {
    ProgramOptionKeys keys(s, name);
    params.declare(keys);
  };
  section("particles", sizes);
  section("capillary", capillary);
  section("solvation", solvation);
  section("table", table);
  PairTerms::for_each_term(
      pair_terms, [&](auto term, auto& p) { section(decltype(term)::effects[0].name, p); });
  section("bridges", bridge);
  section("walls", wall);
  s.add_options()("bridges.model", po::value(&model_)->default_value(model_),
                  "elastic (sinter bridges), rigid (rigid aggregates) or none (single primaries)")(
      "bridges.break_mode", po::value(&break_mode_)->default_value(break_mode_),
      "magnitude, tension or signed")(
      "bridges.rotation", po::value(&rotation_)->default_value(rotation_), "authors or pc")(
      "authors.conventions", po::value(&conventions_text_)->default_value(conventions_text_),
      "the authors' code's conventions to reproduce (see --list-effects): a list, all or none")(
      "walls.lower", po::value(&wall_lower)->default_value(0),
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
    PairTerms::for_each_term(pair_terms, [](auto, const auto& p) { p.validate(); });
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
