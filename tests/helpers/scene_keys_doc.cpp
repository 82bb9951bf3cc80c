// Writes the key reference rendered from the scene schema into docs/scene-format.md,
// between its BEGIN and END markers (the unit test SceneKeyReference checks the page is
// current): scene_keys_doc docs/scene-format.md. With --print, writes the reference to
// standard output instead.
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>

#include "orthopd/scene/scene_schema.hpp"

int main(int argc, char** argv) {
  const std::string arg = argc == 2 ? argv[1] : "";
  if (arg.empty()) {
    std::cerr << "usage: scene_keys_doc docs/scene-format.md | --print\n";
    return 2;
  }
  const std::string reference = orthopd::render_key_reference();
  if (arg == "--print") {
    std::cout << reference;
    return 0;
  }
  std::ifstream in(arg);
  std::stringstream text;
  text << in.rdbuf();
  std::string page = text.str();
  const auto begin = page.find(orthopd::key_reference_begin);
  const auto end = page.find(orthopd::key_reference_end);
  if (!in || begin == std::string::npos || end == std::string::npos || end < begin) {
    std::cerr << arg << ": no generated key reference (markers " << orthopd::key_reference_begin << " ... "
              << orthopd::key_reference_end << ")\n";
    return 1;
  }
  const auto after = page.find('\n', end);
  page.replace(begin, (after == std::string::npos ? page.size() : after + 1) - begin, reference);
  std::ofstream out(arg, std::ios::trunc);
  out << page;
  return out ? 0 : 1;
}
