// `catra score`: a session's maps against the truth (session-output.md,
// "Scoring"). Every metric is defined there; this is that table in code.
#pragma once

#include <optional>

#include <nlohmann/json.hpp>

#include "engine/core/map_set.h"

namespace catra {

struct ScoreOptions {
  // Cells whose true Sigma reaches the fovea radius are left out of the PSF
  // and contrast metrics. The truth file does not carry the person's fovea
  // radius; the standard observer's default is used unless told otherwise.
  double fovea_radius_deg = 2.5;
  // The smallest true opacity the miss count counts, in cells (issue 11:
  // "connected opaque regions of 3 cells or more").
  int min_opacity_cells = 3;
};

struct Score {
  double pupil_error_mm = 0.0;
  double opacity_dice = 1.0;
  double area_error_mm2 = 0.0;
  std::optional<double> centroid_error_mm;
  double attenuation_mae = 0.0;
  std::optional<double> attenuation_mae_opaque;  // absent with no truly opaque cell
  double attenuation_coverage90 = 0.0;
  // catra's additions to session-output.md's table (docs/maps-json.md, "Scoring"):
  // coverage over the truly opaque cells, and the miss count of issue 11:
  // true opacities are 4-connected sets of truly opaque scored cells of at
  // least `min_opacity_cells`; one is missed when none of its cells is
  // estimated opaque.
  std::optional<double> attenuation_coverage90_opaque;
  int opacities_true = 0;
  int opacities_missed = 0;
  std::optional<double> beta_mae_opaque;
  std::optional<double> log_sigma_mae_opaque;
  std::optional<double> contrast_mae_opaque;
  std::optional<int> responses;
  std::optional<double> duration_s;
  int scored_cells = 0;
};

Score score_maps(const MapSet& estimate, const MapSet& truth, const ScoreOptions& options = {});
nlohmann::ordered_json score_to_json(const Score& score);

}  // namespace catra
