#include "display/presenters/presenter_checks.h"

#include <string>

namespace catra {
namespace {

Status check_layer(const LayerImage& image, int width_px, int height_px, const std::string& where) {
  if (image.width_px == width_px && image.height_px == height_px &&
      image.codes.size() == static_cast<std::size_t>(width_px) * static_cast<std::size_t>(height_px)) {
    return {};
  }
  return Error{where + " is " + std::to_string(image.width_px) + " x " + std::to_string(image.height_px) +
               " px with " + std::to_string(image.codes.size()) + " codes; the layer's grid is " +
               std::to_string(width_px) + " x " + std::to_string(height_px) + " px"};
}

}  // namespace

bool has_near_screen(const Prototype& prototype) { return prototype.near_layer == NearLayer::kLcd; }

Status check_frames(const Prototype& prototype, const FrameSet& frames) {
  if (frames.slices.empty()) return Error{"a FrameSet for prototype '" + prototype.name + "' has no slices"};
  if (frames.bit_depth < 1 || frames.bit_depth > 16) {
    return Error{"FrameSet bit_depth " + std::to_string(frames.bit_depth) + " is outside 1..16"};
  }
  if (frames.slices.size() > 1 && !(frames.slice_s > 0.0)) {
    return Error{"FrameSet slice_s " + std::to_string(frames.slice_s) + " must be > 0 with " +
                 std::to_string(frames.slices.size()) + " slices"};
  }
  if (!(frames.hold_s >= 0.0)) {
    return Error{"FrameSet hold_s " + std::to_string(frames.hold_s) + " must be >= 0"};
  }
  for (std::size_t i = 0; i < frames.slices.size(); ++i) {
    const FrameSlice& slice = frames.slices[i];
    const std::string where = "slice " + std::to_string(i);
    CATRA_TRY(check_layer(slice.far, prototype.far_width_px, prototype.far_height_px, where + "'s far layer"));
    if (has_near_screen(prototype)) {
      if (!slice.near) {
        return Error{where + " has no near-layer image; prototype '" + prototype.name +
                     "' has a programmable near layer"};
      }
      CATRA_TRY(check_layer(*slice.near, prototype.near_width_px, prototype.near_height_px,
                            where + "'s near layer"));
    } else if (slice.near) {
      return Error{where + " has a near-layer image; prototype '" + prototype.name +
                   "' has a fixed pinhole mask there"};
    }
  }
  return {};
}

}  // namespace catra
