#include "orthopd/model/model.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include <unistd.h>

#include "orthopd/discretization/communicator.hpp"
#include "orthopd/discretization/crack_cut.hpp"
#include "orthopd/discretization/flaw_grid.hpp"
#include "orthopd/discretization/surface_correction.hpp"
#include "orthopd/support/errors.hpp"
#include "orthopd/support/setup_progress.hpp"
#include "support/format_g.hpp"

namespace orthopd {

std::size_t Model::bytes() const {
  const std::size_t n = lattice.size();
  const std::size_t point_arrays = 6 /*Fields*/ + 2 /*x, y*/ + 1 /*damage_norm*/;
  // Points: fields, positions, damage norm, lattice coordinates (2 x int32), canonical
  // order (int32), near_flaw and near_edge flags.
  return bonds.bytes() + n * (point_arrays * sizeof(double) + 3 * sizeof(std::int32_t) + 2) +
         lattice.index_of_site.size() * sizeof(std::int32_t);
}

namespace {

// What an `orthopd run` process holds resident before its lattice: the binary, its libraries
// (HDF5, zlib, libpng, the C++ and OpenMP runtimes), their heaps and the scene. Measured as
// the peak resident memory of a run of the 960-point fixture (tests/fixtures/small-crack.toml):
// 12.6 MB, on 1 thread as on 2 (a thread's stack is touched only a few pages deep).
constexpr double process_base_bytes = 13e6;

// The sizes a run's memory follows: stored points, lattice sites, bond slots (Bonds::neighbor).
struct RunSizes {
  double points = 0, sites = 0, slots = 0;
};

// The peak resident memory of a dynamic run (bytes), a checkpoint included. Every array a
// run allocates for its whole length, then the largest of those that come and go, which
// never exist at the same time.
double run_peak_bytes(const Scene& scene, const RunSizes& z) {
  const OutputSpec& out = scene.output;
  // The model: positions (x, y), lattice coordinates and canonical order (3 x int32),
  // near_flaw and near_edge, the damage norm; the site index; per bond slot the neighbour,
  // the intact bit, the run start (per 8 slots), the Weibull threshold and the surface
  // correction's factor.
  const bool corrected = scene.material.surface_correction != SurfaceCorrection::none;
  const double model = z.points * (2 * 8 + 3 * 4 + 2 + 8) + z.sites * 4 +
                       z.slots * (4 + 1.0 / 8 + 4.0 / 8 + (scene.material.weibull ? 8 : 0) + (corrected ? 8 : 0));
  // The run: the fields (6 doubles), the damage phi, each point's strain energy (a run that
  // writes tracks it), the crack observer's bits at t = 0, its initial damage and its grip
  // flags, the field file's buffers of pairs and single values.
  const double run =
      z.points * (6 * 8 + 8 + 8 + 1 + 1 + (out.displacement || out.velocity ? 16 : 0) + (out.damage ? 8 : 0)) +
      z.slots / 8;
  // Passing: the walks of the crack observer (a flag per point, reach.hpp; the stack holds few);
  // a checkpoint (its 1 MiB buffer: it is written from the run's own arrays,
  // checkpoint.hpp); a damage image (a byte per pixel of the plate's cells, not of a turned
  // lattice's larger box).
  const double scale = out.image_scale, cells = scene.lattice_columns() * scene.lattice_rows();
  const double passing = std::max({z.points, double(1 << 20), out.wants_images() ? cells * scale * scale : 0.0});
  return process_base_bytes + model + run + passing;
}

}  // namespace

std::size_t Model::peak_bytes() const {
  RunSizes z;
  z.points = double(lattice.size());
  z.sites = double(lattice.index_of_site.size());
  z.slots = double(bonds.neighbor.size());
  return static_cast<std::size_t>(std::llround(run_peak_bytes(scene, z)));
}

double estimated_peak_bytes(const Scene& scene, double sites, std::size_t family) {
  RunSizes z;  // every site a point: holes only take memory away
  z.points = z.sites = sites;
  z.slots = sites * double(family);
  return run_peak_bytes(scene, z);
}

double estimated_bytes_per_point(const Scene& scene, std::size_t family) {
  return estimated_peak_bytes(scene, 2, family) - estimated_peak_bytes(scene, 1, family);
}

namespace {

double min_dt_crit(const Model& m, SetupProgress& progress) {
  double worst = 0;  // largest sum_j w V c / |xi| over the points
  for (std::size_t i = 0; i < m.bonds.points; ++i) {
    progress.at(i, m.bonds.points);
    double sum = 0;
    m.bonds.for_each_bond(i, [&](std::size_t k, std::int32_t) {
      sum += m.law.force_coef[k] / m.stencil.length[k] * m.bonds.stiffness_of(i, k);
    });
    worst = std::max(worst, sum);
  }
  return std::sqrt(2.0 * m.scene.material.rho / worst);
}

// Marks the points within delta of a hole or crack, and of an outer edge. Each point
// tests only the flaws its grid cell lists (flaw_grid.hpp), every flaw within delta of it:
// the same points as testing every flaw.
void mark_near_flaws(Model& m, SetupProgress& progress) {
  const Scene& scene = m.scene;
  const Lattice& lat = m.lattice;
  const std::size_t n = lat.size();
  const double delta = scene.horizon();
  const double hx = 0.5 * scene.plate.width, hy = 0.5 * scene.plate.height;
  const FlawGrid holes = FlawGrid::of_holes(scene, lat, delta), cracks = FlawGrid::of_cracks(scene, lat, delta);
  m.near_flaw.assign(n, 0);
  m.near_edge.assign(n, 0);
  for (std::size_t i = 0; i < n; ++i) {
    progress.at(i, n);
    const Vec2 p{lat.x[i], lat.y[i]};
    bool flaw = false;
    for (const std::int32_t h : holes.near(lat.ix[i], lat.iy[i])) {
      const Hole& hole = scene.holes[std::size_t(h)];
      flaw = flaw || std::hypot(p[0] - hole.center[0], p[1] - hole.center[1]) - hole.radius <= delta;
    }
    for (const std::int32_t c : cracks.near(lat.ix[i], lat.iy[i])) {
      const Crack& crack = scene.cracks[std::size_t(c)];
      flaw = flaw || distance_to_segment(p, crack.a, crack.b) <= delta;
    }
    m.near_flaw[i] = flaw;
    m.near_edge[i] = (p[0] <= -hx + delta) || (p[0] >= hx - delta) || (p[1] <= -hy + delta) || (p[1] >= hy - delta);
  }
}

std::string seconds(double t) {
  std::ostringstream s;
  s.precision(6);
  s << t << " s";
  return s.str();
}

std::string gigabytes(double bytes) {
  std::ostringstream s;
  s.precision(3);
  s << bytes / 1e9 << " GB";
  return s.str();
}

// Refuses a scene whose run cannot fit, before anything is allocated for it. The sizes
// stay in double until they are known to fit: an absurd lattice.dx (1e-300) gives more
// sites than any integer holds.
void check_size(const Scene& scene, std::size_t family) {
  const double sites = scene.lattice_box_sites();
  const std::string dx = "lattice.dx = " + format_g(scene.lattice.dx) + " m";
  const std::string count = format_g(sites, 3) + " lattice sites";
  if (!(sites <= max_lattice_sites))  // a scene built in code, not checked by the loader
    throw InputError(scene.source_path + ": " + dx + " gives " + count + ": " + max_lattice_sites_reason);
  // A turned lattice's empty box sites take only their 4 B index: the plate's cells are the points.
  const double cells = scene.lattice_columns() * scene.lattice_rows();
  const double bytes = estimated_peak_bytes(scene, cells, family) + 4.0 * (sites - cells);
  const double memory = double(::sysconf(_SC_PHYS_PAGES)) * double(::sysconf(_SC_PAGESIZE));
  if (memory > 0 && bytes > memory)
    throw InputError(scene.source_path + ": " + dx + " gives " + count + " with " + std::to_string(family) +
                     " bond slots each: the run needs about " + gigabytes(bytes) +
                     " at its peak (writing a checkpoint included), more than this machine's " + gigabytes(memory) +
                     " of memory; use a larger lattice.dx or a smaller plate");
}

// output.fields = "intact_bonds" stores a point's bonds as the bits of one uint32, a bit
// per family offset (docs/scene-format.md), so the family must have at most 32 offsets.
void check_intact_bonds_field(const Scene& scene, std::size_t family) {
  if (!scene.output.intact_bonds || family <= 32) return;
  throw InputError(scene.source_path + ": output.fields = [\"intact_bonds\"] with lattice.horizon_ratio = " +
                   format_g(scene.lattice.horizon_ratio) + " gives a family of " + std::to_string(family) +
                   " offsets: must be at most 32 (one bit each of a uint32), i.e. horizon_ratio below "
                   "sqrt(10) = 3.162; drop \"intact_bonds\" or use a smaller horizon_ratio");
}

// A grip that holds no point leaves the plate unloaded. The loader accepts a grip depth
// from dx/2, where the first row of the axis-aligned lattice lies; on a turned lattice the
// points nearest an edge may lie deeper (up to dx/sqrt(2), at 45 deg: docs/model.md
// section 18), so the depth is checked against the points themselves.
void check_grips_hold_points(const Scene& scene, const Model& m) {
  const bool along_x = m.grips.axis == 0;
  const double half = 0.5 * (along_x ? scene.plate.width : scene.plate.height);
  const std::vector<double>& coord = along_x ? m.lattice.x : m.lattice.y;
  for (const bool positive : {false, true}) {
    if (!(positive ? m.grips.positive : m.grips.negative).empty() || coord.empty()) continue;
    double nearest = INFINITY;
    for (const double c : coord) nearest = std::min(nearest, positive ? half - c : c + half);
    const char* edge = along_x ? (positive ? "right" : "left") : (positive ? "top" : "bottom");
    const std::string turned =
        m.lattice.turned() ? " (the lattice is turned by " + format_g(m.lattice.rotation_deg) + " deg)" : "";
    throw InputError(scene.source_path + ": " + (scene.loading.grip_depth ? "loading.grip_depth" : "delta") + " = " +
                     format_g(scene.grip_depth()) + " m holds no point along the " + edge + " edge" + turned +
                     ": the points nearest it are " + format_g(nearest) +
                     " m from it; use a larger loading.grip_depth");
  }
}

}  // namespace

Model build_model(const Scene& scene, PointOrder order, Isa isa, std::int32_t max_strip_width,
                  SetupProgress* progress_in) {
  SetupProgress quiet(false);
  SetupProgress& progress = progress_in ? *progress_in : quiet;
  Model m;
  m.scene = scene;
  m.stencil = build_stencil(scene.lattice.dx, scene.lattice.horizon_ratio, scene.lattice_rotation_deg());
  check_size(scene, m.stencil.size());
  check_intact_bonds_field(scene, m.stencil.size());
  progress.phase("lattice");
  m.lattice = build_lattice(scene, order, max_strip_width > 0 ? max_strip_width : per_point_strip_columns(m.stencil));
  m.law = build_law(scene, m.stencil);
  m.bonds = build_bonds(scene, m.lattice, m.stencil, m.law, &progress);
  if (scene.material.surface_correction == SurfaceCorrection::energy) {
    progress.phase("surface correction");
    m.bonds.stiffness_scale =
        surface_bond_factors(m.stencil, m.bonds, surface_point_factors(m.stencil, m.law, m.bonds));
  }
  if (scene.quasi_static) {
    // No grips, no time step, no metrics: the quasi-static solver (quasi_static.hpp)
    // builds its clamp and its load from the lattice.
    m.kernel = kernel_options_for(m.bonds, scene.contact.enabled, isa);
    m.domain = decompose(m.bonds, 1, 0);  // quasi-static runs are one process
    progress.finish();
    return m;
  }
  progress.phase("grips");
  m.grips = build_grips(scene, m.lattice);
  for (std::int32_t i : m.grips.negative) {
    if (std::find(m.grips.positive.begin(), m.grips.positive.end(), i) != m.grips.positive.end()) {
      throw InputError(scene.source_path + ": the two grips (the points within " +
                       (scene.loading.grip_depth ? "loading.grip_depth" : "delta") + " = " +
                       format_g(scene.grip_depth()) +
                       " m of opposite edges) overlap: the plate is too "
                       "small along the load axis for loading.grips = '" +
                       to_string(scene.loading.grips) + "'");
    }
  }
  check_grips_hold_points(scene, m);
  m.kernel = kernel_options_for(m.bonds, scene.contact.enabled, isa, scene.numerics.precision);
  if (m.kernel.single_bonds) add_single_precision_slots(m.bonds);
  progress.phase("dt_crit");
  m.dt_crit = min_dt_crit(m, progress);
  const std::string& file = scene.source_path;

  const double interval = scene.metrics.interval;
  if (scene.time.dt) {
    m.dt = *scene.time.dt;
    if (m.dt > m.dt_crit && !scene.time.allow_unstable_dt) {
      throw InputError(file + ": time.dt = " + seconds(m.dt) + " is above the stable step dt_crit = " +
                       seconds(m.dt_crit) + " (paper Eq. 29); lower it or set time.allow_unstable_dt = true");
    }
    const double ratio = interval / m.dt;
    m.sample_every = std::llround(ratio);
    if (m.sample_every < 1 || std::abs(ratio - double(m.sample_every)) > 1e-6 * ratio) {
      throw InputError(file + ": metrics.interval = " + seconds(interval) +
                       " must be a whole number of steps of time.dt = " + seconds(m.dt));
    }
  } else {
    // The largest step below dt_fraction * dt_crit that divides the sampling interval.
    m.sample_every = static_cast<std::int64_t>(std::ceil(interval / (scene.time.dt_fraction * m.dt_crit)));
    m.dt = interval / double(m.sample_every);
  }
  m.steps = static_cast<std::int64_t>(std::ceil(scene.time.end / m.dt - 1e-9));

  progress.phase("near flaws");
  mark_near_flaws(m, progress);
  progress.phase("damage norm");
  const std::size_t n = m.lattice.size();
  m.damage_norm.assign(n, 0.0);
  for (std::size_t i = 0; i < n; ++i) {
    progress.at(i, n);
    double sum = 0;
    m.bonds.for_each_bond(i, [&](std::size_t k, std::int32_t) { sum += m.law.damage_weight[k]; });
    m.damage_norm[i] = sum;
  }
  progress.phase("domain");
  const Communicator& world = Communicator::world();
  m.domain = decompose(m.bonds, world.size(), world.rank());
  progress.finish();
  return m;
}

}  // namespace orthopd
