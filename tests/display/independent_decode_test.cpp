// The reference frames (tests/golden/frames/) decoded with arithmetic of this
// file only, from the formulas of docs/prototype-file.md (Eq. 1, the cell
// lattice, the beam radius, the gamma curve, Eq. 2) and the paper's Eq. 3, and
// compared with what the layout says the frames show. The layout's own
// conversions (ring_radius_mm, place_beams, psf_shown_from_codes, far_x) are
// not used, so an error in them, or in the frames, fails here (issue 13).
#include <cmath>
#include <string>
#include <vector>

#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>

#include "display/layout/stimulus_layout.h"
#include "display/layout/stimulus_report.h"
#include "engine/optics/prototype.h"

namespace catra {
namespace {

struct Codes {
  int width = 0, height = 0;
  std::vector<unsigned char> v;
  int at(int x, int y) const { return v[static_cast<std::size_t>(y) * width + x]; }
};

Codes read_png(const std::string& name) {
  const std::string path = std::string(CATRA_TEST_DATA) + "/frames/" + name;
  Codes c;
  auto in = OIIO::ImageInput::open(path);
  EXPECT_TRUE(in) << path << ": " << OIIO::geterror();
  if (!in) return c;
  const OIIO::ImageSpec& spec = in->spec();
  EXPECT_EQ(spec.nchannels, 1) << path;
  c.width = spec.width;
  c.height = spec.height;
  c.v.resize(static_cast<std::size_t>(c.width) * c.height);
  EXPECT_TRUE(in->read_image(0, 0, 0, 1, OIIO::TypeDesc::UINT8, c.v.data())) << in->geterror();
  return c;
}

// The lit pixels of a frame as offsets (a, b) from the axis pixel
// (floor(w / 2), floor(h / 2)), b up, within `within_px` of it. Every frame
// also holds the gaze reference ring (12 dots or pinholes at 20 degrees,
// about 98 far or 62 near pixels out on dual_lcd), which the radius leaves
// out.
struct Lit {
  int a, b, code;
};
std::vector<Lit> lit_pixels(const Codes& c, int within_px) {
  std::vector<Lit> out;
  for (int y = 0; y < c.height; ++y) {
    for (int x = 0; x < c.width; ++x) {
      const int a = x - c.width / 2, b = c.height / 2 - y;
      if (c.at(x, y) > 0 && a * a + b * b <= within_px * within_px) out.push_back({a, b, c.at(x, y)});
    }
  }
  return out;
}

// dual_lcd's geometry by hand (docs/prototype-file.md, "Geometry"):
// p = 0.28 mm, f_m = 24 mm, f_l = 1000 / 20 = 50 mm, so M = 50 / 24; the
// device's nominal eye c = 0.5 mm, f_e = 24 mm.
constexpr double kPitchPx = 0.28;
constexpr double kM = 50.0 / 24.0;
const double kLensPitchMm = kPitchPx * kM * (1.0 - 0.5 / 24.0);

TEST(IndependentDecode, ThePupilRingIsAtTheLatticeRadiusTheLayoutReports) {
  const Prototype proto = *builtin_prototype("dual_lcd");
  const StimulusLayout layout(proto);
  const Presented shown = layout.shown(example_stimulus(proto, Task::kPupil));
  const auto lit = lit_pixels(read_png("dual_lcd-pupil-slice1-far.png"), 40);
  ASSERT_FALSE(lit.empty());
  // Every lit pixel at one lattice distance sqrt(N) from the axis.
  const int n = lit.front().a * lit.front().a + lit.front().b * lit.front().b;
  for (const Lit& l : lit) EXPECT_EQ(l.a * l.a + l.b * l.b, n);
  const double radius_mm = std::sqrt(static_cast<double>(n)) * kLensPitchMm;
  EXPECT_NEAR(radius_mm, 2.059, 0.0005);  // the docs' figure for a 2 mm ring
  EXPECT_NEAR(shown.stimulus.ring_radius_mm, radius_mm, 1e-12);
}

TEST(IndependentDecode, TheScanDotSitsAtItsCellsLensPositionWithItsBeamRadius) {
  const Prototype proto = *builtin_prototype("dual_lcd");
  const StimulusLayout layout(proto);
  const Stimulus asked = example_stimulus(proto, Task::kScan);
  const Presented shown = layout.shown(asked);
  const auto lit = lit_pixels(read_png("dual_lcd-scan-slice1-far.png"), 40);
  // A dot of radius 0 (the example's) is one pixel, offset (i, j) from the
  // axis pixel; its lens position is (i, j) times the pitch (Eq. 1) and its
  // footprint's radius (0 + 1/2) p M.
  ASSERT_EQ(asked.dot_radius_px, 0);
  ASSERT_EQ(lit.size(), 1u);
  EXPECT_EQ(lit[0].a, asked.cell.i);
  EXPECT_EQ(lit[0].b, asked.cell.j);
  EXPECT_NEAR(shown.lens_xy_mm.x, lit[0].a * kLensPitchMm, 1e-12);
  EXPECT_NEAR(shown.lens_xy_mm.y, lit[0].b * kLensPitchMm, 1e-12);
  EXPECT_NEAR(shown.beam_radius_mm, 0.5 * kPitchPx * kM, 1e-12);
  // Its code is the gamma curve's nearest to the luminance asked:
  // L(code) = b + (1 - b) (code / 255)^2.2, b = 1 / 550.
  auto luminance = [](int code) { return 1.0 / 550 + (1.0 - 1.0 / 550) * std::pow(code / 255.0, 2.2); };
  int best = 0;
  for (int c = 0; c <= 255; ++c) {
    if (std::abs(luminance(c) - asked.luminance_rel) < std::abs(luminance(best) - asked.luminance_rel)) best = c;
  }
  for (const Lit& l : lit) EXPECT_EQ(l.code, best);
  EXPECT_NEAR(shown.stimulus.luminance_rel, luminance(best), 1e-12);
}

TEST(IndependentDecode, ThePsfModelPatternShowsTheParametersTheLayoutReports) {
  const Prototype proto = *builtin_prototype("dual_lcd");
  ASSERT_EQ(proto.eye_relief_mm, 0.0);  // t of Eq. 2, assumed 0 below
  const StimulusLayout layout(proto);
  const Presented shown = layout.shown(example_stimulus(proto, Task::kPsf));
  // Slice 2 is the reference: the model pattern of Eq. 3,
  // c(x) = beta g(sigma, x) + (1 - beta) p(x), on the near layer.
  const Codes near = read_png("dual_lcd-psf-slice2-near.png");
  // The pattern reaches out to min(4 sigma, 12) degrees, under 40 pixels.
  const auto lit = lit_pixels(near, 40);
  ASSERT_GT(lit.size(), 9u);
  // Light above black of each pixel, by the near layer's curve (dual_lcd's
  // is the far layer's: gamma 2.2, contrast ratio 550, 8 bits).
  auto light = [](int code) { return (1.0 - 1.0 / 550) * std::pow(code / 255.0, 2.2); };
  // Eq. 2 with t = 0: q(h) = f_e h / f_l, so a near pixel at radial distance
  // h mm is seen at atan(h / f_l) from the fovea.
  auto angle_deg = [](double h_mm) { return std::atan(h_mm / 50.0) * 180.0 / M_PI; };
  const double pixel_deg = angle_deg(kPitchPx);
  EXPECT_NEAR(pixel_deg, 0.321, 0.0005);  // the docs' figure
  double centre = 0.0, m0 = 0.0, m2 = 0.0;
  for (const Lit& l : lit) {
    if (l.a == 0 && l.b == 0) {
      centre = light(l.code);
      EXPECT_EQ(l.code, 255);  // the centre at full white
      continue;
    }
    const double theta = angle_deg(kPitchPx * std::hypot(l.a, l.b));
    m0 += light(l.code);
    m2 += light(l.code) * theta * theta;
  }
  ASSERT_GT(centre, 0.0);
  // A 2-D Gaussian of SD sigma has E[theta^2] = 2 sigma^2; the halo holds
  // the share beta (1 - g0) of the light, g0 the Gaussian's share inside the
  // centre pixel (taken as the disk of its area, radius d / sqrt(pi)).
  const double sigma_deg = std::max(pixel_deg / 2.0, std::sqrt(m2 / (2.0 * m0)));
  const double r_eq = pixel_deg / std::sqrt(M_PI);
  const double g0 = 1.0 - std::exp(-r_eq * r_eq / (2.0 * sigma_deg * sigma_deg));
  const double beta = m0 / (centre + m0) / (1.0 - g0);
  EXPECT_NEAR(shown.stimulus.model_sigma_deg, sigma_deg, 1e-9);
  EXPECT_NEAR(shown.stimulus.model_beta, beta, 1e-9);
  // And near what was asked (beta 0.5, sigma 2 degrees): the codes' rounding
  // and the pattern's finite extent move them a little.
  EXPECT_NEAR(sigma_deg, 2.0, 0.1);
  EXPECT_NEAR(beta, 0.5, 0.05);
}

}  // namespace
}  // namespace catra
