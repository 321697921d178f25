#include "render/aperture.h"

#include <algorithm>
#include <cmath>
#include <set>
#include <tuple>

#include <glm/geometric.hpp>

#include "observers/lens_field.h"

namespace catra::render {
namespace {

// Share of the square of side `side` centred at `c` inside the disk of radius
// `r`: the mean over a 16 x 16 grid of points (exact 1 or 0 away from the rim).
double share_inside_disk(glm::dvec2 c, double side, double r) {
  const double half_diag = side * std::sqrt(0.5);
  const double d = glm::length(c);
  if (d + half_diag <= r) return 1.0;
  if (d - half_diag >= r) return 0.0;
  constexpr int kN = 16;
  int inside = 0;
  for (int a = 0; a < kN; ++a) {
    for (int b = 0; b < kN; ++b) {
      const glm::dvec2 p = c + side * glm::dvec2((a + 0.5) / kN - 0.5, (b + 0.5) / kN - 0.5);
      if (glm::length(p) <= r) ++inside;
    }
  }
  return static_cast<double>(inside) / (kN * kN);
}

double stiles_crawford(glm::dvec2 p_mm, double rho) {
  return std::pow(10.0, -rho * glm::dot(p_mm, p_mm));
}

// Scales the weights so that they sum to 1 (a clear lens passes all light),
// and builds the index.
void finish(Aperture& a) {
  double sum = 0.0;
  for (const SubAperture& c : a.cells) sum += c.weight;
  for (SubAperture& c : a.cells) c.weight = sum > 0.0 ? c.weight / sum : 0.0;
  a.index.clear();
  for (std::size_t k = 0; k < a.cells.size(); ++k) a.index[{a.cells[k].i, a.cells[k].j}] = static_cast<int>(k);
}

}  // namespace

double Aperture::transmitted_share() const {
  double e = 0.0;
  for (const SubAperture& c : cells) e += c.weight * (c.T + c.S);
  return e;
}

double Aperture::max_lens_radius_mm() const {
  double r = 0.0;
  for (const SubAperture& c : cells) {
    if (c.weight > 0.0 && c.T + c.S > 0.0) r = std::max(r, glm::length(c.lens_mm));
  }
  return r;
}

int Aperture::distinct_psfs() const {
  std::set<std::tuple<long, long, long>> seen;
  for (const SubAperture& c : cells) {
    if (c.weight <= 0.0) continue;
    const long s = std::lround(c.S * 1e4);
    seen.insert({std::lround(c.T * 1e4), s, s == 0 ? 0 : std::lround(c.sigma_deg * 1e4)});
  }
  return static_cast<int>(seen.size());
}

const SubAperture* Aperture::at(glm::dvec2 p) const {
  if (lattice_mm <= 0.0) return nullptr;
  const auto it = index.find({static_cast<int>(std::lround(p.x / lattice_mm)), static_cast<int>(std::lround(p.y / lattice_mm))});
  return it == index.end() ? nullptr : &cells[static_cast<std::size_t>(it->second)];
}

Aperture aperture_from_maps(const MapSet& maps, double rho, const std::string& source) {
  Aperture a;
  a.source = source;
  a.pupil_radius_mm = maps.pupil_radius_mm.mean;
  a.lattice_mm = maps.pitch_mm;
  a.stiles_crawford_rho = rho;
  bool any_psf = false;
  bool any_without_psf = false;
  for (const CellMaps& m : maps.cells) {
    SubAperture c;
    c.i = m.cell.i;
    c.j = m.cell.j;
    c.lens_mm = m.xy_mm;
    c.weight = share_inside_disk(m.xy_mm, maps.pitch_mm, a.pupil_radius_mm) * stiles_crawford(m.xy_mm, rho);
    if (c.weight <= 0.0) continue;
    if (!m.attenuation) {
      ++a.cells_assumed_clear;
      a.cells.push_back(c);
      continue;
    }
    const double att = std::clamp(m.attenuation->mean, 0.0, 1.0);
    if (m.psf_beta && m.psf_sigma_deg) {
      any_psf = true;
      const double beta = std::clamp(m.psf_beta->mean, 0.0, 1.0);
      const double sigma = std::max(0.0, m.psf_sigma_deg->mean);
      double u = (1.0 - att) / (1.0 - beta * (1.0 - kappa(sigma)));
      if (u > 1.0) {
        u = 1.0;
        ++a.cells_clipped;
      }
      c.T = (1.0 - beta) * u;
      c.S = beta * u;
      c.sigma_deg = c.S > 0.0 ? sigma : 0.0;
    } else {
      any_without_psf = true;
      c.T = 1.0 - att;
    }
    a.cells.push_back(c);
  }
  a.scatter_known = any_psf || !any_without_psf;
  finish(a);
  return a;
}

Aperture aperture_from_eye(const Eye& eye, double sample_mm) {
  Aperture a;
  a.source = "eye " + eye.name + " sampled at " + std::to_string(sample_mm) + " mm";
  a.pupil_radius_mm = eye.pupil_radius_mm;
  a.lattice_mm = sample_mm;
  a.stiles_crawford_rho = eye.observer.stiles_crawford_rho;
  const int n = static_cast<int>(std::ceil(eye.pupil_radius_mm / sample_mm)) + 1;
  for (int j = -n; j <= n; ++j) {
    for (int i = -n; i <= n; ++i) {
      SubAperture c;
      c.i = i;
      c.j = j;
      c.lens_mm = glm::dvec2(i, j) * sample_mm;
      c.weight = share_inside_disk(c.lens_mm, sample_mm, eye.pupil_radius_mm) *
                 stiles_crawford(c.lens_mm, a.stiles_crawford_rho);
      if (c.weight <= 0.0) continue;
      const LensPoint p = lens_at(eye, c.lens_mm);
      c.T = p.t;
      c.S = p.s;
      c.sigma_deg = p.s > 0.0 ? p.sigma_deg : 0.0;
      a.cells.push_back(c);
    }
  }
  finish(a);
  return a;
}

Aperture clear_aperture(double pupil_radius_mm, double sample_mm, double rho) {
  Eye eye;
  eye.name = "clear";
  eye.pupil_radius_mm = pupil_radius_mm;
  eye.observer.stiles_crawford_rho = rho;
  Aperture a = aperture_from_eye(eye, sample_mm);
  a.source = "clear pupil of radius " + std::to_string(pupil_radius_mm) + " mm";
  return a;
}

}  // namespace catra::render
