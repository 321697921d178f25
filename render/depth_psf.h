// The PSF of the eye for one depth (the paper's Eq. 4): each sub-aperture's
// PSF, T delta + S g(sigma), shifted by defocus, weighted by its share of the
// light, summed.
#pragma once

#include <limits>
#include <vector>

#include "render/aperture.h"
#include "render/kernel.h"

namespace catra::render {

// Visual-angle offset of sub-aperture g's image for a defocus of B diopters
// (B = 1/depth - accommodation, Eq. 4), in degrees, +x right and +y up in
// the visual field. A ray from a point at distance 1/(A + B) through lens
// height g meets the retina of an eye focused at 1/A at height g f_e B
// (thin-lens, paraxial), which the brain reads as the direction -B g (the
// retinal image is inverted): so a near point's blur draws the pupil
// point-reflected, and a far point's (B < 0) upright. |B g| is the paper's
// Eq. 4 (2 mm at 1 D: 0.1146 deg).
glm::dvec2 defocus_offset_deg(glm::dvec2 lens_mm, double defocus_d);

// A scatter lobe: weight, centre and per-axis SD in (fine) pixels.
struct GaussianLobe {
  double weight = 0.0;
  double x_px = 0.0;
  double y_px = 0.0;
  double sigma_px = 0.0;
};

struct DepthPsf {
  // The kernel and the wide lobes together sum to 1: the kernel holds the
  // direct light and the narrow lobes; `wide` the lobes of sigma >=
  // wide_sigma_px, which the renderer convolves on a coarser grid.
  Kernel kernel;
  std::vector<GaussianLobe> wide;
  int wide_radius_px = 0;   // their reach (6 sigma past the farthest centre), fine pixels
  double transmitted = 1.0; // the light that reaches the retina (its sum before normalising)
  int gaussians = 0;        // scatter lobes drawn after merging coincident ones
  int impulses = 0;         // direct-light impulses drawn after merging
};

// The depth PSF on a grid of `deg_per_px`, kernel radius at most `max_radius_px`
// (scatter beyond it is truncated; the Gaussian is drawn to 6 sigma, where it
// is 1.5e-8 of its peak, so that a light source 1e5 times brighter than the
// scene shows no edge to its halo; each
// sub-aperture's lobe is renormalised to its S so no light is lost). Direct
// light lands by bilinear splatting (exact for whole-pixel offsets: in focus, a
// unit impulse). Coincident lobes (offset to 1/64 pixel, same sigma to 1e-4
// deg) are merged: the "cells with equal PSFs merged into one aperture".
DepthPsf depth_psf(const Aperture& aperture, double defocus_d, double deg_per_px, int max_radius_px,
                   double wide_sigma_px = std::numeric_limits<double>::infinity());

// Adds lobes to a kernel on a grid `factor` times coarser than the fine
// pixels their positions and widths are in (factor 1: the fine grid).
void draw_lobes(const std::vector<GaussianLobe>& lobes, double factor, Kernel& kernel);

}  // namespace catra::render
