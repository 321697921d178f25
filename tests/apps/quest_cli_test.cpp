// `catra quest` (apps/quest_command.cpp): the published QUEST+ examples of
// Watson 2017 (J. Vision 17(3):10) replayed step by step through the real
// binary -- every next stimulus and the final mode -- plus its exit codes for
// bad specs and the interactive loop on stdin.
//
// Golden data: tests/golden/quest/<name>.json is a valid spec (with the
// example's responses); <name>.expected.json holds the published stimulus
// sequence and final mode, and names its source.
#include <sys/wait.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include <gtest/gtest.h>

#include "tests/test_support.h"

namespace catra {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::ordered_json;
using test::run_catra;
using test::contains;
const auto q = test::shell_quote;

// Grid values compare within this (the values are a + i * step).
constexpr double kGridTolerance = 1e-9;

std::string golden(const std::string& name) { return std::string(CATRA_TEST_DATA) + "/quest/" + name; }

// Every stdout line of `catra quest` is one JSON object.
std::vector<Json> parse_lines(const std::string& out) {
  std::vector<Json> lines;
  std::istringstream in(out);
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    Json j = Json::parse(line, nullptr, false);
    EXPECT_FALSE(j.is_discarded()) << "not JSON: " << line;
    lines.push_back(j);
  }
  return lines;
}

bool near(const Json& a, const Json& b) {
  return a.is_number() && b.is_number() && std::abs(a.get<double>() - b.get<double>()) <= kGridTolerance;
}

// Runs one golden example; every next stimulus and the final mode must match.
void check_example(const std::string& name) {
  SCOPED_TRACE(name);
  const Json expected = Json::parse(test::read_text(golden(name + ".expected.json")));
  const Json spec = Json::parse(test::read_text(golden(name + ".json")));
  auto r = run_catra("quest --spec " + q(golden(name + ".json")));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::vector<Json> lines = parse_lines(r.out);
  const Json& want_next = expected["expected_next"];
  ASSERT_EQ(want_next.size(), spec["responses"].size());
  ASSERT_EQ(lines.size(), want_next.size() + 1) << r.out;
  int mismatches = 0;
  for (std::size_t i = 0; i < want_next.size(); ++i) {
    const Json& line = lines[i];
    ASSERT_TRUE(line.contains("trial") && line.contains("next") && line.contains("expected_entropy")) << line.dump();
    EXPECT_EQ(line["trial"].get<int>(), static_cast<int>(i) + 1);
    ASSERT_EQ(line["next"].size(), want_next[i].size()) << line.dump();
    bool same = true;
    for (auto it = want_next[i].begin(); it != want_next[i].end(); ++it)
      same = same && line["next"].contains(it.key()) && near(line["next"][it.key()], it.value());
    // Stimulus names in the spec's order.
    auto got_key = line["next"].begin();
    for (auto it = spec["stimulus"].begin(); it != spec["stimulus"].end(); ++it, ++got_key)
      EXPECT_EQ(got_key.key(), it.key());
    if (!same && mismatches++ < 5)
      ADD_FAILURE() << "trial " << i + 1 << ": catra chose " << line["next"].dump() << ", published "
                    << want_next[i].dump();
  }
  EXPECT_EQ(mismatches, 0) << "trials whose stimulus differs from the published sequence";
  const Json& final_line = lines.back();
  ASSERT_TRUE(final_line.contains("final")) << final_line.dump();
  const Json& est = final_line["final"];
  for (const char* key : {"mode", "mean", "sd", "entropy"}) EXPECT_TRUE(est.contains(key)) << key;
  for (auto it = expected["expected_mode"].begin(); it != expected["expected_mode"].end(); ++it) {
    ASSERT_TRUE(est["mode"].contains(it.key())) << it.key();
    EXPECT_TRUE(near(est["mode"][it.key()], it.value()))
        << it.key() << ": mode " << est["mode"][it.key()].dump() << ", published " << it.value().dump();
  }
  // Parameter names in the spec's order.
  auto got_key = est["mode"].begin();
  for (auto it = spec["parameters"].begin(); it != spec["parameters"].end(); ++it, ++got_key)
    EXPECT_EQ(got_key.key(), it.key());
}

// Watson 2017, Example 1: contrast threshold only {1, 1, 2}.
TEST(QuestCli, Watson2017Threshold) { check_example("watson2017_threshold"); }
// Watson 2017, "Implementation": threshold and slope.
TEST(QuestCli, Watson2017ThresholdSlope) { check_example("watson2017_threshold_slope"); }
// Watson 2017, Example 2: threshold, slope and lapse {1, 3, 2}.
TEST(QuestCli, Watson2017ThresholdSlopeLapse) { check_example("watson2017_threshold_slope_lapse"); }
// Watson 2017, Example 3: mean, SD and lapse of a cumulative normal {1, 3, 2}.
TEST(QuestCli, Watson2017MeanSdLapse) { check_example("watson2017_mean_sd_lapse"); }
// Watson 2017, Example 4: contrast sensitivity function {2, 3, 2}.
TEST(QuestCli, Watson2017Csf) { check_example("watson2017_csf"); }

// A small valid spec; `extra` is spliced in before the closing brace.
std::string small_spec(const std::string& extra = "", const std::string& function = "weibull_db",
                       const std::string& intensity = "[-40, \"...\", 0]",
                       const std::string& outcomes = "[\"correct\", \"incorrect\"]") {
  return "{\"function\": \"" + function + "\", \"stimulus\": {\"intensity\": " + intensity +
         "}, \"parameters\": {\"threshold\": [-40, \"...\", 0], \"slope\": 3.5, \"lower_asymptote\": 0.5, "
         "\"lapse_rate\": 0.02}, \"outcomes\": " +
         outcomes + extra + "}";
}

struct BadSpecCase {
  const char* name;
  std::string text;
  std::vector<std::string> message_has;
};

void expect_bad_spec(const BadSpecCase& c) {
  SCOPED_TRACE(c.name);
  const std::string dir = test::temp_dir(std::string("quest-") + c.name);
  const std::string file = test::write_text(dir + "/spec.json", c.text);
  auto r = run_catra("quest --spec " + q(file));
  EXPECT_EQ(r.exit_code, 2) << r.out << r.err;
  EXPECT_TRUE(contains(r.err, file)) << r.err;
  for (const std::string& m : c.message_has) EXPECT_TRUE(contains(r.err, m)) << "want \"" << m << "\" in: " << r.err;
  EXPECT_EQ(r.out, "");
  fs::remove_all(dir);
}

TEST(QuestCli, MissingSpecFileExits2) {
  const std::string dir = test::temp_dir("quest-missing");
  auto r = run_catra("quest --spec " + q(dir + "/nope.json"));
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_TRUE(contains(r.err, dir + "/nope.json")) << r.err;
  fs::remove_all(dir);
}

TEST(QuestCli, BadJsonExits2) { expect_bad_spec({"bad-json", "{\"function\": \"weibull_db\",", {"not valid JSON"}}); }

TEST(QuestCli, UnknownFunctionExits2) {
  expect_bad_spec({"unknown-function", small_spec("", "no_such_function"), {"function", "no_such_function"}});
}

TEST(QuestCli, UnknownKeyExits2) {
  expect_bad_spec({"unknown-key", small_spec(", \"stimulii\": 3"), {"unknown key", "stimulii"}});
}

TEST(QuestCli, UnknownStopKeyExits2) {
  expect_bad_spec({"unknown-stop-key", small_spec(", \"stop\": {\"trials\": 3}"), {"stop", "trials"}});
}

TEST(QuestCli, OffGridEllipsisRangeExits2) {
  // -40, -37, ... never lands on 0.
  expect_bad_spec({"off-grid", small_spec("", "weibull_db", "[-40, -37, \"...\", 0]"), {"stimulus.intensity", "1e-9"}});
}

TEST(QuestCli, WrongOutcomeCountExits2) {
  expect_bad_spec({"outcome-count", small_spec("", "weibull_db", "[-40, \"...\", 0]", "[\"yes\", \"no\", \"maybe\"]"),
                   {"outcomes", "2"}});
}

TEST(QuestCli, UnknownResponseNameExits2) {
  expect_bad_spec({"unknown-response", small_spec(", \"responses\": [\"correct\", \"wrong\"]"),
                   {"responses[1]", "wrong"}});
}

TEST(QuestCli, UnknownParameterInPriorExits2) {
  expect_bad_spec({"prior-name", small_spec(", \"prior\": {\"thresh\": [1, 2]}"), {"prior.thresh"}});
}

TEST(QuestCli, EllipsisExpandsLikeTheWrittenList) {
  // [-40, "...", 0] and [-40, -39, "...", 0] are the same grid as the list
  // written out, so the replay is the same line for line.
  std::string full = "[";
  for (int i = -40; i <= 0; ++i) full += std::to_string(i) + (i < 0 ? ", " : "]");
  const std::string dir = test::temp_dir("quest-ellipsis");
  const std::string responses = ", \"responses\": [\"correct\", \"incorrect\", \"correct\"]";
  std::vector<std::string> outs;
  for (const std::string& grid : {full, std::string("[-40, \"...\", 0]"), std::string("[-40, -39, \"...\", 0]")}) {
    const std::string file = test::write_text(dir + "/spec.json", small_spec(responses, "weibull_db", grid));
    auto r = run_catra("quest --spec " + q(file));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    outs.push_back(r.out);
  }
  EXPECT_EQ(outs[0], outs[1]);
  EXPECT_EQ(outs[0], outs[2]);
  fs::remove_all(dir);
}

// Runs `printf INPUT | catra quest --spec FILE`.
test::RunResult run_with_stdin(const std::string& input_printf, const std::string& spec_file) {
  const std::string err = spec_file + ".stderr";
  const std::string cmd = "printf '" + input_printf + "' | " + std::string(CATRA_BINARY) + " quest --spec " +
                          q(spec_file) + " 2>" + q(err);
  test::RunResult r;
  FILE* p = ::popen(cmd.c_str(), "r");
  if (!p) return r;
  char buf[4096];
  std::size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, p)) > 0) r.out.append(buf, n);
  const int status = ::pclose(p);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.err = test::read_text(err);
  return r;
}

TEST(QuestCli, InteractiveReadsOutcomesFromStdinUntilEndOfInput) {
  const std::string dir = test::temp_dir("quest-interactive");
  const std::string file = test::write_text(dir + "/spec.json", small_spec());
  // "maybe" is not an outcome: a message, and the same trial is asked again.
  auto r = run_with_stdin("correct\\nmaybe\\nincorrect\\n", file);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(contains(r.err, "maybe")) << r.err;
  const std::vector<Json> lines = parse_lines(r.out);
  // Three questions (the third unanswered), the estimates, the stop.
  ASSERT_EQ(lines.size(), 5u) << r.out;
  for (int i = 0; i < 3; ++i) EXPECT_EQ(lines[i]["trial"].get<int>(), i + 1) << lines[i].dump();
  EXPECT_TRUE(lines[3].contains("final")) << lines[3].dump();
  EXPECT_TRUE(lines[4].contains("stop")) << lines[4].dump();

  // The same answers replayed from the spec choose the same stimuli.
  const std::string replay = test::write_text(dir + "/replay.json",
                                              small_spec(", \"responses\": [\"correct\", \"incorrect\"]"));
  auto rr = run_catra("quest --spec " + q(replay));
  ASSERT_EQ(rr.exit_code, 0) << rr.err;
  const std::vector<Json> replayed = parse_lines(rr.out);
  ASSERT_EQ(replayed.size(), 3u) << rr.out;
  EXPECT_EQ(replayed[0]["next"], lines[0]["next"]);
  EXPECT_EQ(replayed[1]["next"], lines[1]["next"]);
  EXPECT_EQ(replayed[2]["final"], lines[3]["final"]);
  // Watson 2017 Example 1 starts at -18 and, after "correct", goes to -22.
  EXPECT_TRUE(near(lines[0]["next"]["intensity"], Json(-18)));
  EXPECT_TRUE(near(lines[1]["next"]["intensity"], Json(-22)));
  fs::remove_all(dir);
}

TEST(QuestCli, InteractiveStopsAtTheResponseBudget) {
  const std::string dir = test::temp_dir("quest-interactive-stop");
  const std::string file = test::write_text(dir + "/spec.json", small_spec(", \"stop\": {\"responses\": 2}"));
  auto r = run_with_stdin("correct\\ncorrect\\ncorrect\\ncorrect\\n", file);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::vector<Json> lines = parse_lines(r.out);
  ASSERT_EQ(lines.size(), 4u) << r.out;
  EXPECT_TRUE(lines[2].contains("final")) << lines[2].dump();
  ASSERT_TRUE(lines[3].contains("stop")) << lines[3].dump();
  EXPECT_TRUE(lines[3]["stop"].is_string());
  fs::remove_all(dir);
}

}  // namespace
}  // namespace catra
