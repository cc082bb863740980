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
        "Q2 (area-weighted, as the paper's Fig. 4), volume- and number-weighted forms.",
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
        "at least this many pore points")(
        "max-points", po::value(&pp.max_points)->default_value(pp.max_points),
        "at most this many pore points")("d-min", po::value(&pp.d_min)->default_value(pp.d_min),
                                         "diameters below this (m) are left out of Q2")(
        "json", po::bool_switch(&json), "print one JSON object instead of TSV");
    ro.add_to(cli);
    cli.positive("tolerance");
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
    Results res;
    res.labels.push_back({"region", ro.region});
    const char* names[] = {"d2.5", "d25", "d50", "d75", "d97.5"};
    const double qs[] = {0.025, 0.25, 0.5, 0.75, 0.975};
    for (int k = 0; k < 5; ++k)
      res.add(names[k], weighted_quantile(r.diameters, 1, pp.d_min, qs[k]), "m");
    res.add("d_max", *std::max_element(r.diameters.begin(), r.diameters.end()), "m");
    res.add("d50_volume", weighted_quantile(r.diameters, 0, pp.d_min, 0.5), "m");
    res.add("d50_number", weighted_quantile(r.diameters, 3, pp.d_min, 0.5), "m");
    res.add("samples", static_cast<double>(r.points));
    res.add("last_change", r.last_change);
    res.add("zmin", reg.zmin, "m");
    res.add("zmax", reg.zmax, "m");
    std::vector<double> grid_d;
    for (int k = 0; k < 200; ++k) grid_d.push_back(0.5e-9 * std::pow(1000.0, k / 199.0));
    res.add_array("diameter", grid_d, "m");
    res.add_array("Q2", weighted_cdf(r.diameters, 1, pp.d_min, grid_d));
    res.add_array("Q3", weighted_cdf(r.diameters, 0, pp.d_min, grid_d));
    res.add_array("Q0", weighted_cdf(r.diameters, 3, pp.d_min, grid_d));
    res.add_array("sampled_diameters", r.diameters, "m");
    print_table(json ? results_json(res, false) : results_tsv(res), cli.common().output);
    if (!cli.common().output.empty()) {
      auto chain = film.provenance;
      chain.push_back(cli.provenance(vm, true));
      write_results(cli.common().output, res, chain);
    }
    return 0;
  });
}
