// How a Stimulus is laid out on a prototype's layers (the paper's Figure 3 and
// section 3; prototypes.md): which far-layer pixels light, which near-layer
// pattern lets them through, and at which code values. One class answers two
// questions that must agree to the last bit:
//   shown(s)  — what the frames of `s` really show, as a Presented (the
//               direct display reports this without drawing whole frames);
//   frames(s) — the frames themselves, for a presenter.
// The frame decoder (display/layout/frame_decoder.h) reads a Presented back from
// captured frames; a session through the display must equal the direct one.
//
// What the pixels realise, per task (each a reading of the paper, recorded):
// - Far-layer dots sit on whole pixels: cell (i, j) is far pixel (w/2 + i,
//   h/2 - j); a dot of radius k lights the pixels within k + 1/2 of it, the
//   disk whose beam the geometry's (k + 1/2) p f_l / f_m describes.
// - Luminances are codes through the transfer curve (the shown level is the
//   nearest the layer can show).
// - Pupil ring (Figure 3b): every far pixel at one lattice distance
//   sqrt(i^2 + j^2) from the axis pixel, the achievable distance nearest to the
//   asked radius (at least 4 beams, the lattice's symmetry); the ring's radius
//   as shown is that distance times the scanning pitch.
// - Near layer (programmable LCD only): a one-pixel pinhole on the axis
//   (Figure 3a); the Landolt C (contrast) in a white window, stroke and gap a
//   fifth of its diameter, sized in visual degrees by Eq. 2 and rounded to
//   whole near-layer pixels; the PSF model pattern c(x) = beta g(sigma, x) +
//   (1 - beta) p(x) (Eq. 3: g a normalised Gaussian in visual degrees, p the
//   one-pixel box), its centre at full white; and the reference ring for gaze
//   control (section 3.1, Figure 3c), see reference_ring below.
// - Paired stimuli (brightness, PSF) alternate in three slices: the test (the
//   real single-pixel stimulus for PSF), the reference (the model pattern),
//   and a dark gap, so that a person knows which came first.
// - PSF model parameters as shown: the moments of the drawn pattern (after
//   the codes' quantisation), see psf_shown_from_codes: sigma' from the
//   second moment of the halo, beta' from the halo's share of the light. A
//   halo too faint for one code above black shows beta' = 0; one narrower
//   than half a near-layer pixel shows sigma' = half a pixel.
#pragma once

#include <vector>

#include "display/layout/frames.h"
#include "engine/core/stimulus.h"
#include "engine/optics/prototype.h"
#include "engine/optics/transfer_curve.h"

namespace catra {

struct LayoutOptions {
  double slice_s = 0.25;               // each slice of a paired stimulus (3 slices: test, reference, dark)
  double letter_stroke_deg = 0.5;      // Landolt C stroke = gap = diameter / 5 (rounded to near pixels)
  double psf_extent_deg = 12.0;        // the model pattern is drawn out to min(4 sigma, this)
  // Reference ring (gaze control): pinholes on the near layer at this visual
  // angle, each lit by a far-layer dot placed so that its beam crosses the lens
  // `reference_ring_lens_radius_mm` from the axis: when the eye moves by more
  // than the pupil radius minus that, part of the ring disappears (3.1).
  double reference_ring_deg = 20.0;
  int reference_ring_points = 12;
  double reference_ring_lens_radius_mm = 1.5;
};

// A pixel offset from a layer's axis pixel: a to the right, b up (the
// nominal frame's axes).
struct PixelOffset {
  int a = 0;
  int b = 0;
  friend bool operator==(const PixelOffset&, const PixelOffset&) = default;
  friend auto operator<=>(const PixelOffset&, const PixelOffset&) = default;
};

// The PSF model parameters a drawn pattern shows.
struct PsfShown {
  double beta = 0.0;
  double sigma_deg = 0.0;
};

class StimulusLayout {
 public:
  StimulusLayout(Prototype prototype, LayoutOptions options = {});

  const Prototype& prototype() const { return prototype_; }
  const LayoutOptions& options() const { return options_; }
  const TransferCurve& curve() const { return curve_; }            // the far layer's
  const TransferCurve& near_curve() const { return near_curve_; }  // the near layer's (its own, or the far's)
  bool has_near_layer() const { return prototype_.near_layer == NearLayer::kLcd; }

  Presented shown(const Stimulus& s) const;
  // Fills a Presented's lens positions and beam radii from its stimulus's
  // cells and dot radius (Eq. 1; the reference dot is one pixel).
  void place_beams(Presented& p) const;
  // The frames of `s`; `shown`, when given, receives shown(s) (computed with
  // the frames, so the PSF model pattern is laid out once).
  FrameSet frames(const Stimulus& s, Presented* shown = nullptr) const;

  // How many time slices a task's frames have: 3 for the paired stimuli
  // (test, reference, dark gap), else 1.
  static std::size_t slice_count(Task task) {
    return task == Task::kBrightness || task == Task::kPsf ? 3 : 1;
  }

  // Geometry the decoder shares.
  // Screen pixel (x, y) of an axis offset, and back.
  int far_x(PixelOffset o) const { return prototype_.far_width_px / 2 + o.a; }
  int far_y(PixelOffset o) const { return prototype_.far_height_px / 2 - o.b; }
  int near_x(PixelOffset o) const { return prototype_.near_width_px / 2 + o.a; }
  int near_y(PixelOffset o) const { return prototype_.near_height_px / 2 - o.b; }
  PixelOffset far_offset(int x, int y) const { return {x - prototype_.far_width_px / 2, prototype_.far_height_px / 2 - y}; }
  PixelOffset near_offset(int x, int y) const { return {x - prototype_.near_width_px / 2, prototype_.near_height_px / 2 - y}; }

  // The pupil ring's squared lattice radius for an asked radius, its pixels,
  // and its radius as shown.
  int ring_radius_sq_px(double ring_radius_mm) const;
  std::vector<PixelOffset> ring_pixels(int radius_sq_px) const;
  double ring_radius_mm(int radius_sq_px) const;

  // The reference ring: near-layer pinholes and the far-layer dots behind them
  // (empty without a programmable near layer).
  const std::vector<PixelOffset>& reference_near_pixels() const { return reference_near_; }
  const std::vector<PixelOffset>& reference_far_pixels() const { return reference_far_; }

  // Near-layer pixel size in visual degrees at the axis (Eq. 2).
  double near_pixel_deg() const { return near_pixel_deg_; }
  // Visual angle of a near-layer offset from the axis (Eq. 2), degrees.
  double near_offset_deg(PixelOffset o) const;
  int letter_stroke_px() const;
  // The model pattern's extent for a sigma, degrees.
  double psf_extent_deg(double sigma_deg) const;

  // The codes of the PSF model pattern at every near offset within its extent
  // (offset, code), the centre first.
  std::vector<std::pair<PixelOffset, int>> psf_pattern(double beta, double sigma_deg) const;
  // Moments of a drawn pattern (codes at offsets; the centre must be among
  // them): the parameters it shows.
  PsfShown psf_shown_from_codes(const std::vector<std::pair<PixelOffset, int>>& codes) const;
  // The codes a near-layer frame holds where a model pattern of the widest
  // extent could be, in psf_pattern's order (what the decoder sums).
  std::vector<std::pair<PixelOffset, int>> psf_codes_in(const LayerImage& near) const;

  // Whether near offset o is part of the Landolt C's window, and of the
  // letter for an orientation of n.
  int letter_window_half_px() const { return 7 * letter_stroke_px() / 2; }
  bool in_letter(PixelOffset o, int orientation, int n_orientations) const;

 private:
  // The near offsets within `extent_deg` of the axis: the centre first, then
  // rows from the top, left to right. psf_pattern and psf_codes_in list their
  // pixels in this order, so that the moments are summed alike.
  std::vector<PixelOffset> psf_offsets(double extent_deg) const;
  // shown(s), the PSF moments taken from `pattern` when given.
  Presented shown_with(const Stimulus& s, const std::vector<std::pair<PixelOffset, int>>* pattern) const;
  void draw_dot(LayerImage& far, Cell cell, int radius_px, int code) const;
  void draw_reference(FrameSlice& slice) const;
  FrameSlice blank_slice() const;

  Prototype prototype_;
  LayoutOptions options_;
  TransferCurve curve_;
  TransferCurve near_curve_;
  double near_pixel_deg_ = 0.0;
  std::vector<PixelOffset> reference_near_;
  std::vector<PixelOffset> reference_far_;
};

// The codes of a dot of radius k (pixels within k + 1/2 of its centre).
std::vector<PixelOffset> dot_pixels(int radius_px);

}  // namespace catra
