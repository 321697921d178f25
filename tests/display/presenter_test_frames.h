// Synthetic frames shared by the presenter tests: black layers at a
// prototype's grids, single dots at known pixels, patterns that use every
// code of a bit depth.
#pragma once

#include <cstdint>

#include "display/layout/frames.h"
#include "engine/optics/prototype.h"

namespace catra::test {

// One slice of black layers at the prototype's grids (a near layer only on
// a dual-LCD prototype).
inline FrameSlice black_slice(const Prototype& prototype) {
  FrameSlice slice;
  slice.far = LayerImage(prototype.far_width_px, prototype.far_height_px);
  if (prototype.near_layer == NearLayer::kLcd) {
    slice.near = LayerImage(prototype.near_width_px, prototype.near_height_px);
  }
  return slice;
}

// Codes that run through every value of `bit_depth` and differ between
// neighbours in x and in y, so that a flip, a shift or a swap shows.
inline LayerImage pattern(int width_px, int height_px, int bit_depth, unsigned seed) {
  LayerImage image(width_px, height_px);
  const unsigned levels = 1u << bit_depth;
  for (int y = 0; y < height_px; ++y) {
    for (int x = 0; x < width_px; ++x) {
      const unsigned value = static_cast<unsigned>(x) + 251u * static_cast<unsigned>(y) + 977u * seed;
      image.at(x, y) = static_cast<std::uint16_t>(value % levels);
    }
  }
  return image;
}

inline FrameSet one_slice(const FrameSlice& slice, int bit_depth) {
  FrameSet frames;
  frames.slices = {slice};
  frames.bit_depth = bit_depth;
  return frames;
}

}  // namespace catra::test
