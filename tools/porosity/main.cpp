// porosity: Monte Carlo porosity of the bulk of a film (or between the walls, or a given range).
#include <iostream>

#include "filmdem/cli.hpp"
#include "filmdem/error.hpp"
#include "filmdem/film_options.hpp"
#include "filmdem/porosity.hpp"
#include "filmdem/results.hpp"

using namespace filmdem;

int main(int argc, char** argv) {
  return run_tool("porosity", [&] {
    Cli cli(
        "porosity", "FILM.h5 [options]",
        "Porosity by Monte Carlo points (a point is solid inside any primary) in the bulk region,\n"
        "where the z profile of solid fraction is flat, with its standard error.",
        "porosity film.h5 --target-error 1e-4 --json");
    FilmReadOptions in;
    RegionOptions ro;
    double per10 = 1e6, target = 0;
    long samples = 0, max_samples = 2000000000;
    bool json = false;
    cli.options().add_options()("points-per-10nm", po::value(&per10)->default_value(per10),
                                "sample density (paper: 1e6 per 10 nm)")(
        "samples", po::value(&samples)->default_value(0),
        "number of points (overrides the density)")(
        "target-error", po::value(&target)->default_value(0),
        "sample until the standard error is below this")(
        "max-samples", po::value(&max_samples)->default_value(max_samples),
        "cap for --target-error")("json", po::bool_switch(&json),
                                  "print one JSON object instead of TSV");
    ro.add_to(cli);
    cli.positive("points-per-10nm");
    cli.at_least("target-error", 0);
    cli.at_least("max-samples", 1);
    in.add_to(cli.options());
    cli.inputs(1, 1);
    auto vm = cli.parse(argc, argv);
    ro.resolve(vm);
    const std::string path = cli.common().inputs[0];
    const Film film = read_film(path, in.resolve());
    const SphereGrid grid(film);
    const SolidProfile profile = solid_fraction_profile(film, ro.bin_width);
    const Region reg = ro.select(film, grid, profile, path);
    if (samples <= 0)
      samples = std::max(1000l, static_cast<long>(per10 * (reg.zmax - reg.zmin) / 10e-9));
    const auto est = monte_carlo_porosity(grid, reg, samples, target, max_samples,
                                          cli.common().seed, cli.common().quiet);
    if (target > 0 && est.standard_error > target)
      throw DataError(path + ": --target-error " + std::to_string(target) +
                      " not reached: " + std::to_string(est.samples) +
                      " points (--max-samples) give a standard "
                      "error of " +
                      std::to_string(est.standard_error) + " (porosity " +
                      std::to_string(est.porosity) + "); raise --max-samples or the target");
    const double vp = sphere_volume(film), area = film.box.edges.x() * film.box.edges.y();
    const double veq = est.porosity < 1 ? vp / (1 - est.porosity) : 0.0;
    Results res;
    res.labels.push_back({"region", ro.region});
    res.add("porosity", est.porosity);
    res.add("standard_error", est.standard_error);
    res.add("zmin", reg.zmin, "m");
    res.add("zmax", reg.zmax, "m");
    res.add("particle_volume", vp, "m3");
    res.add("equivalent_volume", veq, "m3");
    res.add("equivalent_height", veq / area, "m");
    res.add("film_height", grid.z_max(), "m");
    res.add("samples", static_cast<double>(est.samples));
    res.add_array("profile_z", profile.z, "m");
    res.add_array("profile_solid_fraction", profile.solid_fraction);
    print_table(json ? results_json(res, false) : results_tsv(res), cli.common().output);
    if (!cli.common().output.empty()) {
      auto chain = film.provenance;
      chain.push_back(cli.provenance(vm, true));
      write_results(cli.common().output, res, chain);
    }
    return 0;
  });
}
