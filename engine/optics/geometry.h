// The optics of the light-field display (prototypes.md, the paper's Figure 3,
// Eq. 1 and Eq. 2), in GLM vectors.
//
// Two frames on the lens plane: the device's nominal frame, computed with the
// assumed c = 0.5 mm and f_e = 24 mm of a default eye, in which cell (i, j) is
// at (i, j) * pitch; and the real frame of a given eye, which the simulated
// person and the truth maps use (eye-model.md 5).
#pragma once

#include <vector>

#include <glm/vec2.hpp>

#include "engine/core/stimulus.h"
#include "engine/optics/prototype.h"

namespace catra {

// What the device assumes of an eye to place its dots (eye-model.md 2 defaults).
inline constexpr double kAssumedCorneaToLensMm = 0.5;
inline constexpr double kAssumedAxialLengthMm = 24.0;

// Eq. 1 with the paper's thin-lens approximation: a dot at far-layer position
// u (mm from the axis) crosses the lens plane at
//   v = u (f_l / f_m) (1 - c / f_e).
glm::dvec2 lens_from_far_layer_mm(const Prototype& p, glm::dvec2 u_mm,
                                  double cornea_to_lens_mm = kAssumedCorneaToLensMm,
                                  double axial_length_mm = kAssumedAxialLengthMm);
// Its inverse.
glm::dvec2 far_layer_from_lens_mm(const Prototype& p, glm::dvec2 v_mm,
                                  double cornea_to_lens_mm = kAssumedCorneaToLensMm,
                                  double axial_length_mm = kAssumedAxialLengthMm);

// Far-layer pixel (offset from the axis pixel) to nominal lens position, and
// the nearest pixel to a nominal lens position.
glm::dvec2 lens_from_pixel_mm(const Prototype& p, Cell pixel);
Cell pixel_from_lens(const Prototype& p, glm::dvec2 v_mm);

// Scanning pitch on the lens: one far-layer pixel, p (f_l / f_m)(1 - c / f_e),
// with the device's assumed c and f_e.
double scan_pitch_mm(const Prototype& p);

// Beam footprint radius on the lens for a dot of radius k pixels:
// (k + 1/2) p (f_l / f_m); `beam_radius_mm` of the prototype file, when set,
// replaces the one-pixel value and widens by p (f_l / f_m) per pixel of k.
double beam_radius_mm(const Prototype& p, int dot_radius_px = 0);

// A nominal lens position as the beam really crosses an eye with its own c and
// f_e: v * (1 - c / f_e) / (1 - 0.5 / 24) (eye-model.md 5).
glm::dvec2 real_from_nominal_mm(glm::dvec2 nominal_mm, double cornea_to_lens_mm,
                                double axial_length_mm);
double real_from_nominal_scale(double cornea_to_lens_mm, double axial_length_mm);

// Eq. 2: a pattern at h (mm) on the near layer lands on the retina at
//   q(h) = (-f_e^2 - f_e f_l) h / (f_l (-f_e - f_l + f_e t)),
// t the lens-to-eye distance. Returned in retinal mm, and as visual angle in
// degrees (atan(q / f_e), the eye's nodal point a focal length from the retina).
double retina_mm_from_near_layer_mm(const Prototype& p, double h_mm,
                                    double axial_length_mm = kAssumedAxialLengthMm);
double retina_deg_from_near_layer_mm(const Prototype& p, double h_mm,
                                     double axial_length_mm = kAssumedAxialLengthMm);
// Its inverse: the near-layer offset that lands at `retina_deg`.
double near_layer_mm_from_retina_deg(const Prototype& p, double retina_deg,
                                     double axial_length_mm = kAssumedAxialLengthMm);

// Area of the intersection of two disks of radii r1 and r2 whose centres are
// d apart (the lens formula of two circular segments).
double disk_overlap_area(double r1, double r2, double d);
// phi of eye-model.md 6: the share of a beam's footprint disk (radius
// `beam_radius_mm`, centre `distance_mm` from the pupil centre) inside the pupil.
double pupil_share(double beam_radius_mm, double pupil_radius_mm, double distance_mm);

// The cells whose nominal centre lies within `radius_mm` of the axis, in
// row-major order (j descending from the top, i ascending), the order of
// maps.json and of the raster scan.
std::vector<Cell> cells_within_radius(const Prototype& p, double radius_mm);

}  // namespace catra
