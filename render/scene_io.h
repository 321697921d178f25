// Scenes in and views out, through OpenImageIO.
//  - An sRGB picture (PNG, JPEG, 8 or 16 bits) is linearised (the sRGB
//    curve); a float image (OpenEXR, float TIFF, Radiance HDR) is taken as
//    linear radiance, so that light sources may be far brighter than 1.
//  - Depth in metres: an EXR's `Z` channel, or a separate float image (its
//    first channel); +inf (or any depth > 1e30) is the sky. A depth map in
//    PNG or JPEG is refused: those hold codes, not metres.
//  - The view is written as linear EXR (RGB float; the render's metadata in
//    `catra:` attributes) and as an sRGB PNG scaled by 2^exposure_stops.
#pragma once

#include <optional>
#include <string>

#include "engine/base/error.h"
#include "render/view_renderer.h"

namespace catra::render {

struct LoadedScene {
  Scene scene;
  bool linear_input = false;   // a float image (radiance) rather than sRGB codes
  bool depth_from_z = false;
};

// Reads `image_path` (and `depth_path` when not empty).
Result<LoadedScene> load_scene(const std::string& image_path, const std::string& depth_path);

// Writes the EXR (with `attributes` as string attributes) and the PNG.
Status write_view_exr(const Image& view, const std::vector<std::pair<std::string, std::string>>& attributes,
                      const std::string& path);
Status write_srgb_png(const Image& image, double exposure_stops, const std::string& path);
// Images side by side (the input | the view, or input | reference | view),
// 8 px of grey between, sRGB PNG.
Status write_side_by_side_png(const std::vector<const Image*>& images, double exposure_stops, const std::string& path);
// Scenes are written by the example-scene maker: RGB float plus a Z channel.
Status write_scene_exr(const Scene& scene, const std::string& path);

}  // namespace catra::render
