// The quasi-static solver on the paper's cantilever (section 5.1) at a coarse dx: the
// stated convergence criterion holds on a fresh force evaluation, both solvers agree, the
// response is linear in the load, results do not depend on threads or storage order, and
// the deflection lies within the measured distance of Eq. 30 (improved closer than
// classical, as the paper's Fig. 7 says), and a stop signal ends a run within one solver
// iteration with its converged increments.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>
#include <omp.h>

#include "orthopd/output/run_folder.hpp"
#include "orthopd/solvers/quasi_static.hpp"
#include "orthopd/support/errors.hpp"
#include "../common/run_cli.hpp"
#include "../common/test_files.hpp"
#include "../common/test_scenes.hpp"

using namespace orthopd;
namespace fs = std::filesystem;

namespace {

struct Solved {
  double deflection = 0, residual = 0;
  std::int64_t evaluations = 0;
  Fields fields;
};

Solved solve(const Scene& s, PointOrder order = default_point_order) {
  Model m = build_model(s, order);
  const StaticSetup setup = build_static_setup(m);
  Solved r;
  r.fields = Fields(m.lattice.size());
  r.evaluations = solve_equilibrium(m, setup, s.quasi_static->load_max, r.fields, r.residual);
  double sum = 0;
  for (std::int32_t i : setup.midpoint) sum += r.fields.uy[i];
  r.deflection = -sum / double(setup.midpoint.size());
  return r;
}

double relative_error(const Scene& s, double deflection) {
  const double exact = timoshenko_deflection(s, s.quasi_static->load_max);
  return (deflection - exact) / exact;
}

// The message of the NumericalError that solving s at F = 10 kN must end with ("" and a
// failure when the solve succeeds).
std::string failed_solve(const Scene& s, const char* why_it_must_fail) {
  Model m = build_model(s);
  const StaticSetup setup = build_static_setup(m);
  Fields f(m.lattice.size());
  double residual = 0;
  try {
    solve_equilibrium(m, setup, 1e4, f, residual);
  } catch (const NumericalError& e) {
    return e.what();
  }
  ADD_FAILURE() << why_it_must_fail;
  return "";
}

}  // namespace

TEST(QuasiStatic, SetupClampsTheLayerWithinDeltaAndLoadsTheLastColumn) {
  Model m = build_model(scenes::beam());
  const StaticSetup setup = build_static_setup(m);
  std::size_t clamped = 0;
  for (std::uint8_t c : setup.clamped) clamped += c;
  EXPECT_EQ(clamped, 3u * 30u);  // delta = 3 dx: the first three columns of 30 points
  EXPECT_EQ(setup.loaded.size(), 30u);
  for (std::int32_t i : setup.loaded) EXPECT_EQ(m.lattice.ix[i], 119);
  ASSERT_EQ(setup.midpoint.size(), 2u);  // 30 rows: the two middle ones
  EXPECT_EQ(m.lattice.iy[setup.midpoint[0]], 14);
  EXPECT_EQ(m.lattice.iy[setup.midpoint[1]], 15);
}

TEST(QuasiStatic, Eq30OfThePapersBeam) {
  // F (L^3/(3EI) + L/(kappa G A)) at 10 kN: 1.3473e-4 m bending + 8.42e-6 m shear.
  const double L = 1.2, H = 0.3, E = 19e9, G = E / (2 * (1 + 1.0 / 3)), I = H * H * H / 12;
  const double expected = 1e4 * (L * L * L / (3 * E * I) + L / (2.0 / 3 * G * H));
  EXPECT_NEAR(timoshenko_deflection(scenes::beam(), 1e4), expected, 1e-15);
  EXPECT_NEAR(expected, 1.431579e-4, 1e-9);
}

// The criterion |V (f + b)|_2 <= tolerance * F, checked by a fresh force evaluation of
// the returned state, for both solvers and two tolerances.
TEST(QuasiStatic, ConvergedStateMeetsTheStatedCriterion) {
  for (StaticSolver solver : {StaticSolver::conjugate_gradient, StaticSolver::dynamic_relaxation}) {
    // Dynamic relaxation at 1e-6 is BothSolversFindTheSameDeflection's (it takes 6,000 evaluations).
    for (double tol : solver == StaticSolver::conjugate_gradient ? std::vector<double>{1e-4, 1e-6}
                                                                 : std::vector<double>{1e-3, 1e-4}) {
      SCOPED_TRACE(std::string(to_string(solver)) + " tolerance " + std::to_string(tol));
      Scene s = scenes::beam();
      s.quasi_static->solver = solver;
      s.quasi_static->tolerance = tol;
      Model m = build_model(s);
      const StaticSetup setup = build_static_setup(m);
      Fields f(m.lattice.size());
      double reported = 0;
      solve_equilibrium(m, setup, 1e4, f, reported);
      EXPECT_LE(reported, tol);
      EXPECT_LE(relative_residual(m, setup, 1e4, f), tol);
      EXPECT_EQ(relative_residual(m, setup, 1e4, f), reported);  // the same test, the same bits
      // At rest the residual is the load alone: F/30 on each of the 30 end points, so
      // |r| / F = 1/sqrt(30), far above any tolerance: the criterion can fail.
      Fields zero(m.lattice.size());
      EXPECT_NEAR(relative_residual(m, setup, 1e4, zero), 1.0 / std::sqrt(30.0), 1e-12);
    }
  }
}

TEST(QuasiStatic, BothSolversFindTheSameDeflection) {
  Scene cg = scenes::beam(), dr = scenes::beam();
  dr.quasi_static->solver = StaticSolver::dynamic_relaxation;
  const Solved a = solve(cg), b = solve(dr);
  // Measured at tolerance 1e-6: 3e-5 relative apart (dynamic relaxation stops short of
  // the solution by about its tolerance times the beam's compliance ratio).
  EXPECT_NEAR(a.deflection, b.deflection, 1e-4 * a.deflection);
  // The conjugate gradients need an order of magnitude fewer force evaluations (measured
  // 544 against about 6,200).
  EXPECT_LT(5 * a.evaluations, b.evaluations);
}

TEST(QuasiStatic, IncrementsAreLinearInTheLoad) {
  Scene s = scenes::beam();
  s.quasi_static->load_step = 1e3;
  s.quasi_static->load_max = 3e3;
  Model m = build_model(s);
  RunOptions opt;
  opt.log = false;
  const StaticResult r = run_quasi_static(m, opt);
  ASSERT_EQ(r.increments.size(), 3u);
  for (const Increment& inc : r.increments) {
    EXPECT_NEAR(inc.deflection / inc.load, r.increments[0].deflection / r.increments[0].load,
                1e-5 * r.increments[0].deflection / r.increments[0].load);  // small strain: linear
    EXPECT_LE(inc.residual, s.quasi_static->tolerance);
    EXPECT_NEAR(inc.eq30, timoshenko_deflection(s, inc.load), 1e-18);
  }
}

TEST(QuasiStatic, ResultDoesNotDependOnThreadsOrStorageOrder) {
  const Scene s = scenes::beam();
  const int threads = omp_get_max_threads();
  omp_set_num_threads(1);
  const Solved one = solve(s);
  omp_set_num_threads(2);
  const Solved two = solve(s);
  const Solved morton = solve(s, PointOrder::morton);
  omp_set_num_threads(threads);
  EXPECT_EQ(std::memcmp(&one.deflection, &two.deflection, sizeof(double)), 0);
  EXPECT_EQ(std::memcmp(&one.deflection, &morton.deflection, sizeof(double)), 0);
  EXPECT_EQ(one.evaluations, two.evaluations);
  EXPECT_EQ(one.evaluations, morton.evaluations);
}

// The improved model against Eq. 30 at dx = 10 mm (3,600 points): measured -7.36 %, most
// of it the clamped layer inside the 1.2 m span (it shortens the free span by delta =
// 30 mm: (1 - 0.025)^3 = -7.3 % of the bending part). The classical model, measured
// +12.3 %, is further away, as in the paper's Fig. 7.
TEST(QuasiStatic, BeamDeflectionWithinMeasuredDistanceOfEq30) {
  const Scene improved = scenes::beam(MaterialModel::improved_isotropic);
  const Scene classical = scenes::beam(MaterialModel::classical_isotropic);
  const double e_improved = relative_error(improved, solve(improved).deflection);
  const double e_classical = relative_error(classical, solve(classical).deflection);
  EXPECT_NEAR(e_improved, -0.0736, 0.002);
  EXPECT_NEAR(e_classical, 0.1231, 0.002);
  EXPECT_LT(std::abs(e_improved), std::abs(e_classical));
  // Refining to dx = 6 mm brings the improved model closer (measured -6.21 %).
  const Scene finer = scenes::beam(MaterialModel::improved_isotropic, 6e-3);
  const double e_finer = relative_error(finer, solve(finer).deflection);
  EXPECT_LT(std::abs(e_finer), std::abs(e_improved) - 0.005);
}

TEST(QuasiStatic, NotConvergingStopsWithTheNumbers) {
  Scene s = scenes::beam();
  s.quasi_static->max_iterations = 20;
  const std::string msg = failed_solve(s, "20 force evaluations cannot converge");
  EXPECT_NE(msg.find("did not converge within quasi_static.max_iterations = 20"), std::string::npos) << msg;
  EXPECT_NE(msg.find("F = 10000 N"), std::string::npos) << msg;
}

TEST(QuasiStatic, BreakingBondIsAnErrorNotASilentlyDamagedBeam) {
  Scene s = scenes::beam();
  s.material.s_m0 = s.material.s_a0 = 1e-6;  // the strain at 10 kN is about 4e-5
  const std::string msg = failed_solve(s, "bonds must break at s0 = 1e-6");
  EXPECT_NE(msg.find("the quasi-static solver is elastic"), std::string::npos) << msg;
}

// The run folder: load_deflection.csv with one row per increment, metrics.json last and
// complete; a run that does not converge leaves its rows and says it is partial.
TEST(QuasiStatic, RunFolderHoldsTheCurveAndSaysWhetherItIsComplete) {
  const fs::path dir = fs::temp_directory_path() / ("orthopd-beam-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  Scene s = scenes::beam();
  s.quasi_static->load_step = 5e3;
  RunOptions opt;
  opt.log = false;
  opt.out_dir = dir.string();
  {
    Model m = build_model(s);
    run_quasi_static(m, opt);
  }
  std::ifstream csv(dir / "load_deflection.csv");
  std::string header, line;
  std::getline(csv, header);
  EXPECT_EQ(header, "load_N,deflection_m,eq30_m,relative_error,residual,force_evaluations,wall_s");
  int rows = 0;
  while (std::getline(csv, line)) ++rows;
  EXPECT_EQ(rows, 2);
  nlohmann::json j = nlohmann::json::parse(std::ifstream(dir / "metrics.json"));
  EXPECT_EQ(j["complete"], true);
  EXPECT_EQ(j["load_N"], 1e4);
  EXPECT_NEAR(j["relative_error"].get<double>(), -0.0736, 0.002);
  EXPECT_TRUE(fs::exists(dir / "scene.toml"));
  EXPECT_TRUE(fs::exists(dir / "derived.json"));

  s.quasi_static->max_iterations = 20;
  Model failing = build_model(s);
  EXPECT_THROW(run_quasi_static(failing, opt), NumericalError);
  j = nlohmann::json::parse(std::ifstream(dir / "metrics.json"));
  EXPECT_EQ(j["complete"], false);
  EXPECT_EQ(j["status"], "partial");
  EXPECT_EQ(j["increments_done"], 0);
  EXPECT_NE(j["error"].get<std::string>().find("did not converge"), std::string::npos);
  fs::remove_all(dir);
}

// The stop flag up from the start (through the library): both solvers stop at their first
// iteration, and the run folder says why, with no increment done.
TEST(QuasiStatic, StopFlagStopsBothSolversBeforeAnyIncrement) {
  static const volatile std::sig_atomic_t stop = SIGTERM;
  for (StaticSolver solver : {StaticSolver::conjugate_gradient, StaticSolver::dynamic_relaxation}) {
    SCOPED_TRACE(to_string(solver));
    Scene s = scenes::beam();
    s.quasi_static->solver = solver;
    Model m = build_model(s);
    const StaticSetup setup = build_static_setup(m);
    Fields f(m.lattice.size());
    double residual = 0;
    try {
      solve_equilibrium(m, setup, 1e4, f, residual, &stop);
      FAIL() << "the stop flag is up";
    } catch (const Stopped& e) {
      EXPECT_NE(std::string(e.what()).find("stopped by SIGTERM at F = 10000 N after 0 force evaluations"),
                std::string::npos)
          << e.what();
    }
    const fs::path dir = test_files::fresh_dir("beam-stop-flag");
    RunOptions opt;
    opt.log = false;
    opt.out_dir = dir.string();
    opt.stop = &stop;
    EXPECT_THROW(run_quasi_static(m, opt), Stopped);
    const nlohmann::json j = nlohmann::json::parse(std::ifstream(dir / "metrics.json"));
    EXPECT_EQ(j["complete"], false);
    EXPECT_EQ(j["status"], "partial");
    EXPECT_EQ(j["increments_done"], 0);
    EXPECT_TRUE(j["load_N"].is_null());
    EXPECT_NE(j["error"].get<std::string>().find("stopped by SIGTERM at increment 1 of 1 (F = 10000 N, not converged; "
                                                 "0 increments done and written to load_deflection.csv)"),
              std::string::npos)
        << j["error"];
    std::ifstream csv(dir / "load_deflection.csv");
    std::string header, row;
    EXPECT_TRUE(std::getline(csv, header));
    EXPECT_FALSE(std::getline(csv, row)) << row;
    fs::remove_all(dir);
  }
}

// SIGINT (Ctrl-C) during a quasi-static run of the command line stops it within one solver
// iteration, as it stops a dynamic run within one step: exit code 5, the message naming the
// signal and the increment, the rows of the converged increments in load_deflection.csv,
// and metrics.json partial with the reason. The paper's classical beam at dx = 6 mm (10,000
// points): 10 increments of about 650 force evaluations, 0.3 to 1.4 s each on 2 threads of
// a shared machine (measured), so the signal, sent when the first row is written, comes
// early in the run; a run that ignores it ends complete (exit 0).
TEST(QuasiStatic, SigintStopsTheRunAndKeepsTheConvergedIncrements) {
  using Clock = std::chrono::steady_clock;
  const fs::path dir = test_files::fresh_dir("beam-sigint");
  const fs::path log = dir.string() + ".log", csv = dir / "load_deflection.csv";
  const std::string scene = std::string(ORTHOPD_SOURCE_DIR) + "/scenes/quasi-static/beam-classical.toml";
  const pid_t pid =
      test_cli::start_cli({"run", scene, "--out", dir.string(), "--threads", "2", "--set", "lattice.dx=0.006"}, log);
  auto lines = [](const fs::path& file) {
    std::ifstream in(file);
    std::string line;
    int n = 0;
    while (std::getline(in, line)) ++n;
    return n;
  };
  // Waits (at most `seconds`) for the run to end; its exit code as test_cli::exit_code gives
  // it, or -2 when it is still running.
  auto wait_exit = [pid](double seconds) {
    const auto until = Clock::now() + std::chrono::duration<double>(seconds);
    int status = 0;
    while (Clock::now() < until) {
      if (::waitpid(pid, &status, WNOHANG) == pid) return test_cli::exit_code(status);
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    return -2;
  };
  // The first increment converged: its row follows the header in the file being written.
  const auto started = Clock::now();
  while (lines(fs::path(csv.string() + ".part")) < 2 && Clock::now() - started < std::chrono::seconds(120) &&
         ::waitpid(pid, nullptr, WNOHANG) == 0)
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  ASSERT_EQ(::kill(pid, SIGINT), 0) << "the run ended before its first increment was written";
  const auto sent = Clock::now();
  const int code = wait_exit(30);
  const double stop_s = std::chrono::duration<double>(Clock::now() - sent).count();
  if (code == -2) {
    ::kill(pid, SIGKILL);
    ::waitpid(pid, nullptr, 0);
  }
  const std::string output = test_cli::take_text(log);
  ASSERT_EQ(code, exit_stopped) << "the first SIGINT did not stop the run\n" << output;
  // One force evaluation and the run folder's files: measured 0.006 to 0.022 s. The bound
  // leaves room for a loaded machine and the sanitizer build.
  EXPECT_LT(stop_s, 10.0) << output;

  ASSERT_TRUE(fs::exists(csv));
  const int rows = lines(csv) - 1;
  std::printf("stopped %.3f s after SIGINT, %d increments done\n", stop_s, rows);
  EXPECT_GE(rows, 1);
  EXPECT_LT(rows, 10) << "every increment converged: the run was not stopped";
  const nlohmann::json m = nlohmann::json::parse(std::ifstream(dir / "metrics.json"));
  EXPECT_EQ(m["complete"], false);
  EXPECT_EQ(m["status"], "partial");
  EXPECT_EQ(m["increments_done"], rows);
  const std::string reason = "stopped by SIGINT at increment " + std::to_string(rows + 1) + " of 10";
  EXPECT_NE(m["error"].get<std::string>().find(reason), std::string::npos) << m["error"];
  EXPECT_NE(m["error"].get<std::string>().find("cannot be resumed"), std::string::npos) << m["error"];
  EXPECT_EQ(m["load_N"], 1e3 * rows);
  EXPECT_NE(output.find("orthopd: " + reason), std::string::npos) << output;
  for (const char* part : {"load_deflection.csv.part", "metrics.json.part"})
    EXPECT_FALSE(fs::exists(dir / part)) << part;

  // A stopped quasi-static run has no checkpoint: --resume says why, not only what is missing.
  const test_cli::Outcome resumed = test_cli::run_cli({"run", "--resume", dir.string()});
  EXPECT_EQ(resumed.code, exit_bad_input) << resumed.output;
  EXPECT_NE(resumed.output.find("it holds a quasi-static run, and quasi-static runs write no checkpoint"),
            std::string::npos)
      << resumed.output;
  fs::remove_all(dir);
}

TEST(QuasiStatic, AKilledRunLeavesNoEarlierRunsResultsInItsFolder) {
  // A run folder reused: the earlier run's load_deflection.csv and metrics.json go when the
  // new run starts, so a run killed (SIGKILL: no handler) before it commits its own leaves
  // only its .part file, not a complete-looking table of the earlier run.
  using Clock = std::chrono::steady_clock;
  const fs::path dir = test_files::fresh_dir("beam-killed");
  const fs::path log = dir.string() + ".log", csv = dir / "load_deflection.csv";
  fs::create_directories(dir);
  std::ofstream(csv) << "load_N,deflection_m\n1000,1e-3\n";
  std::ofstream(dir / "metrics.json") << "{\"complete\": true}\n";
  std::ofstream(dir / run_folder_marker) << "an earlier run's folder\n";
  const std::string scene = std::string(ORTHOPD_SOURCE_DIR) + "/scenes/quasi-static/beam-classical.toml";
  const pid_t pid =
      test_cli::start_cli({"run", scene, "--out", dir.string(), "--threads", "2", "--set", "lattice.dx=0.006"}, log);
  const auto started = Clock::now();
  while (!fs::exists(csv.string() + ".part") && Clock::now() - started < std::chrono::seconds(120) &&
         ::waitpid(pid, nullptr, WNOHANG) == 0)
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  const bool running = ::kill(pid, SIGKILL) == 0;
  ::waitpid(pid, nullptr, 0);
  const std::string output = test_cli::take_text(log);
  ASSERT_TRUE(running) << "the run ended before it was killed\n" << output;
  ASSERT_TRUE(fs::exists(csv.string() + ".part")) << output;
  EXPECT_FALSE(fs::exists(csv)) << "the earlier run's table is still there";
  EXPECT_FALSE(fs::exists(dir / "metrics.json"));
  fs::remove_all(dir);
}
