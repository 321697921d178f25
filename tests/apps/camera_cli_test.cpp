// `catra screen --observer camera` through the binary: a session answered by
// the camera runs, logs its observer, replays to the same maps; the camera
// refuses a display other than the direct one.
#include <filesystem>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <sqlite3.h>

#include "tests/test_support.h"

namespace catra {
namespace {

namespace fs = std::filesystem;
using test::contains;
using test::run_catra;
const auto q = test::shell_quote;

TEST(CameraCli, ASessionAnsweredByTheCameraRunsAndReplaysToTheSameMaps) {
  const std::string dir = test::temp_dir("cli-camera");
  const std::string eye = " --eye " + q(test::eye_path("e2-nuclear"));
  auto whole = run_catra("screen --quiet --observer camera --prototype dual_lcd --strategy paper --seed 4" + eye +
                         " --out " + q(dir + "/whole"));
  ASSERT_EQ(whole.exit_code, 0) << whole.err;
  // The log names its observer; resuming the finished session replays every
  // answer through a fresh camera (each must come out as logged) and writes
  // the same maps.
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open((dir + "/whole/session.sqlite").c_str(), &db), SQLITE_OK);
  sqlite3_stmt* st = nullptr;
  ASSERT_EQ(sqlite3_prepare_v2(db, "SELECT observer FROM session", -1, &st, nullptr), SQLITE_OK);
  ASSERT_EQ(sqlite3_step(st), SQLITE_ROW);
  EXPECT_EQ(std::string(reinterpret_cast<const char*>(sqlite3_column_text(st, 0))), "camera");
  sqlite3_finalize(st);
  sqlite3_close(db);
  auto before = nlohmann::json::parse(test::read_text(dir + "/whole/maps.json"));
  auto resumed = run_catra("screen --quiet --resume " + q(dir + "/whole"));
  ASSERT_EQ(resumed.exit_code, 0) << resumed.err;
  auto after = nlohmann::json::parse(test::read_text(dir + "/whole/maps.json"));
  before.erase("planner_ms");
  after.erase("planner_ms");
  EXPECT_EQ(before, after);
  EXPECT_GT(before["responses"]["total"].get<int>(), 50);
}

TEST(CameraCli, TheCameraAnswersFromTheDirectDisplayOnly) {
  const std::string dir = test::temp_dir("cli-camera-display");
  auto r = run_catra("screen --quiet --observer camera --display offscreen --out " + q(dir + "/s"));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(contains(r.err, "--observer camera")) << r.err;
  EXPECT_FALSE(fs::exists(dir + "/s/session.sqlite"));
}

}  // namespace
}  // namespace catra
