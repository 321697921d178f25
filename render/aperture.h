// The eye's aperture as the renderer sees it (the paper's section 4): the
// pupil cut into sub-apertures, each with the lens fields the light crossing
// it meets. Built from a map set (a session's maps.json, or `catra truth`'s)
// or from an eye file at fine sampling (the reference "photograph" of the
// paper's Figure 5 in simulation).
#pragma once

#include <map>
#include <string>
#include <utility>
#include <vector>

#include <glm/vec2.hpp>

#include "engine/core/map_set.h"
#include "observers/eye.h"

namespace catra::render {

// One sub-aperture: a square of the lens lattice. Its PSF in visual angle is
// `T delta + S g(sigma)` (g a circular Gaussian, per-axis SD sigma_deg, as
// eye-model.md 2 and the kappa of section 4 define it), and its light is
// `weight` of the pupil's.
struct SubAperture {
  int i = 0;                   // lattice index: lens position = (i, j) * lattice_mm
  int j = 0;
  glm::dvec2 lens_mm{0.0, 0.0};  // g_i of Eq. 4, lens plane (eye-model.md 1)
  // Its share of the light entering the eye: the area of the square inside
  // the pupil times the Stiles-Crawford factor eta(r) = 10^(-rho r^2)
  // (eye-model.md 6), normalised so that the weights of all sub-apertures sum
  // to 1 for a clear lens.
  double weight = 0.0;
  double T = 1.0;          // direct transmission
  double S = 0.0;          // forward-scattered fraction
  double sigma_deg = 0.0;  // RMS spread of the scattered light (per axis)
};

struct Aperture {
  std::string source;        // "maps FILE", "truth of EYE on PROTO", "eye EYE sampled at X mm"
  double pupil_radius_mm = 0.0;
  double lattice_mm = 0.0;   // side of a sub-aperture
  double stiles_crawford_rho = 0.05;
  std::vector<SubAperture> cells;
  // Whether scatter was known. A map set with attenuation but no PSF maps
  // (a prototype that measured no PSF) gives T = 1 - a, S = 0: the light the
  // cataract takes is taken, but where it goes is unknown, and the view says so.
  bool scatter_known = true;
  // Cells of the map set inside the pupil without an attenuation estimate,
  // taken as clear.
  int cells_assumed_clear = 0;
  // Cells whose measured (a, beta, sigma) asked for more than all the light
  // (T + S > 1), clipped to T + S = 1.
  int cells_clipped = 0;

  // Energy that reaches the retina: sum of weight (T + S); 1 for a clear lens.
  double transmitted_share() const;
  // Largest |g_i| of a sub-aperture with light, mm.
  double max_lens_radius_mm() const;
  // The number of distinct PSFs (T, S, sigma) among the sub-apertures, to
  // 1e-4: the apertures the renderer merges cells into.
  int distinct_psfs() const;
  // The sub-aperture holding a lens point, or nullptr beyond the lattice.
  const SubAperture* at(glm::dvec2 lens_mm) const;

  std::map<std::pair<int, int>, int> index;  // (i, j) -> position in cells
};

// From a map set: each cell's square of side pitch, its share of the
// measured pupil, and T, S from the maps. With a = attenuation, beta =
// psf_beta, sigma = psf_sigma_deg (eye-model.md 5): a = 1 - (T + S kappa),
// beta = S / (T + S) give U = T + S = (1 - a) / (1 - beta (1 - kappa)),
// T = (1 - beta) U, S = beta U. Without PSF maps: T = 1 - a, S = 0.
// `rho` is the Stiles-Crawford coefficient (per mm^2; the population's 0.05
// for a measured person, whose own is not measured).
Aperture aperture_from_maps(const MapSet& maps, double rho, const std::string& source);

// From an eye file directly: a lattice of `sample_mm` squares over the pupil,
// each with the lens fields at its centre (eye-model.md 3, point values, not
// footprint means) and the eye's own Stiles-Crawford coefficient.
Aperture aperture_from_eye(const Eye& eye, double sample_mm);

// The clear lens of a pupil (every T = 1): the reference of "returns the input".
Aperture clear_aperture(double pupil_radius_mm, double sample_mm, double rho);

}  // namespace catra::render
