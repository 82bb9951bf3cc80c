// libFuzzer target: the scene loader on arbitrary bytes (bash tools/fuzz.sh). Every input
// must give a Scene or an InputError; any other exception, a crash or a sanitizer finding
// is a bug. A scene that loads must load again from its resolved TOML (what a run writes
// as scene.toml) and give the same resolved TOML.
#include <cstdint>
#include <string>

#include "orthopd/scene/scene_loader.hpp"
#include "orthopd/support/errors.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const orthopd::Scene scene = orthopd::parse_scene(text, "fuzz.toml");
    const std::string resolved = orthopd::to_toml(scene);
    const orthopd::Scene again = orthopd::parse_scene(resolved, "resolved.toml");
    if (orthopd::to_toml(again) != resolved) __builtin_trap();
  } catch (const orthopd::InputError&) {
  }
  return 0;
}
