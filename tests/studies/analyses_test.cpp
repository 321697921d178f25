// Each analysis on job records with a known answer: hand-made sessions whose
// scores, decisions and estimates are chosen so the tables' values can be
// worked out by hand (in the comments).
#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "studies/analyses.h"
#include "tests/test_support.h"

namespace catra {
namespace {

using json = nlohmann::ordered_json;

json checkpoint(const char* kind, double budget, double dice, double area, bool decision,
                std::vector<std::string> warnings = {}) {
  json c;
  c["kind"] = kind;
  c["budget"] = budget;
  c["responses"] = static_cast<int>(budget);
  c["minutes"] = budget / 10.0;
  c["score"] = json{{"pupil_error_mm", 0.0}, {"opacity_dice", dice}, {"area_error_mm2", 0.0},
                    {"attenuation_mae", 0.1}, {"attenuation_mae_opaque", 0.2}, {"attenuation_coverage90", 0.9}};
  c["estimate"] = json{{"opacity_area_mm2", area}, {"centroid_mm", json::array({0.1 * area, -0.1 * area})},
                       {"mean_attenuation_opaque", 0.3 + 0.01 * area}, {"cataract_p", decision ? 1.0 : 0.0},
                       {"cataract_present", decision}, {"pupil_radius_mm", 2.0}};
  c["warnings"] = warnings;
  return c;
}

json record(int job, const std::string& member, int rep, bool truly, std::vector<json> checkpoints,
            json sweep_value = nullptr) {
  json r;
  r["job"] = job;
  r["member"] = member;
  r["member_index"] = 0;
  r["type"] = truly ? "nuclear" : "healthy";
  r["age_years"] = 70.0;
  r["log_straylight"] = 1.2;
  r["prototype"] = "phone";
  r["strategy"] = "paper";
  r["repetition"] = rep;
  r["sweep_parameter"] = sweep_value.is_null() ? json(nullptr) : json("lapse_rate");
  r["sweep_value"] = sweep_value;
  r["seed"] = 1;
  r["stop_reason"] = "finished";
  r["truth"] = json{{"opacity_area_mm2", truly ? 1.0 : 0.0}, {"cataract_present", truly}};
  r["checkpoints"] = checkpoints;
  r["opaque_cells"] = json::array();
  return r;
}

// The cell of a CSV row whose first `key_columns` cells equal `key`.
std::string cell(const std::string& path, const std::vector<std::string>& key, const std::string& column) {
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  auto split = [](const std::string& l) {
    std::vector<std::string> out;
    std::string cur;
    bool quoted = false;
    for (char c : l) {
      if (c == '"') quoted = !quoted;
      else if (c == ',' && !quoted) { out.push_back(cur); cur.clear(); }
      else cur += c;
    }
    out.push_back(cur);
    return out;
  };
  const std::vector<std::string> header = split(line);
  const auto col = std::find(header.begin(), header.end(), column) - header.begin();
  while (std::getline(in, line)) {
    const auto cells = split(line);
    if (std::equal(key.begin(), key.end(), cells.begin())) return cells.at(col);
  }
  return "<no row>";
}

double num(const std::string& s) { return std::stod(s); }

TEST(Analyses, KnownAnswers) {
  StudySpec spec;
  spec.name = "known";
  spec.prototypes = {"phone"};
  spec.strategies = {"paper"};
  spec.budget_responses = {100};
  spec.repetitions = 2;
  spec.analyses = {Analysis::kSpeedAccuracy, Analysis::kScreening, Analysis::kRepeatability};
  StudyResults res;
  // Four people with a cataract, four without; two sessions each.
  // Dice at 100 responses (first sessions): 0.2, 0.4, 0.6, 0.8 for the cataracts, 1 for healthy eyes.
  // Final decisions: cataracts 1, 1, 1, 0 (sensitivity 3/4); healthy 1, 0, 0, 0 (specificity 3/4).
  const double dice[] = {0.2, 0.4, 0.6, 0.8};
  const bool sick_decision[] = {true, true, true, false};
  const bool healthy_decision[] = {true, false, false, false};
  // Opacity areas of the cataracts in sessions 1 and 2: (1, 2), (3, 3), (5, 4), (2, 2):
  // for the first three, by hand (k = 2): subject means 1.5, 3, 4.5 ...; see below.
  const double area1[] = {1, 3, 5, 2}, area2[] = {2, 3, 4, 2};
  int job = 0;
  for (int k = 0; k < 4; ++k) {
    for (int rep = 0; rep < 2; ++rep) {
      const double a = rep == 0 ? area1[k] : area2[k];
      res.results.push_back(record(job++, "sick" + std::to_string(k), rep, true,
                                   {checkpoint("responses", 100, rep == 0 ? dice[k] : 0.5, a, true),
                                    checkpoint("final", 0, 0.9, a, sick_decision[k])}));
    }
  }
  for (int k = 0; k < 4; ++k) {
    for (int rep = 0; rep < 2; ++rep) {
      res.results.push_back(record(job++, "well" + std::to_string(k), rep, false,
                                   {checkpoint("responses", 100, 1.0, 0.0, false),
                                    checkpoint("final", 0, 1.0, healthy_decision[k] ? 0.1 : 0.0, healthy_decision[k])}));
    }
  }
  const std::string dir = test::temp_dir("analyses-known");
  std::vector<std::string> written;
  json summary;
  ASSERT_TRUE(write_analyses(spec, res, dir, &written, &summary).ok());

  // Speed-accuracy at 100 responses over all 16 sessions: eight 1.0s (healthy),
  // four 0.5s (second sessions), 0.2, 0.4, 0.6, 0.8: median (0.8 + 1) / 2 = 0.9.
  EXPECT_NEAR(num(cell(dir + "/speed_accuracy.csv", {"phone / paper", "responses", "100"}, "dice_median")), 0.9, 1e-9);
  EXPECT_EQ(cell(dir + "/speed_accuracy.csv", {"phone / paper", "responses", "100"}, "sessions"), "16");

  // Screening at the end: each person twice, so TP 6, FN 2, TN 6, FP 2.
  EXPECT_NEAR(num(cell(dir + "/screening.csv", {"phone / paper", "final"}, "sensitivity")), 0.75, 1e-9);
  EXPECT_NEAR(num(cell(dir + "/screening.csv", {"phone / paper", "final"}, "specificity")), 0.75, 1e-9);
  // At 100 responses (10 minutes) every decision was right: that is the
  // shortest screening at 95%/95%, not the final checkpoint.
  EXPECT_NEAR(num(cell(dir + "/screening.csv", {"phone / paper", "responses", "100"}, "sensitivity")), 1.0, 1e-12);
  EXPECT_NEAR(summary["screening"][0]["shortest_minutes_at_95_95"].get<double>(), 10.0, 1e-12);

  // Repeatability of the opacity area over the subjects whose centroid etc. exist:
  // the four cataracts (healthy eyes have area 0 both times, and count too).
  // Subjects (1,2), (3,3), (5,4), (2,2), and four healthy (0,0) or (0.1, 0.1):
  // the Bland-Altman differences are -1, 0, 1, 0 and four 0s: mean 0.
  EXPECT_NEAR(num(cell(dir + "/repeatability.csv", {"phone / paper", "opacity_area_mm2"}, "bland_altman_mean_difference")), 0.0, 1e-12);
  // Within-subject variance: (0.25 + 0.25 + 0.25 + 0.25) / 8 subjects = 0.125.
  EXPECT_NEAR(num(cell(dir + "/repeatability.csv", {"phone / paper", "opacity_area_mm2"}, "within_subject_sd")), std::sqrt(0.125), 1e-6);
  EXPECT_NEAR(num(cell(dir + "/repeatability.csv", {"phone / paper", "opacity_area_mm2"}, "coefficient_of_repeatability")),
              1.96 * std::sqrt(2.0) * std::sqrt(0.125), 1e-6);
}

TEST(Analyses, FinalTableMissRateAndSpeedRatio) {
  StudySpec spec;
  spec.name = "final";
  spec.prototypes = {"phone"};
  spec.strategies = {"paper", "bayes"};
  spec.budget_responses = {50, 100, 200};
  spec.analyses = {Analysis::kSpeedAccuracy};
  StudyResults res;
  auto with = [](json c, double att, int truth_n, int missed, double cov_op, const char* outcome) {
    c["score"]["attenuation_mae_opaque"] = att;
    c["score"]["opacities_true"] = truth_n;
    c["score"]["opacities_missed"] = missed;
    c["score"]["attenuation_coverage90_opaque"] = cov_op;
    c["estimate"]["cataract_outcome"] = outcome;
    return c;
  };
  int job = 0;
  // Three people with a cataract. The paper ends at 400 answers with Dice 0.8 and error 0.1.
  // Bayes reaches both at 50 (person 0: ratio 50/400), at 200 (person 1: 200/400 = 0.5),
  // and never (person 2: Dice 0.7 at its end): median of {0.125, 0.5, inf} = 0.5.
  const double bayes_dice[3][3] = {{0.85, 0.9, 0.9}, {0.5, 0.7, 0.8}, {0.5, 0.6, 0.7}};
  for (int k = 0; k < 3; ++k) {
    json paper = record(job++, "sick" + std::to_string(k), 0, true,
                        {with(checkpoint("responses", 50, 0.1, 1, true), 0.5, 2, 2, 0.0, "present"),
                         with(checkpoint("final", 400, 0.8, 1, true), 0.1, 2, 0, 0.5, "present")});
    paper["checkpoints"][1]["responses"] = 400;
    res.results.push_back(paper);
    std::vector<json> cps;
    for (int b = 0; b < 3; ++b) {
      cps.push_back(with(checkpoint("responses", 50 << b, bayes_dice[k][b], 1, true), 0.1, 2, 0, 0.9, "present"));
    }
    // Person 2's bayes misses one of its two opacities and calls the eye clear.
    cps.push_back(with(checkpoint("final", 200, bayes_dice[k][2], 1, k != 2), 0.1, 2, k == 2 ? 1 : 0, 0.9,
                       k == 2 ? "clear" : "present"));
    json bayes = record(job++, "sick" + std::to_string(k), 0, true, cps);
    bayes["strategy"] = "bayes";
    res.results.push_back(bayes);
  }
  const std::string dir = test::temp_dir("analyses-final");
  std::vector<std::string> written;
  json summary;
  ASSERT_TRUE(write_analyses(spec, res, dir, &written, &summary).ok());
  const std::string f = dir + "/speed_accuracy_final.csv";
  EXPECT_NEAR(num(cell(f, {"phone / bayes"}, "answers_ratio_median")), 0.5, 1e-12);
  EXPECT_EQ(cell(f, {"phone / bayes"}, "answers_ratio_unreached"), "1");
  EXPECT_EQ(cell(f, {"phone / bayes"}, "versus"), "paper");
  // Six true opacities, one missed; one of three cataracts called clear.
  EXPECT_EQ(cell(f, {"phone / bayes"}, "opacities_true"), "6");
  EXPECT_NEAR(num(cell(f, {"phone / bayes"}, "miss_rate")), 1.0 / 6.0, 1e-8);  // the CSV keeps 8 digits
  EXPECT_NEAR(num(cell(f, {"phone / bayes"}, "false_clear_rate")), 1.0 / 3.0, 1e-8);
  EXPECT_NEAR(num(cell(f, {"phone / bayes"}, "attenuation_coverage90_opaque_mean")), 0.9, 1e-12);
  // The paper against bayes: bayes's final Dice (0.9, 0.8, 0.7) and error 0.1
  // are reached by the paper only at its end on persons 1 and 2 (Dice 0.8 >= 0.8, 0.7):
  // ratios 400/200 = 2 twice, person 0 never: median 2.
  EXPECT_NEAR(num(cell(f, {"phone / paper"}, "answers_ratio_median")), 2.0, 1e-12);
  EXPECT_NEAR(summary["speed_accuracy_final"][1]["versus"]["paper"]["answers_ratio_median"].get<double>(), 0.5, 1e-12);
}

TEST(Analyses, StabilityCountsSessionsThatCouldNotAnswer) {
  StudySpec spec;
  spec.name = "sweep";
  spec.prototypes = {"phone"};
  spec.strategies = {"paper"};
  spec.analyses = {Analysis::kStability};
  spec.sweep = StabilitySweep{"lapse_rate", {0.0, 0.2}};
  StudyResults res;
  // At 0.0 both sessions answer (Dice 0.8 and 0.6); at 0.2 one of two says it cannot.
  res.results.push_back(record(0, "a", 0, true, {checkpoint("final", 0, 0.8, 1, true)}, 0.0));
  res.results.push_back(record(1, "b", 0, true, {checkpoint("final", 0, 0.6, 1, true)}, 0.0));
  res.results.push_back(record(2, "a", 0, true, {checkpoint("final", 0, 0.3, 1, true, {"no clear reference region: 90% faded"})}, 0.2));
  res.results.push_back(record(3, "b", 0, true, {checkpoint("final", 0, 0.5, 1, true)}, 0.2));
  const std::string dir = test::temp_dir("analyses-stability");
  std::vector<std::string> written;
  json summary;
  ASSERT_TRUE(write_analyses(spec, res, dir, &written, &summary).ok());
  EXPECT_NEAR(num(cell(dir + "/stability.csv", {"phone / paper", "lapse_rate", "0"}, "dice_median")), 0.7, 1e-9);
  EXPECT_NEAR(num(cell(dir + "/stability.csv", {"phone / paper", "lapse_rate", "0"}, "cannot_answer_rate")), 0.0, 1e-12);
  EXPECT_NEAR(num(cell(dir + "/stability.csv", {"phone / paper", "lapse_rate", "0.2"}, "cannot_answer_rate")), 0.5, 1e-12);
  EXPECT_NEAR(num(cell(dir + "/stability.csv", {"phone / paper", "lapse_rate", "0.2"}, "dice_median")), 0.4, 1e-9);
}

TEST(Analyses, PaperReplicationFigures) {
  StudySpec spec;
  spec.name = "replication";
  spec.prototypes = {"dual_lcd"};
  spec.strategies = {"paper"};
  spec.analyses = {Analysis::kPaperReplication};
  StudyResults res;
  json r = record(0, "a", 0, true, {checkpoint("final", 0, 0.8, 1, true)});
  r["prototype"] = "dual_lcd";
  // Two measured spots, errors +1% and -3%: mean -1, SD sqrt(8) = 2.828.
  r["opaque_cells"] = json::array({json{{"i", 0}, {"j", 0}, {"a_true", 0.40}, {"a_est", 0.41}, {"p_opaque", 1.0}},
                                   json{{"i", 1}, {"j", 0}, {"a_true", 0.50}, {"a_est", 0.47}, {"p_opaque", 1.0}}});
  r["scratch_length_mm"] = 4.0;
  r["scratch_width_mm"] = 0.5;
  res.results.push_back(r);
  // A healthy eye with a false positive.
  res.results.push_back(record(1, "b", 0, false, {checkpoint("final", 0, 0.0, 0.2, true)}));
  const std::string dir = test::temp_dir("analyses-replication");
  std::vector<std::string> written;
  json summary;
  ASSERT_TRUE(write_analyses(spec, res, dir, &written, &summary).ok());
  const json& p = summary["paper_replication"];
  EXPECT_NEAR(p["attenuation_error_percent"]["mean"].get<double>(), -1.0, 1e-9);
  EXPECT_NEAR(p["attenuation_error_percent"]["sd"].get<double>(), std::sqrt(8.0), 1e-9);
  EXPECT_EQ(p["healthy_false_positives"], 1);
  EXPECT_EQ(p["healthy_sessions"], 1);
  // Width = area / length = 1 / 4.
  EXPECT_NEAR(p["scratch_width_estimated_mm"]["mean"].get<double>(), 0.25, 1e-12);
}

}  // namespace
}  // namespace catra
