// One map as a picture to look at (docs/maps-json.md, "Map images"): each
// lens cell a block through a colour map over a fixed range, grey where
// there is no value, the pupil outline, millimetre ticks on both axes, a
// 1 mm scale bar, a colour bar and a title. Drawn with OpenImageIO; used by
// map_images.cpp (a session's or the truth's maps, their SDs, the overview)
// and by the comparison pictures of `catra score --images`.
//
// Internal to engine/maps (it exposes OpenImageIO types, which the folder
// keeps inside): include it from engine/maps/*.cpp only.
#pragma once

#include <string>
#include <vector>

#include <OpenImageIO/imagebuf.h>

#include "engine/base/error.h"
#include "engine/core/map_set.h"

namespace catra {

// The cells' bounding box on the lattice, and which cell sits where.
struct Lattice {
  int i_min = 0;
  int i_max = 0;
  int j_min = 0;
  int j_max = 0;
  std::vector<int> cell_at;  // row-major image order; -1 where no cell

  int width() const { return i_max - i_min + 1; }
  int height() const { return j_max - j_min + 1; }
  int column_of(int i) const { return i - i_min; }
  int row_of(int j) const { return j_max - j; }  // row 0 at +y
};

// The lattice of these cells; an Error when a cell appears twice.
Result<Lattice> lattice_of(const std::vector<CellMaps>& cells);
// The bounding lattice of several cell lists (cell_at left empty).
Lattice bounding_lattice(const std::vector<const std::vector<CellMaps>*>& cell_lists);

struct MapPictureStyle {
  std::string title;             // ASCII only (OIIO 2.4's text rendering)
  float lo = 0.0f;               // the colour range, fixed so that pictures compare
  float hi = 1.0f;
  std::string colormap = "viridis";  // an OIIO color_map name ("blue-red" for differences)
  double pitch_mm = 0.0;
  double pupil_radius_mm = 0.0;  // 0: no outline
};

// `values`: one float channel, one pixel per lattice cell (row 0 at +y),
// NaN where there is no value. Returns the RGB float picture.
Result<OIIO::ImageBuf> draw_map_picture(const OIIO::ImageBuf& values, const Lattice& lat, const MapPictureStyle& style);

// The note under a map: its axes and the lattice pitch to three significant
// digits ("pitch 0.138 mm", not the 0.138062 that %g gives the quick-start
// phone's pitch: more digits than a reader of the picture can use).
std::string axes_note(double pitch_mm);

// The tick positions of a millimetre axis from `from_mm` to `to_mm`: every
// 0.5 mm over a span under 3 mm, 1 mm up to 10 mm, 2 mm beyond.
std::vector<double> millimetre_ticks(double from_mm, double to_mm);

// Pictures side by side in rows of `columns`, on white, top-aligned.
Result<OIIO::ImageBuf> tile_pictures(const std::vector<OIIO::ImageBuf>& pictures, int columns);

// Writes an 8-bit PNG whole or not at all.
Status write_picture_png(const std::string& path, const OIIO::ImageBuf& picture);

}  // namespace catra
