#include "observers/truth_maps.h"

#include <cmath>

#include <glm/geometric.hpp>

#include "engine/optics/geometry.h"
#include "observers/lens_field.h"

namespace catra {

MapSummary summarise_opaque_cells(const std::vector<CellMaps>& cells, double pitch_mm) {
  MapSummary s;
  int n = 0;
  glm::dvec2 sum(0.0);
  for (const CellMaps& c : cells) {
    if (c.p_opaque >= 0.5) {
      ++n;
      sum += c.xy_mm;
    }
  }
  s.opacity_area_mm2 = n * pitch_mm * pitch_mm;
  if (n > 0) s.opacity_centroid_mm = sum / static_cast<double>(n);
  s.cataract_decision = n > 0;
  s.cataract_p = n > 0 ? 1.0 : 0.0;
  return s;
}

MapSet truth_maps(const Eye& eye, const Prototype& proto, double criterion) {
  MapSet m;
  m.prototype = proto.name;
  m.strategy = "truth";
  m.eye = eye.name;
  m.opacity_criterion = criterion;
  m.pupil_radius_mm = {eye.pupil_radius_mm, 0.0};
  m.pitch_mm = scan_pitch_mm(proto);
  m.beam_radius_mm = beam_radius_mm(proto, 0);
  const double scale = real_from_nominal_scale(eye.cornea_to_lens_mm, eye.axial_length_mm);
  // Cells are chosen by their real crossing point; search the nominal lattice
  // wide enough to hold every one of them.
  for (const Cell& cell : cells_within_radius(proto, eye.pupil_radius_mm / scale + m.pitch_mm)) {
    const glm::dvec2 nominal = lens_from_pixel_mm(proto, cell);
    const glm::dvec2 real = nominal * scale;
    if (glm::length(real) > eye.pupil_radius_mm) continue;
    const Footprint f = footprint_means(eye, real, m.beam_radius_mm);
    CellMaps c;
    c.cell = cell;
    c.xy_mm = nominal;
    const double a = attenuation(f);
    c.attenuation = Estimate{a, 0.0};
    c.p_opaque = a >= criterion ? 1.0 : 0.0;
    const double beta = psf_beta(f);
    // Every map is written whatever the prototype can measure: the truth is a
    // property of the lens (and, for contrast, of the person), not of the device.
    if (std::isfinite(beta)) c.psf_beta = Estimate{beta, 0.0};
    c.psf_sigma_deg = Estimate{f.Sigma_deg, 0.0};
    {
      // min(1, C0 / (1 - beta)); 1 where beta = 1 (and where it is undefined:
      // no light passes at all).
      const double c0 = eye.observer.contrast_threshold;
      const double ct = (std::isfinite(beta) && beta < 1.0) ? std::min(1.0, c0 / (1.0 - beta)) : 1.0;
      c.contrast_threshold = Estimate{ct, 0.0};
    }
    m.cells.push_back(c);
  }
  m.summary = summarise_opaque_cells(m.cells, m.pitch_mm);
  return m;
}

}  // namespace catra
