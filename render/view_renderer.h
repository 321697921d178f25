// How the measured eye sees a scene (the paper's section 4): the image split
// into depth layers (Eq. 5), each convolved with the PSF of its depth
// (Eq. 4, depth_psf.h) and, with glare on, the aperture's diffraction pattern
// (glare.h), then summed (Eq. 6).
//
// Beyond the paper: the sum is a normalised convolution. Each layer's mask is
// convolved with the same kernel as its light, and the view is the sum of the
// layers' light divided by the sum of their convolved masks, times the share
// of the light the lens passes. Where a layer's blur leaves its own region
// the masks overlap and share the pixel; where it pulls back from an edge the
// division fills the seam; so depth edges (and the frame's border) show
// neither dark nor bright seams. Away from depth edges and the border the
// division is by 1 and the light is conserved exactly.
//
// Model no more than the scene needs: depth layers only where the scene has
// depth, spaced so that the PSFs of neighbouring layers differ by less than
// half a pixel (every offset B g_i changes by < 0.5 px between them); a layer
// whose kernel is the identity (a clear lens in focus, glare off) is copied,
// not convolved; a scene at one depth is one convolution per channel.
#pragma once

#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "engine/base/error.h"
#include "render/aperture.h"
#include "render/glare.h"

namespace catra::render {

// A linear-light RGB image, interleaved, rows from the top.
struct Image {
  int width = 0;
  int height = 0;
  std::vector<float> rgb;
  float& at(int x, int y, int c) { return rgb[(static_cast<std::size_t>(y) * width + x) * 3 + c]; }
  float at(int x, int y, int c) const { return rgb[(static_cast<std::size_t>(y) * width + x) * 3 + c]; }
};

struct Scene {
  Image radiance;
  // Distance of each pixel in metres (+inf for the sky); empty: every pixel
  // at `uniform_depth_m`.
  std::vector<float> depth_m;
  double uniform_depth_m = std::numeric_limits<double>::infinity();
};

struct RenderOptions {
  double fov_deg = 40.0;           // horizontal field of view of the image
  double accommodation_d = 0.0;    // A of Eq. 4: the eye focuses at 1/A m
  bool glare = true;
  GlareOptions glare_options;
  int threads = 0;                 // 0: the machine's cores
  int max_layers = 64;             // beyond it the spacing widens (said in the info)
  // Scatter lobes of sigma >= coarse_sigma_px are convolved on a grid
  // coarse_factor times coarser (box-averaged down, bilinear up, each lobe
  // drawn narrower by the variance that adds, so it arrives with its own
  // width), which keeps the fine FFT as small as the direct light and glare
  // need. They are not convolved with the glare, which moves a few percent
  // of their light by less than their width. coarse_factor 1 turns it off.
  int coarse_factor = 4;
  double coarse_sigma_px = 12.0;
  // Called with (fraction done, what is being done).
  std::function<void(double, const std::string&)> progress;
};

struct LayerInfo {
  double defocus_d = 0.0;  // B of Eq. 4
  long pixels = 0;
  int kernel_radius_px = 0;
  int impulses = 0;        // direct-light lobes after merging coincident sub-apertures
  int gaussians = 0;       // scatter lobes after merging
  bool convolved = false;  // false: identity kernel, copied
};

struct RenderInfo {
  double deg_per_px = 0.0;
  double layer_spacing_d = 0.0;   // 0 when the aperture has no extent (one layer holds all)
  bool spacing_widened = false;   // max_layers forced a spacing wider than half a pixel
  std::vector<LayerInfo> layers;
  int sub_apertures = 0;
  int apertures = 0;              // distinct PSFs among the sub-apertures
  double transmitted_share = 1.0;
  bool scatter_known = true;
  bool glare = false;
  double glare_share[3] = {0.0, 0.0, 0.0};  // light the glare kernel moves off its centre pixel, per channel
  int fft_width = 0;
  int fft_height = 0;
  int coarse_fft_width = 0;   // 0: no lobe was wide enough for the coarse grid
  int coarse_fft_height = 0;
  int forward_ffts = 0;
  int inverse_ffts = 0;
  double energy_in[3] = {0.0, 0.0, 0.0};
  double energy_out[3] = {0.0, 0.0, 0.0};
};

struct View {
  Image image;
  RenderInfo info;
};

Result<View> render_view(const Scene& scene, const Aperture& aperture, const RenderOptions& options);

// The defocus B = 1/depth - A of every pixel (Eq. 4), diopters.
std::vector<float> defocus_map(const Scene& scene, double accommodation_d);

}  // namespace catra::render
