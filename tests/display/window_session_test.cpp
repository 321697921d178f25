// A simulated session watched in real windows (`--display window`, under Xvfb
// in CI): the frames go up on the screens and the maps are those of the
// direct session, since the window display reports what its frames show.
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/test_support.h"

namespace catra {
namespace {

nlohmann::json maps_without_timing(const std::string& dir) {
  nlohmann::json j = nlohmann::json::parse(test::read_text(dir + "/maps.json"));
  j.erase("planner_ms");
  return j;
}

TEST(WindowSession, SimulatedSessionInWindowsGivesTheDirectMaps) {
  const std::string dir = test::temp_dir("window-session");
  const std::string common = " --quiet --prototype dual_lcd --strategy paper --max-responses 40 --eye " +
                             test::eye_path("e2-nuclear");
  auto direct = test::run_catra("screen" + common + " --out " + dir + "/direct");
  ASSERT_EQ(direct.exit_code, 0) << direct.err;
  auto window = test::run_catra("screen" + common + " --display window --windowed --slice-ms 10 --out " + dir + "/window");
  ASSERT_EQ(window.exit_code, 0) << window.err;
  EXPECT_EQ(maps_without_timing(dir + "/direct").dump(), maps_without_timing(dir + "/window").dump());
}

TEST(WindowSession, MissingMonitorIsBadInput) {
  const std::string dir = test::temp_dir("window-missing-monitor");
  auto r = test::run_catra("screen --quiet --prototype phone --display window --far-monitor 7 --out " + dir + "/s");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("--display window"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace catra
