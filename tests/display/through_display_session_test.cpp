// The check that the display draws what the planner asked for: a
// session with --observer simulated-through-display --display offscreen (the
// simulated person sees only the frames drawn by OpenGL and decoded back)
// gives exactly the maps and the log of the direct mode for the same seed, on
// every prototype. Offscreen rendering needs no X display (EGL surfaceless).
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "engine/session/session_log.h"
#include "engine/session/trial_json.h"
#include "tests/test_support.h"

namespace catra {
namespace {

using nlohmann::json;

// maps.json without the wall-clock planner timings, which no seed fixes.
json deterministic_maps(const std::string& dir) {
  json j = json::parse(test::read_text(dir + "/maps.json"));
  j.erase("planner_ms");
  return j;
}

// Each logged trial as it was presented and answered.
std::vector<std::string> logged_trials(const std::string& dir) {
  std::vector<std::string> out;
  auto log = SessionLog::open(dir + "/session.sqlite");
  EXPECT_TRUE(log.ok()) << (log.ok() ? "" : log.error().message);
  if (!log.ok()) return out;
  auto trials = log.value()->trials();
  EXPECT_TRUE(trials.ok()) << (trials.ok() ? "" : trials.error().message);
  if (!trials.ok()) return out;
  for (const LoggedTrial& lt : trials.value()) out.push_back(trial_to_json(lt.trial).dump());
  return out;
}

// Runs the same session (e2-nuclear, seed 1) directly and through the
// offscreen display, and compares the two; `maps` gets the direct maps.
void expect_same_session_through_the_display(const std::string& prototype, const std::string& extra_args,
                                             json* maps = nullptr) {
  const std::string dir = test::temp_dir("through-display-" + prototype);
  const std::string common = "screen --quiet --eye " + test::eye_path("e2-nuclear") + " --prototype " + prototype +
                             " " + extra_args;
  const auto direct = test::run_catra(common + " --out " + dir + "/direct");
  ASSERT_EQ(direct.exit_code, 0) << direct.err;
  const auto through = test::run_catra(common + " --observer simulated-through-display --display offscreen --out " +
                                       dir + "/through");
  // Exit 1 with a count of mismatching trials when a decoded frame differs.
  ASSERT_EQ(through.exit_code, 0) << through.err;

  const json direct_maps = deterministic_maps(dir + "/direct");
  if (maps) *maps = direct_maps;
  EXPECT_EQ(deterministic_maps(dir + "/through").dump(), direct_maps.dump());
  const std::vector<std::string> direct_trials = logged_trials(dir + "/direct");
  const std::vector<std::string> through_trials = logged_trials(dir + "/through");
  ASSERT_EQ(through_trials.size(), direct_trials.size());
  ASSERT_EQ(static_cast<int>(direct_trials.size()), direct_maps["responses"]["total"].get<int>());
  for (std::size_t i = 0; i < direct_trials.size(); ++i) {
    ASSERT_EQ(through_trials[i], direct_trials[i]) << "trial " << i;
  }
}

TEST(ThroughDisplaySession, PhoneGivesTheDirectMaps) {
  expect_same_session_through_the_display("phone", "--max-responses 120");
}

TEST(ThroughDisplaySession, DlpMaskGivesTheDirectMaps) {
  expect_same_session_through_the_display("dlp_mask", "--max-responses 120");
}

// A whole paper session on the dual LCD: every task, PSF model patterns and
// Landolt Cs on the near layer among them.
TEST(ThroughDisplaySession, DualLcdWholePaperSessionGivesTheDirectMaps) {
  json maps;
  expect_same_session_through_the_display("dual_lcd", "--strategy paper", &maps);
  if (HasFatalFailure()) return;
  EXPECT_EQ(maps["strategy"], "paper");
  EXPECT_GT(maps["responses"]["psf"].get<int>(), 0);
  EXPECT_GT(maps["responses"]["contrast"].get<int>(), 0);
}

// The refusal is exit 2 with a message that names the display it needs.
void expect_refused_without_offscreen(const std::string& display) {
  const std::string dir = test::temp_dir("through-display-refused-" + display);
  const auto r = test::run_catra("screen --quiet --eye " + test::eye_path("e2-nuclear") +
                                 " --max-responses 5 --observer simulated-through-display --display " + display +
                                 " --out " + dir + "/out");
  EXPECT_EQ(r.exit_code, 2) << "--display " << display << ": " << r.err;
  EXPECT_NE(r.err.find("--display offscreen"), std::string::npos) << r.err;
}

TEST(ThroughDisplaySession, RefusesTheWindowDisplay) { expect_refused_without_offscreen("window"); }

// An explicit `--display none` is refused for this observer (no --display at
// all means offscreen).
TEST(ThroughDisplaySession, RefusesTheDirectDisplay) { expect_refused_without_offscreen("none"); }

TEST(ThroughDisplaySession, APersonHasNoEyeFile) {
  const std::string dir = test::temp_dir("human-eye-refused");
  const auto r = test::run_catra("screen --quiet --observer human --eye " + test::eye_path("e2-nuclear") + " --out " +
                                 dir + "/out");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("--eye"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace catra
