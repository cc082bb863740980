#pragma once
// Tunable cluster-cluster aggregation (Filippov, Zurita & Rosner, J. Colloid Interface Sci. 229
// (2000) 261) with polydisperse primaries as in FracVAL (Moran et al., Comput. Phys. Commun. 239
// (2019) 225). Every cluster from three primaries on obeys N = k_f (R_g / a)^D_f exactly, with
//   R_g^2 = sum_i m_i (|x_i - x_cm|^2 + 3/5 r_i^2) / sum_i m_i,   m_i ~ r_i^3,
//   a     = geometric mean of the primaries' radii,
// i.e. the primaries count as solid spheres (FracVAL's definition).
#include <cstdint>
#include <string>
#include <vector>

#include "filmdem/film.hpp"
#include "filmdem/options_fwd.hpp"

namespace filmdem {

struct AggregationParams {
  double fractal_dimension = 1.8;   // D_f, paper sec. 2.2.1
  double fractal_prefactor = 1.3;   // k_f, paper sec. 2.2.1
  double diameter_median = 9.0e-9;  // primary diameter, log-normal median (m), paper sec. 2.2.1
  double diameter_gsd = 1.45;       // geometric standard deviation, paper sec. 2.2.1
  double diameter_min = 5.0e-9;     // truncation (m): the authors' example spans 5-20 nm
  double diameter_max = 20.0e-9;
  double size_median = 35;            // aggregate size N, log-normal median (paper: median 35)
  double size_gsd = 1.6;              // (assumed) geometric standard deviation of N
  int size_min = 13, size_max = 128;  // paper: 13-128 primaries
  int fixed_size = 0;                 // > 0: every aggregate has this many primaries
  std::vector<int> size_list;         // non-empty: aggregate sizes, used in turn
  double touch_tolerance = 1e-6;      // relative: |x_i - x_j| >= (1 - tol)(r_i + r_j)
  int max_attempts = 200;             // rebuilds of one aggregate before giving up
  void validate() const;              // throws UsageError
};

// Registers the generator's options (shared by gen-aggregates and deposit's on-the-fly mode).
void add_aggregation_options(boost::program_options::options_description& d, AggregationParams& p);
// Converts the options given in nm (--dp-*) to SI and reads the size list file; call after parse.
void finish_aggregation_options(const boost::program_options::variables_map& vm,
                                AggregationParams& p);

struct Aggregate {
  std::vector<Vec3> position;  // relative to the centre of mass
  std::vector<double> radius;
  double radius_of_gyration = 0;  // by the definition above
  double mean_radius = 0;         // geometric mean radius a
};

// Size of aggregate `index` (deterministic in seed and index).
int aggregate_size(const AggregationParams& p, std::uint64_t seed, std::uint64_t index);
// Builds aggregate `index` with `n` primaries; deterministic in (seed, index). Throws DataError if
// no arrangement is found in max_attempts.
Aggregate build_aggregate(const AggregationParams& p, std::uint64_t seed, std::uint64_t index,
                          int n);
// Radius of gyration and geometric-mean radius by the definition above.
void gyration(const std::vector<Vec3>& x, const std::vector<double>& r, double& rg, double& a);

// Aggregate sizes until `primaries` are reached (or exactly `aggregates` of them when > 0).
std::vector<int> plan_sizes(const AggregationParams& p, std::uint64_t seed, long primaries,
                            long aggregates);
// Builds all aggregates in parallel (OpenMP); the result does not depend on the thread count.
std::vector<Aggregate> build_library(const AggregationParams& p, std::uint64_t seed,
                                     const std::vector<int>& sizes, bool quiet);

// The library as a film file: aggregate k's primaries labelled k, each centred on its own centre of
// mass; per-aggregate size, R_g and a stored under /filmdem.
Film library_to_film(const std::vector<Aggregate>& lib);
std::vector<Aggregate> film_to_library(const Film& f, const std::string& where);

// Least-squares fit of ln N = ln k_f + D_f ln(R_g/a) over an ensemble.
struct FractalFit {
  double fractal_dimension, fractal_prefactor, r_squared;
};
FractalFit fit_fractal_law(const std::vector<Aggregate>& lib);

}  // namespace filmdem
