#pragma once
// A scene: everything one run needs, as plain validated structs.
// Parsed once from TOML (scene_loader.hpp); every field below is in SI units.
// docs/scene-format.md is the user-facing description of the keys.

#include <array>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <optional>
#include <string>
#include <vector>

namespace orthopd {

using Vec2 = std::array<double, 2>;

struct Plate {
  double width = 0;      // m, along x
  double height = 0;     // m, along y
  double thickness = 0;  // m (plane stress thickness h)
};

struct Hole {
  Vec2 center{0, 0};  // m, plate centre is the origin
  double radius = 0;  // m
};

// A pre-existing crack: a straight segment from a to b.
struct Crack {
  Vec2 a{0, 0};
  Vec2 b{0, 0};
};

// How the square lattice lies in the plate (docs/model.md section 18): along the plate's
// axes, turned so that one of its axes runs along the fibers, or so that a diagonal does.
enum class LatticeOrientation { axes, fibers, fibers_diagonal };

struct LatticeSpec {
  double dx = 0;             // m, lattice spacing
  double horizon_ratio = 0;  // delta / dx
  // Resolved by the reader: "fibers" when asked for, or when no bond of the axis-aligned
  // lattice lies along theta.
  LatticeOrientation orientation = LatticeOrientation::axes;
};

enum class MaterialModel { classical_isotropic, improved_isotropic, improved_orthotropic };
// Correction of the softer points near free surfaces (docs/model.md section 17).
enum class SurfaceCorrection { none, energy };

struct Weibull {
  double m = 0;  // shape parameter (> 0)
  std::uint64_t seed = 0;
};

struct Material {
  MaterialModel model = MaterialModel::improved_isotropic;
  // Isotropic models use E1 == E2 == E; the orthotropic model E1 (fiber) and E2 (matrix).
  double E1 = 0;             // Pa
  double E2 = 0;             // Pa
  double theta_deg = 0;      // fiber angle from +x, degrees (orthotropic only)
  double rho = 0;            // kg/m^3
  double s_m0 = 0;           // critical stretch of matrix bonds (isotropic: of every bond)
  double s_a0 = 0;           // critical stretch of fiber bonds (orthotropic only)
  std::optional<double> G0;  // J/m^2: when given, s_m0 was derived from it (isotropic only)
  std::optional<Weibull> weibull;
  SurfaceCorrection surface_correction = SurfaceCorrection::none;
};

enum class Grips { top_bottom, left_right };
enum class LoadMode { edge_velocity, strain_rate };

struct Loading {
  Grips grips = Grips::top_bottom;
  LoadMode mode = LoadMode::edge_velocity;
  double velocity = 0;               // m/s, each grip moves outward at this speed
  double ramp = 0;                   // s, linear ramp of the grip speed from 0 (0: none)
  bool clamp_transverse = false;     // grip points also held in the other direction
  std::optional<double> grip_depth;  // m from each gripped edge; absent: the horizon delta
};

struct TimeControl {
  std::optional<double> dt;        // s; absent: dt = dt_fraction * dt_crit
  double dt_fraction = 0.8;        // used only when dt is absent
  double end = 0;                  // s
  bool allow_unstable_dt = false;  // run even when dt > dt_crit (stability studies)
};

struct Contact {
  bool enabled = true;  // short-range repulsive force (docs/model.md section 9)
};

// The force kernel's arithmetic (docs/model.md section 19): "double" everywhere, or "mixed",
// each bond and each point's sum of its forces in single precision, the energies and the
// integrator's state in double.
enum class Precision { double_precision, mixed };

struct Numerics {
  Precision precision = Precision::double_precision;
};

struct MetricsSpec {
  double interval = 1e-7;         // s, sampling interval of metrics and series
  std::vector<double> damage_at;  // s, times at which the damage-point count is reported
};

// What a run writes besides its metrics (docs/scene-format.md, [output]). Nothing by
// default: no field file, no images. Output never changes the results, so the scene hash
// leaves it out.
struct OutputSpec {
  bool displacement = false, damage = false, velocity = false;  // fields in fields.h5
  bool intact_bonds = false;                // per point, a bit per family offset: the bond is intact
  std::vector<double> snapshot_at;          // s, field snapshots
  std::optional<double> snapshot_interval;  // s, also a snapshot every interval from t = 0
  bool images = false;                      // damage images at image_at
  std::vector<double> image_at;             // s
  int image_scale = 1;                      // pixels per lattice spacing
  // s, a checkpoint (checkpoint.hpp) every interval of simulated time; absent: none
  // (SIGINT, SIGTERM and SIGHUP still write one).
  std::optional<double> checkpoint_interval;

  bool any_field() const { return displacement || damage || velocity || intact_bonds; }
  bool wants_fields() const { return any_field() && (!snapshot_at.empty() || snapshot_interval); }
  bool wants_images() const { return images && !image_at.empty(); }
  bool any() const { return wants_fields() || wants_images(); }
};

// A quasi-static problem (paper section 5.1, the cantilever): the layer of points within
// delta of one end is clamped, the points of the opposite end (its last lattice column)
// carry a transverse load F (-y, spread equally as a body force), raised in equal
// increments; each increment is solved to equilibrium. Only quasi-static scenes have it,
// and they have no grips, time step, metrics or [output].
enum class ClampedEnd { left, right };
enum class StaticSolver { dynamic_relaxation, conjugate_gradient };

struct QuasiStatic {
  ClampedEnd clamp = ClampedEnd::left;
  double load_step = 0;  // N, increment of the total end load
  double load_max = 0;   // N, last load: a whole number of increments
  StaticSolver solver = StaticSolver::conjugate_gradient;
  // Converged when the residual force, |V (f + b)|_2 over the free points (N), is at most
  // tolerance * F (the applied load).
  double tolerance = 1e-6;
  std::int64_t max_iterations = 1000000;  // force evaluations per increment

  std::int64_t increments() const;
};

struct Scene {
  std::string name;         // scene name (file stem unless given)
  std::string description;  // free text
  std::string source_path;  // file it was read from (for messages)
  Plate plate;
  std::vector<Hole> holes;
  std::vector<Crack> cracks;
  LatticeSpec lattice;
  Material material;
  Loading loading;
  TimeControl time;
  Contact contact;
  Numerics numerics;
  MetricsSpec metrics;
  OutputSpec output;
  std::optional<QuasiStatic> quasi_static;  // set: a quasi-static scene (loading, time unused)

  double horizon() const { return lattice.horizon_ratio * lattice.dx; }
  // How deep each grip layer reaches in from its edge (docs/model.md section 11).
  double grip_depth() const { return loading.grip_depth.value_or(horizon()); }
  bool has_fibers() const { return material.model == MaterialModel::improved_orthotropic; }
  bool has_flaws() const { return !holes.empty() || !cracks.empty(); }
  // The lattice's columns and rows (a point at the centre of each dx cell), in double: an
  // absurd dx gives more than any integer holds, and such a scene is refused from these.
  double lattice_columns() const { return std::round(plate.width / lattice.dx); }
  double lattice_rows() const { return std::round(plate.height / lattice.dx); }
  // The sites of the lattice's box (lattice.hpp): the plate's cells, or on a turned lattice
  // (up to twice as many) an upper bound on the cells of the plate's bounding box in the
  // lattice's frame.
  double lattice_box_sites() const {
    const double w = lattice_columns(), h = lattice_rows(), r = lattice_rotation_deg() * std::numbers::pi / 180;
    if (r == 0) return w * h;
    const double c = std::abs(std::cos(r)), s = std::abs(std::sin(r));
    return std::ceil(w * c + h * s + 1) * std::ceil(w * s + h * c + 1);
  }
  // Degrees the lattice is turned from the plate's x axis, in [-45, 45] (the square lattice
  // turned by 90 is itself): theta less the nearest multiple of 90 when an axis follows the
  // fibers, theta - 45 reduced so when a diagonal does, 0 on the plate's axes. Odd in theta
  // (but at the ends of the range), so a mirrored scene gets the mirrored lattice.
  double lattice_rotation_deg() const {
    const auto reduced = [](double a) { return a - 90.0 * std::round(a / 90.0); };
    switch (lattice.orientation) {
      case LatticeOrientation::axes: break;
      case LatticeOrientation::fibers: return reduced(material.theta_deg);
      case LatticeOrientation::fibers_diagonal: return reduced(material.theta_deg - 45.0);
    }
    return 0.0;
  }
};

// Points are indexed with 32-bit integers; a lattice of more sites is refused, in these words.
constexpr double max_lattice_sites = 2147483647.0;
constexpr const char* max_lattice_sites_reason =
    "OrthoPD indexes points with 32-bit integers, at most 2147483647 points";

const char* to_string(MaterialModel);
const char* to_string(SurfaceCorrection);
const char* to_string(LatticeOrientation);
const char* to_string(Precision);
const char* to_string(Grips);
const char* to_string(LoadMode);
const char* to_string(ClampedEnd);
const char* to_string(StaticSolver);

}  // namespace orthopd
