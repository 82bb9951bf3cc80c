#include "orthopd/output/provenance.hpp"

#include <cstdint>
#include <cstdio>

#include "orthopd/scene/scene_loader.hpp"

namespace orthopd {

const char* version() { return ORTHOPD_VERSION; }
const char* revision() { return ORTHOPD_REVISION; }

std::string scene_hash(const Scene& scene) {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  for (unsigned char c : physics_toml(scene)) {
    h ^= c;
    h *= 0x100000001b3ULL;
  }
  char text[17];
  std::snprintf(text, sizeof text, "%016llx", static_cast<unsigned long long>(h));
  return text;
}

}  // namespace orthopd
