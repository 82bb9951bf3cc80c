#pragma once
// The scene file's keys, each described once: dotted name, type, unit, allowed range,
// default, a one-line doc and how the resolved scene writes it. The reader's key and range
// checks, the --set check, the resolved-scene writer (to_toml, to_json, the scene hash)
// and the key reference in docs/scene-format.md all come from this table.

#include <cstddef>
#include <cstdint>
#include <limits>
#include <span>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "orthopd/scene/scene.hpp"

namespace orthopd {

enum class KeyType {
  table,        // [plate]
  table_array,  // [[holes]]
  string,
  choice,  // one of the names of `choices`
  boolean,
  number,  // a float or an integer
  integer,
  point,        // [x, y]
  times,        // an array of numbers (s)
  field_names,  // an array of names of `choices`, each once
};

// Which material models read a key (material.E is isotropic only).
enum class ForModel { any, isotropic, orthotropic };

// Whether a key may be left out, and what it is then.
enum class Need {
  required,   // within its table (and model)
  defaulted,  // `fallback` (TOML text) when left out
  optional,   // left out: absent (time.dt, [[holes]]) or one of alternatives (s0 or G0)
  derived,    // left out: computed from the rest of the scene, as `fallback` says in words
};

// A closed, open or half-open interval; infinite ends are unbounded. `note` follows the
// rule in messages ("(delta/dx)").
struct Bounds {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool lo_open = false, hi_open = false;
  std::string_view note;

  bool contains(double v) const;
  // "must be > 0", "must be in [1.5, 20] (delta/dx)"; integer keys print whole numbers.
  std::string rule(bool integer = false) const;
};

// A key's value in the resolved scene: absent (not written), a count of entries (a table:
// 0 or 1; an array of tables: any), or a value.
struct Entries {
  std::size_t count = 0;
};
using KeyValue = std::variant<std::monostate, Entries, bool, std::int64_t, std::uint64_t, double, std::string, Vec2,
                              std::vector<double>, std::vector<std::string>>;

struct KeySpec {
  std::string_view key;  // dotted; "holes[].radius" is the key of every [[holes]] entry
  KeyType type;
  std::string_view unit = {};  // as messages print it ("m", "kg/m^3"; "" for a pure number)
  Bounds range = {};           // numbers and integers (each element of `times`)
  Need need;
  std::string_view fallback = {};  // Need::defaulted: the TOML text; Need::derived: in words
  std::string_view doc = {};       // one line, for the key reference
  ForModel model = ForModel::any;
  // The allowed values in words where `range` does not say it all ("refused", "1/3").
  std::string_view allowed = {};
  std::vector<std::string> (*choices)() = nullptr;                  // KeyType::choice, field_names
  KeyValue (*resolved)(const Scene&, std::size_t entry) = nullptr;  // null: never written
  bool physics = true;  // false: left out of physics_toml and the scene hash ([output])

  std::string_view name() const;    // last part: "radius"
  std::string_view parent() const;  // "holes[]"; "" at the root
  bool is_table() const { return type == KeyType::table || type == KeyType::table_array; }
  // The path of this table's own keys: "holes[]" for [[holes]], "plate" for [plate].
  std::string child_path() const;
};

// Every key, in the order a resolved scene writes them (tables after their parent's keys).
std::span<const KeySpec> scene_keys();

// The key at a dotted schema path ("material.weibull.m", "holes[].center"), or null.
const KeySpec* find_key(std::string_view key);

// The names of the keys of a table ("" for the root, "holes[]"), in schema order. For
// [material], `model` picks that model's keys; ForModel::any gives every key, the
// isotropic ones first.
std::vector<std::string> keys_of(std::string_view table, ForModel model = ForModel::any);

// The message for a key `name` that table `table` does not have, shown as `shown`
// ("holes[0].radiu"): "unknown key 'shown' (did you mean '...'?)". `preferred` (the chosen
// model's keys) is searched for the hint first.
std::string unknown_key_message(std::string_view table, std::string_view name, const std::string& shown, bool is_table,
                                ForModel preferred = ForModel::any);

// The key reference of docs/scene-format.md (Markdown), rendered from scene_keys().
std::string render_key_reference();

// The markers around the generated reference in docs/scene-format.md.
inline constexpr std::string_view key_reference_begin =
    "<!-- BEGIN generated key reference: build/tests/scene_keys_doc docs/scene-format.md -->";
inline constexpr std::string_view key_reference_end = "<!-- END generated key reference -->";

}  // namespace orthopd
