#pragma once
// Scene file (TOML) -> validated Scene. Strict: an unknown key is an error with a
// "did you mean", a value out of range names the file, the key, the value, the allowed
// range and the unit. Nothing is clamped, nothing is ignored. The keys, their ranges,
// units and defaults are the table of scene_schema.hpp.

#include <cstdint>
#include <string>
#include <vector>

#include "orthopd/scene/scene.hpp"

namespace orthopd {

// One command-line override: dotted TOML path and value text, e.g. "time.dt" = "5e-9".
struct Override {
  std::string key;
  std::string value;
};

// Parses "key=value" (as given to --set); throws InputError when malformed.
Override parse_override(const std::string& text);

// Largest scene file read (the paper's scenes are about 1 kB); a larger one is refused
// before it is read.
constexpr std::uintmax_t max_scene_file_bytes = 16u << 20;

// Output turned off whatever the scene's [output] asks (orthopd run --no-images,
// --no-fields). The loader then checks that output's keys within their own ranges only, not
// against the rest of the scene (times within time.end, the plate's width in pixels), so
// what is not written cannot refuse the scene; the resolved scene says the output is off
// (images = false, the times kept; no fields and no snapshot times).
struct OutputSwitches {
  bool no_images = false;
  bool no_fields = false;
};

// Reads, overrides and validates a scene. Throws InputError (bad content, a missing file
// or one above max_scene_file_bytes; the message starts with the path).
Scene load_scene(const std::string& path, const std::vector<Override>& overrides = {},
                 const OutputSwitches& switches = {});

// Same, from TOML text; `origin` names the source in messages.
Scene parse_scene(const std::string& toml_text, const std::string& origin, const std::vector<Override>& overrides = {},
                  const OutputSwitches& switches = {});

// The fully resolved scene (every default written out) as TOML text that
// load_scene accepts again and that gives the same Scene.
std::string to_toml(const Scene& scene);

// The same without the [output] table: what a run's results depend on (the scene hash).
std::string physics_toml(const Scene& scene);

// The same as to_toml, as a JSON object text.
std::string to_json(const Scene& scene);

}  // namespace orthopd
