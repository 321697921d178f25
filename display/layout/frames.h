// The frames of one stimulus: for each time slice, the image of each layer in
// that layer's own pixels, as code values (what is sent to the screen; the
// layer's transfer curve turns a code into light, prototypes.md "Luminance").
//
// Pixel (x, y): x to the right, y down, row 0 at the top, as a screen and a
// PNG are addressed. The optical axis passes through pixel (w/2, h/2). A lens
// or near-layer offset (i, j) in the device's nominal frame (j up) is pixel
// (w/2 + i, h/2 - j).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "engine/core/task.h"

namespace catra {

// One layer's frame. Codes run 0 .. 2^bit_depth - 1.
struct LayerImage {
  int width_px = 0;
  int height_px = 0;
  std::vector<std::uint16_t> codes;  // row-major, row 0 at the top

  LayerImage() = default;
  LayerImage(int width, int height, std::uint16_t fill = 0)
      : width_px(width), height_px(height), codes(static_cast<std::size_t>(width) * height, fill) {}
  std::uint16_t at(int x, int y) const { return codes[static_cast<std::size_t>(y) * width_px + x]; }
  std::uint16_t& at(int x, int y) { return codes[static_cast<std::size_t>(y) * width_px + x]; }
  bool contains(int x, int y) const { return x >= 0 && y >= 0 && x < width_px && y < height_px; }
  friend bool operator==(const LayerImage&, const LayerImage&) = default;
};

// What the layers show during one time slice. `near` is empty on a
// prototype whose near layer is a fixed pinhole mask.
struct FrameSlice {
  LayerImage far;
  std::optional<LayerImage> near;
  friend bool operator==(const FrameSlice&, const FrameSlice&) = default;
};

// The frames of one stimulus and how they are timed. One slice is a static
// stimulus; two slices alternate (brightness and PSF matches), each shown for
// `slice_s` (a presenter rounds it to whole display frames).
struct FrameSet {
  std::vector<FrameSlice> slices;
  double slice_s = 0.25;
  // An automatic scan position passes by itself after `hold_s` without a key
  // press (eye-model.md 6); 0 = shown until the person answers.
  double hold_s = 0.0;
  int bit_depth = 8;

  // What the person was told (the instructions of the task and how many
  // answers there are); the pixels carry everything else.
  Task task = Task::kScan;
  int n_choices = 2;
};

}  // namespace catra
