// psd: geometric pore size distribution (largest empty sphere containing each pore point).
#include <iostream>

#include "filmdem/cli.hpp"
#include "filmdem/error.hpp"
#include "filmdem/film_options.hpp"
#include "filmdem/pore_size.hpp"
#include "filmdem/results.hpp"

using namespace filmdem;

int main(int argc, char** argv) {
  return run_tool("psd", [&] {
    Cli cli(
        "psd", "FILM.h5 [options]",
        "Pore size distribution by the Bhattacharya-Gubbins geometric method in the bulk region:\n"
        "quantiles d2.5-d97.5 of Q2 (area-weighted) and of the volume-weighted distribution,\n"
        "Q2, Q3 and Q0 curves.",
        "psd film.h5 --tolerance 1e-3 --json");
    FilmReadOptions in;
    RegionOptions ro;
    PsdParams pp;
    bool json = false;
    cli.options().add_options()("tolerance", po::value(&pp.tolerance)->default_value(pp.tolerance),
                                "stop when Q2 changes less than this")(
        "batch", po::value(&pp.batch)->default_value(pp.batch),
        "pore points between convergence checks")(
        "min-points", po::value(&pp.min_points)->default_value(pp.min_points),
        "at least this many pore points")("max-points",
                                          po::value(&pp.max_points)->default_value(pp.max_points),
                                          "at most this many pore points")(
        "d-min", po::value(&pp.d_min)->default_value(pp.d_min),
        "diameters below this (m) are left out of every distribution")(
        "json", po::bool_switch(&json), "print one JSON object instead of TSV");
    ro.add_to(cli);
    cli.positive("tolerance");
    cli.at_least("d-min", 0);
    cli.at_least("batch", 1);
    cli.at_least("min-points", 1);
    cli.at_least("max-points", 1);
    in.add_to(cli.options());
    cli.inputs(1, 1);
    auto vm = cli.parse(argc, argv);
    ro.resolve(vm);
    if (pp.min_points > pp.max_points)
      throw UsageError("--min-points (" + std::to_string(pp.min_points) +
                       ") exceeds --max-points (" + std::to_string(pp.max_points) + ")");
    const std::string path = cli.common().inputs[0];
    const Film film = read_film(path, in.resolve());
    const SphereGrid grid(film);
    const Region reg = ro.select(film, grid, solid_fraction_profile(film, ro.bin_width), path);
    const PsdResult r =
        pore_size_distribution(grid, reg, pp, cli.common().seed, cli.common().quiet);
    Results res = psd_results(r, pp);
    res.labels.push_back({"region", ro.region});
    res.add("zmin", reg.zmin, "m");
    res.add("zmax", reg.zmax, "m");
    print_table(json ? results_json(res, false) : results_tsv(res), cli.common().output);
    if (!cli.common().output.empty()) {
      auto chain = film.provenance;
      chain.push_back(cli.provenance(vm, true));
      write_results(cli.common().output, res, chain);
    }
    return 0;
  });
}
