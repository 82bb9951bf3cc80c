#pragma once
// The damage map of a plate at one time: every lattice site a block of scale x scale
// pixels coloured by its damage phi (0..1, reversed "inferno": pale = intact, dark =
// broken), holes left blank and outlined, pre-existing cracks drawn as lines, a colour
// bar, the scene name and the time in the title, the damage-point count below.

#include <cstdint>
#include <string>
#include <vector>

#include "orthopd/model/model.hpp"
#include "orthopd/output/raster.hpp"

namespace orthopd {

// phi per stored point (compute_damage), t in seconds, scale in pixels per lattice spacing.
IndexedImage damage_image(const Model& model, const std::vector<double>& phi, double t, int scale);

// The plate's pixels alone, nx * scale by ny * scale (damage_image_layout), row by row from
// the top: each pixel the colour index of the point whose dx cell holds the pixel's centre,
// for the points [begin, end) (an MPI rank's own), 0 elsewhere. A pixel shows one point,
// so the ranks' pixels combine by taking the largest (Communicator::max_to_root), and a rank
// looks only at the pixels around its own points.
std::vector<std::uint8_t> plate_pixels(const Model& model, const std::vector<double>& phi, std::size_t begin,
                                       std::size_t end, int scale);
// The image from the plate's pixels and its damage points (phi > 0.5).
IndexedImage damage_image(const Model& model, const std::vector<std::uint8_t>& plate, std::int64_t damage_points,
                          double t, int scale);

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
