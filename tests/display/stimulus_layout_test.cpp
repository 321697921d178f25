// The frames of each stimulus kind on each prototype: pixels where the
// geometry puts them, codes the transfer curve gives, and a decoder that reads
// back exactly what the direct display reports.
#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "display/layout/frame_decoder.h"
#include "display/layout/stimulus_layout.h"
#include "engine/optics/geometry.h"
#include "engine/session/trial_json.h"

namespace catra {
namespace {

Prototype proto(const char* name) { return *builtin_prototype(name); }

std::string json(const Presented& p) { return presented_to_json(p).dump(); }

// Lit far pixels (x, y) other than the reference ring's.
std::vector<std::pair<int, int>> lit_far(const StimulusLayout& layout, const LayerImage& far) {
  std::vector<std::pair<int, int>> out;
  for (int y = 0; y < far.height_px; ++y)
    for (int x = 0; x < far.width_px; ++x) {
      if (far.at(x, y) == 0) continue;
      bool reference = false;
      for (const PixelOffset& r : layout.reference_far_pixels())
        reference |= layout.far_x(r) == x && layout.far_y(r) == y;
      if (!reference) out.push_back({x, y});
    }
  return out;
}

TEST(StimulusLayout, ScanDotSitsOnThePixelOfItsCellWithTheCurvesCode) {
  for (const char* name : {"phone", "dlp_mask", "dual_lcd"}) {
    const Prototype p = proto(name);
    const StimulusLayout layout(p);
    Stimulus s;
    s.task = Task::kScan;
    s.cell = Cell{3, -2};
    s.luminance_rel = 0.5;
    const FrameSet f = layout.frames(s);
    ASSERT_EQ(f.slices.size(), 1u);
    // Cell (i, j) is far pixel (w/2 + i, h/2 - j): x right, y down.
    const auto lit = lit_far(layout, f.slices[0].far);
    ASSERT_EQ(lit.size(), 1u) << name;
    EXPECT_EQ(lit[0].first, p.far_width_px / 2 + 3);
    EXPECT_EQ(lit[0].second, p.far_height_px / 2 + 2);
    const TransferCurve curve(p);
    EXPECT_EQ(f.slices[0].far.at(lit[0].first, lit[0].second), curve.nearest_code(0.5));
    EXPECT_EQ(f.hold_s, s.dwell_s);
    // The pinhole mask prototypes have no programmable near layer.
    EXPECT_EQ(f.slices[0].near.has_value(), std::string(name) == "dual_lcd");
  }
}

TEST(StimulusLayout, WideDotIsTheDiskOfItsBeam) {
  const StimulusLayout layout(proto("phone"));
  Stimulus s;
  s.task = Task::kScan;
  s.dot_radius_px = 2;
  const FrameSet f = layout.frames(s);
  // Pixels within k + 1/2 = 2.5 of the centre: 21 of them (5 x 5 less the corners).
  EXPECT_EQ(lit_far(layout, f.slices[0].far).size(), 21u);
}

TEST(StimulusLayout, PupilRingTakesTheNearestAchievableLatticeRadius) {
  for (const char* name : {"phone", "dlp_mask", "dual_lcd"}) {
    const Prototype p = proto(name);
    const StimulusLayout layout(p);
    const double pitch = scan_pitch_mm(p);
    for (double r = 0.3; r < 4.5; r += 0.173) {
      Stimulus s;
      s.task = Task::kPupil;
      s.ring_radius_mm = r;
      const Presented shown = layout.shown(s);
      const int n = layout.ring_radius_sq_px(r);
      EXPECT_DOUBLE_EQ(shown.stimulus.ring_radius_mm, std::sqrt(double(n)) * pitch);
      // Within half a pitch of the asked radius (integers n = i^2 + 0^2 alone
      // give that), and at least the four beams of the lattice's symmetry.
      EXPECT_LE(std::abs(shown.stimulus.ring_radius_mm - r), pitch / 2 + 1e-12) << name << " r " << r;
      const auto lit = lit_far(layout, layout.frames(s).slices[0].far);
      if (n > 0) {
        EXPECT_GE(lit.size(), 4u);
      }
      for (const auto& [x, y] : lit) {
        const double dx = x - p.far_width_px / 2, dy = p.far_height_px / 2 - y;
        EXPECT_EQ(dx * dx + dy * dy, n);
      }
    }
  }
}

TEST(StimulusLayout, PairedStimuliAlternateTestReferenceAndADarkGap) {
  const StimulusLayout layout(proto("phone"));
  Stimulus s;
  s.task = Task::kBrightness;
  s.cell = Cell{1, 1};
  s.reference_cell = Cell{-4, 0};
  s.luminance_rel = 1.0;
  s.reference_luminance_rel = 0.8;
  const FrameSet f = layout.frames(s);
  ASSERT_EQ(f.slices.size(), 3u);
  const LayerImage& test = f.slices[0].far;
  const LayerImage& reference = f.slices[1].far;
  const int cx = 120, cy = 200;  // the Behold II's 240 x 400 axis pixel
  EXPECT_EQ(test.at(cx + 1, cy - 1), 255);
  EXPECT_EQ(reference.at(cx - 4, cy), layout.curve().nearest_code(0.8));
  EXPECT_EQ(lit_far(layout, f.slices[2].far).size(), 0u);
  EXPECT_DOUBLE_EQ(f.slice_s, 0.25);
}

TEST(StimulusLayout, LandoltCIsSizedInDegreesByEq2) {
  const Prototype p = proto("dual_lcd");
  const StimulusLayout layout(p);
  // 0.28 mm near pixels one focal length (50 mm) from the eye: atan(0.28 / 50).
  EXPECT_NEAR(layout.near_pixel_deg(), std::atan(0.28 / 50.0) * 180.0 / M_PI, 1e-9);
  // A 0.5-degree stroke is 1.56 pixels: drawn as 2, the letter 10 pixels = 3.2 degrees.
  EXPECT_EQ(layout.letter_stroke_px(), 2);
  Stimulus s;
  s.task = Task::kContrast;
  s.contrast = 0.4;
  s.orientation = 1;  // opening up
  const FrameSet f = layout.frames(s);
  const LayerImage& near = *f.slices[0].near;
  const int cx = 640, cy = 512;
  const int letter = layout.curve().nearest_code(0.6);
  EXPECT_EQ(near.at(cx + 4, cy), letter);   // right stroke
  EXPECT_EQ(near.at(cx - 4, cy), letter);   // left stroke
  EXPECT_EQ(near.at(cx, cy + 4), letter);   // bottom stroke (y down)
  EXPECT_EQ(near.at(cx, cy - 4), 255);      // the gap, at the top
  EXPECT_EQ(near.at(cx, cy), 255);          // the window's white inside
  EXPECT_EQ(near.at(cx + 20, cy), 0);       // opaque outside the window
}

TEST(StimulusLayout, PsfPatternShowsParametersNearTheAskedOnes) {
  const StimulusLayout layout(proto("dual_lcd"));
  // Well inside what 0.32-degree pixels and 8 bits can draw.
  const PsfShown m = layout.psf_shown_from_codes(layout.psf_pattern(0.6, 2.0));
  EXPECT_NEAR(m.sigma_deg, 2.0, 0.2);
  EXPECT_NEAR(m.beta, 0.6, 0.1);
  // No halo: beta 0 and the floor of half a pixel.
  const PsfShown none = layout.psf_shown_from_codes(layout.psf_pattern(0.0, 2.0));
  EXPECT_EQ(none.beta, 0.0);
  EXPECT_DOUBLE_EQ(none.sigma_deg, layout.near_pixel_deg() / 2);
}

TEST(StimulusLayout, ReferenceRingBeamsCrossTheLensAtTheirRadiusAndStrayLightMissesThePupil) {
  const Prototype p = proto("dual_lcd");
  const StimulusLayout layout(p);
  ASSERT_EQ(layout.reference_near_pixels().size(), 12u);
  const double m = p.magnification();  // f_l / f_m
  for (std::size_t k = 0; k < 12; ++k) {
    const PixelOffset hn = layout.reference_near_pixels()[k];
    const PixelOffset uf = layout.reference_far_pixels()[k];
    const double hx = hn.a * p.near_pixel_pitch_mm, hy = hn.b * p.near_pixel_pitch_mm;
    const double ux = uf.a * p.pixel_pitch_mm, uy = uf.b * p.pixel_pitch_mm;
    // y = (f_l / f_m)(u - h) - h: within a far pixel's reach of 1.5 mm.
    const double y = std::hypot(m * (ux - hx) - hx, m * (uy - hy) - hy);
    EXPECT_NEAR(y, 1.5, m * p.pixel_pitch_mm) << k;
    // Through the central pinhole the same dot lands far outside the pupil.
    EXPECT_GT(m * std::hypot(ux, uy), 20.0);
    // At 20 degrees of visual angle (Eq. 2).
    EXPECT_NEAR(layout.near_offset_deg(hn), 20.0, layout.near_pixel_deg());
  }
}

// Many random stimuli of every kind the prototype runs: the frames decode to
// exactly the Presented of the direct display.
TEST(FrameDecoder, DecodesExactlyWhatTheDirectDisplayReports) {
  std::mt19937 rng(20261214);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  for (const char* name : {"phone", "dlp_mask", "dual_lcd"}) {
    const Prototype p = proto(name);
    const StimulusLayout layout(p);
    const int span = std::max(2, static_cast<int>(3.5 / scan_pitch_mm(p)));
    std::uniform_int_distribution<int> cell(-span, span);
    for (int trial = 0; trial < 60; ++trial) {
      for (Task task : p.tests) {
        Stimulus s;
        s.task = task;
        s.cell = Cell{cell(rng), cell(rng)};
        s.reference_cell = Cell{cell(rng), cell(rng)};
        if (s.reference_cell == s.cell) s.reference_cell.i += 1;
        s.dot_radius_px = trial % 7 == 0 ? 1 + trial % 3 : 0;
        s.luminance_rel = 0.05 + 0.95 * u01(rng);
        s.reference_luminance_rel = 0.05 + 0.95 * u01(rng);
        s.ring_radius_mm = 4.0 * u01(rng);
        s.dwell_s = trial % 2 ? 0.5 : 1.5;
        s.contrast = trial % 11 == 0 ? 0.0 : u01(rng);
        s.n_orientations = trial % 2 ? 4 : 8;
        s.orientation = trial % s.n_orientations;
        s.model_beta = trial % 13 == 0 ? 0.0 : u01(rng);
        s.model_sigma_deg = 0.2 + 4.0 * u01(rng);
        const FrameSet f = layout.frames(s);
        auto decoded = decode_frames(layout, f);
        ASSERT_TRUE(decoded.ok()) << name << " " << task_name(task) << ": " << decoded.error().message;
        ASSERT_EQ(json(decoded.value()), json(layout.shown(s))) << name << " " << task_name(task);
      }
    }
  }
}

TEST(FrameDecoder, RefusesFramesThatShowSomethingElse) {
  const StimulusLayout layout(proto("phone"));
  Stimulus s;
  s.task = Task::kScan;
  FrameSet f = layout.frames(s);
  f.slices[0].far.at(10, 10) = 255;  // a second dot
  EXPECT_FALSE(decode_frames(layout, f).ok());
  f = layout.frames(s);
  f.slices[0].far.codes.assign(f.slices[0].far.codes.size(), 0);
  auto none = decode_frames(layout, f);
  ASSERT_FALSE(none.ok());
  EXPECT_NE(none.error().message.find("no far-layer dot"), std::string::npos);
  f.slices.clear();
  EXPECT_FALSE(decode_frames(layout, f).ok());
}

}  // namespace
}  // namespace catra

namespace catra {
namespace {

// A near layer calibrated apart draws the C and the PSF model in its own codes,
// and the decoder reads them with the same curve.
TEST(StimulusLayout, NearLayerPatternsUseTheNearLayersCurve) {
  Prototype p = *builtin_prototype("dual_lcd");
  p.near_curve = Prototype::NearCurve{200.0, 1.0, {}};  // linear, black at 1/200
  const StimulusLayout layout(p);
  Stimulus s = Stimulus{};
  s.task = Task::kContrast;
  s.contrast = 0.3;
  const Presented shown = layout.shown(s);
  const TransferCurve near = TransferCurve::near_layer(p);
  EXPECT_DOUBLE_EQ(shown.stimulus.contrast, 1.0 - near.luminance_rel(near.nearest_code(0.7)));
  EXPECT_NE(near.nearest_code(0.7), TransferCurve(p).nearest_code(0.7));
  for (Task task : {Task::kContrast, Task::kPsf}) {
    s.task = task;
    s.model_beta = 0.4;
    s.model_sigma_deg = 1.5;
    auto decoded = decode_frames(layout, layout.frames(s));
    ASSERT_TRUE(decoded.ok()) << decoded.error().message;
    EXPECT_EQ(presented_to_json(decoded.value()).dump(), presented_to_json(layout.shown(s)).dump()) << task_name(task);
  }
}

}  // namespace
}  // namespace catra
