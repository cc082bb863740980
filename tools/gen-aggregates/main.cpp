// gen-aggregates: a library of fractal aggregates of polydisperse primaries (tunable CCA).
#include <iostream>

#include "filmdem/aggregation.hpp"
#include "filmdem/cli.hpp"
#include "filmdem/error.hpp"

using namespace filmdem;

int main(int argc, char** argv) {
  return run_tool("gen-aggregates", [&] {
    Cli cli("gen-aggregates", "(--primaries N | --aggregates M) [options] -o LIB.h5",
            "Builds fractal aggregates (N = k_f (R_g/a)^D_f at every merge) of log-normal\n"
            "primaries by tunable cluster-cluster aggregation, each centred on its centre of mass.",
            "gen-aggregates --primaries 20000 --df 1.8 --kf 1.3 --seed 7 -o lib.h5");
    AggregationParams params;
    long primaries = 0, aggregates = 0;
    cli.options().add_options()("primaries", po::value(&primaries),
                                "stop once this many primaries are generated")(
        "aggregates", po::value(&aggregates), "generate exactly this many aggregates");
    add_aggregation_options(cli.options(), params);
    cli.inputs(0, 0);
    cli.needs_output(true);
    auto vm = cli.parse(argc, argv);
    finish_aggregation_options(vm, params);
    if ((primaries > 0) == (aggregates > 0))
      throw UsageError("give exactly one of --primaries N or --aggregates M (positive)");
    const auto sizes = plan_sizes(params, cli.common().seed, primaries, aggregates);
    const auto lib = build_library(params, cli.common().seed, sizes, cli.common().quiet);
    Film film = library_to_film(lib);
    film.provenance.push_back(cli.provenance(vm, true));
    write_film(cli.common().output, film);
    if (!cli.common().quiet) {
      const FractalFit fit = fit_fractal_law(lib);
      std::cerr << "gen-aggregates: " << lib.size() << " aggregates, " << film.size()
                << " primaries\n  fitted over the ensemble: D_f = " << fit.fractal_dimension
                << ", k_f = " << fit.fractal_prefactor << " (R^2 = " << fit.r_squared << ")\n"
                << "  mass-mobility D_fm, k_m: not computed (needs a mobility-diameter model of "
                   "the gas flow, which the generator does not have)\n";
    }
    return 0;
  });
}
