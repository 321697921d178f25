// `catra render` through the binary: the example scenes render from an eye
// file, truth maps or a session's maps; the outputs and their metadata are
// written; every bad input exits 2 naming the option or file and writes
// nothing.
#include <filesystem>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/test_support.h"

namespace catra {
namespace {

namespace fs = std::filesystem;
using test::contains;
using test::run_catra;
const auto q = test::shell_quote;

std::string scene(const std::string& name) { return std::string(CATRA_TEST_DATA) + "/../../examples/scenes/" + name; }

TEST(RenderCli, HelpNamesTheOptions) {
  auto r = run_catra("render --help");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  for (const char* option : {"--maps", "--eye", "--prototype", "--image", "--depth", "--depth-m", "--accommodation",
                             "--fov-deg", "--out", "--no-glare", "--side-by-side", "--compare-to", "--exposure-stops"}) {
    EXPECT_TRUE(contains(r.out, option)) << option;
  }
}

TEST(RenderCli, NightSceneFromAnEyeWritesTheViewAndWhatWasModelled) {
  const std::string dir = test::temp_dir("cli-render-night");
  auto r = run_catra("render --eye " + q(test::eye_path("e2-nuclear")) + " --image " + q(scene("night-driving.exr")) +
                     " --fov-deg 60 --out " + q(dir) + " --side-by-side --exposure-stops 3");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* f : {"view.exr", "view.png", "side-by-side.png", "render.json"}) EXPECT_TRUE(fs::exists(dir + "/" + f)) << f;
  const auto meta = nlohmann::json::parse(test::read_text(dir + "/render.json"));
  EXPECT_EQ(meta["schema"], "catra.render/1");
  EXPECT_TRUE(meta["linear_input"].get<bool>());
  EXPECT_TRUE(contains(meta["depth"].get<std::string>(), "channel Z"));
  // The scene has depth: more than one layer; the eye scatters: light lost.
  EXPECT_GE(meta["render"]["layers"].size(), 2u);
  EXPECT_LT(meta["render"]["aperture"]["transmitted_share"].get<double>(), 1.0);
  EXPECT_TRUE(meta["render"]["glare"].get<bool>());
  EXPECT_TRUE(contains(r.out, "glare moves"));
}

TEST(RenderCli, ReadingChartAtOneDepthIsOneLayer) {
  const std::string dir = test::temp_dir("cli-render-chart");
  auto r = run_catra("render --eye " + q(test::eye_path("e3-cortical")) + " --prototype phone --image " +
                     q(scene("reading-chart.png")) + " --depth-m 0.4 --accommodation 1.5 --fov-deg 28 --no-glare --out " + q(dir));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto meta = nlohmann::json::parse(test::read_text(dir + "/render.json"));
  EXPECT_EQ(meta["render"]["layers"].size(), 1u);
  EXPECT_FALSE(meta["render"]["glare"].get<bool>());
  EXPECT_FALSE(meta["linear_input"].get<bool>());
  EXPECT_NEAR(meta["render"]["layers"][0]["defocus_d"].get<double>(), 1.0, 1e-9);
}

TEST(RenderCli, MapsWithoutPsfSayScatterIsUnknown) {
  // The phone measures no PSF; its session's maps hold attenuation alone.
  const std::string dir = test::temp_dir("cli-render-maps");
  auto s = run_catra("screen --eye " + q(test::eye_path("e2-nuclear")) + " --prototype phone --seed 5 --max-responses 40 --quiet --out " +
                     q(dir + "/session"));
  ASSERT_EQ(s.exit_code, 0) << s.err;
  auto r = run_catra("render --maps " + q(dir + "/session/maps.json") + " --image " + q(scene("reading-chart.png")) +
                     " --depth-m 0.4 --accommodation 2.5 --fov-deg 28 --out " + q(dir + "/view"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(contains(r.out, "scatter unknown")) << r.out;
  const auto meta = nlohmann::json::parse(test::read_text(dir + "/view/render.json"));
  EXPECT_FALSE(meta["render"]["aperture"]["scatter_known"].get<bool>());
  EXPECT_EQ(meta["warnings"].size(), 1u);
}

TEST(RenderCli, ComparingAViewWithItselfIsIdentical) {
  const std::string dir = test::temp_dir("cli-render-compare");
  const std::string args = "render --eye " + q(test::eye_path("e4-psc")) + " --image " + q(scene("reading-chart.png")) +
                           " --depth-m 0.4 --fov-deg 28 ";
  ASSERT_EQ(run_catra(args + "--out " + q(dir + "/a")).exit_code, 0);
  auto r = run_catra(args + "--out " + q(dir + "/b") + " --compare-to " + q(dir + "/a/view.exr"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto meta = nlohmann::json::parse(test::read_text(dir + "/b/render.json"));
  EXPECT_TRUE(meta["compared_to"]["psnr_db"].is_null());  // infinite: the same bits
  EXPECT_DOUBLE_EQ(meta["compared_to"]["ssim"].get<double>(), 1.0);
}

TEST(RenderCli, BadInputExitsTwoAndWritesNothing) {
  const std::string dir = test::temp_dir("cli-render-bad");
  const std::string eye = " --eye " + q(test::eye_path("e2-nuclear"));
  const std::string chart = " --image " + q(scene("reading-chart.png"));
  const std::string png_depth = " --depth " + q(scene("reading-chart.png"));
  struct Case {
    std::string args, says;
  };
  const Case cases[] = {
      {chart + " --out OUT", "give one of --maps FILE or --eye FILE"},
      {eye + " --maps x.json" + chart + " --out OUT", "give one of --maps FILE or --eye FILE"},
      {eye + " --image " + q(dir + "/none.png") + " --out OUT", "none.png"},
      {eye + chart + png_depth + " --out OUT", "a depth image must hold metres as floats"},
      {eye + chart + " --depth-m 0.4" + png_depth + " --out OUT", "not both"},
      {eye + chart + " --fov-deg 0 --out OUT", "--fov-deg"},
      {eye + chart + " --accommodation 40 --out OUT", "--accommodation"},
      {" --maps " + q(dir + "/missing.json") + chart + " --out OUT", "missing.json"},
      {" --eye " + q(dir + "/no-eye.toml") + chart + " --out OUT", "no-eye.toml"},
      {eye + " --prototype nosuch" + chart + " --out OUT", "nosuch"},
      {eye + chart + " --compare-to " + q(scene("night-driving.exr")) + " --out OUT", "the reference is 960 x 540"},
  };
  int k = 0;
  for (const Case& c : cases) {
    const std::string out = dir + "/out" + std::to_string(k++);
    std::string args = c.args;
    args.replace(args.find("OUT"), 3, q(out));
    auto r = run_catra("render" + args);
    EXPECT_EQ(r.exit_code, 2) << args << "\n" << r.err;
    EXPECT_TRUE(contains(r.err, c.says)) << args << "\n" << r.err;
    EXPECT_TRUE(contains(r.err, "catra render: ")) << r.err;
    EXPECT_FALSE(fs::exists(out)) << args;
  }
}

}  // namespace
}  // namespace catra
