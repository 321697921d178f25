// The measurements file of `catra calibrate` (display/calibration/photometer_readings.h):
// what it accepts, and that each broken rule is reported with the file, the
// line and the rule.
#include <string>

#include <gtest/gtest.h>

#include "display/calibration/photometer_readings.h"
#include "tests/test_support.h"

namespace catra {
namespace {

constexpr const char* kLabel = "bench/far.csv";

Result<std::vector<PhotometerReading>> parse(const std::string& text, DisplayLayer layer = DisplayLayer::kFar) {
  return parse_photometer_csv(text, kLabel, 255, layer);
}

::testing::AssertionResult rejected(const std::string& text, const std::string& where, const std::string& rule) {
  auto r = parse(text);
  if (r.ok()) return ::testing::AssertionFailure() << "the file was accepted";
  const std::string& m = r.error().message;
  if (m.find(std::string(kLabel) + where) == std::string::npos) {
    return ::testing::AssertionFailure() << "message does not name `" << kLabel << where << "`: " << m;
  }
  if (m.find(rule) == std::string::npos) return ::testing::AssertionFailure() << "no rule \"" << rule << "\": " << m;
  return ::testing::AssertionSuccess();
}

const std::string kHeader = "code,luminance_cd_m2\n";

TEST(PhotometerReadings, ReadsRowsWithCommentsBlanksAndRepeats) {
  auto r = parse("# a comment\n\n code , luminance_cd_m2 \r\n0,1.5\n128,80.25\n128,81\n# more\n255,700e0\n");
  ASSERT_TRUE(r.ok()) << r.error().message;
  ASSERT_EQ(r->size(), 4u);
  EXPECT_EQ((*r)[0].code, 0);
  EXPECT_EQ((*r)[0].luminance_cd_m2, 1.5);
  EXPECT_EQ((*r)[0].line, 4);
  EXPECT_EQ((*r)[2].code, 128);
  EXPECT_EQ((*r)[2].luminance_cd_m2, 81.0);
  EXPECT_EQ((*r)[3].luminance_cd_m2, 700.0);
  EXPECT_EQ((*r)[3].line, 8);
}

TEST(PhotometerReadings, LayerColumnSelectsTheLayer) {
  const std::string text = "layer,luminance_cd_m2,code\nfar,1,0\nnear,2,0\nfar,50,128\nnear,60,128\nfar,700,255\n"
                           "near,650,255\n";
  auto far = parse(text, DisplayLayer::kFar);
  auto near = parse(text, DisplayLayer::kNear);
  ASSERT_TRUE(far.ok()) << far.error().message;
  ASSERT_TRUE(near.ok()) << near.error().message;
  ASSERT_EQ(far->size(), 3u);
  ASSERT_EQ(near->size(), 3u);
  EXPECT_EQ((*far)[1].luminance_cd_m2, 50.0);
  EXPECT_EQ((*near)[1].luminance_cd_m2, 60.0);
  EXPECT_EQ((*near)[2].line, 7);
}

// Issue 12: what a spreadsheet's "save as CSV" writes: a byte-order mark,
// quoted fields (a quoted header, a quoted number, "" inside quotes).
TEST(PhotometerReadings, ReadsWhatSpreadsheetsWrite) {
  auto r = parse("\xEF\xBB\xBF\"code\",\"luminance_cd_m2\"\r\n0,\"1.5\"\r\n\"128\", 80.25\r\n255,700\r\n");
  ASSERT_TRUE(r.ok()) << r.error().message;
  ASSERT_EQ(r->size(), 3u);
  EXPECT_EQ((*r)[0].luminance_cd_m2, 1.5);
  EXPECT_EQ((*r)[1].code, 128);
  EXPECT_EQ((*r)[2].line, 4);
  // A quoted field keeps its comma, and so is one (bad) value, not two.
  EXPECT_TRUE(rejected(kHeader + "0,\"1,5\"\n", " line 2", "must be a number (got `1,5`)"));
  EXPECT_TRUE(rejected("\"code\"\"x\",luminance_cd_m2\n", " line 1", "got `code\"x`"));
  EXPECT_TRUE(rejected(kHeader + "0,\"1.5\n", " line 2", "a quoted field does not end"));
  EXPECT_TRUE(rejected(kHeader + "0,\"1.5\"x\n", " line 2", "after a quoted field"));
}

TEST(PhotometerReadings, RejectsAMissingHeader) {
  EXPECT_TRUE(rejected("0,1.5\n128,80\n255,700\n", " line 1", "missing header line `code,luminance_cd_m2`"));
  EXPECT_TRUE(rejected("# only comments\n", "", "no header line"));
}

TEST(PhotometerReadings, RejectsABadHeader) {
  EXPECT_TRUE(rejected("code,luminance\n", " line 1", "got `luminance`"));
  EXPECT_TRUE(rejected("code,code,luminance_cd_m2\n", " line 1", "names column `code` twice"));
  EXPECT_TRUE(rejected("code,layer\n", " line 1", "must name the columns code and luminance_cd_m2"));
}

TEST(PhotometerReadings, RejectsACodeThatIsNotAWholeNumber) {
  EXPECT_TRUE(rejected(kHeader + "0,1\nabc,2\n", " line 3", "column `code` must be a whole number (got `abc`)"));
  EXPECT_TRUE(rejected(kHeader + "12.5,1\n", " line 2", "column `code` must be a whole number"));
}

TEST(PhotometerReadings, RejectsACodeOutsideTheBitDepth) {
  EXPECT_TRUE(rejected(kHeader + "256,700\n", " line 2", "column `code` must be in 0 .. 255"));
  EXPECT_TRUE(rejected(kHeader + "-1,700\n", " line 2", "column `code` must be in 0 .. 255"));
}

TEST(PhotometerReadings, RejectsLuminanceThatIsNotAPositiveNumber) {
  EXPECT_TRUE(rejected(kHeader + "0,bright\n", " line 2", "column `luminance_cd_m2` must be a number (got `bright`)"));
  EXPECT_TRUE(rejected(kHeader + "0,12cd\n", " line 2", "must be a number"));
  EXPECT_TRUE(rejected(kHeader + "0,nan\n", " line 2", "must be a number"));
  EXPECT_TRUE(rejected(kHeader + "0,-0.5\n", " line 2", "must not be negative (got -0.5)"));
  EXPECT_TRUE(rejected(kHeader + "0,0\n", " line 2", "must be > 0: the fit compares log luminances"));
}

TEST(PhotometerReadings, RejectsAWrongNumberOfFields) {
  EXPECT_TRUE(rejected(kHeader + "0,1,2\n", " line 2", "expected 2 comma-separated fields as in the header, got 3"));
  EXPECT_TRUE(rejected(kHeader + "0\n", " line 2", "got 1"));
  EXPECT_TRUE(rejected(kHeader + "0,\n", " line 2", "column `luminance_cd_m2` must be a number (got ``)"));
}

TEST(PhotometerReadings, RejectsAnUnknownLayer) {
  EXPECT_TRUE(rejected("code,luminance_cd_m2,layer\n0,1,middle\n", " line 2", "column `layer` must be far or near"));
}

TEST(PhotometerReadings, RejectsFewerThanThreeDistinctCodes) {
  EXPECT_TRUE(rejected(kHeader + "0,1\n255,700\n255,701\n", "", "needs readings at 3 or more distinct codes of the far layer (got 2)"));
  // Only the chosen layer's rows count.
  auto near = parse("code,luminance_cd_m2,layer\n0,1,far\n128,50,far\n255,700,far\n0,1,near\n", DisplayLayer::kNear);
  ASSERT_FALSE(near.ok());
  EXPECT_NE(near.error().message.find("of the near layer (got 1)"), std::string::npos) << near.error().message;
}

TEST(PhotometerReadings, MissingFileNamesTheFile) {
  const std::string dir = test::temp_dir("photometer-missing");
  auto r = read_photometer_csv(dir + "/nope.csv", 255, DisplayLayer::kFar);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find(dir + "/nope.csv: cannot open"), std::string::npos) << r.error().message;
}

TEST(PhotometerReadings, ReadsAFile) {
  const std::string dir = test::temp_dir("photometer-file");
  const std::string file = test::write_text(dir + "/far.csv", kHeader + "0,1\n100,20\n255,700\n");
  auto r = read_photometer_csv(file, 255, DisplayLayer::kFar);
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_EQ(r->size(), 3u);
  auto bad = read_photometer_csv(test::write_text(dir + "/bad.csv", kHeader + "0,1\n300,20\n"), 255, DisplayLayer::kFar);
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message.find(dir + "/bad.csv line 3: column `code`"), std::string::npos) << bad.error().message;
}

}  // namespace
}  // namespace catra
