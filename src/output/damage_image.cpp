#include "orthopd/output/damage_image.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>

#include "orthopd/observers/damage.hpp"

namespace orthopd {

namespace {

// matplotlib's "inferno" (CC0) at 17 even steps, reversed below so that intact is pale.
constexpr std::array<Rgb, 17> inferno = {{{0, 0, 4},
                                          {11, 7, 36},
                                          {33, 12, 74},
                                          {61, 9, 101},
                                          {87, 16, 110},
                                          {113, 25, 110},
                                          {138, 34, 106},
                                          {163, 44, 97},
                                          {188, 55, 84},
                                          {210, 70, 68},
                                          {228, 90, 49},
                                          {241, 115, 29},
                                          {249, 142, 9},
                                          {252, 172, 17},
                                          {249, 203, 53},
                                          {242, 234, 105},
                                          {252, 255, 164}}};

// Palette: four fixed colours, then the damage levels.
enum : std::uint8_t { page = 0, ink = 1, edge = 2, outline = 3, first_level = 4 };
constexpr int levels = 256 - first_level;

std::uint8_t level_of(double phi) {
  const double p = std::clamp(std::isfinite(phi) ? phi : 1.0, 0.0, 1.0);
  return static_cast<std::uint8_t>(first_level + std::lround(p * (levels - 1)));
}

std::vector<Rgb> palette() {
  std::vector<Rgb> p = {page_colour(), {0, 0, 0}, {110, 110, 110}, flaw_outline_colour()};
  for (int k = 0; k < levels; ++k) p.push_back(damage_colour(double(k) / (levels - 1)));
  return p;
}

int text_scale(int plate_width) { return plate_width >= 500 ? 2 : 1; }

std::string micro_seconds(double t) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2f us", t * 1e6);
  return buf;
}

}  // namespace

Rgb damage_colour(double phi) {
  const double p = std::clamp(phi, 0.0, 1.0);
  const double u = (1.0 - p) * (inferno.size() - 1);
  const std::size_t k = std::min<std::size_t>(static_cast<std::size_t>(u), inferno.size() - 2);
  const double f = u - double(k);
  auto mix = [&](std::uint8_t a, std::uint8_t b) {
    return static_cast<std::uint8_t>(std::lround(a + f * (double(b) - double(a))));
  };
  const Rgb& a = inferno[k];
  const Rgb& b = inferno[k + 1];
  return {mix(a.r, b.r), mix(a.g, b.g), mix(a.b, b.b)};
}

Rgb flaw_outline_colour() { return {0, 150, 255}; }
Rgb page_colour() { return {255, 255, 255}; }

std::string damage_image_name(double t) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "damage-%07.3fus.png", t * 1e6);
  return buf;
}

PlateLayout damage_image_layout(const Model& m, int scale) {
  // The plate's dx cells (the lattice's box when it is not turned).
  const auto columns = static_cast<std::int32_t>(m.scene.lattice_columns());
  const auto rows = static_cast<std::int32_t>(m.scene.lattice_rows());
  const int ts = text_scale(columns * scale);
  const int pad = 4 * ts;
  PlateLayout l;
  l.scale = scale;
  l.nx = columns;
  l.ny = rows;
  l.left = 2 * pad;
  l.top = IndexedImage::text_height(ts) + 3 * pad;
  return l;
}

std::vector<std::uint8_t> plate_pixels(const Model& m, const std::vector<double>& phi, std::size_t begin,
                                       std::size_t end, int scale) {
  const Lattice& lat = m.lattice;
  const PlateLayout l = damage_image_layout(m, scale);
  const int W = l.nx * scale, H = l.ny * scale;
  std::vector<std::uint8_t> pixels(std::size_t(W) * std::size_t(H), page);
  if (begin >= end) return pixels;
  // The pixels within a dx of the points (a dx cell reaches at most dx / sqrt(2) from its point).
  const double hw = 0.5 * m.scene.plate.width, hh = 0.5 * m.scene.plate.height;
  double x0 = INFINITY, x1 = -INFINITY, y0 = INFINITY, y1 = -INFINITY;
  for (std::size_t i = begin; i < end; ++i) {
    x0 = std::min(x0, lat.x[i]), x1 = std::max(x1, lat.x[i]);
    y0 = std::min(y0, lat.y[i]), y1 = std::max(y1, lat.y[i]);
  }
  const auto column = [&](double x) { return std::clamp(int(std::floor((x + hw) / lat.dx * scale)), 0, W); };
  const auto row = [&](double y) { return std::clamp(int(std::floor((hh - y) / lat.dx * scale)), 0, H); };
  const int px0 = column(x0 - lat.dx), px1 = column(x1 + lat.dx) + 1;
  const int py0 = row(y1 + lat.dx), py1 = row(y0 - lat.dx) + 1;
  // The plate, y up: each pixel shows the point whose dx cell holds the pixel's centre,
  // blank in a hole or, on a turned lattice, beyond the jagged edge of points.
  for (int py = py0; py < std::min(py1, H); ++py) {
    for (int px = px0; px < std::min(px1, W); ++px) {
      const Vec2 p{-hw + (px + 0.5) / scale * lat.dx, hh - (py + 0.5) / scale * lat.dx};
      const auto [ix, iy] = lat.cell_of(p);
      const std::int32_t i = lat.find(ix, iy);
      if (i >= 0 && std::size_t(i) >= begin && std::size_t(i) < end)
        pixels[std::size_t(py) * std::size_t(W) + std::size_t(px)] = level_of(phi[std::size_t(i)]);
    }
  }
  return pixels;
}

IndexedImage damage_image(const Model& m, const std::vector<double>& phi, double t, int scale) {
  std::int64_t count = 0;
  for (double p : phi) count += p > damage_point_threshold;
  return damage_image(m, plate_pixels(m, phi, 0, phi.size(), scale), count, t, scale);
}

IndexedImage damage_image(const Model& m, const std::vector<std::uint8_t>& plate, std::int64_t damage_points, double t,
                          int scale) {
  const Lattice& lat = m.lattice;
  const double hw = 0.5 * m.scene.plate.width, hh = 0.5 * m.scene.plate.height;
  const PlateLayout l = damage_image_layout(m, scale);
  const int W = l.nx * scale, H = l.ny * scale;
  const int ts = text_scale(W), pad = 4 * ts, th = IndexedImage::text_height(ts);

  const std::string title = m.scene.name + "   t = " + micro_seconds(t);
  const std::string footer = std::to_string(damage_points) + " damage points (phi > 0.5)";

  const int bar_x = l.left + W + 4 * pad, bar_w = 4 * pad;
  const int label_x = bar_x + bar_w + pad;
  const int width = std::max({label_x + IndexedImage::text_width("0.5", ts) + 2 * pad,
                              l.left + IndexedImage::text_width(title, ts) + 2 * pad,
                              l.left + IndexedImage::text_width(footer, ts) + 2 * pad});
  const int height = l.top + H + 2 * pad + th + 2 * pad;
  IndexedImage img(width, height, palette(), page);

  img.text(l.left, 2 * pad, title, ink, ts);
  for (int py = 0; py < H; ++py) {
    for (int px = 0; px < W; ++px) {
      const std::uint8_t level = plate[std::size_t(py) * std::size_t(W) + std::size_t(px)];
      if (level != page) img.set(l.left + px, l.top + py, level);
    }
  }
  img.frame(l.left - 1, l.top - 1, W + 2, H + 2, edge);

  // Plate coordinates (m, origin at the centre) to pixels.
  const double px_per_m = scale / lat.dx;
  auto px = [&](double x) { return l.left + (x + hw) * px_per_m; };
  auto py = [&](double y) { return l.top + (hh - y) * px_per_m; };
  const int pen = scale == 1 ? 1 : std::max(2, scale / 2);  // visible, but thinner than a site when zoomed in
  for (const Hole& h : m.scene.holes) img.circle(px(h.center[0]), py(h.center[1]), h.radius * px_per_m, outline, pen);
  for (const Crack& c : m.scene.cracks) img.line(px(c.a[0]), py(c.a[1]), px(c.b[0]), py(c.b[1]), outline, pen);

  // Colour bar: 1 at the top.
  for (int j = 0; j < H; ++j) img.fill_rect(bar_x, l.top + j, bar_w, 1, level_of(1.0 - double(j) / (H - 1)));
  img.frame(bar_x - 1, l.top - 1, bar_w + 2, H + 2, edge);
  const struct {
    double value;
    const char* label;
  } ticks[] = {{1.0, "1"}, {0.5, "0.5"}, {0.0, "0"}};
  for (const auto& tick : ticks) {
    const int y = l.top + static_cast<int>(std::lround((1.0 - tick.value) * (H - 1)));
    img.fill_rect(bar_x + bar_w, y, pad / 2 + 1, 1, ink);
    img.text(label_x, std::clamp(y - th / 2, l.top - th / 2, l.top + H - th / 2), tick.label, ink, ts);
  }

  img.text(l.left, l.top + H + 2 * pad, footer, ink, ts);
  const char* bar_label = "damage";
  const int bar_label_x = std::max(bar_x + bar_w / 2 - IndexedImage::text_width(bar_label, ts) / 2, l.left + W + pad);
  if (bar_label_x > l.left + IndexedImage::text_width(footer, ts) + pad)  // else it would overlap
    img.text(bar_label_x, l.top + H + 2 * pad, bar_label, ink, ts);
  return img;
}

}  // namespace orthopd
