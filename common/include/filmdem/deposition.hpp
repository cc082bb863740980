#pragma once
// Ballistic deposition of aggregates onto a substrate at z = 0, periodic in x and y.
#include <functional>
#include <memory>

#include "filmdem/aggregation.hpp"
#include "filmdem/film.hpp"

namespace filmdem {

struct DepositionParams {
  double box_x = 2.0e-6, box_y = 2.0e-6;  // lateral box (m), paper sec. 2.2.1
  long target_primaries = 600000;         // stop at this many primaries (paper: 600,000) ...
  long target_aggregates = 0;             // ... or this many aggregates (> 0 wins) ...
  double target_height = 0;               // ... or once the film is this high (m, > 0 wins)
  long max_primaries = 10000000;          // a film never grows beyond this (about 1 GB)
  void validate() const;
};

// Supplies deposited aggregate number k (relative positions about its centre of mass).
using AggregateSource = std::function<const Aggregate&(std::uint64_t k)>;

struct DepositionSummary {
  long aggregates = 0, primaries = 0;
  double height = 0;    // highest primary top, m
  double porosity = 0;  // 1 - V_p / (L_x L_y height)
};

class ColumnGrid;

// The growing film: drop() lets one rigid cluster fall straight down (-z) from above until its
// first contact with the substrate z = 0 or a deposited primary (periodic images in x and y).
class BallisticFilm {
 public:
  BallisticFilm(double box_x, double box_y, double max_radius);
  ~BallisticFilm();
  // `rel` are primary positions relative to the cluster's reference point, placed laterally at
  // (x, y). Returns the reference point's landing height; the primaries join the film.
  double drop(const std::vector<Vec3>& rel, const std::vector<double>& radius, double x, double y,
              std::int64_t label);
  Film& film() { return film_; }
  double height() const { return height_; }
  double solid_volume() const { return solid_; }

 private:
  Film film_;
  std::unique_ptr<ColumnGrid> grid_;
  double max_radius_, height_ = 0, solid_ = 0;
};

// Drops aggregates straight down (-z), each with a fresh random orientation and lateral position
// (deterministic in seed and k), until the first contact with the substrate or a deposited
// primary, periodic images included (model: deposited primary j stops primary i when
// z_i - z_j = sqrt((r_i + r_j)^2 - rho^2), rho the minimum-image lateral distance).
// `max_radius` bounds the primaries' radii. An aggregate that spans the box is an error.
Film deposit(const AggregateSource& source, double max_radius, const DepositionParams& p,
             std::uint64_t seed, bool quiet, DepositionSummary& summary);

// Largest distance of a primary's surface from its aggregate's centre of mass.
double aggregate_extent(const Aggregate& a);

// Aggregates drawn from a library: each pass uses every aggregate once, in a seeded random order.
// Without `reuse` there is one pass: asking for aggregate number size() or later is an error
// naming the library (`name`), so a target larger than the library never silently repeats it.
class LibrarySource {
 public:
  LibrarySource(std::vector<Aggregate> lib, std::uint64_t seed, bool reuse = true,
                std::string name = "the library");
  const Aggregate& operator()(std::uint64_t k);
  double max_radius() const { return max_radius_; }
  std::size_t aggregates() const { return lib_.size(); }
  long primaries() const { return primaries_; }
  bool reuses() const { return reuse_; }
  // The error of a target that needs more than one pass without reuse.
  [[noreturn]] void exhausted() const;

 private:
  std::vector<Aggregate> lib_;
  std::vector<std::size_t> order_;
  std::uint64_t seed_, pass_ = UINT64_MAX;
  double max_radius_ = 0;
  long primaries_ = 0;
  bool reuse_;
  std::string name_;
};

// What `deposit LIB` does with a library: with no target given (`targets_given` false) every
// aggregate falls once; a --primaries or --aggregates target beyond the library is refused
// unless `reuse`. Returns the film; `summary` as deposit's, and a reuse note on stderr (the mean
// number of times each aggregate fell) when the library was drawn from more than once.
Film deposit_library(LibrarySource& source, DepositionParams p, bool targets_given,
                     std::uint64_t seed, bool quiet, DepositionSummary& summary);

// Aggregates generated on the fly, aggregate k built from (seed, k) as gen-aggregates would.
class GeneratedSource {
 public:
  GeneratedSource(const AggregationParams& p, std::uint64_t seed) : p_(p), seed_(seed) {}
  const Aggregate& operator()(std::uint64_t k);
  double max_radius() const { return 0.5 * p_.diameter_max; }

 private:
  AggregationParams p_;
  std::uint64_t seed_;
  Aggregate current_;
};

}  // namespace filmdem
