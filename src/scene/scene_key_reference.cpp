// The key reference of docs/scene-format.md, rendered from the schema (scene_schema.hpp):
// one Markdown table per TOML table. tests/helpers/scene_keys_doc.cpp writes it into the
// page; a unit test checks that the committed page is current.

#include <string>

#include "orthopd/scene/scene_schema.hpp"

namespace orthopd {

namespace {

std::string type_text(const KeySpec& k) {
  switch (k.type) {
    case KeyType::table: return "table";
    case KeyType::table_array: return "array of tables";
    case KeyType::string: return "string";
    case KeyType::choice: return "string";
    case KeyType::boolean: return "boolean";
    case KeyType::number: return "number";
    case KeyType::integer: return "integer";
    case KeyType::point: return "[x, y]";
    case KeyType::times: return "array of numbers";
    case KeyType::field_names: return "array of strings";
  }
  return "?";
}

std::string quoted_list(const std::vector<std::string>& names, const char* sep) {
  std::string out;
  for (std::size_t i = 0; i < names.size(); ++i) out += (i ? sep : "") + ("`\"" + names[i] + "\"`");
  return out;
}

std::string allowed_text(const KeySpec& k) {
  if (!k.allowed.empty()) return std::string(k.allowed);
  switch (k.type) {
    case KeyType::choice: return quoted_list(k.choices(), " | ");
    case KeyType::field_names: return "any of " + quoted_list(k.choices(), ", ") + ", each once";
    case KeyType::number:
    case KeyType::integer:
    case KeyType::point:
    case KeyType::times: {
      std::string rule = k.range.rule(k.type == KeyType::integer);
      rule.erase(0, std::string("must be ").size());
      if (rule.rfind("in ", 0) == 0) rule.erase(0, 3);
      return (k.type == KeyType::times ? "each " : "") + rule;
    }
    default: return "";
  }
}

std::string model_text(ForModel m) {
  return m == ForModel::isotropic ? " (isotropic models)" : m == ForModel::orthotropic ? " (improved-orthotropic)" : "";
}

std::string default_text(const KeySpec& k) {
  std::string out;  // appended, not "..." + temporary: that trips GCC 12's -Wrestrict
  switch (k.need) {
    case Need::required: out = "required"; break;
    case Need::optional: out = "optional"; break;
    case Need::defaulted: return "`" + std::string(k.fallback) + "`";
    case Need::derived: return std::string(k.fallback);
  }
  out += model_text(k.model);
  return out;
}

std::string cell(std::string_view text) {
  std::string out;
  for (const char c : text) out += c == '|' ? std::string("\\|") : std::string(1, c);
  return out;
}

std::string heading(const KeySpec* table) {
  if (!table) return "#### Top level\n\n";
  const std::string name(table->key);
  return table->type == KeyType::table_array ? "#### `[[" + name + "]]`\n\n" : "#### `[" + name + "]`\n\n";
}

// One table's keys (not its sub-tables: they get their own section).
std::string section(const KeySpec* table, std::string_view path) {
  std::string out = heading(table);
  if (table)
    out += std::string(table->doc) + ". " + (table->need == Need::required ? "Required" : "Optional") + ".\n\n";
  out += "| Key | Type | Unit | Allowed | Default | Description |\n|---|---|---|---|---|---|\n";
  for (const KeySpec& k : scene_keys()) {
    if (k.parent() != path || k.is_table()) continue;
    out += "| `" + std::string(k.name()) + "` | " + cell(type_text(k)) + " | " + cell(k.unit) + " | " +
           cell(allowed_text(k)) + " | " + cell(default_text(k)) + " | " + cell(k.doc) + " |\n";
  }
  return out;
}

}  // namespace

std::string render_key_reference() {
  std::string out = std::string(key_reference_begin) + "\n\n" + section(nullptr, "");
  for (const KeySpec& k : scene_keys())
    if (k.is_table()) {
      out += '\n';  // appended, not "\n" + temporary: that trips GCC 12's -Wrestrict
      out += section(&k, k.child_path());
    }
  return out + "\n" + std::string(key_reference_end) + "\n";
}

}  // namespace orthopd
