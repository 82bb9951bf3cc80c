// orthopd: the command line of the OrthoPD peridynamic fracture solver.
//   orthopd run SCENE [--out DIR] [--threads N] [--set key=value ...] [--no-images] [--no-fields]
//               [--checkpoint-interval SECONDS]
//   orthopd run --resume DIR [--threads N]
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

#include "orthopd/checkpoint.hpp"
#include "orthopd/communicator.hpp"
#include "orthopd/errors.hpp"
#include "orthopd/model.hpp"
#include "orthopd/quasi_static.hpp"
#include "orthopd/run.hpp"
#include "orthopd/run_folder.hpp"
#include "orthopd/atomic_file.hpp"
#include "orthopd/scene_loader.hpp"
#include "orthopd/stability_study.hpp"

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

// The run folder to resume: it must hold the scene.toml and checkpoint.bin of a run.
void check_resumable(const std::string& dir) {
  if (!fs::is_directory(dir)) throw orthopd::InputError("cannot resume '" + dir + "': no such folder");
  orthopd::check_run_folder(dir);
  if (!fs::exists(fs::path(dir) / "scene.toml"))
    throw orthopd::InputError("cannot resume '" + dir + "': it has no scene.toml, so it is not a run folder");
  if (!fs::exists(fs::path(dir) / orthopd::checkpoint_file_name)) {
    std::ifstream metrics(fs::path(dir) / "metrics.json");
    std::string text((std::istreambuf_iterator<char>(metrics)), std::istreambuf_iterator<char>());
    if (text.find("\"complete\": true") != std::string::npos)
      throw orthopd::InputError("cannot resume '" + dir + "': its run is complete, there is nothing to continue");
    // The folder's own scene says what kind of run it held, whatever files a kill left.
    if (orthopd::load_scene((fs::path(dir) / "scene.toml").string()).quasi_static)
      throw orthopd::InputError("cannot resume '" + dir +
                                "': it holds a quasi-static run, and quasi-static runs write no checkpoint; "
                                "run its scene.toml again (orthopd run " + (fs::path(dir) / "scene.toml").string() +
                                " --out DIR)");
    throw orthopd::InputError("cannot resume '" + dir + "': it has no " + orthopd::checkpoint_file_name +
                              " (a run writes one every output.checkpoint_interval, or --checkpoint-interval, "
                              "and when stopped by SIGINT or SIGTERM)");
  }
}

// The first word, when it is neither an option nor a command (CLI11 alone answers "A
// subcommand is required" to a misspelt one); empty otherwise.
std::string unknown_command(int argc, char** argv) {
  if (argc < 2 || argv[1][0] == '-') return {};
  const std::string word = argv[1];
  for (const char* command : {"run", "info", "stability"})
    if (word == command) return {};
  return word;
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

}  // namespace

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

int main(int argc, char** argv) {
  orthopd::MpiSession mpi(argc, argv);
  const orthopd::Communicator& world = orthopd::Communicator::world();
  CLI::App app{"OrthoPD: orthotropic bond-based peridynamic fracture solver"};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string("orthopd ") + orthopd::version() + " (revision " +
                                        orthopd::revision() + ")");
  if (const std::string unknown = unknown_command(argc, argv); !unknown.empty()) {
    if (world.root())
      std::fprintf(stderr, "orthopd: error: unknown command '%s': the commands are run, info and stability "
                   "(orthopd --help)\n", unknown.c_str());
    return orthopd::exit_bad_input;
  }

  std::string scene_path, out_dir, order = "strips", kernel = "auto", resume_dir,
      checkpoint_interval;
  std::vector<std::string> sets;
  int threads = 0;
  bool no_images = false, no_fields = false;

  CLI::App* run = app.add_subcommand("run", "run a scene and write its results");
  CLI::Option* scene_opt = run->add_option("scene", scene_path, "scene file (TOML)");
  CLI::Option* out_opt = run->add_option("--out", out_dir, "output folder (default: runs/<scene name>)");
  run->add_option("--threads", threads, "OpenMP threads (default: all cores)")->check(CLI::Range(1, 1024));
  CLI::Option* set_opt = run->add_option("--set", sets, "override a scene key: --set time.dt=5e-9 (repeatable)");
  CLI::Option* interval_opt = run->add_option(
      "--checkpoint-interval", checkpoint_interval,
      "write a checkpoint every SECONDS of simulated time (the same as --set output.checkpoint_interval=SECONDS)");
  CLI::Option* resume_opt = run->add_option(
      "--resume", resume_dir, "continue the run in this folder from its checkpoint, as its scene.toml says");
  run->add_option("--kernel", kernel, "force kernel build: auto (widest this CPU runs), scalar, sse2, avx2, avx512")
      ->default_str("auto");
  run->add_option("--point-order", order,
                  "storage order of the points: strips (rows inside column strips: fastest), row-major or morton; "
                  "results do not depend on it")
      ->default_str("strips")
      ->check(CLI::IsMember({"strips", "row-major", "morton"}));
  CLI::Option* no_images_opt = run->add_flag("--no-images", no_images, "write no damage images, whatever the scene's [output] asks");
  CLI::Option* no_fields_opt =
      run->add_flag("--no-fields", no_fields, "write no field file (fields.h5), whatever the scene's [output] asks");
  for (CLI::Option* o : {scene_opt, out_opt, set_opt, interval_opt, no_images_opt, no_fields_opt}) resume_opt->excludes(o);

  CLI::App* info = app.add_subcommand("info", "print the derived values of a scene without running it");
  info->add_option("scene", scene_path, "scene file (TOML)")->required();
  info->add_option("--set", sets, "override a scene key (repeatable)");
  info->add_option("--point-order", order, "storage order of the points (as for run)")
      ->default_str("strips")
      ->check(CLI::IsMember({"strips", "row-major", "morton"}));
  int info_ranks = 0;
  info->add_option("--ranks", info_ranks,
                   "instead: how the plate splits over N MPI ranks (points, ghosts, bytes exchanged per step)")
      ->check(CLI::Range(1, 1 << 20));

  std::string matrix_out;
  orthopd::StabilityOptions matrix;
  CLI::App* stability = app.add_subcommand(
      "stability", "run the stability matrix on small built-in plates (E1/E2, Weibull m, horizon, dt) and write it as JSON");
  stability->add_option("--out", matrix_out, "JSON file (default: standard output)");
  stability->add_option("--threads", threads, "OpenMP threads (default: all cores)")->check(CLI::Range(1, 1024));
  stability->add_option("--steps", matrix.elastic_steps, "steps of each elastic run")
      ->default_val(matrix.elastic_steps)->check(CLI::Range(100, 1000000));
  stability->add_option("--bisection-steps", matrix.bisection_steps, "steps of each bisection run")
      ->default_val(matrix.bisection_steps)->check(CLI::Range(100, 1000000));

  try {
    app.parse(argc, argv);
    if (run->parsed() && scene_path.empty() && resume_dir.empty())
      throw CLI::ValidationError("orthopd run needs a scene file (orthopd run SCENE) or the folder of a run to "
                                 "continue (orthopd run --resume DIR)");
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? orthopd::exit_ok : orthopd::exit_bad_input;
  }
  if (!checkpoint_interval.empty()) sets.push_back("output.checkpoint_interval=" + checkpoint_interval);

  try {
    if (threads > 0) omp_set_num_threads(threads);
    if (world.size() > 1 && stability->parsed())
      throw orthopd::InputError("orthopd stability runs on one process: start it without mpirun");
    if (stability->parsed()) {
      const std::string json =
          orthopd::stability_json(
          matrix, orthopd::run_stability_matrix(orthopd::stability_cases(matrix), matrix, /*progress=*/true)) + "\n";
      if (matrix_out.empty()) std::cout << json;
      else orthopd::write_file_atomic(matrix_out, json);
      return orthopd::exit_ok;
    }
    if (!resume_dir.empty()) {
      check_resumable(resume_dir);
      scene_path = (fs::path(resume_dir) / "scene.toml").string();
      out_dir = resume_dir;
    }
    // Known to the loader, so that the keys of an output not written refuse nothing; in the
    // resolved scene too (scene.toml), so that it runs again as this run did.
    orthopd::Scene scene = orthopd::load_scene(scene_path, parse_overrides(sets), {no_images, no_fields});
    const auto point_order = order == "strips"      ? orthopd::PointOrder::column_strips
                             : order == "row-major" ? orthopd::PointOrder::row_major
                                                    : orthopd::PointOrder::morton;
    if (run->parsed()) {  // the run folder is refused before the model is built
      if (out_opt->count() > 0) orthopd::check_out_option(out_dir);
      if (out_dir.empty()) out_dir = (std::filesystem::path("runs") / scene.name).string();
      if (resume_dir.empty()) check_folder_on_root(out_dir);
    }
    orthopd::SetupProgress setup_progress(world.root());  // on a terminal, a build of over a second shows a bar
    orthopd::Model model =
        orthopd::build_model(scene, point_order, orthopd::parse_isa(kernel), 0, &setup_progress);
    if (info->parsed()) {
      if (!world.root()) return orthopd::exit_ok;
      if (info_ranks > 0) {
        if (scene.quasi_static) throw orthopd::InputError(scene_path + ": quasi-static scenes run on one process");
        std::cout << orthopd::decomposition_json(model, info_ranks) << "\n";
        return orthopd::exit_ok;
      }
      std::cout << (scene.quasi_static
                        ? orthopd::static_derived_json(model, orthopd::build_static_setup(model))
                        : orthopd::derived_json(model))
                << "\n";
      return orthopd::exit_ok;
    }
    orthopd::RunOptions options;
    options.out_dir = out_dir;
    options.progress = true;
    options.resume = !resume_dir.empty();
    options.stop = &stop_signal;
    install_stop_handlers();
    if (scene.quasi_static && world.size() > 1)
      throw orthopd::InputError(scene_path + ": quasi-static scenes run on one process: start it without mpirun");
    if (scene.quasi_static) orthopd::run_quasi_static(model, options);
    else orthopd::run_model(model, options);
    if (world.root()) std::printf("  results in %s\n", out_dir.c_str());
    return orthopd::exit_ok;
  } catch (const orthopd::InputError& e) {
    return fail(orthopd::exit_bad_input, "error: ", e.what(), true);
  } catch (const orthopd::NumericalError& e) {
    // Found from values every rank holds (run.cpp), so on every rank at once.
    return fail(orthopd::exit_numerical, "numerical failure: ", e.what(), true);
  } catch (const orthopd::Stopped& e) {
    if (world.root()) std::fprintf(stderr, "\northopd: %s\n", e.what());  // every rank stops at the same step
    return orthopd::exit_stopped;
  } catch (const orthopd::IoError& e) {
    return fail(orthopd::exit_io, "I/O error: ", e.what(), false);
  } catch (const std::exception& e) {
    return fail(orthopd::exit_internal, "internal error: ", e.what(), false);
  }
}
