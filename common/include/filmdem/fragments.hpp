#pragma once
// Aggregate fragmentation: connected components over intact sinter bridges.
#include <cstdint>
#include <vector>

#include "filmdem/film.hpp"

namespace filmdem {

// Component label per particle (0..count-1, numbered by first particle) over the given bridges;
// `intact_only` ignores broken bridges.
std::vector<std::int64_t> bridge_components(std::size_t particles,
                                            const std::vector<SinterBridge>& bridges,
                                            bool intact_only, std::size_t& count);

struct FragmentStats {
  std::vector<std::int64_t> sizes_before, sizes_after;  // primaries per aggregate
  double median_before = 0, median_after = 0;
  double single_fraction_before = 0, single_fraction_after = 0;  // of aggregates
  double single_primary_fraction = 0;                            // of primaries, after
  long bridges_initial = 0, broken_normal = 0, broken_tangential = 0;
  std::vector<double> broken_z;  // z of broken-bridge midpoints at failure
};

// Before: components over every bridge the film was created with (intact or broken); after: over
// intact bridges only. Throws DataError when the film has no bridges.
FragmentStats fragment_statistics(const Film& film, const std::string& where);

// Median of aggregate sizes (number-weighted, lower median for even counts).
double median_size(std::vector<std::int64_t> sizes);

}  // namespace filmdem
