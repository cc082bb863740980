#pragma once
// Monte Carlo porosity of a film region, the z profile of solid fraction and the bulk region.
#include <cstdint>
#include <string>
#include <vector>

#include "filmdem/cli.hpp"
#include "filmdem/film.hpp"
#include "filmdem/options_fwd.hpp"
#include "filmdem/sphere_grid.hpp"

namespace filmdem {

struct Region {
  double zmin = 0, zmax = 0;
};

struct SolidProfile {
  double bin_width = 0;
  std::vector<double> z;               // bin centres, m
  std::vector<double> solid_fraction;  // sphere volume in the slab / slab volume
};

// Exact slab volumes of every sphere (spherical-segment formula) over z bins from the lowest to the
// highest sphere surface. Overlaps are counted twice: this profile only locates the bulk.
SolidProfile solid_fraction_profile(const Film& film, double bin_width);

// The bulk, where the solid-fraction profile is flat (docs/model.md, Analysis): the profile
// smoothed by a running mean over `smooth_length`, its plateau the median over the middle half of
// the film's solid, the bulk from the first bin (from the substrate) to the last bin (from the top)
// where the smoothed profile reaches (1 - tolerance) of the plateau, each end moved in by half the
// smoothing length. Throws DataError when that is thinner than two smoothing lengths.
Region bulk_region(const SolidProfile& profile, double tolerance, double smooth_length);

// The region between the walls, from the film's last wall_lower_position / wall_upper_position
// observables (written by dem-run). Throws DataError when the film has none.
Region wall_region(const Film& film, const std::string& where);

// The region options shared by porosity and psd (--region, --zmin/--zmax, the bulk rule's knobs).
struct RegionOptions {
  std::string region = "bulk";
  double zmin = 0, zmax = 0, bin_width = 2e-9, tolerance = 0.1;
  double smooth_length = 20e-9;  // about two primary diameters
  bool manual = false;
  void add_to(Cli& cli);
  void resolve(const boost::program_options::variables_map& vm);
  // The region for this film; `label` receives bulk, walls, all or manual.
  Region select(const Film& film, const SphereGrid& grid, const SolidProfile& profile,
                const std::string& where) const;
};

struct PorosityEstimate {
  double porosity = 0, standard_error = 0;
  long samples = 0;
};

// Fraction of uniformly random points of the region (all x, y of the box) outside every sphere.
// Point k is drawn from the counter-based stream (seed, 30, k): the estimate does not depend on the
// thread count. With target_error > 0, batches of 2^18 points are added until the standard error
// sqrt(phi (1 - phi) / n) falls below it (or max_samples is reached).
PorosityEstimate monte_carlo_porosity(const SphereGrid& grid, const Region& region, long samples,
                                      double target_error, long max_samples, std::uint64_t seed,
                                      bool quiet = true);

}  // namespace filmdem
