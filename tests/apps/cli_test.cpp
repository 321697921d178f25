// The command line (session-output.md, "The command line"): the real `catra`
// binary, its exit codes (0 success, 2 bad input) and its messages.
#include <algorithm>
#include <filesystem>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include <gtest/gtest.h>

#include "tests/test_support.h"

namespace catra {
namespace {

namespace fs = std::filesystem;
using test::run_catra;
using test::run_catra_in;
using test::contains;
const auto q = test::shell_quote;

// An eye file whose only fault is a transmission above 1.
std::string write_bad_eye(const std::string& dir) {
  return test::write_text(dir + "/bad-eye.toml",
                          "name = \"bad\"\n[optics]\npupil_radius_mm = 2.0\n[[opacity]]\nshape = \"uniform\"\n"
                          "transmission = 1.7\n");
}

TEST(Cli, ScreenWithBadEyeNamesFileAndKey) {
  const std::string dir = test::temp_dir("cli-screen-bad-eye");
  const std::string eye = write_bad_eye(dir);
  auto r = run_catra("screen --eye " + q(eye) + " --out " + q(dir + "/out") + " --quiet");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_TRUE(contains(r.err, eye)) << r.err;
  EXPECT_TRUE(contains(r.err, "opacity[0].transmission")) << r.err;
  EXPECT_TRUE(contains(r.err, "must be in [0, 1]")) << r.err;
  EXPECT_FALSE(fs::exists(dir + "/out/session.sqlite"));
  fs::remove_all(dir);
}

TEST(Cli, ScreenRefusesAnUnknownBayesOptionByName) {
  const std::string dir = test::temp_dir("cli-screen-bad-bayes");
  for (const std::string opt : {"--bayes-prior flat", "--bayes-inference magic", "--catch-every -3"}) {
    auto r = run_catra("screen " + opt + " --out " + q(dir + "/out") + " --quiet");
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_TRUE(contains(r.err, opt.substr(0, opt.find(' ')))) << r.err;
    EXPECT_FALSE(fs::exists(dir + "/out/session.sqlite"));
  }
  fs::remove_all(dir);
}

// Issue 12: a bare file name has an empty parent folder; it aborted once.
TEST(Cli, ScreenTakesAnEyeFileGivenByItsBareName) {
  const std::string dir = test::temp_dir("cli-screen-bare-eye");
  fs::copy_file(test::eye_path("e1-healthy"), dir + "/e1-healthy.toml");
  auto r = run_catra_in(dir, "screen --eye e1-healthy.toml --strategy paper --max-responses 5 --out out --quiet");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(fs::exists(dir + "/out/maps.json"));
  fs::remove_all(dir);
}

// Issue 12: negative limits were taken as "no limit", a negative seed
// wrapped round to 2^64 - 3. Each is refused by name before anything is written.
TEST(Cli, ScreenRefusesNegativeLimitsSeedsAndTimesByName) {
  const std::string dir = test::temp_dir("cli-screen-negative");
  for (const std::string opt : {"--max-responses -5", "--max-minutes -1", "--seed -3", "--slice-ms 0",
                                "--pace-ms -1", "--scan-dwell 0", "--scan-points -2", "--opacity-criterion 1.5",
                                "--far-monitor -1"}) {
    auto r = run_catra("screen " + opt + " --out " + q(dir + "/out") + " --quiet");
    EXPECT_EQ(r.exit_code, 2) << opt << ": " << r.err;
    EXPECT_TRUE(contains(r.err, opt.substr(0, opt.find(' ')))) << r.err;
    EXPECT_FALSE(fs::exists(dir + "/out/session.sqlite")) << opt;
  }
  fs::remove_all(dir);
}

TEST(Cli, ScreenWithMissingEyeFileExits2) {
  const std::string dir = test::temp_dir("cli-screen-missing-eye");
  auto r = run_catra("screen --eye " + q(dir + "/nope.toml") + " --out " + q(dir + "/out") + " --quiet");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_TRUE(contains(r.err, dir + "/nope.toml")) << r.err;
  fs::remove_all(dir);
}

TEST(Cli, TruthWithBadEyeExits2) {
  const std::string dir = test::temp_dir("cli-truth-bad-eye");
  const std::string eye = write_bad_eye(dir);
  auto r = run_catra("truth --eye " + q(eye) + " --prototype phone --out " + q(dir + "/truth.json"));
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_TRUE(contains(r.err, eye)) << r.err;
  EXPECT_TRUE(contains(r.err, "opacity[0].transmission")) << r.err;
  EXPECT_FALSE(fs::exists(dir + "/truth.json"));
  fs::remove_all(dir);
}

TEST(Cli, TruthWithBadPrototypeExits2) {
  const std::string dir = test::temp_dir("cli-truth-bad-prototype");
  auto r = run_catra("truth --eye " + q(test::eye_path("e2-nuclear")) + " --prototype no_such_prototype --out " +
                     q(dir + "/truth.json"));
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_TRUE(contains(r.err, "no_such_prototype")) << r.err;
  fs::remove_all(dir);
}

TEST(Cli, PinholeMaskCannotDrawThePsfPattern) {
  const std::string dir = test::temp_dir("cli-phone-psf");
  auto r = run_catra("screen --prototype phone --maps psf --out " + q(dir + "/out") + " --quiet");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_TRUE(contains(r.err, "pinhole mask")) << r.err;
  EXPECT_TRUE(contains(r.err, "cannot draw the PSF model pattern")) << r.err;
  EXPECT_FALSE(fs::exists(dir + "/out/session.sqlite"));
  fs::remove_all(dir);
}

TEST(Cli, PinholeMaskCannotDrawTheLandoltC) {
  const std::string dir = test::temp_dir("cli-dlp-contrast");
  auto r = run_catra("screen --prototype dlp_mask --maps opacity,contrast --out " + q(dir + "/out") + " --quiet");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_TRUE(contains(r.err, "Landolt C")) << r.err;
  fs::remove_all(dir);
}

TEST(Cli, UnknownMapExits2) {
  const std::string dir = test::temp_dir("cli-maps-nonsense");
  auto r = run_catra("screen --maps nonsense --out " + q(dir + "/out") + " --quiet");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_TRUE(contains(r.err, "--maps")) << r.err;
  EXPECT_TRUE(contains(r.err, "nonsense")) << r.err;
  EXPECT_FALSE(fs::exists(dir + "/out/session.sqlite"));
  fs::remove_all(dir);
}

TEST(Cli, UnknownOptionExits2) {
  auto r = run_catra("screen --no-such-option 3");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_TRUE(contains(r.err, "--no-such-option")) << r.err;
  auto t = run_catra("truth --out /dev/null --bogus");
  EXPECT_EQ(t.exit_code, 2) << t.err;
  EXPECT_TRUE(contains(t.err, "--bogus")) << t.err;
}

TEST(Cli, UnknownStrategyExits2) {
  const std::string dir = test::temp_dir("cli-strategy-nonsense");
  auto r = run_catra("screen --strategy nonsense --out " + q(dir + "/out") + " --quiet");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_TRUE(contains(r.err, "--strategy")) << r.err;
  EXPECT_TRUE(contains(r.err, "nonsense")) << r.err;
  fs::remove_all(dir);
}

// Bad input writes nothing (session-output.md: "Nothing is written half"): a
// refused strategy leaves no session behind to block the corrected command.
TEST(Cli, UnknownStrategyLeavesNoSessionBehind) {
  const std::string dir = test::temp_dir("cli-strategy-nothing-written");
  const std::string out = dir + "/out";
  auto r = run_catra("screen --strategy nonsense --eye " + q(test::eye_path("e1-healthy")) + " --out " + q(out) +
                     " --quiet");
  ASSERT_EQ(r.exit_code, 2) << r.err;
  EXPECT_FALSE(fs::exists(out + "/session.sqlite"));
  auto again = run_catra("screen --strategy paper --eye " + q(test::eye_path("e1-healthy")) + " --out " + q(out) +
                         " --max-responses 30 --quiet");
  EXPECT_EQ(again.exit_code, 0) << again.err;
  fs::remove_all(dir);
}

TEST(Cli, ScoreWithMissingFileExits2) {
  const std::string dir = test::temp_dir("cli-score-missing");
  const std::string truth = dir + "/truth.json";
  ASSERT_EQ(run_catra("truth --eye " + q(test::eye_path("e2-nuclear")) + " --out " + q(truth)).exit_code, 0);
  auto r = run_catra("score --maps " + q(dir + "/no-maps.json") + " --truth " + q(truth));
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_TRUE(contains(r.err, dir + "/no-maps.json")) << r.err;
  auto t = run_catra("score --maps " + q(truth) + " --truth " + q(dir + "/no-truth.json"));
  EXPECT_EQ(t.exit_code, 2) << t.err;
  EXPECT_TRUE(contains(t.err, dir + "/no-truth.json")) << t.err;
  fs::remove_all(dir);
}

TEST(Cli, ScoreWithoutItsRequiredOptionsExits2) {
  auto r = run_catra("score");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_TRUE(contains(r.err, "--maps")) << r.err;
}

TEST(Cli, ScreenHelpListsItsOptions) {
  auto r = run_catra("screen --help");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  for (const char* opt : {"--observer", "--eye", "--prototype", "--strategy", "--seed", "--out", "--resume",
                          "--max-responses", "--screen", "--maps", "--opacity-criterion", "--display", "--force"}) {
    EXPECT_TRUE(contains(r.out, opt)) << opt << " missing from\n" << r.out;
  }
}

TEST(Cli, TruthHelpListsItsOptions) {
  auto r = run_catra("truth --help");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  for (const char* opt : {"--eye", "--prototype", "--out", "--opacity-criterion"}) {
    EXPECT_TRUE(contains(r.out, opt)) << opt << " missing from\n" << r.out;
  }
}

TEST(Cli, ScoreHelpListsItsOptions) {
  auto r = run_catra("score --help");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  for (const char* opt : {"--maps", "--truth"}) {
    EXPECT_TRUE(contains(r.out, opt)) << opt << " missing from\n" << r.out;
  }
}

TEST(Cli, TopLevelHelpListsTheSubcommands) {
  auto r = run_catra("--help");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  for (const char* sub : {"screen", "truth", "score"}) EXPECT_TRUE(contains(r.out, sub)) << sub << "\n" << r.out;
}

TEST(Cli, NoSubcommandExits2) {
  auto r = run_catra("");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_TRUE(contains(r.err, "subcommand")) << r.err;
}

TEST(Cli, UnknownSubcommandExits2) {
  auto r = run_catra("scan");
  EXPECT_EQ(r.exit_code, 2) << r.err;
}

TEST(Cli, TruthWritesMapsJson) {
  const std::string dir = test::temp_dir("cli-truth-json");
  const std::string out = dir + "/truth.json";
  auto r = run_catra("truth --eye " + q(test::eye_path("e2-nuclear")) + " --prototype phone --out " + q(out));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  ASSERT_TRUE(fs::exists(out));
  const nlohmann::json j = nlohmann::json::parse(test::read_text(out), nullptr, false);
  ASSERT_FALSE(j.is_discarded()) << "not JSON: " << test::read_text(out).substr(0, 200);
  EXPECT_EQ(j.value("schema", ""), "catra.maps/1");
  EXPECT_EQ(j.value("prototype", ""), "phone");
  EXPECT_EQ(j.value("eye", ""), "e2-nuclear");
  ASSERT_TRUE(j.contains("cells"));
  EXPECT_TRUE(j["cells"].is_array());
  EXPECT_FALSE(j["cells"].empty());
  ASSERT_TRUE(j.contains("summary"));
  EXPECT_GT(j["summary"].value("opacity_area_mm2", 0.0), 0.0);
  fs::remove_all(dir);
}

// Every command makes the folders of its outputs (apps/output_paths.h), once
// the input is checked: bad input makes none, and a folder that cannot be
// made exits 1 naming the option and the path.
TEST(Cli, TruthMakesTheFoldersOfItsOutputs) {
  const std::string dir = test::temp_dir("cli-truth-folders");
  const std::string out = dir + "/new/folder/truth.json";
  const std::string images = dir + "/other/new folder/images";
  auto r = run_catra("truth --prototype phone --out " + q(out) + " --images " + q(images) + " --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(contains(test::read_text(out), "\"catra.maps/1\""));
  EXPECT_TRUE(fs::is_regular_file(images + "/attenuation.png"));
  auto bad = run_catra("truth --prototype nope --out " + q(dir + "/refused/truth.json"));
  EXPECT_EQ(bad.exit_code, 2) << bad.err;
  EXPECT_FALSE(fs::exists(dir + "/refused"));
  test::write_text(dir + "/a-file", "");
  auto blocked = run_catra("truth --prototype phone --out " + q(dir + "/a-file/sub/truth.json"));
  EXPECT_EQ(blocked.exit_code, 1) << blocked.err;
  EXPECT_TRUE(contains(blocked.err, "--out " + dir + "/a-file/sub/truth.json: cannot make its parent folder"))
      << blocked.err;
  fs::remove_all(dir);
}

TEST(Cli, ScoreMakesTheFoldersOfItsOutputs) {
  const std::string dir = test::temp_dir("cli-score-folders");
  const std::string truth = dir + "/truth.json";
  ASSERT_EQ(run_catra("truth --prototype phone --out " + q(truth) + " --quiet").exit_code, 0);
  const std::string out = dir + "/new/folder/score.json";
  const std::string images = dir + "/other/new folder/images";
  auto r = run_catra("score --maps " + q(truth) + " --truth " + q(truth) + " --out " + q(out) + " --images " +
                     q(images) + " --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_FALSE(nlohmann::json::parse(test::read_text(out), nullptr, false).is_discarded()) << test::read_text(out);
  EXPECT_TRUE(fs::is_regular_file(images + "/attenuation-comparison.png"));
  auto bad = run_catra("score --maps " + q(dir + "/none.json") + " --truth " + q(truth) + " --out " +
                       q(dir + "/refused/score.json"));
  EXPECT_EQ(bad.exit_code, 2) << bad.err;
  EXPECT_FALSE(fs::exists(dir + "/refused"));
  fs::remove_all(dir);
}

TEST(Cli, ScreenTwiceIntoOneFolderNeedsForceOrResume) {
  const std::string dir = test::temp_dir("cli-screen-twice");
  const std::string out = dir + "/out";
  const std::string args =
      "screen --eye " + q(test::eye_path("e2-nuclear")) + " --out " + q(out) + " --max-responses 30 --quiet";
  auto first = run_catra(args);
  ASSERT_EQ(first.exit_code, 0) << first.err;
  ASSERT_TRUE(fs::exists(out + "/session.sqlite"));
  ASSERT_TRUE(fs::exists(out + "/maps.json"));
  const auto written = fs::last_write_time(out + "/session.sqlite");
  auto second = run_catra(args);
  EXPECT_EQ(second.exit_code, 2) << second.err;
  EXPECT_TRUE(contains(second.err, "--resume")) << second.err;
  EXPECT_TRUE(contains(second.err, "--force")) << second.err;
  EXPECT_EQ(fs::last_write_time(out + "/session.sqlite"), written);
  auto forced = run_catra(args + " --force");
  EXPECT_EQ(forced.exit_code, 0) << forced.err;
  fs::remove_all(dir);
}

TEST(Cli, OpacityCriterionOutOfRangeExits2) {
  const std::string dir = test::temp_dir("cli-criterion");
  auto r = run_catra("screen --opacity-criterion 1.5 --out " + q(dir + "/out") + " --quiet");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_TRUE(contains(r.err, "--opacity-criterion")) << r.err;
  EXPECT_FALSE(fs::exists(dir + "/out/session.sqlite"));
  auto t = run_catra("truth --opacity-criterion 1.5 --out " + q(dir + "/truth.json"));
  EXPECT_EQ(t.exit_code, 2) << t.err;
  EXPECT_TRUE(contains(t.err, "--opacity-criterion")) << t.err;
  EXPECT_FALSE(fs::exists(dir + "/truth.json"));
  fs::remove_all(dir);
}

// The commands a new user meets first: each --help, what it lists, and the
// command reference, docs/cli.md, that must name every option (issue 15,
// "Command-line polish").
const std::vector<std::string> kCommands = {"screen",    "truth",   "score",   "study run", "study repeatability",
                                            "quest",     "calibrate", "display", "export",  "render", "report"};

// The option names of one --help: the lines CLI11 starts with "  --name" or
// "  -x,--name".
std::vector<std::string> options_of(const std::string& help) {
  std::vector<std::string> names;
  std::istringstream lines(help);
  for (std::string line; std::getline(lines, line);) {
    static const std::regex option(R"(^\s+(?:-[A-Za-z],)?(--[a-z][a-z0-9-]*))");
    std::smatch m;
    if (std::regex_search(line, m, option)) names.push_back(m[1]);
  }
  return names;
}

TEST(Cli, AnUnknownSubcommandIsNamedAndTheKnownOnesListed) {
  auto r = run_catra("frobnicate --out x");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(contains(r.err, "unknown subcommand \"frobnicate\"")) << r.err;
  for (const char* name : {"screen", "truth", "score", "study", "quest", "calibrate", "display", "export", "render", "report"})
    EXPECT_TRUE(contains(r.err, name)) << name << " not listed: " << r.err;
  EXPECT_EQ(r.out, "");
}

// One test for the three rules, so each --help runs once.
TEST(Cli, EveryHelpSaysCatraTakesQuietAndIsInTheCliPage) {
  const std::string page = test::read_text(std::string(CATRA_DOCS_DIR) + "/cli.md");
  int checked = 0;
  for (const std::string& command : kCommands) {
    auto r = run_catra(command + " --help");
    EXPECT_EQ(r.exit_code, 0) << command;
    EXPECT_TRUE(contains(r.out, "Usage: catra " + command)) << command << ": " << r.out.substr(0, 200);
    EXPECT_FALSE(contains(r.out, "apps/catra")) << command;
    const std::vector<std::string> names = options_of(r.out);
    EXPECT_NE(std::find(names.begin(), names.end(), "--quiet"), names.end()) << command << " has no --quiet";
    for (const std::string& name : names) {
      EXPECT_TRUE(contains(page, name)) << "catra " << command << " " << name
                                        << " is not in docs/cli.md (python3 scripts/docs_cli_reference.py)";
      ++checked;
    }
  }
  EXPECT_GT(checked, 80);  // the parser found the options, not nothing
}

TEST(Cli, QuietTruthScoreAndQuestPrintNothingButTheirFiles) {
  const std::string dir = test::temp_dir("cli_quiet");
  auto t = run_catra("truth --eye " + q(test::eye_path("e2-nuclear")) + " --out " + q(dir + "/truth.json") + " --quiet");
  EXPECT_EQ(t.exit_code, 0) << t.err;
  EXPECT_EQ(t.out + t.err, "");
  auto s = run_catra("score --maps " + q(dir + "/truth.json") + " --truth " + q(dir + "/truth.json") + " --out " +
                     q(dir + "/score.json") + " --quiet");
  EXPECT_EQ(s.exit_code, 0) << s.err;
  EXPECT_EQ(s.out + s.err, "");
  const nlohmann::json scores = nlohmann::json::parse(test::read_text(dir + "/score.json"));
  EXPECT_TRUE(scores.is_object());
  auto loud = run_catra("score --maps " + q(dir + "/truth.json") + " --truth " + q(dir + "/truth.json"));
  EXPECT_EQ(nlohmann::json::parse(loud.out), scores);
  // quest --quiet replaying: the final estimates only, one line.
  auto qt = run_catra("quest --spec " + q(std::string(CATRA_TEST_DATA) + "/quest/watson2017_threshold.json") + " --quiet");
  EXPECT_EQ(qt.exit_code, 0) << qt.err;
  EXPECT_EQ(std::count(qt.out.begin(), qt.out.end(), '\n'), 1) << qt.out;
  EXPECT_TRUE(nlohmann::json::parse(qt.out).contains("final")) << qt.out;
  fs::remove_all(dir);
}

// --json: machine-readable summaries on stdout, no prose (issue 15).
TEST(Cli, JsonSummariesOfScreenTruthAndRepeatabilityAreOneObjectEach) {
  const std::string dir = test::temp_dir("cli_json");
  const auto one_object = [](const test::RunResult& r) {
    EXPECT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << r.out;
    return nlohmann::json::parse(r.out);
  };
  std::vector<std::string> sessions;
  for (int seed : {1, 2}) {
    const std::string out = dir + "/s" + std::to_string(seed);
    const nlohmann::json j = one_object(run_catra("screen --eye " + q(test::eye_path("e2-nuclear")) +
                                                  " --prototype dual_lcd --max-responses 60 --seed " + std::to_string(seed) +
                                                  " --out " + q(out) + " --json"));
    EXPECT_EQ(j["schema"], "catra.screen-summary/1");
    EXPECT_EQ(j["seed"], seed);
    EXPECT_EQ(j["responses"]["total"], 60);
    EXPECT_EQ(j["files"]["maps"], out + "/maps.json");
    // The summary is maps.json's.
    const nlohmann::json maps = nlohmann::json::parse(test::read_text(out + "/maps.json"));
    EXPECT_EQ(j["cataract_outcome"], maps["summary"]["cataract_present"]["outcome"]);
    EXPECT_DOUBLE_EQ(j["opacity_area_mm2"].get<double>(), maps["summary"]["opacity_area_mm2"].get<double>());
    sessions.push_back(out);
  }
  const nlohmann::json t = one_object(run_catra("truth --eye " + q(test::eye_path("e2-nuclear")) + " --out " +
                                                q(dir + "/truth.json") + " --json"));
  EXPECT_EQ(t["schema"], "catra.truth-summary/1");
  EXPECT_GT(t["cells"].get<int>(), 100);
  const nlohmann::json rep = one_object(run_catra("study repeatability --sessions " + q(sessions[0]) + " " + q(sessions[1]) +
                                                  " --out " + q(dir + "/rep") + " --json"));
  EXPECT_TRUE(rep.contains("written")) << rep.dump();
  EXPECT_FALSE(rep["written"].empty());
  auto human = run_catra("screen --observer human --json --out " + q(dir + "/h"));
  EXPECT_EQ(human.exit_code, 2);
  EXPECT_TRUE(contains(human.err, "--json: not with --observer human")) << human.err;
  fs::remove_all(dir);
}

}  // namespace
}  // namespace catra
