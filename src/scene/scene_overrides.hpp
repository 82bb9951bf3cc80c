#pragma once
// --set overrides on a scene's TOML tree (scene_overrides.cpp).

#include <string>
#include <vector>

#include <toml++/toml.h>

#include "orthopd/scene/scene_loader.hpp"

namespace orthopd {

// Applies the overrides in order (the last of one key wins). Throws InputError, the
// message starting with `origin`, for a malformed key, a key the schema does not have or a
// path the tree cannot take (an index beyond an array, a key below a number).
void apply_overrides(toml::table& root, const std::vector<Override>& overrides, const std::string& origin);

}  // namespace orthopd
