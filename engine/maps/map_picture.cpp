#include "engine/maps/map_picture.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

#include <OpenImageIO/imagebufalgo.h>

#include "engine/core/atomic_file.h"

namespace catra {

namespace {

// Debian's fonts-dejavu-core. A full path, because OIIO's own font search
// would otherwise pick whatever font a machine happens to have, or none.
constexpr const char* kFontPath = "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf";

// The map area is sized by its longer side, so that a tall lattice does not
// give a picture thousands of pixels high.
constexpr double kMapAreaTarget_px = 450.0;
constexpr int kMinBlock_px = 2;

constexpr int kMargin_px = 16;
constexpr int kTitleBand_px = 30;
constexpr int kNoteBand_px = 30;
constexpr int kBarGap_px = 20;
constexpr int kBarWidth_px = 18;
constexpr int kMinBarHeight_px = 160;
constexpr int kTickLength_px = 5;
constexpr int kLabelWidth_px = 40;  // used when the font cannot measure labels
constexpr int kAxisBand_px = 22;    // the x axis' tick labels under the map
constexpr int kScaleBarThick_px = 3;
constexpr int kTileGap_px = 8;

constexpr int kTitleFont_px = 16;
constexpr int kNoteFont_px = 14;
constexpr int kLabelFont_px = 13;

const float kWhite[3] = {1.0f, 1.0f, 1.0f};
const float kNoCellGrey[3] = {0.25f, 0.25f, 0.25f};
const float kInk[3] = {0.1f, 0.1f, 0.1f};
// White reads against every viridis colour except the brightest yellow, which
// only a fully dark (or clear, for p_opaque) region reaches.
const float kPupilColour[3] = {1.0f, 1.0f, 1.0f};

// `v` to `significant_digits` significant digits, trailing zeros dropped
// (printf's %g: its precision counts significant digits).
std::string format_number(double v, int significant_digits = 6) {
  char s[32];
  std::snprintf(s, sizeof s, "%.*g", significant_digits, v);
  return s;
}

std::string oiio_error(const OIIO::ImageBuf& buf) {
  std::string why = buf.geterror();
  if (why.empty()) why = OIIO::geterror();
  return why.empty() ? "unknown OpenImageIO error" : why;
}

// Text is a help to the reader, not the content: without a usable font the
// picture is still worth having, so a failure here stops further text and is
// otherwise ignored.
class TextPen {
 public:
  explicit TextPen(OIIO::ImageBuf& canvas) : canvas_(canvas) {}

  void draw(int x, int y, const std::string& text, int font_px, OIIO::ImageBufAlgo::TextAlignX align_x,
            OIIO::ImageBufAlgo::TextAlignY align_y) {
    if (!ok_) return;
    if (!OIIO::ImageBufAlgo::render_text(canvas_, x, y, text, font_px, kFontPath, kInk, align_x, align_y)) {
      ok_ = false;
      (void)canvas_.geterror();  // cleared, so it does not surface as another error
      (void)OIIO::geterror();
    }
  }

 private:
  OIIO::ImageBuf& canvas_;
  bool ok_ = true;
};

// Width of `text` in pixels, or `fallback_px` when the font cannot be used.
int text_width_px(const std::string& text, int font_px, int fallback_px) {
  const OIIO::ROI size = OIIO::ImageBufAlgo::text_size(text, font_px, kFontPath);
  if (!size.defined()) {
    (void)OIIO::geterror();
    return fallback_px;
  }
  return size.width();
}

// Millimetre ticks: a step giving 3 to about 10 labels over the longer side.
double tick_step_mm(double span_mm) {
  if (span_mm < 3.0) return 0.5;
  if (span_mm <= 10.0) return 1.0;
  return 2.0;
}

}  // namespace

std::string axes_note(double pitch_mm) {
  return "lens x, y (mm), +y up; pitch " + format_number(pitch_mm, 3) + " mm";
}

Result<Lattice> lattice_of(const std::vector<CellMaps>& cells) {
  Lattice lat;
  lat.i_min = lat.i_max = cells.front().cell.i;
  lat.j_min = lat.j_max = cells.front().cell.j;
  for (const CellMaps& c : cells) {
    lat.i_min = std::min(lat.i_min, c.cell.i);
    lat.i_max = std::max(lat.i_max, c.cell.i);
    lat.j_min = std::min(lat.j_min, c.cell.j);
    lat.j_max = std::max(lat.j_max, c.cell.j);
  }
  lat.cell_at.assign(static_cast<std::size_t>(lat.width()) * static_cast<std::size_t>(lat.height()), -1);
  for (std::size_t k = 0; k < cells.size(); ++k) {
    const Cell& cell = cells[k].cell;
    int& slot = lat.cell_at[static_cast<std::size_t>(lat.row_of(cell.j) * lat.width() + lat.column_of(cell.i))];
    if (slot >= 0) {
      return Error{"map set: cell (" + std::to_string(cell.i) + ", " + std::to_string(cell.j) +
                   ") appears more than once"};
    }
    slot = static_cast<int>(k);
  }
  return lat;
}

std::vector<double> millimetre_ticks(double from_mm, double to_mm) {
  const double step_mm = tick_step_mm(to_mm - from_mm);
  std::vector<double> ticks;
  // Integer multiples of the step, so that 0 is exactly 0 and no sum drifts.
  for (long k = static_cast<long>(std::ceil(from_mm / step_mm - 1e-9)); k * step_mm <= to_mm + 1e-9; ++k)
    ticks.push_back(static_cast<double>(k) * step_mm);
  return ticks;
}

Lattice bounding_lattice(const std::vector<const std::vector<CellMaps>*>& cell_lists) {
  Lattice lat;
  bool first = true;
  for (const std::vector<CellMaps>* cells : cell_lists) {
    for (const CellMaps& c : *cells) {
      if (first) {
        lat.i_min = lat.i_max = c.cell.i;
        lat.j_min = lat.j_max = c.cell.j;
        first = false;
      }
      lat.i_min = std::min(lat.i_min, c.cell.i);
      lat.i_max = std::max(lat.i_max, c.cell.i);
      lat.j_min = std::min(lat.j_min, c.cell.j);
      lat.j_max = std::max(lat.j_max, c.cell.j);
    }
  }
  return lat;
}

Result<OIIO::ImageBuf> draw_map_picture(const OIIO::ImageBuf& values, const Lattice& lat, const MapPictureStyle& style) {
  namespace iba = OIIO::ImageBufAlgo;
  const auto fail = [&](const OIIO::ImageBuf& buf) { return Error{style.title + ": cannot be drawn: " + oiio_error(buf)}; };

  // Colours per cell: the fixed range onto 0..1, clamped, through the colour
  // map. Holes become 0 here only to keep NaN out of the colour map; they are
  // painted grey below.
  const float scale = 1.0f / (style.hi - style.lo);
  OIIO::ImageBuf unit = iba::mad(values, scale, -style.lo * scale);
  if (unit.has_error()) return fail(unit);
  if (!iba::fixNonFinite(unit, unit, iba::NONFINITE_BLACK)) return fail(unit);
  OIIO::ImageBuf clamped = iba::clamp(unit, 0.0f, 1.0f);
  if (clamped.has_error()) return fail(clamped);
  OIIO::ImageBuf colours = iba::color_map(clamped, 0, style.colormap);
  if (colours.has_error()) return fail(colours);

  const int longer_side = std::max(lat.width(), lat.height());
  const int block_px = std::max(kMinBlock_px, static_cast<int>(std::lround(kMapAreaTarget_px / longer_side)));
  const int map_w_px = lat.width() * block_px;
  const int map_h_px = lat.height() * block_px;
  OIIO::ImageBuf blocks = iba::resample(colours, /*interpolate=*/false, OIIO::ROI(0, map_w_px, 0, map_h_px, 0, 1, 0, 3));
  if (blocks.has_error()) return fail(blocks);

  // The lens coordinates of the map area's edges: cell (i, j) is centred on
  // (i, j) x pitch (eye-model.md), so the area reaches half a cell beyond.
  const double pitch_mm = style.pitch_mm > 0.0 ? style.pitch_mm : 1.0;
  const double px_per_mm = block_px / pitch_mm;
  const double x_left_mm = (lat.i_min - 0.5) * pitch_mm;
  const double x_right_mm = (lat.i_max + 0.5) * pitch_mm;
  const double y_top_mm = (lat.j_max + 0.5) * pitch_mm;
  const double y_bottom_mm = (lat.j_min - 0.5) * pitch_mm;
  // One step for both axes, from the longer side, so the squares stay square.
  const double span_mm = std::max(x_right_mm - x_left_mm, y_top_mm - y_bottom_mm);
  const double mid_x_mm = 0.5 * (x_left_mm + x_right_mm), mid_y_mm = 0.5 * (y_top_mm + y_bottom_mm);
  std::vector<double> x_ticks_mm, y_ticks_mm;
  for (double t : millimetre_ticks(mid_x_mm - 0.5 * span_mm, mid_x_mm + 0.5 * span_mm))
    if (t >= x_left_mm - 1e-9 && t <= x_right_mm + 1e-9) x_ticks_mm.push_back(t);
  for (double t : millimetre_ticks(mid_y_mm - 0.5 * span_mm, mid_y_mm + 0.5 * span_mm))
    if (t >= y_bottom_mm - 1e-9 && t <= y_top_mm + 1e-9) y_ticks_mm.push_back(t);
  const auto tick_label = [](double v_mm) { return format_number(std::abs(v_mm) < 1e-9 ? 0.0 : v_mm); };

  // ASCII only: OIIO 2.4's render_text decodes UTF-8 wrongly and draws boxes
  // for anything else (OpenImageIO issue 3933, fixed in 2.5).
  const std::string note = axes_note(style.pitch_mm);
  const std::string labels[3] = {format_number(style.hi), format_number(0.5 * (style.lo + style.hi)),
                                 format_number(style.lo)};
  int label_w_px = 0;
  for (const std::string& l : labels) label_w_px = std::max(label_w_px, text_width_px(l, kLabelFont_px, kLabelWidth_px));
  int y_label_w_px = 0;
  for (double t : y_ticks_mm) y_label_w_px = std::max(y_label_w_px, text_width_px(tick_label(t), kLabelFont_px, kLabelWidth_px));

  const int map_x0 = kMargin_px + y_label_w_px + kTickLength_px + 4;
  const int map_y0 = kMargin_px + kTitleBand_px;
  const int bar_x0 = map_x0 + map_w_px + kBarGap_px;
  const int bar_h_px = std::max(map_h_px, kMinBarHeight_px);
  const int label_x0 = bar_x0 + kBarWidth_px + kTickLength_px + 4;
  const int note_y0 = map_y0 + std::max(map_h_px + kTickLength_px + kAxisBand_px, bar_h_px) + 6;
  const int scale_bar_px = static_cast<int>(std::lround(px_per_mm));
  const int canvas_w_px = std::max({label_x0 + label_w_px + kMargin_px,
                                    2 * kMargin_px + text_width_px(style.title, kTitleFont_px, 0),
                                    map_x0 + text_width_px(note, kNoteFont_px, 0) + 24 + scale_bar_px + 50 + kMargin_px});
  const int canvas_h_px = note_y0 + kNoteBand_px + kMargin_px;

  OIIO::ImageBuf canvas(OIIO::ImageSpec(canvas_w_px, canvas_h_px, 3, OIIO::TypeFloat));
  if (!iba::fill(canvas, kWhite)) return fail(canvas);
  if (!iba::paste(canvas, map_x0, map_y0, 0, 0, blocks)) return fail(canvas);
  for (int row = 0; row < lat.height(); ++row) {
    for (int column = 0; column < lat.width(); ++column) {
      const float v = values.getchannel(column, row, 0, 0);
      if (!std::isnan(v)) continue;
      const int x = map_x0 + column * block_px;
      const int y = map_y0 + row * block_px;
      if (!iba::render_box(canvas, x, y, x + block_px - 1, y + block_px - 1, kNoCellGrey, /*fill=*/true)) {
        return fail(canvas);
      }
    }
  }

  // The pupil outline: a polygon fine enough to look round, clipped to the map
  // area. The origin is cell (0, 0)'s centre, which may lie outside the area.
  const double r_mm = style.pupil_radius_mm;
  if (r_mm > 0.0 && style.pitch_mm > 0.0) {
    const double cx = map_x0 + (lat.column_of(0) + 0.5) * block_px;
    const double cy = map_y0 + (lat.row_of(0) + 0.5) * block_px;
    const double r_px = r_mm * px_per_mm;
    const int n_segments = std::max(64, static_cast<int>(2.0 * std::numbers::pi * r_px / 3.0));
    const OIIO::ROI clip(map_x0, map_x0 + map_w_px, map_y0, map_y0 + map_h_px);
    int x_prev = static_cast<int>(std::lround(cx + r_px));
    int y_prev = static_cast<int>(std::lround(cy));
    for (int k = 1; k <= n_segments; ++k) {
      const double a = 2.0 * std::numbers::pi * k / n_segments;
      const int x = static_cast<int>(std::lround(cx + r_px * std::cos(a)));
      const int y = static_cast<int>(std::lround(cy - r_px * std::sin(a)));
      if (!iba::render_line(canvas, x_prev, y_prev, x, y, kPupilColour, /*skip_first_point=*/k > 1, clip)) {
        return fail(canvas);
      }
      x_prev = x;
      y_prev = y;
    }
  }

  // The axes: a frame round the map, millimetre ticks below and to the left.
  if (!iba::render_box(canvas, map_x0 - 1, map_y0 - 1, map_x0 + map_w_px, map_y0 + map_h_px, kInk)) return fail(canvas);
  TextPen pen(canvas);
  using iba::TextAlignX;
  using iba::TextAlignY;
  for (double t : x_ticks_mm) {
    const int x = map_x0 + static_cast<int>(std::lround((t - x_left_mm) * px_per_mm));
    const int y = map_y0 + map_h_px;
    if (!iba::render_line(canvas, x, y, x, y + kTickLength_px, kInk)) return fail(canvas);
    pen.draw(x, y + kTickLength_px + 2, tick_label(t), kLabelFont_px, TextAlignX::Center, TextAlignY::Top);
  }
  for (double t : y_ticks_mm) {
    const int y = map_y0 + static_cast<int>(std::lround((y_top_mm - t) * px_per_mm));
    if (!iba::render_line(canvas, map_x0 - 1 - kTickLength_px, y, map_x0 - 1, y, kInk)) return fail(canvas);
    pen.draw(map_x0 - kTickLength_px - 4, y, tick_label(t), kLabelFont_px, TextAlignX::Right, TextAlignY::Center);
  }

  // The colour bar: the range's top at the top, through the same colour map.
  OIIO::ImageBuf ramp = iba::fill(1.0f, 0.0f, OIIO::ROI(0, kBarWidth_px, 0, bar_h_px, 0, 1, 0, 1));
  if (ramp.has_error()) return fail(ramp);
  OIIO::ImageBuf bar = iba::color_map(ramp, 0, style.colormap);
  if (bar.has_error()) return fail(bar);
  if (!iba::paste(canvas, bar_x0, map_y0, 0, 0, bar)) return fail(canvas);
  if (!iba::render_box(canvas, bar_x0 - 1, map_y0 - 1, bar_x0 + kBarWidth_px, map_y0 + bar_h_px, kInk)) {
    return fail(canvas);
  }
  const int tick_y[3] = {map_y0, map_y0 + (bar_h_px - 1) / 2, map_y0 + bar_h_px - 1};
  const int tick_x0 = bar_x0 + kBarWidth_px + 1;
  for (int y : tick_y) {
    if (!iba::render_line(canvas, tick_x0, y, tick_x0 + kTickLength_px - 1, y, kInk)) return fail(canvas);
  }

  // The 1 mm scale bar, right of the note.
  const int note_w_px = text_width_px(note, kNoteFont_px, 0);
  const int sb_x0 = map_x0 + note_w_px + 24;
  const int sb_y = note_y0 + kNoteFont_px / 2;
  if (!iba::render_box(canvas, sb_x0, sb_y - kScaleBarThick_px / 2, sb_x0 + scale_bar_px - 1,
                       sb_y + kScaleBarThick_px / 2, kInk, /*fill=*/true)) {
    return fail(canvas);
  }

  pen.draw(kMargin_px, kMargin_px, style.title, kTitleFont_px, TextAlignX::Left, TextAlignY::Top);
  for (int k = 0; k < 3; ++k) pen.draw(label_x0, tick_y[k], labels[k], kLabelFont_px, TextAlignX::Left, TextAlignY::Center);
  pen.draw(map_x0, note_y0, note, kNoteFont_px, TextAlignX::Left, TextAlignY::Top);
  pen.draw(sb_x0 + scale_bar_px + 6, sb_y, "1 mm", kNoteFont_px, TextAlignX::Left, TextAlignY::Center);
  return canvas;
}

Result<OIIO::ImageBuf> tile_pictures(const std::vector<OIIO::ImageBuf>& pictures, int columns) {
  namespace iba = OIIO::ImageBufAlgo;
  if (pictures.empty() || columns < 1) return Error{"tile_pictures: nothing to tile"};
  const int n = static_cast<int>(pictures.size());
  const int rows = (n + columns - 1) / columns;
  std::vector<int> col_w(static_cast<std::size_t>(std::min(columns, n)), 0), row_h(static_cast<std::size_t>(rows), 0);
  for (int k = 0; k < n; ++k) {
    const OIIO::ImageSpec& s = pictures[static_cast<std::size_t>(k)].spec();
    col_w[static_cast<std::size_t>(k % columns)] = std::max(col_w[static_cast<std::size_t>(k % columns)], s.width);
    row_h[static_cast<std::size_t>(k / columns)] = std::max(row_h[static_cast<std::size_t>(k / columns)], s.height);
  }
  int w_px = kTileGap_px, h_px = kTileGap_px;
  for (int w : col_w) w_px += w + kTileGap_px;
  for (int h : row_h) h_px += h + kTileGap_px;
  OIIO::ImageBuf canvas(OIIO::ImageSpec(w_px, h_px, 3, OIIO::TypeFloat));
  if (!iba::fill(canvas, kWhite)) return Error{"tile_pictures: " + oiio_error(canvas)};
  int y_px = kTileGap_px;
  for (int r = 0; r < rows; ++r) {
    int x_px = kTileGap_px;
    for (int c = 0; c < columns && r * columns + c < n; ++c) {
      if (!iba::paste(canvas, x_px, y_px, 0, 0, pictures[static_cast<std::size_t>(r * columns + c)])) {
        return Error{"tile_pictures: " + oiio_error(canvas)};
      }
      x_px += col_w[static_cast<std::size_t>(c)] + kTileGap_px;
    }
    y_px += row_h[static_cast<std::size_t>(r)] + kTileGap_px;
  }
  return canvas;
}

Status write_picture_png(const std::string& path, const OIIO::ImageBuf& picture) {
  return write_path_atomically(path, [&](const std::string& tmp) -> Status {
    if (!picture.write(tmp, OIIO::TypeUInt8)) return Error{path + ": cannot be written: " + oiio_error(picture)};
    return {};
  });
}

}  // namespace catra
