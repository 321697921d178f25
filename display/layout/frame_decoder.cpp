#include "display/layout/frame_decoder.h"

#include <algorithm>
#include <cmath>
#include <set>
#include <string>


namespace catra {

namespace {

struct LitPixel {
  PixelOffset offset;
  int code = 0;
};

std::string slice_name(int k) { return "slice " + std::to_string(k); }

// Lit far-layer pixels, less the reference ring's dots.
std::vector<LitPixel> far_lit(const StimulusLayout& layout, const LayerImage& far) {
  const std::set<PixelOffset> reference(layout.reference_far_pixels().begin(), layout.reference_far_pixels().end());
  std::vector<LitPixel> out;
  for (int y = 0; y < far.height_px; ++y) {
    for (int x = 0; x < far.width_px; ++x) {
      if (far.at(x, y) == 0) continue;
      const PixelOffset o = layout.far_offset(x, y);
      if (reference.count(o)) continue;
      out.push_back({o, far.at(x, y)});
    }
  }
  return out;
}

struct Dot {
  Cell cell;
  int radius_px = 0;
  int code = 0;
};

// One dot: a disk of pixels (dot_pixels) of one code.
Result<Dot> one_dot(const std::vector<LitPixel>& lit, const std::string& where) {
  if (lit.empty()) return Error{where + ": no far-layer dot is lit"};
  long sa = 0, sb = 0;
  for (const LitPixel& p : lit) {
    sa += p.offset.a;
    sb += p.offset.b;
    if (p.code != lit.front().code) return Error{where + ": the far-layer dot has more than one code"};
  }
  const long n = static_cast<long>(lit.size());
  if (sa % n != 0 || sb % n != 0) return Error{where + ": the lit far-layer pixels are not one round dot"};
  Dot d;
  d.cell = Cell{static_cast<int>(sa / n), static_cast<int>(sb / n)};
  d.code = lit.front().code;
  for (const LitPixel& p : lit) d.radius_px = std::max(d.radius_px, std::abs(p.offset.a - d.cell.i));
  std::set<PixelOffset> want;
  for (const PixelOffset& o : dot_pixels(d.radius_px)) want.insert({d.cell.i + o.a, d.cell.j + o.b});
  std::set<PixelOffset> got;
  for (const LitPixel& p : lit) got.insert(p.offset);
  if (want != got) return Error{where + ": the lit far-layer pixels are not one round dot"};
  return d;
}

// The test dot as the stimulus's cell, size and luminance.
void take_test_dot(Stimulus& o, const Dot& d, const TransferCurve& curve) {
  o.cell = d.cell;
  o.dot_radius_px = d.radius_px;
  o.luminance_rel = curve.luminance_rel(d.code);
}

Status expect_pinhole(const StimulusLayout& layout, const FrameSlice& slice, const std::string& where) {
  if (!slice.near) return {};
  const LayerImage& near = *slice.near;
  const std::set<PixelOffset> reference(layout.reference_near_pixels().begin(), layout.reference_near_pixels().end());
  const int white = layout.curve().max_code();
  for (int y = 0; y < near.height_px; ++y) {
    for (int x = 0; x < near.width_px; ++x) {
      const PixelOffset o = layout.near_offset(x, y);
      if (reference.count(o)) continue;
      const bool centre = o.a == 0 && o.b == 0;
      if (centre && near.at(x, y) != white) return Error{where + ": the near layer's pinhole is not open"};
      if (!centre && near.at(x, y) != 0) return Error{where + ": the near layer shows more than the pinhole"};
    }
  }
  return {};
}

}  // namespace

Result<Presented> decode_frames(const StimulusLayout& layout, const FrameSet& f) {
  const Prototype& proto = layout.prototype();
  const TransferCurve& curve = layout.curve();
  const std::size_t want_slices = StimulusLayout::slice_count(f.task);
  if (f.slices.size() != want_slices) {
    return Error{std::string("a ") + task_name(f.task) + " stimulus has " + std::to_string(want_slices) +
                 " slices, the captured frames " + std::to_string(f.slices.size())};
  }
  for (const FrameSlice& s : f.slices) {
    if (s.far.width_px != proto.far_width_px || s.far.height_px != proto.far_height_px) {
      return Error{"a captured far-layer frame is " + std::to_string(s.far.width_px) + " x " +
                   std::to_string(s.far.height_px) + " pixels, the prototype's " + std::to_string(proto.far_width_px) +
                   " x " + std::to_string(proto.far_height_px)};
    }
    if (s.near.has_value() != layout.has_near_layer()) return Error{"the captured frames' near layer does not match the prototype"};
  }

  Presented p;
  Stimulus& o = p.stimulus;
  o.task = f.task;
  switch (f.task) {
    case Task::kPupil: {
      const std::vector<LitPixel> lit = far_lit(layout, f.slices[0].far);
      if (lit.empty()) return Error{"pupil: no ring is lit"};
      const int n = lit.front().offset.a * lit.front().offset.a + lit.front().offset.b * lit.front().offset.b;
      for (const LitPixel& px : lit) {
        if (px.offset.a * px.offset.a + px.offset.b * px.offset.b != n || px.code != lit.front().code) {
          return Error{"pupil: the lit pixels are not one ring of one code"};
        }
      }
      if (lit.size() != layout.ring_pixels(n).size()) return Error{"pupil: the ring has pixels missing"};
      o.ring_radius_mm = layout.ring_radius_mm(n);
      o.luminance_rel = curve.luminance_rel(lit.front().code);
      CATRA_TRY(expect_pinhole(layout, f.slices[0], "pupil"));
      break;
    }
    case Task::kScan: {
      auto d = one_dot(far_lit(layout, f.slices[0].far), "scan");
      CATRA_TRY(d);
      take_test_dot(o, d.value(), curve);
      o.dwell_s = f.hold_s;
      CATRA_TRY(expect_pinhole(layout, f.slices[0], "scan"));
      break;
    }
    case Task::kBrightness:
    case Task::kPsf: {
      const std::string task = task_name(f.task);
      auto test = one_dot(far_lit(layout, f.slices[0].far), task + " " + slice_name(0));
      CATRA_TRY(test);
      auto reference = one_dot(far_lit(layout, f.slices[1].far), task + " " + slice_name(1));
      CATRA_TRY(reference);
      if (reference.value().radius_px != 0) return Error{task + ": the reference dot is not one pixel"};
      if (!far_lit(layout, f.slices[2].far).empty()) return Error{task + ": the gap slice is not dark"};
      take_test_dot(o, test.value(), curve);
      o.reference_cell = reference.value().cell;
      o.reference_luminance_rel = curve.luminance_rel(reference.value().code);
      CATRA_TRY(expect_pinhole(layout, f.slices[0], task + " " + slice_name(0)));
      if (f.task == Task::kBrightness) {
        CATRA_TRY(expect_pinhole(layout, f.slices[1], task + " " + slice_name(1)));
      } else {
        // The model pattern: every near pixel out to the widest extent.
        const std::vector<std::pair<PixelOffset, int>> codes = layout.psf_codes_in(*f.slices[1].near);
        const PsfShown m = layout.psf_shown_from_codes(codes);
        o.model_beta = m.beta;
        o.model_sigma_deg = m.sigma_deg;
      }
      break;
    }
    case Task::kContrast: {
      auto d = one_dot(far_lit(layout, f.slices[0].far), "contrast");
      CATRA_TRY(d);
      take_test_dot(o, d.value(), curve);
      if (!f.slices[0].near) return Error{"contrast: no near layer to draw the Landolt C on"};
      const LayerImage& near = *f.slices[0].near;
      const int white = curve.max_code();
      const int half = layout.letter_window_half_px();
      // The letter: the window's pixels darker than its white.
      int letter_code = white;
      long sa = 0, sb = 0, count = 0;
      for (int b = half; b >= -half; --b) {
        for (int a = -half; a <= half; ++a) {
          const int c = near.at(layout.near_x({a, b}), layout.near_y({a, b}));
          if (c == white) continue;
          if (count > 0 && c != letter_code) return Error{"contrast: the Landolt C has more than one code"};
          letter_code = c;
          sa += a;
          sb += b;
          ++count;
        }
      }
      o.n_orientations = f.n_choices;
      o.contrast = 1.0 - layout.near_curve().luminance_rel(letter_code);
      if (count > 0) {
        // The gap is where the letter is not: the opening points away from
        // the letter's centroid.
        int best = 0;
        double best_dot = -1e300;
        for (int k = 0; k < f.n_choices; ++k) {
          const double angle = 2.0 * M_PI * k / f.n_choices;
          const double dot = -(sa * std::cos(angle) + sb * std::sin(angle));
          if (dot > best_dot + 1e-9) {
            best_dot = dot;
            best = k;
          }
        }
        o.orientation = best;
      }
      break;
    }
  }
  layout.place_beams(p);
  return p;
}

}  // namespace catra
