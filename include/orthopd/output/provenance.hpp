#pragma once
// Where a result comes from: the build that made it and the scene it ran. Recorded with
// every result (metrics.json, fields.h5) and checked by a checkpoint before a run resumes.

#include <string>

#include "orthopd/scene/scene.hpp"

namespace orthopd {

const char* version();   // the project's version (CMakeLists.txt)
const char* revision();  // the git commit the build was made from

// Stable hash of the resolved scene text without its [output] table (FNV-1a, hex): output
// options do not change results.
std::string scene_hash(const Scene& scene);

}  // namespace orthopd
