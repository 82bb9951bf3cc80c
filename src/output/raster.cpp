#include "orthopd/output/raster.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "orthopd/output/bitmap_font.hpp"

namespace orthopd {

IndexedImage::IndexedImage(int width, int height, std::vector<Rgb> palette, std::uint8_t fill)
    : width_(width), height_(height), palette_(std::move(palette)) {
  if (width <= 0 || height <= 0 || palette_.empty() || palette_.size() > 256 || fill >= palette_.size())
    throw std::invalid_argument("IndexedImage: bad size or palette");
  pixels_.assign(static_cast<std::size_t>(width) * height, fill);
}

void IndexedImage::set(int x, int y, std::uint8_t colour) {
  if (x >= 0 && y >= 0 && x < width_ && y < height_) pixels_[static_cast<std::size_t>(y) * width_ + x] = colour;
}

void IndexedImage::fill_rect(int x, int y, int w, int h, std::uint8_t colour) {
  const int x0 = std::max(x, 0), y0 = std::max(y, 0);
  const int x1 = std::min(x + w, width_), y1 = std::min(y + h, height_);
  for (int j = y0; j < y1; ++j)
    std::fill_n(pixels_.begin() + static_cast<std::ptrdiff_t>(j) * width_ + x0, std::max(0, x1 - x0), colour);
}

void IndexedImage::frame(int x, int y, int w, int h, std::uint8_t colour) {
  fill_rect(x, y, w, 1, colour);
  fill_rect(x, y + h - 1, w, 1, colour);
  fill_rect(x, y, 1, h, colour);
  fill_rect(x + w - 1, y, 1, h, colour);
}

void IndexedImage::dot(double x, double y, std::uint8_t colour, int thickness) {
  // A square pen of `thickness` pixels centred on (x, y).
  const int x0 = static_cast<int>(std::floor(x - 0.5 * (thickness - 1)));
  const int y0 = static_cast<int>(std::floor(y - 0.5 * (thickness - 1)));
  fill_rect(x0, y0, thickness, thickness, colour);
}

void IndexedImage::line(double x0, double y0, double x1, double y1, std::uint8_t colour, int thickness) {
  // Half-pixel steps along the longer axis: no gaps, whatever the slope.
  const double n = std::ceil(2 * std::max(std::abs(x1 - x0), std::abs(y1 - y0)));
  for (int k = 0; k <= static_cast<int>(n); ++k) {
    const double s = n > 0 ? k / n : 0;
    dot(x0 + s * (x1 - x0), y0 + s * (y1 - y0), colour, thickness);
  }
}

void IndexedImage::circle(double cx, double cy, double radius, std::uint8_t colour, int thickness) {
  const int n = std::max(16, static_cast<int>(std::ceil(4 * std::numbers::pi * radius)));
  for (int k = 0; k < n; ++k) {
    const double a = 2 * std::numbers::pi * k / n;
    dot(cx + radius * std::cos(a), cy + radius * std::sin(a), colour, thickness);
  }
}

void IndexedImage::text(int x, int y, std::string_view s, std::uint8_t colour, int scale) {
  for (std::size_t i = 0; i < s.size(); ++i) {
    const int gx = x + static_cast<int>(i) * glyph_advance * scale;
    for (int r = 0; r < glyph_height; ++r) {
      const std::uint8_t bits = glyph_row(s[i], r);
      for (int c = 0; c < glyph_width; ++c)
        if (bits & (1u << (glyph_width - 1 - c))) fill_rect(gx + c * scale, y + r * scale, scale, scale, colour);
    }
  }
}

int IndexedImage::text_width(std::string_view s, int scale) {
  return s.empty() ? 0 : (static_cast<int>(s.size()) * glyph_advance - 1) * scale;
}

int IndexedImage::text_height(int scale) { return glyph_height * scale; }

}  // namespace orthopd
