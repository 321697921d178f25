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
#include "engine/maps/map_picture.h"

namespace catra {

namespace {

using Getter = std::optional<double> (*)(const CellMaps&);

struct MapKind {
  const char* name;
  const char* title;  // what the colour means, for the PNG's title
  float lo;           // fixed colour range, so that pictures of different runs compare
  float hi;
  Getter value;
  bool difference;    // a value map that truth / estimate / difference pictures compare
};

std::optional<double> mean_of(const std::optional<Estimate>& e) {
  return e ? std::optional<double>(e->mean) : std::nullopt;
}
std::optional<double> sd_of(const std::optional<Estimate>& e) {
  return e ? std::optional<double>(e->sd) : std::nullopt;
}

// Each estimated map with its SD map (the posterior SD, in the map's units,
// on a range half the map's: an SD that large is as good as no answer).
const MapKind kMapKinds[] = {
    {"p_opaque", "p_opaque (0 clear .. 1 opaque)", 0.0f, 1.0f,
     [](const CellMaps& c) -> std::optional<double> { return c.p_opaque; }, true},
    {"attenuation", "attenuation (0 clear .. 1 dark)", 0.0f, 1.0f,
     [](const CellMaps& c) { return mean_of(c.attenuation); }, true},
    {"attenuation_sd", "attenuation SD", 0.0f, 0.5f, [](const CellMaps& c) { return sd_of(c.attenuation); }, false},
    {"psf_beta", "psf_beta (0 .. 1 scattered fraction)", 0.0f, 1.0f,
     [](const CellMaps& c) { return mean_of(c.psf_beta); }, true},
    {"psf_beta_sd", "psf_beta SD", 0.0f, 0.5f, [](const CellMaps& c) { return sd_of(c.psf_beta); }, false},
    {"psf_sigma_deg", "psf_sigma_deg (scatter width, deg)", 0.0f, 3.0f,
     [](const CellMaps& c) { return mean_of(c.psf_sigma_deg); }, true},
    {"psf_sigma_deg_sd", "psf_sigma_deg SD (deg)", 0.0f, 1.5f,
     [](const CellMaps& c) { return sd_of(c.psf_sigma_deg); }, false},
    {"contrast_threshold", "contrast_threshold (0 .. 1 contrast)", 0.0f, 1.0f,
     [](const CellMaps& c) { return mean_of(c.contrast_threshold); }, true},
    {"contrast_threshold_sd", "contrast_threshold SD", 0.0f, 0.5f,
     [](const CellMaps& c) { return sd_of(c.contrast_threshold); }, false},
};

std::string who(const MapSet& maps) {
  return "eye " + maps.eye + ", prototype " + maps.prototype + (maps.strategy.empty() ? "" : ", strategy " + maps.strategy);
}

MapPictureStyle style_of(const MapKind& kind, const MapSet& maps, const std::string& title) {
  MapPictureStyle style;
  style.title = title;
  style.lo = kind.lo;
  style.hi = kind.hi;
  style.pitch_mm = maps.pitch_mm;
  style.pupil_radius_mm = maps.pupil_radius_mm.mean;
  return style;
}

// The values of one map on a lattice, by cell (i, j): NaN where `cells` has
// no such cell or the cell lacks the value.
OIIO::ImageBuf values_on(const Lattice& lat, const std::vector<CellMaps>& cells, Getter value, bool* any) {
  std::vector<float> pixels(static_cast<std::size_t>(lat.width()) * static_cast<std::size_t>(lat.height()),
                            std::numeric_limits<float>::quiet_NaN());
  *any = false;
  for (const CellMaps& c : cells) {
    if (c.cell.i < lat.i_min || c.cell.i > lat.i_max || c.cell.j < lat.j_min || c.cell.j > lat.j_max) continue;
    const std::optional<double> v = value(c);
    if (!v) continue;
    pixels[static_cast<std::size_t>(lat.row_of(c.cell.j) * lat.width() + lat.column_of(c.cell.i))] = static_cast<float>(*v);
    *any = true;
  }
  OIIO::ImageSpec spec(lat.width(), lat.height(), 1, OIIO::TypeFloat);
  spec.channelnames = {"Y"};
  OIIO::ImageBuf image(spec);
  CATRA_CHECK(image.set_pixels(OIIO::ROI::All(), OIIO::TypeFloat, pixels.data()), "set_pixels");
  return image;
}

std::string oiio_error(const OIIO::ImageBuf& buf) {
  std::string why = buf.geterror();
  if (why.empty()) why = OIIO::geterror();
  return why.empty() ? "unknown OpenImageIO error" : why;
}

// One pixel per cell, NaN where there is no cell or the cell lacks the value;
// std::nullopt when no cell has the value, so that no file is written.
std::optional<OIIO::ImageBuf> cell_image(const Lattice& lat, const std::vector<CellMaps>& cells, Getter value) {
  bool any = false;
  OIIO::ImageBuf image = values_on(lat, cells, value, &any);
  if (!any) return std::nullopt;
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

}  // namespace

Status write_map_images(const MapSet& maps, const std::string& out_dir, std::vector<std::string>* written) {
  // No cells, no lattice: nothing to picture (a session that found no pupil).
  if (maps.cells.empty()) return {};
  Result<Lattice> lat = lattice_of(maps.cells);
  CATRA_TRY(lat);

  std::vector<OIIO::ImageBuf> pictures;
  // Truth maps (no responses) have every SD 0: their SD pictures would show
  // nothing, so only the EXR data is written.
  const bool is_truth = !maps.responses.has_value();
  for (const MapKind& kind : kMapKinds) {
    const std::optional<OIIO::ImageBuf> values = cell_image(*lat, maps.cells, kind.value);
    if (!values) continue;
    const std::string stem = out_dir + "/" + kind.name;
    CATRA_TRY(write_exr(stem + ".exr", *values, *lat, maps, kind));
    if (written) written->push_back(stem + ".exr");
    if (is_truth && !kind.difference) continue;
    Result<OIIO::ImageBuf> picture =
        draw_map_picture(*values, *lat, style_of(kind, maps, std::string(kind.title) + " - " + who(maps)));
    CATRA_TRY(picture);
    CATRA_TRY(write_picture_png(stem + ".png", *picture));
    if (written) written->push_back(stem + ".png");
    // Every map on one page (overview.png), each beside its SD: in a session's
    // set a map without an SD picture (p_opaque) gets a blank beside it; the
    // truth's maps (no SD pictures) go two to a row.
    if (!is_truth && !pictures.empty() && kind.difference && pictures.size() % 2 == 1) {
      OIIO::ImageBuf blank(OIIO::ImageSpec(1, 1, 3, OIIO::TypeFloat));
      const float white[3] = {1.0f, 1.0f, 1.0f};
      OIIO::ImageBufAlgo::fill(blank, white);
      pictures.push_back(std::move(blank));
    }
    pictures.push_back(std::move(picture).value());
  }
  Result<OIIO::ImageBuf> overview = tile_pictures(pictures, 2);
  CATRA_TRY(overview);
  CATRA_TRY(write_picture_png(out_dir + "/overview.png", *overview));
  if (written) written->push_back(out_dir + "/overview.png");
  return {};
}

Status write_comparison_images(const MapSet& estimate, const MapSet& truth, const std::string& out_dir,
                               std::vector<std::string>* written, const ComparisonLabels& labels) {
  if (estimate.cells.empty() && truth.cells.empty()) return {};
  // Cells are compared by their lattice index, which means the same place on
  // the lens only on the same lattice.
  if (!same_lattice(estimate, truth)) {
    return Error{"the estimate's lattice pitch (" + std::to_string(estimate.pitch_mm) + " mm, prototype " +
                 estimate.prototype + ") is not the truth's (" + std::to_string(truth.pitch_mm) + " mm, prototype " +
                 truth.prototype + "): write the truth for the session's prototype (catra truth --prototype " +
                 estimate.prototype + ")"};
  }
  // Both on one lattice, the union of their cells, so that a cell the
  // estimate lacks shows grey beside the truth's value.
  const Lattice lat = bounding_lattice({&truth.cells, &estimate.cells});
  std::vector<OIIO::ImageBuf> rows;
  for (const MapKind& kind : kMapKinds) {
    if (!kind.difference) continue;
    bool truth_any = false, estimate_any = false;
    const OIIO::ImageBuf t = values_on(lat, truth.cells, kind.value, &truth_any);
    const OIIO::ImageBuf e = values_on(lat, estimate.cells, kind.value, &estimate_any);
    if (!truth_any || !estimate_any) continue;
    // estimate - truth; NaN where either lacks the value.
    OIIO::ImageBuf d = OIIO::ImageBufAlgo::sub(e, t);
    if (d.has_error()) return Error{std::string(kind.name) + ": the difference: " + d.geterror()};
    const float half = 0.5f * (kind.hi - kind.lo);
    MapPictureStyle diff_style = style_of(kind, estimate, std::string(kind.name) + ": " + labels.estimate + " - " +
                                                              labels.reference + " (blue less, red more)");
    diff_style.lo = -half;
    diff_style.hi = half;
    diff_style.colormap = "blue-red";
    Result<OIIO::ImageBuf> pt =
        draw_map_picture(t, lat, style_of(kind, truth, std::string(kind.name) + ": " + labels.reference + ", " + who(truth)));
    CATRA_TRY(pt);
    Result<OIIO::ImageBuf> pe =
        draw_map_picture(e, lat, style_of(kind, estimate, std::string(kind.name) + ": " + labels.estimate + ", " + who(estimate)));
    CATRA_TRY(pe);
    Result<OIIO::ImageBuf> pd = draw_map_picture(d, lat, diff_style);
    CATRA_TRY(pd);
    const std::string stem = out_dir + "/" + kind.name;
    const std::pair<std::string, const OIIO::ImageBuf*> parts[3] = {
        {"-" + labels.reference + ".png", &*pt}, {"-" + labels.estimate + ".png", &*pe}, {"-difference.png", &*pd}};
    for (const auto& [suffix, image] : parts) {
      CATRA_TRY(write_picture_png(stem + suffix, *image));
      if (written) written->push_back(stem + suffix);
    }
    // The paper's Figure 10 layout: truth, estimate and difference in a row.
    Result<OIIO::ImageBuf> row = tile_pictures({*pt, *pe, *pd}, 3);
    CATRA_TRY(row);
    CATRA_TRY(write_picture_png(stem + "-comparison.png", *row));
    if (written) written->push_back(stem + "-comparison.png");
  }
  return {};
}

}  // namespace catra
