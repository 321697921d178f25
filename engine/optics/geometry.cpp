#include "engine/optics/geometry.h"

#include <algorithm>
#include <cmath>

#include <glm/trigonometric.hpp>

namespace catra {

namespace {
double eye_factor(double c_mm, double fe_mm) { return 1.0 - c_mm / fe_mm; }
}  // namespace

glm::dvec2 lens_from_far_layer_mm(const Prototype& p, glm::dvec2 u_mm, double c_mm, double fe_mm) {
  // l = f_l u / f_m at the cornea; v = l - c tan(alpha), tan(alpha) = l / f_e.
  const glm::dvec2 l_mm = u_mm * p.magnification();
  return l_mm - c_mm * (l_mm / fe_mm);
}

glm::dvec2 far_layer_from_lens_mm(const Prototype& p, glm::dvec2 v_mm, double c_mm, double fe_mm) {
  return v_mm / (p.magnification() * eye_factor(c_mm, fe_mm));
}

double scan_pitch_mm(const Prototype& p) {
  return p.pixel_pitch_mm * p.magnification() *
         eye_factor(kAssumedCorneaToLensMm, kAssumedAxialLengthMm);
}

glm::dvec2 lens_from_pixel_mm(const Prototype& p, Cell pixel) {
  return lens_from_far_layer_mm(p, glm::dvec2(pixel.i, pixel.j) * p.pixel_pitch_mm);
}

Cell pixel_from_lens(const Prototype& p, glm::dvec2 v_mm) {
  const glm::dvec2 u_px = far_layer_from_lens_mm(p, v_mm) / p.pixel_pitch_mm;
  return Cell{static_cast<int>(std::lround(u_px.x)), static_cast<int>(std::lround(u_px.y))};
}

double beam_radius_mm(const Prototype& p, int dot_radius_px) {
  const double per_pixel_mm = p.pixel_pitch_mm * p.magnification();
  if (p.beam_radius_mm_override) return *p.beam_radius_mm_override + dot_radius_px * per_pixel_mm;
  return (dot_radius_px + 0.5) * per_pixel_mm;
}

double real_from_nominal_scale(double c_mm, double fe_mm) {
  return eye_factor(c_mm, fe_mm) / eye_factor(kAssumedCorneaToLensMm, kAssumedAxialLengthMm);
}

glm::dvec2 real_from_nominal_mm(glm::dvec2 nominal_mm, double c_mm, double fe_mm) {
  return nominal_mm * real_from_nominal_scale(c_mm, fe_mm);
}

double retina_mm_from_near_layer_mm(const Prototype& p, double h_mm, double fe_mm) {
  const double fl = p.lens_focal_length_mm();
  const double t = p.eye_relief_mm;
  return (-fe_mm * fe_mm - fe_mm * fl) * h_mm / (fl * (-fe_mm - fl + fe_mm * t));
}

double retina_deg_from_near_layer_mm(const Prototype& p, double h_mm, double fe_mm) {
  return glm::degrees(std::atan(retina_mm_from_near_layer_mm(p, h_mm, fe_mm) / fe_mm));
}

double near_layer_mm_from_retina_deg(const Prototype& p, double retina_deg, double fe_mm) {
  // q is linear in h: invert through the slope at h = 1 mm.
  const double q_mm = fe_mm * std::tan(retina_deg * M_PI / 180.0);
  return q_mm / retina_mm_from_near_layer_mm(p, 1.0, fe_mm);
}

double disk_overlap_area(double r1, double r2, double d) {
  if (d >= r1 + r2) return 0.0;
  const double rmin = std::min(r1, r2);
  if (d <= std::abs(r1 - r2)) return M_PI * rmin * rmin;
  const double a1 = std::acos(std::clamp((d * d + r1 * r1 - r2 * r2) / (2.0 * d * r1), -1.0, 1.0));
  const double a2 = std::acos(std::clamp((d * d + r2 * r2 - r1 * r1) / (2.0 * d * r2), -1.0, 1.0));
  return r1 * r1 * (a1 - std::sin(2.0 * a1) / 2.0) + r2 * r2 * (a2 - std::sin(2.0 * a2) / 2.0);
}

double pupil_share(double beam_radius_mm, double pupil_radius_mm, double distance_mm) {
  return disk_overlap_area(beam_radius_mm, pupil_radius_mm, distance_mm) / (M_PI * beam_radius_mm * beam_radius_mm);
}

std::vector<Cell> cells_within_radius(const Prototype& p, double radius_mm) {
  const double pitch = scan_pitch_mm(p);
  const int n = static_cast<int>(std::ceil(radius_mm / pitch)) + 1;
  std::vector<Cell> cells;
  for (int j = n; j >= -n; --j) {
    for (int i = -n; i <= n; ++i) {
      const double x = i * pitch;
      const double y = j * pitch;
      if (std::sqrt(x * x + y * y) <= radius_mm) cells.push_back(Cell{i, j});
    }
  }
  return cells;
}

}  // namespace catra
