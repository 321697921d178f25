#include "render/view_renderer.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numbers>
#include <thread>

#include "render/depth_psf.h"
#include "render/fft_grid.h"

namespace catra::render {
namespace {

// Runs fn(0 .. n-1) on up to `threads` threads; each index writes only its
// own results, so the outcome does not depend on the thread count.
void parallel_for(int n, int threads, const std::function<void(int)>& fn) {
  const int t = std::max(1, std::min(threads, n));
  if (t == 1) {
    for (int i = 0; i < n; ++i) fn(i);
    return;
  }
  std::vector<std::thread> pool;
  for (int w = 0; w < t; ++w) {
    pool.emplace_back([&, w] {
      for (int i = w; i < n; i += t) fn(i);
    });
  }
  for (std::thread& th : pool) th.join();
}

void multiply_add(FftGrid::Spectrum& acc, const FftGrid::Spectrum& a, const FftGrid::Spectrum& b,
                  const FftGrid::Spectrum* c) {
  if (c) {
    for (std::size_t k = 0; k < acc.size(); ++k) acc[k] += a[k] * b[k] * (*c)[k];
  } else {
    for (std::size_t k = 0; k < acc.size(); ++k) acc[k] += a[k] * b[k];
  }
}

}  // namespace

std::vector<float> defocus_map(const Scene& scene, double accommodation_d) {
  const std::size_t n = static_cast<std::size_t>(scene.radiance.width) * scene.radiance.height;
  std::vector<float> b(n);
  for (std::size_t k = 0; k < n; ++k) {
    const double d = scene.depth_m.empty() ? scene.uniform_depth_m : scene.depth_m[k];
    b[k] = static_cast<float>((std::isinf(d) ? 0.0 : 1.0 / d) - accommodation_d);
  }
  return b;
}

Result<View> render_view(const Scene& scene, const Aperture& aperture, const RenderOptions& o) {
  const int w = scene.radiance.width;
  const int h = scene.radiance.height;
  if (w <= 0 || h <= 0 || scene.radiance.rgb.size() != static_cast<std::size_t>(w) * h * 3) {
    return Error{"render: the scene's image is empty or not RGB"};
  }
  if (!scene.depth_m.empty() && scene.depth_m.size() != static_cast<std::size_t>(w) * h) {
    return Error{"render: the depth map is " + std::to_string(scene.depth_m.size()) + " pixels, the image " +
                 std::to_string(w * h)};
  }
  for (float d : scene.depth_m) {
    if (!(d > 0.0f)) return Error{"render: every depth must be > 0 metres (+inf for the sky); found " + std::to_string(d)};
  }
  if (!(o.fov_deg > 0.0 && o.fov_deg < 180.0)) return Error{"render: --fov-deg must be in (0, 180)"};
  const int threads = o.threads > 0 ? o.threads : std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  auto progress = [&](double f, const std::string& what) {
    if (o.progress) o.progress(f, what);
  };

  View view;
  RenderInfo& info = view.info;
  info.deg_per_px = o.fov_deg / w;
  info.sub_apertures = static_cast<int>(aperture.cells.size());
  info.apertures = aperture.distinct_psfs();
  info.transmitted_share = aperture.transmitted_share();
  info.scatter_known = aperture.scatter_known;
  info.glare = o.glare;
  const std::size_t n = static_cast<std::size_t>(w) * h;

  // Depth layers (Eq. 5): B quantised in steps under which no sub-aperture's
  // offset |B g| moves by half a pixel.
  const std::vector<float> b = defocus_map(scene, o.accommodation_d);
  const double g_max_m = aperture.max_lens_radius_mm() * 1e-3;
  const double px_rad = info.deg_per_px * std::numbers::pi / 180.0;
  const auto [bmin_it, bmax_it] = std::minmax_element(b.begin(), b.end());
  const double b_min = *bmin_it;
  const double b_max = *bmax_it;
  double spacing = g_max_m > 0.0 ? 0.5 * px_rad / g_max_m : 0.0;
  if (spacing > 0.0 && (b_max - b_min) / spacing + 1 > o.max_layers) {
    spacing = (b_max - b_min) / (o.max_layers - 1);
    info.spacing_widened = true;
  }
  info.layer_spacing_d = spacing;
  std::vector<int> layer_of(n, 0);
  std::map<long, int> layer_index;  // quantised B -> layer
  for (std::size_t k = 0; k < n; ++k) {
    const long q = spacing > 0.0 ? std::lround((b[k] - b_min) / spacing) : 0;
    layer_of[k] = static_cast<int>(q);
    layer_index[q] = 0;
  }
  {
    int li = 0;
    for (auto& [q, idx] : layer_index) {
      idx = li++;
      LayerInfo L;
      L.defocus_d = spacing > 0.0 ? b_min + q * spacing : b_min;
      info.layers.push_back(L);
    }
  }
  for (std::size_t k = 0; k < n; ++k) {
    layer_of[k] = layer_index[layer_of[k]];
    ++info.layers[static_cast<std::size_t>(layer_of[k])].pixels;
  }
  const int nl = static_cast<int>(info.layers.size());

  // The PSF of every layer.
  const bool coarse = o.coarse_factor > 1;
  const int max_radius = std::max(w, h) / 2;
  std::vector<DepthPsf> psfs(static_cast<std::size_t>(nl));
  parallel_for(nl, threads, [&](int l) {
    psfs[static_cast<std::size_t>(l)] = depth_psf(aperture, info.layers[static_cast<std::size_t>(l)].defocus_d, info.deg_per_px, max_radius,
                                                  coarse ? o.coarse_sigma_px : std::numeric_limits<double>::infinity());
  });
  progress(0.05, "depth PSFs");

  // Glare kernels, one per channel.
  std::vector<Kernel> glare(3, Kernel::identity());
  if (o.glare) {
    const GlarePattern pattern = glare_pattern(aperture, o.glare_options);
    parallel_for(3, threads, [&](int c) {
      glare[static_cast<std::size_t>(c)] = glare_kernel(pattern, channel_wavelengths_nm(c), info.deg_per_px);
    });
    for (int c = 0; c < 3; ++c) info.glare_share[c] = spread_share(glare[static_cast<std::size_t>(c)]);
  }
  progress(0.15, "glare");

  const double e = info.transmitted_share;
  // Planar channels and masks.
  std::vector<std::vector<float>> plane(3, std::vector<float>(n));
  for (std::size_t k = 0; k < n; ++k) {
    for (int c = 0; c < 3; ++c) plane[static_cast<std::size_t>(c)][k] = scene.radiance.rgb[k * 3 + c];
  }
  for (int c = 0; c < 3; ++c) {
    for (float v : plane[static_cast<std::size_t>(c)]) info.energy_in[c] += v;
  }
  // The light and mask sums of the layers copied without convolution.
  std::vector<std::vector<float>> num(3, std::vector<float>(n, 0.0f));
  std::vector<float> den(n, 0.0f);
  int kernel_radius = 0;
  std::vector<int> convolved;
  std::vector<int> coarse_layers;
  int coarse_radius = 0;
  // The coarse grid: each layer's wide lobes convolved with its light and
  // mask box-averaged by coarse_factor, the sums interpolated back up and
  // added to num and den.
  auto add_coarse_scatter = [&](const std::vector<int>& layers, int radius_fine) {
    const int f = o.coarse_factor;
    const int wl = (w + f - 1) / f;
    const int hl = (h + f - 1) / f;
    const int rl = radius_fine / f + 2;
    const FftGrid grid(wl, hl, rl);
    info.coarse_fft_width = grid.padded_width();
    info.coarse_fft_height = grid.padded_height();
    const std::size_t nlow = static_cast<std::size_t>(wl) * hl;
    std::vector<FftGrid::Spectrum> acc(4, FftGrid::Spectrum(grid.spectrum_size()));
    for (int l : layers) {
      std::vector<std::vector<float>> low(4, std::vector<float>(nlow, 0.0f));
      const float inv_area = 1.0f / static_cast<float>(f * f);
      for (int y = 0; y < h; ++y) {
        for (int x = 0; x < w; ++x) {
          const std::size_t k = static_cast<std::size_t>(y) * w + x;
          if (layer_of[k] != l) continue;
          const std::size_t q = static_cast<std::size_t>(y / f) * wl + x / f;
          low[3][q] += inv_area;
          for (int c = 0; c < 3; ++c) low[static_cast<std::size_t>(c)][q] += inv_area * plane[static_cast<std::size_t>(c)][k];
        }
      }
      Kernel kl = Kernel::zeros(rl);
      draw_lobes(psfs[static_cast<std::size_t>(l)].wide, f, kl);
      std::vector<FftGrid::Spectrum> spec(5);
      parallel_for(5, threads, [&](int t) {
        spec[static_cast<std::size_t>(t)] = t == 4 ? grid.kernel_spectrum(kl) : grid.image_spectrum(low[static_cast<std::size_t>(t)].data());
      });
      info.forward_ffts += 5;
      parallel_for(4, threads, [&](int t) { multiply_add(acc[static_cast<std::size_t>(t)], spec[static_cast<std::size_t>(t)], spec[4], nullptr); });
    }
    std::vector<std::vector<float>> back(4);
    parallel_for(4, threads, [&](int t) { back[static_cast<std::size_t>(t)] = grid.inverse(acc[static_cast<std::size_t>(t)]); });
    info.inverse_ffts += 4;
    // Bilinear up: fine pixel x's centre is at (x + 0.5) / f - 0.5 coarse pixels.
    for (int y = 0; y < h; ++y) {
      const double v = std::clamp((y + 0.5) / f - 0.5, 0.0, hl - 1.0);
      const int y0 = std::min(static_cast<int>(v), hl - 1);
      const int y1 = std::min(y0 + 1, hl - 1);
      const float ay = static_cast<float>(v - y0);
      for (int x = 0; x < w; ++x) {
        const double u = std::clamp((x + 0.5) / f - 0.5, 0.0, wl - 1.0);
        const int x0 = std::min(static_cast<int>(u), wl - 1);
        const int x1 = std::min(x0 + 1, wl - 1);
        const float ax = static_cast<float>(u - x0);
        auto sample = [&](const std::vector<float>& img) {
          const float a = img[static_cast<std::size_t>(y0) * wl + x0] * (1 - ax) + img[static_cast<std::size_t>(y0) * wl + x1] * ax;
          const float b = img[static_cast<std::size_t>(y1) * wl + x0] * (1 - ax) + img[static_cast<std::size_t>(y1) * wl + x1] * ax;
          return a * (1 - ay) + b * ay;
        };
        const std::size_t k = static_cast<std::size_t>(y) * w + x;
        for (int c = 0; c < 3; ++c) num[static_cast<std::size_t>(c)][k] += sample(back[static_cast<std::size_t>(c)]);
        den[k] += sample(back[3]);
      }
    }
  };
  for (int l = 0; l < nl; ++l) {
    LayerInfo& L = info.layers[static_cast<std::size_t>(l)];
    const DepthPsf& p = psfs[static_cast<std::size_t>(l)];
    L.kernel_radius_px = p.kernel.radius;
    L.impulses = p.impulses;
    L.gaussians = p.gaussians;
    // A kernel that is an impulse at the centre alone (a clear lens in
    // focus, or one whose only spread is coarse scatter) is a scaling: the
    // layer is copied, not convolved.
    const float centre = p.kernel.at(0, 0);
    const bool impulse = std::abs(p.kernel.sum() - centre) < 1e-12;
    L.convolved = !(impulse && !o.glare);
    if (L.convolved) {
      convolved.push_back(l);
      kernel_radius = std::max(kernel_radius, p.kernel.radius + glare[0].radius);
    } else {
      for (std::size_t k = 0; k < n; ++k) {
        if (layer_of[k] != l) continue;
        den[k] += centre;
        for (int c = 0; c < 3; ++c) num[static_cast<std::size_t>(c)][k] += centre * plane[static_cast<std::size_t>(c)][k];
      }
    }
    if (!p.wide.empty()) coarse_layers.push_back(l);
    coarse_radius = std::max(coarse_radius, p.wide_radius_px);
  }
  if (!coarse_layers.empty()) {
    add_coarse_scatter(coarse_layers, coarse_radius);
  }

  if (!convolved.empty()) {
    const FftGrid grid(w, h, kernel_radius);
    info.fft_width = grid.padded_width();
    info.fft_height = grid.padded_height();
    std::vector<FftGrid::Spectrum> glare_f;
    if (o.glare) {
      glare_f.resize(3);
      parallel_for(3, threads, [&](int c) { glare_f[static_cast<std::size_t>(c)] = grid.kernel_spectrum(glare[static_cast<std::size_t>(c)]); });
      info.forward_ffts += 3;
    }
    // Accumulators: light per channel, masks per channel (one when no glare:
    // every channel's kernel is then the same).
    const int nd = o.glare ? 3 : 1;
    std::vector<FftGrid::Spectrum> acc_num(3, FftGrid::Spectrum(grid.spectrum_size()));
    std::vector<FftGrid::Spectrum> acc_den(static_cast<std::size_t>(nd), FftGrid::Spectrum(grid.spectrum_size()));
    std::vector<float> layer_plane[4];
    for (std::size_t li = 0; li < convolved.size(); ++li) {
      const int l = convolved[li];
      // The layer's mask and light.
      for (auto& v : layer_plane) v.assign(n, 0.0f);
      for (std::size_t k = 0; k < n; ++k) {
        if (layer_of[k] != l) continue;
        layer_plane[3][k] = 1.0f;
        for (int c = 0; c < 3; ++c) layer_plane[c][k] = plane[static_cast<std::size_t>(c)][k];
      }
      std::vector<FftGrid::Spectrum> spec(5);
      parallel_for(5, threads, [&](int t) {
        spec[static_cast<std::size_t>(t)] = t == 4 ? grid.kernel_spectrum(psfs[static_cast<std::size_t>(l)].kernel)
                                                  : grid.image_spectrum(layer_plane[t].data());
      });
      info.forward_ffts += 5;
      parallel_for(3 + nd, threads, [&](int t) {
        if (t < 3) {
          multiply_add(acc_num[static_cast<std::size_t>(t)], spec[static_cast<std::size_t>(t)], spec[4],
                       o.glare ? &glare_f[static_cast<std::size_t>(t)] : nullptr);
        } else {
          const int c = t - 3;
          multiply_add(acc_den[static_cast<std::size_t>(c)], spec[3], spec[4], o.glare ? &glare_f[static_cast<std::size_t>(c)] : nullptr);
        }
      });
      progress(0.15 + 0.75 * static_cast<double>(li + 1) / static_cast<double>(convolved.size()),
               "layer " + std::to_string(li + 1) + " of " + std::to_string(convolved.size()));
    }
    std::vector<std::vector<float>> inv(static_cast<std::size_t>(3 + nd));
    parallel_for(3 + nd, threads, [&](int t) {
      inv[static_cast<std::size_t>(t)] = grid.inverse(t < 3 ? acc_num[static_cast<std::size_t>(t)] : acc_den[static_cast<std::size_t>(t - 3)]);
    });
    info.inverse_ffts += 3 + nd;
    view.image.width = w;
    view.image.height = h;
    view.image.rgb.assign(n * 3, 0.0f);
    for (std::size_t k = 0; k < n; ++k) {
      for (int c = 0; c < 3; ++c) {
        const double nu = double(num[static_cast<std::size_t>(c)][k]) + inv[static_cast<std::size_t>(c)][k];
        const double de = double(den[k]) + inv[static_cast<std::size_t>(3 + (nd == 3 ? c : 0))][k];
        view.image.rgb[k * 3 + c] = de > 1e-6 ? static_cast<float>(e * nu / de) : 0.0f;
      }
    }
  } else {
    view.image.width = w;
    view.image.height = h;
    view.image.rgb.assign(n * 3, 0.0f);
    for (std::size_t k = 0; k < n; ++k) {
      for (int c = 0; c < 3; ++c) {
        // With copied layers alone den is 1 everywhere (the layers partition
        // the image), and a clear lens in focus gives the input bit for bit.
        const float nu = num[static_cast<std::size_t>(c)][k];
        const float de = den[k];
        view.image.rgb[k * 3 + c] = (e == 1.0 && de == 1.0f) ? nu : (de > 1e-6f ? static_cast<float>(e * nu / de) : 0.0f);
      }
    }
  }
  for (std::size_t k = 0; k < n; ++k) {
    for (int c = 0; c < 3; ++c) info.energy_out[c] += view.image.rgb[k * 3 + c];
  }
  progress(1.0, "done");
  return view;
}

}  // namespace catra::render
