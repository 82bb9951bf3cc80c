// The table of scene keys (scene_schema.hpp): each key once, with its type, unit, range,
// default, doc line and how the resolved scene writes it.

#include "orthopd/scene/scene_schema.hpp"

#include <algorithm>
#include <cmath>
#include <optional>

#include "scene/did_you_mean.hpp"
#include "scene/scene_enums.hpp"
#include "scene/scene_text.hpp"

namespace orthopd {

const char* to_string(MaterialModel m) { return detail::name_of(m, detail::model_names); }
const char* to_string(SurfaceCorrection c) { return detail::name_of(c, detail::surface_correction_names); }
const char* to_string(LatticeOrientation o) { return detail::name_of(o, detail::orientation_names); }
const char* to_string(Precision p) { return detail::name_of(p, detail::precision_names); }
const char* to_string(Grips g) { return detail::name_of(g, detail::grips_names); }
const char* to_string(LoadMode m) { return detail::name_of(m, detail::mode_names); }
const char* to_string(ClampedEnd c) { return detail::name_of(c, detail::clamp_names); }
const char* to_string(StaticSolver s) { return detail::name_of(s, detail::solver_names); }

std::int64_t QuasiStatic::increments() const { return std::llround(load_max / load_step); }

bool Bounds::contains(double v) const {
  return std::isfinite(v) && (lo_open ? v > lo : v >= lo) && (hi_open ? v < hi : v <= hi);
}

std::string Bounds::rule(bool integer) const {
  auto num = [integer](double v) { return integer ? std::to_string(std::llround(v)) : detail::fmt(v); };
  std::string t;
  if (std::isinf(lo) && std::isinf(hi)) t = "must be finite";
  else if (std::isinf(hi)) t = std::string("must be ") + (lo_open ? "> " : ">= ") + num(lo);
  else if (std::isinf(lo)) t = std::string("must be ") + (hi_open ? "< " : "<= ") + num(hi);
  else t = std::string("must be in ") + (lo_open ? "(" : "[") + num(lo) + ", " + num(hi) + (hi_open ? ")" : "]");
  return note.empty() ? t : t + " " + std::string(note);
}

std::string_view KeySpec::name() const {
  const auto dot = key.rfind('.');
  return dot == std::string_view::npos ? key : key.substr(dot + 1);
}

std::string_view KeySpec::parent() const {
  const auto dot = key.rfind('.');
  return dot == std::string_view::npos ? std::string_view{} : key.substr(0, dot);
}

std::string KeySpec::child_path() const { return std::string(key) + (type == KeyType::table_array ? "[]" : ""); }

namespace {

constexpr double inf = std::numeric_limits<double>::infinity();
constexpr Bounds positive{0, inf, true, false, {}};
constexpr Bounds non_negative{0, inf, false, false, {}};
constexpr Bounds finite{};
// Above 1 a bond practically never breaks: elastic studies use that.
constexpr Bounds stretch{0, 1000, true, false, {}};

template <class T>
KeyValue maybe(const std::optional<T>& v) {
  return v ? KeyValue{*v} : KeyValue{};
}

KeyValue entries(bool present) { return Entries{present ? 1u : 0u}; }

bool ortho(const Scene& s) { return s.has_fibers(); }
bool dynamic(const Scene& s) { return !s.quasi_static; }

std::vector<std::string> fields_of(const OutputSpec& o) {
  std::vector<std::string> out;
  if (o.displacement) out.emplace_back("displacement");
  if (o.damage) out.emplace_back("damage");
  if (o.velocity) out.emplace_back("velocity");
  if (o.intact_bonds) out.emplace_back("intact_bonds");
  return out;
}

// A resolved-scene getter: `s` is the scene, `i` the entry of an array of tables.
// The key table keeps its hand-laid rows: clang-format would give each field a line.
// clang-format off
#define WRITES(expr) [](const Scene& s, std::size_t i) -> KeyValue { (void)s; (void)i; return expr; }

const KeySpec table[] = {
    {.key = "name", .type = KeyType::string, .need = Need::derived, .fallback = "the file name without .toml",
     .doc = "Scene name; the default run folder is `runs/<name>`",
     .allowed = "1 to 100 letters, digits, '-', '_' or '.', not starting with '.'", .resolved = WRITES(s.name)},
    {.key = "description", .type = KeyType::string, .need = Need::defaulted, .fallback = "\"\"",
     .doc = "Free text", .resolved = WRITES(s.description)},

    {.key = "plate", .type = KeyType::table, .need = Need::required, .doc = "The plate; its centre is the origin",
     .resolved = WRITES(entries(true))},
    {.key = "plate.width", .type = KeyType::number, .unit = "m", .range = positive, .need = Need::required,
     .doc = "Along x; a whole multiple of lattice.dx", .resolved = WRITES(s.plate.width)},
    {.key = "plate.height", .type = KeyType::number, .unit = "m", .range = positive, .need = Need::required,
     .doc = "Along y; a whole multiple of lattice.dx", .resolved = WRITES(s.plate.height)},
    {.key = "plate.thickness", .type = KeyType::number, .unit = "m", .range = positive, .need = Need::defaulted,
     .fallback = "1e-3", .doc = "Plane-stress thickness h", .resolved = WRITES(s.plate.thickness)},

    {.key = "holes", .type = KeyType::table_array, .need = Need::optional,
     .doc = "Circular holes, any number: the lattice points inside are removed; the holes must leave at least "
            "one point",
     .resolved = WRITES(Entries{s.holes.size()})},
    {.key = "holes[].center", .type = KeyType::point, .unit = "m", .range = finite, .need = Need::required,
     .doc = "Centre; inside the plate", .resolved = WRITES(s.holes[i].center)},
    {.key = "holes[].radius", .type = KeyType::number, .unit = "m", .range = positive, .need = Need::required,
     .doc = "The hole must lie inside the plate (it may touch the edge)", .resolved = WRITES(s.holes[i].radius)},

    {.key = "cracks", .type = KeyType::table_array, .need = Need::optional,
     .doc = "Pre-existing cracks, any number, as straight segments: center, length and angle, or the end points "
            "a and b (not both forms); the resolved scene writes a and b",
     .resolved = WRITES(Entries{s.cracks.size()})},
    {.key = "cracks[].center", .type = KeyType::point, .unit = "m", .range = finite, .need = Need::optional,
     .doc = "Midpoint (with length and angle); both ends inside the plate or on its edge"},
    {.key = "cracks[].length", .type = KeyType::number, .unit = "m", .range = finite, .need = Need::optional,
     .doc = "With center and angle; at least lattice.dx"},
    {.key = "cracks[].angle", .type = KeyType::number, .unit = "deg", .range = finite, .need = Need::optional,
     .doc = "With center and length; from +x"},
    {.key = "cracks[].a", .type = KeyType::point, .unit = "m", .range = finite, .need = Need::optional,
     .doc = "End point (with b); inside the plate or on its edge", .resolved = WRITES(s.cracks[i].a)},
    {.key = "cracks[].b", .type = KeyType::point, .unit = "m", .range = finite, .need = Need::optional,
     .doc = "Other end point (with a); the crack is at least lattice.dx long", .resolved = WRITES(s.cracks[i].b)},

    {.key = "lattice", .type = KeyType::table, .need = Need::required, .doc = "The square lattice of points",
     .resolved = WRITES(entries(true))},
    {.key = "lattice.dx", .type = KeyType::number, .unit = "m", .range = positive, .need = Need::required,
     .doc = "Lattice spacing; width/dx and height/dx whole numbers, at most 2147483647 points",
     .resolved = WRITES(s.lattice.dx)},
    {.key = "lattice.horizon_ratio", .type = KeyType::number, .range = {1.5, 20, false, false, "(delta/dx)"},
     .need = Need::required,
     .doc = "Horizon delta over dx: below 1.5 too few bonds (below sqrt(2) only the 4 nearest neighbours: no "
            "shear stiffness)",
     .resolved = WRITES(s.lattice.horizon_ratio)},
    {.key = "lattice.orientation", .type = KeyType::choice, .need = Need::derived,
     .fallback = "\"axes\" when a bond of the axis-aligned lattice lies along material.theta, else \"fibers\"",
     .doc = "'axes': the lattice along the plate's edges; 'fibers': turned so that its axis bonds run along "
            "material.theta; 'fibers-diagonal': so that its diagonal bonds do (orthotropic dynamic scenes; "
            "docs/model.md section 18)",
     .choices = [] { return detail::names_of(detail::orientation_names); },
     // Written only when turned, so a scene on the axis-aligned lattice keeps its hash.
     .resolved = WRITES(s.lattice.orientation == LatticeOrientation::axes
                            ? KeyValue{}
                            : KeyValue{std::string(to_string(s.lattice.orientation))})},

    {.key = "material", .type = KeyType::table, .need = Need::required,
     .doc = "The material: the keys depend on the model; a key of another model is an error",
     .resolved = WRITES(entries(true))},
    {.key = "material.model", .type = KeyType::choice, .need = Need::required, .doc = "The micromodulus model",
     .choices = [] { return detail::names_of(detail::model_names); }, .resolved = WRITES(std::string(to_string(s.material.model)))},
    {.key = "material.rho", .type = KeyType::number, .unit = "kg/m^3", .range = positive, .need = Need::required,
     .doc = "Density", .resolved = WRITES(s.material.rho)},
    {.key = "material.E", .type = KeyType::number, .unit = "Pa", .range = positive, .need = Need::required,
     .doc = "Young's modulus", .model = ForModel::isotropic, .resolved = WRITES(ortho(s) ? KeyValue{} : s.material.E1)},
    {.key = "material.s0", .type = KeyType::number, .range = stretch, .need = Need::optional,
     .doc = "Critical stretch of every bond; give s0 or G0 (above 1 a bond practically never breaks: elastic "
            "studies)",
     .model = ForModel::isotropic,
     .resolved = WRITES(ortho(s) || s.material.G0 ? KeyValue{} : s.material.s_m0)},
    {.key = "material.G0", .type = KeyType::number, .unit = "J/m^2", .range = positive, .need = Need::optional,
     .doc = "Fracture energy, instead of s0: s0 is derived for the model's micromodulus (below) and must be in "
            "(0, 1000]",
     .model = ForModel::isotropic, .resolved = WRITES(ortho(s) ? KeyValue{} : maybe(s.material.G0))},
    {.key = "material.E1", .type = KeyType::number, .unit = "Pa", .range = positive, .need = Need::required,
     .doc = "Fiber direction; > E2 (the fiber micromodulus is proportional to E1 - E2)",
     .model = ForModel::orthotropic, .resolved = WRITES(ortho(s) ? KeyValue{s.material.E1} : KeyValue{})},
    {.key = "material.E2", .type = KeyType::number, .unit = "Pa", .range = positive, .need = Need::required,
     .doc = "Matrix", .model = ForModel::orthotropic,
     .resolved = WRITES(ortho(s) ? KeyValue{s.material.E2} : KeyValue{})},
    {.key = "material.theta", .type = KeyType::number, .unit = "deg", .range = {-180, 180, false, false, {}},
     .need = Need::required,
     .doc = "Fiber angle from +x; on the axis-aligned lattice some bond within the horizon must lie along it to "
            "1e-6 rad (the error names the nearest one in full), else the lattice turns with the fibers",
     .model = ForModel::orthotropic, .resolved = WRITES(ortho(s) ? KeyValue{s.material.theta_deg} : KeyValue{})},
    {.key = "material.s_m0", .type = KeyType::number, .range = stretch, .need = Need::required,
     .doc = "Critical stretch of matrix bonds", .model = ForModel::orthotropic,
     .resolved = WRITES(ortho(s) ? KeyValue{s.material.s_m0} : KeyValue{})},
    {.key = "material.s_a0", .type = KeyType::number, .range = stretch, .need = Need::required,
     .doc = "Critical stretch of fiber bonds", .model = ForModel::orthotropic,
     .resolved = WRITES(ortho(s) ? KeyValue{s.material.s_a0} : KeyValue{})},
    {.key = "material.nu", .type = KeyType::number, .range = finite, .need = Need::optional,
     .doc = "The bond-based plate model fixes nu12 = 1/3: any other value is refused",
     .allowed = "1/3 (within 1e-3)"},
    {.key = "material.G12", .type = KeyType::number, .unit = "Pa", .range = finite, .need = Need::optional,
     .doc = "Not an input: the model derives the shear modulus (D66 = D12)", .allowed = "refused"},
    {.key = "material.surface_correction", .type = KeyType::choice, .need = Need::defaulted, .fallback = "\"none\"",
     .doc = "Surface correction of the micromodulus: 'energy' scales each bond so that points near edges, holes "
            "and cracks store the bulk strain energy (docs/model.md section 17)",
     .choices = [] { return detail::names_of(detail::surface_correction_names); },
     // Written only when on, so the resolved scene of a scene without it (and the hash its
     // golden file records) is what it was before the key existed.
     .resolved = WRITES(s.material.surface_correction == SurfaceCorrection::none
                            ? KeyValue{}
                            : KeyValue{std::string(to_string(s.material.surface_correction))})},

    {.key = "material.weibull", .type = KeyType::table, .need = Need::optional,
     .doc = "Heterogeneous critical stretch (paper Eq. 31)", .resolved = WRITES(entries(s.material.weibull.has_value()))},
    {.key = "material.weibull.m", .type = KeyType::number,
     .range = {0, inf, true, false,
               "(the Weibull shape: the draw (-ln u)^(1/m) / Gamma(1 + 1/m) is undefined at m = 0, and m < 0 is not "
               "a Weibull law)"},
     .need = Need::required, .doc = "Shape; values below 1 are allowed but wild",
     .resolved = WRITES(s.material.weibull->m)},
    {.key = "material.weibull.seed", .type = KeyType::integer, .range = non_negative, .need = Need::required,
     .doc = "Random seed; no default, so a Weibull field is always reproducible from the scene",
     .resolved = WRITES(s.material.weibull->seed)},

    {.key = "quasi_static", .type = KeyType::table, .need = Need::optional,
     .doc = "A quasi-static problem (below); such a scene has no [loading], [time], [metrics] or [output]",
     .resolved = WRITES(entries(s.quasi_static.has_value()))},
    {.key = "quasi_static.clamp", .type = KeyType::choice, .need = Need::required,
     .doc = "The end whose layer within delta is held (u = 0)",
     .choices = [] { return detail::names_of(detail::clamp_names); },
     .resolved = WRITES(std::string(to_string(s.quasi_static->clamp)))},
    {.key = "quasi_static.load_step", .type = KeyType::number, .unit = "N", .range = positive, .need = Need::required,
     .doc = "Increment of the end load", .resolved = WRITES(s.quasi_static->load_step)},
    {.key = "quasi_static.load_max", .type = KeyType::number, .unit = "N", .range = positive, .need = Need::required,
     .doc = "Last load: a whole multiple of load_step, 1 to 10000 increments",
     .resolved = WRITES(s.quasi_static->load_max)},
    {.key = "quasi_static.solver", .type = KeyType::choice, .need = Need::defaulted, .fallback = "\"conjugate-gradient\"",
     .doc = "How each increment is solved to equilibrium", .choices = [] { return detail::names_of(detail::solver_names); },
     .resolved = WRITES(std::string(to_string(s.quasi_static->solver)))},
    {.key = "quasi_static.tolerance", .type = KeyType::number,
     .range = {1e-14, 1e-1, false, false, "(residual force / applied load)"}, .need = Need::defaulted,
     .fallback = "1e-6", .doc = "Converged when |r|_2 <= tolerance * F",
     .resolved = WRITES(s.quasi_static->tolerance)},
    {.key = "quasi_static.max_iterations", .type = KeyType::integer,
     .range = {1, 1e9, false, false, "(force evaluations per load increment)"}, .need = Need::defaulted,
     .fallback = "1000000", .doc = "Force evaluations per increment before the run stops",
     .resolved = WRITES(s.quasi_static->max_iterations)},

    {.key = "loading", .type = KeyType::table, .need = Need::required, .doc = "The grips (not in a quasi-static scene)",
     .resolved = WRITES(entries(dynamic(s)))},
    {.key = "loading.grips", .type = KeyType::choice, .need = Need::required,
     .doc = "The layers within grip_depth of these edges are pulled apart",
     .choices = [] { return detail::names_of(detail::grips_names); }, .resolved = WRITES(std::string(to_string(s.loading.grips)))},
    {.key = "loading.mode", .type = KeyType::choice, .need = Need::defaulted, .fallback = "\"edge-velocity\"",
     .doc = "How the plate is driven (docs/model.md section 11)",
     .choices = [] { return detail::names_of(detail::mode_names); }, .resolved = WRITES(std::string(to_string(s.loading.mode)))},
    {.key = "loading.velocity", .type = KeyType::number, .unit = "m/s", .range = non_negative, .need = Need::required,
     .doc = "Each grip outward", .resolved = WRITES(s.loading.velocity)},
    {.key = "loading.ramp", .type = KeyType::number, .unit = "s", .range = non_negative, .need = Need::defaulted,
     .fallback = "0", .doc = "Linear ramp of the grip speed from 0 (0: none); 0 with mode strain-rate",
     .resolved = WRITES(s.loading.ramp)},
    {.key = "loading.clamp_transverse", .type = KeyType::boolean, .need = Need::defaulted, .fallback = "false",
     .doc = "Grip points also held in the other direction", .resolved = WRITES(s.loading.clamp_transverse)},
    {.key = "loading.grip_depth", .type = KeyType::number, .unit = "m", .range = positive, .need = Need::derived,
     .fallback = "delta", .doc = "Depth of each grip layer from its edge; >= dx/2 (one row of points)",
     .resolved = WRITES(maybe(s.loading.grip_depth))},

    {.key = "time", .type = KeyType::table, .need = Need::required, .doc = "Time stepping (not in a quasi-static scene)",
     .resolved = WRITES(entries(dynamic(s)))},
    {.key = "time.end", .type = KeyType::number, .unit = "s", .range = positive, .need = Need::required,
     .doc = "Simulated time", .resolved = WRITES(s.time.end)},
    {.key = "time.dt", .type = KeyType::number, .unit = "s", .range = positive, .need = Need::derived,
     .fallback = "dt_fraction * dt_crit", .doc = "Time step; < end", .resolved = WRITES(maybe(s.time.dt))},
    {.key = "time.dt_fraction", .type = KeyType::number, .range = {0, 1, true, false, {}}, .need = Need::defaulted,
     .fallback = "0.8", .doc = "Used only without dt (may be given with it)", .resolved = WRITES(s.time.dt_fraction)},
    {.key = "time.allow_unstable_dt", .type = KeyType::boolean, .need = Need::defaulted, .fallback = "false",
     .doc = "Run even with dt > dt_crit (stability studies), with a warning; a run that blows up stops with exit "
            "code 3 (docs/stability.md)",
     .resolved = WRITES(s.time.allow_unstable_dt)},

    {.key = "contact", .type = KeyType::table, .need = Need::optional, .doc = "Contact between points",
     .resolved = WRITES(entries(true))},
    {.key = "contact.enabled", .type = KeyType::boolean, .need = Need::defaulted, .fallback = "true",
     .doc = "Short-range repulsive force (docs/model.md section 9)", .resolved = WRITES(s.contact.enabled)},

    {.key = "numerics", .type = KeyType::table, .need = Need::optional, .doc = "The force kernel's arithmetic",
     .resolved = WRITES(entries(s.numerics.precision != Precision::double_precision))},
    {.key = "numerics.precision", .type = KeyType::choice, .need = Need::defaulted, .fallback = "\"double\"",
     .doc = "'double': every operation in double precision; 'mixed': each bond's deformation, stretch, breaking "
            "test and force, and each point's sum of its forces, in single precision; the energies and the "
            "integrator's state in double (dynamic scenes; docs/model.md section 19)",
     .choices = [] { return detail::names_of(detail::precision_names); },
     // Written only when mixed, so a scene in double precision keeps its hash.
     .resolved = WRITES(s.numerics.precision == Precision::double_precision
                            ? KeyValue{}
                            : KeyValue{std::string(to_string(s.numerics.precision))})},

    {.key = "metrics", .type = KeyType::table, .need = Need::optional,
     .doc = "Sampling of the metrics (not in a quasi-static scene)", .resolved = WRITES(entries(dynamic(s)))},
    {.key = "metrics.interval", .type = KeyType::number, .unit = "s", .range = positive, .need = Need::defaulted,
     .fallback = "1e-7",
     .doc = "Sampling of the metrics and of the time series (its energies at the samples at least 10 steps apart, "
            "docs/model.md section 13); >= time.dt",
     .resolved = WRITES(s.metrics.interval)},
    {.key = "metrics.damage_at", .type = KeyType::times, .unit = "s", .range = non_negative, .need = Need::defaulted,
     .fallback = "[]", .doc = "Times at which the damage-point count is reported; each <= time.end",
     .resolved = WRITES(s.metrics.damage_at)},

    {.key = "output", .type = KeyType::table, .need = Need::optional,
     .doc = "What a run writes besides its metrics; nothing by default (not in a quasi-static scene)",
     .resolved = WRITES(entries(dynamic(s))), .physics = false},
    {.key = "output.fields", .type = KeyType::field_names, .need = Need::defaulted, .fallback = "[]",
     .doc = "Fields written to fields.h5 at the snapshot times; \"intact_bonds\": per point a uint32, bit k set while its bond along /points/family_offsets row k is intact (a family of at most 32 offsets: horizon_ratio below sqrt(10))", .choices = [] { return detail::field_names(); },
     .resolved = WRITES(fields_of(s.output)), .physics = false},
    {.key = "output.snapshot_at", .type = KeyType::times, .unit = "s", .range = non_negative, .need = Need::defaulted,
     .fallback = "[]", .doc = "Field snapshots at these times; each <= time.end", .resolved = WRITES(s.output.snapshot_at),
     .physics = false},
    {.key = "output.snapshot_interval", .type = KeyType::number, .unit = "s", .range = positive, .need = Need::optional,
     .doc = "Also a snapshot every interval from t = 0; <= time.end and >= time.dt",
     .resolved = WRITES(maybe(s.output.snapshot_interval)), .physics = false},
    {.key = "output.images", .type = KeyType::boolean, .need = Need::derived, .fallback = "true when image_at is given",
     .doc = "Damage images at image_at", .resolved = WRITES(s.output.images), .physics = false},
    {.key = "output.image_at", .type = KeyType::times, .unit = "s", .range = non_negative, .need = Need::defaulted,
     .fallback = "[]", .doc = "Times of the images `images/damage-<t>us.png`; each <= time.end",
     .resolved = WRITES(s.output.image_at), .physics = false},
    {.key = "output.image_scale", .type = KeyType::integer, .range = {1, 16, false, false, "(pixels per lattice spacing)"},
     .need = Need::derived, .fallback = "the plate at least 600 pixels wide",
     .doc = "Pixels per lattice spacing; an image is at most 8192 pixels wide",
     .resolved = WRITES(std::int64_t{s.output.image_scale}), .physics = false},
    {.key = "output.checkpoint_interval", .type = KeyType::number, .unit = "s", .range = positive,
     .need = Need::optional, .doc = "checkpoint.bin every interval (orthopd run --resume); <= time.end and >= time.dt",
     .resolved = WRITES(maybe(s.output.checkpoint_interval)), .physics = false},
};

#undef WRITES
// clang-format on

bool reads(ForModel key, ForModel model) { return key == ForModel::any || model == ForModel::any || key == model; }

}  // namespace

std::span<const KeySpec> scene_keys() { return table; }

const KeySpec* find_key(std::string_view key) {
  for (const KeySpec& k : table)
    if (k.key == key) return &k;
  return nullptr;
}

std::vector<std::string> keys_of(std::string_view parent, ForModel model) {
  std::vector<std::string> out;
  // With no model chosen, the isotropic keys come first (the order "did you mean" breaks
  // ties in).
  for (const ForModel pass : {ForModel::isotropic, ForModel::orthotropic}) {
    for (const KeySpec& k : table) {
      if (k.parent() != parent || !reads(k.model, model == ForModel::any ? pass : model)) continue;
      if (std::find(out.begin(), out.end(), k.name()) == out.end()) out.emplace_back(k.name());
    }
  }
  return out;
}

std::string unknown_key_message(std::string_view parent, std::string_view name, const std::string& shown, bool is_table,
                                ForModel preferred) {
  std::string msg = std::string("unknown ") + (is_table ? "table" : "key") + " '" + shown + "'";
  std::optional<std::string> hint;
  if (preferred != ForModel::any) hint = detail::did_you_mean(name, keys_of(parent, preferred));
  if (!hint) hint = detail::did_you_mean(name, keys_of(parent));
  if (hint) msg += " (did you mean '" + *hint + "'?)";
  return msg;
}

}  // namespace orthopd
