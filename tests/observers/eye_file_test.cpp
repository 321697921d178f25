// Eye files (eye-model.md section 2 and the observer keys of section 6): every
// rule a file can break is rejected with a message naming the file, the key
// and the rule; the example eyes load; defaults are the spec's; an image
// region reads its grey values relative to the eye file.
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include <OpenImageIO/imageio.h>

#include <gtest/gtest.h>

#include "observers/eye.h"
#include "tests/test_support.h"

namespace catra {
namespace {

namespace fs = std::filesystem;

// The label every in-memory eye carries in its messages.
constexpr const char* kLabel = "eyes/under-test.toml";

constexpr const char* kOptics = "[optics]\npupil_radius_mm = 2.0\n";

// A whole eye whose only region has the given body.
std::string with_region(const std::string& body) { return std::string(kOptics) + "[[opacity]]\n" + body; }

// A whole eye with the given [observer] body.
std::string with_observer(const std::string& body) { return std::string(kOptics) + "[observer]\n" + body; }

Result<Eye> parse(const std::string& text) { return parse_eye_toml(text, kLabel, "."); }

// The load fails and its message names the file, the key (its full path,
// as ConfigTable writes it: key `P`) and a phrase of the rule.
::testing::AssertionResult rejected(const Result<Eye>& r, const std::string& label, const std::string& key,
                                    const std::string& rule) {
  if (r.ok()) return ::testing::AssertionFailure() << "the eye loaded; expected a rejection of `" << key << "`";
  const std::string& m = r.error().message;
  if (m.find(label) == std::string::npos) {
    return ::testing::AssertionFailure() << "message does not name the file `" << label << "`: " << m;
  }
  if (!key.empty() && m.find("`" + key + "`") == std::string::npos) {
    return ::testing::AssertionFailure() << "message does not name the key `" << key << "`: " << m;
  }
  if (m.find(rule) == std::string::npos) {
    return ::testing::AssertionFailure() << "message does not state the rule \"" << rule << "\": " << m;
  }
  return ::testing::AssertionSuccess();
}

::testing::AssertionResult rejects(const std::string& text, const std::string& key, const std::string& rule) {
  return rejected(parse(text), kLabel, key, rule);
}

// ---------------------------------------------------------------- the file

TEST(EyeFile, RejectsInvalidToml) {
  auto r = parse("[optics\npupil_radius_mm = 2.0\n");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find(kLabel), std::string::npos) << r.error().message;
  EXPECT_NE(r.error().message.find("not valid TOML"), std::string::npos) << r.error().message;
}

TEST(EyeFile, RejectsInvalidTomlInAFileNamingIt) {
  const std::string dir = test::temp_dir("eyefile-invalid-toml");
  const std::string file = test::write_text(dir + "/broken.toml", "name = \"x\"\n[optics]\npupil_radius_mm = = 2\n");
  auto r = load_eye_file(file);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find(file), std::string::npos) << r.error().message;
  EXPECT_NE(r.error().message.find("not valid TOML"), std::string::npos) << r.error().message;
  fs::remove_all(dir);
}

TEST(EyeFile, RejectsMissingFile) {
  const std::string dir = test::temp_dir("eyefile-missing");
  const std::string file = dir + "/no-such-eye.toml";
  auto r = load_eye_file(file);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find(file), std::string::npos) << r.error().message;
  EXPECT_NE(r.error().message.find("cannot be read"), std::string::npos) << r.error().message;
  fs::remove_all(dir);
}

TEST(EyeFile, FileErrorsNameTheFilePath) {
  const std::string dir = test::temp_dir("eyefile-label");
  const std::string file = test::write_text(dir + "/labelled.toml", "[optics]\npupil_radius_mm = 9.0\n");
  EXPECT_TRUE(rejected(load_eye_file(file), file, "optics.pupil_radius_mm", "must be in [0.5, 4.5]"));
  fs::remove_all(dir);
}

// ---------------------------------------------------------------- [optics]

TEST(EyeFile, RejectsMissingOptics) {
  EXPECT_TRUE(rejects("name = \"x\"\n", "optics", "is required"));
}

TEST(EyeFile, RejectsOpticsThatIsNotATable) {
  EXPECT_TRUE(rejects("optics = 2.0\n", "optics", "must be a table"));
}

TEST(EyeFile, RejectsMissingPupilRadius) {
  EXPECT_TRUE(rejects("[optics]\naxial_length_mm = 24.0\n", "optics.pupil_radius_mm", "is required"));
}

TEST(EyeFile, RejectsPupilRadiusBelowRange) {
  EXPECT_TRUE(rejects("[optics]\npupil_radius_mm = 0.49\n", "optics.pupil_radius_mm", "must be in [0.5, 4.5]"));
}

TEST(EyeFile, RejectsPupilRadiusAboveRange) {
  EXPECT_TRUE(rejects("[optics]\npupil_radius_mm = 4.51\n", "optics.pupil_radius_mm", "must be in [0.5, 4.5]"));
}

TEST(EyeFile, AcceptsPupilRadiusAtTheEndsOfItsRange) {
  for (const char* v : {"0.5", "4.5"}) {
    auto r = parse(std::string("[optics]\npupil_radius_mm = ") + v + "\n");
    ASSERT_TRUE(r.ok()) << v << ": " << r.error().message;
    EXPECT_DOUBLE_EQ(r->pupil_radius_mm, std::stod(v));
  }
}

TEST(EyeFile, RejectsNonPositiveCorneaToLens) {
  for (const char* v : {"0.0", "-0.5"}) {
    SCOPED_TRACE(v);
    EXPECT_TRUE(rejects(std::string(kOptics) + "cornea_to_lens_mm = " + v + "\n", "optics.cornea_to_lens_mm",
                        "must be > 0"));
  }
}

TEST(EyeFile, RejectsNonPositiveAxialLength) {
  for (const char* v : {"0", "-24.0"}) {
    SCOPED_TRACE(v);
    EXPECT_TRUE(rejects(std::string(kOptics) + "axial_length_mm = " + v + "\n", "optics.axial_length_mm",
                        "must be > 0"));
  }
}

TEST(EyeFile, RejectsCorneaToLensNotShorterThanAxialLength) {
  EXPECT_TRUE(rejects(std::string(kOptics) + "cornea_to_lens_mm = 24.0\naxial_length_mm = 24.0\n",
                      "optics.cornea_to_lens_mm", "must be < axial_length_mm"));
  EXPECT_TRUE(rejects(std::string(kOptics) + "cornea_to_lens_mm = 30.0\n", "optics.cornea_to_lens_mm",
                      "must be < axial_length_mm"));
}

TEST(EyeFile, RejectsNonFiniteOpticsNumber) {
  EXPECT_TRUE(rejects("[optics]\npupil_radius_mm = nan\n", "optics.pupil_radius_mm", "finite"));
  EXPECT_TRUE(rejects(std::string(kOptics) + "axial_length_mm = inf\n", "optics.axial_length_mm", "finite"));
}

TEST(EyeFile, RejectsUnknownTopLevelKey) {
  EXPECT_TRUE(rejects(std::string("nmae = \"typo\"\n") + kOptics, "nmae", "unknown key"));
}

TEST(EyeFile, RejectsUnknownTopLevelTable) {
  EXPECT_TRUE(rejects(std::string(kOptics) + "[observers]\nlapse_rate = 0.1\n", "observers", "unknown key"));
}

TEST(EyeFile, RejectsUnknownOpticsKey) {
  EXPECT_TRUE(rejects(std::string(kOptics) + "pupil_diameter_mm = 4.0\n", "optics.pupil_diameter_mm", "unknown key"));
}

// ---------------------------------------------------------------- [[opacity]]: keys and shapes

TEST(EyeFile, RejectsOpacityThatIsNotAnArrayOfTables) {
  EXPECT_TRUE(rejects(std::string(kOptics) + "[opacity]\nshape = \"uniform\"\ntransmission = 0.5\n", "opacity",
                      "must be an array of tables"));
}

TEST(EyeFile, RejectsUnknownShape) {
  EXPECT_TRUE(rejects(with_region("shape = \"circle\"\ncenter_mm = [0, 0]\ntransmission = 0.5\n"), "opacity[0].shape",
                      "unknown shape"));
}

TEST(EyeFile, RejectsMissingShape) {
  EXPECT_TRUE(rejects(with_region("center_mm = [0, 0]\nradii_mm = [0.5, 0.5]\ntransmission = 0.5\n"),
                      "opacity[0].shape", "is required"));
}

TEST(EyeFile, RejectsShapeThatIsNotAString) {
  EXPECT_TRUE(rejects(with_region("shape = 1\ntransmission = 0.5\n"), "opacity[0].shape", "must be a string"));
}

TEST(EyeFile, RejectsUnknownOpacityKey) {
  EXPECT_TRUE(rejects(with_region("shape = \"uniform\"\ntransmision = 0.5\ntransmission = 0.5\n"),
                      "opacity[0].transmision", "unknown key"));
}

TEST(EyeFile, RejectsKeyOfAnotherShape) {
  // radii_mm belongs to the ellipse, not to a ring.
  EXPECT_TRUE(rejects(with_region("shape = \"ring\"\ncenter_mm = [0, 0]\ninner_radius_mm = 0.5\n"
                                  "outer_radius_mm = 1.0\nradii_mm = [1.0, 1.0]\ntransmission = 0.5\n"),
                      "opacity[0].radii_mm", "unknown key"));
  // width_mm belongs to the polyline, not to a polygon.
  EXPECT_TRUE(rejects(with_region("shape = \"polygon\"\npoints_mm = [[0, 0], [1, 0], [0, 1]]\nwidth_mm = 0.2\n"
                                  "transmission = 0.5\n"),
                      "opacity[0].width_mm", "unknown key"));
  // center_mm means nothing to a uniform region.
  EXPECT_TRUE(rejects(with_region("shape = \"uniform\"\ncenter_mm = [0, 0]\ntransmission = 0.5\n"),
                      "opacity[0].center_mm", "unknown key"));
}

TEST(EyeFile, NamesTheRegionByItsIndex) {
  const std::string text = std::string(kOptics) +
                           "[[opacity]]\nshape = \"uniform\"\ntransmission = 0.9\n"
                           "[[opacity]]\nshape = \"ellipse\"\ncenter_mm = [0, 0]\nradii_mm = [0.5, 0.5]\n"
                           "transmission = 1.5\n";
  EXPECT_TRUE(rejects(text, "opacity[1].transmission", "must be in [0, 1]"));
}

// ---------------------------------------------------------------- each shape's required keys

TEST(EyeFile, RejectsEllipseWithoutCenter) {
  EXPECT_TRUE(rejects(with_region("shape = \"ellipse\"\nradii_mm = [0.5, 0.4]\ntransmission = 0.5\n"),
                      "opacity[0].center_mm", "is required"));
}

TEST(EyeFile, RejectsEllipseWithoutRadii) {
  EXPECT_TRUE(rejects(with_region("shape = \"ellipse\"\ncenter_mm = [0, 0]\ntransmission = 0.5\n"),
                      "opacity[0].radii_mm", "is required"));
}

TEST(EyeFile, RejectsNonPositiveEllipseRadii) {
  for (const char* radii : {"[0.5, 0.0]", "[-0.1, 0.4]", "[0, 0]"}) {
    SCOPED_TRACE(radii);
    EXPECT_TRUE(rejects(with_region(std::string("shape = \"ellipse\"\ncenter_mm = [0, 0]\nradii_mm = ") + radii +
                                    "\ntransmission = 0.5\n"),
                        "opacity[0].radii_mm", "must be > 0"));
  }
}

TEST(EyeFile, RejectsRingWithoutCenter) {
  EXPECT_TRUE(rejects(with_region("shape = \"ring\"\ninner_radius_mm = 0.5\nouter_radius_mm = 1.0\n"
                                  "transmission = 0.5\n"),
                      "opacity[0].center_mm", "is required"));
}

TEST(EyeFile, RejectsRingWithoutInnerRadius) {
  EXPECT_TRUE(rejects(with_region("shape = \"ring\"\ncenter_mm = [0, 0]\nouter_radius_mm = 1.0\ntransmission = 0.5\n"),
                      "opacity[0].inner_radius_mm", "is required"));
}

TEST(EyeFile, RejectsRingWithoutOuterRadius) {
  EXPECT_TRUE(rejects(with_region("shape = \"ring\"\ncenter_mm = [0, 0]\ninner_radius_mm = 0.5\ntransmission = 0.5\n"),
                      "opacity[0].outer_radius_mm", "is required"));
}

TEST(EyeFile, RejectsNegativeRingInnerRadius) {
  EXPECT_TRUE(rejects(with_region("shape = \"ring\"\ncenter_mm = [0, 0]\ninner_radius_mm = -0.1\n"
                                  "outer_radius_mm = 1.0\ntransmission = 0.5\n"),
                      "opacity[0].inner_radius_mm", "must be >= 0"));
}

TEST(EyeFile, RejectsRingOuterNotBeyondInner) {
  for (const char* outer : {"0.5", "0.3"}) {
    SCOPED_TRACE(outer);
    EXPECT_TRUE(rejects(with_region(std::string("shape = \"ring\"\ncenter_mm = [0, 0]\ninner_radius_mm = 0.5\n"
                                                "outer_radius_mm = ") +
                                    outer + "\ntransmission = 0.5\n"),
                        "opacity[0].outer_radius_mm", "must be > inner_radius_mm"));
  }
}

TEST(EyeFile, RejectsPolylineWithoutPoints) {
  EXPECT_TRUE(rejects(with_region("shape = \"polyline\"\nwidth_mm = 0.3\ntransmission = 0.5\n"),
                      "opacity[0].points_mm", "is required"));
}

TEST(EyeFile, RejectsPolylineWithoutWidth) {
  EXPECT_TRUE(rejects(with_region("shape = \"polyline\"\npoints_mm = [[0, 0], [1, 1]]\ntransmission = 0.5\n"),
                      "opacity[0].width_mm", "is required"));
}

TEST(EyeFile, RejectsNonPositivePolylineWidth) {
  EXPECT_TRUE(rejects(with_region("shape = \"polyline\"\npoints_mm = [[0, 0], [1, 1]]\nwidth_mm = 0\n"
                                  "transmission = 0.5\n"),
                      "opacity[0].width_mm", "must be > 0"));
}

TEST(EyeFile, RejectsPolylineWithFewerThanTwoPoints) {
  for (const char* pts : {"[[0, 0]]", "[]"}) {
    SCOPED_TRACE(pts);
    EXPECT_TRUE(rejects(with_region(std::string("shape = \"polyline\"\npoints_mm = ") + pts +
                                    "\nwidth_mm = 0.3\ntransmission = 0.5\n"),
                        "opacity[0].points_mm", "at least 2 points"));
  }
}

TEST(EyeFile, RejectsPolygonWithoutPoints) {
  EXPECT_TRUE(rejects(with_region("shape = \"polygon\"\ntransmission = 0.5\n"), "opacity[0].points_mm", "is required"));
}

TEST(EyeFile, RejectsPolygonWithFewerThanThreePoints) {
  EXPECT_TRUE(rejects(with_region("shape = \"polygon\"\npoints_mm = [[0, 0], [1, 0]]\ntransmission = 0.5\n"),
                      "opacity[0].points_mm", "at least 3 points"));
}

TEST(EyeFile, RejectsMalformedPoints) {
  for (const char* pts : {"[[0, 0], [1]]", "[[0, 0], [1, 0, 2], [0, 1]]", "[[0, 0], [1, \"a\"], [0, 1]]",
                          "[0, 1, 2]", "\"0,0 1,0 0,1\""}) {
    SCOPED_TRACE(pts);
    EXPECT_TRUE(rejects(with_region(std::string("shape = \"polygon\"\npoints_mm = ") + pts + "\ntransmission = 0.5\n"),
                        "opacity[0].points_mm", "must be an array of [x, y] pairs"));
  }
}

TEST(EyeFile, RejectsImageWithoutFile) {
  EXPECT_TRUE(rejects(with_region("shape = \"image\"\nextent_mm = 4.0\ntransmission = 0.5\n"), "opacity[0].file",
                      "is required"));
}

TEST(EyeFile, RejectsImageWithoutExtent) {
  EXPECT_TRUE(rejects(with_region("shape = \"image\"\nfile = \"spot.png\"\ntransmission = 0.5\n"),
                      "opacity[0].extent_mm", "is required"));
}

TEST(EyeFile, RejectsNonPositiveImageExtent) {
  EXPECT_TRUE(rejects(with_region("shape = \"image\"\nfile = \"spot.png\"\nextent_mm = 0\ntransmission = 0.5\n"),
                      "opacity[0].extent_mm", "must be > 0"));
}

TEST(EyeFile, RejectsImageFileThatDoesNotExist) {
  const std::string dir = test::temp_dir("eyefile-image-missing");
  const std::string file = test::write_text(
      dir + "/eye.toml", with_region("shape = \"image\"\nfile = \"no-such.png\"\nextent_mm = 4.0\ntransmission = 0.5\n"));
  auto r = load_eye_file(file);
  EXPECT_TRUE(rejected(r, file, "opacity[0].file", "does not exist"));
  if (!r.ok()) {
    EXPECT_NE(r.error().message.find("no-such.png"), std::string::npos) << r.error().message;
  }
  fs::remove_all(dir);
}

TEST(EyeFile, RejectsImageFileThatIsNotAnImage) {
  const std::string dir = test::temp_dir("eyefile-image-bad");
  test::write_text(dir + "/spot.png", "this is not a PNG, only text\n");
  const std::string file = test::write_text(
      dir + "/eye.toml", with_region("shape = \"image\"\nfile = \"spot.png\"\nextent_mm = 4.0\ntransmission = 0.5\n"));
  auto r = load_eye_file(file);
  EXPECT_TRUE(rejected(r, file, "opacity[0].file", "cannot be read"));
  if (!r.ok()) {
    EXPECT_NE(r.error().message.find("spot.png"), std::string::npos) << r.error().message;
  }
  fs::remove_all(dir);
}

// ---------------------------------------------------------------- [[opacity]]: values

TEST(EyeFile, RejectsNegativeEdge) {
  EXPECT_TRUE(rejects(with_region("shape = \"ellipse\"\ncenter_mm = [0, 0]\nradii_mm = [0.5, 0.5]\nedge_mm = -0.01\n"
                                  "transmission = 0.5\n"),
                      "opacity[0].edge_mm", "must be >= 0"));
}

TEST(EyeFile, RejectsMissingTransmission) {
  EXPECT_TRUE(rejects(with_region("shape = \"uniform\"\nscatter = 0.2\nscatter_sigma_deg = 1.0\n"),
                      "opacity[0].transmission", "is required"));
}

TEST(EyeFile, RejectsTransmissionOutOfRange) {
  for (const char* v : {"-0.01", "1.01"}) {
    SCOPED_TRACE(v);
    EXPECT_TRUE(rejects(with_region(std::string("shape = \"uniform\"\ntransmission = ") + v + "\n"),
                        "opacity[0].transmission", "must be in [0, 1]"));
  }
}

TEST(EyeFile, RejectsScatterOutOfRange) {
  for (const char* v : {"-0.1", "1.5"}) {
    SCOPED_TRACE(v);
    EXPECT_TRUE(rejects(with_region(std::string("shape = \"uniform\"\ntransmission = 0.0\nscatter = ") + v +
                                    "\nscatter_sigma_deg = 1.0\n"),
                        "opacity[0].scatter", "must be in [0, 1]"));
  }
}

TEST(EyeFile, RejectsTransmissionPlusScatterAboveOne) {
  EXPECT_TRUE(rejects(with_region("shape = \"uniform\"\ntransmission = 0.6\nscatter = 0.5\nscatter_sigma_deg = 1.0\n"),
                      "opacity[0].scatter", "transmission + scatter must be <= 1"));
}

TEST(EyeFile, AcceptsTransmissionPlusScatterOfExactlyOne) {
  auto r = parse(with_region("shape = \"uniform\"\ntransmission = 0.6\nscatter = 0.4\nscatter_sigma_deg = 1.0\n"));
  ASSERT_TRUE(r.ok()) << r.error().message;
}

TEST(EyeFile, RejectsScatterWithoutSigma) {
  EXPECT_TRUE(rejects(with_region("shape = \"uniform\"\ntransmission = 0.5\nscatter = 0.3\n"),
                      "opacity[0].scatter_sigma_deg", "is required"));
}

TEST(EyeFile, RejectsNonPositiveSigma) {
  EXPECT_TRUE(rejects(with_region("shape = \"uniform\"\ntransmission = 0.5\nscatter = 0.3\nscatter_sigma_deg = 0\n"),
                      "opacity[0].scatter_sigma_deg", "must be > 0"));
  EXPECT_TRUE(rejects(with_region("shape = \"uniform\"\ntransmission = 0.5\nscatter = 0.3\nscatter_sigma_deg = -1\n"),
                      "opacity[0].scatter_sigma_deg", "must be > 0"));
  // Without scatter a sigma means nothing, but a negative one is still out of range.
  EXPECT_TRUE(rejects(with_region("shape = \"uniform\"\ntransmission = 0.5\nscatter_sigma_deg = -1\n"),
                      "opacity[0].scatter_sigma_deg", "must be >= 0"));
}

TEST(EyeFile, RejectsWrongTypes) {
  EXPECT_TRUE(rejects("[optics]\npupil_radius_mm = \"2.0\"\n", "optics.pupil_radius_mm", "must be a number"));
  EXPECT_TRUE(rejects(with_region("shape = \"uniform\"\ntransmission = \"0.5\"\n"), "opacity[0].transmission",
                      "must be a number"));
  EXPECT_TRUE(rejects(with_region("shape = \"uniform\"\ntransmission = true\n"), "opacity[0].transmission",
                      "must be a number"));
  EXPECT_TRUE(rejects(with_region("shape = \"ellipse\"\ncenter_mm = \"0, 0\"\nradii_mm = [0.5, 0.5]\n"
                                  "transmission = 0.5\n"),
                      "opacity[0].center_mm", "must be an array of two numbers"));
  EXPECT_TRUE(rejects(with_region("shape = \"ellipse\"\ncenter_mm = [0, 0]\nradii_mm = [0.5, 0.5, 0.5]\n"
                                  "transmission = 0.5\n"),
                      "opacity[0].radii_mm", "must be an array of two numbers"));
  EXPECT_TRUE(rejects(with_region("shape = \"ellipse\"\ncenter_mm = [0, 0]\nradii_mm = [0.5, 0.5]\n"
                                  "angle_deg = \"20\"\ntransmission = 0.5\n"),
                      "opacity[0].angle_deg", "must be a number"));
  EXPECT_TRUE(rejects(with_region("shape = \"image\"\nfile = 3\nextent_mm = 4.0\ntransmission = 0.5\n"),
                      "opacity[0].file", "must be a string"));
  EXPECT_TRUE(rejects(with_observer("lapse_rate = \"low\"\n"), "observer.lapse_rate", "must be a number"));
  EXPECT_TRUE(rejects(std::string("name = 7\n") + kOptics, "name", "must be a string"));
  EXPECT_TRUE(rejects(std::string("observer = 0.02\n") + kOptics, "observer", "must be a table"));
}

TEST(EyeFile, RejectsNonFiniteRegionNumbers) {
  EXPECT_TRUE(rejects(with_region("shape = \"uniform\"\ntransmission = nan\n"), "opacity[0].transmission", "finite"));
  EXPECT_TRUE(rejects(with_region("shape = \"ellipse\"\ncenter_mm = [0, 0]\nradii_mm = [0.5, 0.5]\n"
                                  "angle_deg = inf\ntransmission = 0.5\n"),
                      "opacity[0].angle_deg", "finite"));
}

// A coordinate that is not a finite number is a value out of range too
// (eye-model.md 2: "a value out of range ... is rejected"; "nothing is guessed").
TEST(EyeFile, RejectsNonFiniteCoordinates) {
  EXPECT_TRUE(rejects(with_region("shape = \"ellipse\"\ncenter_mm = [nan, 0]\nradii_mm = [0.5, 0.5]\n"
                                  "transmission = 0.5\n"),
                      "opacity[0].center_mm", "finite"));
  EXPECT_TRUE(rejects(with_region("shape = \"ellipse\"\ncenter_mm = [0, 0]\nradii_mm = [inf, 0.5]\n"
                                  "transmission = 0.5\n"),
                      "opacity[0].radii_mm", "finite"));
  EXPECT_TRUE(rejects(with_region("shape = \"polygon\"\npoints_mm = [[0, 0], [1, nan], [0, 1]]\ntransmission = 0.5\n"),
                      "opacity[0].points_mm", "finite"));
}

// ---------------------------------------------------------------- [observer]

TEST(EyeFile, RejectsUnknownObserverKey) {
  EXPECT_TRUE(rejects(with_observer("lapse_rate = 0.02\nlapse = 0.02\n"), "observer.lapse", "unknown key"));
}

// Each observer key, just outside its range on each side that has one.
struct OutOfRange {
  const char* key;
  const char* value;
  const char* rule;
};

void expect_observer_rejected(const std::vector<OutOfRange>& cases) {
  for (const OutOfRange& c : cases) {
    SCOPED_TRACE(std::string(c.key) + " = " + c.value);
    EXPECT_TRUE(rejects(with_observer(std::string(c.key) + " = " + c.value + "\n"), std::string("observer.") + c.key,
                        c.rule));
  }
}

TEST(EyeFile, RejectsLapseRateOutOfRange) {
  expect_observer_rejected({{"lapse_rate", "-0.01", "must be in [0, 1]"}, {"lapse_rate", "1.01", "must be in [0, 1]"}});
}

TEST(EyeFile, RejectsNegativeFatigue) {
  expect_observer_rejected({{"fatigue_per_min", "-0.001", "must be >= 0"}});
}

TEST(EyeFile, RejectsNonPositivePupilJudgmentSd) {
  expect_observer_rejected({{"pupil_judgment_sd_mm", "0", "must be > 0"}, {"pupil_judgment_sd_mm", "-0.1", "must be > 0"}});
}

TEST(EyeFile, RejectsFadingThresholdOutsideOpenUnitInterval) {
  expect_observer_rejected({{"fading_threshold", "0", "must be in (0, 1)"},
                            {"fading_threshold", "1", "must be in (0, 1)"},
                            {"fading_threshold", "-0.3", "must be in (0, 1)"}});
}

TEST(EyeFile, RejectsNonPositiveFadingSd) {
  expect_observer_rejected({{"fading_sd", "0", "must be > 0"}});
}

TEST(EyeFile, RejectsNonPositiveWeberFraction) {
  expect_observer_rejected({{"weber_fraction", "0", "must be > 0"}, {"weber_fraction", "-0.08", "must be > 0"}});
}

TEST(EyeFile, RejectsContrastThresholdOutOfRange) {
  expect_observer_rejected({{"contrast_threshold", "0", "must be in (0, 1]"},
                            {"contrast_threshold", "1.01", "must be in (0, 1]"}});
}

TEST(EyeFile, RejectsNonPositiveContrastSlope) {
  expect_observer_rejected({{"contrast_slope", "0", "must be > 0"}});
}

TEST(EyeFile, RejectsNonPositivePsfStrengthSd) {
  expect_observer_rejected({{"psf_strength_sd", "0", "must be > 0"}});
}

TEST(EyeFile, RejectsNonPositivePsfWidthSd) {
  expect_observer_rejected({{"psf_width_sd", "0", "must be > 0"}});
}

TEST(EyeFile, RejectsNonPositiveFoveaRadius) {
  expect_observer_rejected({{"fovea_radius_deg", "0", "must be > 0"}});
}

TEST(EyeFile, RejectsNegativeStilesCrawfordRho) {
  expect_observer_rejected({{"stiles_crawford_rho", "-0.05", "must be >= 0"}});
}

TEST(EyeFile, RejectsNegativeDrift) {
  expect_observer_rejected({{"drift_mm_per_sqrt_min", "-0.1", "must be >= 0"}});
}

TEST(EyeFile, RejectsNonPositiveRealignThreshold) {
  expect_observer_rejected({{"realign_threshold_mm", "0", "must be > 0"}});
}

TEST(EyeFile, RejectsNonPositiveResponseTime) {
  expect_observer_rejected({{"response_time_s", "0", "must be > 0"}, {"response_time_s", "-1.2", "must be > 0"}});
}

TEST(EyeFile, RejectsNegativeResponseTimeCv) {
  expect_observer_rejected({{"response_time_cv", "-0.3", "must be >= 0"}});
}

TEST(EyeFile, RejectsNonFiniteObserverValue) {
  expect_observer_rejected({{"weber_fraction", "inf", "finite"}, {"lapse_rate", "nan", "finite"}});
}

TEST(EyeFile, AcceptsObserverValuesAtTheEndsOfClosedRanges) {
  auto r = parse(with_observer("lapse_rate = 0\nfatigue_per_min = 0\nstiles_crawford_rho = 0\n"
                               "drift_mm_per_sqrt_min = 0\nresponse_time_cv = 0\ncontrast_threshold = 1\n"));
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_EQ(r->observer.lapse_rate, 0.0);
  EXPECT_EQ(r->observer.contrast_threshold, 1.0);
  auto one = parse(with_observer("lapse_rate = 1\n"));
  ASSERT_TRUE(one.ok()) << one.error().message;
  EXPECT_EQ(one->observer.lapse_rate, 1.0);
}

// ---------------------------------------------------------------- files that load

TEST(EyeFile, EveryExampleEyeLoads) {
  const fs::path dir = fs::path(CATRA_TEST_DATA) / "eyes";
  int n = 0;
  for (const auto& entry : fs::directory_iterator(dir)) {
    if (entry.path().extension() != ".toml") continue;
    SCOPED_TRACE(entry.path().string());
    auto r = load_eye_file(entry.path().string());
    ASSERT_TRUE(r.ok()) << r.error().message;
    EXPECT_FALSE(r->name.empty());
    EXPECT_EQ(r->source_label, entry.path().string());
    EXPECT_FALSE(r->source_text.empty());
    ++n;
  }
  EXPECT_GE(n, 7);
}

TEST(EyeFile, ExampleEyesCarryTheirValues) {
  auto e2 = load_eye_file(test::eye_path("e2-nuclear"));
  ASSERT_TRUE(e2.ok()) << e2.error().message;
  EXPECT_EQ(e2->name, "e2-nuclear");
  EXPECT_DOUBLE_EQ(e2->pupil_radius_mm, 2.0);
  ASSERT_EQ(e2->regions.size(), 1u);
  const Region& r = e2->regions[0];
  EXPECT_EQ(r.shape, Shape::kEllipse);
  EXPECT_DOUBLE_EQ(r.center_mm.x, -0.2);
  EXPECT_DOUBLE_EQ(r.center_mm.y, 0.1);
  EXPECT_DOUBLE_EQ(r.radii_mm.x, 0.8);
  EXPECT_DOUBLE_EQ(r.radii_mm.y, 0.7);
  EXPECT_DOUBLE_EQ(r.edge_mm, 0.25);
  EXPECT_DOUBLE_EQ(r.transmission, 0.45);
  EXPECT_DOUBLE_EQ(r.scatter, 0.4);
  EXPECT_DOUBLE_EQ(r.scatter_sigma_deg, 1.5);

  auto e7 = load_eye_file(test::eye_path("e7-spots-tired"));
  ASSERT_TRUE(e7.ok()) << e7.error().message;
  EXPECT_EQ(e7->regions.size(), 2u);
  EXPECT_DOUBLE_EQ(e7->observer.lapse_rate, 0.04);
  EXPECT_DOUBLE_EQ(e7->observer.fatigue_per_min, 0.01);
  EXPECT_DOUBLE_EQ(e7->observer.drift_mm_per_sqrt_min, 0.1);
  EXPECT_DOUBLE_EQ(e7->observer.weber_fraction, 0.08);  // not set: the default
}

TEST(EyeFile, AppliesTheSpecDefaults) {
  auto r = parse(with_region("shape = \"ellipse\"\ncenter_mm = [0.1, 0.2]\nradii_mm = [0.5, 0.4]\n"
                             "transmission = 0.5\n"));
  ASSERT_TRUE(r.ok()) << r.error().message;
  const Eye& e = r.value();
  // [optics] (eye-model.md 2).
  EXPECT_DOUBLE_EQ(e.cornea_to_lens_mm, 0.5);
  EXPECT_DOUBLE_EQ(e.axial_length_mm, 24.0);
  // [[opacity]]: the soft edge, and no scatter.
  ASSERT_EQ(e.regions.size(), 1u);
  EXPECT_DOUBLE_EQ(e.regions[0].edge_mm, 0.05);
  EXPECT_DOUBLE_EQ(e.regions[0].angle_deg, 0.0);
  EXPECT_DOUBLE_EQ(e.regions[0].scatter, 0.0);
  // [observer], absent: the table of eye-model.md 6.
  const ObserverParams& o = e.observer;
  EXPECT_DOUBLE_EQ(o.lapse_rate, 0.02);
  EXPECT_DOUBLE_EQ(o.fatigue_per_min, 0.0);
  EXPECT_DOUBLE_EQ(o.pupil_judgment_sd_mm, 0.1);
  EXPECT_DOUBLE_EQ(o.fading_threshold, 0.3);
  EXPECT_DOUBLE_EQ(o.fading_sd, 0.08);
  EXPECT_DOUBLE_EQ(o.weber_fraction, 0.08);
  EXPECT_DOUBLE_EQ(o.contrast_threshold, 0.05);
  EXPECT_DOUBLE_EQ(o.contrast_slope, 3.5);
  EXPECT_DOUBLE_EQ(o.psf_strength_sd, 0.05);
  EXPECT_DOUBLE_EQ(o.psf_width_sd, 0.15);
  EXPECT_DOUBLE_EQ(o.fovea_radius_deg, 2.5);
  EXPECT_DOUBLE_EQ(o.stiles_crawford_rho, 0.05);
  EXPECT_DOUBLE_EQ(o.drift_mm_per_sqrt_min, 0.0);
  EXPECT_DOUBLE_EQ(o.realign_threshold_mm, 0.3);
  EXPECT_DOUBLE_EQ(o.response_time_s, 1.2);
  EXPECT_DOUBLE_EQ(o.response_time_cv, 0.3);
}

TEST(EyeFile, AnEmptyObserverTableKeepsTheDefaults) {
  auto r = parse(with_observer(""));
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_DOUBLE_EQ(r->observer.lapse_rate, 0.02);
  EXPECT_DOUBLE_EQ(r->observer.response_time_s, 1.2);
}

TEST(EyeFile, AHealthyEyeHasNoRegions) {
  auto r = parse(kOptics);
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_TRUE(r->regions.empty());
}

TEST(EyeFile, ReadsEveryShape) {
  auto r = parse(std::string(kOptics) +
                 "[[opacity]]\nshape = \"ring\"\ncenter_mm = [0, 0]\ninner_radius_mm = 0.5\nouter_radius_mm = 1.0\n"
                 "transmission = 0.5\n"
                 "[[opacity]]\nshape = \"polyline\"\npoints_mm = [[0, 0], [1, 1]]\nwidth_mm = 0.2\n"
                 "transmission = 0.5\n"
                 "[[opacity]]\nshape = \"polygon\"\npoints_mm = [[0, 0], [1, 0], [0, 1]]\ntransmission = 0.5\n"
                 "[[opacity]]\nshape = \"uniform\"\ntransmission = 0.9\n");
  ASSERT_TRUE(r.ok()) << r.error().message;
  ASSERT_EQ(r->regions.size(), 4u);
  EXPECT_EQ(r->regions[0].shape, Shape::kRing);
  EXPECT_DOUBLE_EQ(r->regions[0].inner_radius_mm, 0.5);
  EXPECT_DOUBLE_EQ(r->regions[0].outer_radius_mm, 1.0);
  EXPECT_EQ(r->regions[1].shape, Shape::kPolyline);
  EXPECT_EQ(r->regions[1].points_mm.size(), 2u);
  EXPECT_DOUBLE_EQ(r->regions[1].width_mm, 0.2);
  EXPECT_EQ(r->regions[2].shape, Shape::kPolygon);
  EXPECT_EQ(r->regions[2].points_mm.size(), 3u);
  EXPECT_EQ(r->regions[3].shape, Shape::kUniform);
  EXPECT_DOUBLE_EQ(r->regions[3].strength({3.0, -3.0}), 1.0);
}

TEST(EyeFile, EdgeZeroIsAHardEdge) {
  auto r = parse(with_region("shape = \"ellipse\"\ncenter_mm = [0, 0]\nradii_mm = [1.0, 0.5]\nedge_mm = 0\n"
                             "transmission = 0.5\n"));
  ASSERT_TRUE(r.ok()) << r.error().message;
  const Region& g = r->regions[0];
  EXPECT_EQ(g.edge_mm, 0.0);
  EXPECT_EQ(g.strength({0.99, 0.0}), 1.0);
  EXPECT_EQ(g.strength({1.01, 0.0}), 0.0);
  EXPECT_EQ(g.strength({0.0, 0.49}), 1.0);
  EXPECT_EQ(g.strength({0.0, 0.51}), 0.0);
}

// ---------------------------------------------------------------- image regions

// Writes a 4 x 4 8-bit grey PNG; returns the codes, row-major from row 0.
std::vector<std::uint8_t> write_grey_png(const std::string& path) {
  std::vector<std::uint8_t> codes(16);
  for (int i = 0; i < 16; ++i) codes[static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(255 - 17 * i);
  fs::create_directories(fs::path(path).parent_path());
  auto out = OIIO::ImageOutput::create(path);
  EXPECT_TRUE(out) << OIIO::geterror();
  if (!out) return codes;
  const OIIO::ImageSpec spec(4, 4, 1, OIIO::TypeDesc::UINT8);
  EXPECT_TRUE(out->open(path, spec)) << out->geterror();
  EXPECT_TRUE(out->write_image(OIIO::TypeDesc::UINT8, codes.data())) << out->geterror();
  EXPECT_TRUE(out->close());
  return codes;
}

TEST(EyeFile, ImageRegionLoadsRelativeToTheEyeFile) {
  const std::string dir = test::temp_dir("eyefile-image");
  // The image lies beside the eye file, not beside the working directory.
  const auto codes = write_grey_png(dir + "/eyes/maps/spot.png");
  const std::string file = test::write_text(
      dir + "/eyes/spot-eye.toml",
      with_region("shape = \"image\"\nfile = \"maps/spot.png\"\nextent_mm = 2.0\ntransmission = 0.3\n"));
  ASSERT_FALSE(fs::exists(fs::current_path() / "maps/spot.png"));
  auto r = load_eye_file(file);
  ASSERT_TRUE(r.ok()) << r.error().message;
  ASSERT_EQ(r->regions.size(), 1u);
  const Region& g = r->regions[0];
  EXPECT_EQ(g.shape, Shape::kImage);
  EXPECT_EQ(g.image_file, "maps/spot.png");
  ASSERT_TRUE(g.image);
  EXPECT_EQ(g.image->width, 4);
  EXPECT_EQ(g.image->height, 4);
  EXPECT_DOUBLE_EQ(g.extent_mm, 2.0);

  // Pixel (col, row) covers a 0.5 mm square; its centre is at
  // x = -1 + 0.5 (col + 1/2), y = +1 - 0.5 (row + 1/2): row 0 at +y.
  for (int row = 0; row < 4; ++row) {
    for (int col = 0; col < 4; ++col) {
      const glm::dvec2 p{-1.0 + 0.5 * (col + 0.5), 1.0 - 0.5 * (row + 0.5)};
      SCOPED_TRACE("pixel " + std::to_string(col) + ", " + std::to_string(row));
      EXPECT_NEAR(g.strength(p), codes[static_cast<std::size_t>(row * 4 + col)] / 255.0, 1e-6);
    }
  }
  // Bilinear between two neighbouring centres of row 1.
  const double mid = 0.5 * (codes[4] + codes[5]) / 255.0;
  EXPECT_NEAR(g.strength({-0.5, 0.25}), mid, 1e-6);
  // 0 outside the square [-1, 1]^2.
  for (glm::dvec2 p : {glm::dvec2{1.01, 0.0}, glm::dvec2{-1.01, 0.0}, glm::dvec2{0.0, 1.01}, glm::dvec2{0.0, -1.2},
                       glm::dvec2{3.0, 3.0}}) {
    EXPECT_EQ(g.strength(p), 0.0) << p.x << ", " << p.y;
  }
  fs::remove_all(dir);
}

TEST(EyeFile, ImageRegionThroughParseUsesTheBaseDir) {
  const std::string dir = test::temp_dir("eyefile-image-base");
  const auto codes = write_grey_png(dir + "/spot.png");
  auto r = parse_eye_toml(with_region("shape = \"image\"\nfile = \"spot.png\"\nextent_mm = 4.0\ntransmission = 0.3\n"),
                          "in-memory eye", dir);
  ASSERT_TRUE(r.ok()) << r.error().message;
  // Top-left pixel centre: (-1.5, +1.5) for a 4 mm square.
  EXPECT_NEAR(r->regions[0].strength({-1.5, 1.5}), codes[0] / 255.0, 1e-6);
  EXPECT_NEAR(r->regions[0].strength({1.5, -1.5}), codes[15] / 255.0, 1e-6);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace catra
