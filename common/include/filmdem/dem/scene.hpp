#pragma once
// A scene: which effects act and every parameter of the model, from the INI file that dem-run
// reads with --config (sections name the terms: [capillary], [bridges], ...). SI units.
#include <string>

#include "filmdem/dem/adhesion_table.hpp"
#include "filmdem/dem/authors_conventions.hpp"
#include "filmdem/dem/effects.hpp"
#include "filmdem/dem/pair_terms.hpp"
#include "filmdem/dem/sinter_bridge.hpp"
#include "filmdem/dem/wall_contact.hpp"
#include "filmdem/options_fwd.hpp"

namespace filmdem::dem {

// The model variants of the paper for what holds an aggregate together.
enum class AggregateModel { elastic, rigid, none };

struct Scene {
  unsigned effects = effect::capillary | effect::solvation | effect::hertz | effect::damping |
                     effect::sliding | effect::rolling | effect::bridges;
  double dt = 5e-13;          // s (paper sec. 2.2.3)
  double skin = 1.0e-9;       // neighbour-list skin, m (assumed)
  double dt_safety = 0.5;     // warn when dt exceeds this fraction of the stability limit
  double max_overlap = 0.25;  // stop when an overlap exceeds this fraction of the smaller radius
  double max_speed = 1000.0;  // stop when a particle moves faster than this, m/s (assumed)
  ParticleSizes sizes;
  CapillaryParams capillary;
  SolvationParams solvation;
  AdhesionTableParams table;
  // The pair terms' parameters (hertz, damping, sliding, rolling, ...: pair_terms.hpp), each with
  // the option keys its header declares.
  PairTerms::Params pair_terms;
  template <class Term>
  typename Term::Params& params() {
    return std::get<PairTerms::index_of<Term>()>(pair_terms);
  }
  template <class Term>
  const typename Term::Params& params() const {
    return std::get<PairTerms::index_of<Term>()>(pair_terms);
  }
  SinterBridgeParams bridge;
  WallParams wall;
  double wall_lower = 0, wall_upper = 0;  // wall heights (m); both 0: just below/above the film
  double wall_upper_velocity = 0;         // m/s (negative: down)
  double wall_gap_margin = 0.5e-9;        // free space between film and walls when auto-placed, m
  // elastic: breakable sinter bridges (when the effect `bridges` is named); rigid: each aggregate
  // is one rigid body (bridges are not simulated); none: single primaries, no bridges.
  AggregateModel aggregate_model = AggregateModel::elastic;
  // The authors' code's conventions switched on (authors_conventions.hpp; none by default). They
  // are applied to the terms' parameters by resolve() / apply_conventions().
  unsigned authors_conventions = 0;
  void apply_conventions();
  double drag_coefficient = 1e-10;  // c, N s/m (paper sec. 2.2.3: 100 pN/(m/s))
  void validate() const;            // throws UsageError naming the option
  void add_options(boost::program_options::options_description& d);
  void resolve(const boost::program_options::variables_map& vm);  // strings -> enums, validate

 private:
  std::string effects_text_ = "capillary,solvation,hertz,damping,sliding,rolling,bridges";
  std::string break_mode_ = "magnitude", rotation_ = "authors", model_ = "elastic";
  std::string conventions_text_ = "none";
};

}  // namespace filmdem::dem
