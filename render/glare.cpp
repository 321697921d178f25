#include "render/glare.h"

#include <algorithm>
#include <cmath>
#include <complex>
#include <numbers>
#include <random>

#include <fftw3.h>

namespace catra::render {

std::vector<double> channel_wavelengths_nm(int channel) {
  switch (channel) {
    case 0: return {600.0, 625.0, 650.0};
    case 1: return {510.0, 540.0, 570.0};
    default: return {440.0, 460.0, 480.0};
  }
}

GlarePattern glare_pattern(const Aperture& ap, const GlareOptions& o) {
  const int n = o.grid;
  const double r_pupil = ap.pupil_radius_mm;
  // The grid must hold the whole pupil with a margin (10%): a coarser
  // sampling where it would not (the pattern then reaches less far).
  const double dx_mm = std::max(o.sample_um * 1e-3, 2.2 * r_pupil / n);
  // Particles: centres uniform in the pupil disk (fixed seed: the same eye
  // gives the same pattern).
  std::mt19937_64 rng(o.seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<glm::dvec2> particles;
  for (int k = 0; k < o.particle_count; ++k) {
    const double r = r_pupil * std::sqrt(u(rng));
    const double t = 2.0 * std::numbers::pi * u(rng);
    particles.push_back({r * std::cos(t), r * std::sin(t)});
  }
  const double pr_mm = o.particle_radius_um * 1e-3;
  const double fibre_halfwidth = 0.5 * dx_mm;  // a fibre boundary is one sample wide
  fftwf_complex* field = fftwf_alloc_complex(static_cast<std::size_t>(n) * static_cast<std::size_t>(n));
  for (int row = 0; row < n; ++row) {
    // Pupil plane: +y up; row 0 at the top.
    const double y = (n / 2 - row) * dx_mm;
    for (int col = 0; col < n; ++col) {
      const double x = (col - n / 2) * dx_mm;
      const double r = std::hypot(x, y);
      double amp = 0.0;
      if (r <= r_pupil) {
        const SubAperture* c = ap.at({x, y});
        amp = c ? std::sqrt(std::max(0.0, c->T)) : 1.0;
        if (o.fibre_count > 0 && r > o.fibre_start_mm) {
          // Distance to the nearest radial line, along the circle of radius r.
          const double period = 2.0 * std::numbers::pi / o.fibre_count;
          const double phase = std::fmod(std::atan2(y, x) + 2.0 * std::numbers::pi, period);
          const double d = std::min(phase, period - phase) * r;
          if (d <= fibre_halfwidth) amp *= 1.0 - o.fibre_depth;
        }
      }
      // (-1)^(row + col) puts the zero frequency at the grid's centre.
      const double sign = ((row + col) & 1) ? -1.0 : 1.0;
      field[row * n + col][0] = static_cast<float>(amp * sign);
      field[row * n + col][1] = 0.0f;
    }
  }
  // The particles, drawn over the field (each covers a few samples).
  const int reach = static_cast<int>(std::ceil(pr_mm / dx_mm)) + 1;
  for (const glm::dvec2& p : particles) {
    const int pc = static_cast<int>(std::lround(p.x / dx_mm)) + n / 2;
    const int pr = n / 2 - static_cast<int>(std::lround(p.y / dx_mm));
    for (int row = std::max(0, pr - reach); row <= std::min(n - 1, pr + reach); ++row) {
      for (int col = std::max(0, pc - reach); col <= std::min(n - 1, pc + reach); ++col) {
        const double x = (col - n / 2) * dx_mm;
        const double y = (n / 2 - row) * dx_mm;
        if (std::hypot(x - p.x, y - p.y) <= pr_mm) {
          field[row * n + col][0] = 0.0f;
          field[row * n + col][1] = 0.0f;
        }
      }
    }
  }
  fftwf_plan plan = fftwf_plan_dft_2d(n, n, field, field, FFTW_FORWARD, FFTW_ESTIMATE);
  fftwf_execute(plan);
  fftwf_destroy_plan(plan);
  GlarePattern g;
  g.grid = n;
  g.reference_nm = o.reference_nm;
  g.step_rad = o.reference_nm * 1e-9 / (n * dx_mm * 1e-3);
  g.intensity.resize(static_cast<std::size_t>(n) * static_cast<std::size_t>(n));
  // A raised-cosine window from 0.6 to 1.0 of the inscribed circle: the
  // pattern ends smoothly and round, not at the square edge of the FFT's
  // domain, where its tail (and whatever the sampling aliased there) would
  // draw a box round every bright light.
  double sum = 0.0;
  const double r_edge = n / 2 - 1;
  for (int row = 0; row < n; ++row) {
    for (int col = 0; col < n; ++col) {
      const std::size_t k = static_cast<std::size_t>(row) * n + col;
      const double r = std::hypot(row - n / 2, col - n / 2) / r_edge;
      const double win = r <= 0.6 ? 1.0 : (r >= 1.0 ? 0.0 : 0.5 * (1.0 + std::cos(std::numbers::pi * (r - 0.6) / 0.4)));
      const double v = win * (double(field[k][0]) * field[k][0] + double(field[k][1]) * field[k][1]);
      g.intensity[k] = static_cast<float>(v);
      sum += v;
    }
  }
  fftwf_free(field);
  if (sum > 0.0) {
    for (float& v : g.intensity) v = static_cast<float>(v / sum);
  }
  // Orientation: output row k is the spatial frequency (k - n/2) / (n dx)
  // conjugate to the pupil's row coordinate; the intensity of a real
  // aperture's transform is point-symmetric, so it is the same pattern
  // whether the eye's inversion is applied or not.
  return g;
}

Kernel glare_kernel(const GlarePattern& g, const std::vector<double>& nm, double deg_per_px) {
  const double lmax = *std::max_element(nm.begin(), nm.end());
  const double step_deg_max = g.step_rad * (lmax / g.reference_nm) * 180.0 / std::numbers::pi;
  const int radius = static_cast<int>(std::ceil((g.grid / 2) * step_deg_max / deg_per_px)) + 1;
  Kernel k = Kernel::zeros(radius);
  // Each sample stands for a square of side step_px round its scaled
  // position; its light goes to the pixels that square overlaps, in
  // proportion to the overlap (box integration: no blur is added, and the
  // pattern's scale changes smoothly with the wavelength). Separable.
  auto overlaps = [&](double p, double step, int& first, std::vector<float>& w) {
    const double lo = p - 0.5 * step, hi = p + 0.5 * step;
    first = static_cast<int>(std::floor(lo + 0.5));
    const int last = static_cast<int>(std::floor(hi + 0.5));
    w.clear();
    for (int q = first; q <= last; ++q) {
      w.push_back(static_cast<float>((std::min(hi, q + 0.5) - std::max(lo, q - 0.5)) / step));
    }
  };
  // The overlaps depend on the row or the column alone: computed once per
  // wavelength.
  std::vector<int> first(static_cast<std::size_t>(g.grid));
  std::vector<std::vector<float>> over(static_cast<std::size_t>(g.grid));
  for (double l : nm) {
    const double step_px = g.step_rad * (l / g.reference_nm) * 180.0 / std::numbers::pi / deg_per_px;
    for (int i = 0; i < g.grid; ++i) overlaps((i - g.grid / 2) * step_px, step_px, first[static_cast<std::size_t>(i)], over[static_cast<std::size_t>(i)]);
    for (int row = 0; row < g.grid; ++row) {
      const std::vector<float>& wy = over[static_cast<std::size_t>(row)];
      const int y0 = first[static_cast<std::size_t>(row)];
      for (int col = 0; col < g.grid; ++col) {
        const float v = g.intensity[static_cast<std::size_t>(row * g.grid + col)];
        if (v == 0.0f) continue;
        const std::vector<float>& wx = over[static_cast<std::size_t>(col)];
        const int x0 = first[static_cast<std::size_t>(col)];
        for (std::size_t b = 0; b < wy.size(); ++b) {
          const int y = y0 + static_cast<int>(b);
          if (std::abs(y) > radius) continue;
          for (std::size_t a = 0; a < wx.size(); ++a) {
            const int x = x0 + static_cast<int>(a);
            if (std::abs(x) <= radius) k.at(x, y) += v * wy[b] * wx[a];
          }
        }
      }
    }
  }
  const double s = k.sum();
  for (float& v : k.w) v = static_cast<float>(v / s);
  return k;
}

double spread_share(const Kernel& k) { return 1.0 - k.at(0, 0); }

}  // namespace catra::render
