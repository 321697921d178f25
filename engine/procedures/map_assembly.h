// The rules the map-making strategies (`paper` and `quest`, PaperStrategy;
// `bayes`, BayesModel) share when they turn measurements into maps, in one
// place (issue 13): the person the device assumes before measuring them, the
// estimates of what was not measured, the halo's effect on contrast and its
// inverse, the "halo wider than the fovea" rule and warning, and the bilinear
// interpolation over a node lattice with missing corners.
#pragma once

#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "engine/core/map_set.h"
#include "engine/core/stimulus.h"

namespace catra::map_assembly {

// Population values the device assumes of a person it has not measured: the
// standard observer's defaults (docs/observer-model.md, "Parameters").
inline constexpr double kFoveaRadiusDeg = 2.5;
inline constexpr double kStilesCrawfordRho = 0.05;

// A halo whose width reaches this share of the fovea radius is "wider than
// the fovea": its PSF width cannot be matched there (the adjustment wanders
// at or beyond the fovea's edge), so contrast stands in for it.
inline constexpr double kWideHaloShareOfFovea = 0.8;
bool halo_wider_than_fovea(double sigma_deg);
// The summary's warning for `cells` such cells (`because`, when not empty,
// is appended after a colon: what the strategy did instead).
std::string halo_wider_than_fovea_warning(int cells, const std::string& because = "");

// Estimates of what was not measured.
// The clear lens's contrast threshold before it is measured.
inline constexpr Estimate kUnmeasuredContrastReference{0.05, 0.05};
// The halo of a clear cell: none, a little uncertain.
inline constexpr Estimate kClearBeta{0.0, 0.05};
inline constexpr Estimate kClearSigmaDeg{0.0, 0.5};
// The width of an opaque cell's halo that was never matched.
inline constexpr Estimate kUnmatchedSigmaDeg{1.0, 1.0};
// An opaque cell's halo strength that was never matched is its attenuation
// (the paper starts beta there), this uncertain.
inline constexpr double kBetaFromAttenuationSd = 0.3;
// The halo strength a contrast threshold implies is known to about this.
inline constexpr double kBetaFromContrastSd = 0.1;
// A contrast threshold predicted from a halo is known to this share of itself.
inline constexpr double kPredictedContrastRelativeSd = 0.3;

// The contrast threshold through a halo of strength beta, the clear lens's
// being c0: the halo veils the test by a share beta of the light, so
// C = C0 / (1 - beta) (capped at full contrast, 1; a beta of 1 leaves
// nothing to see).
double contrast_threshold_through_halo(double c0, double beta);
// Its inverse: the halo strength a measured threshold c implies,
// beta = 1 - C0 / C, within [0, 1].
double beta_from_contrast_threshold(double c0, double c);

// Interpolation over a node lattice (every `stride`-th cell in i and j, some
// nodes missing): the bilinear weights of the corners of c's lattice square
// that are nodes, renormalised over them. Empty when none of the corners
// with a weight is a node (the caller then takes its nearest node).
std::vector<std::pair<Cell, double>> lattice_weights(Cell c, int stride, const std::function<bool(Cell)>& is_node);

}  // namespace catra::map_assembly
