#include "display/layout/frame_images.h"

#include <algorithm>
#include <cmath>
#include <filesystem>

#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>

#include "display/layout/text_frames.h"
#include "engine/core/atomic_file.h"
#include "engine/optics/geometry.h"

namespace catra {

namespace {

std::string oiio_error(const OIIO::ImageBuf& b) {
  const std::string e = b.geterror();
  return e.empty() ? OIIO::geterror() : e;
}

// Crop half-sizes (pixels) round the axis: the far layer out to a 3.5 mm
// pupil's lattice, the near layer out to the reference ring.
int far_half_px(const StimulusLayout& layout) {
  return static_cast<int>(std::ceil(3.5 / scan_pitch_mm(layout.prototype()))) + 3;
}
int near_half_px(const StimulusLayout& layout) {
  int r = layout.letter_window_half_px() + 3;
  for (const PixelOffset& o : layout.reference_near_pixels()) r = std::max(r, std::max(std::abs(o.a), std::abs(o.b)) + 3);
  return r;
}

}  // namespace

Status write_layer_png(const LayerImage& layer, int bit_depth, const std::string& path) {
  const bool sixteen = bit_depth > 8;
  OIIO::ImageBuf buf(OIIO::ImageSpec(layer.width_px, layer.height_px, 1, sixteen ? OIIO::TypeDesc::UINT16 : OIIO::TypeDesc::UINT8));
  if (sixteen) {
    buf.set_pixels(OIIO::ROI::All(), OIIO::TypeDesc::UINT16, layer.codes.data());
  } else {
    std::vector<std::uint8_t> bytes(layer.codes.begin(), layer.codes.end());
    buf.set_pixels(OIIO::ROI::All(), OIIO::TypeDesc::UINT8, bytes.data());
  }
  return write_path_atomically(path, [&](const std::string& tmp) -> Status {
    if (!buf.write(tmp, sixteen ? OIIO::TypeDesc::UINT16 : OIIO::TypeDesc::UINT8, "png")) {
      return Error{path + ": cannot be written: " + oiio_error(buf)};
    }
    return {};
  });
}

Result<LayerImage> read_layer_png(const std::string& path) {
  OIIO::ImageBuf buf(path);
  if (!buf.read(0, 0, true)) return Error{path + ": cannot be read: " + oiio_error(buf)};
  const OIIO::ImageSpec& spec = buf.spec();
  if (spec.nchannels != 1) return Error{path + ": a layer frame has one channel, this has " + std::to_string(spec.nchannels)};
  LayerImage layer(spec.width, spec.height);
  if (spec.format == OIIO::TypeDesc::UINT16) {
    buf.get_pixels(OIIO::ROI::All(), OIIO::TypeDesc::UINT16, layer.codes.data());
  } else {
    std::vector<std::uint8_t> bytes(layer.codes.size());
    buf.get_pixels(OIIO::ROI::All(), OIIO::TypeDesc::UINT8, bytes.data());
    std::copy(bytes.begin(), bytes.end(), layer.codes.begin());
  }
  return layer;
}

Result<std::vector<std::string>> write_frame_pngs(const FrameSet& frames, const std::string& dir, const std::string& stem) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) return Error{dir + ": cannot create the folder: " + ec.message()};
  std::vector<std::string> written;
  for (std::size_t k = 0; k < frames.slices.size(); ++k) {
    const std::string base = dir + "/" + stem + "-slice" + std::to_string(k + 1);
    CATRA_TRY(write_layer_png(frames.slices[k].far, frames.bit_depth, base + "-far.png"));
    written.push_back(base + "-far.png");
    if (frames.slices[k].near) {
      CATRA_TRY(write_layer_png(*frames.slices[k].near, frames.bit_depth, base + "-near.png"));
      written.push_back(base + "-near.png");
    }
  }
  return written;
}

Status write_contact_sheet(const StimulusLayout& layout, const std::vector<SheetRow>& rows, const std::string& path) {
  const Prototype& p = layout.prototype();
  const bool near = layout.has_near_layer();
  const int far_half = far_half_px(layout);
  const int near_half = near ? near_half_px(layout) : 0;
  const int tile_px = 220;  // each crop is magnified to about this size
  const int far_zoom = std::max(1, tile_px / (2 * far_half + 1));
  const int near_zoom = near ? std::max(2, tile_px / (2 * near_half + 1)) : 1;
  const int far_tile = far_zoom * (2 * far_half + 1);
  const int near_tile = near ? near_zoom * (2 * near_half + 1) : 0;
  // The near layer's centre again, closer: the pinhole, the C, the PSF model.
  const int centre_half = near ? std::max(12, layout.letter_window_half_px() + 3) : 0;
  const int centre_zoom = near ? std::max(1, 200 / (2 * centre_half + 1)) : 1;
  const int centre_tile = near ? centre_zoom * (2 * centre_half + 1) : 0;
  std::size_t max_slices = 1;
  for (const SheetRow& r : rows) max_slices = std::max(max_slices, r.frames.slices.size());
  const int gap = 12, caption_h = 26, label_h = 18;
  const int col_w = far_tile + (near ? near_tile + centre_tile + 2 * gap : 0) + gap;
  const int row_h = caption_h + label_h + std::max(far_tile, near_tile) + gap;
  const int width = gap + static_cast<int>(max_slices) * col_w;
  const int height = 40 + static_cast<int>(rows.size()) * row_h;
  const int max_code = (1 << p.bit_depth) - 1;

  OIIO::ImageBuf sheet(OIIO::ImageSpec(width, height, 3, OIIO::TypeDesc::FLOAT));
  const float paper[3] = {0.93f, 0.93f, 0.93f};
  OIIO::ImageBufAlgo::fill(sheet, paper);
  const float ink[3] = {0.1f, 0.1f, 0.1f};
  const float frame_grey[3] = {0.55f, 0.55f, 0.55f};
  auto text = [&](int x, int y, const std::string& s, int size) -> Status {
    if (!OIIO::ImageBufAlgo::render_text(sheet, x, y, s, size, kTextFontPath, ink)) {
      return Error{path + ": cannot draw text with " + kTextFontPath + ": " + oiio_error(sheet)};
    }
    return {};
  };
  // A crop of a layer round its axis pixel, each pixel a zoom x zoom block,
  // grey = code / max (the code values, as a screen would show them
  // uncorrected), in a grey frame.
  auto paste = [&](const LayerImage& layer, int half, int zoom, bool is_near, int x0, int y0) {
    const int cx = is_near ? p.near_width_px / 2 : p.far_width_px / 2;
    const int cy = is_near ? p.near_height_px / 2 : p.far_height_px / 2;
    const int size = zoom * (2 * half + 1);
    OIIO::ImageBufAlgo::fill(sheet, frame_grey, OIIO::ROI(x0 - 1, x0 + size + 1, y0 - 1, y0 + size + 1));
    for (int dy = -half; dy <= half; ++dy) {
      for (int dx = -half; dx <= half; ++dx) {
        const int x = cx + dx, y = cy + dy;
        const float v = layer.contains(x, y) ? static_cast<float>(layer.at(x, y)) / max_code : 0.0f;
        const float c[3] = {v, v, v};
        const int px = x0 + (dx + half) * zoom, py = y0 + (dy + half) * zoom;
        OIIO::ImageBufAlgo::fill(sheet, c, OIIO::ROI(px, px + zoom, py, py + zoom));
      }
    }
  };

  CATRA_TRY(text(gap, 28,
                 p.name + ": far layer " + std::to_string(2 * far_half + 1) + " px round the axis, x" +
                     std::to_string(far_zoom) +
                     (near ? "; near layer " + std::to_string(2 * near_half + 1) + " px, x" + std::to_string(near_zoom) +
                                 ", its centre " + std::to_string(2 * centre_half + 1) + " px, x" + std::to_string(centre_zoom)
                           : ""),
                 16));
  for (std::size_t r = 0; r < rows.size(); ++r) {
    const int y_row = 40 + static_cast<int>(r) * row_h;
    CATRA_TRY(text(gap, y_row + caption_h - 6, rows[r].caption, 16));
    const std::vector<FrameSlice>& slices = rows[r].frames.slices;
    for (std::size_t k = 0; k < slices.size(); ++k) {
      const int x_col = gap + static_cast<int>(k) * col_w;
      const int y_tile = y_row + caption_h + label_h;
      const std::string slice = slices.size() > 1 ? "slice " + std::to_string(k + 1) + " " : "";
      CATRA_TRY(text(x_col, y_tile - 5, slice + "far", 13));
      paste(slices[k].far, far_half, far_zoom, false, x_col, y_tile);
      if (near && slices[k].near) {
        CATRA_TRY(text(x_col + far_tile + gap, y_tile - 5, slice + "near", 13));
        paste(*slices[k].near, near_half, near_zoom, true, x_col + far_tile + gap, y_tile);
        CATRA_TRY(text(x_col + far_tile + near_tile + 2 * gap, y_tile - 5, "centre", 13));
        paste(*slices[k].near, centre_half, centre_zoom, true, x_col + far_tile + near_tile + 2 * gap, y_tile);
      }
    }
  }
  std::error_code ec;
  const std::filesystem::path parent = std::filesystem::path(path).parent_path();
  if (!parent.empty()) std::filesystem::create_directories(parent, ec);
  return write_path_atomically(path, [&](const std::string& tmp) -> Status {
    if (!sheet.write(tmp, OIIO::TypeDesc::UINT8, "png")) return Error{path + ": cannot be written: " + oiio_error(sheet)};
    return {};
  });
}

}  // namespace catra
