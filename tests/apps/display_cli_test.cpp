// `catra display` through the binary: the frames it writes (drawn through the
// OpenGL offscreen presenter and read back) are the reference images, code for
// code; it shows them in windows (under Xvfb in CI); bad input exits 2.
#include <filesystem>
#include <string>

#include <gtest/gtest.h>

#include "display/layout/frame_images.h"
#include "tests/test_support.h"

namespace catra {
namespace {

TEST(DisplayCli, WritesTheReferenceFramesThroughOpenGl) {
  const std::string dir = test::temp_dir("display-cli");
  for (const char* p : {"phone", "dlp_mask", "dual_lcd"}) {
    auto r = test::run_catra(std::string("display --prototype ") + p + " --stimulus all --out " + dir);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.out.find(std::string(p) + " scan"), std::string::npos) << r.out;  // the report, per kind
    EXPECT_TRUE(std::filesystem::exists(dir + "/" + p + "-all-sheet.png"));
  }
  int compared = 0;
  for (const auto& entry : std::filesystem::directory_iterator(std::string(CATRA_TEST_DATA) + "/frames")) {
    if (entry.path().extension() != ".png") continue;
    const std::string name = entry.path().filename().string();
    auto want = read_layer_png(entry.path().string());
    auto got = read_layer_png(dir + "/" + name);
    ASSERT_TRUE(want.ok()) << want.error().message;
    ASSERT_TRUE(got.ok()) << got.error().message;
    EXPECT_EQ(got.value(), want.value()) << name;
    ++compared;
  }
  EXPECT_EQ(compared, 28);  // 3 + 3 + 5 kinds; 1 or 3 slices; 1 or 2 layers
}

TEST(DisplayCli, ReportsWhatTheLayersResolve) {
  const std::string dir = test::temp_dir("display-cli-report");
  auto r = test::run_catra("display --prototype dual_lcd --stimulus brightness --reference-luminance 0.7 --out " + dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("shown 0.7017 (code 217 of 255"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("no finer than"), std::string::npos) << r.out;
  auto psf = test::run_catra("display --prototype dual_lcd --stimulus psf --beta 0.5 --sigma-deg 2 --out " + dir);
  ASSERT_EQ(psf.exit_code, 0) << psf.err;
  EXPECT_NE(psf.out.find("one pixel = 0.321 deg"), std::string::npos) << psf.out;
}

TEST(DisplayCli, ShowsTheFramesInWindows) {
  auto r = test::run_catra("display --quiet --prototype dual_lcd --stimulus all --window --windowed --seconds 0.05");
  EXPECT_EQ(r.exit_code, 0) << r.err;
}

TEST(DisplayCli, BadInputExits2WithTheReason) {
  const std::string dir = test::temp_dir("display-cli-bad");
  struct Case {
    std::string args, message;
  };
  for (const Case& c : std::vector<Case>{
           {"--prototype phone --stimulus contrast --out " + dir, "cannot draw the Landolt C"},
           {"--prototype phone --stimulus halo --out " + dir, "--stimulus: must be"},
           {"--prototype phone --stimulus scan", "nothing to do"},
           {"--prototype phone --stimulus scan --cell 3 --out " + dir, "--cell: must be I,J"},
           {"--prototype phone --stimulus scan --cell 500,0 --out " + dir, "off the far layer"},
           {"--prototype phone --stimulus brightness --luminance 1.5 --out " + dir, "--luminance: must be in [0, 1]"},
       }) {
    auto r = test::run_catra("display " + c.args);
    EXPECT_EQ(r.exit_code, 2) << c.args;
    EXPECT_NE(r.err.find(c.message), std::string::npos) << c.args << ": " << r.err;
  }
}

}  // namespace
}  // namespace catra
