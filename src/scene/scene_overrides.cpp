// Command-line overrides (--set key=value) applied to a scene's TOML tree before it is
// read (docs/scene-format.md): the key is checked against the schema (scene_schema.hpp),
// the value is parsed as TOML and carries "--set <key>" as its source, so that the
// reader's messages point at the override.

#include "scene/scene_overrides.hpp"

#include <string>
#include <vector>

#include "orthopd/scene/scene_schema.hpp"
#include "orthopd/support/errors.hpp"
#include "scene/scene_enums.hpp"
#include "scene/scene_text.hpp"

namespace orthopd {

namespace {

using Node = toml::node;
using detail::toml_string;

struct KeyPart {
  std::string name;
  std::optional<std::size_t> index;  // holes[0]
};

[[noreturn]] void override_error(const std::string& origin, const Override& o, const std::string& what) {
  throw InputError(origin + ": --set " + o.key + ": " + what);
}

std::vector<KeyPart> split_key(const std::string& origin, const Override& o) {
  std::vector<KeyPart> parts;
  std::size_t start = 0;
  while (true) {
    const std::size_t dot = o.key.find('.', start);
    std::string piece = o.key.substr(start, dot == std::string::npos ? std::string::npos : dot - start);
    KeyPart part;
    if (const auto open = piece.find('['); open != std::string::npos) {
      const std::string digits = piece.substr(open + 1, piece.size() - open - 2);
      if (piece.back() != ']' || digits.empty() || digits.size() > 9 ||
          digits.find_first_not_of("0123456789") != std::string::npos)
        override_error(origin, o, "bad index in '" + piece + "' (write e.g. holes[0].radius)");
      part.index = std::stoul(digits);
      piece.erase(open);
    }
    if (piece.empty() || piece.find_first_of("[] =\"'") != std::string::npos)
      override_error(origin, o, "bad key: every dotted part must be a plain name");
    part.name = piece;
    parts.push_back(part);
    if (dot == std::string::npos) return parts;
    start = dot + 1;
  }
}

// The override value as a TOML value, else as a plain string; its nodes carry the
// source "--set <key>" so that later messages point at the override.
toml::table parse_override_value(const std::string& origin, const Override& o) {
  const std::string src = "--set " + o.key;
  try {
    toml::table t = toml::parse("v = " + o.value, src);
    if (t.size() == 1 && t.get("v")) return t;
  } catch (const toml::parse_error&) {
  }
  try {
    return toml::parse("v = " + toml_string(o.value), src);
  } catch (const toml::parse_error& e) {
    override_error(origin, o, "the value is not valid text: " + std::string(e.description()));
  }
}

toml::table new_table(const std::string& src) {
  toml::table holder = toml::parse("t = {}", src);
  toml::table t = std::move(*holder.get_as<toml::table>("t"));
  t.is_inline(false);
  return t;
}

// The material model the scene names so far, for the "did you mean" of a material key.
ForModel model_of(const toml::table& root) {
  const auto model = root["material"]["model"].value<std::string>();
  if (!model) return ForModel::any;
  for (const auto& e : detail::model_names)
    if (*model == e.name)
      return e.value == MaterialModel::improved_orthotropic ? ForModel::orthotropic : ForModel::isotropic;
  return ForModel::any;
}

// A part of the key that names no key of its table in the schema is refused with the
// reader's own message; below a key that is no table, the walk says why.
void check_in_schema(const toml::table& root, const Override& o, const std::string& origin, const std::string& table,
                     const std::string& shown, const KeyPart& part, bool names_table) {
  const KeySpec* parent = table.empty() ? nullptr
                                        : find_key(table.substr(0, table.size() - (table.ends_with("[]") ? 2 : 0)));
  if (!table.empty() && (!parent || !parent->is_table())) return;
  const std::string dotted = table.empty() ? part.name : table + "." + part.name;
  if (find_key(dotted)) return;
  const ForModel preferred = table == "material" ? model_of(root) : ForModel::any;
  throw InputError(origin + ": " + unknown_key_message(table, part.name, shown, names_table, preferred) + " (--set " +
                   o.key + ")");
}

void apply_override(toml::table& root, const Override& o, const std::string& origin) {
  const std::vector<KeyPart> parts = split_key(origin, o);
  toml::table holder = parse_override_value(origin, o);
  Node& value = *holder.get("v");
  toml::table* cur = &root;
  std::string path, schema;
  for (std::size_t i = 0; i < parts.size(); ++i) {
    const KeyPart& part = parts[i];
    path += (i ? "." : "") + part.name;
    const bool last = i + 1 == parts.size();
    const bool names_table = !last || part.index || value.is_table() ||
                             (value.is_array() && value.as_array()->is_array_of_tables() && !value.as_array()->empty());
    check_in_schema(root, o, origin, schema, path, part, names_table);
    schema += (i ? "." : "") + part.name + (part.index ? "[]" : "");
    if (last && !part.index) {
      cur->insert_or_assign(part.name, std::move(value));
      return;
    }
    Node* child = cur->get(part.name);
    if (!child) {
      if (part.index) override_error(origin, o, "'" + path + "' does not exist");
      child = &cur->insert(part.name, new_table("--set " + o.key)).first->second;
    }
    if (part.index) {
      auto* arr = child->as_array();
      if (!arr) override_error(origin, o, "'" + path + "' is not an array");
      if (*part.index >= arr->size())
        override_error(origin, o, "'" + path + "' has " + std::to_string(arr->size()) + " entries");
      path += '[' + std::to_string(*part.index) + ']';
      if (last) {
        arr->replace(arr->cbegin() + static_cast<std::ptrdiff_t>(*part.index), std::move(value));
        return;
      }
      child = arr->get(*part.index);
    }
    cur = child->as_table();
    if (!cur) override_error(origin, o, "'" + path + "' is not a table");
  }
}

}  // namespace

void apply_overrides(toml::table& root, const std::vector<Override>& overrides, const std::string& origin) {
  for (const Override& o : overrides) apply_override(root, o, origin);
}

Override parse_override(const std::string& text) {
  const std::size_t eq = text.find('=');
  if (eq == std::string::npos) throw InputError("--set " + text + ": expected key=value, e.g. --set time.dt=5e-9");
  auto trim = [](std::string s) {
    const auto b = s.find_first_not_of(" \t"), e = s.find_last_not_of(" \t");
    return b == std::string::npos ? std::string() : s.substr(b, e - b + 1);
  };
  Override o{trim(text.substr(0, eq)), trim(text.substr(eq + 1))};
  if (o.key.empty()) throw InputError("--set " + text + ": the key before '=' is empty");
  return o;
}

}  // namespace orthopd
