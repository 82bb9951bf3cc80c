#include "orthopd/output/png_file.hpp"

#include <cerrno>
#include <cstdio>
#include <cstring>

#include <png.h>

#include "orthopd/support/atomic_file.hpp"
#include "orthopd/support/errors.hpp"

namespace orthopd {

void write_png(const std::string& path, const IndexedImage& image) {
  png_image png;
  std::memset(&png, 0, sizeof png);
  png.version = PNG_IMAGE_VERSION;
  png.width = static_cast<png_uint_32>(image.width());
  png.height = static_cast<png_uint_32>(image.height());
  png.format = PNG_FORMAT_RGB_COLORMAP;
  png.colormap_entries = static_cast<png_uint_32>(image.palette().size());
  std::vector<std::uint8_t> colormap;
  for (const Rgb& c : image.palette()) colormap.insert(colormap.end(), {c.r, c.g, c.b});

  const std::string part = path + ".part";
  std::FILE* f = create_part(part);
  errno = 0;
  if (!png_image_write_to_stdio(&png, f, 0, image.pixels().data(), image.width(), colormap.data())) {
    const std::string why = errno ? std::strerror(errno) : png.message;
    png_image_free(&png);
    std::fclose(f);
    std::remove(part.c_str());
    throw IoError("cannot write image '" + part + "': " + why);
  }
  commit_part(f, part, path);
}

RgbImage read_png(const std::string& path) {
  png_image png;
  std::memset(&png, 0, sizeof png);
  png.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_file(&png, path.c_str()))
    throw IoError("cannot read image '" + path + "': " + png.message);
  png.format = PNG_FORMAT_RGB;
  RgbImage out;
  out.width = static_cast<int>(png.width);
  out.height = static_cast<int>(png.height);
  out.rgb.resize(PNG_IMAGE_SIZE(png));
  if (!png_image_finish_read(&png, nullptr, out.rgb.data(), 0, nullptr)) {
    const std::string why = png.message;
    png_image_free(&png);
    throw IoError("cannot read image '" + path + "': " + why);
  }
  return out;
}

}  // namespace orthopd
