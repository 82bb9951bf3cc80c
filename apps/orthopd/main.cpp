// orthopd: the command line of the OrthoPD peridynamic fracture solver.
//   orthopd run SCENE [--out DIR] [--threads N] [--set key=value ...] [--no-images] [--no-fields]
//               [--checkpoint-interval SECONDS] [--precision double|mixed]
//   orthopd run --resume DIR [--threads N]
//   orthopd ensemble SCENE --seeds N [--first-seed S] [--threads T] [--out DIR] [--set key=value ...]
//                    [--images] [--fields] [--precision double|mixed]
//   orthopd info SCENE [--set key=value ...] [--ranks N]
//   orthopd stability [--out FILE] [--steps N]   the stability matrix (docs/stability.md)

#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <omp.h>

#include "orthopd/discretization/communicator.hpp"
#include "orthopd/model/model.hpp"
#include "orthopd/output/checkpoint.hpp"
#include "orthopd/output/run_folder.hpp"
#include "orthopd/scene/scene_loader.hpp"
#include "orthopd/solvers/ensemble.hpp"
#include "orthopd/solvers/quasi_static.hpp"
#include "orthopd/solvers/run.hpp"
#include "orthopd/solvers/stability_study.hpp"
#include "orthopd/support/atomic_file.hpp"
#include "orthopd/support/errors.hpp"

namespace {

namespace fs = std::filesystem;

// SIGINT, SIGTERM and SIGHUP (a closed terminal, a dropped ssh session) ask the run to
// stop at the end of its step (run.hpp); a second one acts as usual (SA_RESETHAND).
volatile std::sig_atomic_t stop_signal = 0;
extern "C" void request_stop(int signal) { stop_signal = signal; }

void install_stop_handlers() {
  struct sigaction action {};
  action.sa_handler = request_stop;
  sigemptyset(&action.sa_mask);
  action.sa_flags = SA_RESETHAND;
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);
  sigaction(SIGHUP, &action, nullptr);
}

// The scene of the run in `dir`, as it ran (every default written out).
std::string scene_of_run(const std::string& dir) { return (fs::path(dir) / "scene.toml").string(); }

// The run folder to resume: it must hold the scene.toml and checkpoint.bin of a run.
void check_resumable(const std::string& dir) {
  if (!fs::is_directory(dir)) throw orthopd::InputError("cannot resume '" + dir + "': no such folder");
  orthopd::check_run_folder(dir);
  if (!fs::exists(scene_of_run(dir)))
    throw orthopd::InputError("cannot resume '" + dir + "': it has no scene.toml, so it is not a run folder");
  if (!fs::exists(fs::path(dir) / orthopd::checkpoint_file_name)) {
    std::ifstream metrics(fs::path(dir) / "metrics.json");
    std::string text((std::istreambuf_iterator<char>(metrics)), std::istreambuf_iterator<char>());
    if (text.find("\"complete\": true") != std::string::npos)
      throw orthopd::InputError("cannot resume '" + dir + "': its run is complete, there is nothing to continue");
    // The folder's own scene says what kind of run it held, whatever files a kill left.
    if (orthopd::load_scene(scene_of_run(dir)).quasi_static)
      throw orthopd::InputError("cannot resume '" + dir +
                                "': it holds a quasi-static run, and quasi-static runs write no checkpoint; "
                                "run its scene.toml again (orthopd run " +
                                scene_of_run(dir) + " --out DIR)");
    throw orthopd::InputError("cannot resume '" + dir + "': it has no " + orthopd::checkpoint_file_name +
                              " (a run writes one every output.checkpoint_interval, or --checkpoint-interval, "
                              "and when stopped by SIGINT or SIGTERM)");
  }
}

// The root rank writes the run folder, so it alone looks at it; every rank learns its
// answer, so that on several MPI ranks all of them stop on a refused folder (the root
// prints why).
void check_folder_on_root(const std::string& dir) {
  const orthopd::Communicator& world = orthopd::Communicator::world();
  std::string refusal;
  if (world.root()) {
    try {
      orthopd::check_new_run_folder(dir);
    } catch (const orthopd::InputError& e) {
      refusal = e.what();
    }
  }
  if (world.max(refusal.empty() ? 0 : 1)) throw orthopd::InputError(refusal);
}

std::vector<orthopd::Override> parse_overrides(const std::vector<std::string>& sets) {
  std::vector<orthopd::Override> out;
  for (const std::string& s : sets) out.push_back(orthopd::parse_override(s));
  return out;
}

// What the command line says: every command's options land here.
struct CommandLine {
  std::string scene_path, out_dir, order = "strips", kernel = "auto", resume_dir, checkpoint_interval, precision;
  std::vector<std::string> sets;
  int threads = 0;
  bool no_images = false, no_fields = false;
  std::int64_t seeds = 0, first_seed = 1;
  bool images = false, fields = false;  // an ensemble's, off unless asked
  int info_ranks = 0;
  std::string matrix_out;
  orthopd::StabilityOptions matrix;
};

struct Commands {
  CLI::App* run;
  CLI::App* ensemble;
  CLI::App* info;
  CLI::App* stability;
};

void add_point_order(CLI::App& command, std::string& order, const std::string& help) {
  command.add_option("--point-order", order, help)
      ->default_str("strips")
      ->check(CLI::IsMember({"strips", "row-major", "morton"}));
}

orthopd::PointOrder point_order(const std::string& order) {
  return order == "strips"      ? orthopd::PointOrder::column_strips
         : order == "row-major" ? orthopd::PointOrder::row_major
                                : orthopd::PointOrder::morton;
}

CLI::Option* add_precision(CLI::App& command, std::string& precision) {
  return command
      .add_option("--precision", precision,
                  "the force kernel's arithmetic: double or mixed (the same as --set numerics.precision=\"...\")")
      ->check(CLI::IsMember({"double", "mixed"}));
}

CLI::App* add_run_command(CLI::App& app, CommandLine& cl) {
  CLI::App* run = app.add_subcommand("run", "run a scene and write its results");
  CLI::Option* scene_opt = run->add_option("scene", cl.scene_path, "scene file (TOML)");
  CLI::Option* out_opt = run->add_option("--out", cl.out_dir, "output folder (default: runs/<scene name>)");
  run->add_option("--threads", cl.threads, "OpenMP threads (default: all cores)")->check(CLI::Range(1, 1024));
  CLI::Option* set_opt = run->add_option("--set", cl.sets, "override a scene key: --set time.dt=5e-9 (repeatable)");
  CLI::Option* interval_opt = run->add_option(
      "--checkpoint-interval", cl.checkpoint_interval,
      "write a checkpoint every SECONDS of simulated time (the same as --set output.checkpoint_interval=SECONDS)");
  CLI::Option* resume_opt = run->add_option(
      "--resume", cl.resume_dir, "continue the run in this folder from its checkpoint, as its scene.toml says");
  run->add_option("--kernel", cl.kernel, "force kernel build: auto (widest this CPU runs), scalar, sse2, avx2, avx512")
      ->default_str("auto");
  CLI::Option* precision_opt = add_precision(*run, cl.precision);
  add_point_order(*run, cl.order,
                  "storage order of the points: strips (rows inside column strips: fastest), row-major or morton; "
                  "results do not depend on it");
  CLI::Option* no_images_opt =
      run->add_flag("--no-images", cl.no_images, "write no damage images, whatever the scene's [output] asks");
  CLI::Option* no_fields_opt =
      run->add_flag("--no-fields", cl.no_fields, "write no field file (fields.h5), whatever the scene's [output] asks");
  for (CLI::Option* o : {scene_opt, out_opt, set_opt, interval_opt, precision_opt, no_images_opt, no_fields_opt})
    resume_opt->excludes(o);
  return run;
}

CLI::App* add_ensemble_command(CLI::App& app, CommandLine& cl) {
  CLI::App* e = app.add_subcommand(
      "ensemble", "run a Weibull scene for N seeds (material.weibull.seed = S, S+1, ...), one run folder each "
                  "(DIR/seed-0001/, ...), and summarise its crack times and counts (DIR/summary.json, summary.csv, "
                  "seeds.csv); run again into the same DIR, it keeps the seeds already done");
  e->add_option("scene", cl.scene_path, "scene file (TOML) with a [material.weibull] table")->required();
  e->add_option("--seeds", cl.seeds, "number of seeds N (>= 1)")->required();
  e->add_option("--first-seed", cl.first_seed, "first seed S (>= 0)")->default_val(1);
  e->add_option("--out", cl.out_dir, "ensemble folder (default: runs/ensembles/<scene name>)");
  e->add_option("--threads", cl.threads, "OpenMP threads of each seed's run (default: all cores)")
      ->check(CLI::Range(1, 1024));
  e->add_option("--set", cl.sets, "override a scene key for every seed (repeatable; not the seed)");
  add_precision(*e, cl.precision);
  CLI::Option* images =
      e->add_flag("--images", cl.images,
                  "write the damage images the scene's [output] asks for (an ensemble writes none by default)");
  CLI::Option* fields = e->add_flag(
      "--fields", cl.fields, "write the field file the scene's [output] asks for (an ensemble writes none by default)");
  e->add_flag("--no-images", cl.no_images, "write no damage images (the default of an ensemble)")->excludes(images);
  e->add_flag("--no-fields", cl.no_fields, "write no field file (the default of an ensemble)")->excludes(fields);
  return e;
}

CLI::App* add_info_command(CLI::App& app, CommandLine& cl) {
  CLI::App* info = app.add_subcommand("info", "print the derived values of a scene without running it");
  info->add_option("scene", cl.scene_path, "scene file (TOML)")->required();
  info->add_option("--set", cl.sets, "override a scene key (repeatable)");
  add_point_order(*info, cl.order, "storage order of the points (as for run)");
  info->add_option("--ranks", cl.info_ranks,
                   "instead: how the plate splits over N MPI ranks (points, ghosts, bytes exchanged per step)")
      ->check(CLI::Range(1, 1 << 20));
  return info;
}

CLI::App* add_stability_command(CLI::App& app, CommandLine& cl) {
  CLI::App* stability = app.add_subcommand(
      "stability",
      "run the stability matrix on small built-in plates (E1/E2, Weibull m, horizon, dt) and write it as JSON");
  stability->add_option("--out", cl.matrix_out, "JSON file (default: standard output)");
  stability->add_option("--threads", cl.threads, "OpenMP threads (default: all cores)")->check(CLI::Range(1, 1024));
  stability->add_option("--steps", cl.matrix.elastic_steps, "steps of each elastic run")
      ->default_val(cl.matrix.elastic_steps)
      ->check(CLI::Range(100, 1000000));
  stability->add_option("--bisection-steps", cl.matrix.bisection_steps, "steps of each bisection run")
      ->default_val(cl.matrix.bisection_steps)
      ->check(CLI::Range(100, 1000000));
  return stability;
}

Commands add_commands(CLI::App& app, CommandLine& cl) {
  app.require_subcommand(1);
  app.set_version_flag("--version",
                       std::string("orthopd ") + orthopd::version() + " (revision " + orthopd::revision() + ")");
  return {add_run_command(app, cl), add_ensemble_command(app, cl), add_info_command(app, cl),
          add_stability_command(app, cl)};
}

// The first word, when it is neither an option nor a command (CLI11 alone answers "A
// subcommand is required" to a misspelt one), is refused by name.
void refuse_unknown_command(const CLI::App& app, int argc, char** argv) {
  if (argc < 2 || argv[1][0] == '-') return;
  const std::string word = argv[1];
  const std::vector<const CLI::App*> commands = app.get_subcommands([](const CLI::App*) { return true; });
  std::string names;
  for (std::size_t i = 0; i < commands.size(); ++i) {
    if (commands[i]->get_name() == word) return;
    names += (i == 0 ? "" : i + 1 == commands.size() ? " and " : ", ") + commands[i]->get_name();
  }
  throw orthopd::InputError("unknown command '" + word + "': the commands are " + names + " (orthopd --help)");
}

// Throws CLI::ParseError for what CLI11 or the run command refuses.
void parse(CLI::App& app, const Commands& c, int argc, char** argv, CommandLine& cl) {
  refuse_unknown_command(app, argc, argv);
  app.parse(argc, argv);
  if (c.run->parsed() && cl.scene_path.empty() && cl.resume_dir.empty())
    throw CLI::ValidationError("orthopd run needs a scene file (orthopd run SCENE) or the folder of a run to "
                               "continue (orthopd run --resume DIR)");
  if (!cl.checkpoint_interval.empty()) cl.sets.push_back("output.checkpoint_interval=" + cl.checkpoint_interval);
  if (!cl.precision.empty()) cl.sets.push_back("numerics.precision=\"" + cl.precision + "\"");
}

int run_stability(const CommandLine& cl) {
  if (orthopd::Communicator::world().size() > 1)
    throw orthopd::InputError("orthopd stability runs on one process: start it without mpirun");
  const std::string json =
      orthopd::stability_json(
          cl.matrix, orthopd::run_stability_matrix(orthopd::stability_cases(cl.matrix), cl.matrix, /*progress=*/true)) +
      "\n";
  if (cl.matrix_out.empty()) std::cout << json;
  else orthopd::write_file_atomic(cl.matrix_out, json);
  return orthopd::exit_ok;
}

int run_ensemble_command(const CLI::App& ensemble, const CommandLine& cl) {
  orthopd::EnsembleOptions options;
  options.scene_path = cl.scene_path;
  options.overrides = parse_overrides(cl.sets);
  options.switches = {!cl.images, !cl.fields};
  options.seeds = cl.seeds;
  options.first_seed = cl.first_seed;
  if (ensemble.count("--out") > 0) orthopd::check_out_option(cl.out_dir);
  options.out_dir = cl.out_dir;
  options.progress = true;
  options.stop = &stop_signal;
  install_stop_handlers();
  const orthopd::EnsembleResult r = orthopd::run_ensemble(options);
  std::printf("%s: %lld seeds (%lld kept, %lld run) in %.1f s\n  summary in %s/summary.json\n", cl.scene_path.c_str(),
              static_cast<long long>(cl.seeds), static_cast<long long>(r.kept), static_cast<long long>(r.ran), r.wall_s,
              r.out_dir.c_str());
  return orthopd::exit_ok;
}

// The scene of the command line, or of the run folder to resume (whose folder the run
// then writes).
orthopd::Scene command_scene(CommandLine& cl) {
  if (!cl.resume_dir.empty()) {
    check_resumable(cl.resume_dir);
    cl.scene_path = scene_of_run(cl.resume_dir);
    cl.out_dir = cl.resume_dir;
  }
  // Known to the loader, so that the keys of an output not written refuse nothing; in the
  // resolved scene too (scene.toml), so that it runs again as this run did.
  return orthopd::load_scene(cl.scene_path, parse_overrides(cl.sets), {cl.no_images, cl.no_fields});
}

// The run folder is refused before the model is built.
void choose_run_folder(const CLI::App& run, CommandLine& cl, const orthopd::Scene& scene) {
  if (run.count("--out") > 0) orthopd::check_out_option(cl.out_dir);
  if (cl.out_dir.empty()) cl.out_dir = (fs::path("runs") / scene.name).string();
  if (cl.resume_dir.empty()) check_folder_on_root(cl.out_dir);
}

int print_info(const CommandLine& cl, const orthopd::Model& model) {
  if (!orthopd::Communicator::world().root()) return orthopd::exit_ok;
  if (cl.info_ranks > 0) {
    if (model.scene.quasi_static) throw orthopd::InputError(cl.scene_path + ": quasi-static scenes run on one process");
    std::cout << orthopd::decomposition_json(model, cl.info_ranks) << "\n";
    return orthopd::exit_ok;
  }
  std::cout << (model.scene.quasi_static ? orthopd::static_derived_json(model, orthopd::build_static_setup(model))
                                         : orthopd::derived_json(model))
            << "\n";
  return orthopd::exit_ok;
}

int run_scene(const CommandLine& cl, orthopd::Model& model) {
  const orthopd::Communicator& world = orthopd::Communicator::world();
  orthopd::RunOptions options;
  options.out_dir = cl.out_dir;
  options.progress = true;
  options.resume = !cl.resume_dir.empty();
  options.stop = &stop_signal;
  install_stop_handlers();
  if (model.scene.quasi_static && world.size() > 1)
    throw orthopd::InputError(cl.scene_path + ": quasi-static scenes run on one process: start it without mpirun");
  if (model.scene.quasi_static) orthopd::run_quasi_static(model, options);
  else orthopd::run_model(model, options);
  if (world.root()) std::printf("  results in %s\n", cl.out_dir.c_str());
  return orthopd::exit_ok;
}

// The command the command line names, once parsed.
int perform(const Commands& c, CommandLine& cl) {
  if (cl.threads > 0) omp_set_num_threads(cl.threads);
  if (c.stability->parsed()) return run_stability(cl);
  if (c.ensemble->parsed()) return run_ensemble_command(*c.ensemble, cl);
  const orthopd::Scene scene = command_scene(cl);
  const orthopd::PointOrder order = point_order(cl.order);
  if (c.run->parsed()) choose_run_folder(*c.run, cl, scene);
  // On a terminal, a build of over a second shows a bar.
  orthopd::SetupProgress setup_progress(orthopd::Communicator::world().root());
  orthopd::Model model = orthopd::build_model(scene, order, orthopd::parse_isa(cl.kernel), 0, &setup_progress);
  return c.info->parsed() ? print_info(cl, model) : run_scene(cl, model);
}

// What a command does after an error: alone, it returns the exit code. On several MPI
// ranks, an input error (the same scene on every rank, so every rank finds it before any
// exchange) is printed by the root and every rank returns; any other error may be one
// rank's alone, so it ends every rank (MPI_Abort) rather than leave the others waiting.
int fail(int code, const char* what, const std::string& message, bool same_on_every_rank) {
  const orthopd::Communicator& world = orthopd::Communicator::world();
  if (world.size() == 1 || same_on_every_rank) {
    if (world.root()) std::fprintf(stderr, "orthopd: %s%s\n", what, message.c_str());
    return code;
  }
  std::fprintf(stderr, "orthopd: rank %d of %d: %s%s\n", world.rank(), world.size(), what, message.c_str());
  std::fflush(stderr);
  orthopd::MpiSession::abort(code);
}

// The exit code of a command: orthopd::exit_ok, or the one of what it threw (errors.hpp).
template <class Command>
int exit_code(const CLI::App& app, Command&& command) {
  try {
    return command();
  } catch (const CLI::ParseError& e) {  // CLI11 prints the message, or the help a --help asks for
    return app.exit(e) == 0 ? orthopd::exit_ok : orthopd::exit_bad_input;
  } catch (const orthopd::InputError& e) {
    return fail(orthopd::exit_bad_input, "error: ", e.what(), true);
  } catch (const orthopd::NumericalError& e) {
    // Found from values every rank holds (run.cpp), so on every rank at once.
    return fail(orthopd::exit_numerical, "numerical failure: ", e.what(), true);
  } catch (const orthopd::Stopped& e) {
    if (orthopd::Communicator::world().root())
      std::fprintf(stderr, "\northopd: %s\n", e.what());  // every rank stops at the same step
    return orthopd::exit_stopped;
  } catch (const orthopd::IoError& e) {
    return fail(orthopd::exit_io, "I/O error: ", e.what(), false);
  } catch (const std::exception& e) {
    return fail(orthopd::exit_internal, "internal error: ", e.what(), false);
  }
}

}  // namespace

int main(int argc, char** argv) {
  orthopd::MpiSession mpi(argc, argv);
  CLI::App app{"OrthoPD: orthotropic bond-based peridynamic fracture solver"};
  CommandLine cl;
  const Commands commands = add_commands(app, cl);
  return exit_code(app, [&] {
    parse(app, commands, argc, argv, cl);
    return perform(commands, cl);
  });
}
