// dem-run: advance a film under the DEM model, one stage per call (run, equilibrate, compact,
// release); checkpoints on a schedule and on SIGINT/SIGTERM, --resume continues one exactly.
// Built with -DFILMDEM_MPI=ON it also runs distributed: mpirun -np N dem-run ...
#include <iostream>

#include "filmdem/cli.hpp"
#include "filmdem/dem/stage_command.hpp"
#include "filmdem/error.hpp"
#include "filmdem/film_options.hpp"

using namespace filmdem;
using namespace filmdem::dem;

int main(int argc, char** argv) {
  auto comm = start_parallel(argc, argv);
  const int status = run_tool("dem-run", [&] {
    Cli cli(
        "dem-run", "STAGE FILM.h5 -o OUT.h5 [--config SCENE.ini] [options]",
        "Discrete element simulation of a film: contacts, adhesion, sinter bridges, walls.\n"
        "Stages: run (any scene, --steps N), equilibrate (drag until the kinetic energy is\n"
        "steady), compact (wall down to --target-pressure), release (wall up, porosity "
        "steady).",
        "dem-run compact eq.h5 --target-pressure 1.2e6 --wall-speed 10 --config scene.ini -o c.h5");
    StageCommand c;
    FilmReadOptions in;
    bool list = false;
    std::string balance;
    auto& so = c.stage;
    cli.options().add_options()(
        "list-effects", po::bool_switch(&list),
        "print the effects and the authors' conventions a scene can name and exit")(
        "steps", po::value(&c.run_steps)->default_value(0), "stage run: steps")(
        "observe-every", po::value(&so.observe_every)->default_value(so.observe_every),
        "observables interval (steps)")("trajectory", po::value(&so.trajectory_path),
                                        "write frames to this film file")(
        "trajectory-every", po::value(&so.trajectory_every)->default_value(0),
        "frame interval (steps)")("table", po::value(&so.table_path),
                                  "write the stage's observables as TSV here ('-': stderr)")(
        "checkpoint", po::value(&c.checkpoint),
        "checkpoint file (default OUT.checkpoint.h5; removed when the stage ends)")(
        "checkpoint-every", po::value(&so.checkpoint_every)->default_value(0),
        "checkpoint interval (steps); 0: only on SIGINT/SIGTERM")(
        "resume", po::value(&c.resume), "continue the interrupted stage from this checkpoint")(
        "rebalance-threshold", po::value(&c.rebalance_threshold)->default_value(1.1),
        "distributed runs: re-cut the columns when the busiest rank has this times the mean")(
        "min-primaries-per-block", po::value(&c.min_primaries_per_block)->default_value(2048),
        "threads split the passes into blocks of at least this many primaries (a smaller film "
        "runs on fewer threads: measured faster)")(
        "rebalance-by", po::value(&balance)->default_value("work"),
        "distributed runs: count every rank as equally fast (work) or weigh its list work by "
        "feedback on its measured compute time (time)");
    c.scene.add_options(cli.options());
    c.protocol.add_options(cli.options());
    in.add_to(cli.options());
    cli.inputs(0, 2);
    auto vm = cli.parse(argc, argv);
    if (list) {
      for (const auto& e : effect_registry()) std::cout << e.name << "\t" << e.description << "\n";
      std::cout << "\nThe authors' code's conventions (authors.conventions; none by default):\n";
      for (const auto& k : convention_registry())
        std::cout << k.name << "\t" << (k.defect ? "defect: " : "convention: ") << k.description
                  << "\n";
      return 0;
    }
    const auto& args = cli.common().inputs;
    if (args.empty()) throw UsageError("expected: dem-run STAGE FILM.h5 -o OUT.h5");
    c.kind = parse_stage(args[0]);
    if (args.size() != 2 && c.resume.empty())
      throw UsageError("expected the input film after the stage (or --resume CHECKPOINT)");
    if (cli.common().output.empty()) throw UsageError("missing -o/--output");
    if (c.run_steps < 0) throw UsageError("--steps must be >= 0");
    if (!(c.rebalance_threshold >= 1)) throw UsageError("--rebalance-threshold must be >= 1");
    if (c.min_primaries_per_block < 1) throw UsageError("--min-primaries-per-block must be >= 1");
    if (balance != "work" && balance != "time") throw UsageError("--rebalance-by: work or time");
    c.rebalance_by_time = balance == "time";
    if (so.observe_every < 1 || so.trajectory_every < 0 || so.checkpoint_every < 0)
      throw UsageError("--observe-every >= 1, --trajectory-every and --checkpoint-every >= 0");
    for (const auto& [path, option] :
         {std::pair{so.table_path, "--table"}, std::pair{so.trajectory_path, "--trajectory"},
          std::pair{c.checkpoint, "--checkpoint"}})
      if (!path.empty() && path != "-") cli.check_output(path, option);
    c.scene.resolve(vm);
    c.protocol.resolve(c.kind);
    c.input = args.size() == 2 ? args[1] : "";
    c.output = cli.common().output;
    c.read = in.resolve();
    so.quiet = cli.common().quiet;
    c.comm = comm;
    run_stage_command(c, cli.provenance(vm, false));
    return 0;
  });
  if (status != 0 && status < 128) fatal_exit(status);  // the other ranks would wait forever
  return status;
}
