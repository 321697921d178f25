#include "render/depth_psf.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <tuple>

namespace catra::render {

glm::dvec2 defocus_offset_deg(glm::dvec2 lens_mm, double defocus_d) {
  // B [1/m] * g [m] is an angle in radians.
  return -defocus_d * (lens_mm * 1e-3) * (180.0 / std::numbers::pi);
}

namespace {

// Pixel-integrated 1D Gaussian taps: the mass of N(mu, sigma) over pixel k,
// [k - 1/2, k + 1/2], for k in [-r, r]; renormalised to sum 1.
std::vector<double> gaussian_taps(double mu_px, double sigma_px, int r) {
  std::vector<double> taps(static_cast<std::size_t>(2 * r + 1));
  const double s = sigma_px * std::numbers::sqrt2;
  double sum = 0.0;
  for (int k = -r; k <= r; ++k) {
    const double v = 0.5 * (std::erf((k + 0.5 - mu_px) / s) - std::erf((k - 0.5 - mu_px) / s));
    taps[static_cast<std::size_t>(k + r)] = v;
    sum += v;
  }
  if (sum > 0.0) {
    for (double& v : taps) v /= sum;
  }
  return taps;
}

}  // namespace

DepthPsf depth_psf(const Aperture& aperture, double defocus_d, double deg_per_px, int max_radius_px,
                   double wide_sigma_px) {
  // Offsets in pixels (x right, y down the image) and merging.
  struct Lobe {
    double weight = 0.0;
    double x_px = 0.0;
    double y_px = 0.0;
  };
  std::map<std::tuple<long, long>, Lobe> impulses;
  struct Moments {
    double w = 0.0, x = 0.0, y = 0.0, xx = 0.0, ss = 0.0;
  };
  std::map<std::tuple<long, long, long>, Moments> lobes;  // (x, y, sigma) bins
  double extent_px = 0.0;
  double total = 0.0;
  for (const SubAperture& c : aperture.cells) {
    if (c.weight <= 0.0) continue;
    const glm::dvec2 off = defocus_offset_deg(c.lens_mm, defocus_d) / deg_per_px;
    const double x = off.x;
    const double y = -off.y;
    const std::tuple<long, long> key{std::lround(x * 64.0), std::lround(y * 64.0)};
    if (c.T > 0.0) {
      Lobe& l = impulses[key];
      l.weight += c.weight * c.T;
      l.x_px = std::get<0>(key) / 64.0;
      l.y_px = std::get<1>(key) / 64.0;
      extent_px = std::max(extent_px, std::max(std::abs(x), std::abs(y)) + 1.0);
    }
    if (c.S > 0.0 && c.sigma_deg > 0.0) {
      // Scatter lobes are merged when their widths agree to 2% and their
      // centres fall in one square of a quarter of their width: the merged
      // lobe keeps the light, the centroid and the second moment (its
      // variance is the mean sigma^2 plus the spread of the centres, per
      // axis), so the kernel changes by far less than the person could tell
      // (psf_width_sd is 15%), while a finely sampled pupil's thousands of
      // lobes become a few.
      const double sigma_px = c.sigma_deg / deg_per_px;
      const long sk = std::lround(std::log(sigma_px) / std::log(1.02));
      const double cell = std::max(0.25 * sigma_px, 1.0 / 64.0);
      Moments& m = lobes[{std::lround(x / cell), std::lround(y / cell), sk}];
      const double wgt = c.weight * c.S;
      m.w += wgt;
      m.x += wgt * x;
      m.y += wgt * y;
      m.xx += wgt * (x * x + y * y);
      m.ss += wgt * sigma_px * sigma_px;
    } else if (c.S > 0.0) {
      // Scatter with no spread stays in the direct image.
      Lobe& l = impulses[key];
      l.weight += c.weight * c.S;
      l.x_px = std::get<0>(key) / 64.0;
      l.y_px = std::get<1>(key) / 64.0;
    }
    total += c.weight * (c.T + c.S);
  }
  DepthPsf out;
  out.transmitted = total;
  out.impulses = static_cast<int>(impulses.size());
  out.gaussians = static_cast<int>(lobes.size());
  std::vector<GaussianLobe> narrow;
  double wide_extent_px = 0.0;
  for (const auto& [key, m] : lobes) {
    GaussianLobe l;
    l.weight = m.w;
    l.x_px = m.x / m.w;
    l.y_px = m.y / m.w;
    const double spread = std::max(0.0, 0.5 * (m.xx / m.w - l.x_px * l.x_px - l.y_px * l.y_px));
    l.sigma_px = std::sqrt(m.ss / m.w + spread);
    const double reach = std::max(std::abs(l.x_px), std::abs(l.y_px)) + 6.0 * l.sigma_px + 1.0;
    if (l.sigma_px >= wide_sigma_px) {
      out.wide.push_back(l);
      wide_extent_px = std::max(wide_extent_px, reach);
    } else {
      narrow.push_back(l);
      extent_px = std::max(extent_px, reach);
    }
  }
  const int radius = std::min(max_radius_px, static_cast<int>(std::ceil(extent_px)));
  out.wide_radius_px = std::min(max_radius_px, static_cast<int>(std::ceil(wide_extent_px)));
  Kernel k = Kernel::zeros(radius);
  auto add = [&](int px, int py, double v) {
    if (std::abs(px) <= radius && std::abs(py) <= radius) k.at(px, py) += static_cast<float>(v);
  };
  for (const auto& [key, l] : impulses) {
    const double fx = std::floor(l.x_px);
    const double fy = std::floor(l.y_px);
    const double ax = l.x_px - fx;
    const double ay = l.y_px - fy;
    const int ix = static_cast<int>(fx);
    const int iy = static_cast<int>(fy);
    add(ix, iy, l.weight * (1 - ax) * (1 - ay));
    if (ax > 0) add(ix + 1, iy, l.weight * ax * (1 - ay));
    if (ay > 0) add(ix, iy + 1, l.weight * (1 - ax) * ay);
    if (ax > 0 && ay > 0) add(ix + 1, iy + 1, l.weight * ax * ay);
  }
  draw_lobes(narrow, 1.0, k);
  // Normalise to sum 1 over both parts (the transmitted share is applied
  // once, to the image).
  double s = k.sum();
  for (const GaussianLobe& l : out.wide) s += l.weight;
  if (s > 0.0) {
    for (float& v : k.w) v = static_cast<float>(v / s);
    for (GaussianLobe& l : out.wide) l.weight /= s;
  }
  // Exact impulse when everything landed on the centre pixel.
  if (out.impulses <= 1 && out.gaussians == 0 && radius == 0) k.w[0] = 1.0f;
  out.kernel = std::move(k);
  return out;
}

void draw_lobes(const std::vector<GaussianLobe>& lobes, double factor, Kernel& k) {
  const int radius = k.radius;
  for (const GaussianLobe& g : lobes) {
    const double x_px = g.x_px / factor;
    const double y_px = g.y_px / factor;
    // On a grid `factor` times coarser, box-averaged down and bilinearly
    // interpolated up, a Gaussian gains factor^2 / 12 + factor^2 / 6 of
    // variance (fine pixels squared): drawn that much narrower, it arrives
    // with its own width.
    const double extra = factor > 1.0 ? factor * factor / 4.0 : 0.0;
    const double sigma_px = std::sqrt(std::max(g.sigma_px * g.sigma_px - extra, 0.25)) / factor;
    const auto tx = gaussian_taps(x_px, sigma_px, radius);
    const auto ty = gaussian_taps(y_px, sigma_px, radius);
    // Only the rows and columns where the lobe has mass (6 sigma).
    const int reach = static_cast<int>(std::ceil(6.0 * sigma_px)) + 1;
    const int x0 = std::max(-radius, static_cast<int>(std::floor(x_px)) - reach);
    const int x1 = std::min(radius, static_cast<int>(std::ceil(x_px)) + reach);
    const int y0 = std::max(-radius, static_cast<int>(std::floor(y_px)) - reach);
    const int y1 = std::min(radius, static_cast<int>(std::ceil(y_px)) + reach);
    for (int py = y0; py <= y1; ++py) {
      const double wy = g.weight * ty[static_cast<std::size_t>(py + radius)];
      if (wy == 0.0) continue;
      for (int px = x0; px <= x1; ++px) k.at(px, py) += static_cast<float>(wy * tx[static_cast<std::size_t>(px + radius)]);
    }
  }
}

}  // namespace catra::render
