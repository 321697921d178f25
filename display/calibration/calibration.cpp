#include "display/calibration/calibration.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>

#include <ceres/ceres.h>

#include "engine/core/config_table.h"  // format_number

namespace catra {

const char* calibration_model_name(CalibrationModel model) {
  return model == CalibrationModel::kGamma ? "gamma" : "monotone";
}

Status CalibrationOptions::validate() const {
  if (max_knots < 2) return Error{"calibration: max_knots must be >= 2 (got " + std::to_string(max_knots) + ")"};
  return {};
}

namespace {

// Bounds of the gamma model: b strictly inside (0, 1) and a gamma far wider
// than any display's (1.8 .. 2.6), so that only nonsense data reaches them.
constexpr double kMinBlackLevel = 1e-9;
constexpr double kMaxBlackLevel = 1.0 - 1e-9;
constexpr double kMinGamma = 0.05;
constexpr double kMaxGamma = 20.0;
constexpr double kMinLuminanceCdM2 = 1e-12;
// A monotone curve's smallest step between knots, relative to the brightest
// reading: keeps the fitted curve strictly increasing.
constexpr double kMinStepRel = 1e-6;

// log L(code) - log(reading) for the gamma model. Code 0 is kept apart:
// 0^gamma is 0 but its derivative in gamma (0^gamma * log 0) is not a number.
struct GammaLogResidual {
  double code_rel;
  double log_measured;
  template <class T>
  bool operator()(const T* max_luminance, const T* black, const T* gamma, T* residual) const {
    const T rel = code_rel > 0.0 ? black[0] + (1.0 - black[0]) * pow(code_rel, gamma[0]) : black[0];
    residual[0] = log(max_luminance[0] * rel) - log_measured;
    return true;
  }
};

// log L(code) - log(reading) for the monotone model: the reading lies `w` of
// the way from knot `lo` to knot lo + 1 (w = 0 on a knot); knot k's luminance
// is exp(theta_0) + ... + exp(theta_k).
struct MonotoneLogResidual {
  int lo;
  double w;
  double log_measured;
  template <class T>
  bool operator()(T const* const* parameters, T* residual) const {
    const T* theta = parameters[0];
    T value(0.0);
    for (int j = 0; j <= lo; ++j) value += exp(theta[j]);
    if (w > 0.0) value += w * exp(theta[lo + 1]);
    residual[0] = log(value) - log_measured;
    return true;
  }
};

ceres::Solver::Options solver_options() {
  ceres::Solver::Options o;
  o.linear_solver_type = ceres::DENSE_QR;
  o.logging_type = ceres::SILENT;
  o.max_num_iterations = 500;
  // Tight, so that exact readings give back the curve to rounding.
  o.function_tolerance = 1e-15;
  o.gradient_tolerance = 1e-15;
  o.parameter_tolerance = 1e-15;
  return o;
}

Status usable(const ceres::Solver::Summary& summary) {
  if (summary.IsSolutionUsable()) return {};
  return Error{"calibration: the fit found no usable solution (" + summary.message + ")"};
}

void summarise_residuals(CalibrationFit& fit) {
  double sum_sq = 0.0;
  for (const CalibrationResidual& r : fit.residuals) {
    sum_sq += r.residual_percent * r.residual_percent;
    fit.max_abs_residual_percent = std::max(fit.max_abs_residual_percent, std::abs(r.residual_percent));
  }
  fit.rms_residual_percent = std::sqrt(sum_sq / static_cast<double>(fit.residuals.size()));
}

CalibrationResidual residual_of(const PhotometerReading& reading, double fitted_cd_m2) {
  return {reading, fitted_cd_m2, 100.0 * (reading.luminance_cd_m2 / fitted_cd_m2 - 1.0)};
}

// Geometric mean of the readings at each code (the log-space average the fit
// itself would give a single code).
std::map<int, double> mean_by_code(const std::vector<PhotometerReading>& readings) {
  std::map<int, std::pair<double, int>> sums;
  for (const PhotometerReading& r : readings) {
    auto& [sum_log, n] = sums[r.code];
    sum_log += std::log(r.luminance_cd_m2);
    ++n;
  }
  std::map<int, double> out;
  for (const auto& [code, s] : sums) out[code] = std::exp(s.first / s.second);
  return out;
}

bool near_bound(double value, double bound) { return std::abs(value - bound) <= 1e-6 * std::max(1.0, std::abs(bound)); }

Result<CalibrationFit> fit_gamma(const std::vector<PhotometerReading>& readings, int max_code) {
  double brightest = 0.0;
  double darkest = readings.front().luminance_cd_m2;
  for (const PhotometerReading& r : readings) {
    brightest = std::max(brightest, r.luminance_cd_m2);
    darkest = std::min(darkest, r.luminance_cd_m2);
  }
  double max_luminance = brightest;
  double black = std::clamp(darkest / brightest, 1e-6, 0.5);
  double gamma = 2.2;

  ceres::Problem problem;
  for (const PhotometerReading& r : readings) {
    auto* cost = new ceres::AutoDiffCostFunction<GammaLogResidual, 1, 1, 1, 1>(
        new GammaLogResidual{static_cast<double>(r.code) / max_code, std::log(r.luminance_cd_m2)});
    problem.AddResidualBlock(cost, nullptr, &max_luminance, &black, &gamma);
  }
  problem.SetParameterLowerBound(&max_luminance, 0, kMinLuminanceCdM2);
  problem.SetParameterLowerBound(&black, 0, kMinBlackLevel);
  problem.SetParameterUpperBound(&black, 0, kMaxBlackLevel);
  problem.SetParameterLowerBound(&gamma, 0, kMinGamma);
  problem.SetParameterUpperBound(&gamma, 0, kMaxGamma);
  ceres::Solver::Summary summary;
  ceres::Solve(solver_options(), &problem, &summary);
  CATRA_TRY(usable(summary));

  CalibrationFit fit;
  fit.model = CalibrationModel::kGamma;
  fit.max_code = max_code;
  fit.max_luminance_cd_m2 = max_luminance;
  fit.black_level_rel = black;
  fit.gamma = {max_luminance, black, gamma};
  fit.solver_summary = summary.BriefReport();
  if (near_bound(black, kMinBlackLevel) || near_bound(black, kMaxBlackLevel)) {
    fit.notes.push_back("the black level is at its bound " + format_number(black) +
                        ": the readings do not determine it (read code 0)");
  }
  if (near_bound(gamma, kMinGamma) || near_bound(gamma, kMaxGamma)) {
    fit.notes.push_back("gamma is at its bound " + format_number(gamma) + ": the readings are not a gamma curve");
  }

  // Standard errors: Ceres gives (J^T J)^-1 for unit-variance residuals; the
  // residuals' variance is estimated from the fit itself (2 * cost / (n - 3)),
  // which needs more readings than parameters.
  const std::size_t n = readings.size();
  if (n > 3) {
    ceres::Covariance::Options covariance_options;
    covariance_options.algorithm_type = ceres::DENSE_SVD;
    ceres::Covariance covariance(covariance_options);
    const std::vector<std::pair<const double*, const double*>> blocks = {
        {&max_luminance, &max_luminance}, {&black, &black}, {&gamma, &gamma}};
    if (covariance.Compute(blocks, &problem)) {
      const double variance = 2.0 * summary.final_cost / static_cast<double>(n - 3);
      double c_l = 0.0, c_b = 0.0, c_g = 0.0;
      covariance.GetCovarianceBlock(&max_luminance, &max_luminance, &c_l);
      covariance.GetCovarianceBlock(&black, &black, &c_b);
      covariance.GetCovarianceBlock(&gamma, &gamma, &c_g);
      fit.gamma_standard_error =
          GammaParameters{std::sqrt(c_l * variance), std::sqrt(c_b * variance), std::sqrt(c_g * variance)};
    } else {
      fit.notes.push_back("no standard errors: the Jacobian at the fit is rank deficient");
    }
  } else {
    fit.notes.push_back("no standard errors: they need more readings than the 3 parameters");
  }

  for (const PhotometerReading& r : readings) {
    const double v = static_cast<double>(r.code) / max_code;
    const double rel = r.code > 0 ? black + (1.0 - black) * std::pow(v, gamma) : black;
    fit.residuals.push_back(residual_of(r, max_luminance * rel));
  }
  summarise_residuals(fit);
  return fit;
}

// Knot codes: every distinct measured code, or at most `max_knots` of them,
// the nearest to codes max_code * (k / (max_knots - 1))^2. Knots sit on
// measured codes so that every knot's luminance is pinned by a reading (no
// free parameters between readings). The quadratic spacing is for the
// relative error: between knots h codes apart at code c, a chord of
// L ~ code^gamma is off by about gamma (gamma - 1) / 8 * (h / c)^2; even
// spacing makes that largest at the dark end (15 % at 17 knots for gamma
// 2.35), codes ~ k^2 make h / c ~ 2 / k (under 2 % at 33 knots).
std::vector<int> knot_codes(const std::map<int, double>& means, int max_code, int max_knots) {
  std::vector<int> measured;
  for (const auto& [code, mean] : means) measured.push_back(code);
  if (static_cast<int>(measured.size()) <= max_knots) return measured;
  std::set<int> chosen;
  for (int k = 0; k < max_knots; ++k) {
    const double x = static_cast<double>(k) / (max_knots - 1);
    const int target = static_cast<int>(std::lround(x * x * max_code));
    auto above = std::lower_bound(measured.begin(), measured.end(), target);
    if (above == measured.end() || (above != measured.begin() && target - *(above - 1) <= *above - target)) --above;
    chosen.insert(*above);
  }
  return {chosen.begin(), chosen.end()};
}

Result<CalibrationFit> fit_monotone(const std::vector<PhotometerReading>& readings, int max_code, int max_knots) {
  const std::map<int, double> means = mean_by_code(readings);
  if (means.begin()->first != 0 || means.rbegin()->first != max_code) {
    return Error{"calibration: the monotone model needs readings at code 0 and at code " + std::to_string(max_code) +
                 " (the curve must reach both ends and is not extrapolated); the readings run from code " +
                 std::to_string(means.begin()->first) + " to " + std::to_string(means.rbegin()->first)};
  }
  const std::vector<int> codes = knot_codes(means, max_code, max_knots);
  double brightest = 0.0;
  for (const PhotometerReading& r : readings) brightest = std::max(brightest, r.luminance_cd_m2);
  const double min_step = kMinStepRel * brightest;

  // Start from the mean readings at the knots, made increasing.
  std::vector<double> theta(codes.size());
  double previous = 0.0;
  for (std::size_t k = 0; k < codes.size(); ++k) {
    const double level = k == 0 ? means.at(codes[k]) : std::max(means.at(codes[k]), previous + 1e-3 * brightest);
    theta[k] = std::log(k == 0 ? level : level - previous);
    previous = level;
  }

  ceres::Problem problem;
  for (const PhotometerReading& r : readings) {
    const auto above = std::lower_bound(codes.begin(), codes.end(), r.code);
    MonotoneLogResidual residual{0, 0.0, std::log(r.luminance_cd_m2)};
    if (*above == r.code) {
      residual.lo = static_cast<int>(above - codes.begin());
    } else {
      residual.lo = static_cast<int>(above - codes.begin()) - 1;
      residual.w = static_cast<double>(r.code - *(above - 1)) / (*above - *(above - 1));
    }
    auto* cost = new ceres::DynamicAutoDiffCostFunction<MonotoneLogResidual, 4>(new MonotoneLogResidual(residual));
    cost->AddParameterBlock(static_cast<int>(theta.size()));
    cost->SetNumResiduals(1);
    problem.AddResidualBlock(cost, nullptr, theta.data());
  }
  for (std::size_t k = 1; k < theta.size(); ++k) problem.SetParameterLowerBound(theta.data(), static_cast<int>(k), std::log(min_step));
  ceres::Solver::Summary summary;
  ceres::Solve(solver_options(), &problem, &summary);
  CATRA_TRY(usable(summary));

  std::vector<double> levels_cd_m2;
  double level = 0.0;
  for (double t : theta) levels_cd_m2.push_back(level += std::exp(t));

  CalibrationFit fit;
  fit.model = CalibrationModel::kMonotone;
  fit.max_code = max_code;
  fit.max_luminance_cd_m2 = levels_cd_m2.back();
  fit.black_level_rel = levels_cd_m2.front() / levels_cd_m2.back();
  for (std::size_t k = 0; k < codes.size(); ++k) {
    fit.knots.push_back({codes[k], levels_cd_m2[k] / levels_cd_m2.back()});
  }
  fit.knots.back().luminance_rel = 1.0;  // exactly, as the prototype requires
  fit.solver_summary = summary.BriefReport();
  for (std::size_t k = 1; k < theta.size(); ++k) {
    if (near_bound(theta[k], std::log(min_step))) {
      fit.notes.push_back("no rise between codes " + std::to_string(codes[k - 1]) + " and " + std::to_string(codes[k]) +
                          " (held at the smallest step, 1e-6 of white)");
    }
  }
  for (const PhotometerReading& r : readings) {
    const auto above = std::lower_bound(codes.begin(), codes.end(), r.code);
    const std::size_t hi = static_cast<std::size_t>(above - codes.begin());
    double fitted = levels_cd_m2[hi];
    if (*above != r.code) {
      const double w = static_cast<double>(r.code - codes[hi - 1]) / (codes[hi] - codes[hi - 1]);
      fitted = levels_cd_m2[hi - 1] + w * (levels_cd_m2[hi] - levels_cd_m2[hi - 1]);
    }
    fit.residuals.push_back(residual_of(r, fitted));
  }
  summarise_residuals(fit);
  return fit;
}

}  // namespace

Result<CalibrationFit> fit_transfer_curve(const std::vector<PhotometerReading>& readings, int max_code,
                                          const CalibrationOptions& options) {
  CATRA_TRY(options.validate());
  std::set<int> codes;
  for (const PhotometerReading& r : readings) {
    CATRA_CHECK(r.code >= 0 && r.code <= max_code && r.luminance_cd_m2 > 0.0, "readings are checked when read");
    codes.insert(r.code);
  }
  if (codes.size() < 3) {
    return Error{"calibration: needs readings at 3 or more distinct codes (got " + std::to_string(codes.size()) + ")"};
  }
  return options.model == CalibrationModel::kGamma ? fit_gamma(readings, max_code)
                                                   : fit_monotone(readings, max_code, options.max_knots);
}

Prototype calibrated_prototype(Prototype prototype, const CalibrationFit& fit, DisplayLayer layer) {
  CATRA_CHECK(fit.max_code == (1 << prototype.bit_depth) - 1, "the fit is of this prototype's codes");
  if (layer == DisplayLayer::kNear) {
    CATRA_CHECK(prototype.near_layer == NearLayer::kLcd, "only an lcd near layer has a transfer curve");
    Prototype::NearCurve near;
    near.contrast_ratio = 1.0 / fit.black_level_rel;
    if (fit.model == CalibrationModel::kGamma) {
      near.gamma = fit.gamma.gamma;
    } else {
      near.transfer_curve = fit.knots;
    }
    prototype.near_curve = std::move(near);
    return prototype;
  }
  prototype.max_luminance_cd_m2 = fit.max_luminance_cd_m2;
  prototype.contrast_ratio = 1.0 / fit.black_level_rel;
  if (fit.model == CalibrationModel::kGamma) {
    prototype.gamma = fit.gamma.gamma;
    prototype.transfer_curve.clear();
  } else {
    prototype.transfer_curve = fit.knots;
    // Unused beside a table; the value the written file loads back with.
    prototype.gamma = Prototype{}.gamma;
  }
  return prototype;
}

}  // namespace catra
