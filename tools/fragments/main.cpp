// fragments: aggregate fragmentation by broken sinter bridges.
#include <cmath>
#include <iostream>

#include "filmdem/cli.hpp"
#include "filmdem/error.hpp"
#include "filmdem/film_options.hpp"
#include "filmdem/fragments.hpp"
#include "filmdem/results.hpp"

using namespace filmdem;

int main(int argc, char** argv) {
  return run_tool("fragments", [&] {
    Cli cli("fragments", "FILM.h5 [options]",
            "Connected components over intact sinter bridges: aggregate sizes before and after,\n"
            "single primaries, bridges broken in normal and tangential mode and where they broke.",
            "fragments compacted.h5 --json");
    FilmReadOptions in;
    double bin = 100e-9;
    bool json = false;
    cli.options().add_options()("z-bin", po::value(&bin)->default_value(bin),
                                "bin width of the broken-bridge z histogram (m)")(
        "json", po::bool_switch(&json), "print one JSON object instead of TSV");
    in.add_to(cli.options());
    cli.within("z-bin", 1e-10, 1);
    cli.inputs(1, 1);
    auto vm = cli.parse(argc, argv);
    const std::string path = cli.common().inputs[0];
    const Film film = read_film(path, in.resolve());
    const FragmentStats s = fragment_statistics(film, path);
    const double b0 = static_cast<double>(s.bridges_initial);
    Results res;
    res.add("aggregates", static_cast<double>(s.sizes_after.size()));
    res.add("aggregates_initial", static_cast<double>(s.sizes_before.size()));
    res.add("median_size", s.median_after);
    res.add("median_size_initial", s.median_before);
    res.add("single_fraction", s.single_fraction_after);
    res.add("single_fraction_initial", s.single_fraction_before);
    res.add("single_primary_fraction", s.single_primary_fraction);
    res.add("bridges_initial", b0);
    res.add("bridges_broken_normal", static_cast<double>(s.broken_normal));
    res.add("bridges_broken_tangential", static_cast<double>(s.broken_tangential));
    res.add("broken_fraction_normal", static_cast<double>(s.broken_normal) / b0);
    res.add("broken_fraction_tangential", static_cast<double>(s.broken_tangential) / b0);
    std::vector<double> before(s.sizes_before.begin(), s.sizes_before.end());
    std::vector<double> after(s.sizes_after.begin(), s.sizes_after.end());
    res.add_array("sizes_initial", before);
    res.add_array("sizes", after);
    // Histogram of broken-bridge heights over the film's z range.
    double top = 0;
    for (std::size_t i = 0; i < film.size(); ++i)
      top = std::max(top, film.position[i].z() + film.radius[i]);
    const int nbins = std::max(1, static_cast<int>(std::ceil(top / bin)));
    std::vector<double> hist(nbins, 0.0), edges;
    for (int k = 0; k <= nbins; ++k) edges.push_back(k * bin);
    for (double z : s.broken_z) hist[std::clamp(static_cast<int>(z / bin), 0, nbins - 1)] += 1;
    res.add_array("broken_z_edges", edges, "m");
    res.add_array("broken_z_counts", hist);
    res.add_array("broken_z", s.broken_z, "m");
    print_table(json ? results_json(res, false) : results_tsv(res), cli.common().output);
    if (!cli.common().output.empty()) {
      auto chain = film.provenance;
      chain.push_back(cli.provenance(vm, false));
      write_results(cli.common().output, res, chain);
    }
    return 0;
  });
}
