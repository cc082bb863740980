// dem-run: advance a film under the DEM model (stage `run`: any scene for a number of steps).
#include <cstring>
#include <iostream>

#include "filmdem/cli.hpp"
#include "filmdem/dem/stage.hpp"
#include "filmdem/error.hpp"
#include "filmdem/film_options.hpp"

using namespace filmdem;
using namespace filmdem::dem;

int main(int argc, char** argv) {
  return run_tool("dem-run", [&] {
    Cli cli("dem-run", "run FILM.h5 --config SCENE.ini --steps N -o OUT.h5 [options]",
            "Discrete element simulation of a film: contacts, adhesion, sinter bridges, walls.\n"
            "Stage `run` advances any scene (the INI file names its effects) for N steps.",
            "dem-run run film.h5 --config scene.ini --steps 10000 --observe-every 500 -o out.h5");
    Scene scene;
    FilmReadOptions in;
    StageOptions so;
    bool list = false;
    cli.options().add_options()("list-effects", po::bool_switch(&list),
                                "print the effects a scene can name and exit")(
        "steps", po::value(&so.steps)->default_value(0), "steps to run")(
        "observe-every", po::value(&so.observe_every)->default_value(so.observe_every),
        "observables interval (steps)")("trajectory", po::value(&so.trajectory_path),
                                        "write frames to this film file")(
        "trajectory-every", po::value(&so.trajectory_every)->default_value(0),
        "frame interval (steps)")("table", po::value(&so.table_path),
                                  "write the observables as TSV here ('-': stderr)");
    scene.add_options(cli.options());
    in.add_to(cli.options());
    cli.inputs(0, 2);
    auto vm = cli.parse(argc, argv);
    if (list) {
      for (const auto& e : effect_registry()) std::cout << e.name << "\t" << e.description << "\n";
      return 0;
    }
    const auto& args = cli.common().inputs;
    if (args.size() != 2 || args[0] != "run")
      throw UsageError("expected: dem-run run FILM.h5 ... (the stage, then the input film)");
    if (cli.common().output.empty()) throw UsageError("missing -o/--output");
    if (so.steps < 0 || so.observe_every < 1 || so.trajectory_every < 0)
      throw UsageError("--steps >= 0, --observe-every >= 1 and --trajectory-every >= 0 required");
    scene.resolve(vm);
    Film film = read_film(args[1], in.resolve());
    Engine engine(film, scene);
    const double limit = engine.stability_limit();
    if (scene.dt > scene.dt_safety * limit && !cli.common().quiet)
      std::cerr << "dem-run: warning: dt " << scene.dt << " s exceeds " << scene.dt_safety
                << " of the stability limit " << limit << " s\n";
    auto chain = film.provenance;
    chain.push_back(cli.provenance(vm, false));
    so.quiet = cli.common().quiet;
    so.diagnostic_path = cli.common().output == "-" ? "" : cli.common().output + ".diagnostic.h5";
    run_stage(engine, so, film, chain);
    Film out = engine.state();
    out.observables = film.observables;
    out.provenance = chain;
    write_film(cli.common().output, out);
    return 0;
  });
}
