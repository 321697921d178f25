// The direct-mode display: the Presented carries what the layer could show.
#include <cmath>

#include <gtest/gtest.h>

#include "display/layout/direct_display.h"
#include "engine/optics/geometry.h"
#include "engine/optics/transfer_curve.h"

namespace catra {
namespace {

TEST(DirectDisplay, QuantisesLuminanceToTheLayersLevels) {
  const Prototype p = *builtin_prototype("phone");
  DirectDisplay display(p);
  const TransferCurve curve(p);
  Stimulus s;
  s.task = Task::kBrightness;
  s.cell = Cell{3, -1};
  s.reference_cell = Cell{-5, 2};
  s.luminance_rel = 0.6180339;
  s.reference_luminance_rel = 0.0001;  // below black: the black level
  const Presented shown = display.present(s);
  EXPECT_EQ(shown.stimulus.luminance_rel, curve.luminance_rel(curve.nearest_code(0.6180339)));
  EXPECT_NE(shown.stimulus.luminance_rel, 0.6180339);
  EXPECT_DOUBLE_EQ(shown.stimulus.reference_luminance_rel, 1.0 / 300.0);
  // The lens positions are those of the lit pixels (Eq. 1).
  EXPECT_EQ(shown.lens_xy_mm, lens_from_pixel_mm(p, Cell{3, -1}));
  EXPECT_EQ(shown.reference_lens_xy_mm, lens_from_pixel_mm(p, Cell{-5, 2}));
  EXPECT_DOUBLE_EQ(shown.beam_radius_mm, beam_radius_mm(p, 0));
}

TEST(DirectDisplay, WideDotsAndContrastLevels) {
  const Prototype p = *builtin_prototype("dual_lcd");
  DirectDisplay display(p);
  Stimulus s;
  s.task = Task::kContrast;
  s.dot_radius_px = 2;
  s.contrast = 0.0123;
  const Presented shown = display.present(s);
  EXPECT_DOUBLE_EQ(shown.beam_radius_mm, beam_radius_mm(p, 2));
  // A dark C on white: the shown contrast is 1 - a level of the near layer.
  const TransferCurve curve(p);
  EXPECT_DOUBLE_EQ(shown.stimulus.contrast, 1.0 - curve.nearest_level(1.0 - 0.0123));
  EXPECT_NEAR(shown.stimulus.contrast, 0.0123, 0.005);
}

}  // namespace
}  // namespace catra
