#pragma once
// PNG files through libpng's simplified API (no setjmp): palette images written whole
// (temporary name, then renamed), and any PNG read back as RGB (tests, tools).

#include <cstdint>
#include <string>
#include <vector>

#include "orthopd/output/raster.hpp"

namespace orthopd {

// Writes the image as a palette PNG; throws IoError.
void write_png(const std::string& path, const IndexedImage& image);

struct RgbImage {
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgb;  // row-major, 3 bytes per pixel
  Rgb at(int x, int y) const {
    const std::size_t i = 3 * (static_cast<std::size_t>(y) * width + x);
    return {rgb[i], rgb[i + 1], rgb[i + 2]};
  }
};

// Reads any PNG as 8-bit RGB; throws IoError.
RgbImage read_png(const std::string& path);

}  // namespace orthopd
