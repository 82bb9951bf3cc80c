#pragma once
// A palette image (one byte per pixel, up to 256 colours) with the few drawing primitives
// the damage images need: rectangles, lines, circle outlines and text in the built-in
// bitmap font. Everything drawn outside the image is clipped.

#include <cstdint>
#include <string_view>
#include <vector>

namespace orthopd {

struct Rgb {
  std::uint8_t r = 0, g = 0, b = 0;
  bool operator==(const Rgb&) const = default;
};

class IndexedImage {
 public:
  IndexedImage(int width, int height, std::vector<Rgb> palette, std::uint8_t fill = 0);

  int width() const { return width_; }
  int height() const { return height_; }
  const std::vector<Rgb>& palette() const { return palette_; }
  const std::vector<std::uint8_t>& pixels() const { return pixels_; }
  std::uint8_t at(int x, int y) const { return pixels_[static_cast<std::size_t>(y) * width_ + x]; }

  void set(int x, int y, std::uint8_t colour);
  void fill_rect(int x, int y, int w, int h, std::uint8_t colour);
  void frame(int x, int y, int w, int h, std::uint8_t colour);  // 1-pixel outline
  // Lines and circles in pixel coordinates (pixel centres at integer + 0.5); thickness in pixels.
  void line(double x0, double y0, double x1, double y1, std::uint8_t colour, int thickness = 1);
  void circle(double cx, double cy, double radius, std::uint8_t colour, int thickness = 1);
  // Text with its top-left corner at (x, y), each font pixel drawn as scale x scale.
  void text(int x, int y, std::string_view s, std::uint8_t colour, int scale = 1);

  static int text_width(std::string_view s, int scale = 1);
  static int text_height(int scale = 1);

 private:
  void dot(double x, double y, std::uint8_t colour, int thickness);

  int width_, height_;
  std::vector<Rgb> palette_;
  std::vector<std::uint8_t> pixels_;
};

}  // namespace orthopd
