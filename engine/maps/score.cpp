#include "engine/maps/score.h"

#include <cmath>
#include <map>
#include <vector>

#include <glm/geometric.hpp>

namespace catra {

namespace {

// Log of a PSF width, floored at 0.01 degree so a reported 0 (no halo) has a
// finite error.
double log_sigma(double sigma_deg) { return std::log(std::max(sigma_deg, 0.01)); }

struct Mean {
  double sum = 0.0;
  int n = 0;
  void add(double x) {
    sum += x;
    ++n;
  }
  std::optional<double> value() const { return n ? std::optional<double>(sum / n) : std::nullopt; }
};

}  // namespace

Score score_maps(const MapSet& est, const MapSet& truth, const ScoreOptions& options) {
  Score s;
  s.pupil_error_mm = std::abs(est.pupil_radius_mm.mean - truth.pupil_radius_mm.mean);

  // Cells are matched on the truth's lattice; cells of the estimate outside
  // the true pupil are ignored, and scored cells it lacks count as clear.
  std::map<Cell, const CellMaps*> by_cell;
  for (const CellMaps& c : est.cells) {
    const Cell key{static_cast<int>(std::lround(c.xy_mm.x / truth.pitch_mm)),
                   static_cast<int>(std::lround(c.xy_mm.y / truth.pitch_mm))};
    by_cell[key] = &c;
  }

  int both = 0, n_est = 0, n_truth = 0, covered = 0, covered_opaque = 0;
  // Truly opaque scored cells, and whether each is estimated opaque: for the miss count.
  std::map<Cell, bool> opaque_found;
  Mean mae, mae_opaque, beta, lsigma, contrast;
  for (const CellMaps& t : truth.cells) {
    const Cell key{static_cast<int>(std::lround(t.xy_mm.x / truth.pitch_mm)),
                   static_cast<int>(std::lround(t.xy_mm.y / truth.pitch_mm))};
    auto it = by_cell.find(key);
    const CellMaps* e = it == by_cell.end() ? nullptr : it->second;
    const bool truly = t.p_opaque >= 0.5;
    const bool est_opaque = e && e->p_opaque >= 0.5;
    both += truly && est_opaque;
    n_truth += truly;
    n_est += est_opaque;

    const double a_true = t.attenuation ? t.attenuation->mean : 0.0;
    const Estimate a_est = (e && e->attenuation) ? *e->attenuation : Estimate{0.0, 0.0};
    mae.add(std::abs(a_est.mean - a_true));
    if (truly) mae_opaque.add(std::abs(a_est.mean - a_true));
    const bool holds = std::abs(a_est.mean - a_true) <= 1.645 * a_est.sd;
    covered += holds;
    if (truly) {
      covered_opaque += holds;
      opaque_found[key] = est_opaque;
    }
    ++s.scored_cells;

    if (!truly || !e) continue;
    const bool psf_judgeable = t.psf_sigma_deg && t.psf_sigma_deg->mean < options.fovea_radius_deg;
    if (!psf_judgeable) continue;
    if (t.psf_beta && e->psf_beta) beta.add(std::abs(e->psf_beta->mean - t.psf_beta->mean));
    if (e->psf_sigma_deg) lsigma.add(std::abs(log_sigma(e->psf_sigma_deg->mean) - log_sigma(t.psf_sigma_deg->mean)));
    if (t.contrast_threshold && e->contrast_threshold) {
      contrast.add(std::abs(e->contrast_threshold->mean - t.contrast_threshold->mean));
    }
  }
  s.opacity_dice = (n_est + n_truth) == 0 ? 1.0 : 2.0 * both / (n_est + n_truth);
  s.area_error_mm2 = std::abs(est.summary.opacity_area_mm2 - truth.summary.opacity_area_mm2);
  if (est.summary.opacity_centroid_mm && truth.summary.opacity_centroid_mm) {
    s.centroid_error_mm = glm::length(*est.summary.opacity_centroid_mm - *truth.summary.opacity_centroid_mm);
  }
  s.attenuation_mae = mae.value().value_or(0.0);
  s.attenuation_mae_opaque = mae_opaque.value();
  s.attenuation_coverage90 = s.scored_cells ? static_cast<double>(covered) / s.scored_cells : 0.0;
  if (n_truth > 0) s.attenuation_coverage90_opaque = static_cast<double>(covered_opaque) / n_truth;
  // True opacities: 4-connected components of the truly opaque cells.
  std::map<Cell, bool> seen;
  for (const auto& [start, found_unused] : opaque_found) {
    if (seen.count(start)) continue;
    int size = 0;
    bool found = false;
    std::vector<Cell> stack{start};
    seen[start] = true;
    while (!stack.empty()) {
      const Cell c = stack.back();
      stack.pop_back();
      ++size;
      found = found || opaque_found.at(c);
      for (const Cell d : {Cell{c.i + 1, c.j}, Cell{c.i - 1, c.j}, Cell{c.i, c.j + 1}, Cell{c.i, c.j - 1}}) {
        if (opaque_found.count(d) && !seen.count(d)) seen[d] = true, stack.push_back(d);
      }
    }
    if (size >= options.min_opacity_cells) {
      ++s.opacities_true;
      s.opacities_missed += !found;
    }
  }
  s.beta_mae_opaque = beta.value();
  s.log_sigma_mae_opaque = lsigma.value();
  s.contrast_mae_opaque = contrast.value();
  if (est.responses) {
    int total = 0;
    for (const auto& [task, n] : *est.responses) total += n;
    s.responses = total;
    s.duration_s = est.duration_s;
  }
  return s;
}

nlohmann::ordered_json score_to_json(const Score& s) {
  nlohmann::ordered_json j;
  auto opt = [&](const char* key, const auto& v) {
    if (v) j[key] = *v;
  };
  j["pupil_error_mm"] = s.pupil_error_mm;
  j["opacity_dice"] = s.opacity_dice;
  j["area_error_mm2"] = s.area_error_mm2;
  opt("centroid_error_mm", s.centroid_error_mm);
  j["attenuation_mae"] = s.attenuation_mae;
  opt("attenuation_mae_opaque", s.attenuation_mae_opaque);
  j["attenuation_coverage90"] = s.attenuation_coverage90;
  opt("attenuation_coverage90_opaque", s.attenuation_coverage90_opaque);
  j["opacities_true"] = s.opacities_true;
  j["opacities_missed"] = s.opacities_missed;
  opt("beta_mae_opaque", s.beta_mae_opaque);
  opt("log_sigma_mae_opaque", s.log_sigma_mae_opaque);
  opt("contrast_mae_opaque", s.contrast_mae_opaque);
  opt("responses", s.responses);
  opt("duration_s", s.duration_s);
  j["scored_cells"] = s.scored_cells;
  return j;
}

}  // namespace catra
