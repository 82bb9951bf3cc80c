#pragma once
// A tiny built-in bitmap font for the titles and labels of the damage images, so they
// need no font files: printable ASCII, 5 pixels wide, 7 above the baseline and 2 below
// (the descenders of g, j, p, q, y and , ;).

#include <cstdint>

namespace orthopd {

constexpr int glyph_width = 5, glyph_height = 9;
constexpr int glyph_advance = glyph_width + 1;  // one column of space between characters

// Row `row` (0 = top) of the glyph of c as 5 bits, bit 4 = leftmost column; characters
// outside printable ASCII are drawn as '?'.
std::uint8_t glyph_row(char c, int row);

}  // namespace orthopd
