// deposit: ballistic deposition of aggregates into a film periodic in x and y.
#include <iostream>

#include "filmdem/cli.hpp"
#include "filmdem/deposition.hpp"
#include "filmdem/error.hpp"

using namespace filmdem;

int main(int argc, char** argv) {
  return run_tool("deposit", [&] {
    Cli cli(
        "deposit", "[LIB.h5|-] [--primaries N | --aggregates M | --height H] [options] -o FILM.h5",
        "Drops aggregates from a library (or generated on the fly when no library is given)\n"
        "straight down onto the substrate z = 0 of a box periodic in x and y. A library with no\n"
        "target deposits each of its aggregates once; without a library the target defaults\n"
        "to the paper's 600,000 primaries.",
        "gen-aggregates --primaries 20000 -o - | deposit - --box 4e-7,4e-7 --seed 2 -o film.h5");
    DepositionParams dp;
    AggregationParams ap;
    bool reuse = false;
    std::string box = "2e-6,2e-6";
    cli.options().add_options()("box", po::value(&box)->default_value(box),
                                "lateral box LX,LY (m)")(
        "primaries", po::value(&dp.target_primaries)->default_value(dp.target_primaries),
        "stop at this many primaries (default without a library; with one, the whole library)")(
        "aggregates", po::value(&dp.target_aggregates)->default_value(0),
        "stop at this many aggregates (overrides --primaries)")(
        "height", po::value(&dp.target_height)->default_value(0),
        "stop once the film is this high (m; overrides the others)")(
        "max-primaries", po::value(&dp.max_primaries)->default_value(dp.max_primaries),
        "never grow the film beyond this many primaries (an error if a target needs more)")(
        "reuse-library", po::bool_switch(&reuse),
        "a target beyond the library drops its aggregates again (said on stderr)");
    po::options_description gen("On-the-fly generation (no library given)");
    add_aggregation_options(gen, ap);
    cli.options().add(gen);
    cli.inputs(0, 1);
    cli.needs_output(true);
    auto vm = cli.parse(argc, argv);
    finish_aggregation_options(vm, ap);
    const auto edges = parse_list(box, "box");
    if (edges.size() != 2) throw UsageError("--box needs LX,LY");
    dp.box_x = edges[0];
    dp.box_y = edges[1];
    dp.validate();
    const std::uint64_t seed = cli.common().seed;

    Film lib_film;
    DepositionSummary sum;
    Film film;
    if (!cli.common().inputs.empty()) {
      const std::string in = cli.common().inputs[0];
      lib_film = read_film(in);
      const std::string name = in == "-" ? "<stdin>" : in;
      LibrarySource src(film_to_library(lib_film, name), seed, reuse, name);
      const bool targets_given = !vm["primaries"].defaulted() || !vm["aggregates"].defaulted() ||
                                 !vm["height"].defaulted();
      film = deposit_library(src, dp, targets_given, seed, cli.common().quiet, sum);
    } else {
      GeneratedSource src(ap, seed);
      film = deposit(std::ref(src), src.max_radius(), dp, seed, cli.common().quiet, sum);
    }
    film.provenance = lib_film.provenance;
    film.provenance.push_back(cli.provenance(vm, true));
    write_film(cli.common().output, film);
    if (!cli.common().quiet)
      std::cerr << "deposit: " << sum.aggregates << " aggregates, " << sum.primaries
                << " primaries; film height " << sum.height * 1e9 << " nm, porosity "
                << sum.porosity << " (1 - V_p / (A h))\n";
    return 0;
  });
}
