// Scene file (TOML) -> validated Scene (docs/scene-format.md). The keys, their types,
// units, ranges and defaults come from the schema (scene_schema.hpp); the rules between
// keys are here. Every message starts with the scene file and names the dotted key, the
// value, its unit and the allowed range; where the value came from follows in
// parentheses: "(line 12)" for the file, "(--set time.dt)" for a command-line override.

#include "orthopd/scene/scene_loader.hpp"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string_view>

#include <toml++/toml.h>

#include "orthopd/scene/material_constants.hpp"
#include "orthopd/scene/scene_schema.hpp"
#include "orthopd/support/errors.hpp"
#include "scene/did_you_mean.hpp"
#include "scene/scene_enums.hpp"
#include "scene/scene_overrides.hpp"
#include "scene/scene_text.hpp"
#include "support/format_g.hpp"

namespace orthopd {

using detail::EnumName;
using detail::fmt;
using detail::toml_string;
using detail::model_names;
using detail::grips_names;
using detail::mode_names;
using detail::clamp_names;
using detail::orientation_names;
using detail::precision_names;
using detail::surface_correction_names;
using detail::solver_names;

namespace {

using Node = toml::node;

// The rule of a string that is none of the allowed names: "must be one of 'a', 'b'", and
// the nearest name when v looks like a misspelling of one.
std::string one_of(const std::vector<std::string>& allowed, const std::string& v) {
  std::string rule = "must be one of";
  for (std::size_t i = 0; i < allowed.size(); ++i) rule += (i ? ", '" : " '") + allowed[i] + "'";
  if (auto hint = detail::did_you_mean(v, allowed)) rule += " (did you mean '" + *hint + "'?)";
  return rule;
}

const char* type_name(const Node& n) {
  switch (n.type()) {
    case toml::node_type::string: return "a string";
    case toml::node_type::integer: return "an integer";
    case toml::node_type::floating_point: return "a float";
    case toml::node_type::boolean: return "a boolean";
    case toml::node_type::table: return "a table";
    case toml::node_type::array: return "an array";
    case toml::node_type::date: return "a date";
    case toml::node_type::time: return "a time";
    case toml::node_type::date_time: return "a date-time";
    default: return "nothing";
  }
}

// A value as the user wrote it, for messages.
std::string text_of(const Node& n) {
  if (auto* s = n.as_string()) return toml_string(s->get());
  if (auto* i = n.as_integer()) return std::to_string(i->get());
  if (auto* f = n.as_floating_point()) return fmt(f->get());
  if (auto* b = n.as_boolean()) return b->get() ? "true" : "false";
  if (auto* a = n.as_array()) {
    std::string out = "[";
    for (std::size_t i = 0; i < a->size(); ++i) out += (i ? ", " : "") + text_of(*a->get(i));
    return out + "]";
  }
  if (n.is_table()) return "{...}";
  std::ostringstream os;
  n.visit([&](const auto& v) { os << v; });
  return os.str();
}

// An allowed interval for a number: the schema's, or one that depends on the scene
// (times within time.end); `note` may be longer than the schema's.
struct Range {
  Bounds bounds;
  std::string note;

  Range(const Bounds& b) : bounds(b), note(b.note) {}  // NOLINT: a schema range is a Range
  Range(double lo, double hi, bool lo_open, bool hi_open, std::string n)
      : bounds{lo, hi, lo_open, hi_open, {}}, note(std::move(n)) {}

  bool contains(double v) const { return bounds.contains(v); }
  std::string text(bool integer = false) const {
    Bounds b = bounds;
    b.note = note;
    return b.rule(integer);
  }
};

// A table being read and its dotted name ("material", "holes[0]"; "" for the root).
struct Section {
  const toml::table* table = nullptr;
  std::string path;
  std::string schema;  // its keys' path in the schema: "holes[]" for every entry


  std::string key(std::string_view k) const { return path.empty() ? std::string(k) : path + "." + std::string(k); }
  const Node* get(std::string_view k) const { return table ? table->get(k) : nullptr; }

  // The schema's entry for key k of this table; every key the reader asks for is there.
  const KeySpec& spec(std::string_view k) const {
    const std::string dotted = schema.empty() ? std::string(k) : schema + "." + std::string(k);
    const KeySpec* s = find_key(dotted);
    if (!s) throw std::logic_error("scene key '" + dotted + "' is not in the schema");
    return *s;
  }
};

// A scene's name names its default run folder (runs/<name>), so it must be one plain
// folder name: no separator, no "." or "..", no control character, no hidden folder.
constexpr std::size_t max_scene_name_length = 100;
constexpr const char* scene_name_rule =
    "a scene name is 1 to 100 letters, digits, '-', '_' or '.', and does not start with '.'";

bool is_scene_name(std::string_view name) {
  if (name.empty() || name.size() > max_scene_name_length || name.front() == '.') return false;
  return std::all_of(name.begin(), name.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '-' || c == '_' ||
           c == '.';
  });
}

bool is_listed(std::string_view k, const std::vector<std::string>& list) {
  return std::find(list.begin(), list.end(), k) != list.end();
}

// A key's default, from the schema's TOML text ("1e-3", "false", "\"edge-velocity\"").
double default_number(const KeySpec& k) {
  double v = 0;
  std::from_chars(k.fallback.data(), k.fallback.data() + k.fallback.size(), v);
  return v;
}
bool default_bool(const KeySpec& k) { return k.fallback == "true"; }
std::string default_string(const KeySpec& k) { return std::string(k.fallback.substr(1, k.fallback.size() - 2)); }

class Reader {
 public:
  Reader(std::string origin, const OutputSwitches& switches) : origin_(std::move(origin)), switches_(switches) {}

  Scene read(const toml::table& root) {
    const Section top{&root, "", ""};
    check_keys(top);
    Scene s;
    s.source_path = origin_;
    const std::string stem = std::filesystem::path(origin_).stem().string();
    s.name = opt_string(top, "name").value_or(stem.empty() ? "scene" : stem);
    if (!is_scene_name(s.name)) {
      const std::string rule = std::string(" is out of range: ") + scene_name_rule;
      if (top.get("name")) fail(top.get("name"), "name = " + toml_string(s.name) + rule);
      fail(nullptr, "the file's name gives the scene name " + toml_string(s.name) + ", which" + rule +
                        "; give the scene a name = \"...\"");
    }
    s.description = opt_string(top, "description").value_or(default_string(top.spec("description")));
    read_plate(table(top, "plate"), s.plate);
    lattice_ = table(top, "lattice");
    read_lattice(lattice_, s);
    if (lattice_.get("orientation")) orientation_asked_ = choice(lattice_, "orientation", orientation_names);
    read_material(table(top, "material"), s);
    const Section qs = table(top, "quasi_static");
    if (qs.table) {
      // A quasi-static scene has no grips, no time and no time series: their tables are
      // refused rather than ignored.
      for (const char* k : {"loading", "time", "metrics", "output"})
        if (const Node* n = top.get(k))
          fail(n, std::string("[") + k + "] is not used by a quasi-static scene ([quasi_static] is given): remove it");
      read_quasi_static(qs, s);
      read_contact(table(top, "contact"), s.contact);
      read_numerics(table(top, "numerics"), s.numerics);
      // The solvers converge to a residual of 1e-6 of the load and below (quasi_static.tolerance),
      // which single-precision bonds cannot resolve.
      if (s.numerics.precision != Precision::double_precision)
        fail(table(top, "numerics").get("precision"),
             "numerics.precision = \"mixed\" is for dynamic scenes: a quasi-static solve converges below what "
             "single-precision bonds resolve; remove it or use \"double\"");
      // The beam's clamped end and load line are lattice columns and rows.
      if (s.lattice.orientation != LatticeOrientation::axes)
        fail(lattice_.get("orientation") ? lattice_.get("orientation") : top.get("material"),
             "a quasi-static scene needs the axis-aligned lattice (its supports and load line are lattice columns "
             "and rows), but " +
                 lattice_.key("orientation") + " is \"" + to_string(s.lattice.orientation) + "\"" +
                 (lattice_.get("orientation") ? ""
                                              : " (no bond of the axis-aligned lattice lies along material.theta)"));
    } else {
      const Section loading = table(top, "loading");
      read_loading(loading, s.loading);
      check_grip_depth(loading, s);
      time_ = table(top, "time");
      read_time(time_, s.time);
      read_contact(table(top, "contact"), s.contact);
      read_numerics(table(top, "numerics"), s.numerics);
      read_metrics(table(top, "metrics"), s);
      read_output(table(top, "output"), s);
    }
    read_holes(top, s);
    read_cracks(top, s);
    return s;
  }

 private:
  std::string origin_;
  OutputSwitches switches_;
  Section lattice_;                                      // for messages about the orientation
  std::optional<LatticeOrientation> orientation_asked_;  // lattice.orientation, when given

  std::string where(const Node* at) const {
    if (!at) return "";
    const auto& src = at->source();
    if (src.path && *src.path != origin_) return " (" + *src.path + ")";
    if (src.begin.line > 0) return " (line " + std::to_string(src.begin.line) + ")";
    return "";
  }

  // For a rule naming another key: where that key was set, when it was an override.
  std::string if_override(const Node* other) const {
    const std::string w = where(other);
    return w.rfind(" (--set ", 0) == 0 ? w : "";
  }

  [[noreturn]] void fail(const Node* at, const std::string& what) const {
    throw InputError(origin_ + ": " + what + where(at));
  }

  [[noreturn]] void out_of_range(const Node* at, const std::string& key, const std::string& value,
                                 std::string_view unit, const std::string& rule) const {
    fail(at, key + " = " + value + (unit.empty() ? "" : " ") + std::string(unit) + (at ? "" : " (default)") +
                 " is out of range: " + rule);
  }

  [[noreturn]] void wrong_type(const Node& n, const std::string& key, const std::string& expected) const {
    const bool scalar = !n.is_table() && !n.is_array();
    fail(&n, key + (scalar ? " = " + text_of(n) : "") + " has the wrong type: expected " + expected + ", got " +
                 type_name(n));
  }

  // Strict keys: anything the schema does not list for this table is an error with the
  // nearest allowed key, looked up first among the keys of `preferred` (the chosen model).
  void check_keys(const Section& s, ForModel preferred = ForModel::any) const {
    if (!s.table) return;
    const std::vector<std::string> allowed = keys_of(s.schema);
    for (const auto& [k, v] : *s.table) {
      if (is_listed(k.str(), allowed)) continue;
      const bool is_table = v.is_table() ||
                            (v.is_array() && v.as_array()->is_array_of_tables() && !v.as_array()->empty());
      fail(&v, unknown_key_message(s.schema, k.str(), s.key(k.str()), is_table, preferred));
    }
  }

  const Node& need(const Section& s, std::string_view k) const {
    if (const Node* n = s.get(k)) return *n;
    fail(s.table, "missing required key '" + s.key(k) + "'");
  }

  Section table(const Section& parent, std::string_view k) const {
    const KeySpec& spec = parent.spec(k);
    const bool required = spec.need == Need::required;
    const Node* n = parent.get(k);
    if (!n) {
      // No position for the root: its "line 1" would point nowhere useful.
      if (required)
        fail(parent.path.empty() ? nullptr : parent.table, "missing required table [" + parent.key(k) + "]");
      return {nullptr, parent.key(k), spec.child_path()};
    }
    if (!n->is_table()) wrong_type(*n, parent.key(k), "a table");
    return {n->as_table(), parent.key(k), spec.child_path()};
  }

  std::vector<Section> table_array(const Section& parent, std::string_view k) const {
    const std::string schema = parent.spec(k).child_path();
    std::vector<Section> out;
    const Node* n = parent.get(k);
    if (!n) return out;
    const auto* arr = n->as_array();
    if (!arr) wrong_type(*n, parent.key(k), "an array of tables ([[" + std::string(k) + "]])");
    for (std::size_t i = 0; i < arr->size(); ++i) {
      const std::string key = parent.key(k) + "[" + std::to_string(i) + "]";
      const Node& e = *arr->get(i);
      if (!e.is_table()) wrong_type(e, key, "a table");
      out.push_back({e.as_table(), key, schema});
    }
    return out;
  }

  double as_number(const Node& n, const std::string& key) const {
    if (auto* f = n.as_floating_point()) return f->get();
    if (auto* i = n.as_integer()) return static_cast<double>(i->get());
    wrong_type(n, key, "a number");
  }

  double checked(const Node* n, const std::string& key, double v, std::string_view unit, const Range& r) const {
    if (!r.contains(v)) out_of_range(n, key, fmt(v), unit, r.text());
    return v;
  }

  // A required number within the schema's range, or `r` when the range depends on the scene.
  double number(const Section& s, std::string_view k, std::optional<Range> r = std::nullopt) const {
    const KeySpec& spec = s.spec(k);
    const Node& n = need(s, k);
    return checked(&n, s.key(k), as_number(n, s.key(k)), spec.unit, r.value_or(Range(spec.range)));
  }

  // A number that may be left out: the schema's default.
  double opt_number(const Section& s, std::string_view k) const {
    const KeySpec& spec = s.spec(k);
    const Node* n = s.get(k);
    return n ? checked(n, s.key(k), as_number(*n, s.key(k)), spec.unit, spec.range) : default_number(spec);
  }

  // An integer within the schema's range (printed as whole numbers).
  std::int64_t integer(const Node& n, const Section& s, std::string_view k) const {
    const KeySpec& spec = s.spec(k);
    const auto* i = n.as_integer();
    if (!i) wrong_type(n, s.key(k), "an integer");
    if (!spec.range.contains(static_cast<double>(i->get())))
      out_of_range(&n, s.key(k), std::to_string(i->get()), spec.unit, spec.range.rule(true));
    return i->get();
  }

  bool opt_bool(const Section& s, std::string_view k) const { return opt_bool(s, k, default_bool(s.spec(k))); }

  bool opt_bool(const Section& s, std::string_view k, bool fallback) const {
    const Node* n = s.get(k);
    if (!n) return fallback;
    if (!n->is_boolean()) wrong_type(*n, s.key(k), "a boolean (true or false)");
    return n->as_boolean()->get();
  }

  std::optional<std::string> opt_string(const Section& s, std::string_view k) const {
    const Node* n = s.get(k);
    if (!n) return std::nullopt;
    if (!n->is_string()) wrong_type(*n, s.key(k), "a string");
    return n->as_string()->get();
  }

  // One of `names`; a key that may be left out takes the schema's default.
  template <class E, std::size_t N>
  E choice(const Section& s, std::string_view k, const EnumName<E> (&names)[N]) const {
    const KeySpec& spec = s.spec(k);
    const Node* given = s.get(k);
    if (!given && spec.need == Need::defaulted) {
      for (const auto& e : names)
        if (default_string(spec) == e.name) return e.value;
    }
    const Node& n = need(s, k);
    if (!n.is_string()) wrong_type(n, s.key(k), "a string");
    const std::string& v = n.as_string()->get();
    std::vector<std::string> allowed;
    for (const auto& e : names) {
      if (v == e.name) return e.value;
      allowed.emplace_back(e.name);
    }
    out_of_range(&n, s.key(k), toml_string(v), "", one_of(allowed, v));
  }

  Vec2 point(const Section& s, std::string_view k) const {
    const Node& n = need(s, k);
    const auto* arr = n.as_array();
    const std::string key = s.key(k);
    if (!arr || arr->size() != 2 || !arr->get(0)->is_number() || !arr->get(1)->is_number())
      wrong_type(n, key, "[x, y] (two numbers)");
    const Vec2 p{as_number(*arr->get(0), key), as_number(*arr->get(1), key)};
    const KeySpec& spec = s.spec(k);
    if (!spec.range.contains(p[0]) || !spec.range.contains(p[1]))
      out_of_range(&n, key, fmt(p), spec.unit, spec.range.rule());
    return p;
  }

  void read_plate(const Section& p, Plate& plate) {
    plate_ = p;
    check_keys(p);
    plate.width = number(p, "width");
    plate.height = number(p, "height");
    plate.thickness = opt_number(p, "thickness");
  }

  void read_lattice(const Section& l, Scene& s) const {
    check_keys(l);
    s.lattice.dx = number(l, "dx");
    // Below sqrt(2) the family is the 4 nearest neighbours: a square lattice of axial bonds
    // has no shear stiffness. 1.5 keeps the diagonal bonds well inside the horizon; above 20
    // a point has over 1,200 bonds.
    const Node* h = l.get("horizon_ratio");
    const double ratio = h ? as_number(*h, l.key("horizon_ratio")) : 0.0;
    const bool too_small = h && std::isfinite(ratio) && ratio < 1.5;
    Range ratio_range = l.spec("horizon_ratio").range;
    if (too_small)
      ratio_range.note = "(delta/dx): below 1.5 the family has too few bonds for a solid (below sqrt(2) only the 4 "
                         "nearest neighbours, and a lattice of axial bonds has no shear stiffness)";
    s.lattice.horizon_ratio = number(l, "horizon_ratio", ratio_range);
    // Points sit at cell centres, so the cells must tile the plate exactly.
    whole_multiple(s, "width", s.plate.width);
    whole_multiple(s, "height", s.plate.height);
    // Refused here, before any later check counts sites (the holes, the image scale).
    if (!(s.lattice_columns() * s.lattice_rows() <= max_lattice_sites))
      out_of_range(l.get("dx"), l.key("dx"), fmt(s.lattice.dx), "m",
                   "gives " + fmt(s.lattice_columns()) + " x " + fmt(s.lattice_rows()) +
                       " lattice sites: " + max_lattice_sites_reason);
  }

  void whole_multiple(const Scene& s, std::string_view k, double length) const {
    const double n = length / s.lattice.dx;
    const double whole = std::round(n);
    if (whole >= 1 && std::abs(n - whole) <= 1e-9 * whole) return;
    out_of_range(plate_.get(k), plate_.key(k), fmt(length), "m",
                 "must be a whole multiple of lattice.dx = " + fmt(s.lattice.dx) + " m (" + std::string(k) +
                     "/dx = " + fmt(n) + ")");
  }

  void read_material(const Section& m, Scene& s) const {
    // The model first, so that a typo is matched against that model's keys.
    std::optional<MaterialModel> model;
    if (m.get("model")) model = choice(m, "model", model_names);
    const bool ortho = model == MaterialModel::improved_orthotropic;
    const ForModel keys_for = ortho ? ForModel::orthotropic : ForModel::isotropic;
    check_keys(m, model ? keys_for : ForModel::any);
    if (!model) need(m, "model");

    Material& mat = s.material;
    mat.model = *model;
    const std::vector<std::string> model_keys = keys_of(m.schema, keys_for);
    for (const auto& [k, v] : *m.table) {
      if (is_listed(k.str(), model_keys)) continue;
      const std::string key = m.key(k.str());
      if (ortho) {
        const char* use = k == "E" ? "use material.E1 (fiber) and material.E2 (matrix)"
                                   : "use material.s_m0 (matrix bonds) and material.s_a0 (fiber bonds)";
        fail(&v, key +
                     " is only used by the isotropic models ('classical-isotropic', "
                     "'improved-isotropic'); " +
                     use);
      }
      const char* use = k == "theta"               ? "isotropic models have no fiber direction"
                        : (k == "E1" || k == "E2") ? "use material.E"
                                                   : "use material.s0 (or material.G0)";
      fail(&v, key + " is only used by model 'improved-orthotropic'; " + use);
    }
    if (const Node* g = m.get("G12"))
      fail(g, m.key("G12") + " is not an input: the bond-based model derives the shear modulus "
                             "(D66 = D12); remove the key");
    if (const Node* nu = m.get("nu")) {
      const double v = as_number(*nu, m.key("nu"));
      if (!(std::abs(v - 1.0 / 3.0) <= 1e-3))
        out_of_range(nu, m.key("nu"), fmt(v), "",
                     "must be 1/3: the bond-based plate model fixes nu12 = 1/3 (omit the key)");
    }

    mat.rho = number(m, "rho");
    if (ortho) {
      mat.E1 = number(m, "E1");
      mat.E2 = number(m, "E2");
      if (!(mat.E1 > mat.E2))
        out_of_range(m.get("E1"), m.key("E1"), fmt(mat.E1), "Pa",
                     "must be > material.E2 = " + fmt(mat.E2) + " Pa" + if_override(m.get("E2")) +
                         ": E1 is the fiber direction, and the fiber micromodulus c_a is proportional to "
                         "E1 - E2, zero or negative for E1 <= E2 (fibers no stiffer than the matrix); use "
                         "'improved-isotropic' for E1 = E2");
      mat.theta_deg = number(m, "theta");
      s.lattice.orientation =
          orientation_asked_.value_or(has_lattice_direction(s) ? LatticeOrientation::axes : LatticeOrientation::fibers);
      if (s.lattice.orientation == LatticeOrientation::axes) check_theta(m, s);
      mat.s_m0 = number(m, "s_m0");
      mat.s_a0 = number(m, "s_a0");
    } else {
      const double E = number(m, "E");
      mat.E1 = mat.E2 = E;
      const Node* s0 = m.get("s0");
      const Node* G0 = m.get("G0");
      if (s0 && G0) fail(G0, "material.s0 and material.G0 are both given: give one (s0 is derived from G0)");
      if (!s0 && !G0) fail(m.table, "missing required key 'material.s0' (or 'material.G0')");
      if (s0) {
        mat.s_m0 = number(m, "s0");
      } else {
        mat.G0 = number(m, "G0");
        mat.s_m0 = stretch_from_energy(mat.model, E, *mat.G0, s.plate.thickness, s.horizon());
        const Bounds& stretch = m.spec("s0").range;
        if (!stretch.contains(mat.s_m0))
          out_of_range(G0, m.key("G0"), fmt(*mat.G0), m.spec("G0").unit,
                       "it gives s0 = " + fmt(mat.s_m0) + ", which " + stretch.rule());
      }
      mat.s_a0 = mat.s_m0;
      mat.theta_deg = 0;
      if (orientation_asked_ && *orientation_asked_ != LatticeOrientation::axes)
        fail(lattice_.get("orientation"), lattice_.key("orientation") + " = \"" + to_string(*orientation_asked_) +
                                              "\" turns the lattice along material.theta, and an isotropic model "
                                              "has no fibers: use \"axes\" or leave the key out");
    }

    mat.surface_correction = choice(m, "surface_correction", surface_correction_names);

    const Section w = table(m, "weibull");
    if (w.table) {
      check_keys(w);
      Weibull wb;
      wb.m = number(w, "m");
      wb.seed = static_cast<std::uint64_t>(integer(need(w, "seed"), w, "seed"));
      mat.weibull = wb;
    }
  }

  // Critical stretch from the fracture energy for the model's micromodulus: the energy
  // of all bonds crossing a unit crack length equals G0.
  static double stretch_from_energy(MaterialModel model, double E, double G0, double h, double delta) {
    Material mat;
    mat.model = model;
    mat.E1 = mat.E2 = E;
    return crit_stretch_from_energy(G0, micromodulus_c0(mat, h, delta), h, delta,
                                    model == MaterialModel::improved_isotropic);
  }

  // The offsets (a, b) of the axis-aligned lattice within the horizon, one of each pair
  // (a, b), (-a, -b): b > 0, or b = 0 and a > 0 (a fiber line is either sense).
  static std::vector<std::array<int, 2>> half_family(double ratio) {
    const int n = static_cast<int>(std::floor(ratio + 1e-9));
    std::vector<std::array<int, 2>> offsets;
    for (int b = 0; b <= n; ++b)
      for (int a = -n; a <= n; ++a)
        if (!(b == 0 && a <= 0) && a * a + b * b <= ratio * ratio + 1e-9) offsets.push_back({a, b});
    return offsets;
  }

  // True when a bond of the axis-aligned lattice within the horizon lies along theta, by
  // the law's fiber test (theta and theta + 180 are the same fibers).
  static bool has_lattice_direction(const Scene& s) {
    const double theta = s.material.theta_deg * std::numbers::pi / 180;
    for (const auto [a, b] : half_family(s.lattice.horizon_ratio)) {
      // sin(angle(a, b) - theta), written as the law's fiber test writes it.
      const double sine = (a * std::sin(theta) - b * std::cos(theta)) / std::hypot(double(a), double(b));
      if (std::abs(sine) < 1e-6) return true;
    }
    return false;
  }

  // Fibers are modelled by the bonds along theta, so on the axis-aligned lattice some
  // lattice offset within the horizon must point that way.
  void check_theta(const Section& m, const Scene& s) const {
    if (has_lattice_direction(s)) return;
    const double pi = std::numbers::pi;
    const double ratio = s.lattice.horizon_ratio;
    struct Direction {
      double deg;  // in [0, 180)
      int a, b;    // shortest lattice offset along it
    };
    std::vector<Direction> dirs;
    for (const auto [a, b] : half_family(ratio)) dirs.push_back({std::atan2(b, a) * 180 / pi, a, b});
    std::sort(dirs.begin(), dirs.end(), [](const Direction& x, const Direction& y) {
      return x.deg != y.deg ? x.deg < y.deg : x.a * x.a + x.b * x.b < y.a * y.a + y.b * y.b;
    });
    dirs.erase(std::unique(dirs.begin(), dirs.end(),
                           [](const Direction& x, const Direction& y) { return std::abs(x.deg - y.deg) < 1e-9; }),
               dirs.end());
    auto rounded = [](double d) {
      char buf[32];
      std::snprintf(buf, sizeof buf, "%.2f", d);
      std::string t = buf;
      t.erase(t.find_last_not_of('0') + 1);
      if (t.back() == '.') t.pop_back();
      return t;
    };
    // Distance between fiber lines, so 179 is next to 0.
    const double wanted = std::fmod(std::fmod(s.material.theta_deg, 180) + 180, 180);
    auto gap = [&](const Direction& d) {
      const double g = std::abs(d.deg - wanted);
      return std::min(g, 180 - g);
    };
    const Direction nearest = *std::min_element(
        dirs.begin(), dirs.end(), [&](const Direction& x, const Direction& y) { return gap(x) < gap(y); });
    constexpr std::size_t max_listed = 24;
    std::string list;
    for (std::size_t i = 0; i < dirs.size() && i < max_listed; ++i) list += (i ? ", " : "") + rounded(dirs[i].deg);
    if (dirs.size() > max_listed) list += ", ... (" + std::to_string(dirs.size()) + " in all)";
    // The nearest is given in full: theta must match a bond to 1e-6 rad.
    out_of_range(m.get("theta"), m.key("theta"), fmt(s.material.theta_deg), "deg",
                 "no bond of the axis-aligned lattice (" + lattice_.key("orientation") +
                     " = \"axes\") within the horizon (horizon_ratio = " + fmt(ratio) +
                     ") lies along it; nearest: " + fmt(nearest.deg) + " (bond offset (" + std::to_string(nearest.a) +
                     ", " + std::to_string(nearest.b) + ")); available (rounded): " + list +
                     "; or turn the lattice with the fibers: " + lattice_.key("orientation") + " = \"fibers\"");
  }

  void read_loading(const Section& l, Loading& load) const {
    check_keys(l);
    load.grips = choice(l, "grips", grips_names);
    load.mode = choice(l, "mode", mode_names);
    load.velocity = number(l, "velocity");
    load.ramp = opt_number(l, "ramp");
    load.clamp_transverse = opt_bool(l, "clamp_transverse");
    if (l.get("grip_depth")) load.grip_depth = number(l, "grip_depth");
    if (load.mode == LoadMode::strain_rate && load.ramp > 0)
      out_of_range(l.get("ramp"), l.key("ramp"), fmt(load.ramp), "s",
                   "must be 0 with mode 'strain-rate' (the plate starts at full speed)");
  }

  // A grip must hold at least one row of points (the rows sit dx/2 in from each edge).
  void check_grip_depth(const Section& l, const Scene& s) const {
    if (s.loading.grip_depth && !(*s.loading.grip_depth >= 0.5 * s.lattice.dx))
      out_of_range(l.get("grip_depth"), l.key("grip_depth"), fmt(*s.loading.grip_depth), "m",
                   "must be >= dx/2 = " + fmt(0.5 * s.lattice.dx) + " m (one row of points)");
  }

  void read_quasi_static(const Section& q, Scene& s) const {
    check_keys(q);
    QuasiStatic qs;
    qs.clamp = choice(q, "clamp", clamp_names);
    qs.load_step = number(q, "load_step");
    qs.load_max = number(q, "load_max");
    const double n = qs.load_max / qs.load_step;
    const double whole = std::round(n);
    if (!(whole >= 1 && std::abs(n - whole) <= 1e-9 * whole && whole <= 10000))
      out_of_range(q.get("load_max"), q.key("load_max"), fmt(qs.load_max), "N",
                   "must be a whole multiple of quasi_static.load_step = " + fmt(qs.load_step) + " N" +
                       if_override(q.get("load_step")) +
                       ", from 1 to 10000 increments (load_max/load_step = " + fmt(n) + ")");
    qs.solver = choice(q, "solver", solver_names);
    qs.tolerance = opt_number(q, "tolerance");
    const Node* iterations = q.get("max_iterations");
    qs.max_iterations = iterations ? integer(*iterations, q, "max_iterations")
                                   : std::llround(default_number(q.spec("max_iterations")));
    // The clamped layer (within delta of one end) and the loaded column must not meet.
    const double delta = s.horizon();
    if (!(s.plate.width > delta + s.lattice.dx))
      out_of_range(plate_.get("width"), plate_.key("width"), fmt(s.plate.width), "m",
                   "must be > delta + dx = " + fmt(delta + s.lattice.dx) +
                       " m in a quasi-static scene: the clamped layer (within delta of one end) would "
                       "reach the loaded end");
    s.quasi_static = qs;
  }

  void read_time(const Section& t, TimeControl& time) const {
    check_keys(t);
    time.end = number(t, "end");
    if (t.get("dt")) {
      time.dt = number(t, "dt");
      if (!(*time.dt < time.end))
        out_of_range(t.get("dt"), t.key("dt"), fmt(*time.dt), "s",
                     "must be < time.end = " + fmt(time.end) + " s" + if_override(t.get("end")));
    }
    time.dt_fraction = opt_number(t, "dt_fraction");
    time.allow_unstable_dt = opt_bool(t, "allow_unstable_dt");
  }

  void read_contact(const Section& c, Contact& contact) const {
    check_keys(c);
    contact.enabled = opt_bool(c, "enabled");
  }

  void read_numerics(const Section& n, Numerics& numerics) const {
    check_keys(n);
    numerics.precision = choice(n, "precision", precision_names);
  }

  void read_metrics(const Section& m, Scene& s) const {
    check_keys(m);
    MetricsSpec& metrics = s.metrics;
    metrics.interval = opt_number(m, "interval");
    if (s.time.dt && metrics.interval < *s.time.dt)
      out_of_range(m.get("interval"), m.key("interval"), fmt(metrics.interval), "s",
                   "must be >= time.dt = " + fmt(*s.time.dt) + " s" + if_override(time_.get("dt")));
    metrics.damage_at.clear();
    if (const Node* n = m.get("damage_at")) {
      const auto* arr = n->as_array();
      if (!arr) wrong_type(*n, m.key("damage_at"), "an array of times");
      const Range r{0, s.time.end, false, false, "(time.end)"};
      for (std::size_t i = 0; i < arr->size(); ++i) {
        const std::string key = m.key("damage_at") + "[" + std::to_string(i) + "]";
        const Node& e = *arr->get(i);
        metrics.damage_at.push_back(checked(&e, key, as_number(e, key), m.spec("damage_at").unit, r));
      }
    }
  }

  // Times at which something is written: each in [0, time.end]; for an output that is off,
  // only finite and >= 0 (its times are kept, not used, so time.end does not bound them).
  std::vector<double> times(const Section& t, std::string_view k, const Scene& s, bool used = true) const {
    std::vector<double> out;
    const Node* n = t.get(k);
    if (!n) return out;
    const auto* arr = n->as_array();
    if (!arr) wrong_type(*n, t.key(k), "an array of times");
    const KeySpec& spec = t.spec(k);
    const Range r = used ? Range{0, s.time.end, false, false, "(time.end)"} : Range(spec.range);
    for (std::size_t i = 0; i < arr->size(); ++i) {
      const std::string key = t.key(k) + "[" + std::to_string(i) + "]";
      const Node& e = *arr->get(i);
      out.push_back(checked(&e, key, as_number(e, key), spec.unit, r));
    }
    return out;
  }

  // An interval of simulated time: in (0, time.end] and >= time.dt; for an output that is
  // off, only > 0.
  double interval(const Section& o, std::string_view k, const Scene& s, bool used) const {
    const Node* n = o.get(k);
    const std::string key = o.key(k);
    const KeySpec& spec = o.spec(k);
    if (!used) return checked(n, key, as_number(*n, key), spec.unit, spec.range);
    const double v = checked(n, key, as_number(*n, key), spec.unit, {0, s.time.end, true, false, "(time.end)"});
    if (s.time.dt && v < *s.time.dt)
      out_of_range(n, key, fmt(v), "s",
                   "must be >= time.dt = " + fmt(*s.time.dt) + " s" + if_override(time_.get("dt")));
    return v;
  }

  void read_output(const Section& o, Scene& s) const {
    check_keys(o);
    OutputSpec& out = s.output;
    out = OutputSpec{};
    read_fields(o, s);
    if (o.get("checkpoint_interval")) out.checkpoint_interval = interval(o, "checkpoint_interval", s, true);
    check_snapshot_times(o, out);
    read_images(o, s);
  }

  // output.fields and the snapshot times. With --no-fields, the times are checked within
  // their own ranges only (time.end and time.dt do not bound times that are not used).
  void read_fields(const Section& o, Scene& s) const {
    OutputSpec& out = s.output;
    const bool used = !switches_.no_fields;
    if (const Node* n = o.get("fields")) {
      const auto* arr = n->as_array();
      if (!arr) wrong_type(*n, o.key("fields"), "an array of field names");
      const std::vector<std::string> names = o.spec("fields").choices();
      for (std::size_t i = 0; i < arr->size(); ++i) {
        const std::string key = o.key("fields") + "[" + std::to_string(i) + "]";
        const Node& e = *arr->get(i);
        if (!e.is_string()) wrong_type(e, key, "a string");
        const std::string& v = e.as_string()->get();
        bool* flag = v == "displacement"   ? &out.displacement
                     : v == "damage"       ? &out.damage
                     : v == "velocity"     ? &out.velocity
                     : v == "intact_bonds" ? &out.intact_bonds
                                           : nullptr;
        if (!flag) out_of_range(&e, key, toml_string(v), "", one_of(names, v));
        if (*flag) fail(&e, key + " = " + toml_string(v) + " is listed twice");
        *flag = true;
      }
    }
    out.snapshot_at = times(o, "snapshot_at", s, used);
    if (o.get("snapshot_interval")) out.snapshot_interval = interval(o, "snapshot_interval", s, used);
  }

  // Fields and snapshot times go together; --no-fields drops both (the resolved scene
  // then asks for no field file).
  void check_snapshot_times(const Section& o, OutputSpec& out) const {
    if (switches_.no_fields) {
      out.displacement = out.damage = out.velocity = out.intact_bonds = false;
      out.snapshot_at.clear();
      out.snapshot_interval.reset();
      return;
    }
    const bool snapshot_times = !out.snapshot_at.empty() || out.snapshot_interval;
    if (out.any_field() && !snapshot_times)
      fail(o.get("fields"), o.key("fields") + " needs snapshot times: give output.snapshot_at or "
                                              "output.snapshot_interval");
    if (!out.any_field() && snapshot_times) {
      const char* k = o.get("snapshot_at") ? "snapshot_at" : "snapshot_interval";
      std::string fields;
      for (const std::string& f : o.spec("fields").choices()) fields += (fields.empty() ? "\"" : ", \"") + f + "\"";
      fail(o.get(k), o.key(k) + " needs output.fields: list the fields to write (" + fields + ")");
    }
  }

  // output.images, image_at and image_scale. Images off (images = false, or --no-images):
  // the times and the scale are kept as given, each within its own range, but what only
  // matters for images written (times within time.end, the plate's width in pixels) is not
  // checked: it cannot refuse a run that writes none.
  void read_images(const Section& o, Scene& s) const {
    OutputSpec& out = s.output;
    const Node* at = o.get("image_at");
    if (at && !at->is_array()) wrong_type(*at, o.key("image_at"), "an array of times");
    const bool asked = opt_bool(o, "images", at && !at->as_array()->empty());
    out.images = asked && !switches_.no_images;
    out.image_at = times(o, "image_at", s, out.images);
    if (out.images && out.image_at.empty())
      fail(o.get("images"), o.key("images") + " = true needs output.image_at: the times of the images");
    // Default: the plate at least 600 pixels wide.
    const double nx = s.lattice_columns();
    out.image_scale = nx >= 600 ? 1 : static_cast<int>(std::clamp(std::ceil(600 / nx), 1.0, 16.0));
    if (const Node* n = o.get("image_scale")) out.image_scale = static_cast<int>(integer(*n, o, "image_scale"));
    constexpr double max_pixels = 8192;
    if (out.wants_images() && nx * out.image_scale > max_pixels)
      out_of_range(o.get("image_scale"), o.key("image_scale"), std::to_string(out.image_scale), "",
                   "gives a plate " + format_count(nx * out.image_scale) + " pixels wide: must be <= " +
                       format_count(max_pixels) + " pixels (" + format_count(nx) + " lattice sites)");
  }

  std::string plate_extent(const Plate& p) const {
    return "x in [" + fmt(-p.width / 2) + ", " + fmt(p.width / 2) + "] m, y in [" + fmt(-p.height / 2) + ", " +
           fmt(p.height / 2) + "] m";
  }

  static bool on_plate(const Plate& p, const Vec2& q) {
    const double tol = 1e-9 * std::max(p.width, p.height);
    return std::abs(q[0]) <= p.width / 2 + tol && std::abs(q[1]) <= p.height / 2 + tol;
  }

  void read_holes(const Section& top, Scene& s) const {
    const Plate& p = s.plate;
    const double tol = 1e-9 * std::max(p.width, p.height);
    for (const Section& h : table_array(top, "holes")) {
      check_keys(h);
      Hole hole;
      hole.center = point(h, "center");
      hole.radius = number(h, "radius");
      const Vec2& c = hole.center;
      if (!on_plate(p, c))
        out_of_range(h.get("center"), h.key("center"), fmt(c), "m",
                     "must lie inside the plate (" + plate_extent(p) + ")");
      if (std::abs(c[0]) + hole.radius > p.width / 2 + tol || std::abs(c[1]) + hole.radius > p.height / 2 + tol)
        out_of_range(h.get("radius"), h.key("radius"), fmt(hole.radius), "m",
                     "the hole at " + fmt(c) + " m crosses the plate edge: it must lie inside the plate (" +
                         plate_extent(p) + ")");
      s.holes.push_back(hole);
    }
    if (s.holes.empty()) return;

    // Same rule as the lattice builder: a point is removed when |p - c|^2 < r^2 (the
    // search ends at the first point kept, so it is short on any plate).
    const double nx = s.lattice_columns(), ny = s.lattice_rows();
    for (double j = 0; j < ny; ++j) {
      for (double i = 0; i < nx; ++i) {
        const double x = -p.width / 2 + (i + 0.5) * s.lattice.dx;
        const double y = -p.height / 2 + (j + 0.5) * s.lattice.dx;
        const bool removed = std::any_of(s.holes.begin(), s.holes.end(), [&](const Hole& hole) {
          const double ddx = x - hole.center[0], ddy = y - hole.center[1];
          return ddx * ddx + ddy * ddy < hole.radius * hole.radius;
        });
        if (!removed) return;
      }
    }
    fail(top.get("holes"), "holes remove every lattice point of the plate (" + format_count(nx) + " x " +
                               format_count(ny) + " points): nothing is left to simulate");
  }

  void read_cracks(const Section& top, Scene& s) const {
    const Plate& p = s.plate;
    const double dx = s.lattice.dx;
    const std::string short_rule = "must be >= lattice.dx = " + fmt(dx) +
                                   " m: a crack shorter than the lattice spacing would cut no or "
                                   "ill-defined bonds";
    for (const Section& c : table_array(top, "cracks")) {
      check_keys(c);
      const bool polar = c.get("center") || c.get("length") || c.get("angle");
      const bool ends = c.get("a") || c.get("b");
      if (polar && ends) fail(c.table, c.path + " gives both forms (center, length, angle and a, b): use one of them");
      if (!polar && !ends) fail(c.table, c.path + " needs either center, length and angle or the end points a and b");
      Crack crack;
      if (polar) {
        const Vec2 centre = point(c, "center");
        const double length = number(c, "length");
        const double angle = number(c, "angle");
        if (!(length >= dx * (1 - 1e-9))) out_of_range(c.get("length"), c.key("length"), fmt(length), "m", short_rule);
        const double rad = angle * std::numbers::pi / 180;
        const double hx = 0.5 * length * std::cos(rad), hy = 0.5 * length * std::sin(rad);
        crack.a = {centre[0] - hx, centre[1] - hy};
        crack.b = {centre[0] + hx, centre[1] + hy};
        for (const Vec2& q : {crack.a, crack.b})
          if (!on_plate(p, q))
            fail(c.get("center"), c.path + " reaches beyond the plate: its end point " + fmt(q) +
                                      " m must lie inside the plate or on its edge (" + plate_extent(p) + ")");
      } else {
        crack.a = point(c, "a");
        crack.b = point(c, "b");
        for (const char* k : {"a", "b"}) {
          const Vec2& q = *k == 'a' ? crack.a : crack.b;
          if (!on_plate(p, q))
            out_of_range(c.get(k), c.key(k), fmt(q), "m",
                         "must lie inside the plate or on its edge (" + plate_extent(p) + ")");
        }
        const double length = std::hypot(crack.b[0] - crack.a[0], crack.b[1] - crack.a[1]);
        if (!(length >= dx * (1 - 1e-9)))
          fail(c.table, c.path + " from a = " + fmt(crack.a) + " to b = " + fmt(crack.b) + " m is " + fmt(length) +
                            " m long" + (length == 0 ? " (zero length)" : "") + ": its length " + short_rule);
      }
      s.cracks.push_back(crack);
    }
  }

  Section plate_, time_;  // for messages that name their keys
};

}  // namespace

Scene parse_scene(const std::string& toml_text, const std::string& origin, const std::vector<Override>& overrides,
                  const OutputSwitches& switches) {
  toml::table root;
  try {
    root = toml::parse(toml_text, origin);
  } catch (const toml::parse_error& e) {
    throw InputError(origin + ": TOML syntax error at line " + std::to_string(e.source().begin.line) + ", column " +
                     std::to_string(e.source().begin.column) + ": " + std::string(e.description()));
  }
  apply_overrides(root, overrides, origin);
  return Reader(origin, switches).read(root);
}

Scene load_scene(const std::string& path, const std::vector<Override>& overrides, const OutputSwitches& switches) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw InputError(path + ": no such scene file");
  if (std::filesystem::is_directory(path, ec)) throw InputError(path + ": is a directory, not a scene file");
  // Checked before reading: a scene is a few kB, a file of gigabytes is the wrong file.
  const auto size = std::filesystem::file_size(path, ec);
  if (!ec && size > max_scene_file_bytes)
    throw InputError(path + ": the scene file is " + std::to_string(size) + " bytes, more than the " +
                     std::to_string(max_scene_file_bytes) + " (16 MiB) a scene file may have: is it the right file?");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot open the scene file");
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw InputError(path + ": cannot read the scene file");
  return parse_scene(text.str(), path, overrides, switches);
}

}  // namespace orthopd
