// orthopd: the command line of the OrthoPD peridynamic fracture solver.
//   orthopd run SCENE [--out DIR] [--threads N] [--set key=value ...] [--no-images] [--no-fields]
//   orthopd info SCENE [--set key=value ...]
//   orthopd stability [--out FILE] [--steps N]   the stability matrix (docs/stability.md)

#include <cstdio>
#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <omp.h>

#include "orthopd/errors.hpp"
#include "orthopd/model.hpp"
#include "orthopd/quasi_static.hpp"
#include "orthopd/run.hpp"
#include "orthopd/atomic_file.hpp"
#include "orthopd/scene_loader.hpp"
#include "orthopd/stability_study.hpp"

namespace {

std::vector<orthopd::Override> parse_overrides(const std::vector<std::string>& sets) {
  std::vector<orthopd::Override> out;
  for (const std::string& s : sets) out.push_back(orthopd::parse_override(s));
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"OrthoPD: orthotropic bond-based peridynamic fracture solver"};
  app.require_subcommand(1);

  std::string scene_path, out_dir, order = "row-major", kernel = "auto";
  std::vector<std::string> sets;
  int threads = 0;
  bool no_images = false, no_fields = false;

  CLI::App* run = app.add_subcommand("run", "run a scene and write its results");
  run->add_option("scene", scene_path, "scene file (TOML)")->required();
  run->add_option("--out", out_dir, "output folder (default: runs/<scene name>)");
  run->add_option("--threads", threads, "OpenMP threads (default: all cores)")->check(CLI::Range(1, 1024));
  run->add_option("--set", sets, "override a scene key: --set time.dt=5e-9 (repeatable)");
  run->add_option("--kernel", kernel, "force kernel build: auto (widest this CPU runs), scalar, sse2, avx2, avx512")
      ->default_str("auto");
  run->add_option("--point-order", order, "storage order of the points: row-major (fastest) or morton; results do not depend on it")
      ->default_str("row-major")
      ->check(CLI::IsMember({"morton", "row-major"}));
  run->add_flag("--no-images", no_images, "write no damage images, whatever the scene's [output] asks");
  run->add_flag("--no-fields", no_fields, "write no field file (fields.h5), whatever the scene's [output] asks");

  CLI::App* info = app.add_subcommand("info", "print the derived values of a scene without running it");
  info->add_option("scene", scene_path, "scene file (TOML)")->required();
  info->add_option("--set", sets, "override a scene key (repeatable)");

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
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? orthopd::exit_ok : orthopd::exit_bad_input;
  }

  try {
    if (threads > 0) omp_set_num_threads(threads);
    if (stability->parsed()) {
      const std::string json =
          orthopd::stability_json(
          matrix, orthopd::run_stability_matrix(orthopd::stability_cases(matrix), matrix, /*progress=*/true)) + "\n";
      if (matrix_out.empty()) std::cout << json;
      else orthopd::write_file_atomic(matrix_out, json);
      return orthopd::exit_ok;
    }
    orthopd::Scene scene = orthopd::load_scene(scene_path, parse_overrides(sets));
    // In the resolved scene too (scene.toml), so that it runs again as this run did.
    if (no_images) scene.output.images = false;
    if (no_fields) {
      scene.output.displacement = scene.output.damage = scene.output.velocity = false;
      scene.output.snapshot_at.clear();
      scene.output.snapshot_interval.reset();
    }
    const auto point_order = order == "row-major" ? orthopd::PointOrder::row_major : orthopd::PointOrder::morton;
    orthopd::Model model = orthopd::build_model(scene, point_order, orthopd::parse_isa(kernel));
    if (info->parsed()) {
      std::cout << (scene.quasi_static
                        ? orthopd::static_derived_json(model, orthopd::build_static_setup(model))
                        : orthopd::derived_json(model))
                << "\n";
      return orthopd::exit_ok;
    }
    if (out_dir.empty()) out_dir = (std::filesystem::path("runs") / scene.name).string();
    orthopd::RunOptions options;
    options.out_dir = out_dir;
    options.progress = true;
    if (scene.quasi_static) orthopd::run_quasi_static(model, options);
    else orthopd::run_model(model, options);
    std::printf("  results in %s\n", out_dir.c_str());
    return orthopd::exit_ok;
  } catch (const orthopd::InputError& e) {
    std::fprintf(stderr, "orthopd: error: %s\n", e.what());
    return orthopd::exit_bad_input;
  } catch (const orthopd::NumericalError& e) {
    std::fprintf(stderr, "orthopd: numerical failure: %s\n", e.what());
    return orthopd::exit_numerical;
  } catch (const orthopd::IoError& e) {
    std::fprintf(stderr, "orthopd: I/O error: %s\n", e.what());
    return orthopd::exit_io;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "orthopd: internal error: %s\n", e.what());
    return orthopd::exit_internal;
  }
}
