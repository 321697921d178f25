#include "render/scene_io.h"

#include <cmath>
#include <limits>

#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>
#include <OpenImageIO/imageio.h>

namespace catra::render {
namespace {

std::string oiio_why(const std::string& fallback) {
  std::string why = OIIO::geterror();
  return why.empty() ? fallback : why;
}

bool is_float(const OIIO::ImageSpec& spec) {
  return spec.format.basetype == OIIO::TypeDesc::FLOAT || spec.format.basetype == OIIO::TypeDesc::HALF ||
         spec.format.basetype == OIIO::TypeDesc::DOUBLE;
}

}  // namespace

Result<LoadedScene> load_scene(const std::string& image_path, const std::string& depth_path) {
  auto in = OIIO::ImageInput::open(image_path);
  if (!in) return Error{image_path + ": cannot read the image (" + oiio_why("unknown format") + ")"};
  const OIIO::ImageSpec spec = in->spec();
  if (spec.width <= 0 || spec.height <= 0) return Error{image_path + ": the image is empty"};
  std::vector<float> px(static_cast<std::size_t>(spec.width) * spec.height * spec.nchannels);
  if (!in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeFloat, px.data())) {
    return Error{image_path + ": cannot read the pixels (" + oiio_why(in->geterror()) + ")"};
  }
  LoadedScene out;
  out.linear_input = is_float(spec);
  Image& img = out.scene.radiance;
  img.width = spec.width;
  img.height = spec.height;
  img.rgb.resize(static_cast<std::size_t>(spec.width) * spec.height * 3);
  // Colour channels: R, G, B by name where named, else the first three (a
  // grey image gives all three). Z is depth, never colour.
  int ch[3] = {-1, -1, -1};
  int z = -1;
  for (int c = 0; c < spec.nchannels; ++c) {
    const std::string& name = spec.channelnames[static_cast<std::size_t>(c)];
    if (name == "R") ch[0] = c;
    if (name == "G") ch[1] = c;
    if (name == "B") ch[2] = c;
    if (name == "Z" || name == "depth.Z") z = c;
  }
  if (ch[0] < 0 || ch[1] < 0 || ch[2] < 0) {
    if (spec.nchannels >= 3) {
      ch[0] = 0; ch[1] = 1; ch[2] = 2;
    } else {
      ch[0] = ch[1] = ch[2] = 0;
    }
  }
  for (std::size_t k = 0; k < static_cast<std::size_t>(spec.width) * spec.height; ++k) {
    for (int c = 0; c < 3; ++c) {
      float v = px[k * spec.nchannels + ch[c]];
      if (!out.linear_input) {
        // IEC 61966-2-1, the sRGB decoding curve.
        v = v <= 0.04045f ? v / 12.92f : std::pow((v + 0.055f) / 1.055f, 2.4f);
      }
      if (!std::isfinite(v) || v < 0.0f) {
        return Error{image_path + ": pixel (" + std::to_string(k % spec.width) + ", " + std::to_string(k / spec.width) +
                     ") has radiance " + std::to_string(v) + ": radiance must be finite and >= 0"};
      }
      img.rgb[k * 3 + c] = v;
    }
  }
  auto take_depth = [&](const std::vector<float>& d, int stride, int offset, const std::string& label) -> Status {
    out.scene.depth_m.resize(static_cast<std::size_t>(img.width) * img.height);
    for (std::size_t k = 0; k < out.scene.depth_m.size(); ++k) {
      float v = d[k * stride + offset];
      if (v > 1e30f) v = std::numeric_limits<float>::infinity();
      if (!(v > 0.0f)) {
        return Error{label + ": pixel (" + std::to_string(k % img.width) + ", " + std::to_string(k / img.width) +
                     ") has depth " + std::to_string(v) + " m: depth must be > 0 (inf for the sky)"};
      }
      out.scene.depth_m[k] = v;
    }
    return {};
  };
  if (!depth_path.empty()) {
    auto din = OIIO::ImageInput::open(depth_path);
    if (!din) return Error{depth_path + ": cannot read the depth image (" + oiio_why("unknown format") + ")"};
    const OIIO::ImageSpec ds = din->spec();
    if (!is_float(ds)) {
      return Error{depth_path + ": a depth image must hold metres as floats (OpenEXR or float TIFF), not " +
                   std::string(ds.format.c_str()) + " codes"};
    }
    if (ds.width != img.width || ds.height != img.height) {
      return Error{depth_path + ": the depth image is " + std::to_string(ds.width) + " x " + std::to_string(ds.height) +
                   ", the image " + std::to_string(img.width) + " x " + std::to_string(img.height)};
    }
    std::vector<float> d(static_cast<std::size_t>(ds.width) * ds.height * ds.nchannels);
    if (!din->read_image(0, 0, 0, ds.nchannels, OIIO::TypeFloat, d.data())) {
      return Error{depth_path + ": cannot read the pixels (" + oiio_why(din->geterror()) + ")"};
    }
    int dz = 0;
    for (int c = 0; c < ds.nchannels; ++c) {
      if (ds.channelnames[static_cast<std::size_t>(c)] == "Z") dz = c;
    }
    CATRA_TRY(take_depth(d, ds.nchannels, dz, depth_path));
  } else if (z >= 0) {
    CATRA_TRY(take_depth(px, spec.nchannels, z, image_path + " (channel Z)"));
    out.depth_from_z = true;
  }
  return out;
}

Status write_view_exr(const Image& view, const std::vector<std::pair<std::string, std::string>>& attributes,
                      const std::string& path) {
  OIIO::ImageSpec spec(view.width, view.height, 3, OIIO::TypeFloat);
  spec.attribute("compression", "zip");
  spec.attribute("oiio:ColorSpace", "Linear");
  for (const auto& [k, v] : attributes) spec.attribute(k, v);
  auto out = OIIO::ImageOutput::create(path);
  if (!out || !out->open(path, spec)) return Error{path + ": cannot write (" + oiio_why("open failed") + ")"};
  if (!out->write_image(OIIO::TypeFloat, view.rgb.data()) || !out->close()) {
    return Error{path + ": cannot write (" + oiio_why(out->geterror()) + ")"};
  }
  return {};
}

namespace {
std::vector<unsigned char> to_srgb8(const Image& img, double exposure_stops) {
  const float scale = static_cast<float>(std::exp2(exposure_stops));
  std::vector<unsigned char> out(img.rgb.size());
  for (std::size_t k = 0; k < img.rgb.size(); ++k) {
    const float v = std::clamp(img.rgb[k] * scale, 0.0f, 1.0f);
    // IEC 61966-2-1, the sRGB encoding curve.
    const float e = v <= 0.0031308f ? 12.92f * v : 1.055f * std::pow(v, 1.0f / 2.4f) - 0.055f;
    out[k] = static_cast<unsigned char>(std::lround(e * 255.0f));
  }
  return out;
}

Status write_png8(int w, int h, const std::vector<unsigned char>& px, const std::string& path) {
  OIIO::ImageSpec spec(w, h, 3, OIIO::TypeUInt8);
  spec.attribute("oiio:ColorSpace", "sRGB");
  auto out = OIIO::ImageOutput::create(path);
  if (!out || !out->open(path, spec)) return Error{path + ": cannot write (" + oiio_why("open failed") + ")"};
  if (!out->write_image(OIIO::TypeUInt8, px.data()) || !out->close()) {
    return Error{path + ": cannot write (" + oiio_why(out->geterror()) + ")"};
  }
  return {};
}
}  // namespace

Status write_srgb_png(const Image& image, double exposure_stops, const std::string& path) {
  return write_png8(image.width, image.height, to_srgb8(image, exposure_stops), path);
}

Status write_side_by_side_png(const std::vector<const Image*>& images, double exposure_stops, const std::string& path) {
  constexpr int kGap = 8;
  int w = 0, h = 0;
  for (const Image* im : images) {
    w += im->width + (w > 0 ? kGap : 0);
    h = std::max(h, im->height);
  }
  std::vector<unsigned char> px(static_cast<std::size_t>(w) * h * 3, 128);
  int left = 0;
  for (const Image* im : images) {
    const auto codes = to_srgb8(*im, exposure_stops);
    for (int y = 0; y < im->height; ++y) {
      for (int x = 0; x < im->width; ++x) {
        for (int c = 0; c < 3; ++c) {
          px[(static_cast<std::size_t>(y) * w + left + x) * 3 + c] = codes[(static_cast<std::size_t>(y) * im->width + x) * 3 + c];
        }
      }
    }
    left += im->width + kGap;
  }
  return write_png8(w, h, px, path);
}

Status write_scene_exr(const Scene& scene, const std::string& path) {
  const Image& img = scene.radiance;
  const bool z = !scene.depth_m.empty();
  OIIO::ImageSpec spec(img.width, img.height, z ? 4 : 3, OIIO::TypeHalf);
  spec.channelnames = z ? std::vector<std::string>{"R", "G", "B", "Z"} : std::vector<std::string>{"R", "G", "B"};
  // Half floats for depth too: 1 part in 2048 of a distance, far finer than
  // any layer spacing (diopters), and inf for the sky.
  spec.attribute("compression", "zip");
  std::vector<float> px(static_cast<std::size_t>(img.width) * img.height * spec.nchannels);
  for (std::size_t k = 0; k < static_cast<std::size_t>(img.width) * img.height; ++k) {
    for (int c = 0; c < 3; ++c) px[k * spec.nchannels + c] = img.rgb[k * 3 + c];
    if (z) px[k * spec.nchannels + 3] = scene.depth_m[k];
  }
  auto out = OIIO::ImageOutput::create(path);
  if (!out || !out->open(path, spec)) return Error{path + ": cannot write (" + oiio_why("open failed") + ")"};
  if (!out->write_image(OIIO::TypeFloat, px.data()) || !out->close()) {
    return Error{path + ": cannot write (" + oiio_why(out->geterror()) + ")"};
  }
  return {};
}

}  // namespace catra::render
