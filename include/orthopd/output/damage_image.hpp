#pragma once
// The damage map of a plate at one time: every lattice site a block of scale x scale
// pixels coloured by its damage phi (0..1, reversed "inferno": pale = intact, dark =
// broken), holes left blank and outlined, pre-existing cracks drawn as lines, a colour
// bar, the scene name and the time in the title, the damage-point count below.

#include <string>
#include <vector>

#include "orthopd/model/model.hpp"
#include "orthopd/output/raster.hpp"

namespace orthopd {

// phi per stored point (compute_damage), t in seconds, scale in pixels per lattice spacing.
IndexedImage damage_image(const Model& model, const std::vector<double>& phi, double t, int scale);

// The colour of damage phi in the map and its colour bar.
Rgb damage_colour(double phi);

// The colour of holes and cracks outlines, and of the page around the plate.
Rgb flaw_outline_colour();
Rgb page_colour();

// "damage-011.300us.png": the file of the image at time t; names sort by time.
std::string damage_image_name(double t);

// Where the plate is in the image: its dx cell (ix, iy) from the lower left corner (the
// lattice site (ix, iy) when the lattice is not turned) covers the pixels
// [left + ix * scale, left + (ix + 1) * scale) x [top + (ny - 1 - iy) * scale, ...).
struct PlateLayout {
  int left = 0, top = 0, scale = 1, nx = 0, ny = 0;
};
PlateLayout damage_image_layout(const Model& model, int scale);

}  // namespace orthopd
