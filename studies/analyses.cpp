#include "studies/analyses.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <filesystem>
#include <map>
#include <set>
#include <sstream>

#include "engine/core/atomic_file.h"
#include "engine/maps/maps_json.h"
#include "studies/charts.h"
#include "studies/csv_table.h"
#include "studies/statistics.h"

namespace catra {

using json = nlohmann::ordered_json;
using nlohmann::ordered_json;

namespace {

double get(const json& j, const char* key) {
  return (j.contains(key) && j[key].is_number()) ? j[key].get<double>() : std::nan("");
}

// The arms of a study: one per (prototype, strategy), in the study's order.
std::vector<std::pair<std::string, std::string>> arms(const StudySpec& spec) {
  std::vector<std::pair<std::string, std::string>> a;
  for (const std::string& p : spec.prototypes) {
    const std::string name = p.find('/') == std::string::npos ? p : std::string();
    for (const std::string& s : spec.strategies) a.emplace_back(name, s);
  }
  return a;
}

bool arm_matches(const json& r, const std::pair<std::string, std::string>& arm) {
  return (arm.first.empty() || r["prototype"] == arm.first) && r["strategy"] == arm.second;
}

std::string arm_label(const std::pair<std::string, std::string>& arm, const json& any) {
  return (arm.first.empty() ? any["prototype"].get<std::string>() : arm.first) + " / " + arm.second;
}

// Sessions that said they could not answer (the method's own warnings).
bool cannot_answer(const json& checkpoint) {
  for (const json& w : checkpoint["warnings"]) {
    const std::string s = w.get<std::string>();
    if (s.find("no clear reference") != std::string::npos || s.find("halo wider than the fovea") != std::string::npos) return true;
  }
  return false;
}

const json& final_checkpoint(const json& r) { return r["checkpoints"].back(); }

Status write_sessions_csv(const StudySpec& spec, const StudyResults& res, const std::string& dir, std::vector<std::string>* written) {
  CsvTable csv({"study", "job", "member", "type", "age_years", "log_straylight", "prototype", "strategy", "repetition",
           "sweep_parameter", "sweep_value", "seed", "checkpoint", "budget", "responses", "minutes", "pupil_error_mm",
           "opacity_dice", "area_error_mm2", "centroid_error_mm", "attenuation_mae", "attenuation_mae_opaque",
           "attenuation_coverage90", "beta_mae_opaque", "log_sigma_mae_opaque", "contrast_mae_opaque",
           "est_opacity_area_mm2", "est_mean_attenuation_opaque", "est_cataract_present", "true_opacity_area_mm2",
           "true_cataract_present", "cannot_answer", "warnings", "est_cataract_outcome", "stop_reason",
           "attenuation_coverage90_opaque", "opacities_true", "opacities_missed"});
  for (const json& r : res.results) {
    for (const json& c : r["checkpoints"]) {
      const json& s = c["score"];
      std::string warnings;
      for (const json& w : c["warnings"]) warnings += (warnings.empty() ? "" : "; ") + w.get<std::string>();
      csv.add({spec.name, std::to_string(r["job"].get<int>()), r["member"], r["type"], CsvTable::num(r["age_years"]),
               CsvTable::num(r["log_straylight"]), r["prototype"], r["strategy"], std::to_string(r["repetition"].get<int>()),
               r["sweep_parameter"].is_null() ? "" : r["sweep_parameter"].get<std::string>(), CsvTable::num(r["sweep_value"]),
               std::to_string(r["seed"].get<std::uint64_t>()), c["kind"], CsvTable::num(c["budget"]),
               std::to_string(c["responses"].get<int>()), CsvTable::num(c["minutes"]), CsvTable::num(s["pupil_error_mm"]),
               CsvTable::num(s["opacity_dice"]), CsvTable::num(s["area_error_mm2"]), CsvTable::num(s.value("centroid_error_mm", json())),
               CsvTable::num(s["attenuation_mae"]), CsvTable::num(s.value("attenuation_mae_opaque", json())),
               CsvTable::num(s["attenuation_coverage90"]), CsvTable::num(s.value("beta_mae_opaque", json())),
               CsvTable::num(s.value("log_sigma_mae_opaque", json())), CsvTable::num(s.value("contrast_mae_opaque", json())),
               CsvTable::num(c["estimate"]["opacity_area_mm2"]), CsvTable::num(c["estimate"]["mean_attenuation_opaque"]),
               c["estimate"]["cataract_present"].get<bool>() ? "1" : "0", CsvTable::num(r["truth"]["opacity_area_mm2"]),
               r["truth"]["cataract_present"].get<bool>() ? "1" : "0", cannot_answer(c) ? "1" : "0", warnings,
               c["estimate"].value("cataract_outcome", std::string()), r.value("stop_reason", std::string()),
               CsvTable::num(s.value("attenuation_coverage90_opaque", json())), CsvTable::num(s.value("opacities_true", json())),
               CsvTable::num(s.value("opacities_missed", json()))});
    }
  }
  return csv.write(dir + "/sessions.csv", written);
}

// --- speed against accuracy ---------------------------------------------

// The answers `r` needed to reach `target`'s final Dice and attenuation
// error over the opaque cells: its first checkpoint by responses (or its
// end) that is as good on both; infinity when it never was. Resolved to the
// study's response budgets.
double answers_to_reach(const json& r, const json& target) {
  const json& t = final_checkpoint(target)["score"];
  const double dice = t["opacity_dice"].get<double>();
  const double att = get(t, "attenuation_mae_opaque");
  auto good = [&](const json& c) {
    const double a = get(c["score"], "attenuation_mae_opaque");
    return c["score"]["opacity_dice"].get<double>() >= dice && (!std::isfinite(att) || (std::isfinite(a) && a <= att));
  };
  double best = std::numeric_limits<double>::infinity();
  for (const json& c : r["checkpoints"]) {
    if (c["kind"] == "minutes") continue;
    if (good(c)) best = std::min(best, c["responses"].get<double>());
  }
  return best;
}

// The median of values some of which are infinite (never reached): NaN when
// the median itself is one of them.
double median_with_infinities(std::vector<double> v) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  const double m = quantile_type7(v, 0.5);
  return std::isfinite(m) ? m : std::nan("");
}

// Per arm, at each session's end: accuracy, calibration, the miss rate of
// true opacities (engine/maps/score.h), false clears, and the speed ratio of
// issue 11 against each other strategy on the same prototype: the median over
// members with a cataract of (answers this arm needed to reach the other's
// final Dice and attenuation error) / (the other's answers).
Status speed_accuracy_final(const StudySpec& spec, const StudyResults& res, const std::string& dir,
                            std::vector<std::string>* written, ordered_json& summary) {
  CsvTable csv({"prototype_strategy", "sessions", "with_cataract", "responses_median", "minutes_median", "dice_median",
           "attenuation_mae_opaque_median", "attenuation_coverage90_mean", "attenuation_coverage90_opaque_mean",
           "opacities_true", "opacities_missed", "miss_rate", "false_clear", "false_clear_rate", "versus",
           "answers_ratio_median", "answers_ratio_unreached"});
  ordered_json js = ordered_json::array();
  for (const auto& arm : arms(spec)) {
    std::vector<const json*> mine;
    for (const json& r : res.results) {
      if (arm_matches(r, arm)) mine.push_back(&r);
    }
    if (mine.empty()) continue;
    const std::string label = arm_label(arm, *mine.front());
    std::vector<double> resp, mins, dice, att, cov, cov_op;
    int with_cataract = 0, truth_n = 0, missed = 0, false_clear = 0;
    for (const json* r : mine) {
      const json& c = final_checkpoint(*r);
      const json& sc = c["score"];
      resp.push_back(c["responses"].get<double>());
      mins.push_back(c["minutes"].get<double>());
      cov.push_back(sc["attenuation_coverage90"].get<double>());
      if (std::isfinite(get(sc, "attenuation_coverage90_opaque"))) cov_op.push_back(get(sc, "attenuation_coverage90_opaque"));
      truth_n += sc.value("opacities_true", 0);
      missed += sc.value("opacities_missed", 0);
      if (!(*r)["truth"]["cataract_present"].get<bool>()) continue;
      ++with_cataract;
      dice.push_back(sc["opacity_dice"].get<double>());
      if (std::isfinite(get(sc, "attenuation_mae_opaque"))) att.push_back(get(sc, "attenuation_mae_opaque"));
      false_clear += c["estimate"].value("cataract_outcome", std::string()) == "clear";
    }
    auto med = [](const std::vector<double>& v) { return v.empty() ? std::nan("") : summarise(v).median; };
    auto mean = [](const std::vector<double>& v) { return v.empty() ? std::nan("") : summarise(v).mean; };
    const double miss_rate = truth_n ? static_cast<double>(missed) / truth_n : std::nan("");
    const double fc_rate = with_cataract ? static_cast<double>(false_clear) / with_cataract : std::nan("");
    ordered_json a{{"arm", label},
                   {"sessions", mine.size()},
                   {"with_cataract", with_cataract},
                   {"responses_median", med(resp)},
                   {"minutes_median", med(mins)},
                   {"dice_median", med(dice)},
                   {"attenuation_mae_opaque_median", med(att)},
                   {"attenuation_coverage90_mean", mean(cov)},
                   {"attenuation_coverage90_opaque_mean", mean(cov_op)},
                   {"opacities_true", truth_n},
                   {"opacities_missed", missed},
                   {"miss_rate", miss_rate},
                   {"false_clear", false_clear},
                   {"false_clear_rate", fc_rate}};
    auto row = [&](const std::string& versus, double ratio, int unreached) {
      csv.add({label, std::to_string(mine.size()), std::to_string(with_cataract), CsvTable::num(med(resp)),
               CsvTable::num(med(mins)), CsvTable::num(med(dice)), CsvTable::num(med(att)), CsvTable::num(mean(cov)),
               CsvTable::num(mean(cov_op)), std::to_string(truth_n), std::to_string(missed), CsvTable::num(miss_rate),
               std::to_string(false_clear), CsvTable::num(fc_rate), versus, CsvTable::num(ratio),
               unreached < 0 ? "" : std::to_string(unreached)});
    };
    ordered_json ratios = ordered_json::object();
    bool any_versus = false;
    for (const auto& other : arms(spec)) {
      if (other == arm || other.first != arm.first) continue;
      std::vector<double> v;
      int unreached = 0;
      for (const json* r : mine) {
        if (!(*r)["truth"]["cataract_present"].get<bool>()) continue;
        for (const json& o : res.results) {
          if (!arm_matches(o, other) || o["member"] != (*r)["member"] || o["repetition"] != (*r)["repetition"] ||
              o["prototype"] != (*r)["prototype"] || o["sweep_value"] != (*r)["sweep_value"]) {
            continue;
          }
          const double n = answers_to_reach(*r, o) / std::max(1.0, final_checkpoint(o)["responses"].get<double>());
          unreached += !std::isfinite(n);
          v.push_back(n);
        }
      }
      if (v.empty()) continue;
      const double ratio = median_with_infinities(v);
      ratios[other.second] = ordered_json{{"answers_ratio_median", std::isfinite(ratio) ? ordered_json(ratio) : ordered_json(nullptr)},
                                          {"members", v.size()},
                                          {"unreached", unreached}};
      row(other.second, ratio, unreached);
      any_versus = true;
    }
    if (!any_versus) row("", std::nan(""), -1);
    a["versus"] = ratios;
    js.push_back(a);
  }
  summary["speed_accuracy_final"] = js;
  return csv.write(dir + "/speed_accuracy_final.csv", written);
}

Status speed_accuracy(const StudySpec& spec, const StudyResults& res, const std::string& dir,
                      std::vector<std::string>* written, ordered_json& summary) {
  // Every map's error (catra score's metrics) as a median across the cohort;
  // Dice and attenuation with their quartiles, which the charts draw.
  const std::vector<std::string> other_metrics = {"pupil_error_mm", "area_error_mm2", "centroid_error_mm",
                                                  "attenuation_coverage90", "beta_mae_opaque",
                                                  "log_sigma_mae_opaque", "contrast_mae_opaque"};
  std::vector<std::string> header = {"prototype_strategy", "budget_kind", "budget", "sessions", "mean_responses",
                                     "mean_minutes", "dice_median", "dice_q25", "dice_q75",
                                     "attenuation_mae_opaque_median", "attenuation_mae_opaque_q25",
                                     "attenuation_mae_opaque_q75", "attenuation_mae_median"};
  for (const std::string& m : other_metrics) header.push_back(m + "_median");
  CsvTable csv(header);
  struct Curves {
    Series dice_r, dice_m, att_r, att_m;
  };
  std::vector<Curves> curves;
  ordered_json js = ordered_json::array();
  for (const auto& arm : arms(spec)) {
    std::string label;
    Curves cv;
    for (const char* kind : {"responses", "minutes"}) {
      const std::vector<double> budgets = std::string(kind) == "responses"
                                              ? std::vector<double>(spec.budget_responses.begin(), spec.budget_responses.end())
                                              : spec.budget_minutes;
      for (double b : budgets) {
        std::vector<double> dice, att, att_all, resp, mins;
        std::vector<std::vector<double>> others(other_metrics.size());
        for (const json& r : res.results) {
          if (!arm_matches(r, arm)) continue;
          if (label.empty()) label = arm_label(arm, r);
          for (const json& c : r["checkpoints"]) {
            if (c["kind"] != kind || c["budget"].get<double>() != b) continue;
            dice.push_back(c["score"]["opacity_dice"].get<double>());
            const double a = get(c["score"], "attenuation_mae_opaque");
            if (std::isfinite(a)) att.push_back(a);
            att_all.push_back(c["score"]["attenuation_mae"].get<double>());
            for (std::size_t k = 0; k < other_metrics.size(); ++k) {
              const double v = get(c["score"], other_metrics[k].c_str());
              if (std::isfinite(v)) others[k].push_back(v);
            }
            resp.push_back(c["responses"].get<double>());
            mins.push_back(c["minutes"].get<double>());
          }
        }
        if (dice.empty()) continue;
        const Summary d = summarise(dice), a = summarise(att), aa = summarise(att_all), rr = summarise(resp), mm = summarise(mins);
        std::vector<std::string> row = {label, kind, CsvTable::num(b), std::to_string(d.n), CsvTable::num(rr.mean), CsvTable::num(mm.mean),
                                        CsvTable::num(d.median), CsvTable::num(d.q25), CsvTable::num(d.q75),
                                        a.n ? CsvTable::num(a.median) : "", a.n ? CsvTable::num(a.q25) : "",
                                        a.n ? CsvTable::num(a.q75) : "", CsvTable::num(aa.median)};
        for (const auto& v : others) row.push_back(v.empty() ? "" : CsvTable::num(summarise(v).median));
        csv.add(row);
        Series& sd = std::string(kind) == "responses" ? cv.dice_r : cv.dice_m;
        Series& sa = std::string(kind) == "responses" ? cv.att_r : cv.att_m;
        const double x = std::string(kind) == "responses" ? rr.mean : mm.mean;
        sd.x.push_back(x); sd.y.push_back(d.median); sd.y_low.push_back(d.q25); sd.y_high.push_back(d.q75);
        if (a.n) {
          sa.x.push_back(x); sa.y.push_back(a.median); sa.y_low.push_back(a.q25); sa.y_high.push_back(a.q75);
        }
        js.push_back(ordered_json{{"arm", label}, {"budget_kind", kind}, {"budget", b}, {"dice_median", d.median},
                                  {"attenuation_mae_opaque_median", a.n ? ordered_json(a.median) : ordered_json(nullptr)},
                                  {"mean_responses", rr.mean}, {"mean_minutes", mm.mean}});
      }
    }
    for (Series* s : {&cv.dice_r, &cv.dice_m, &cv.att_r, &cv.att_m}) s->label = label + " (median, IQR band)";
    curves.push_back(cv);
  }
  CATRA_TRY(csv.write(dir + "/speed_accuracy.csv", written));
  summary["speed_accuracy"] = js;
  CATRA_TRY(speed_accuracy_final(spec, res, dir, written, summary));
  auto chart = [&](const char* base, const char* title, const char* xl, const char* yl, Series Curves::*which, bool unit_y) -> Status {
    Chart c;
    c.title = std::string(title) + " - " + spec.name;
    c.x_label = xl;
    c.y_label = yl;
    for (const Curves& cv : curves) {
      if (!((cv.*which).x.empty())) c.series.push_back(cv.*which);
    }
    if (c.series.empty()) return {};
    if (unit_y) c.y_range = std::make_pair(0.0, 1.0);
    c.log_x = true;  // budgets grow geometrically
    return write_chart(c, dir + "/" + base, written);
  };
  CATRA_TRY(chart("speed_accuracy_dice_vs_responses", "Opacity map Dice against responses", "responses (answers)", "Dice of the opacity map", &Curves::dice_r, true));
  CATRA_TRY(chart("speed_accuracy_dice_vs_minutes", "Opacity map Dice against session time", "simulated session time (min)", "Dice of the opacity map", &Curves::dice_m, true));
  CATRA_TRY(chart("speed_accuracy_attenuation_vs_responses", "Attenuation error over opaque cells against responses", "responses (answers)", "attenuation MAE, opaque cells (fraction of light)", &Curves::att_r, false));
  CATRA_TRY(chart("speed_accuracy_attenuation_vs_minutes", "Attenuation error over opaque cells against session time", "simulated session time (min)", "attenuation MAE, opaque cells (fraction of light)", &Curves::att_m, false));
  return {};
}

// --- repeatability -------------------------------------------------------

struct Measure {
  const char* name;
  const char* unit;
};
const Measure kMeasures[] = {{"opacity_area_mm2", "mm^2"}, {"centroid_x_mm", "mm"}, {"centroid_y_mm", "mm"},
                             {"mean_attenuation_opaque", "fraction of light"}};

double measure_of(const json& estimate, const std::string& name) {
  if (name == "opacity_area_mm2") return estimate["opacity_area_mm2"].get<double>();
  if (name == "mean_attenuation_opaque") return get(estimate, "mean_attenuation_opaque");
  if (estimate["centroid_mm"].is_null()) return std::nan("");
  return estimate["centroid_mm"][name == "centroid_x_mm" ? 0 : 1].get<double>();
}

// values[subject][repeat]: every session whose measure is defined, however
// many each subject has (unequal groups: statistics.h). A subject seen once
// counts (single_session_subjects) rather than vanishing. Bland-Altman takes
// the first two sessions of each subject with two.
Status repeatability_table(const std::string& arm_label_text,
                           const std::map<std::string, std::vector<json>>& by_subject, CsvTable& csv,
                           ordered_json& out, Chart* bland_altman_chart) {
  for (const Measure& m : kMeasures) {
    std::vector<std::vector<double>> values;
    int undefined = 0;  // sessions whose measure is not defined (no opacity: no centroid)
    for (const auto& [subject, estimates] : by_subject) {
      std::vector<double> v;
      for (const json& e : estimates) {
        const double x = measure_of(e, m.name);
        if (std::isfinite(x)) {
          v.push_back(x);
        } else {
          ++undefined;
        }
      }
      if (!v.empty()) values.push_back(v);
    }
    const Repeatability rep = repeatability(values);
    const bool repeated = std::any_of(values.begin(), values.end(), [](const auto& v) { return v.size() >= 2; });
    if (values.size() < 2 || !repeated) {
      csv.add({arm_label_text, m.name, m.unit, std::to_string(rep.subjects), std::to_string(rep.sessions),
               std::to_string(rep.single_session_subjects), "", "", "", "", "", "", ""});
      continue;
    }
    std::vector<double> a, b;
    for (const auto& v : values) {
      if (v.size() < 2) continue;
      a.push_back(v[0]);
      b.push_back(v[1]);
    }
    const BlandAltman ba = bland_altman(a, b);
    csv.add({arm_label_text, m.name, m.unit, std::to_string(rep.subjects), std::to_string(rep.sessions),
             std::to_string(rep.single_session_subjects), CsvTable::num(rep.repeats_k0), CsvTable::num(rep.within_subject_sd), CsvTable::num(rep.coefficient_of_repeatability), CsvTable::num(rep.icc),
             CsvTable::num(ba.mean_difference), CsvTable::num(ba.lower_limit), CsvTable::num(ba.upper_limit)});
    out.push_back(ordered_json{{"arm", arm_label_text}, {"measure", m.name}, {"unit", m.unit}, {"subjects", rep.subjects},
                               {"sessions", rep.sessions}, {"single_session_subjects", rep.single_session_subjects},
                               {"repeats", rep.repeats_k0}, {"undefined_sessions", undefined}, {"within_subject_sd", rep.within_subject_sd},
                               {"coefficient_of_repeatability", rep.coefficient_of_repeatability}, {"icc", rep.icc},
                               {"bland_altman_mean_difference", ba.mean_difference},
                               {"bland_altman_lower_limit", ba.lower_limit}, {"bland_altman_upper_limit", ba.upper_limit}});
    if (bland_altman_chart && std::string(m.name) == "opacity_area_mm2") {
      Series pts;
      pts.label = arm_label_text + ": sessions 1 and 2";
      pts.points_only = true;
      double lo = 1e300, hi = -1e300;
      for (std::size_t i = 0; i < a.size(); ++i) {
        pts.x.push_back(0.5 * (a[i] + b[i]));
        pts.y.push_back(a[i] - b[i]);
        lo = std::min(lo, pts.x.back());
        hi = std::max(hi, pts.x.back());
      }
      bland_altman_chart->series.push_back(pts);
      for (auto [label, y] : {std::pair<const char*, double>{"mean difference", ba.mean_difference},
                              {"95% limits of agreement", ba.lower_limit}, {"", ba.upper_limit}}) {
        Series line;
        line.label = std::string(label).empty() ? "" : arm_label_text + ": " + label;
        line.x = {lo, hi};
        line.y = {y, y};
        bland_altman_chart->series.push_back(line);
      }
    }
  }
  return {};
}

CsvTable repeatability_csv() {
  return CsvTable({"prototype_strategy", "measure", "unit", "subjects", "sessions", "single_session_subjects", "repeats", "within_subject_sd",
              "coefficient_of_repeatability", "icc", "bland_altman_mean_difference", "bland_altman_lower_limit",
              "bland_altman_upper_limit"});
}

Status repeatability_analysis(const StudySpec& spec, const StudyResults& res, const std::string& dir,
                              std::vector<std::string>* written, ordered_json& summary) {
  CsvTable csv = repeatability_csv();
  ordered_json out = ordered_json::array();
  Chart ba;
  ba.title = "Bland-Altman: opacity area, two sessions of the same person - " + spec.name;
  ba.x_label = "mean of the two sessions' opacity areas (mm^2)";
  ba.y_label = "difference, session 1 - session 2 (mm^2)";
  for (const auto& arm : arms(spec)) {
    std::map<std::string, std::vector<json>> by_subject;
    std::string label;
    for (const json& r : res.results) {
      if (!arm_matches(r, arm) || !r["sweep_value"].is_null()) continue;
      if (label.empty()) label = arm_label(arm, r);
      by_subject[r["member"].get<std::string>()].push_back(final_checkpoint(r)["estimate"]);
    }
    CATRA_TRY(repeatability_table(label, by_subject, csv, out, &ba));
  }
  CATRA_TRY(csv.write(dir + "/repeatability.csv", written));
  summary["repeatability"] = out;
  if (!ba.series.empty()) CATRA_TRY(write_chart(ba, dir + "/repeatability_bland_altman_area", written));
  return {};
}

// --- screening ------------------------------------------------------------

Status screening(const StudySpec& spec, const StudyResults& res, const std::string& dir,
                 std::vector<std::string>* written, ordered_json& summary) {
  CsvTable csv({"prototype_strategy", "budget_kind", "budget", "mean_minutes", "positives", "negatives", "sensitivity",
           "specificity", "auc"});
  ordered_json out = ordered_json::array();
  Chart sens_chart, roc_chart;
  sens_chart.title = "Screening: sensitivity and specificity against session length - " + spec.name;
  sens_chart.x_label = "simulated session time (min)";
  sens_chart.y_label = "sensitivity, specificity";
  sens_chart.y_range = std::make_pair(0.0, 1.02);
  roc_chart.title = "Screening ROC at the end of each session (score: estimated opacity area) - " + spec.name;
  roc_chart.x_label = "1 - specificity";
  roc_chart.y_label = "sensitivity";
  roc_chart.diagonal = true;
  roc_chart.x_range = std::make_pair(0.0, 1.0);
  roc_chart.y_range = std::make_pair(0.0, 1.0);
  for (const auto& arm : arms(spec)) {
    std::string label;
    Series sens, spec_s, roc;
    std::optional<double> shortest;
    std::vector<std::pair<std::string, double>> budgets;
    for (int b : spec.budget_responses) budgets.emplace_back("responses", b);
    for (double b : spec.budget_minutes) budgets.emplace_back("minutes", b);
    budgets.emplace_back("final", 0.0);
    for (const auto& [kind, b] : budgets) {
      std::vector<double> scores, minutes;
      std::vector<bool> truth, decision;
      for (const json& r : res.results) {
        if (!arm_matches(r, arm) || !r["sweep_value"].is_null()) continue;
        if (label.empty()) label = arm_label(arm, r);
        for (const json& c : r["checkpoints"]) {
          if (c["kind"] != kind || c["budget"].get<double>() != b) continue;
          scores.push_back(c["estimate"]["opacity_area_mm2"].get<double>() + c["estimate"]["cataract_p"].get<double>() * 1e-6);
          truth.push_back(r["truth"]["cataract_present"].get<bool>());
          decision.push_back(c["estimate"]["cataract_present"].get<bool>());
          minutes.push_back(c["minutes"].get<double>());
        }
      }
      if (scores.empty()) continue;
      int tp = 0, fn = 0, tn = 0, fp = 0;
      for (std::size_t i = 0; i < truth.size(); ++i) {
        if (truth[i]) (decision[i] ? tp : fn)++;
        else (decision[i] ? fp : tn)++;
      }
      const double se = tp + fn ? static_cast<double>(tp) / (tp + fn) : std::nan("");
      const double sp = tn + fp ? static_cast<double>(tn) / (tn + fp) : std::nan("");
      const bool both = (tp + fn) > 0 && (tn + fp) > 0;
      const std::vector<RocPoint> curve = both ? roc_curve(scores, truth) : std::vector<RocPoint>{};
      const double auc = both ? roc_auc(curve) : std::nan("");
      const double mm = summarise(minutes).mean;
      csv.add({label, kind, CsvTable::num(b), CsvTable::num(mm), std::to_string(tp + fn), std::to_string(tn + fp), CsvTable::num(se),
               CsvTable::num(sp), CsvTable::num(auc)});
      if (kind != "final" && std::isfinite(se) && std::isfinite(sp)) {
        sens.x.push_back(mm); sens.y.push_back(se);
        spec_s.x.push_back(mm); spec_s.y.push_back(sp);
        if (se >= 0.95 && sp >= 0.95 && (!shortest || mm < *shortest)) shortest = mm;
      }
      if (kind == "final") {
        for (const RocPoint& p : curve) {
          roc.x.push_back(1.0 - p.specificity);
          roc.y.push_back(p.sensitivity);
        }
        if (std::isfinite(se) && std::isfinite(sp) && se >= 0.95 && sp >= 0.95 && !shortest) shortest = mm;
        out.push_back(ordered_json{{"arm", label}, {"final_sensitivity", std::isfinite(se) ? ordered_json(se) : ordered_json(nullptr)},
                                   {"final_specificity", std::isfinite(sp) ? ordered_json(sp) : ordered_json(nullptr)},
                                   {"final_auc", std::isfinite(auc) ? ordered_json(auc) : ordered_json(nullptr)},
                                   {"shortest_minutes_at_95_95", shortest ? ordered_json(*shortest) : ordered_json(nullptr)}});
      }
    }
    sens.label = label + ": sensitivity";
    spec_s.label = label + ": specificity";
    roc.label = label;
    if (!sens.x.empty()) {
      sens_chart.series.push_back(sens);
      sens_chart.series.push_back(spec_s);
    }
    if (!roc.x.empty()) roc_chart.series.push_back(roc);
  }
  CATRA_TRY(csv.write(dir + "/screening.csv", written));
  summary["screening"] = out;
  if (!sens_chart.series.empty()) CATRA_TRY(write_chart(sens_chart, dir + "/screening_sensitivity_specificity", written));
  if (!roc_chart.series.empty()) CATRA_TRY(write_chart(roc_chart, dir + "/screening_roc", written));
  return {};
}

// --- stability ------------------------------------------------------------

Status stability(const StudySpec& spec, const StudyResults& res, const std::string& dir,
                 std::vector<std::string>* written, ordered_json& summary) {
  const StabilitySweep& sw = *spec.sweep;
  CsvTable csv({"prototype_strategy", "parameter", "value", "sessions", "dice_median", "dice_q25", "dice_q75",
           "attenuation_mae_opaque_median", "cannot_answer_rate", "cannot_answer_sessions", "mean_minutes"});
  ordered_json out = ordered_json::array();
  Chart dice_chart, fail_chart;
  dice_chart.title = "Stability: opacity Dice across " + sw.parameter + " - " + spec.name;
  dice_chart.x_label = sw.parameter;
  dice_chart.y_label = "Dice of the opacity map (median, IQR band)";
  dice_chart.y_range = std::make_pair(0.0, 1.0);
  fail_chart.title = "Stability: sessions that said they could not answer, across " + sw.parameter + " - " + spec.name;
  fail_chart.x_label = sw.parameter;
  fail_chart.y_label = "share of sessions";
  fail_chart.y_range = std::make_pair(0.0, 1.0);
  for (const auto& arm : arms(spec)) {
    std::string label;
    Series dice, fail;
    for (double v : sw.values) {
      std::vector<double> d, a, mins;
      int cannot = 0;
      for (const json& r : res.results) {
        if (!arm_matches(r, arm) || r["sweep_value"].is_null() || r["sweep_value"].get<double>() != v) continue;
        if (label.empty()) label = arm_label(arm, r);
        const json& c = final_checkpoint(r);
        d.push_back(c["score"]["opacity_dice"].get<double>());
        const double x = get(c["score"], "attenuation_mae_opaque");
        if (std::isfinite(x)) a.push_back(x);
        mins.push_back(c["minutes"].get<double>());
        cannot += cannot_answer(c);
      }
      if (d.empty()) continue;
      const Summary sd = summarise(d), sa = summarise(a);
      const double rate = static_cast<double>(cannot) / d.size();
      csv.add({label, sw.parameter, CsvTable::num(v), std::to_string(sd.n), CsvTable::num(sd.median), CsvTable::num(sd.q25),
               CsvTable::num(sd.q75), sa.n ? CsvTable::num(sa.median) : "", CsvTable::num(rate), std::to_string(cannot),
               CsvTable::num(summarise(mins).mean)});
      dice.x.push_back(v); dice.y.push_back(sd.median); dice.y_low.push_back(sd.q25); dice.y_high.push_back(sd.q75);
      fail.x.push_back(v); fail.y.push_back(rate);
      out.push_back(ordered_json{{"arm", label}, {"value", v}, {"dice_median", sd.median},
                                 {"cannot_answer_rate", rate}, {"cannot_answer_sessions", cannot}, {"sessions", sd.n}});
    }
    dice.label = label;
    fail.label = label;
    if (!dice.x.empty()) {
      dice_chart.series.push_back(dice);
      fail_chart.series.push_back(fail);
    }
  }
  CATRA_TRY(csv.write(dir + "/stability.csv", written));
  summary["stability"] = ordered_json{{"parameter", sw.parameter}, {"rows", out}};
  if (!dice_chart.series.empty()) {
    CATRA_TRY(write_chart(dice_chart, dir + "/stability_dice", written));
    CATRA_TRY(write_chart(fail_chart, dir + "/stability_cannot_answer", written));
  }
  return {};
}

// --- paper replication ----------------------------------------------------

Status paper_replication(const StudySpec& spec, const StudyResults& res, const std::string& dir,
                         std::vector<std::string>* written, ordered_json& summary) {
  (void)spec;
  // Attenuation accuracy: estimated - true attenuation, in percent, over every
  // truly opaque spot the session measured (the paper compares each estimated
  // spot with a photograph through it).
  std::vector<double> att_err;
  int rounds = 0;
  // Repeatability between repetitions 0 and 1 of the same person and arm, cell by cell.
  std::map<std::string, std::map<std::pair<int, int>, std::pair<json, json>>> pairs;
  int healthy = 0, healthy_fp = 0;
  std::vector<double> scratch_est, scratch_true, scratch_nominal;
  for (const json& r : res.results) {
    if (!r["sweep_value"].is_null()) continue;
    ++rounds;
    for (const json& c : r["opaque_cells"]) {
      if (c["a_est"].is_number() && c["p_opaque"].get<double>() >= 0.5) {
        att_err.push_back(100.0 * (c["a_est"].get<double>() - c["a_true"].get<double>()));
      }
      if (r["repetition"].get<int>() <= 1) {
        const std::string key = r["member"].get<std::string>() + "|" + r["prototype"].get<std::string>() + "|" + r["strategy"].get<std::string>();
        auto& slot = pairs[key][{c["i"].get<int>(), c["j"].get<int>()}];
        (r["repetition"].get<int>() == 0 ? slot.first : slot.second) = c;
      }
    }
    const json& fin = final_checkpoint(r);
    if (!r["truth"]["cataract_present"].get<bool>()) {
      ++healthy;
      healthy_fp += fin["estimate"]["cataract_present"].get<bool>();
    }
    if (r.contains("scratch_length_mm") && r["scratch_length_mm"].get<double>() > 0.0) {
      const double len = r["scratch_length_mm"].get<double>();
      scratch_est.push_back(fin["estimate"]["opacity_area_mm2"].get<double>() / len);
      scratch_true.push_back(r["truth"]["opacity_area_mm2"].get<double>() / len);
      scratch_nominal.push_back(r["scratch_width_mm"].get<double>());
    }
  }
  std::vector<double> contrast_diff, beta_diff;
  for (const auto& [key, cells] : pairs) {
    for (const auto& [ij, pr] : cells) {
      if (pr.first.is_null() || pr.second.is_null()) continue;
      if (pr.first["contrast_est"].is_number() && pr.second["contrast_est"].is_number()) {
        contrast_diff.push_back(std::abs(pr.first["contrast_est"].get<double>() - pr.second["contrast_est"].get<double>()));
      }
      if (pr.first["beta_est"].is_number() && pr.second["beta_est"].is_number() &&
          pr.first["p_opaque"].get<double>() >= 0.5 && pr.second["p_opaque"].get<double>() >= 0.5) {
        beta_diff.push_back(pr.first["beta_est"].get<double>() - pr.second["beta_est"].get<double>());
      }
    }
  }
  const Summary a = summarise(att_err), c = summarise(contrast_diff), b = summarise(beta_diff);
  const Summary se = summarise(scratch_est), st = summarise(scratch_true), sn = summarise(scratch_nominal);
  CsvTable csv({"figure", "paper", "simulated", "n_simulated", "note"});
  auto ms = [](const Summary& s, double scale = 1.0) {
    return s.n ? CsvTable::num(s.mean * scale) + " +- " + CsvTable::num(s.sd * scale) : std::string("-");
  };
  csv.add({"attenuation accuracy (estimated - true, %)", "1.03 +- 4.20 over 289 spots in 7 rounds", ms(a),
           std::to_string(a.n) + " spots in " + std::to_string(rounds) + " sessions",
           "the paper compares against photographs through diffusers; here against the truth maps"});
  csv.add({"contrast repeatability (|difference| between two sessions)", "0.03 +- 0.03 over 116 measurements", ms(c),
           std::to_string(c.n), "cells measured in both of the first two repetitions"});
  csv.add({"PSF repeatability (beta difference between two sessions)", "0.03 +- 0.13 over 128 points", ms(b),
           std::to_string(b.n), "opaque cells measured in both of the first two repetitions"});
  csv.add({"healthy eyes with a false positive", "0 of 14", std::to_string(healthy_fp) + " of " + std::to_string(healthy),
           std::to_string(healthy), "sessions on eyes without a true opacity"});
  csv.add({"contact-lens scratch width (mm)", "0.5 estimated at 0.57",
           sn.n ? CsvTable::num(sn.mean) + " estimated at " + CsvTable::num(se.mean) + " (truth map: " + CsvTable::num(st.mean) + ")" : "-",
           std::to_string(se.n), "width = opacity area / scratch length"});
  CATRA_TRY(csv.write(dir + "/paper_replication.csv", written));
  auto js = [](const Summary& s) {
    return s.n ? ordered_json{{"mean", s.mean}, {"sd", s.sd}, {"n", s.n}} : ordered_json(nullptr);
  };
  summary["paper_replication"] = ordered_json{{"attenuation_error_percent", js(a)}, {"contrast_repeatability", js(c)},
                                              {"psf_beta_repeatability", js(b)},
                                              {"healthy_false_positives", healthy_fp}, {"healthy_sessions", healthy},
                                              {"scratch_width_estimated_mm", js(se)}, {"scratch_width_nominal_mm", js(sn)}};
  return {};
}

}  // namespace

Status write_analyses(const StudySpec& spec, const StudyResults& res, const std::string& dir,
                      std::vector<std::string>* written, ordered_json* summary_out) {
  ordered_json summary;
  summary["study"] = spec.name;
  summary["description"] = spec.description;
  summary["seed"] = spec.seed;
  summary["sessions"] = res.results.size();
  CATRA_TRY(write_sessions_csv(spec, res, dir, written));
  if (spec.analyses.count(Analysis::kSpeedAccuracy)) CATRA_TRY(speed_accuracy(spec, res, dir, written, summary));
  if (spec.analyses.count(Analysis::kRepeatability)) CATRA_TRY(repeatability_analysis(spec, res, dir, written, summary));
  if (spec.analyses.count(Analysis::kScreening)) CATRA_TRY(screening(spec, res, dir, written, summary));
  if (spec.analyses.count(Analysis::kStability)) CATRA_TRY(stability(spec, res, dir, written, summary));
  if (spec.analyses.count(Analysis::kPaperReplication)) CATRA_TRY(paper_replication(spec, res, dir, written, summary));
  CATRA_TRY(write_file_atomically(dir + "/summary.json", summary.dump(2) + "\n"));
  if (written) written->push_back(dir + "/summary.json");
  if (summary_out) *summary_out = summary;
  return {};
}

Status write_session_repeatability(const std::vector<std::string>& session_dirs, const std::string& out_dir,
                                   std::vector<std::string>* written, ordered_json* summary_out) {
  // Sessions grouped by (eye, prototype, strategy); the eye names the subject.
  std::map<std::string, std::map<std::string, std::vector<json>>> arms_map;
  for (const std::string& d : session_dirs) {
    auto m = read_maps_file(d + "/maps.json");
    if (!m.ok()) return Error{"--sessions: " + m.error().message};
    const MapSet& maps = m.value();
    // The subject the session names (--subject), else its eye.
    arms_map[maps.prototype + " / " + maps.strategy][maps.subject.empty() ? maps.eye : maps.subject].push_back(
        estimate_summary(maps));
  }
  CsvTable csv = repeatability_csv();
  ordered_json out = ordered_json::array();
  for (const auto& [arm, by_subject] : arms_map) CATRA_TRY(repeatability_table(arm, by_subject, csv, out, nullptr));
  std::error_code ec;
  std::filesystem::create_directories(out_dir, ec);
  if (ec) return Error{"--out " + out_dir + ": cannot create the folder: " + ec.message()};
  CATRA_TRY(csv.write(out_dir + "/repeatability.csv", written));
  ordered_json summary{{"sessions", session_dirs.size()}, {"repeatability", out}};
  CATRA_TRY(write_file_atomically(out_dir + "/summary.json", summary.dump(2) + "\n"));
  if (written) written->push_back(out_dir + "/summary.json");
  if (summary_out) *summary_out = summary;
  return {};
}

}  // namespace catra
