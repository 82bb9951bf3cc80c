// Damage images: the built-in font, the colour map, the raster primitives and the image
// of a plate read back from its PNG pixel by pixel.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <set>

#include "orthopd/output/bitmap_font.hpp"
#include "orthopd/output/damage_image.hpp"
#include "orthopd/output/png_file.hpp"
#include "orthopd/support/errors.hpp"
#include "../common/test_scenes.hpp"

using namespace orthopd;
namespace fs = std::filesystem;

namespace {

int ink(char c) {
  int n = 0;
  for (int r = 0; r < glyph_height; ++r) n += __builtin_popcount(glyph_row(c, r));
  return n;
}

double luminance(const Rgb& c) { return 0.2126 * c.r + 0.7152 * c.g + 0.0722 * c.b; }

}  // namespace

TEST(BitmapFont, EveryPrintableCharacterHasItsOwnGlyph) {
  std::set<std::uint64_t> seen;  // a glyph's rows packed, 5 bits each
  for (char c = 33; c < 127; ++c) {
    EXPECT_GT(ink(c), 0) << c;
    std::uint64_t rows = 0;
    for (int r = 0; r < glyph_height; ++r) rows = (rows << glyph_width) | glyph_row(c, r);
    EXPECT_TRUE(seen.insert(rows).second) << "glyph of '" << c << "' repeats another";
  }
  EXPECT_EQ(ink(' '), 0);
  // Descenders only below the baseline of g j p q y , ;
  for (char c : std::string("gjpqy,;")) EXPECT_NE(glyph_row(c, 7) | glyph_row(c, 8), 0) << c;
  for (char c : std::string("A0a.")) EXPECT_EQ(glyph_row(c, 7) | glyph_row(c, 8), 0) << c;
  // Outside printable ASCII: the question mark.
  EXPECT_EQ(glyph_row('\x01', 3), glyph_row('?', 3));
  EXPECT_EQ(glyph_row(static_cast<char>(0xb5), 0), glyph_row('?', 0));
  for (int r = 0; r < glyph_height; ++r) EXPECT_LT(glyph_row('W', r), 1u << glyph_width);
}

TEST(Raster, TextLinesAndCirclesLandWhereAsked) {
  IndexedImage img(40, 20, {{255, 255, 255}, {0, 0, 0}});
  img.text(1, 1, "H", 1, 2);
  EXPECT_EQ(img.at(1, 1), 1);  // top-left of H: ink, 2x2
  EXPECT_EQ(img.at(2, 2), 1);
  EXPECT_EQ(img.at(3, 1), 0);  // second column of H is blank
  EXPECT_EQ(IndexedImage::text_width("H", 2), 10);
  EXPECT_EQ(IndexedImage::text_width("HH", 1), 11);
  img.line(0.5, 19.5, 39.5, 19.5, 1);
  for (int x = 0; x < 40; ++x) EXPECT_EQ(img.at(x, 19), 1) << x;
  img.fill_rect(-5, -5, 3, 3, 1);  // clipped, no crash
  IndexedImage c(21, 21, {{255, 255, 255}, {0, 0, 0}});
  c.circle(10.5, 10.5, 8, 1);
  EXPECT_EQ(c.at(18, 10), 1);
  EXPECT_EQ(c.at(10, 2), 1);
  EXPECT_EQ(c.at(10, 10), 0);
  EXPECT_THROW(IndexedImage(0, 5, {{0, 0, 0}}), std::invalid_argument);
}

TEST(DamageColour, GoesFromPaleToDark) {
  double last = 1e9;
  for (int k = 0; k <= 100; ++k) {
    const double l = luminance(damage_colour(k / 100.0));
    EXPECT_LT(l, last) << k;
    last = l;
  }
  EXPECT_GT(luminance(damage_colour(0)), 240);
  EXPECT_LT(luminance(damage_colour(1)), 5);
  EXPECT_EQ(damage_colour(-1), damage_colour(0));
  EXPECT_EQ(damage_colour(2), damage_colour(1));
}

TEST(DamageImage, NamesSortByTime) {
  EXPECT_EQ(damage_image_name(11.3e-6), "damage-011.300us.png");
  EXPECT_EQ(damage_image_name(0.0), "damage-000.000us.png");
  EXPECT_LT(damage_image_name(9.5e-6), damage_image_name(10.6e-6));
}

TEST(DamageImage, EverySiteShowsItsDamageAndTheFlawsAreOutlined) {
  Scene s = scenes::elastic_plate(20e-3, 10e-3, 0.5e-3);  // 40 x 20 sites
  s.name = "image-test";
  s.holes.push_back({{-5e-3, 0.0}, 2e-3});
  s.cracks.push_back({{4e-3, 0.0}, {8e-3, 0.0}});
  const Model m = build_model(s);
  // A known field: phi grows with x, from 0 at the left edge to 1 at the right.
  std::vector<double> phi(m.lattice.size());
  for (std::size_t i = 0; i < phi.size(); ++i) phi[i] = double(m.lattice.ix[i]) / (m.lattice.nx - 1);
  const int scale = 6;
  const IndexedImage img = damage_image(m, phi, 11.3e-6, scale);
  const fs::path path = fs::temp_directory_path() / ("orthopd-image-" + std::to_string(::getpid()) + ".png");
  write_png(path.string(), img);
  EXPECT_FALSE(fs::exists(path.string() + ".part"));
  const RgbImage png = read_png(path.string());
  fs::remove(path);
  ASSERT_EQ(png.width, img.width());
  ASSERT_EQ(png.height, img.height());

  const PlateLayout l = damage_image_layout(m, scale);
  auto site_centre = [&](int ix, int iy) {
    return png.at(l.left + ix * scale + scale / 2, l.top + (l.ny - 1 - iy) * scale + scale / 2);
  };
  std::size_t checked = 0;
  for (std::size_t i = 0; i < phi.size(); ++i) {
    const int ix = m.lattice.ix[i], iy = m.lattice.iy[i];
    const double x = m.lattice.x[i], y = m.lattice.y[i];
    const bool near_flaw = std::hypot(x + 5e-3, y) < 2.6e-3 || (std::abs(y) < 0.6e-3 && x > 3.4e-3 && x < 8.6e-3);
    if (near_flaw) continue;  // outlines are drawn over these
    const Rgb want = damage_colour(phi[i]);
    const Rgb got = site_centre(ix, iy);
    // The palette holds 252 levels: within one level of the exact colour.
    EXPECT_LE(
        std::abs(int(got.r) - int(want.r)) + std::abs(int(got.g) - int(want.g)) + std::abs(int(got.b) - int(want.b)),
        12)
        << "site " << ix << "," << iy;
    ++checked;
  }
  EXPECT_GT(checked, 600u);
  // The hole: blank inside, outlined on its circle.
  const double px_per_m = scale / m.lattice.dx;
  const int hx = static_cast<int>(l.left + (-5e-3 + 10e-3) * px_per_m), hy = static_cast<int>(l.top + 5e-3 * px_per_m);
  EXPECT_EQ(png.at(hx, hy), page_colour());
  EXPECT_EQ(png.at(hx + static_cast<int>(2e-3 * px_per_m), hy), flaw_outline_colour());
  // The crack: a line from x = 4 mm to 8 mm on y = 0.
  for (double x = 4.2e-3; x < 7.9e-3; x += 0.5e-3)
    EXPECT_EQ(png.at(static_cast<int>(l.left + (x + 10e-3) * px_per_m), hy), flaw_outline_colour()) << x;
  // Title and footer: black text above and below the plate.
  auto dark_pixels = [&](int y0, int y1) {
    int n = 0;
    for (int y = y0; y < y1; ++y)
      for (int x = 0; x < png.width; ++x) n += png.at(x, y) == Rgb{0, 0, 0};
    return n;
  };
  EXPECT_GT(dark_pixels(0, l.top - 1), 100);
  EXPECT_GT(dark_pixels(l.top + l.ny * scale + 2, png.height), 100);
  // The colour bar right of the plate: dark at the top, pale at the bottom.
  const int bar_x = l.left + l.nx * scale + 4 * 4 + 8;
  EXPECT_LT(luminance(png.at(bar_x, l.top + 1)), 20);
  EXPECT_GT(luminance(png.at(bar_x, l.top + l.ny * scale - 2)), 230);
}

TEST(DamageImage, UnwritablePathIsAnIoError) {
  const Model m = build_model(scenes::elastic_plate(10e-3, 10e-3, 0.5e-3));
  const std::vector<double> phi(m.lattice.size(), 0.0);
  EXPECT_THROW(write_png("/nonexistent-folder/x.png", damage_image(m, phi, 0.0, 2)), IoError);
}
