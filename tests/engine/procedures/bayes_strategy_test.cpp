// Strategy `bayes`: accuracy per response against the paper's method on the
// example eyes (fixed seeds, so the figures are exact), the healthy and
// screening stops, honesty on a uniform cataract, no PSF questions on a clear
// lens, and a strategy that is a function of its trials (resume).
#include <gtest/gtest.h>

#include "display/layout/direct_display.h"
#include "engine/maps/score.h"
#include "engine/procedures/strategy.h"
#include "observers/standard_observer.h"
#include "observers/truth_maps.h"
#include "tests/test_support.h"

namespace catra {
namespace {

struct BayesRun {
  MapSet maps;
  Score score;
  std::vector<Trial> trials;
};

SessionOptions bayes_options(const Prototype& proto, std::uint64_t seed = 1) {
  SessionOptions o;
  o.strategy = "bayes";
  o.seed = seed;
  o.maps = measurable_maps(proto);
  return o;
}

BayesRun run(const Eye& eye, const std::string& prototype, SessionOptions o, int max_trials) {
  const Prototype proto = *builtin_prototype(prototype);
  auto s = make_strategy(proto, o);
  EXPECT_TRUE(s.ok());
  DirectDisplay display(proto);
  StandardObserver observer(eye, proto, o.seed);
  BayesRun r;
  while (static_cast<int>(r.trials.size()) < max_trials) {
    auto stim = s.value()->next();
    if (!stim) break;
    Trial t;
    t.index = static_cast<int>(r.trials.size());
    t.presented = display.present(*stim);
    t.response = observer.respond(t.presented, t.index);
    t.session_time_s = observer.session_time_s();
    s.value()->tell(t);
    r.trials.push_back(t);
  }
  r.maps = s.value()->maps();
  r.score = score_maps(r.maps, truth_maps(eye, proto));
  return r;
}

BayesRun run(const std::string& eye_name, const std::string& prototype, SessionOptions o, int max_trials = 100000) {
  auto eye = load_eye_file(test::eye_path(eye_name));
  EXPECT_TRUE(eye.ok());
  return run(eye.value(), prototype, std::move(o), max_trials);
}

BayesRun run(const std::string& eye_name, const std::string& prototype) {
  return run(eye_name, prototype, bayes_options(*builtin_prototype(prototype)));
}

// The maps of a fresh strategy told `trials` without planning them (what a
// resumed or replayed session rebuilds).
MapSet told_only(const Prototype& proto, const SessionOptions& o, const std::vector<Trial>& trials) {
  auto fresh = make_strategy(proto, o);
  EXPECT_TRUE(fresh.ok());
  for (const Trial& t : trials) fresh.value()->tell(t);
  return fresh.value()->maps();
}

void expect_same_field_maps(const MapSet& m, const MapSet& a) {
  ASSERT_EQ(m.cells.size(), a.cells.size());
  for (std::size_t k = 0; k < m.cells.size(); ++k) {
    EXPECT_EQ(m.cells[k].p_opaque, a.cells[k].p_opaque);
    EXPECT_EQ(m.cells[k].attenuation->mean, a.cells[k].attenuation->mean);
  }
}

int count(const BayesRun& r, Task task) {
  int n = 0;
  for (const Trial& t : r.trials) n += t.presented.stimulus.task == task;
  return n;
}

TEST(BayesStrategy, ReachesThePapersAccuracyInAQuarterOfItsResponses) {
  // The paper's method alongside, same eye, prototype and seed: bayes needs
  // at most a quarter of its responses for at least its Dice and at most its
  // attenuation error over the opacity (issue 11's goal, on an example eye:
  // in-sample).
  const Prototype proto = *builtin_prototype("phone");
  SessionOptions po = bayes_options(proto);
  po.strategy = "paper";
  const BayesRun p = run("e2-nuclear", "phone", po);
  const BayesRun b = run("e2-nuclear", "phone");
  EXPECT_EQ(b.maps.strategy, "bayes");
  EXPECT_LE(b.trials.size(), p.trials.size() / 4);
  EXPECT_GE(b.score.opacity_dice, p.score.opacity_dice);
  EXPECT_LE(*b.score.attenuation_mae_opaque, *p.score.attenuation_mae_opaque);
  // Calibrated: the 90% intervals hold the truth in 85-95% of cells (+-5%).
  EXPECT_GT(b.score.attenuation_coverage90, 0.80);
  EXPECT_LT(b.score.attenuation_coverage90, 1.0);
  EXPECT_TRUE(b.maps.summary.cataract_decision);
  EXPECT_GE(b.maps.summary.cataract_p, 0.95);
  // Pinhole mask: no PSF or contrast questions, no such maps.
  EXPECT_EQ(count(b, Task::kPsf) + count(b, Task::kContrast), 0);
  for (const CellMaps& c : b.maps.cells) EXPECT_FALSE(c.psf_beta.has_value());
}

TEST(BayesStrategy, AHealthyEyeEndsWithNoOpacityFirmlyBelieved) {
  // On the dual LCD (seed 1: 348 responses, seeds 1-8: 106 to 348; the
  // phone's finer lattice takes far longer, see the closing note of issue 5). A clear lens asks no PSF
  // questions.
  const BayesRun d = run("e1-healthy", "dual_lcd");
  EXPECT_FALSE(d.maps.summary.cataract_decision);
  EXPECT_LE(d.maps.summary.cataract_p, 0.05);
  EXPECT_EQ(d.score.opacity_dice, 1.0);
  EXPECT_LT(static_cast<int>(d.trials.size()), 400);
  EXPECT_EQ(count(d, Task::kPsf), 0);
}

TEST(BayesStrategy, ScreeningStopsOnceCataractPresentIsDecided) {
  const Prototype proto = *builtin_prototype("phone");
  SessionOptions o = bayes_options(proto);
  o.screen = true;
  const BayesRun s = run("e2-nuclear", "phone", o);
  const BayesRun full = run("e2-nuclear", "phone");
  EXPECT_TRUE(s.maps.summary.cataract_decision);
  EXPECT_GE(s.maps.summary.cataract_p, 0.95);
  EXPECT_LT(s.trials.size(), full.trials.size());
  EXPECT_LT(static_cast<int>(s.trials.size()), 60);
}

TEST(BayesStrategy, SaysSoWhenThereIsNoClearReference) {
  const BayesRun u = run("e6-uniform", "phone");
  bool warned = false;
  for (const std::string& w : u.maps.summary.warnings) warned |= w.find("no clear reference") != std::string::npos;
  EXPECT_TRUE(warned);
  EXPECT_GT(u.score.opacity_dice, 0.9);
}

TEST(BayesStrategy, MeasuresPsfAndContrastOnlyWhereTheLensIsOpaque) {
  const BayesRun d = run("e4-psc", "dual_lcd");
  EXPECT_GT(count(d, Task::kPsf), 0);
  // What the design promises, exactly: a PSF question goes only to a cell
  // believed opaque (P >= 0.5) when it is asked. Replayed into a fresh
  // strategy, whose maps are read just before each PSF trial is told.
  const Prototype proto = *builtin_prototype("dual_lcd");
  auto replay = make_strategy(proto, bayes_options(proto));
  ASSERT_TRUE(replay.ok());
  int psf = 0;
  for (const Trial& t : d.trials) {
    ASSERT_TRUE(replay.value()->next().has_value());
    if (t.presented.stimulus.task == Task::kPsf) {
      ++psf;
      const MapSet now = replay.value()->maps();
      bool found = false;
      for (const CellMaps& c : now.cells) {
        if (c.cell != t.presented.stimulus.cell) continue;
        found = true;
        EXPECT_GE(c.p_opaque, 0.5) << "PSF trial " << t.index << " at a cell believed clear";
      }
      EXPECT_TRUE(found) << "PSF trial " << t.index << " outside the maps";
    }
    replay.value()->tell(t);
  }
  EXPECT_EQ(psf, count(d, Task::kPsf));
  EXPECT_GT(d.score.opacity_dice, 0.9);
  ASSERT_TRUE(d.score.beta_mae_opaque.has_value());
  EXPECT_LT(*d.score.beta_mae_opaque, 0.15);
}

TEST(BayesStrategy, StrategyIsAFunctionOfItsTrials) {
  // Replaying the trials into a fresh strategy rebuilds it: same next question, same maps.
  const Prototype proto = *builtin_prototype("dual_lcd");
  const SessionOptions o = bayes_options(proto, 5);
  const BayesRun a = run("e5-scratch", "dual_lcd", o, 80);
  auto fresh = make_strategy(proto, o);
  ASSERT_TRUE(fresh.ok());
  for (const Trial& t : a.trials) {
    auto asked = fresh.value()->next();
    ASSERT_TRUE(asked.has_value());
    EXPECT_EQ(asked->task, t.presented.stimulus.task);
    EXPECT_EQ(asked->cell, t.presented.stimulus.cell);
    fresh.value()->tell(t);
  }
  const MapSet m = fresh.value()->maps();
  ASSERT_EQ(m.cells.size(), a.maps.cells.size());
  for (std::size_t k = 0; k < m.cells.size(); ++k) {
    EXPECT_EQ(m.cells[k].p_opaque, a.maps.cells[k].p_opaque);
    EXPECT_EQ(m.cells[k].attenuation->mean, a.maps.cells[k].attenuation->mean);
  }
  EXPECT_EQ(m.summary.cataract_p, a.maps.summary.cataract_p);
}

TEST(BayesStrategy, EachTrialNamesItsMeasurementSoTellNeedsNoPlan) {
  // Told its trials without ever being asked for a question, a fresh strategy
  // gives the same maps: a contrast trial says whether it measures the clear
  // lens or its cell, and nothing planned but unanswered reaches the maps.
  const Prototype proto = *builtin_prototype("dual_lcd");
  const SessionOptions o = bayes_options(proto);
  const BayesRun a = run("e3-cortical", "dual_lcd", o);  // halos wider than the fovea: contrast at cells
  int clear_lens = 0, cell = 0;
  for (const Trial& t : a.trials) {
    if (t.presented.stimulus.task != Task::kContrast) continue;
    EXPECT_NE(t.presented.stimulus.contrast_target, ContrastTarget::kUnstated);
    clear_lens += t.presented.stimulus.contrast_target == ContrastTarget::kClearLens;
    cell += t.presented.stimulus.contrast_target == ContrastTarget::kCell;
  }
  ASSERT_GT(clear_lens, 0);
  ASSERT_GT(cell, 0);
  const MapSet m = told_only(proto, o, a.trials);
  expect_same_field_maps(m, a.maps);
  ASSERT_EQ(m.cells.size(), a.maps.cells.size());
  for (std::size_t k = 0; k < m.cells.size(); ++k) {
    EXPECT_EQ(m.cells[k].psf_beta->mean, a.maps.cells[k].psf_beta->mean);
    EXPECT_EQ(m.cells[k].contrast_threshold->mean, a.maps.cells[k].contrast_threshold->mean);
  }
}

TEST(BayesStrategy, TheAlternativesRunAndTheBadOnesAreRefused) {
  const Prototype proto = *builtin_prototype("phone");
  SessionOptions o = bayes_options(proto);
  o.bayes.prior = BayesPrior::kStationary;
  o.bayes.inference = BayesInference::kLinearised;
  const BayesRun alt = run("e4-psc", "phone", o, 150);
  EXPECT_EQ(alt.maps.cells.size(), run("e4-psc", "phone", bayes_options(proto), 30).maps.cells.size());
  o.bayes.prior = BayesPrior::kDensity;
  o.bayes.inference = BayesInference::kQuadrature;
  const BayesRun density = run("e4-psc", "phone", o, 150);
  EXPECT_EQ(density.maps.cells.size(), alt.maps.cells.size());
  EXPECT_GT(density.score.opacity_dice, 0.8);
  // The names, parsed at the edges; an unknown one names the field.
  EXPECT_EQ(parse_bayes_prior("stationary").value(), BayesPrior::kStationary);
  EXPECT_EQ(parse_bayes_prior("density").value(), BayesPrior::kDensity);
  EXPECT_STREQ(bayes_prior_name(BayesPrior::kDensity), "density");
  EXPECT_EQ(parse_bayes_inference("linearised").value(), BayesInference::kLinearised);
  EXPECT_STREQ(bayes_prior_name(BayesPrior::kSparse), "sparse");
  EXPECT_STREQ(bayes_inference_name(BayesInference::kQuadrature), "quadrature");
  auto bad = parse_bayes_prior("flat");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message.find("bayes prior"), std::string::npos);
  EXPECT_NE(parse_bayes_inference("magic").error().message.find("bayes inference"), std::string::npos);
  // Targets: NAME=VALUE, known names, values in (0, 1).
  o = bayes_options(proto);
  ASSERT_TRUE(parse_targets("attenuation=0.03,opacity=0.1", o.bayes).ok());
  EXPECT_EQ(o.bayes.target_attenuation_sd, 0.03);
  EXPECT_EQ(o.bayes.target_misclassified_share, 0.1);
  EXPECT_NE(parse_targets("size=2", o.bayes).error().message.find("unknown map \"size\""), std::string::npos);
  EXPECT_NE(parse_targets("attenuation", o.bayes).error().message.find("NAME=VALUE"), std::string::npos);
  EXPECT_NE(parse_targets("attenuation=x", o.bayes).error().message.find("not a number"), std::string::npos);
  o.bayes.target_attenuation_sd = 2.0;
  EXPECT_NE(o.validate(proto).error().message.find("--targets: attenuation: must be in (0, 1)"), std::string::npos);
  EXPECT_FALSE(o.validate(proto).ok());
}

}  // namespace
}  // namespace catra

namespace catra {
namespace {

TEST(BayesStrategy, AUniformCataractIsNeverScreenedClear) {
  // Issue 11: with --screen, e6-uniform (45% of the light lost everywhere)
  // ended "clear" with P = 0.009 after 34 answers, because equal brightness
  // everywhere read as no opacity. A uniform cataract is its own hypothesis
  // now, and the scans' fading decides it.
  SessionOptions o = bayes_options(*builtin_prototype("phone"));
  o.screen = true;
  const BayesRun u = run("e6-uniform", "phone", o);
  EXPECT_TRUE(u.maps.summary.cataract_decision);
  EXPECT_GE(u.maps.summary.cataract_p, 0.95);
  EXPECT_EQ(u.maps.stop_reason, "cataract_present decided: present");
}

TEST(BayesStrategy, ACutShortScreeningSaysRefer) {
  // After the pupil and a handful of answers nothing is decided at 95%: the
  // outcome the session runner reports then is "refer", not "clear".
  SessionOptions o = bayes_options(*builtin_prototype("phone"));
  o.screen = true;
  const BayesRun b = run("e1-healthy", "phone", o, 20);
  EXPECT_GT(b.maps.summary.cataract_p, 0.05);
  EXPECT_LT(b.maps.summary.cataract_p, 0.95);
  EXPECT_STREQ(cataract_outcome_for(b.maps.summary.cataract_p), "refer");
  EXPECT_TRUE(b.maps.stop_reason.empty());  // the strategy did not stop itself
}

TEST(BayesStrategy, TheDefaultEyeHasBothOpacitiesFound) {
  // Issue 11: the quick start's eye (a nuclear opacity and a cortical spoke
  // from the lower-left edge) ended after 442 answers with the spoke missing
  // (Dice 0.79, attenuation error 0.19 over the opaque cells). The session
  // may end "done" only when no opacity of 3 cells is left unfound at 95%.
  auto eye = parse_eye_toml(default_eye_toml(), "built-in default eye", ".");
  ASSERT_TRUE(eye.ok());
  const BayesRun r = run(eye.value(), "phone", bayes_options(*builtin_prototype("phone")), 100000);
  EXPECT_GE(r.score.opacity_dice, 0.9);
  EXPECT_LE(*r.score.attenuation_mae_opaque, 0.05);
  EXPECT_LT(r.trials.size(), 4000u);  // ended by its own rule, not the cap
  EXPECT_FALSE(r.maps.stop_reason.empty());
}

}  // namespace
}  // namespace catra

namespace catra {
namespace {

TEST(BayesStrategy, ADriftingEyeIsModelledFromItsRealignmentsAlone) {
  // e7 drifts (0.1 mm per sqrt(minute)): the strategy learns the drift from
  // the realignments its trials record, says so, and a strategy told the
  // same trials without planning them has the same maps (the drift state is
  // a function of the trials).
  const Prototype proto = *builtin_prototype("phone");
  const SessionOptions o = bayes_options(proto, 3);
  const BayesRun a = run("e7-spots-tired", "phone", o, 120);
  int realigned = 0;
  for (const Trial& t : a.trials) realigned += t.response.realigned;
  ASSERT_GT(realigned, 0);
  bool said = false;
  for (const std::string& w : a.maps.summary.warnings) said = said || w.find("the eye drifted") != std::string::npos;
  EXPECT_TRUE(said);
  expect_same_field_maps(told_only(proto, o, a.trials), a.maps);
}

}  // namespace
}  // namespace catra

namespace catra {
namespace {

// A session of e3-cortical on the phone with the person's lapse rate set
// and a catch trial every 10 answers, cut at `max_trials`.
BayesRun reliability_run(double lapse_rate, int max_trials = 700) {
  auto eye = load_eye_file(test::eye_path("e3-cortical"));
  EXPECT_TRUE(eye.ok());
  eye.value().observer.lapse_rate = lapse_rate;
  SessionOptions o = bayes_options(*builtin_prototype("phone"), 4);
  o.bayes.catch_every = 10;
  return run(eye.value(), "phone", o, max_trials);
}

// The catches of a reliability_run: one in ten scan and brightness answers,
// the two kinds in turn, each named in the log and counted in the maps'
// reliability. Returns how many were shown.
int expect_catches_as_planned(const BayesRun& run) {
  EXPECT_TRUE(run.maps.reliability.has_value());
  if (!run.maps.reliability) return 0;
  const Reliability& r = *run.maps.reliability;
  int catches = 0, field = 0;
  for (const Trial& t : run.trials) {
    catches += t.presented.stimulus.catch_trial;
    field += t.presented.stimulus.task == Task::kScan || t.presented.stimulus.task == Task::kBrightness;
  }
  EXPECT_EQ(catches, r.catch_fp_shown + r.catch_fn_shown);
  EXPECT_EQ(catches, field / 10);
  EXPECT_LE(std::abs(r.catch_fp_shown - r.catch_fn_shown), 1);
  return catches;
}

// The reliability counts are a function of the trials: a strategy told a
// reliability_run's trials without planning them has the same.
void expect_reliability_replays(const BayesRun& run) {
  ASSERT_TRUE(run.maps.reliability.has_value());
  const Reliability& r = *run.maps.reliability;
  const Prototype proto = *builtin_prototype("phone");
  SessionOptions o = bayes_options(proto, 4);
  o.bayes.catch_every = 10;
  const MapSet m = told_only(proto, o, run.trials);
  ASSERT_TRUE(m.reliability.has_value());
  EXPECT_EQ(m.reliability->catch_fp_failed, r.catch_fp_failed);
  EXPECT_EQ(m.reliability->catch_fn_failed, r.catch_fn_failed);
  EXPECT_EQ(m.reliability->contradicted, r.contradicted);
  EXPECT_DOUBLE_EQ(m.reliability->expected_contradicted, r.expected_contradicted);
}

// What a catch trial is, checked on the first 120 answers of a careless
// person: catches are shown as planned and counted, and the counts are a
// function of the trials. The whole-session test below adds the rates (a
// careful person fails none, a careless one a fifth), which need ~130
// catches; this one is the catch trials' code path in a tenth of the time,
// so that the sanitizer stage runs it (tests/slow_tests.txt).
TEST(BayesStrategy, CatchTrialsAreShownCountedAndReplayed) {
  const BayesRun r = reliability_run(0.4, 120);
  ASSERT_TRUE(r.maps.reliability.has_value());
  EXPECT_GE(expect_catches_as_planned(r), 5);
  const Reliability& rel = *r.maps.reliability;
  EXPECT_LE(rel.catch_fp_failed, rel.catch_fp_shown);
  EXPECT_LE(rel.catch_fn_failed, rel.catch_fn_shown);
  expect_reliability_replays(r);
}

bool warns_unreliable(const MapSet& m) {
  for (const std::string& w : m.summary.warnings) {
    if (w.find("less reliable than the likelihood assumes") != std::string::npos) return true;
    if (w.find("unreliable answers") != std::string::npos) return true;
  }
  return false;
}

TEST(BayesStrategy, CatchTrialsMeasureThePersonsReliability) {
  const BayesRun careful = reliability_run(0.0);
  const BayesRun careless = reliability_run(0.4);
  for (const BayesRun* run : {&careful, &careless}) {
    ASSERT_TRUE(run->maps.reliability.has_value());
    const Reliability& r = *run->maps.reliability;
    expect_catches_as_planned(*run);
    EXPECT_LE(r.contradicted, r.confident);
    EXPECT_LE(r.scan_false_faded, r.scan_confident_clear);
    EXPECT_LE(r.scan_false_clear, r.scan_confident_faded);
  }
  // A careful person fails no catch (a beam beyond the pupil's edge is
  // blocked, one at a clear cell does not fade: the model gives both at
  // 1 - 1e-4 or closer); one who answers at random 40% of the time fails
  // 20% of them: about 130 catches, SD 0.035, tolerance 3 SDs.
  const Reliability& a = *careful.maps.reliability;
  EXPECT_EQ(a.catch_fp_failed + a.catch_fn_failed, 0);
  EXPECT_FALSE(warns_unreliable(careful.maps));
  const Reliability& b = *careless.maps.reliability;
  const double failed = static_cast<double>(b.catch_fp_failed + b.catch_fn_failed) / (b.catch_fp_shown + b.catch_fn_shown);
  EXPECT_NEAR(failed, 0.2, 3 * std::sqrt(0.2 * 0.8 / (b.catch_fp_shown + b.catch_fn_shown)));
  EXPECT_TRUE(warns_unreliable(careless.maps));

  expect_reliability_replays(careless);
}

}  // namespace
}  // namespace catra
