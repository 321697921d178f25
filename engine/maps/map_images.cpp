#include "engine/maps/map_images.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <optional>

#include <OpenImageIO/imagebuf.h>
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

constexpr int kTitleFont_px = 16;
constexpr int kNoteFont_px = 14;
constexpr int kLabelFont_px = 13;

const float kWhite[3] = {1.0f, 1.0f, 1.0f};
const float kNoCellGrey[3] = {0.25f, 0.25f, 0.25f};
const float kInk[3] = {0.1f, 0.1f, 0.1f};
// White reads against every viridis colour except the brightest yellow, which
// only a fully dark (or clear, for p_opaque) region reaches.
const float kPupilColour[3] = {1.0f, 1.0f, 1.0f};

using Getter = std::optional<double> (*)(const CellMaps&);

struct MapKind {
  const char* name;
  const char* title;  // what the colour means, for the PNG's title
  bool png;           // attenuation_sd is data for tools, not a picture to look at
  float lo;           // fixed colour range, so that pictures of different runs compare
  float hi;
  Getter value;
};

const MapKind kMapKinds[] = {
    {"p_opaque", "p_opaque (0 clear .. 1 opaque)", true, 0.0f, 1.0f,
     [](const CellMaps& c) -> std::optional<double> { return c.p_opaque; }},
    {"attenuation", "attenuation (0 clear .. 1 dark)", true, 0.0f, 1.0f,
     [](const CellMaps& c) -> std::optional<double> {
       return c.attenuation ? std::optional<double>(c.attenuation->mean) : std::nullopt;
     }},
    {"attenuation_sd", "", false, 0.0f, 1.0f,
     [](const CellMaps& c) -> std::optional<double> {
       return c.attenuation ? std::optional<double>(c.attenuation->sd) : std::nullopt;
     }},
    {"psf_beta", "psf_beta (0 .. 1 scattered fraction)", true, 0.0f, 1.0f,
     [](const CellMaps& c) -> std::optional<double> {
       return c.psf_beta ? std::optional<double>(c.psf_beta->mean) : std::nullopt;
     }},
    {"psf_sigma_deg", "psf_sigma_deg (scatter width, deg)", true, 0.0f, 3.0f,
     [](const CellMaps& c) -> std::optional<double> {
       return c.psf_sigma_deg ? std::optional<double>(c.psf_sigma_deg->mean) : std::nullopt;
     }},
    {"contrast_threshold", "contrast_threshold (0 .. 1 contrast)", true, 0.0f, 1.0f,
     [](const CellMaps& c) -> std::optional<double> {
       return c.contrast_threshold ? std::optional<double>(c.contrast_threshold->mean)
                                   : std::nullopt;
     }},
};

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

std::string format_number(double v) {
  char s[32];
  std::snprintf(s, sizeof s, "%g", v);
  return s;
}

std::string oiio_error(const OIIO::ImageBuf& buf) {
  std::string why = buf.geterror();
  if (why.empty()) why = OIIO::geterror();
  return why.empty() ? "unknown OpenImageIO error" : why;
}

// One pixel per cell, NaN where there is no cell or the cell lacks the value;
// std::nullopt when no cell has the value, so that no file is written.
std::optional<OIIO::ImageBuf> cell_image(const Lattice& lat, const std::vector<CellMaps>& cells,
                                         Getter value) {
  std::vector<float> pixels(lat.cell_at.size(), std::numeric_limits<float>::quiet_NaN());
  bool any = false;
  for (std::size_t p = 0; p < pixels.size(); ++p) {
    if (lat.cell_at[p] < 0) continue;
    const std::optional<double> v = value(cells[static_cast<std::size_t>(lat.cell_at[p])]);
    if (!v) continue;
    pixels[p] = static_cast<float>(*v);
    any = true;
  }
  if (!any) return std::nullopt;
  OIIO::ImageSpec spec(lat.width(), lat.height(), 1, OIIO::TypeFloat);
  spec.channelnames = {"Y"};
  OIIO::ImageBuf image(spec);
  CATRA_CHECK(image.set_pixels(OIIO::ROI::All(), OIIO::TypeFloat, pixels.data()), oiio_error(image));
  return image;
}

Status write_exr(const std::string& path, const OIIO::ImageBuf& values, const Lattice& lat,
                 const MapSet& maps, const MapKind& kind) {
  return write_path_atomically(path, [&](const std::string& tmp) -> Status {
    OIIO::ImageBuf out = values.copy(OIIO::TypeFloat);
    // Enough to put a pixel back on the lens without maps.json.
    OIIO::ImageSpec& spec = out.specmod();
    spec.attribute("catra:map", kind.name);
    spec.attribute("catra:i_min", lat.i_min);
    spec.attribute("catra:j_max", lat.j_max);
    spec.attribute("catra:pitch_mm", static_cast<float>(maps.pitch_mm));
    spec.attribute("catra:eye", maps.eye);
    spec.attribute("catra:prototype", maps.prototype);
    spec.attribute("catra:strategy", maps.strategy);
    if (!out.write(tmp, OIIO::TypeFloat)) return Error{path + ": cannot be written: " + oiio_error(out)};
    return {};
  });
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

Status write_png(const std::string& path, const OIIO::ImageBuf& values, const Lattice& lat,
                 const MapSet& maps, const MapKind& kind) {
  namespace iba = OIIO::ImageBufAlgo;
  const auto fail = [&](const OIIO::ImageBuf& buf) {
    return Error{path + ": cannot be drawn: " + oiio_error(buf)};
  };

  // Colours per cell: the fixed range onto 0..1, clamped, through viridis.
  // Holes become 0 here only to keep NaN out of the colour map; they are
  // painted grey below.
  const float scale = 1.0f / (kind.hi - kind.lo);
  OIIO::ImageBuf unit = iba::mad(values, scale, -kind.lo * scale);
  if (unit.has_error()) return fail(unit);
  if (!iba::fixNonFinite(unit, unit, iba::NONFINITE_BLACK)) return fail(unit);
  OIIO::ImageBuf clamped = iba::clamp(unit, 0.0f, 1.0f);
  if (clamped.has_error()) return fail(clamped);
  OIIO::ImageBuf colours = iba::color_map(clamped, 0, "viridis");
  if (colours.has_error()) return fail(colours);

  const int longer_side = std::max(lat.width(), lat.height());
  const int block_px = std::max(kMinBlock_px, static_cast<int>(std::lround(kMapAreaTarget_px / longer_side)));
  const int map_w_px = lat.width() * block_px;
  const int map_h_px = lat.height() * block_px;
  OIIO::ImageBuf blocks = iba::resample(colours, /*interpolate=*/false, OIIO::ROI(0, map_w_px, 0, map_h_px, 0, 1, 0, 3));
  if (blocks.has_error()) return fail(blocks);

  // ASCII only: OIIO 2.4's render_text decodes UTF-8 wrongly and draws boxes
  // for anything else (OpenImageIO issue 3933, fixed in 2.5).
  const std::string title = std::string(kind.title) + " - eye " + maps.eye + ", prototype " +
                            maps.prototype + ", strategy " + maps.strategy;
  const std::string note = "lens x, y (mm), +y up; pitch " + format_number(maps.pitch_mm) + " mm";
  const std::string labels[3] = {format_number(kind.hi), format_number(0.5 * (kind.lo + kind.hi)),
                                 format_number(kind.lo)};
  int label_w_px = 0;
  for (const std::string& l : labels) label_w_px = std::max(label_w_px, text_width_px(l, kLabelFont_px, kLabelWidth_px));

  const int map_x0 = kMargin_px;
  const int map_y0 = kMargin_px + kTitleBand_px;
  const int bar_x0 = map_x0 + map_w_px + kBarGap_px;
  const int bar_h_px = std::max(map_h_px, kMinBarHeight_px);
  const int label_x0 = bar_x0 + kBarWidth_px + kTickLength_px + 4;
  const int canvas_w_px = std::max({label_x0 + label_w_px + kMargin_px,
                                    2 * kMargin_px + text_width_px(title, kTitleFont_px, 0),
                                    map_x0 + text_width_px(note, kNoteFont_px, 0) + kMargin_px});
  const int canvas_h_px = map_y0 + bar_h_px + kNoteBand_px + kMargin_px;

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
  const double r_mm = maps.pupil_radius_mm.mean;
  if (r_mm > 0.0 && maps.pitch_mm > 0.0) {
    const double px_per_mm = block_px / maps.pitch_mm;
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

  // The colour bar: the range's top at the top, through the same colour map.
  OIIO::ImageBuf ramp = iba::fill(1.0f, 0.0f, OIIO::ROI(0, kBarWidth_px, 0, bar_h_px, 0, 1, 0, 1));
  if (ramp.has_error()) return fail(ramp);
  OIIO::ImageBuf bar = iba::color_map(ramp, 0, "viridis");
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

  TextPen pen(canvas);
  using iba::TextAlignX;
  using iba::TextAlignY;
  pen.draw(kMargin_px, kMargin_px, title, kTitleFont_px, TextAlignX::Left, TextAlignY::Top);
  for (int k = 0; k < 3; ++k) pen.draw(label_x0, tick_y[k], labels[k], kLabelFont_px, TextAlignX::Left, TextAlignY::Center);
  pen.draw(map_x0, map_y0 + bar_h_px + 8, note, kNoteFont_px, TextAlignX::Left, TextAlignY::Top);

  return write_path_atomically(path, [&](const std::string& tmp) -> Status {
    if (!canvas.write(tmp, OIIO::TypeUInt8)) return Error{path + ": cannot be written: " + oiio_error(canvas)};
    return {};
  });
}

}  // namespace

Status write_map_images(const MapSet& maps, const std::string& out_dir, std::vector<std::string>* written) {
  // No cells, no lattice: nothing to picture (a session that found no pupil).
  if (maps.cells.empty()) return {};
  Result<Lattice> lat = lattice_of(maps.cells);
  CATRA_TRY(lat);

  for (const MapKind& kind : kMapKinds) {
    const std::optional<OIIO::ImageBuf> values = cell_image(*lat, maps.cells, kind.value);
    if (!values) continue;
    const std::string stem = out_dir + "/" + kind.name;
    CATRA_TRY(write_exr(stem + ".exr", *values, *lat, maps, kind));
    if (written) written->push_back(stem + ".exr");
    if (!kind.png) continue;
    CATRA_TRY(write_png(stem + ".png", *values, *lat, maps, kind));
    if (written) written->push_back(stem + ".png");
  }
  return {};
}

}  // namespace catra
