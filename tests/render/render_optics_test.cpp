// The renderer's optics checked against closed forms and brute force
// (issue 14, "Checks"): a clear in-focus eye returns the input exactly; light
// is conserved; a defocused point light draws the pupil with its opacities
// (the paper's Figure 7a); FFT convolution equals brute force; a scene at one
// depth is one layer; the glare of a clear round pupil is the Airy pattern.
#include <cmath>
#include <numbers>
#include <random>

#include <boost/math/special_functions/bessel.hpp>
#include <glm/geometric.hpp>
#include <gtest/gtest.h>

#include "observers/eye.h"
#include "observers/lens_field.h"
#include "render/aperture.h"
#include "render/depth_psf.h"
#include "render/fft_grid.h"
#include "render/glare.h"
#include "render/view_renderer.h"

namespace catra::render {
namespace {

Image random_image(int w, int h, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  Image img;
  img.width = w;
  img.height = h;
  img.rgb.resize(static_cast<std::size_t>(w) * h * 3);
  for (float& v : img.rgb) v = u(rng);
  return img;
}

Image point_light(int w, int h, float value) {
  Image img;
  img.width = w;
  img.height = h;
  img.rgb.assign(static_cast<std::size_t>(w) * h * 3, 0.0f);
  for (int c = 0; c < 3; ++c) img.at(w / 2, h / 2, c) = value;
  return img;
}

// An eye with one opaque ellipse off centre: no scatter, hard edge.
Eye eye_with_hole(double pupil_radius_mm) {
  Eye eye;
  eye.name = "hole";
  eye.pupil_radius_mm = pupil_radius_mm;
  Region r;
  r.shape = Shape::kEllipse;
  r.center_mm = {1.0, 0.5};
  r.radii_mm = {0.8, 0.5};
  r.edge_mm = 0.0;
  r.transmission = 0.0;
  r.scatter = 0.0;
  eye.regions.push_back(r);
  return eye;
}

TEST(Render, ClearInFocusEyeReturnsTheInputExactly) {
  Scene scene;
  scene.radiance = random_image(97, 61, 1);
  scene.uniform_depth_m = 2.0;
  RenderOptions o;
  o.glare = false;
  o.accommodation_d = 0.5;  // in focus at 2 m
  o.fov_deg = 20.0;
  const Aperture clear = clear_aperture(2.5, 0.05, 0.05);
  auto v = render_view(scene, clear, o);
  ASSERT_TRUE(v.ok()) << v.error().message;
  EXPECT_EQ(v->image.rgb, scene.radiance.rgb);
  ASSERT_EQ(v->info.layers.size(), 1u);
  EXPECT_FALSE(v->info.layers[0].convolved);
  EXPECT_EQ(v->info.forward_ffts, 0);
  EXPECT_EQ(v->info.apertures, 1);
}

TEST(Render, LightIsConservedAwayFromEdgesAndBorders) {
  // A point light in the middle, far from the border, through a cataract
  // that scatters, out of focus, with glare: everything the lens passes
  // (E = sum of w (T + S)) arrives somewhere in the image.
  Eye eye = default_eye();
  eye.pupil_radius_mm = 3.0;
  const Aperture ap = aperture_from_eye(eye, 0.05);
  ASSERT_LT(ap.transmitted_share(), 0.999);  // the cataract takes light
  Scene scene;
  scene.radiance = point_light(301, 301, 1000.0f);
  scene.uniform_depth_m = 1.0;
  RenderOptions o;
  o.fov_deg = 30.0;  // 0.1 deg per pixel: the default eye's 2 deg scatter fits
  o.accommodation_d = 0.0;
  for (bool glare : {false, true}) {
    o.glare = glare;
    auto v = render_view(scene, ap, o);
    ASSERT_TRUE(v.ok()) << v.error().message;
    for (int c = 0; c < 3; ++c) {
      EXPECT_NEAR(v->info.energy_out[c] / v->info.energy_in[c], ap.transmitted_share(), 2e-4)
          << "glare " << glare << " channel " << c;
    }
    // Nothing negative beyond the FFT's rounding.
    for (float x : v->image.rgb) EXPECT_GT(x, -1e-3f);
  }
}

TEST(Render, DefocusedPointLightDrawsThePupilWithItsOpacities) {
  // The paper's Figure 7a: a point light 0.5 m away, the eye focused at
  // infinity (B = 2 D). Sub-aperture g lands at the angle -B g (Eq. 4), so
  // the blur is the pupil's transmission map (times Stiles-Crawford),
  // point-reflected and scaled by B; on the retina, by B times the retina's
  // distance f_e.
  const Eye eye = eye_with_hole(3.0);
  const Aperture ap = aperture_from_eye(eye, 0.01);
  Scene scene;
  const int n = 121;
  scene.radiance = point_light(n, n, 1.0f);
  scene.uniform_depth_m = 0.5;
  RenderOptions o;
  o.glare = false;
  o.fov_deg = n * 0.01;  // 0.01 deg per pixel
  const double b = 2.0;
  auto v = render_view(scene, ap, o);
  ASSERT_TRUE(v.ok()) << v.error().message;
  // Expected at pixel (x, y): the lens point g = -theta / B, theta the pixel's
  // angle; value proportional to T(g) eta(g) inside the pupil.
  const double px_deg = o.fov_deg / n;
  const double lens_mm_per_px = px_deg * std::numbers::pi / 180.0 / b * 1e3;
  // Normalise by a clear pixel near the centre.
  auto expected_rel = [&](int x, int y) {
    const glm::dvec2 theta_px(x - n / 2, n / 2 - y);  // +y up
    const glm::dvec2 g = -theta_px * lens_mm_per_px;
    if (glm::length(g) > eye.pupil_radius_mm) return 0.0;
    return lens_at(eye, g).t * std::pow(10.0, -0.05 * glm::dot(g, g));
  };
  const double centre = v->image.at(n / 2, n / 2, 1);
  ASSERT_GT(centre, 0.0);
  int checked = 0, inside_hole = 0;
  for (int y = 0; y < n; ++y) {
    for (int x = 0; x < n; ++x) {
      // Only pixels whose whole lens footprint is on one side of every edge.
      bool uniform = true;
      const double e0 = expected_rel(x, y) > 0.0 ? 1.0 : 0.0;
      for (double dx : {-0.75, 0.75}) {
        for (double dy : {-0.75, 0.75}) {
          const glm::dvec2 theta_px(x - n / 2 + dx, n / 2 - y + dy);
          const glm::dvec2 g = -theta_px * lens_mm_per_px;
          const double m = glm::length(g) > eye.pupil_radius_mm ? 0.0 : (lens_at(eye, g).t > 0.5 ? 1.0 : 0.0);
          if (m != e0) uniform = false;
        }
      }
      if (!uniform) continue;
      ++checked;
      const double want = expected_rel(x, y);
      if (want == 0.0 && glm::length(glm::dvec2(x - n / 2, y - n / 2)) * lens_mm_per_px < 2.5) ++inside_hole;
      EXPECT_NEAR(v->image.at(x, y, 1) / centre, want, 0.02) << x << "," << y;
    }
  }
  EXPECT_GT(checked, 5000);
  EXPECT_GT(inside_hole, 100);  // the hole is seen, point-reflected: at (-1, -0.5) mm of lens, i.e. +x, +y of angle
  // Point reflection: the hole at lens (+1, +0.5) mm shows at the angle
  // -B g, left and down in the view (image x < centre, y > centre).
  const int hx = n / 2 - static_cast<int>(std::lround(1.0 / lens_mm_per_px));
  const int hy = n / 2 + static_cast<int>(std::lround(0.5 / lens_mm_per_px));
  EXPECT_LT(v->image.at(hx, hy, 1), 1e-3 * centre);
  const int mx = n / 2 + static_cast<int>(std::lround(1.0 / lens_mm_per_px));
  const int my = n / 2 - static_cast<int>(std::lround(0.5 / lens_mm_per_px));
  EXPECT_GT(v->image.at(mx, my, 1), 0.5 * centre);
}

TEST(Render, FftConvolutionEqualsBruteForce) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  const int w = 67, h = 45;
  std::vector<float> plane(static_cast<std::size_t>(w) * h);
  for (float& v : plane) v = u(rng);
  for (int radius : {0, 3, 11, 40}) {
    Kernel k = Kernel::zeros(radius);
    for (float& v : k.w) v = u(rng);
    const double s = k.sum();
    for (float& v : k.w) v = static_cast<float>(v / s);
    const FftGrid grid(w, h, radius);
    auto spec = grid.image_spectrum(plane.data());
    const auto ks = grid.kernel_spectrum(k);
    for (std::size_t i = 0; i < spec.size(); ++i) spec[i] *= ks[i];
    const auto fft = grid.inverse(spec);
    const auto brute = convolve_brute_force(plane.data(), w, h, k);
    for (std::size_t i = 0; i < fft.size(); ++i) ASSERT_NEAR(fft[i], brute[i], 1e-4) << "radius " << radius << " at " << i;
  }
}

TEST(Render, RenderEqualsBruteForceNormalisedConvolution) {
  // One layer: view = E (K * I) / (K * 1), K the depth PSF (the border
  // renormalised: no dark frame edge).
  const Eye eye = default_eye();
  const Aperture ap = aperture_from_eye(eye, 0.1);
  Scene scene;
  scene.radiance = random_image(48, 40, 3);
  scene.uniform_depth_m = 0.8;
  RenderOptions o;
  o.glare = false;
  o.coarse_factor = 1;  // every lobe on the fine grid, as the brute force has it
  o.fov_deg = 48 * 0.2;
  auto v = render_view(scene, ap, o);
  ASSERT_TRUE(v.ok());
  const DepthPsf p = depth_psf(ap, 1.25, 0.2, 24);
  std::vector<float> ones(48 * 40, 1.0f);
  const auto den = convolve_brute_force(ones.data(), 48, 40, p.kernel);
  for (int c = 0; c < 3; ++c) {
    std::vector<float> plane(48 * 40);
    for (int k = 0; k < 48 * 40; ++k) plane[k] = scene.radiance.rgb[k * 3 + c];
    const auto num = convolve_brute_force(plane.data(), 48, 40, p.kernel);
    for (int k = 0; k < 48 * 40; ++k) {
      ASSERT_NEAR(v->image.rgb[k * 3 + c], ap.transmitted_share() * num[k] / den[k], 1e-4) << k;
    }
  }
}

TEST(Render, CoarseScatterAgreesWithTheFineGrid) {
  // Wide scatter lobes convolved 4 times coarser: the same view to 1% of
  // the image's brightest value, and the same light.
  Eye eye = default_eye();
  const Aperture ap = aperture_from_eye(eye, 0.05);
  Scene scene;
  scene.radiance = random_image(240, 160, 11);
  for (int y = 60; y < 70; ++y) {
    for (int x = 100; x < 110; ++x) scene.radiance.at(x, y, 0) = 50.0f;  // a bright patch
  }
  scene.depth_m.assign(240 * 160, 3.0f);
  for (int k = 0; k < 240 * 80; ++k) scene.depth_m[k] = 0.5f;
  RenderOptions o;
  o.glare = false;
  o.fov_deg = 240 * 0.05;  // the default eye's scatter: tens of pixels
  o.coarse_factor = 1;
  auto fine = render_view(scene, ap, o);
  o.coarse_factor = 4;
  auto coarse = render_view(scene, ap, o);
  ASSERT_TRUE(fine.ok() && coarse.ok());
  ASSERT_GT(coarse->info.coarse_fft_width, 0);  // the coarse grid was used
  EXPECT_LT(coarse->info.fft_width, fine->info.fft_width);
  double peak = 0.0, worst = 0.0;
  for (std::size_t k = 0; k < fine->image.rgb.size(); ++k) {
    peak = std::max(peak, double(fine->image.rgb[k]));
    worst = std::max(worst, std::abs(double(fine->image.rgb[k]) - coarse->image.rgb[k]));
  }
  EXPECT_LT(worst, 0.01 * peak);
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(coarse->info.energy_out[c] / fine->info.energy_out[c], 1.0, 2e-3);
}

TEST(Render, DepthLayersOnlyWhereTheSceneHasDepth) {
  const Aperture ap = aperture_from_eye(default_eye(), 0.1);
  Scene scene;
  scene.radiance = random_image(64, 48, 5);
  RenderOptions o;
  o.glare = false;
  o.fov_deg = 20.0;
  scene.uniform_depth_m = 0.7;
  auto one = render_view(scene, ap, o);
  ASSERT_TRUE(one.ok());
  EXPECT_EQ(one->info.layers.size(), 1u);
  EXPECT_EQ(one->info.forward_ffts, 5);  // one layer: its mask, its kernel, three channels
  EXPECT_EQ(one->info.inverse_ffts, 4);
  // Two depths: two layers.
  scene.depth_m.assign(64 * 48, 0.5f);
  for (int k = 0; k < 64 * 24; ++k) scene.depth_m[k] = std::numeric_limits<float>::infinity();
  auto two = render_view(scene, ap, o);
  ASSERT_TRUE(two.ok());
  EXPECT_EQ(two->info.layers.size(), 2u);
  // A ramp: layers spaced so that no sub-aperture's offset moves by half a
  // pixel between neighbours.
  for (int k = 0; k < 64 * 48; ++k) scene.depth_m[k] = 0.3f + 0.05f * static_cast<float>(k % 64);
  auto ramp = render_view(scene, ap, o);
  ASSERT_TRUE(ramp.ok());
  ASSERT_GT(ramp->info.layers.size(), 2u);
  const double px_deg = o.fov_deg / 64;
  const double g_mm = ap.max_lens_radius_mm();
  for (std::size_t l = 1; l < ramp->info.layers.size(); ++l) {
    const double db = ramp->info.layers[l].defocus_d - ramp->info.layers[l - 1].defocus_d;
    const double shift_px = glm::length(defocus_offset_deg({g_mm, 0.0}, db)) / px_deg;
    EXPECT_LT(shift_px, 0.5 + 1e-9);
  }
}

TEST(Render, SameBitsAtAnyThreadCount) {
  const Aperture ap = aperture_from_eye(default_eye(), 0.1);
  Scene scene;
  scene.radiance = random_image(80, 50, 9);
  scene.depth_m.assign(80 * 50, 2.0f);
  for (int k = 0; k < 80 * 25; ++k) scene.depth_m[k] = 0.4f;
  RenderOptions o;
  o.fov_deg = 10.0;
  o.glare_options.grid = 512;
  o.threads = 1;
  auto a = render_view(scene, ap, o);
  o.threads = 3;
  auto b = render_view(scene, ap, o);
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_EQ(a->image.rgb, b->image.rgb);
}

TEST(Glare, ClearRoundPupilGivesTheAiryPattern) {
  // Fraunhofer diffraction of a clear disk of radius a: I(theta) = I0 (2
  // J1(v) / v)^2, v = 2 pi a theta / lambda; first zero at 1.2197 lambda / (2 a).
  const double a_mm = 2.0;
  const Aperture clear = clear_aperture(a_mm, 0.05, 0.0);
  GlareOptions o;
  o.fibre_count = 0;
  o.particle_count = 0;
  o.grid = 1024;
  o.sample_um = 10.0;
  const GlarePattern g = glare_pattern(clear, o);
  const int c = g.grid / 2;
  const double i0 = g.intensity[static_cast<std::size_t>(c * g.grid + c)];
  double first_zero_rad = 0.0;
  for (int k = 1; k < 60; ++k) {
    const double theta = k * g.step_rad;
    const double v = 2.0 * std::numbers::pi * a_mm * 1e-3 * theta / (o.reference_nm * 1e-9);
    const double airy = std::pow(2.0 * boost::math::cyl_bessel_j(1, v) / v, 2);
    for (const auto& [dx, dy] : {std::pair{k, 0}, std::pair{0, k}, std::pair{-k, 0}}) {
      const double got = g.intensity[static_cast<std::size_t>((c + dy) * g.grid + c + dx)] / i0;
      EXPECT_NEAR(got, airy, 4e-3) << "k " << k << " (" << dx << ", " << dy << ")";
    }
    if (first_zero_rad == 0.0 && k > 1) {
      const double prev = g.intensity[static_cast<std::size_t>(c * g.grid + c + k - 1)];
      const double here = g.intensity[static_cast<std::size_t>(c * g.grid + c + k)];
      const double next = g.intensity[static_cast<std::size_t>(c * g.grid + c + k + 1)];
      if (here < prev && here < next) first_zero_rad = theta;
    }
  }
  const double want = 1.2197 * o.reference_nm * 1e-9 / (2.0 * a_mm * 1e-3);
  EXPECT_NEAR(first_zero_rad, want, g.step_rad);
  // The share of light inside the first dark ring: 1 - J0(3.8317)^2 = 0.8378.
  double inside = 0.0;
  for (int y = -60; y <= 60; ++y) {
    for (int x = -60; x <= 60; ++x) {
      if (std::hypot(x, y) * g.step_rad <= want) inside += g.intensity[static_cast<std::size_t>((c + y) * g.grid + c + x)];
    }
  }
  EXPECT_NEAR(inside, 0.8378, 0.03);
}

TEST(Glare, KernelConservesLightAndScalesWithWavelength) {
  const Aperture clear = clear_aperture(2.0, 0.05, 0.05);
  GlareOptions o;
  o.grid = 512;
  const GlarePattern g = glare_pattern(clear, o);
  const Kernel blue = glare_kernel(g, {450.0}, 0.02);
  const Kernel red = glare_kernel(g, {650.0}, 0.02);
  EXPECT_NEAR(blue.sum(), 1.0, 1e-5);
  EXPECT_NEAR(red.sum(), 1.0, 1e-5);
  // Red light diffracts wider: less of it stays in the centre pixel.
  EXPECT_GT(spread_share(red), spread_share(blue));
}

TEST(Aperture, FromMapsRecoversTheLensFields) {
  // A single-cell map: a, beta, sigma from T, S (eye-model.md 5) and back.
  MapSet m;
  m.pupil_radius_mm = {2.0, 0.0};
  m.pitch_mm = 0.25;
  const double T = 0.45, S = 0.35, sigma = 1.5;
  CellMaps c;
  c.cell = {2, -1};
  c.xy_mm = {0.5, -0.25};
  Footprint f;
  f.T = T;
  f.S = S;
  f.Sigma_deg = sigma;
  c.attenuation = Estimate{attenuation(f), 0.0};
  c.psf_beta = Estimate{psf_beta(f), 0.0};
  c.psf_sigma_deg = Estimate{sigma, 0.0};
  m.cells.push_back(c);
  const Aperture ap = aperture_from_maps(m, 0.05, "test");
  ASSERT_EQ(ap.cells.size(), 1u);
  EXPECT_NEAR(ap.cells[0].T, T, 1e-12);
  EXPECT_NEAR(ap.cells[0].S, S, 1e-12);
  EXPECT_NEAR(ap.cells[0].sigma_deg, sigma, 1e-12);
  EXPECT_TRUE(ap.scatter_known);
  // Without PSF maps: the attenuation is all taken from the direct light, and
  // the aperture says scatter is unknown.
  m.cells[0].psf_beta.reset();
  m.cells[0].psf_sigma_deg.reset();
  const Aperture bare = aperture_from_maps(m, 0.05, "test");
  EXPECT_NEAR(bare.cells[0].T, 1.0 - attenuation(f), 1e-12);
  EXPECT_EQ(bare.cells[0].S, 0.0);
  EXPECT_FALSE(bare.scatter_known);
}

TEST(DepthPsf, OffsetIsThePapersEquationFour) {
  // 2 mm at 1 D: 0.002 rad = 0.1146 deg.
  EXPECT_NEAR(glm::length(defocus_offset_deg({2.0, 0.0}, 1.0)), 0.114592, 1e-6);
  // Coincident sub-apertures merge: in focus every impulse is one.
  const Aperture ap = aperture_from_eye(default_eye(), 0.1);
  const DepthPsf in_focus = depth_psf(ap, 0.0, 0.05, 200);
  EXPECT_EQ(in_focus.impulses, 1);
  EXPECT_LE(in_focus.gaussians, ap.distinct_psfs());
  EXPECT_NEAR(in_focus.kernel.sum(), 1.0, 1e-5);
}

}  // namespace
}  // namespace catra::render
