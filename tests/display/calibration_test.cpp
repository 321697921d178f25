// Transfer-curve calibration (display/calibration/calibration.h): the gamma fit gives
// back a known curve from exact readings, stays within its standard errors on
// noisy ones, the monotone fit follows a curve no gamma describes, and the
// written prototype carries exactly the fitted curve.
#include <cmath>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "display/calibration/calibration.h"
#include "engine/optics/transfer_curve.h"
#include "tests/test_support.h"

namespace catra {
namespace {

constexpr int kMaxCode = 255;

struct GammaTruth {
  double max_luminance_cd_m2 = 650.0;
  double black_level_rel = 1.0 / 480.0;
  double gamma = 2.35;
  double at(int code) const {
    return max_luminance_cd_m2 *
           (black_level_rel + (1.0 - black_level_rel) * std::pow(static_cast<double>(code) / kMaxCode, gamma));
  }
};

// An sRGB-like curve (IEC 61966-2-1: a linear toe, then a 2.4 power) above a
// black level: no gamma curve fits it within a few per cent at the dark end.
double srgb_like_cd_m2(int code) {
  const double v = static_cast<double>(code) / kMaxCode;
  const double linear = v <= 0.04045 ? v / 12.92 : std::pow((v + 0.055) / 1.055, 2.4);
  const double black = 0.002;
  return 400.0 * (black + (1.0 - black) * linear);
}

// Codes 0, step, 2 step, ... and always the top code.
std::vector<int> codes_every(int step) {
  std::vector<int> codes;
  for (int c = 0; c < kMaxCode; c += step) codes.push_back(c);
  codes.push_back(kMaxCode);
  return codes;
}

// Readings of `curve` at `codes`, `repeats` each, each multiplied by
// exp(N(0, sigma)): the relative error of a photometer. The normal draws come
// from mt19937_64 words by Box-Muller, not from std::normal_distribution,
// whose algorithm the standard leaves open.
template <class Curve>
std::vector<PhotometerReading> readings_of(const Curve& curve, const std::vector<int>& codes, int repeats,
                                           double sigma, std::uint64_t seed) {
  std::mt19937_64 words(seed);
  auto uniform = [&] { return (static_cast<double>(words() >> 11) + 0.5) * 0x1.0p-53; };
  std::vector<PhotometerReading> out;
  int line = 2;
  for (int code : codes) {
    for (int r = 0; r < repeats; ++r) {
      const double normal = std::sqrt(-2.0 * std::log(uniform())) * std::cos(2.0 * M_PI * uniform());
      out.push_back({code, curve(code) * std::exp(sigma * normal), line++});
    }
  }
  return out;
}

CalibrationOptions model(CalibrationModel m) {
  CalibrationOptions o;
  o.model = m;
  return o;
}

TEST(Calibration, GammaRecoversExactReadings) {
  const GammaTruth truth;
  auto fit = fit_transfer_curve(readings_of([&](int c) { return truth.at(c); }, codes_every(17), 1, 0.0, 1),
                                kMaxCode, model(CalibrationModel::kGamma));
  ASSERT_TRUE(fit.ok()) << fit.error().message;
  EXPECT_NEAR(fit->gamma.max_luminance_cd_m2, truth.max_luminance_cd_m2, 1e-8 * truth.max_luminance_cd_m2);
  EXPECT_NEAR(fit->gamma.black_level_rel, truth.black_level_rel, 1e-8 * truth.black_level_rel);
  EXPECT_NEAR(fit->gamma.gamma, truth.gamma, 1e-8);
  EXPECT_LT(fit->max_abs_residual_percent, 1e-6);
  EXPECT_EQ(fit->residuals.size(), codes_every(17).size());
  ASSERT_TRUE(fit->gamma_standard_error);
  EXPECT_LT(fit->gamma_standard_error->gamma, 1e-6);  // no noise, no spread
}

TEST(Calibration, GammaOnNoisyReadingsIsWithinTolerancesAndItsStandardErrors) {
  const GammaTruth truth;
  // 1 % photometer noise, 3 readings at 33 codes.
  auto readings = readings_of([&](int c) { return truth.at(c); }, codes_every(8), 3, 0.01, 20250611);
  auto fit = fit_transfer_curve(readings, kMaxCode, model(CalibrationModel::kGamma));
  ASSERT_TRUE(fit.ok()) << fit.error().message;
  EXPECT_NEAR(fit->gamma.max_luminance_cd_m2, truth.max_luminance_cd_m2, 0.01 * truth.max_luminance_cd_m2);
  EXPECT_NEAR(fit->gamma.black_level_rel, truth.black_level_rel, 0.02 * truth.black_level_rel);
  EXPECT_NEAR(fit->gamma.gamma, truth.gamma, 0.02);
  ASSERT_TRUE(fit->gamma_standard_error);
  const GammaParameters& se = *fit->gamma_standard_error;
  EXPECT_GT(se.gamma, 0.0);
  EXPECT_LE(std::abs(fit->gamma.max_luminance_cd_m2 - truth.max_luminance_cd_m2), 3.0 * se.max_luminance_cd_m2);
  EXPECT_LE(std::abs(fit->gamma.black_level_rel - truth.black_level_rel), 3.0 * se.black_level_rel);
  EXPECT_LE(std::abs(fit->gamma.gamma - truth.gamma), 3.0 * se.gamma);
  // The residuals are the noise: an RMS near 1 %.
  EXPECT_NEAR(fit->rms_residual_percent, 1.0, 0.2);
}

TEST(Calibration, GammaStandardErrorsCoverTheTruthAtTheirNominalRate) {
  // Over many noisy calibrations, estimate +- 1.96 se should hold the truth
  // about 95 % of the time; too narrow errors (a missing variance scale)
  // would cover far less, too wide ones nearly always.
  const GammaTruth truth;
  const int runs = 200;
  int covered_gamma = 0, covered_black = 0, covered_max = 0;
  for (int run = 0; run < runs; ++run) {
    auto readings = readings_of([&](int c) { return truth.at(c); }, codes_every(16), 2, 0.02, 1000 + run);
    auto fit = fit_transfer_curve(readings, kMaxCode, model(CalibrationModel::kGamma));
    ASSERT_TRUE(fit.ok()) << fit.error().message;
    ASSERT_TRUE(fit->gamma_standard_error);
    const GammaParameters& se = *fit->gamma_standard_error;
    covered_gamma += std::abs(fit->gamma.gamma - truth.gamma) <= 1.96 * se.gamma;
    covered_black += std::abs(fit->gamma.black_level_rel - truth.black_level_rel) <= 1.96 * se.black_level_rel;
    covered_max += std::abs(fit->gamma.max_luminance_cd_m2 - truth.max_luminance_cd_m2) <= 1.96 * se.max_luminance_cd_m2;
  }
  // Binomial(200, 0.95) lies in 175 .. 199 with probability above 0.9999.
  for (int covered : {covered_gamma, covered_black, covered_max}) {
    EXPECT_GE(covered, 175);
    EXPECT_LE(covered, 199);
  }
}

TEST(Calibration, GammaWithTooFewReadingsHasNoStandardErrors) {
  const GammaTruth truth;
  auto fit = fit_transfer_curve(readings_of([&](int c) { return truth.at(c); }, {0, 128, 255}, 1, 0.0, 1), kMaxCode,
                                model(CalibrationModel::kGamma));
  ASSERT_TRUE(fit.ok()) << fit.error().message;
  EXPECT_NEAR(fit->gamma.gamma, truth.gamma, 1e-6);
  EXPECT_FALSE(fit->gamma_standard_error);
  ASSERT_FALSE(fit->notes.empty());
  EXPECT_NE(fit->notes.front().find("more readings than the 3 parameters"), std::string::npos);
}

TEST(Calibration, MonotoneFollowsAnSrgbLikeCurve) {
  const auto readings = readings_of(srgb_like_cd_m2, codes_every(5), 1, 0.0, 1);
  auto gamma = fit_transfer_curve(readings, kMaxCode, model(CalibrationModel::kGamma));
  auto monotone = fit_transfer_curve(readings, kMaxCode, model(CalibrationModel::kMonotone));
  ASSERT_TRUE(gamma.ok()) << gamma.error().message;
  ASSERT_TRUE(monotone.ok()) << monotone.error().message;
  // No gamma curve describes it; at most 33 knots (52 measured codes) do, to
  // about a photometer's accuracy.
  EXPECT_GT(gamma->max_abs_residual_percent, 5.0);
  EXPECT_LT(monotone->max_abs_residual_percent, 1.0);
  EXPECT_LT(monotone->rms_residual_percent, 0.3);
  EXPECT_LE(monotone->knots.size(), 33u);
  EXPECT_GE(monotone->knots.size(), 25u);
  EXPECT_EQ(monotone->knots.front().code, 0);
  EXPECT_EQ(monotone->knots.back().code, kMaxCode);
  EXPECT_EQ(monotone->knots.back().luminance_rel, 1.0);
  for (std::size_t k = 1; k < monotone->knots.size(); ++k) {
    EXPECT_GT(monotone->knots[k].code, monotone->knots[k - 1].code);
    EXPECT_GT(monotone->knots[k].luminance_rel, monotone->knots[k - 1].luminance_rel);
    EXPECT_EQ(monotone->knots[k].code % 5 == 0 || monotone->knots[k].code == kMaxCode, true)
        << "knot off the measured codes: " << monotone->knots[k].code;
  }
  EXPECT_NEAR(monotone->max_luminance_cd_m2, srgb_like_cd_m2(kMaxCode), 0.01 * srgb_like_cd_m2(kMaxCode));
  EXPECT_NEAR(monotone->black_level_rel, 0.002, 0.02 * 0.002);
}

TEST(Calibration, MonotoneThroughFewCodesPassesThroughTheirReadings) {
  // Knots on each of 5 measured codes: the curve meets every mean reading.
  const auto readings = readings_of(srgb_like_cd_m2, {0, 40, 100, 180, 255}, 1, 0.0, 1);
  auto fit = fit_transfer_curve(readings, kMaxCode, model(CalibrationModel::kMonotone));
  ASSERT_TRUE(fit.ok()) << fit.error().message;
  EXPECT_EQ(fit->knots.size(), 5u);
  EXPECT_LT(fit->max_abs_residual_percent, 1e-6);
}

TEST(Calibration, MonotoneStaysIncreasingOnReadingsThatAreNot) {
  // Noise can make a mean reading fall below its neighbour's; the fitted
  // curve still rises (by at least its smallest step).
  std::vector<PhotometerReading> readings = {{0, 1.0, 2}, {64, 30.0, 3}, {128, 29.0, 4}, {255, 300.0, 5}};
  auto fit = fit_transfer_curve(readings, kMaxCode, model(CalibrationModel::kMonotone));
  ASSERT_TRUE(fit.ok()) << fit.error().message;
  ASSERT_EQ(fit->knots.size(), 4u);
  EXPECT_GT(fit->knots[2].luminance_rel, fit->knots[1].luminance_rel);
  // The two meet in the middle (their log mean).
  EXPECT_NEAR(fit->knots[1].luminance_rel * fit->max_luminance_cd_m2, std::sqrt(30.0 * 29.0), 0.01);
}

TEST(Calibration, MonotoneNeedsReadingsAtBothEnds) {
  const auto readings = readings_of(srgb_like_cd_m2, {10, 100, 200, 255}, 1, 0.0, 1);
  auto fit = fit_transfer_curve(readings, kMaxCode, model(CalibrationModel::kMonotone));
  ASSERT_FALSE(fit.ok());
  EXPECT_NE(fit.error().message.find("needs readings at code 0 and at code 255"), std::string::npos)
      << fit.error().message;
}

TEST(Calibration, RejectsTooFewCodesAndBadOptions) {
  auto two = fit_transfer_curve({{0, 1.0, 2}, {255, 300.0, 3}, {255, 301.0, 4}}, kMaxCode,
                                model(CalibrationModel::kGamma));
  ASSERT_FALSE(two.ok());
  EXPECT_NE(two.error().message.find("3 or more distinct codes"), std::string::npos) << two.error().message;
  CalibrationOptions bad = model(CalibrationModel::kMonotone);
  bad.max_knots = 1;
  auto r = fit_transfer_curve(readings_of(srgb_like_cd_m2, {0, 100, 255}, 1, 0.0, 1), kMaxCode, bad);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("max_knots must be >= 2 (got 1)"), std::string::npos) << r.error().message;
}

// The fit's curve against the TransferCurve of the prototype file it wrote.
void expect_file_carries_fit(const CalibrationFit& fit, const std::string& name) {
  const Prototype calibrated = calibrated_prototype(*builtin_prototype("dual_lcd"), fit);
  const std::string dir = test::temp_dir("calibration-" + name);
  const std::string file = test::write_text(dir + "/calibrated.toml", prototype_to_toml(calibrated));
  auto loaded = load_prototype_file(file);
  ASSERT_TRUE(loaded.ok()) << loaded.error().message << "\n" << prototype_to_toml(calibrated);
  EXPECT_EQ(loaded->transfer_curve, calibrated.transfer_curve);
  EXPECT_EQ(loaded->max_luminance_cd_m2, fit.max_luminance_cd_m2);
  EXPECT_EQ(loaded->pixel_pitch_mm, 0.280);  // the rest of the prototype is kept
  const TransferCurve curve(loaded.value());
  EXPECT_NEAR(curve.black_level(), fit.black_level_rel, 1e-15);
  for (const CalibrationResidual& r : fit.residuals) {
    EXPECT_NEAR(curve.luminance_rel(r.reading.code) * loaded->max_luminance_cd_m2, r.fitted_cd_m2,
                1e-12 * r.fitted_cd_m2)
        << "code " << r.reading.code;
  }
}

TEST(Calibration, WrittenGammaPrototypeCarriesTheFit) {
  const GammaTruth truth;
  auto fit = fit_transfer_curve(readings_of([&](int c) { return truth.at(c); }, codes_every(8), 2, 0.01, 5),
                                kMaxCode, model(CalibrationModel::kGamma));
  ASSERT_TRUE(fit.ok()) << fit.error().message;
  expect_file_carries_fit(fit.value(), "gamma");
  const Prototype calibrated = calibrated_prototype(*builtin_prototype("dual_lcd"), fit.value());
  EXPECT_TRUE(calibrated.transfer_curve.empty());
  EXPECT_EQ(calibrated.gamma, fit->gamma.gamma);
  EXPECT_EQ(calibrated.contrast_ratio, 1.0 / fit->gamma.black_level_rel);
}

TEST(Calibration, WrittenMonotonePrototypeCarriesTheFit) {
  auto fit = fit_transfer_curve(readings_of(srgb_like_cd_m2, codes_every(3), 1, 0.01, 9), kMaxCode,
                                model(CalibrationModel::kMonotone));
  ASSERT_TRUE(fit.ok()) << fit.error().message;
  expect_file_carries_fit(fit.value(), "monotone");
}

}  // namespace
}  // namespace catra
