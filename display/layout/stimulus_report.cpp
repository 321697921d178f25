#include "display/layout/stimulus_report.h"

#include <cmath>
#include <iomanip>
#include <sstream>

#include "engine/optics/geometry.h"

namespace catra {

namespace {

std::string fixed(double v, int digits) {
  std::ostringstream o;
  o << std::fixed << std::setprecision(digits) << v;
  return o.str();
}

// The relative step to the next code up (or down at full white), percent.
double step_percent(const TransferCurve& c, int code) {
  const int other = code < c.max_code() ? code + 1 : code - 1;
  return 100.0 * std::abs(c.luminance_rel(other) - c.luminance_rel(code)) / c.luminance_rel(code);
}

}  // namespace

Stimulus example_stimulus(const Prototype& p, Task task) {
  const double pitch = scan_pitch_mm(p);
  Stimulus s;
  s.task = task;
  s.cell = Cell{static_cast<int>(std::lround(1.0 / pitch)), static_cast<int>(std::lround(0.5 / pitch))};
  s.reference_cell = Cell{-static_cast<int>(std::lround(1.2 / pitch)), 0};
  s.ring_radius_mm = 2.0;
  s.luminance_rel = 1.0;
  s.reference_luminance_rel = 0.7;
  s.contrast = 0.3;
  s.orientation = 1;
  s.n_orientations = 4;
  s.model_beta = 0.5;
  s.model_sigma_deg = 2.0;
  return s;
}

std::vector<std::string> describe_stimulus(const StimulusLayout& layout, const Stimulus& asked) {
  const Prototype& p = layout.prototype();
  const TransferCurve& curve = layout.curve();
  const Presented shown = layout.shown(asked);
  const Stimulus& s = shown.stimulus;
  std::vector<std::string> out;
  auto dot = [&](const char* what, Cell c, int radius_px, double asked_l, double shown_l, glm::dvec2 lens, double beam) {
    const int code = curve.nearest_code(asked_l);
    out.push_back(std::string(what) + ": far pixel (" + std::to_string(layout.far_x({c.i, c.j})) + ", " +
                  std::to_string(layout.far_y({c.i, c.j})) + ") of " + std::to_string(p.far_width_px) + " x " +
                  std::to_string(p.far_height_px) + (radius_px > 0 ? ", radius " + std::to_string(radius_px) + " px" : "") +
                  " -> lens (" + fixed(lens.x, 3) + ", " + fixed(lens.y, 3) + ") mm, beam radius " + fixed(beam, 3) + " mm");
    out.push_back(std::string("  luminance asked ") + fixed(asked_l, 4) + ", shown " + fixed(shown_l, 4) + " (code " +
                  std::to_string(code) + " of " + std::to_string(curve.max_code()) + "; the next code is " +
                  fixed(step_percent(curve, code), 2) + "% away)");
  };
  switch (s.task) {
    case Task::kPupil: {
      const int n = layout.ring_radius_sq_px(asked.ring_radius_mm);
      int next = n + 1;
      while (layout.ring_pixels(next).empty()) ++next;
      out.push_back("pupil ring: " + std::to_string(layout.ring_pixels(n).size()) + " far pixels at sqrt(" +
                    std::to_string(n) + ") px from the axis: radius asked " + fixed(asked.ring_radius_mm, 3) +
                    " mm, shown " + fixed(s.ring_radius_mm, 3) + " mm (scanning pitch " + fixed(scan_pitch_mm(p), 3) +
                    " mm; the next achievable ring is " + fixed(layout.ring_radius_mm(next), 3) + " mm)");
      break;
    }
    case Task::kScan:
      dot("scan dot", s.cell, s.dot_radius_px, asked.luminance_rel, s.luminance_rel, shown.lens_xy_mm, shown.beam_radius_mm);
      out.push_back("  passes by itself after " + fixed(s.dwell_s, 2) + " s without a key");
      break;
    case Task::kBrightness: {
      dot("test dot (slice 1)", s.cell, s.dot_radius_px, asked.luminance_rel, s.luminance_rel, shown.lens_xy_mm,
          shown.beam_radius_mm);
      dot("reference dot (slice 2)", s.reference_cell, 0, asked.reference_luminance_rel, s.reference_luminance_rel,
          shown.reference_lens_xy_mm, shown.reference_beam_radius_mm);
      const double asked_ratio = std::log(asked.reference_luminance_rel / asked.luminance_rel);
      const double shown_ratio = std::log(s.reference_luminance_rel / s.luminance_rel);
      const int code = curve.nearest_code(asked.reference_luminance_rel);
      out.push_back("  log ratio reference/test asked " + fixed(asked_ratio, 4) + ", shown " + fixed(shown_ratio, 4) +
                    "; the reference resolves steps of " + fixed(step_percent(curve, code), 2) +
                    "% here, so a match measures attenuation no finer than about " +
                    fixed(step_percent(curve, code) / 100.0 * s.reference_luminance_rel / s.luminance_rel / 2.0, 4) +
                    " (half a code; " + std::to_string(p.bit_depth) + "-bit codes, no dithering)");
      break;
    }
    case Task::kContrast: {
      dot("dot", s.cell, s.dot_radius_px, asked.luminance_rel, s.luminance_rel, shown.lens_xy_mm, shown.beam_radius_mm);
      const int stroke = layout.letter_stroke_px();
      out.push_back("Landolt C on the near layer: stroke " + std::to_string(stroke) + " px = " +
                    fixed(stroke * layout.near_pixel_deg(), 2) + " deg (asked " + fixed(layout.options().letter_stroke_deg, 2) +
                    "), diameter " + fixed(5 * stroke * layout.near_pixel_deg(), 2) + " deg, opening " +
                    std::to_string(s.orientation) + " of " + std::to_string(s.n_orientations));
      out.push_back("  contrast asked " + fixed(asked.contrast, 4) + ", shown " + fixed(s.contrast, 4) +
                    "; the faintest C the layer shows has contrast " +
                    fixed(1.0 - layout.near_curve().luminance_rel(layout.near_curve().max_code() - 1), 4));
      break;
    }
    case Task::kPsf: {
      dot("real stimulus (slice 1)", s.cell, s.dot_radius_px, asked.luminance_rel, s.luminance_rel, shown.lens_xy_mm,
          shown.beam_radius_mm);
      dot("model pattern's dot (slice 2)", s.reference_cell, 0, asked.reference_luminance_rel, s.reference_luminance_rel,
          shown.reference_lens_xy_mm, shown.reference_beam_radius_mm);
      out.push_back("PSF model pattern on the near layer (Eq. 3): one pixel = " + fixed(layout.near_pixel_deg(), 3) +
                    " deg; beta asked " + fixed(asked.model_beta, 3) + ", shown " + fixed(s.model_beta, 3) +
                    "; sigma asked " + fixed(asked.model_sigma_deg, 3) + " deg, shown " + fixed(s.model_sigma_deg, 3) +
                    " deg (moments of the drawn codes; no halo narrower than " + fixed(layout.near_pixel_deg() / 2, 3) +
                    " deg can be drawn)");
      break;
    }
  }
  if (layout.has_near_layer()) {
    out.push_back("near layer: pinhole at pixel (" + std::to_string(layout.near_x({0, 0})) + ", " +
                  std::to_string(layout.near_y({0, 0})) + "); reference ring: " +
                  std::to_string(layout.reference_near_pixels().size()) + " pinholes at " +
                  fixed(layout.options().reference_ring_deg, 1) + " deg, their beams through the lens " +
                  fixed(layout.options().reference_ring_lens_radius_mm, 2) + " mm from the axis");
  } else {
    out.push_back("near layer: the fixed pinhole mask (nothing to draw)");
  }
  const std::size_t slices = StimulusLayout::slice_count(s.task);
  if (slices > 1) {
    out.push_back("timing: " + std::to_string(slices) + " slices of " + fixed(1000.0 * layout.options().slice_s, 0) +
                  " ms in turn (test, reference, dark gap), rounded to whole display frames");
  }
  return out;
}

}  // namespace catra
