// A prototype's measured transfer curve (the `transfer_curve` key,
// prototypes.md "Luminance"): the file rules, the round trip, and a
// TransferCurve that interpolates the table and inverts it exactly.
#include <cmath>
#include <string>

#include <gtest/gtest.h>

#include "engine/optics/prototype.h"
#include "engine/optics/transfer_curve.h"

namespace catra {
namespace {

constexpr const char* kLabel = "protos/table.toml";

// A dual-LCD-like prototype file with `extra` lines (the curve keys).
std::string file_with(const std::string& extra, const std::string& contrast_ratio = "500.0") {
  return "name = \"table\"\nnear_layer = \"lcd\"\npixel_pitch_mm = 0.28\nlayer_gap_mm = 24.0\n"
         "lens_diopters = 20.0\nmax_luminance_cd_m2 = 600.0\nbit_depth = 8\ncontrast_ratio = " +
         contrast_ratio + "\ntests = [\"pupil\", \"scan\"]\n" + extra;
}

const std::string kCurve = "transfer_curve = [[0, 0.002], [64, 0.05], [128, 0.25], [255, 1.0]]\n";

::testing::AssertionResult rejects(const std::string& text, const std::string& key, const std::string& rule) {
  auto r = parse_prototype_toml(text, kLabel);
  if (r.ok()) return ::testing::AssertionFailure() << "the prototype loaded";
  const std::string& m = r.error().message;
  if (m.find(kLabel) == std::string::npos || m.find("`" + key + "`") == std::string::npos ||
      m.find(rule) == std::string::npos) {
    return ::testing::AssertionFailure() << "expected file, `" << key << "` and \"" << rule << "\" in: " << m;
  }
  return ::testing::AssertionSuccess();
}

TEST(TransferCurveTable, LoadsAndInterpolatesLinearlyBetweenKnots) {
  auto p = parse_prototype_toml(file_with(kCurve), kLabel);
  ASSERT_TRUE(p.ok()) << p.error().message;
  ASSERT_EQ(p->transfer_curve.size(), 4u);
  EXPECT_EQ(p->transfer_curve[1], (TransferKnot{64, 0.05}));
  const TransferCurve curve(p.value());
  EXPECT_EQ(curve.black_level(), 0.002);
  EXPECT_EQ(curve.luminance_rel(0), 0.002);
  EXPECT_EQ(curve.luminance_rel(64), 0.05);
  EXPECT_DOUBLE_EQ(curve.luminance_rel(32), (0.002 + 0.05) / 2);
  EXPECT_DOUBLE_EQ(curve.luminance_rel(96), 0.05 + 0.5 * (0.25 - 0.05));
  EXPECT_DOUBLE_EQ(curve.luminance_rel(200), 0.25 + (200.0 - 128.0) / 127.0 * 0.75);
  EXPECT_EQ(curve.luminance_rel(255), 1.0);
}

TEST(TransferCurveTable, NearestCodeIsExact) {
  auto p = parse_prototype_toml(file_with(kCurve), kLabel);
  ASSERT_TRUE(p.ok()) << p.error().message;
  const TransferCurve curve(p.value());
  for (int code = 0; code <= 255; ++code) EXPECT_EQ(curve.nearest_code(curve.luminance_rel(code)), code);
  EXPECT_EQ(curve.nearest_code(0.0), 0);
  EXPECT_EQ(curve.nearest_code(2.0), 255);
  for (double target = 0.0; target <= 1.0; target += 0.000731) {
    const int k = curve.nearest_code(target);
    const double err = std::abs(curve.luminance_rel(k) - target);
    if (k > 0) {
      EXPECT_LE(err, std::abs(curve.luminance_rel(k - 1) - target));
    }
    if (k < 255) {
      EXPECT_LE(err, std::abs(curve.luminance_rel(k + 1) - target));
    }
  }
}

TEST(TransferCurveTable, RoundTripsThroughToml) {
  auto p = parse_prototype_toml(file_with(kCurve), kLabel);
  ASSERT_TRUE(p.ok()) << p.error().message;
  Prototype modified = p.value();
  modified.transfer_curve[1].luminance_rel = 1.0 / 21.0;  // needs every digit
  const std::string text = prototype_to_toml(modified);
  EXPECT_NE(text.find("transfer_curve"), std::string::npos) << text;
  EXPECT_EQ(text.find("gamma"), std::string::npos) << "a table replaces gamma:\n" << text;
  auto back = parse_prototype_toml(text, "round-trip");
  ASSERT_TRUE(back.ok()) << back.error().message << "\n" << text;
  EXPECT_EQ(back->transfer_curve, modified.transfer_curve);
  EXPECT_EQ(back->contrast_ratio, modified.contrast_ratio);
  const TransferCurve a(modified), b(back.value());
  for (int code = 0; code <= 255; ++code) EXPECT_EQ(a.luminance_rel(code), b.luminance_rel(code));
}

TEST(TransferCurveTable, GammaPrototypesWriteNoTable) {
  const std::string text = prototype_to_toml(*builtin_prototype("dual_lcd"));
  EXPECT_EQ(text.find("transfer_curve"), std::string::npos) << text;
  EXPECT_NE(text.find("gamma"), std::string::npos) << text;
}

TEST(TransferCurveTable, RejectsBrokenTables) {
  EXPECT_TRUE(rejects(file_with("transfer_curve = [[0, 0.002]]\n"), "transfer_curve", "at least 2"));
  EXPECT_TRUE(rejects(file_with("transfer_curve = [[0, 0.002, 1], [255, 1.0]]\n"), "transfer_curve",
                      "must be an array of [x, y] pairs"));
  EXPECT_TRUE(rejects(file_with("transfer_curve = [[0, 0.002], [12.5, 0.1], [255, 1.0]]\n"), "transfer_curve",
                      "knot 1 [12.5, 0.1]: the code must be a whole number in 0 .. 255"));
  EXPECT_TRUE(rejects(file_with("transfer_curve = [[0, 0.002], [300, 1.0]]\n"), "transfer_curve",
                      "the code must be a whole number in 0 .. 255"));
  EXPECT_TRUE(rejects(file_with("transfer_curve = [[0, 0.002], [128, 0.2], [128, 0.3], [255, 1.0]]\n"),
                      "transfer_curve", "knot 2 [128, 0.3]: codes must be strictly increasing"));
  EXPECT_TRUE(rejects(file_with("transfer_curve = [[0, 0.002], [128, 0.3], [200, 0.3], [255, 1.0]]\n"),
                      "transfer_curve", "knot 2 [200, 0.3]: luminances must be strictly increasing"));
  EXPECT_TRUE(rejects(file_with("transfer_curve = [[0, 0.0], [255, 1.0]]\n"), "transfer_curve",
                      "knot 0 [0, 0]: the luminance relative to full white must be in (0, 1]"));
  EXPECT_TRUE(rejects(file_with("transfer_curve = [[1, 0.002], [255, 1.0]]\n"), "transfer_curve",
                      "the first knot must be at code 0 (got 1)"));
  EXPECT_TRUE(rejects(file_with("transfer_curve = [[0, 0.002], [254, 1.0]]\n"), "transfer_curve",
                      "the last knot must be at code 255"));
  EXPECT_TRUE(rejects(file_with("transfer_curve = [[0, 0.002], [255, 0.9]]\n"), "transfer_curve",
                      "the last knot's luminance must be 1"));
  EXPECT_TRUE(rejects(file_with("transfer_curve = \"srgb\"\n"), "transfer_curve", "must be an array"));
}

TEST(TransferCurveTable, RejectsATableWithGammaOrAnotherBlackLevel) {
  EXPECT_TRUE(rejects(file_with(kCurve + "gamma = 2.2\n"), "gamma", "cannot be given with `transfer_curve`"));
  EXPECT_TRUE(rejects(file_with(kCurve, "550.0"), "contrast_ratio",
                      "must be 1 / the luminance of code 0 in `transfer_curve` (500; got 550)"));
}

TEST(TransferCurveTable, TableFollowsTheBitDepth) {
  auto p = parse_prototype_toml(file_with("transfer_curve = [[0, 0.002], [1023, 1.0]]\n"), kLabel);
  ASSERT_FALSE(p.ok());  // bit_depth 8: the top code is 255
  std::string ten = file_with("transfer_curve = [[0, 0.002], [1023, 1.0]]\n");
  ten.replace(ten.find("bit_depth = 8"), 13, "bit_depth = 10");
  auto q = parse_prototype_toml(ten, kLabel);
  ASSERT_TRUE(q.ok()) << q.error().message;
  const TransferCurve curve(q.value());
  EXPECT_EQ(curve.max_code(), 1023);
  EXPECT_DOUBLE_EQ(curve.luminance_rel(1023 / 3), 0.002 + (1023 / 3) / 1023.0 * 0.998);
  for (int code = 0; code <= 1023; ++code) EXPECT_EQ(curve.nearest_code(curve.luminance_rel(code)), code);
}

}  // namespace
}  // namespace catra

namespace catra {
namespace {

const char* kDualWithNearCurve = R"(
name = "dual_near"
near_layer = "lcd"
pixel_pitch_mm = 0.28
layer_gap_mm = 24.0
lens_diopters = 20.0
contrast_ratio = 550.0
max_luminance_cd_m2 = 700.0
tests = ["pupil", "scan", "brightness", "contrast", "psf"]
near_contrast_ratio = 400.0
near_gamma = 1.8
)";

TEST(NearLayerCurve, HasItsOwnGammaAndRoundTrips) {
  auto p = parse_prototype_toml(kDualWithNearCurve, "dual_near.toml");
  ASSERT_TRUE(p.ok()) << p.error().message;
  ASSERT_TRUE(p->near_curve.has_value());
  const TransferCurve near = TransferCurve::near_layer(p.value());
  EXPECT_DOUBLE_EQ(near.black_level(), 1.0 / 400.0);
  EXPECT_DOUBLE_EQ(near.luminance_rel(100), 1.0 / 400.0 + (1.0 - 1.0 / 400.0) * std::pow(100.0 / 255.0, 1.8));
  EXPECT_DOUBLE_EQ(TransferCurve(p.value()).black_level(), 1.0 / 550.0);
  auto back = parse_prototype_toml(prototype_to_toml(p.value()), "round trip");
  ASSERT_TRUE(back.ok()) << back.error().message;
  ASSERT_TRUE(back->near_curve.has_value());
  EXPECT_EQ(back->near_curve->gamma, 1.8);
  EXPECT_EQ(back->near_curve->contrast_ratio, 400.0);
  // Without the keys the near layer shares the far layer's curve.
  const Prototype dual = *builtin_prototype("dual_lcd");
  EXPECT_FALSE(dual.near_curve.has_value());
  EXPECT_EQ(TransferCurve::near_layer(dual).luminance_rel(77), TransferCurve(dual).luminance_rel(77));
}

TEST(NearLayerCurve, RulesNameTheKey) {
  auto without_ratio = parse_prototype_toml(std::string(kDualWithNearCurve).replace(
                                                std::string(kDualWithNearCurve).find("near_contrast_ratio = 400.0"),
                                                std::string("near_contrast_ratio = 400.0").size(), ""),
                                            "f.toml");
  ASSERT_FALSE(without_ratio.ok());
  EXPECT_NE(without_ratio.error().message.find("near_contrast_ratio"), std::string::npos) << without_ratio.error().message;
  const Prototype phone = *builtin_prototype("phone");
  std::string mask = prototype_to_toml(phone) + "\nnear_gamma = 2.0\nnear_contrast_ratio = 300.0\n";
  auto on_mask = parse_prototype_toml(mask, "m.toml");
  ASSERT_FALSE(on_mask.ok());
  EXPECT_NE(on_mask.error().message.find("only an lcd near layer"), std::string::npos) << on_mask.error().message;
}

}  // namespace
}  // namespace catra
