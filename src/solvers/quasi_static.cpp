#include "orthopd/solvers/quasi_static.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <numbers>
#include <sstream>

#include <nlohmann/json.hpp>
#include <omp.h>

#include "orthopd/kernels/denormals.hpp"
#include "orthopd/kernels/forces.hpp"
#include "orthopd/output/run_folder.hpp"
#include "orthopd/scene/scene_loader.hpp"
#include "orthopd/support/atomic_file.hpp"
#include "orthopd/support/errors.hpp"
#include "support/format_g.hpp"
#include "support/stopwatch.hpp"

namespace orthopd {

namespace {


// The state of one solve: the fields, the body force of the load and the free points.
class Equilibrium {
 public:
  Equilibrium(Model& m, const StaticSetup& setup, double F, Fields& f, const volatile std::sig_atomic_t* stop = nullptr)
      : m_(m),
        setup_(setup),
        F_(F),
        n_(static_cast<std::int64_t>(f.size())),
        V_(m.law.volume),
        by_(F / (double(setup.loaded.size()) * m.law.volume)),
        stop_(stop) {}

  // Called once per iteration of the solvers' loops (each costs a force evaluation or
  // more, so the check is free): a raised stop flag ends the solve.
  void poll_stop() const {
    if (stop_ && *stop_)
      throw Stopped(std::string("stopped by ") + signal_name(*stop_) + " at F = " + format_g(F_) + " N after " +
                    std::to_string(evaluations) + " force evaluations, not converged");
  }

  // Forces of the current displacement; counts the evaluation.
  void evaluate(Fields& fields) {
    const std::int64_t broke = compute_forces(m_.kernel, m_.stencil, m_.law, m_.bonds, fields);
    ++evaluations;
    if (broke > 0)
      throw NumericalError(std::to_string(broke) + " bonds broke at the end load F = " + format_g(F_) +
                           " N: the quasi-static solver is elastic; raise the critical stretch (material.s0)");
  }

  // Residual force density f + b on free points (0 on clamped ones), into rx, ry.
  void residual_density(const Fields& fields, std::vector<double>& rx, std::vector<double>& ry) const {
    const auto* clamped = setup_.clamped.data();
#pragma omp parallel for schedule(static)
    for (std::int64_t i = 0; i < n_; ++i) {
      rx[i] = clamped[i] ? 0.0 : fields.fx[i];
      ry[i] = clamped[i] ? 0.0 : fields.fy[i];
    }
    for (std::int32_t i : setup_.loaded) ry[i] -= by_;
  }

  // |V (f + b)|_2 / F, in canonical order.
  double relative_norm(const std::vector<double>& rx, const std::vector<double>& ry) const {
    return V_ * std::sqrt(dot(rx, rx, ry, ry)) / F_;
  }

  double dot(const std::vector<double>& ax, const std::vector<double>& bx, const std::vector<double>& ay,
             const std::vector<double>& by) const {
    double s = 0;
    for (std::int32_t i : m_.lattice.canonical) s += ax[i] * bx[i] + ay[i] * by[i];
    return s;
  }

  void check_finite(double value, const char* what) const {
    if (std::isfinite(value)) return;
    throw NumericalError(std::string("the quasi-static solver went non-finite (") + what + ") after " +
                         std::to_string(evaluations) + " force evaluations at F = " + format_g(F_) + " N");
  }

  // The stated criterion, on a fresh force evaluation of fields: true when
  // |V (f + b)|_2 / F (into residual; f + b into rx, ry) is within the tolerance. Throws
  // when a stop is asked for, when it is not finite, or when the solver has spent its
  // force evaluations.
  bool converged(Fields& fields, std::vector<double>& rx, std::vector<double>& ry, double& residual) {
    poll_stop();
    evaluate(fields);
    residual_density(fields, rx, ry);
    residual = relative_norm(rx, ry);
    check_finite(residual, "residual");
    if (residual <= m_.scene.quasi_static->tolerance) return true;
    if (evaluations >= m_.scene.quasi_static->max_iterations) not_converged(residual);
    return false;
  }

  [[noreturn]] void not_converged(double residual) const {
    throw NumericalError("the quasi-static solver did not converge within quasi_static.max_iterations = " +
                         std::to_string(m_.scene.quasi_static->max_iterations) +
                         " force evaluations at F = " + format_g(F_) + " N: |r|/F = " + format_g(residual) +
                         " against quasi_static.tolerance = " + format_g(m_.scene.quasi_static->tolerance));
  }

  Model& m_;
  const StaticSetup& setup_;
  double F_;
  std::int64_t n_;
  double V_, by_;
  const volatile std::sig_atomic_t* stop_;
  std::int64_t evaluations = 0;
};

// Per point: (1/4) of a Gershgorin bound of the largest eigenvalue of the stiffness
// (force density per displacement), so that a unit time step is stable: the row of x at i
// sums to 2 sum_j (k/L)(ex^2 + |ex ey|); the larger of the x and y rows.
std::vector<double> relaxation_masses(const Model& m) {
  std::vector<double> lambda(m.lattice.size());
  for (std::size_t i = 0; i < lambda.size(); ++i) {
    double rx = 0, ry = 0;
    m.bonds.for_each_bond(i, [&](std::size_t k, std::int32_t) {
      const double kl = m.law.force_coef[k] / m.stencil.length[k] * m.bonds.stiffness_of(i, k);
      const double ex = m.stencil.xi_x[k] / m.stencil.length[k], ey = m.stencil.xi_y[k] / m.stencil.length[k];
      rx += kl * (ex * ex + std::abs(ex * ey));
      ry += kl * (ey * ey + std::abs(ex * ey));
    });
    lambda[i] = 0.25 * 2.0 * std::max(rx, ry);
  }
  return lambda;
}

std::int64_t dynamic_relaxation(Model& m, const StaticSetup& setup, double F, Fields& f, double& residual,
                                const volatile std::sig_atomic_t* stop) {
  Equilibrium eq(m, setup, F, f, stop);
  const std::int64_t n = eq.n_;
  const std::vector<double> lambda = relaxation_masses(m);
  std::vector<double> rx(n), ry(n), px(n, 0.0), py(n, 0.0), kx(n), ky(n);
  FieldArray &vx = f.vx, &vy = f.vy;
  std::fill(vx.begin(), vx.end(), 0.0);
  std::fill(vy.begin(), vy.end(), 0.0);
  const auto* clamped = setup.clamped.data();
  for (std::int64_t it = 0;; ++it) {
    if (eq.converged(f, rx, ry, residual)) return eq.evaluations;
    // Damping from Rayleigh's quotient of the local diagonal stiffness (unit time step):
    // K_ii = -(r_i^n - r_i^(n-1)) / (Lambda_i v_i^(n-1/2)).
    double c = 0;
    if (it > 0) {
#pragma omp parallel for schedule(static)
      for (std::int64_t i = 0; i < n; ++i) {
        kx[i] = vx[i] != 0.0 ? -(rx[i] - px[i]) / (lambda[i] * vx[i]) : 0.0;
        ky[i] = vy[i] != 0.0 ? -(ry[i] - py[i]) / (lambda[i] * vy[i]) : 0.0;
      }
      double num = 0, den = 0;
      for (std::int32_t i : m.lattice.canonical) {
        num += f.ux[i] * kx[i] * f.ux[i] + f.uy[i] * ky[i] * f.uy[i];
        den += f.ux[i] * f.ux[i] + f.uy[i] * f.uy[i];
      }
      if (num > 0 && den > 0) c = std::min(2.0 * std::sqrt(num / den), 2.0);
    }
    const double keep = it > 0 ? (2.0 - c) / (2.0 + c) : 0.0;
    const double push = it > 0 ? 2.0 / (2.0 + c) : 0.5;  // first step: v = r / (2 Lambda)
#pragma omp parallel for schedule(static)
    for (std::int64_t i = 0; i < n; ++i) {
      if (clamped[i]) continue;
      vx[i] = keep * vx[i] + push * rx[i] / lambda[i];
      vy[i] = keep * vy[i] + push * ry[i] / lambda[i];
      f.ux[i] += vx[i];
      f.uy[i] += vy[i];
      px[i] = rx[i];
      py[i] = ry[i];
    }
  }
}

// Newton steps K d = r, each by preconditioned conjugate gradients. K p is the finite
// difference -V (f(u + e p) - f(u)) / e with e |p|_max = 1e-6 dx: small enough that the
// bond law's curvature costs 1e-6 of K p, large enough that round-off in the stretch
// costs about 1e-10. The preconditioner is the diagonal of K, V sum_j (k/L) e e^T.
std::int64_t conjugate_gradient(Model& m, const StaticSetup& setup, double F, Fields& f, double& residual,
                                const volatile std::sig_atomic_t* stop) {
  const QuasiStatic& q = *m.scene.quasi_static;
  Equilibrium eq(m, setup, F, f, stop);
  const std::int64_t n = eq.n_;
  const double V = m.law.volume;
  const auto* clamped = setup.clamped.data();
  std::vector<double> dx_(n), dy_(n);
  for (std::int64_t i = 0; i < n; ++i) {
    double sx = 0, sy = 0;
    m.bonds.for_each_bond(static_cast<std::size_t>(i), [&](std::size_t k, std::int32_t) {
      const double kl = m.law.force_coef[k] / m.stencil.length[k] * m.bonds.stiffness_of(std::size_t(i), k);
      const double ex = m.stencil.xi_x[k] / m.stencil.length[k], ey = m.stencil.xi_y[k] / m.stencil.length[k];
      sx += kl * ex * ex;
      sy += kl * ey * ey;
    });
    dx_[i] = clamped[i] || sx <= 0 ? 0.0 : 1.0 / (V * sx);
    dy_[i] = clamped[i] || sy <= 0 ? 0.0 : 1.0 / (V * sy);
  }
  // The Newton step's base state u0 and its forces f(u0): K p is taken there while u moves.
  std::vector<double> rx(n), ry(n), zx(n), zy(n), px(n), py(n), ax(n), ay(n);
  FieldArray fx0(n), fy0(n), ux0(n), uy0(n);
  Fields probe(static_cast<std::size_t>(n));
  const double probe_size = 1e-6 * m.scene.lattice.dx;

  while (true) {
    if (eq.converged(f, rx, ry, residual)) return eq.evaluations;
    fx0 = f.fx;
    fy0 = f.fy;
    ux0 = f.ux;
    uy0 = f.uy;
    // r in newtons from here on.
#pragma omp parallel for schedule(static)
    for (std::int64_t i = 0; i < n; ++i) {
      rx[i] *= V;
      ry[i] *= V;
      zx[i] = dx_[i] * rx[i];
      zy[i] = dy_[i] * ry[i];
      px[i] = zx[i];
      py[i] = zy[i];
    }
    double rz = eq.dot(rx, zx, ry, zy);
    // The inner solve stops an order of magnitude below the tolerance, so that the fresh
    // residual of the next Newton step usually passes.
    const double inner = 0.1 * q.tolerance * F;
    while (true) {
      eq.poll_stop();
      double pmax = 0;
      for (std::int64_t i = 0; i < n; ++i) pmax = std::max({pmax, std::abs(px[i]), std::abs(py[i])});
      eq.check_finite(pmax, "search direction");
      if (pmax == 0) break;
      const double e = probe_size / pmax;
#pragma omp parallel for schedule(static)
      for (std::int64_t i = 0; i < n; ++i) {
        probe.ux[i] = ux0[i] + e * px[i];
        probe.uy[i] = uy0[i] + e * py[i];
      }
      eq.evaluate(probe);
      const double scale = -V / e;
#pragma omp parallel for schedule(static)
      for (std::int64_t i = 0; i < n; ++i) {
        ax[i] = clamped[i] ? 0.0 : scale * (probe.fx[i] - fx0[i]);
        ay[i] = clamped[i] ? 0.0 : scale * (probe.fy[i] - fy0[i]);
      }
      const double pap = eq.dot(px, ax, py, ay);
      if (!(pap > 0))
        throw NumericalError("the quasi-static solver found a direction of zero or negative stiffness "
                             "(p.Kp = " +
                             format_g(pap) + ") at F = " + format_g(F) + " N: is the beam held (quasi_static.clamp)?");
      const double alpha = rz / pap;
#pragma omp parallel for schedule(static)
      for (std::int64_t i = 0; i < n; ++i) {
        f.ux[i] += alpha * px[i];
        f.uy[i] += alpha * py[i];
        rx[i] -= alpha * ax[i];
        ry[i] -= alpha * ay[i];
        zx[i] = dx_[i] * rx[i];
        zy[i] = dy_[i] * ry[i];
      }
      const double rr = std::sqrt(eq.dot(rx, rx, ry, ry));
      eq.check_finite(rr, "residual");
      if (rr <= inner || eq.evaluations + 1 >= q.max_iterations) break;
      const double rz_new = eq.dot(rx, zx, ry, zy);
      const double beta = rz_new / rz;
      rz = rz_new;
#pragma omp parallel for schedule(static)
      for (std::int64_t i = 0; i < n; ++i) {
        px[i] = zx[i] + beta * px[i];
        py[i] = zy[i] + beta * py[i];
      }
    }
  }
}

double deflection_of(const StaticSetup& setup, const Fields& f) {
  double sum = 0;
  for (std::int32_t i : setup.midpoint) sum += f.uy[i];
  return -sum / double(setup.midpoint.size());
}

}  // namespace

StaticSetup build_static_setup(const Model& m) {
  const Scene& s = m.scene;
  const QuasiStatic& q = *s.quasi_static;
  const Lattice& lat = m.lattice;
  StaticSetup setup;
  setup.span = s.plate.width;
  const std::size_t n = lat.size();
  setup.clamped.assign(n, 0);
  const double delta = s.horizon(), hx = 0.5 * s.plate.width;
  const bool left = q.clamp == ClampedEnd::left;
  for (std::size_t i = 0; i < n; ++i) setup.clamped[i] = left ? lat.x[i] <= -hx + delta : lat.x[i] >= hx - delta;
  const std::int32_t column = left ? lat.nx - 1 : 0;
  for (std::int32_t j = 0; j < lat.ny; ++j) {
    const std::int32_t i = lat.find(column, j);
    if (i >= 0) setup.loaded.push_back(i);
  }
  const std::int32_t mid = lat.ny / 2;
  for (std::int32_t j : lat.ny % 2 ? std::vector<std::int32_t>{mid} : std::vector<std::int32_t>{mid - 1, mid}) {
    const std::int32_t i = lat.find(column, j);
    if (i < 0)
      throw InputError(s.source_path + ": the midpoint of the free end (lattice column " + std::to_string(column) +
                       ", row " + std::to_string(j) + ") is in a hole: the deflection is measured there");
    setup.midpoint.push_back(i);
  }
  if (setup.loaded.empty()) throw InputError(s.source_path + ": the free end has no points to load");
  return setup;
}

double timoshenko_deflection(const Scene& s, double F) {
  const double L = s.plate.width, H = s.plate.height, h = s.plate.thickness, E = s.material.E1;
  const double nu = 1.0 / 3.0, kappa = 2.0 / 3.0;
  const double I = h * H * H * H / 12.0, A = h * H, G = E / (2.0 * (1.0 + nu));
  return F * (L * L * L / (3.0 * E * I) + L / (kappa * G * A));
}

double relative_residual(Model& m, const StaticSetup& setup, double F, Fields& f) {
  Equilibrium eq(m, setup, F, f);
  std::vector<double> rx(f.size()), ry(f.size());
  eq.evaluate(f);
  eq.residual_density(f, rx, ry);
  return eq.relative_norm(rx, ry);
}

std::int64_t solve_equilibrium(Model& m, const StaticSetup& setup, double F, Fields& f, double& residual,
                               const volatile std::sig_atomic_t* stop) {
  flush_subnormals_to_zero();
  return m.scene.quasi_static->solver == StaticSolver::dynamic_relaxation
             ? dynamic_relaxation(m, setup, F, f, residual, stop)
             : conjugate_gradient(m, setup, F, f, residual, stop);
}

std::string static_derived_json(const Model& m, const StaticSetup& setup) {
  const QuasiStatic& q = *m.scene.quasi_static;
  nlohmann::ordered_json d;
  d["problem"] = "quasi-static";
  d["points"] = m.lattice.size();
  d["lattice_sites"] = static_cast<std::int64_t>(m.lattice.nx) * m.lattice.ny;
  d["bonds"] = m.bonds.pairs();
  d["family_offsets"] = m.stencil.size();
  d["horizon_m"] = m.stencil.delta;
  d["c0_N_per_m6"] = m.law.c0;  // the micromodulus, as derived_json names it
  d["clamped_points"] = std::count(setup.clamped.begin(), setup.clamped.end(), 1);
  d["loaded_points"] = setup.loaded.size();
  d["midpoint_points"] = setup.midpoint.size();
  d["span_m"] = setup.span;
  d["eq30_per_newton_m"] = timoshenko_deflection(m.scene, 1.0);
  d["solver"] = to_string(q.solver);
  d["tolerance"] = q.tolerance;
  d["increments"] = q.increments();
  d["kernel"] = {{"isa", to_string(m.kernel.isa)},
                 {"bond_layout", bond_layout_name(m.kernel)},
                 {"point_order", point_order_name(m.lattice)},
                 {"strip_columns", m.lattice.strip_width}};
  d["memory_bytes"] = m.bytes();
  d["threads"] = omp_get_max_threads();
  return d.dump(2);
}

StaticResult run_quasi_static(Model& m, const RunOptions& opt) {
  const auto start = Clock::now();
  const QuasiStatic& q = *m.scene.quasi_static;
  const StaticSetup setup = build_static_setup(m);
  const bool writes = !opt.out_dir.empty();
  std::unique_ptr<StreamingFile> csv;
  if (writes) {
    start_run_folder(opt.out_dir);  // run_folder.hpp: an earlier run's results go first
    write_file_atomic(opt.out_dir + "/scene.toml", to_toml(m.scene));
    write_file_atomic(opt.out_dir + "/derived.json", static_derived_json(m, setup) + "\n");
    csv = std::make_unique<StreamingFile>(opt.out_dir + "/load_deflection.csv");
    csv->write("load_N,deflection_m,eq30_m,relative_error,residual,force_evaluations,wall_s\n");
  }
  StaticResult r;
  r.fields = Fields(m.lattice.size());
  std::string error;
  int stopped_by = 0;
  std::int64_t k = 1;  // the increment being solved
  try {
    for (; k <= q.increments(); ++k) {
      const auto t0 = Clock::now();
      Increment inc;
      inc.load = q.load_step * double(k);
      inc.force_evaluations = solve_equilibrium(m, setup, inc.load, r.fields, inc.residual, opt.stop);
      inc.deflection = deflection_of(setup, r.fields);
      inc.eq30 = timoshenko_deflection(m.scene, inc.load);
      inc.wall_s = seconds_since(t0);
      r.force_evaluations += inc.force_evaluations;
      r.increments.push_back(inc);
      if (csv) {
        std::ostringstream row;
        row.precision(10);
        row << inc.load << ',' << inc.deflection << ',' << inc.eq30 << ',' << (inc.deflection - inc.eq30) / inc.eq30
            << ',' << inc.residual << ',' << inc.force_evaluations << ',' << inc.wall_s << '\n';
        csv->write(row.str());
        csv->flush();
      }
      if (opt.log) {
        std::printf("  F = %8.4g N: deflection %.6e m, Eq. 30 %.6e m (%+.3f %%), %lld force evaluations, "
                    "|r|/F = %.2e, %.2f s\n",
                    inc.load, inc.deflection, inc.eq30, 100.0 * (inc.deflection - inc.eq30) / inc.eq30,
                    static_cast<long long>(inc.force_evaluations), inc.residual, inc.wall_s);
        std::fflush(stdout);
      }
    }
  } catch (const Stopped&) {
    // The increment being solved is dropped (its unconverged state is not returned: the run
    // throws); the rows written are those of the converged increments. There is no
    // checkpoint: a stopped run is run again.
    stopped_by = *opt.stop;
    error = std::string("stopped by ") + signal_name(stopped_by) + " at increment " + std::to_string(k) + " of " +
            std::to_string(q.increments()) + " (F = " + format_g(q.load_step * double(k)) + " N, not converged; " +
            std::to_string(r.increments.size()) + " increments done" +
            (writes ? " and written to load_deflection.csv" : "") +
            "); quasi-static runs write no checkpoint and cannot be resumed: run the scene again";
  } catch (const NumericalError& e) {
    error = e.what();
  }
  r.wall_s = seconds_since(start);
  if (writes) {
    csv->commit();
    nlohmann::ordered_json j;
    const bool complete = error.empty();
    j["complete"] = complete;
    j["status"] = complete ? "complete" : "partial";
    if (!complete) j["error"] = error;
    j["scene"] = m.scene.name;
    j["scene_hash"] = scene_hash(m.scene);
    j["revision"] = revision();
    j["version"] = version();
    j["problem"] = "quasi-static";
    j["solver"] = to_string(q.solver);
    j["tolerance"] = q.tolerance;
    j["points"] = m.lattice.size();
    j["bonds"] = m.bonds.pairs();
    const Increment* last = r.increments.empty() ? nullptr : &r.increments.back();
    j["load_N"] = last ? nlohmann::ordered_json(last->load) : nlohmann::ordered_json(nullptr);
    j["deflection_m"] = last ? nlohmann::ordered_json(last->deflection) : nlohmann::ordered_json(nullptr);
    j["eq30_m"] = last ? nlohmann::ordered_json(last->eq30) : nlohmann::ordered_json(nullptr);
    j["relative_error"] = last ? nlohmann::ordered_json((last->deflection - last->eq30) / last->eq30)
                               : nlohmann::ordered_json(nullptr);
    j["increments_done"] = r.increments.size();
    j["force_evaluations"] = r.force_evaluations;
    j["threads"] = omp_get_max_threads();
    j["kernel"] = to_string(m.kernel.isa);
    j["wall_s"] = r.wall_s;
    write_file_atomic(opt.out_dir + "/metrics.json", j.dump(2) + "\n");
  }
  if (opt.log) {
    std::printf("%s: %zu of %lld increments, %zu points, %zu bonds, %d threads, %s kernel, %s, "
                "%lld force evaluations, %.3f s\n",
                m.scene.name.c_str(), r.increments.size(), static_cast<long long>(q.increments()), m.lattice.size(),
                m.bonds.pairs(), omp_get_max_threads(), to_string(m.kernel.isa), to_string(q.solver),
                static_cast<long long>(r.force_evaluations), r.wall_s);
    std::fflush(stdout);
  }
  if (stopped_by) throw Stopped(error);
  if (!error.empty()) throw NumericalError(error);
  return r;
}

}  // namespace orthopd
