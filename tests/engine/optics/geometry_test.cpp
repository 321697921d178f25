// Optics of the prototypes (prototypes.md): the spec table's pitches and beam
// radii, Eq. 1 both ways, Eq. 2, the cell lattice, and what each can run.
#include <cmath>

#include <gtest/gtest.h>

#include "engine/optics/geometry.h"
#include "engine/optics/prototype.h"
#include "engine/optics/transfer_curve.h"
#include "engine/procedures/strategy.h"

namespace catra {
namespace {

Prototype builtin(const char* name) { return *builtin_prototype(name); }

TEST(Optics, PitchesOfTheSpecTable) {
  // "pitch, computed" row of prototypes.md.
  EXPECT_NEAR(scan_pitch_mm(builtin("phone")), 0.138, 0.0005);
  EXPECT_NEAR(scan_pitch_mm(builtin("dlp_mask")), 0.047, 0.0005);
  EXPECT_NEAR(scan_pitch_mm(builtin("dual_lcd")), 0.571, 0.0005);
}

TEST(Optics, BeamRadiiOfTheSpecTable) {
  EXPECT_NEAR(beam_radius_mm(builtin("phone")), 0.0705, 0.00005);
  EXPECT_NEAR(beam_radius_mm(builtin("dlp_mask")), 0.024, 0.0005);
  EXPECT_NEAR(beam_radius_mm(builtin("dual_lcd")), 0.292, 0.0005);
  // A dot of radius k pixels: (k + 1/2) p f_l / f_m.
  const Prototype p = builtin("phone");
  EXPECT_NEAR(beam_radius_mm(p, 3), 3.5 * 0.141, 1e-12);
}

TEST(Optics, MeasuredBeamRadiusOverridesTheIdealPinhole) {
  Prototype p = builtin("dlp_mask");
  p.beam_radius_mm_override = 0.4;
  EXPECT_DOUBLE_EQ(beam_radius_mm(p, 0), 0.4);
  EXPECT_NEAR(beam_radius_mm(p, 1), 0.4 + 0.0625 * 62.5 / 81.0, 1e-12);
}

TEST(Optics, EquationOneMatchesItsDerivation) {
  // v = l - c tan(alpha), l = f_l u / f_m, tan(alpha) = l / f_e.
  const Prototype p = builtin("dual_lcd");
  const double u = 1.7, c = 3.6, fe = 22.5;
  const double l = 50.0 * u / 24.0;
  const glm::dvec2 v = lens_from_far_layer_mm(p, {u, -u}, c, fe);
  EXPECT_NEAR(v.x, l - c * l / fe, 1e-12);
  EXPECT_NEAR(v.y, -(l - c * l / fe), 1e-12);
}

TEST(Optics, FarLayerToLensAndBackRoundTrips) {
  for (const std::string& name : builtin_prototype_names()) {
    const Prototype p = builtin(name.c_str());
    for (double c : {0.5, 3.6}) {
      for (double fe : {24.0, 21.0}) {
        const glm::dvec2 u(0.731, -2.25);
        const glm::dvec2 back = far_layer_from_lens_mm(p, lens_from_far_layer_mm(p, u, c, fe), c, fe);
        EXPECT_NEAR(back.x, u.x, 1e-12);
        EXPECT_NEAR(back.y, u.y, 1e-12);
      }
    }
  }
}

TEST(Optics, PixelToLensToPixelRoundTrips) {
  for (const std::string& name : builtin_prototype_names()) {
    const Prototype p = builtin(name.c_str());
    for (int i = -40; i <= 40; i += 3) {
      for (int j = -40; j <= 40; j += 7) {
        const Cell back = pixel_from_lens(p, lens_from_pixel_mm(p, Cell{i, j}));
        EXPECT_EQ(back, (Cell{i, j})) << name;
      }
    }
    // A lens position between pixels goes to the nearest one.
    const double pitch = scan_pitch_mm(p);
    EXPECT_EQ(pixel_from_lens(p, {2.4 * pitch, -0.6 * pitch}), (Cell{2, -1}));
    // Cell centres are (i, j) * pitch.
    const glm::dvec2 v = lens_from_pixel_mm(p, Cell{3, -2});
    EXPECT_NEAR(v.x, 3 * pitch, 1e-12);
    EXPECT_NEAR(v.y, -2 * pitch, 1e-12);
  }
}

TEST(Optics, RealCrossingForAnotherEye) {
  // eye-model.md 5: (i, j) pitch (1 - c/f_e) / (1 - 0.5/24).
  const glm::dvec2 real = real_from_nominal_mm({1.0, -2.0}, 3.6, 24.0);
  const double k = (1 - 3.6 / 24.0) / (1 - 0.5 / 24.0);
  EXPECT_NEAR(real.x, k, 1e-12);
  EXPECT_NEAR(real.y, -2 * k, 1e-12);
  EXPECT_DOUBLE_EQ(real_from_nominal_scale(0.5, 24.0), 1.0);
}

TEST(Optics, EquationTwo) {
  Prototype p = builtin("dual_lcd");
  const double fl = 50.0, fe = 24.0;
  for (double t : {0.0, 10.0, 25.0}) {
    p.eye_relief_mm = t;
    const double h = 0.8;
    EXPECT_NEAR(retina_mm_from_near_layer_mm(p, h), (-fe * fe - fe * fl) * h / (fl * (-fe - fl + fe * t)), 1e-12);
    // Linear in h, and invertible through the visual angle.
    EXPECT_NEAR(retina_mm_from_near_layer_mm(p, 2 * h), 2 * retina_mm_from_near_layer_mm(p, h), 1e-12);
    const double deg = retina_deg_from_near_layer_mm(p, h);
    EXPECT_NEAR(near_layer_mm_from_retina_deg(p, deg), h, 1e-9);
  }
  // With the lens at the eye (t = 0): q = f_e h / f_l, the angle h / f_l.
  p.eye_relief_mm = 0.0;
  EXPECT_NEAR(retina_mm_from_near_layer_mm(p, 1.0), fe / fl, 1e-12);
}

TEST(Optics, CellLatticeInsideAPupil) {
  const Prototype p = builtin("phone");
  const double pitch = scan_pitch_mm(p);
  const double r = 2.0;
  const std::vector<Cell> cells = cells_within_radius(p, r);
  int expected = 0;
  for (int i = -30; i <= 30; ++i) {
    for (int j = -30; j <= 30; ++j) expected += std::hypot(i * pitch, j * pitch) <= r;
  }
  EXPECT_EQ(static_cast<int>(cells.size()), expected);
  EXPECT_NEAR(cells.size() * pitch * pitch, M_PI * r * r, 0.05 * M_PI * r * r);
  for (const Cell& c : cells) EXPECT_LE(std::hypot(c.i * pitch, c.j * pitch), r);
  // Raster order: top row first, left to right.
  EXPECT_GE(cells.front().j, cells.back().j);
}

TEST(Optics, WhatEachPrototypeCanRun) {
  EXPECT_TRUE(builtin("dual_lcd").supports(Task::kPsf));
  EXPECT_TRUE(builtin("dual_lcd").supports(Task::kContrast));
  for (const char* name : {"phone", "dlp_mask"}) {
    const Prototype p = builtin(name);
    EXPECT_TRUE(p.supports(Task::kPupil));
    EXPECT_TRUE(p.supports(Task::kScan));
    EXPECT_TRUE(p.supports(Task::kBrightness));
    for (Task t : {Task::kPsf, Task::kContrast}) {
      const Status s = require_task(p, t);
      ASSERT_FALSE(s.ok());
      EXPECT_NE(s.error().message.find("pinhole mask"), std::string::npos) << s.error().message;
      EXPECT_NE(s.error().message.find(t == Task::kPsf ? "PSF model pattern" : "Landolt C"), std::string::npos);
    }
    EXPECT_EQ(measurable_maps(p), (std::set<MapKind>{MapKind::kOpacity, MapKind::kAttenuation}));
  }
}

TEST(Optics, PinholeMaskSessionRefusesPsfAndContrastMaps) {
  const Prototype p = builtin("phone");
  SessionOptions o;
  o.maps = {MapKind::kOpacity, MapKind::kPsf};
  const Status s = o.validate(p);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().message.find("cannot run the psf test"), std::string::npos) << s.error().message;
  o.maps = {MapKind::kContrast};
  EXPECT_FALSE(o.validate(p).ok());
  o.maps = {MapKind::kContrast, MapKind::kPsf};
  EXPECT_TRUE(o.validate(builtin("dual_lcd")).ok());
}

TEST(TransferCurve, EndsLevelsAndNearestCode) {
  const Prototype p = builtin("phone");
  const TransferCurve curve(p);
  EXPECT_DOUBLE_EQ(curve.luminance_rel(0), 1.0 / 300.0);
  EXPECT_DOUBLE_EQ(curve.luminance_rel(255), 1.0);
  // gamma 2.2 between black and white.
  EXPECT_NEAR(curve.luminance_rel(128), 1.0 / 300 + (1 - 1.0 / 300) * std::pow(128.0 / 255, 2.2), 1e-15);
  for (int code = 0; code <= 255; ++code) {
    EXPECT_EQ(curve.nearest_code(curve.luminance_rel(code)), code);
  }
  // The nearest level is never farther than the neighbouring levels.
  for (double target = 0.0; target <= 1.0; target += 0.00731) {
    const int k = curve.nearest_code(target);
    const double err = std::abs(curve.nearest_level(target) - target);
    if (k > 0) {
      EXPECT_LE(err, std::abs(curve.luminance_rel(k - 1) - target) + 1e-15);
    }
    if (k < 255) {
      EXPECT_LE(err, std::abs(curve.luminance_rel(k + 1) - target) + 1e-15);
    }
  }
}

}  // namespace
}  // namespace catra
