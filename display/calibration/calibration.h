// Calibration of a display layer's transfer curve (prototypes.md,
// "Luminance") from photometer readings: a least-squares fit with Ceres, the
// residuals of every reading, and the prototype that carries the result.
//
// Two models of L(code), the luminance in cd/m^2:
//
// - kGamma: L = L_max * (b + (1 - b) * (code / max_code)^gamma), the
//   prototype's own curve; parameters L_max > 0, black level b in (0, 1)
//   (b = 1 / contrast_ratio), gamma > 0. Their standard errors come from the
//   Jacobian at the optimum (Ceres Covariance), scaled by the residual
//   variance, so they need more readings than the 3 parameters.
// - kMonotone: piecewise linear through knots at measured codes, for a layer
//   that no gamma curve describes. The knots are the distinct measured codes,
//   or at most `max_knots` of them, denser towards the dark end (codes near
//   max_code * (k / (max_knots - 1))^2), when there are more;
//   readings at code 0 and at the top code are required, because the curve
//   must reach both ends and is not extrapolated. Each knot's luminance is the
//   previous one plus exp(theta) (the first is exp(theta) itself), so every
//   curve the solver can visit is increasing; a lower bound on theta keeps
//   each step above 1e-6 of the brightest reading, so the curve is strictly
//   increasing as a prototype's `transfer_curve` must be.
//
// Both fits minimise the squared differences of log luminance, that is the
// relative errors: a photometer's accuracy is a percentage of its reading
// (a few % across decades), so an absolute least squares would fit the
// white end and ignore the black level, which matters as much for contrast.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "display/calibration/photometer_readings.h"
#include "engine/base/error.h"
#include "engine/optics/prototype.h"

namespace catra {

enum class CalibrationModel { kGamma, kMonotone };
const char* calibration_model_name(CalibrationModel model);

struct CalibrationOptions {
  CalibrationModel model = CalibrationModel::kGamma;
  int max_knots = 33;  // kMonotone: at most this many knots (>= 2)

  // An Error naming the field, its value and the rule.
  Status validate() const;
};

// The gamma model's parameters (or their standard errors).
struct GammaParameters {
  double max_luminance_cd_m2 = 0.0;
  double black_level_rel = 0.0;
  double gamma = 0.0;
};

// One reading against the fitted curve.
struct CalibrationResidual {
  PhotometerReading reading;
  double fitted_cd_m2 = 0.0;
  double residual_percent = 0.0;  // 100 * (measured / fitted - 1)
};

struct CalibrationFit {
  CalibrationModel model = CalibrationModel::kGamma;
  int max_code = 255;
  double max_luminance_cd_m2 = 0.0;  // L(max_code)
  double black_level_rel = 0.0;      // L(0) / L(max_code)
  // kGamma: the parameters, and their standard errors where the readings
  // allow (more readings than parameters and a well-conditioned Jacobian).
  GammaParameters gamma;
  std::optional<GammaParameters> gamma_standard_error;
  // kMonotone: the knots, luminance relative to full white (the last is 1).
  std::vector<TransferKnot> knots;

  std::vector<CalibrationResidual> residuals;  // in the readings' order
  double rms_residual_percent = 0.0;
  double max_abs_residual_percent = 0.0;
  std::string solver_summary;  // Ceres' one-line report
  std::vector<std::string> notes;  // e.g. a parameter at its bound
};

// Fits the model to the readings of one layer (codes in 0 .. max_code).
// An Error when the readings cannot determine the model (kMonotone without
// code 0 or max_code) or when Ceres returns no usable solution.
Result<CalibrationFit> fit_transfer_curve(const std::vector<PhotometerReading>& readings, int max_code,
                                          const CalibrationOptions& options);

// `prototype` carrying the fit: for kGamma its `gamma`, `contrast_ratio`
// (1 / b) and `max_luminance_cd_m2` (L_max), with no `transfer_curve`; for
// kMonotone its `transfer_curve`, with `contrast_ratio` and
// `max_luminance_cd_m2` from the curve's ends (the far layer).
// The far layer's fit goes into `gamma` (or `transfer_curve`), `contrast_ratio`
// and `max_luminance_cd_m2`; the near layer's into the prototype's own near
// curve (`near_contrast_ratio` with `near_gamma` or `near_transfer_curve`),
// leaving the far layer's curve and the white luminance as they were (the near
// layer is read with the far layer at full white behind it, so its white is
// the stack's, not a new L_max).
Prototype calibrated_prototype(Prototype prototype, const CalibrationFit& fit, DisplayLayer layer = DisplayLayer::kFar);

}  // namespace catra
