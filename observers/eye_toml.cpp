#include "observers/eye_toml.h"

#include <sstream>

#include <toml++/toml.h>

namespace catra {

namespace {

const char* shape_name(Shape s) {
  switch (s) {
    case Shape::kEllipse: return "ellipse";
    case Shape::kRing: return "ring";
    case Shape::kPolyline: return "polyline";
    case Shape::kPolygon: return "polygon";
    case Shape::kImage: return "image";
    case Shape::kUniform: return "uniform";
  }
  return "uniform";
}

toml::array pair(glm::dvec2 v) { return toml::array{v.x, v.y}; }

toml::array points(const std::vector<glm::dvec2>& pts) {
  toml::array a;
  for (const glm::dvec2& p : pts) a.push_back(pair(p));
  return a;
}

}  // namespace

std::string eye_to_toml(const Eye& eye, const std::string& header) {
  toml::table t;
  t.insert("name", eye.name);
  toml::table optics;
  optics.insert("pupil_radius_mm", eye.pupil_radius_mm);
  optics.insert("cornea_to_lens_mm", eye.cornea_to_lens_mm);
  optics.insert("axial_length_mm", eye.axial_length_mm);
  t.insert("optics", optics);
  toml::array regions;
  for (const Region& r : eye.regions) {
    toml::table rt;
    rt.insert("shape", shape_name(r.shape));
    switch (r.shape) {
      case Shape::kEllipse:
        rt.insert("center_mm", pair(r.center_mm));
        rt.insert("radii_mm", pair(r.radii_mm));
        rt.insert("angle_deg", r.angle_deg);
        break;
      case Shape::kRing:
        rt.insert("center_mm", pair(r.center_mm));
        rt.insert("inner_radius_mm", r.inner_radius_mm);
        rt.insert("outer_radius_mm", r.outer_radius_mm);
        break;
      case Shape::kPolyline:
        rt.insert("points_mm", points(r.points_mm));
        rt.insert("width_mm", r.width_mm);
        break;
      case Shape::kPolygon:
        rt.insert("points_mm", points(r.points_mm));
        break;
      case Shape::kImage:
        rt.insert("file", r.image_file);
        rt.insert("extent_mm", r.extent_mm);
        break;
      case Shape::kUniform:
        break;
    }
    if (r.shape != Shape::kImage && r.shape != Shape::kUniform) rt.insert("edge_mm", r.edge_mm);
    rt.insert("transmission", r.transmission);
    rt.insert("scatter", r.scatter);
    if (r.scatter > 0.0 || r.scatter_sigma_deg > 0.0) rt.insert("scatter_sigma_deg", r.scatter_sigma_deg);
    regions.push_back(rt);
  }
  if (!regions.empty()) t.insert("opacity", regions);
  const ObserverParams& o = eye.observer;
  toml::table ot;
  // The variant keys only when they differ from the standard observer, so
  // that a standard eye's TOML reads as the spec's.
  if (o.model != PsychometricShape::kProbit) ot.insert("model", psychometric_shape_name(o.model));
  if (o.late_press_share != 0.0) ot.insert("late_press_share", o.late_press_share);
  if (o.first_brighter_bias != 0.0) ot.insert("first_brighter_bias", o.first_brighter_bias);
  ot.insert("lapse_rate", o.lapse_rate);
  ot.insert("fatigue_per_min", o.fatigue_per_min);
  ot.insert("pupil_judgment_sd_mm", o.pupil_judgment_sd_mm);
  ot.insert("fading_threshold", o.fading_threshold);
  ot.insert("fading_sd", o.fading_sd);
  ot.insert("weber_fraction", o.weber_fraction);
  ot.insert("contrast_threshold", o.contrast_threshold);
  ot.insert("contrast_slope", o.contrast_slope);
  ot.insert("psf_strength_sd", o.psf_strength_sd);
  ot.insert("psf_width_sd", o.psf_width_sd);
  ot.insert("fovea_radius_deg", o.fovea_radius_deg);
  ot.insert("stiles_crawford_rho", o.stiles_crawford_rho);
  ot.insert("drift_mm_per_sqrt_min", o.drift_mm_per_sqrt_min);
  ot.insert("realign_threshold_mm", o.realign_threshold_mm);
  ot.insert("response_time_s", o.response_time_s);
  ot.insert("response_time_cv", o.response_time_cv);
  t.insert("observer", ot);
  std::ostringstream out;
  std::istringstream lines(header);
  for (std::string line; std::getline(lines, line);) out << "# " << line << "\n";
  out << t << "\n";
  return out.str();
}

}  // namespace catra
