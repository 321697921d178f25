#include "display/layout/stimulus_layout.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "engine/base/error.h"
#include "engine/optics/geometry.h"

namespace catra {

namespace {

bool sum_of_two_squares(int n) {
  for (int i = 0; i * i <= n; ++i) {
    const int rest = n - i * i;
    const int j = static_cast<int>(std::lround(std::sqrt(static_cast<double>(rest))));
    if (j * j == rest) return true;
  }
  return false;
}

}  // namespace

std::vector<PixelOffset> dot_pixels(int radius_px) {
  // Pixels whose centre lies within k + 1/2 of the dot's: a^2 + b^2 <= k^2 + k.
  std::vector<PixelOffset> out;
  const int k = std::max(0, radius_px);
  for (int b = k; b >= -k; --b) {
    for (int a = -k; a <= k; ++a) {
      if (a * a + b * b <= k * k + k) out.push_back({a, b});
    }
  }
  return out;
}

StimulusLayout::StimulusLayout(Prototype prototype, LayoutOptions options)
    : prototype_(std::move(prototype)), options_(options), curve_(prototype_),
      near_curve_(TransferCurve::near_layer(prototype_)) {
  if (!has_near_layer()) return;
  near_pixel_deg_ = retina_deg_from_near_layer_mm(prototype_, prototype_.near_pixel_pitch_mm);
  // Reference ring. A ray from far-layer point u through near-layer point h
  // crosses the lens (one focal length in front of the near layer) at
  //   y = (f_l / f_m)(u - h) - h
  // in the nominal frame (both layers' axes mirrored, as for Eq. 1); for h = 0
  // this is Eq. 1's l = f_l u / f_m. The far dot behind pinhole h is therefore
  // at u = h (1 + f_m / f_l) + (f_m / f_l) y, with y on the ray from the axis
  // towards h at `reference_ring_lens_radius_mm`. (The eye's c / f_e factor of
  // Eq. 1 is left out: the ring only has to break when the eye moves.) Its
  // light through the central pinhole crosses the lens at (f_l / f_m) u, far
  // outside any pupil, as does the test dot's light through the ring's
  // pinholes: neither reaches the fovea.
  const double fl = prototype_.lens_focal_length_mm();
  const double fm = prototype_.layer_gap_mm;
  const double h_mm = near_layer_mm_from_retina_deg(prototype_, options_.reference_ring_deg);
  for (int k = 0; k < options_.reference_ring_points; ++k) {
    const double angle = 2.0 * M_PI * k / options_.reference_ring_points;
    const PixelOffset near{static_cast<int>(std::lround(h_mm * std::cos(angle) / prototype_.near_pixel_pitch_mm)),
                           static_cast<int>(std::lround(h_mm * std::sin(angle) / prototype_.near_pixel_pitch_mm))};
    const double ha = near.a * prototype_.near_pixel_pitch_mm;
    const double hb = near.b * prototype_.near_pixel_pitch_mm;
    const double h = std::hypot(ha, hb);
    const double scale = (1.0 + fm / fl) + (fm / fl) * options_.reference_ring_lens_radius_mm / h;
    const PixelOffset far{static_cast<int>(std::lround(ha * scale / prototype_.pixel_pitch_mm)),
                          static_cast<int>(std::lround(hb * scale / prototype_.pixel_pitch_mm))};
    // A ring point off either screen is left out (a small custom screen).
    if (near_x(near) < 0 || near_x(near) >= prototype_.near_width_px || near_y(near) < 0 ||
        near_y(near) >= prototype_.near_height_px || far_x(far) < 0 || far_x(far) >= prototype_.far_width_px ||
        far_y(far) < 0 || far_y(far) >= prototype_.far_height_px) {
      continue;
    }
    reference_near_.push_back(near);
    reference_far_.push_back(far);
  }
}

int StimulusLayout::ring_radius_sq_px(double ring_radius_mm) const {
  const double r_px = std::max(0.0, ring_radius_mm) / scan_pitch_mm(prototype_);
  if (r_px < 0.5) return 0;
  // The achievable lattice distance sqrt(n) nearest to r (n a sum of two
  // squares); ties go to the smaller ring.
  const int lo = std::max(1, static_cast<int>(std::floor((r_px - 1.0) * (r_px - 1.0))));
  const int hi = static_cast<int>(std::ceil((r_px + 1.0) * (r_px + 1.0)));
  int best = 0;
  double best_gap = 1e300;
  for (int n = lo; n <= hi; ++n) {
    if (!sum_of_two_squares(n)) continue;
    const double gap = std::abs(std::sqrt(static_cast<double>(n)) - r_px);
    if (gap < best_gap) {
      best_gap = gap;
      best = n;
    }
  }
  return best;
}

std::vector<PixelOffset> StimulusLayout::ring_pixels(int radius_sq_px) const {
  std::vector<PixelOffset> out;
  const int r = static_cast<int>(std::ceil(std::sqrt(static_cast<double>(radius_sq_px))));
  for (int b = r; b >= -r; --b) {
    for (int a = -r; a <= r; ++a) {
      if (a * a + b * b == radius_sq_px) out.push_back({a, b});
    }
  }
  return out;
}

double StimulusLayout::ring_radius_mm(int radius_sq_px) const {
  return std::sqrt(static_cast<double>(radius_sq_px)) * scan_pitch_mm(prototype_);
}

double StimulusLayout::near_offset_deg(PixelOffset o) const {
  const double h_mm = std::hypot(static_cast<double>(o.a), static_cast<double>(o.b)) * prototype_.near_pixel_pitch_mm;
  return retina_deg_from_near_layer_mm(prototype_, h_mm);
}

int StimulusLayout::letter_stroke_px() const {
  return std::max(1, static_cast<int>(std::lround(options_.letter_stroke_deg / near_pixel_deg_)));
}

double StimulusLayout::psf_extent_deg(double sigma_deg) const {
  return std::min(4.0 * sigma_deg, options_.psf_extent_deg);
}

bool StimulusLayout::in_letter(PixelOffset o, int orientation, int n_orientations) const {
  // The C: an annulus between 1.5 and 2.5 strokes from the centre, less a gap
  // one stroke wide opening towards orientation k (angle 360 k / n degrees,
  // 0 = to the right, counter-clockwise).
  const double stroke = letter_stroke_px();
  const double r = std::hypot(static_cast<double>(o.a), static_cast<double>(o.b));
  if (r < 1.5 * stroke || r > 2.5 * stroke) return false;
  const double angle = 2.0 * M_PI * orientation / std::max(1, n_orientations);
  const double along = o.a * std::cos(angle) + o.b * std::sin(angle);
  const double across = -o.a * std::sin(angle) + o.b * std::cos(angle);
  const bool in_gap = along > 0.0 && std::abs(across) < stroke / 2.0;
  return !in_gap;
}

std::vector<std::pair<PixelOffset, int>> StimulusLayout::psf_pattern(double beta, double sigma_deg) const {
  // Eq. 3 on the near layer, in light above black (E), the centre pixel at
  // full white. g is the normalised Gaussian in visual degrees, its mass in a
  // pixel g(x) dA (dA = the axis pixel's solid angle); the centre pixel holds
  // the box p and the Gaussian's mass within a disk of the pixel's area.
  beta = std::clamp(beta, 0.0, 1.0);
  const double sigma = std::max(sigma_deg, 1e-3);
  const double d_deg = near_pixel_deg_;
  const double area = d_deg * d_deg;
  const double r_eq = d_deg / std::sqrt(M_PI);
  const double g0 = 1.0 - std::exp(-r_eq * r_eq / (2.0 * sigma * sigma));
  const double black = near_curve_.black_level();
  const double scale = (1.0 - black) / (beta * g0 + 1.0 - beta);
  std::vector<std::pair<PixelOffset, int>> out;
  for (const PixelOffset& o : psf_offsets(psf_extent_deg(sigma))) {
    if (o.a == 0 && o.b == 0) {
      out.push_back({o, near_curve_.max_code()});
      continue;
    }
    const double theta = near_offset_deg(o);
    const double g = std::exp(-theta * theta / (2.0 * sigma * sigma)) / (2.0 * M_PI * sigma * sigma) * area;
    out.push_back({o, near_curve_.nearest_code(black + scale * beta * g)});
  }
  return out;
}

std::vector<PixelOffset> StimulusLayout::psf_offsets(double extent_deg) const {
  const int r_px = static_cast<int>(std::ceil(extent_deg / near_pixel_deg_)) + 1;
  std::vector<PixelOffset> out{{0, 0}};
  for (int b = r_px; b >= -r_px; --b) {
    for (int a = -r_px; a <= r_px; ++a) {
      if ((a != 0 || b != 0) && near_offset_deg({a, b}) <= extent_deg) out.push_back({a, b});
    }
  }
  return out;
}

std::vector<std::pair<PixelOffset, int>> StimulusLayout::psf_codes_in(const LayerImage& near) const {
  std::vector<std::pair<PixelOffset, int>> out;
  for (const PixelOffset& o : psf_offsets(options_.psf_extent_deg)) out.push_back({o, near.at(near_x(o), near_y(o))});
  return out;
}

PsfShown StimulusLayout::psf_shown_from_codes(const std::vector<std::pair<PixelOffset, int>>& codes) const {
  // The inverse of psf_pattern by moments, on the light really drawn:
  // a 2-D Gaussian has E[theta^2] = 2 sigma^2, and the halo (all but the
  // centre pixel) holds beta (1 - g0) of the light.
  const double black = near_curve_.black_level();
  const double d_deg = near_pixel_deg_;
  const double floor_deg = d_deg / 2.0;
  double centre = 0.0, m0 = 0.0, m2 = 0.0;
  for (const auto& [o, code] : codes) {
    const double e = near_curve_.luminance_rel(code) - black;
    if (o.a == 0 && o.b == 0) {
      centre = e;
      continue;
    }
    if (e <= 0.0) continue;
    const double theta = near_offset_deg(o);
    m0 += e;
    m2 += e * theta * theta;
  }
  PsfShown s;
  if (!(m0 > 0.0) || !(centre + m0 > 0.0)) {
    s.beta = 0.0;
    s.sigma_deg = floor_deg;
    return s;
  }
  s.sigma_deg = std::max(floor_deg, std::sqrt(m2 / (2.0 * m0)));
  const double r_eq = d_deg / std::sqrt(M_PI);
  const double g0 = 1.0 - std::exp(-r_eq * r_eq / (2.0 * s.sigma_deg * s.sigma_deg));
  s.beta = std::clamp(m0 / (centre + m0) / (1.0 - g0), 0.0, 1.0);
  return s;
}

Presented StimulusLayout::shown(const Stimulus& s) const { return shown_with(s, nullptr); }

Presented StimulusLayout::shown_with(const Stimulus& s, const std::vector<std::pair<PixelOffset, int>>* pattern) const {
  Presented p;
  Stimulus& o = p.stimulus;
  o.task = s.task;
  auto level = [&](double l) { return curve_.nearest_level(l); };
  switch (s.task) {
    case Task::kPupil:
      o.ring_radius_mm = ring_radius_mm(ring_radius_sq_px(s.ring_radius_mm));
      o.luminance_rel = level(s.luminance_rel);
      break;
    case Task::kScan:
      o.cell = s.cell;
      o.dot_radius_px = s.dot_radius_px;
      o.luminance_rel = level(s.luminance_rel);
      o.dwell_s = s.dwell_s;
      o.catch_trial = s.catch_trial;  // why it is asked, not what is drawn: passed on
      break;
    case Task::kBrightness:
      o.cell = s.cell;
      o.dot_radius_px = s.dot_radius_px;
      o.luminance_rel = level(s.luminance_rel);
      o.reference_cell = s.reference_cell;
      o.reference_luminance_rel = level(s.reference_luminance_rel);
      break;
    case Task::kContrast: {
      o.cell = s.cell;
      o.dot_radius_px = s.dot_radius_px;
      o.luminance_rel = level(s.luminance_rel);
      // A C darker than the window's full white by the contrast, to the
      // levels the layer can show; an invisible C has no orientation.
      const int letter = near_curve_.nearest_code(1.0 - std::clamp(s.contrast, 0.0, 1.0));
      o.contrast = 1.0 - near_curve_.luminance_rel(letter);
      o.n_orientations = s.n_orientations;
      o.orientation = letter == near_curve_.max_code() ? 0 : s.orientation;
      o.contrast_target = s.contrast_target;  // what it measures, not what is drawn: passed on
      break;
    }
    case Task::kPsf: {
      o.cell = s.cell;
      o.dot_radius_px = s.dot_radius_px;
      o.luminance_rel = level(s.luminance_rel);
      o.reference_cell = s.reference_cell;
      o.reference_luminance_rel = level(s.reference_luminance_rel);
      const PsfShown m =
          psf_shown_from_codes(pattern ? *pattern : psf_pattern(s.model_beta, s.model_sigma_deg));
      o.model_beta = m.beta;
      o.model_sigma_deg = m.sigma_deg;
      break;
    }
  }
  place_beams(p);
  return p;
}

void StimulusLayout::place_beams(Presented& p) const {
  p.lens_xy_mm = lens_from_pixel_mm(prototype_, p.stimulus.cell);
  p.reference_lens_xy_mm = lens_from_pixel_mm(prototype_, p.stimulus.reference_cell);
  p.beam_radius_mm = beam_radius_mm(prototype_, p.stimulus.dot_radius_px);
  p.reference_beam_radius_mm = beam_radius_mm(prototype_, 0);
}

void StimulusLayout::draw_dot(LayerImage& far, Cell cell, int radius_px, int code) const {
  for (const PixelOffset& d : dot_pixels(radius_px)) {
    const PixelOffset o{cell.i + d.a, cell.j + d.b};
    const int x = far_x(o), y = far_y(o);
    CATRA_CHECK(far.contains(x, y), "a dot at cell (" + std::to_string(cell.i) + ", " + std::to_string(cell.j) +
                                        ") lies off the far layer of prototype " + prototype_.name);
    far.at(x, y) = static_cast<std::uint16_t>(code);
  }
}

void StimulusLayout::draw_reference(FrameSlice& slice) const {
  if (!slice.near) return;
  const auto white = static_cast<std::uint16_t>(curve_.max_code());
  for (std::size_t k = 0; k < reference_near_.size(); ++k) {
    slice.near->at(near_x(reference_near_[k]), near_y(reference_near_[k])) = white;
    slice.far.at(far_x(reference_far_[k]), far_y(reference_far_[k])) = white;
  }
}

FrameSlice StimulusLayout::blank_slice() const {
  FrameSlice slice;
  slice.far = LayerImage(prototype_.far_width_px, prototype_.far_height_px);
  if (has_near_layer()) slice.near = LayerImage(prototype_.near_width_px, prototype_.near_height_px);
  draw_reference(slice);
  return slice;
}

FrameSet StimulusLayout::frames(const Stimulus& asked, Presented* shown_out) const {
  std::vector<std::pair<PixelOffset, int>> pattern;
  if (asked.task == Task::kPsf) pattern = psf_pattern(asked.model_beta, asked.model_sigma_deg);
  const Presented shown_p = shown_with(asked, asked.task == Task::kPsf ? &pattern : nullptr);
  if (shown_out) *shown_out = shown_p;
  const Stimulus& s = shown_p.stimulus;
  FrameSet f;
  f.bit_depth = prototype_.bit_depth;
  f.task = s.task;
  f.n_choices = s.task == Task::kContrast ? s.n_orientations : 2;
  f.slice_s = options_.slice_s;
  f.hold_s = s.task == Task::kScan ? s.dwell_s : 0.0;
  const auto white = static_cast<std::uint16_t>(curve_.max_code());
  auto code = [&](double l) { return curve_.nearest_code(l); };
  auto pinhole = [&](FrameSlice& slice) {
    if (slice.near) slice.near->at(near_x({0, 0}), near_y({0, 0})) = white;
  };

  switch (s.task) {
    case Task::kPupil: {
      FrameSlice slice = blank_slice();
      const int c = code(s.luminance_rel);
      for (const PixelOffset& o : ring_pixels(ring_radius_sq_px(asked.ring_radius_mm))) {
        CATRA_CHECK(slice.far.contains(far_x(o), far_y(o)), "the pupil ring runs off the far layer");
        slice.far.at(far_x(o), far_y(o)) = static_cast<std::uint16_t>(c);
      }
      pinhole(slice);
      f.slices.push_back(std::move(slice));
      break;
    }
    case Task::kScan: {
      FrameSlice slice = blank_slice();
      draw_dot(slice.far, s.cell, s.dot_radius_px, code(s.luminance_rel));
      pinhole(slice);
      f.slices.push_back(std::move(slice));
      break;
    }
    case Task::kBrightness:
    case Task::kPsf: {
      FrameSlice test = blank_slice();
      draw_dot(test.far, s.cell, s.dot_radius_px, code(s.luminance_rel));
      pinhole(test);
      FrameSlice reference = blank_slice();
      draw_dot(reference.far, s.reference_cell, 0, code(s.reference_luminance_rel));
      if (s.task == Task::kBrightness) {
        pinhole(reference);
      } else {
        for (const auto& [o, c] : pattern) {
          CATRA_CHECK(reference.near->contains(near_x(o), near_y(o)), "the PSF model pattern runs off the near layer");
          reference.near->at(near_x(o), near_y(o)) = static_cast<std::uint16_t>(c);
        }
      }
      f.slices.push_back(std::move(test));
      f.slices.push_back(std::move(reference));
      f.slices.push_back(blank_slice());
      break;
    }
    case Task::kContrast: {
      FrameSlice slice = blank_slice();
      draw_dot(slice.far, s.cell, s.dot_radius_px, code(s.luminance_rel));
      const int half = letter_window_half_px();
      const auto letter = static_cast<std::uint16_t>(near_curve_.nearest_code(1.0 - std::clamp(asked.contrast, 0.0, 1.0)));
      for (int b = half; b >= -half; --b) {
        for (int a = -half; a <= half; ++a) {
          const PixelOffset o{a, b};
          slice.near->at(near_x(o), near_y(o)) = in_letter(o, s.orientation, s.n_orientations) ? letter : white;
        }
      }
      f.slices.push_back(std::move(slice));
      break;
    }
  }
  CATRA_CHECK(f.slices.size() == slice_count(s.task), "a task's frames have slice_count slices");
  return f;
}

}  // namespace catra
