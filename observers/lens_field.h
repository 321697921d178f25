// The lens fields of an eye and their means over a beam's footprint
// (eye-model.md sections 3 and 4), and the quantities derived from them.
#pragma once

#include <glm/vec2.hpp>

#include "observers/eye.h"

namespace catra {

// The foveal test spot radius R_F (eye-model.md 4).
inline constexpr double kFovealSpotRadiusDeg = 0.25;

// Fields at one point of the lens (eye-model.md 3).
struct LensPoint {
  double t = 1.0;          // direct transmission
  double s = 0.0;          // forward-scattered fraction
  double sigma_deg = 0.0;  // RMS spread of the scattered light
};
LensPoint lens_at(const Eye& eye, glm::dvec2 xy_mm);

// Means over a beam's footprint disk (eye-model.md 4).
struct Footprint {
  double T = 1.0;
  double S = 0.0;
  double Sigma_deg = 0.0;
  // <s sigma^2>, kept so footprints can be combined exactly.
  double s_sigma2 = 0.0;
};

// Uniform average over the disk of radius `radius_mm` around `center_mm`
// (real lens frame). Exact (the centre value) where every region is constant
// over the disk; elsewhere a product rule: Gauss-Legendre in r^2 (so the
// nodes are uniform in area) times the trapezoid rule in angle, 40 x 128 nodes.
Footprint footprint_means(const Eye& eye, glm::dvec2 center_mm, double radius_mm);

// kappa(Sigma) = 1 - exp(-R_F^2 / (2 Sigma^2)), 0 when Sigma = 0 (eye-model.md 4).
double kappa(double sigma_deg);

// T + S kappa(Sigma): the share of the beam's light in the foveal spot.
double foveal_share(const Footprint& f);
// a = 1 - (T + S kappa(Sigma)) (eye-model.md 5).
double attenuation(const Footprint& f);
// beta = S / (T + S); NaN where T + S = 0.
double psf_beta(const Footprint& f);

}  // namespace catra
