// The resolved scene (every default written out) from a Scene, as TOML and JSON: the keys,
// their order and which of them a scene writes come from the schema (scene_schema.hpp).
//
// The TOML text is also what the scene hash is computed over (physics_toml), so its form
// is fixed: keys in schema order, numbers in their shortest exact form (std::to_chars),
// basic strings. toml++'s formatter is not used for it: it sorts the keys of a table and
// prints floats with 17 significant digits (Debian's build has no floating-point
// to_chars), which would change every scene hash and the text a resolved scene reads as.

#include "orthopd/scene/scene_loader.hpp"

#include <algorithm>
#include <string>

#include <nlohmann/json.hpp>

#include "orthopd/scene/scene_schema.hpp"
#include "scene/scene_text.hpp"

namespace orthopd {

namespace {

using ojson = nlohmann::ordered_json;
using detail::fmt;
using detail::toml_string;

ojson json_of(const KeyValue& v) {
  return std::visit(
      [](const auto& x) -> ojson {
        using T = std::decay_t<decltype(x)>;
        if constexpr (std::is_same_v<T, std::monostate> || std::is_same_v<T, Entries>) return nullptr;
        else if constexpr (std::is_same_v<T, Vec2>) return ojson::array({x[0], x[1]});
        else return x;
      },
      v);
}

// The keys of table `path` ("", "material", "holes[]") for entry `entry`, in schema
// order; `physics_only` leaves out what does not change a run's results ([output]).
ojson table_json(const Scene& s, std::string_view path, std::size_t entry, bool physics_only) {
  ojson j = ojson::object();
  for (const KeySpec& k : scene_keys()) {
    if (k.parent() != path || !k.resolved || (physics_only && !k.physics)) continue;
    const KeyValue v = k.resolved(s, entry);
    const std::string name(k.name());
    if (k.type == KeyType::table_array) {
      j[name] = ojson::array();
      for (std::size_t i = 0; i < std::get<Entries>(v).count; ++i)
        j[name].push_back(table_json(s, k.child_path(), i, physics_only));
    } else if (k.type == KeyType::table) {
      if (std::get<Entries>(v).count) j[name] = table_json(s, k.child_path(), entry, physics_only);
    } else if (!std::holds_alternative<std::monostate>(v)) {
      j[name] = json_of(v);
    }
  }
  return j;
}

std::string toml_value(const ojson& v) {
  switch (v.type()) {
    case ojson::value_t::string: return toml_string(v.get<std::string>());
    case ojson::value_t::boolean: return v.get<bool>() ? "true" : "false";
    case ojson::value_t::number_integer: return std::to_string(v.get<std::int64_t>());
    case ojson::value_t::number_unsigned: return std::to_string(v.get<std::uint64_t>());
    case ojson::value_t::number_float: {
      // Shortest round-trip text; ".0" keeps integral values floats.
      std::string t = fmt(v.get<double>());
      if (t.find_first_of(".en") == std::string::npos) t += ".0";
      return t;
    }
    case ojson::value_t::array: {
      std::string out = "[";
      for (std::size_t i = 0; i < v.size(); ++i) out += (i ? ", " : "") + toml_value(v[i]);
      return out + "]";
    }
    default: return "{}";  // not produced by table_json
  }
}

bool is_table_array(const ojson& v) {
  return v.is_array() && !v.empty() && std::all_of(v.begin(), v.end(), [](const ojson& e) { return e.is_object(); });
}

void write_toml(std::string& out, const ojson& table, const std::string& path) {
  for (const auto& [k, v] : table.items())
    if (!v.is_object() && !is_table_array(v)) out += k + " = " + toml_value(v) + "\n";
  for (const auto& [k, v] : table.items()) {
    const std::string sub = path.empty() ? k : path + "." + k;
    if (v.is_object()) {
      out += "\n[" + sub + "]\n";
      write_toml(out, v, sub);
    } else if (is_table_array(v)) {
      for (const auto& e : v) {
        out += "\n[[" + sub + "]]\n";
        write_toml(out, e, sub);
      }
    }
  }
}

}  // namespace

std::string physics_toml(const Scene& scene) {
  std::string out = "# Resolved scene: every default written out; it loads again as it is.\n";
  write_toml(out, table_json(scene, "", 0, true), "");
  return out;
}

std::string to_toml(const Scene& scene) {
  std::string out = "# Resolved scene: every default written out; it loads again as it is.\n";
  write_toml(out, table_json(scene, "", 0, false), "");
  return out;
}

std::string to_json(const Scene& scene) { return table_json(scene, "", 0, false).dump(2); }

}  // namespace orthopd
