// The PSF of the eye for one depth (the paper's Eq. 4): each sub-aperture's
// PSF, T delta + S g(sigma), shifted by defocus, weighted by its share of the
// light, summed.
#pragma once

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

struct DepthPsf {
  Kernel kernel;            // normalised to sum 1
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
DepthPsf depth_psf(const Aperture& aperture, double defocus_d, double deg_per_px, int max_radius_px);

}  // namespace catra::render
