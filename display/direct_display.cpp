#include "display/direct_display.h"

#include <algorithm>

#include "engine/optics/geometry.h"

namespace catra {

DirectDisplay::DirectDisplay(Prototype prototype) : prototype_(std::move(prototype)), curve_(prototype_) {}

Presented DirectDisplay::present(const Stimulus& s) {
  Presented p;
  p.stimulus = s;
  // Dots sit on far-layer pixels: the cell is the pixel, and the lens position
  // is where that pixel's beam crosses the lens by Eq. 1 (device's c, f_e).
  p.lens_xy_mm = lens_from_pixel_mm(prototype_, s.cell);
  p.reference_lens_xy_mm = lens_from_pixel_mm(prototype_, s.reference_cell);
  p.beam_radius_mm = beam_radius_mm(prototype_, s.dot_radius_px);
  p.reference_beam_radius_mm = beam_radius_mm(prototype_, 0);
  p.stimulus.luminance_rel = curve_.nearest_level(s.luminance_rel);
  p.stimulus.reference_luminance_rel = curve_.nearest_level(s.reference_luminance_rel);
  if (s.task == Task::kContrast) {
    // A dark Landolt C on the near layer's white: contrast 1 - L(letter), to
    // the levels the layer can show.
    p.stimulus.contrast = 1.0 - curve_.nearest_level(1.0 - std::clamp(s.contrast, 0.0, 1.0));
  }
  return p;
}

}  // namespace catra
