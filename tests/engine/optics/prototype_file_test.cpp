// Prototype files (prototypes.md): the built-in prototypes round-trip through
// their TOML; a file that breaks a rule is rejected naming the file and key.
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "engine/optics/prototype.h"
#include "tests/test_support.h"

namespace catra {
namespace {

namespace fs = std::filesystem;

constexpr const char* kLabel = "protos/under-test.toml";

void expect_same(const Prototype& a, const Prototype& b) {
  EXPECT_EQ(a.name, b.name);
  EXPECT_EQ(a.far_layer, b.far_layer);
  EXPECT_EQ(a.near_layer, b.near_layer);
  EXPECT_EQ(a.pixel_pitch_mm, b.pixel_pitch_mm);
  EXPECT_EQ(a.layer_gap_mm, b.layer_gap_mm);
  EXPECT_EQ(a.lens_diopters, b.lens_diopters);
  EXPECT_EQ(a.pinhole_radius_mm, b.pinhole_radius_mm);
  EXPECT_EQ(a.contrast_ratio, b.contrast_ratio);
  EXPECT_EQ(a.max_luminance_cd_m2, b.max_luminance_cd_m2);
  EXPECT_EQ(a.bit_depth, b.bit_depth);
  EXPECT_EQ(a.gamma, b.gamma);
  EXPECT_EQ(a.eye_relief_mm, b.eye_relief_mm);
  EXPECT_EQ(a.tests, b.tests);
  EXPECT_EQ(a.beam_radius_mm_override, b.beam_radius_mm_override);
}

// A valid prototype file as key = value lines, to break one at a time.
using Lines = std::vector<std::pair<std::string, std::string>>;

Lines lcd_lines() {
  return {{"name", "\"bench\""},
          {"far_layer", "\"bench LCD\""},
          {"near_layer", "\"lcd\""},
          {"pixel_pitch_mm", "0.28"},
          {"layer_gap_mm", "24.0"},
          {"lens_diopters", "20.0"},
          {"contrast_ratio", "550.0"},
          {"max_luminance_cd_m2", "700.0"},
          {"bit_depth", "8"},
          {"tests", "[\"pupil\", \"scan\", \"brightness\", \"contrast\", \"psf\"]"}};
}

Lines mask_lines() {
  Lines l = lcd_lines();
  for (auto& [k, v] : l) {
    if (k == "near_layer") v = "\"pinhole_mask\"";
    if (k == "tests") v = "[\"pupil\", \"scan\", \"brightness\"]";
  }
  l.emplace_back("pinhole_radius_mm", "0.1");
  return l;
}

// `lines` with `key` set to `value` (added when absent).
Lines with(Lines lines, const std::string& key, const std::string& value) {
  for (auto& [k, v] : lines) {
    if (k == key) {
      v = value;
      return lines;
    }
  }
  lines.emplace_back(key, value);
  return lines;
}

Lines without(Lines lines, const std::string& key) {
  std::erase_if(lines, [&](const auto& kv) { return kv.first == key; });
  return lines;
}

std::string text(const Lines& lines) {
  std::string s;
  for (const auto& [k, v] : lines) s += k + " = " + v + "\n";
  return s;
}

::testing::AssertionResult rejected(const Result<Prototype>& r, const std::string& label, const std::string& key,
                                    const std::string& rule) {
  if (r.ok()) return ::testing::AssertionFailure() << "the prototype loaded; expected a rejection of `" << key << "`";
  const std::string& m = r.error().message;
  if (m.find(label) == std::string::npos) {
    return ::testing::AssertionFailure() << "message does not name the file `" << label << "`: " << m;
  }
  if (m.find("`" + key + "`") == std::string::npos) {
    return ::testing::AssertionFailure() << "message does not name the key `" << key << "`: " << m;
  }
  if (m.find(rule) == std::string::npos) {
    return ::testing::AssertionFailure() << "message does not state the rule \"" << rule << "\": " << m;
  }
  return ::testing::AssertionSuccess();
}

::testing::AssertionResult rejects(const Lines& lines, const std::string& key, const std::string& rule) {
  return rejected(parse_prototype_toml(text(lines), kLabel), kLabel, key, rule);
}

// ---------------------------------------------------------------- round trips

TEST(Prototype, BuiltInsRoundTripThroughToml) {
  for (const std::string& name : builtin_prototype_names()) {
    SCOPED_TRACE(name);
    auto p = builtin_prototype(name);
    ASSERT_TRUE(p);
    auto back = parse_prototype_toml(prototype_to_toml(*p), "round-trip of " + name);
    ASSERT_TRUE(back.ok()) << back.error().message << "\n" << prototype_to_toml(*p);
    expect_same(*p, back.value());
  }
}

TEST(Prototype, BuiltInsRoundTripThroughAFile) {
  const std::string dir = test::temp_dir("prototype-roundtrip");
  for (const std::string& name : builtin_prototype_names()) {
    SCOPED_TRACE(name);
    auto p = builtin_prototype(name);
    ASSERT_TRUE(p);
    const std::string file = test::write_text(dir + "/" + name + ".toml", prototype_to_toml(*p));
    auto back = load_prototype(file);
    ASSERT_TRUE(back.ok()) << back.error().message;
    expect_same(*p, back.value());
  }
  fs::remove_all(dir);
}

TEST(Prototype, EveryFieldRoundTrips) {
  Prototype p = *builtin_prototype("dual_lcd");
  p.name = "modified";
  p.pixel_pitch_mm = 0.123456789012345;
  p.layer_gap_mm = 1.0 / 3.0;
  p.gamma = 2.4;
  p.bit_depth = 10;
  p.eye_relief_mm = 12.5;
  p.beam_radius_mm_override = 0.31415926535;
  p.tests = {Task::kScan, Task::kPupil, Task::kPsf};
  auto back = parse_prototype_toml(prototype_to_toml(p), "round-trip");
  ASSERT_TRUE(back.ok()) << back.error().message;
  expect_same(p, back.value());
}

TEST(Prototype, BuiltInsMatchTheSpecTable) {
  auto dual = builtin_prototype("dual_lcd");
  auto dlp = builtin_prototype("dlp_mask");
  auto phone = builtin_prototype("phone");
  ASSERT_TRUE(dual && dlp && phone);
  EXPECT_EQ(dual->near_layer, NearLayer::kLcd);
  EXPECT_TRUE(dual->supports(Task::kPsf) && dual->supports(Task::kContrast));
  EXPECT_DOUBLE_EQ(dual->pixel_pitch_mm, 0.280);
  EXPECT_DOUBLE_EQ(dual->layer_gap_mm, 24.0);
  EXPECT_DOUBLE_EQ(dual->lens_diopters, 20.0);
  for (const Prototype* m : {&*dlp, &*phone}) {
    EXPECT_EQ(m->near_layer, NearLayer::kPinholeMask);
    EXPECT_FALSE(m->supports(Task::kPsf));
    EXPECT_FALSE(m->supports(Task::kContrast));
    EXPECT_TRUE(m->supports(Task::kPupil) && m->supports(Task::kScan) && m->supports(Task::kBrightness));
  }
  EXPECT_DOUBLE_EQ(phone->pixel_pitch_mm, 0.141);
  EXPECT_DOUBLE_EQ(phone->layer_gap_mm, 40.0);
  EXPECT_DOUBLE_EQ(phone->lens_diopters, 25.0);
  EXPECT_DOUBLE_EQ(dlp->pixel_pitch_mm, 0.0625);
  EXPECT_DOUBLE_EQ(dlp->layer_gap_mm, 81.0);
  EXPECT_DOUBLE_EQ(dlp->lens_diopters, 16.0);
  EXPECT_FALSE(builtin_prototype("no_such"));
}

TEST(Prototype, ValidFilesLoad) {
  auto lcd = parse_prototype_toml(text(lcd_lines()), kLabel);
  ASSERT_TRUE(lcd.ok()) << lcd.error().message;
  EXPECT_EQ(lcd->name, "bench");
  EXPECT_EQ(lcd->near_layer, NearLayer::kLcd);
  EXPECT_DOUBLE_EQ(lcd->gamma, 2.2);  // the default transfer curve
  EXPECT_FALSE(lcd->beam_radius_mm_override);
  auto mask = parse_prototype_toml(text(with(mask_lines(), "beam_radius_mm", "0.4")), kLabel);
  ASSERT_TRUE(mask.ok()) << mask.error().message;
  EXPECT_EQ(mask->near_layer, NearLayer::kPinholeMask);
  EXPECT_DOUBLE_EQ(mask->pinhole_radius_mm, 0.1);
  ASSERT_TRUE(mask->beam_radius_mm_override);
  EXPECT_DOUBLE_EQ(*mask->beam_radius_mm_override, 0.4);
}

// ---------------------------------------------------------------- broken rules

TEST(Prototype, RejectsInvalidToml) {
  auto r = parse_prototype_toml("name = \"x\"\npixel_pitch_mm = = 1\n", kLabel);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find(kLabel), std::string::npos) << r.error().message;
  EXPECT_NE(r.error().message.find("not valid TOML"), std::string::npos) << r.error().message;
}

TEST(Prototype, RejectsMissingName) {
  EXPECT_TRUE(rejects(without(lcd_lines(), "name"), "name", "is required"));
}

TEST(Prototype, RejectsUnknownNearLayer) {
  EXPECT_TRUE(rejects(with(lcd_lines(), "near_layer", "\"oled\""), "near_layer", "must be \"lcd\" or \"pinhole_mask\""));
}

TEST(Prototype, RejectsMissingNearLayer) {
  EXPECT_TRUE(rejects(without(lcd_lines(), "near_layer"), "near_layer", "is required"));
}

TEST(Prototype, RejectsNonPositivePixelPitch) {
  for (const char* v : {"0", "-0.28"}) {
    SCOPED_TRACE(v);
    EXPECT_TRUE(rejects(with(lcd_lines(), "pixel_pitch_mm", v), "pixel_pitch_mm", "must be > 0"));
  }
}

TEST(Prototype, RejectsNonPositiveLayerGap) {
  for (const char* v : {"0", "-24"}) {
    SCOPED_TRACE(v);
    EXPECT_TRUE(rejects(with(lcd_lines(), "layer_gap_mm", v), "layer_gap_mm", "must be > 0"));
  }
}

TEST(Prototype, RejectsNonPositiveLensDiopters) {
  for (const char* v : {"0", "-20.0"}) {
    SCOPED_TRACE(v);
    EXPECT_TRUE(rejects(with(lcd_lines(), "lens_diopters", v), "lens_diopters", "must be > 0"));
  }
}

TEST(Prototype, RejectsMissingGeometry) {
  for (const char* key : {"pixel_pitch_mm", "layer_gap_mm", "lens_diopters", "contrast_ratio", "max_luminance_cd_m2"}) {
    SCOPED_TRACE(key);
    EXPECT_TRUE(rejects(without(lcd_lines(), key), key, "is required"));
  }
}

TEST(Prototype, RejectsContrastRatioNotAboveOne) {
  for (const char* v : {"1.0", "0.5", "-3"}) {
    SCOPED_TRACE(v);
    EXPECT_TRUE(rejects(with(lcd_lines(), "contrast_ratio", v), "contrast_ratio", "must be > 1"));
  }
}

TEST(Prototype, RejectsBitDepthOutOfRange) {
  for (const char* v : {"0", "17", "-8"}) {
    SCOPED_TRACE(v);
    EXPECT_TRUE(rejects(with(lcd_lines(), "bit_depth", v), "bit_depth", "must be in 1 .. 16"));
  }
}

// 2^32 + 8 is far out of 1 .. 16; it must not wrap to 8 on its way to an int.
TEST(Prototype, RejectsBitDepthBeyondTheIntRange) {
  auto r = parse_prototype_toml(text(with(lcd_lines(), "bit_depth", "4294967304")), kLabel);
  EXPECT_FALSE(r.ok()) << "bit_depth = 4294967304 loaded as " << r->bit_depth;
  if (!r.ok()) {
    EXPECT_NE(r.error().message.find("`bit_depth`"), std::string::npos) << r.error().message;
  }
}

TEST(Prototype, RejectsNonIntegerBitDepth) {
  EXPECT_TRUE(rejects(with(lcd_lines(), "bit_depth", "8.5"), "bit_depth", "must be an integer"));
}

TEST(Prototype, RejectsWrongTypes) {
  EXPECT_TRUE(rejects(with(lcd_lines(), "pixel_pitch_mm", "\"0.28\""), "pixel_pitch_mm", "must be a number"));
  EXPECT_TRUE(rejects(with(lcd_lines(), "name", "3"), "name", "must be a string"));
  EXPECT_TRUE(rejects(with(lcd_lines(), "tests", "\"pupil, scan\""), "tests", "must be an array of strings"));
}

TEST(Prototype, RejectsUnknownTestName) {
  EXPECT_TRUE(rejects(with(lcd_lines(), "tests", "[\"pupil\", \"scan\", \"acuity\"]"), "tests", "unknown test \"acuity\""));
}

TEST(Prototype, RejectsPinholeMaskListingPsf) {
  EXPECT_TRUE(rejects(with(mask_lines(), "tests", "[\"pupil\", \"scan\", \"psf\"]"), "tests", "pinhole_mask"));
  EXPECT_TRUE(rejects(with(mask_lines(), "tests", "[\"pupil\", \"scan\", \"psf\"]"), "tests", "cannot run the psf test"));
}

TEST(Prototype, RejectsPinholeMaskListingContrast) {
  EXPECT_TRUE(rejects(with(mask_lines(), "tests", "[\"pupil\", \"scan\", \"contrast\"]"), "tests",
                      "cannot run the contrast test"));
}

TEST(Prototype, RejectsTestsWithoutPupil) {
  EXPECT_TRUE(rejects(with(lcd_lines(), "tests", "[\"scan\", \"brightness\"]"), "tests", "must include \"pupil\""));
}

TEST(Prototype, RejectsTestsWithoutScan) {
  EXPECT_TRUE(rejects(with(lcd_lines(), "tests", "[\"pupil\", \"brightness\"]"), "tests", "must include \"scan\""));
}

TEST(Prototype, RejectsMissingTests) {
  EXPECT_TRUE(rejects(without(lcd_lines(), "tests"), "tests", "is required"));
}

TEST(Prototype, RejectsNonPositiveBeamRadius) {
  for (const char* v : {"0", "-0.1"}) {
    SCOPED_TRACE(v);
    EXPECT_TRUE(rejects(with(lcd_lines(), "beam_radius_mm", v), "beam_radius_mm", "must be > 0"));
  }
}

TEST(Prototype, RejectsPinholeRadiusOnAnLcd) {
  EXPECT_TRUE(rejects(with(lcd_lines(), "pinhole_radius_mm", "0.1"), "pinhole_radius_mm",
                      "only a pinhole_mask near layer has a pinhole radius"));
}

TEST(Prototype, RejectsNonPositivePinholeRadius) {
  EXPECT_TRUE(rejects(with(mask_lines(), "pinhole_radius_mm", "0"), "pinhole_radius_mm", "must be > 0"));
}

TEST(Prototype, RejectsBadTransferCurveAndEyeRelief) {
  EXPECT_TRUE(rejects(with(lcd_lines(), "gamma", "0"), "gamma", "must be > 0"));
  EXPECT_TRUE(rejects(with(lcd_lines(), "eye_relief_mm", "-1"), "eye_relief_mm", "must be >= 0"));
}

TEST(Prototype, RejectsUnknownKey) {
  EXPECT_TRUE(rejects(with(lcd_lines(), "pixel_pitch", "0.28"), "pixel_pitch", "unknown key"));
  EXPECT_TRUE(rejects(with(lcd_lines(), "[extra]\nfoo", "1"), "extra", "unknown key"));
}

TEST(Prototype, FileErrorsNameTheFile) {
  const std::string dir = test::temp_dir("prototype-file-errors");
  const std::string file = test::write_text(dir + "/bad.toml", text(with(lcd_lines(), "layer_gap_mm", "0")));
  EXPECT_TRUE(rejected(load_prototype_file(file), file, "layer_gap_mm", "must be > 0"));
  EXPECT_TRUE(rejected(load_prototype(file), file, "layer_gap_mm", "must be > 0"));
  const std::string broken = test::write_text(dir + "/broken.toml", "name = [\n");
  auto r = load_prototype(broken);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find(broken), std::string::npos) << r.error().message;
  EXPECT_NE(r.error().message.find("not valid TOML"), std::string::npos) << r.error().message;
  fs::remove_all(dir);
}

TEST(Prototype, MissingFileNamesTheFile) {
  const std::string dir = test::temp_dir("prototype-missing-file");
  auto r = load_prototype_file(dir + "/none.toml");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find(dir + "/none.toml"), std::string::npos) << r.error().message;
  fs::remove_all(dir);
}

TEST(Prototype, UnknownNameThatIsNotAFile) {
  auto r = load_prototype("no_such_prototype");
  ASSERT_FALSE(r.ok());
  const std::string& m = r.error().message;
  EXPECT_NE(m.find("no_such_prototype"), std::string::npos) << m;
  // Both readings of the argument: a built-in name (listed) and a file.
  EXPECT_NE(m.find("built-in"), std::string::npos) << m;
  for (const std::string& name : builtin_prototype_names()) EXPECT_NE(m.find(name), std::string::npos) << m;
  EXPECT_NE(m.find("file"), std::string::npos) << m;
}

TEST(Prototype, RequireTaskExplainsThePinholeMask) {
  auto phone = builtin_prototype("phone");
  ASSERT_TRUE(phone);
  EXPECT_TRUE(require_task(*phone, Task::kScan).ok());
  Status psf = require_task(*phone, Task::kPsf);
  ASSERT_FALSE(psf.ok());
  EXPECT_NE(psf.error().message.find("pinhole mask"), std::string::npos) << psf.error().message;
  EXPECT_NE(psf.error().message.find("PSF model pattern"), std::string::npos) << psf.error().message;
  Status contrast = require_task(*phone, Task::kContrast);
  ASSERT_FALSE(contrast.ok());
  EXPECT_NE(contrast.error().message.find("Landolt C"), std::string::npos) << contrast.error().message;
  EXPECT_TRUE(require_task(*builtin_prototype("dual_lcd"), Task::kPsf).ok());
}

}  // namespace
}  // namespace catra

namespace catra {
namespace {

// Found by the study fuzzer: a prototype name longer than a path may be made
// std::filesystem::exists throw (ENAMETOOLONG), which ended the process. It
// is refused like any other name that is neither built in nor a file.
TEST(PrototypeFile, ANameTooLongForAPathIsRefusedNotThrown) {
  const std::string name(5000, '[');
  Result<Prototype> p = Error{"not run"};
  EXPECT_NO_THROW(p = load_prototype(name));
  ASSERT_FALSE(p.ok());
  EXPECT_NE(p.error().message.find("neither a built-in prototype"), std::string::npos) << p.error().message;
}

}  // namespace
}  // namespace catra
