// `catra calibrate` through the binary: the example measurements file gives a
// prototype that loads back with the fitted curve; bad input exits 2 naming
// the file, the line and the rule.
#include <cmath>
#include <filesystem>
#include <string>

#include <gtest/gtest.h>

#include "engine/optics/prototype.h"
#include "engine/optics/transfer_curve.h"
#include "tests/test_support.h"

namespace catra {
namespace {

namespace fs = std::filesystem;
using test::run_catra;
using test::contains;
const auto q = test::shell_quote;

// examples/calibration/dual_lcd_far.csv: synthetic readings of
// L = 685 (1/520 + (1 - 1/520) (code/255)^2.31) with 1 % noise.
std::string example_csv() { return std::string(CATRA_TEST_DATA) + "/../../examples/calibration/dual_lcd_far.csv"; }

TEST(CalibrateCli, HelpNamesTheOptions) {
  auto r = run_catra("calibrate --help");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  for (const char* option : {"--prototype", "--measurements", "--model", "--out", "--layer", "--knots"}) {
    EXPECT_TRUE(contains(r.out, option)) << option << "\n" << r.out;
  }
}

TEST(CalibrateCli, GammaOnTheExampleWritesAPrototypeThatLoadsBack) {
  const std::string dir = test::temp_dir("cli-calibrate-gamma");
  const std::string out = dir + "/dual_lcd_calibrated.toml";
  auto r = run_catra("calibrate --prototype dual_lcd --measurements " + q(example_csv()) + " --out " + q(out));
  ASSERT_EQ(r.exit_code, 0) << r.err << r.out;
  for (const char* text : {"model gamma", "std. error", "max_luminance_cd_m2", "contrast_ratio 1/b", "residual_%",
                           "RMS residual", "wrote "}) {
    EXPECT_TRUE(contains(r.out, text)) << text << "\n" << r.out;
  }
  auto p = load_prototype_file(out);
  ASSERT_TRUE(p.ok()) << p.error().message;
  EXPECT_EQ(p->name, "dual_lcd");
  EXPECT_TRUE(p->transfer_curve.empty());
  // The example's truth, to its 1 % noise.
  EXPECT_NEAR(p->max_luminance_cd_m2, 685.0, 0.01 * 685.0);
  EXPECT_NEAR(p->contrast_ratio, 520.0, 0.03 * 520.0);
  EXPECT_NEAR(p->gamma, 2.31, 0.02);
  fs::remove_all(dir);
}

// As every command (apps/output_paths.h): --out NEW/x.toml makes its folder,
// bad input makes none, and one that cannot be made exits 1 naming --out.
TEST(CalibrateCli, MakesTheFolderOfItsOutput) {
  const std::string dir = test::temp_dir("cli-calibrate-folders");
  const std::string out = dir + "/new/folder/calibrated.toml";
  auto r = run_catra("calibrate --prototype dual_lcd --measurements " + q(example_csv()) + " --out " + q(out) +
                     " --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.err << r.out;
  EXPECT_TRUE(load_prototype_file(out).ok());
  auto bad = run_catra("calibrate --prototype dual_lcd --measurements " + q(dir + "/none.csv") + " --out " +
                       q(dir + "/refused/calibrated.toml"));
  EXPECT_EQ(bad.exit_code, 2) << bad.err;
  EXPECT_FALSE(fs::exists(dir + "/refused"));
  test::write_text(dir + "/a-file", "");
  auto blocked = run_catra("calibrate --prototype dual_lcd --measurements " + q(example_csv()) + " --out " +
                           q(dir + "/a-file/sub/calibrated.toml") + " --quiet");
  EXPECT_EQ(blocked.exit_code, 1) << blocked.err;
  EXPECT_TRUE(contains(blocked.err, "--out " + dir + "/a-file/sub/calibrated.toml: cannot make its parent folder"))
      << blocked.err;
  fs::remove_all(dir);
}

TEST(CalibrateCli, MonotoneWritesATransferCurve) {
  const std::string dir = test::temp_dir("cli-calibrate-monotone");
  const std::string out = dir + "/table.toml";
  auto r = run_catra("calibrate --prototype dual_lcd --model monotone --measurements " + q(example_csv()) +
                     " --out " + q(out));
  ASSERT_EQ(r.exit_code, 0) << r.err << r.out;
  EXPECT_TRUE(contains(r.out, "model monotone: L(code) linear between 17 knots")) << r.out;
  auto p = load_prototype_file(out);
  ASSERT_TRUE(p.ok()) << p.error().message;
  ASSERT_EQ(p->transfer_curve.size(), 17u);
  const TransferCurve curve(p.value());
  EXPECT_EQ(curve.luminance_rel(255), 1.0);
  EXPECT_NEAR(curve.luminance_rel(128) * p->max_luminance_cd_m2,
              685.0 * (1 / 520.0 + (1 - 1 / 520.0) * std::pow(128 / 255.0, 2.31)), 0.02 * 140.0);
  fs::remove_all(dir);
}

TEST(CalibrateCli, BadMeasurementsExit2NamingFileLineAndRule) {
  const std::string dir = test::temp_dir("cli-calibrate-bad");
  const std::string csv = test::write_text(dir + "/far.csv", "code,luminance_cd_m2\n0,1.3\n300,700\n");
  auto r = run_catra("calibrate --prototype dual_lcd --measurements " + q(csv) + " --out " + q(dir + "/p.toml"));
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_TRUE(contains(r.err, csv + " line 3: column `code` must be in 0 .. 255")) << r.err;
  EXPECT_FALSE(fs::exists(dir + "/p.toml"));
  fs::remove_all(dir);
}

TEST(CalibrateCli, NearLayerOfAPinholeMaskIsAnError) {
  const std::string dir = test::temp_dir("cli-calibrate-mask");
  auto r = run_catra("calibrate --prototype phone --layer near --measurements " + q(example_csv()) + " --out " +
                     q(dir + "/p.toml"));
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_TRUE(contains(r.err, "pinhole mask")) << r.err;
  EXPECT_FALSE(fs::exists(dir + "/p.toml"));
  fs::remove_all(dir);
}

TEST(CalibrateCli, MonotoneWithoutBothEndsExits2) {
  const std::string dir = test::temp_dir("cli-calibrate-ends");
  const std::string csv = test::write_text(dir + "/far.csv", "code,luminance_cd_m2\n10,1.3\n100,100\n200,400\n");
  auto r = run_catra("calibrate --prototype dual_lcd --model monotone --measurements " + q(csv) + " --out " +
                     q(dir + "/p.toml"));
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_TRUE(contains(r.err, csv)) << r.err;
  EXPECT_TRUE(contains(r.err, "needs readings at code 0 and at code 255")) << r.err;
  fs::remove_all(dir);
}

}  // namespace
}  // namespace catra

namespace catra {
namespace {

// The near layer's readings give the near layer its own curve; the far
// layer's curve and the white luminance stay as they were.
TEST(CalibrateCli, NearLayerGetsItsOwnCurve) {
  const std::string dir = test::temp_dir("cli-calibrate-near");
  const std::string out = dir + "/dual_lcd_near.toml";
  auto r = test::run_catra("calibrate --prototype dual_lcd --layer near --measurements '" +
                           std::string(CATRA_TEST_DATA) + "/../../examples/calibration/dual_lcd_far.csv' --out '" + out + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto p = load_prototype_file(out);
  ASSERT_TRUE(p.ok()) << p.error().message;
  const Prototype builtin = *builtin_prototype("dual_lcd");
  EXPECT_EQ(p->gamma, builtin.gamma);
  EXPECT_EQ(p->contrast_ratio, builtin.contrast_ratio);
  EXPECT_EQ(p->max_luminance_cd_m2, builtin.max_luminance_cd_m2);
  ASSERT_TRUE(p->near_curve.has_value());
  EXPECT_NEAR(p->near_curve->gamma, 2.31, 0.02);
  EXPECT_NEAR(p->near_curve->contrast_ratio, 520.0, 10.0);
  // The near layer's codes follow the fit, the far layer's the built-in gamma.
  EXPECT_NEAR(TransferCurve::near_layer(p.value()).luminance_rel(128), std::pow(128.0 / 255.0, 2.31), 0.01);
  EXPECT_DOUBLE_EQ(TransferCurve(p.value()).luminance_rel(128), TransferCurve(builtin).luminance_rel(128));
}

}  // namespace
}  // namespace catra
