#include "display/layout/text_frames.h"

#include <algorithm>
#include <cmath>

#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>

namespace catra {


Result<FrameSet> text_frames(const Prototype& p, const std::vector<std::string>& lines) {
  const bool near = p.near_layer == NearLayer::kLcd;
  const int w = near ? p.near_width_px : p.far_width_px;
  const int h = near ? p.near_height_px : p.far_height_px;
  const int max_code = (1 << p.bit_depth) - 1;
  // The longest line fills at most 90% of the width.
  std::size_t longest = 1;
  for (const std::string& l : lines) longest = std::max(longest, l.size());
  const int font_px = std::clamp(static_cast<int>(0.9 * w / (0.55 * static_cast<double>(longest))), 8, 48);
  OIIO::ImageBuf text(OIIO::ImageSpec(w, h, 1, OIIO::TypeDesc::FLOAT));
  OIIO::ImageBufAlgo::zero(text);
  const int line_px = static_cast<int>(1.4 * font_px);
  int y = std::max(font_px, (h - line_px * static_cast<int>(lines.size())) / 2 + font_px);
  for (const std::string& l : lines) {
    if (!l.empty() && !OIIO::ImageBufAlgo::render_text(text, w / 2, y, l, font_px, kTextFontPath, 1.0f,
                                                       OIIO::ImageBufAlgo::TextAlignX::Center)) {
      return Error{std::string("cannot draw text with the font ") + kTextFontPath + " (Debian package fonts-dejavu-core): " +
                   text.geterror()};
    }
    y += line_px;
  }
  LayerImage layer(w, h);
  std::vector<float> pixels(static_cast<std::size_t>(w) * h);
  text.get_pixels(OIIO::ROI(0, w, 0, h, 0, 1, 0, 1), OIIO::TypeDesc::FLOAT, pixels.data());
  for (std::size_t i = 0; i < pixels.size(); ++i) {
    layer.codes[i] = static_cast<std::uint16_t>(std::lround(std::clamp(pixels[i], 0.0f, 1.0f) * max_code));
  }
  FrameSet f;
  f.bit_depth = p.bit_depth;
  FrameSlice slice;
  if (near) {
    slice.far = LayerImage(p.far_width_px, p.far_height_px, static_cast<std::uint16_t>(max_code));
    slice.near = std::move(layer);
  } else {
    slice.far = std::move(layer);
  }
  f.slices.push_back(std::move(slice));
  return f;
}

}  // namespace catra
