// Strategy bayes's stopping rules (engine/procedures/bayes_stopping.h), each
// at the edges of its condition, and their order.
#include <gtest/gtest.h>

#include "engine/procedures/bayes_stopping.h"

namespace catra {
namespace {

// An undecided state: some opacity believed, the miss check not yet run.
BayesStopState undecided() {
  BayesStopState s;
  s.field_answers = 100;
  s.pi0 = 0.3, s.pi1 = 0.6, s.pi2 = 0.1;
  s.p_max = 0.5;
  s.e_opaque = 20.0;
  return s;
}

// Decided present, the miss check passed.
BayesStopState present() {
  BayesStopState s = undecided();
  s.pi0 = 0.0, s.pi1 = 0.98, s.pi2 = 0.02;
  s.p_max = 0.99;
  s.p_large = 0.99;
  s.miss_checked = true;
  s.p_missed = 0.01;
  return s;
}

TEST(BayesStopping, ClearNeedsTheCoveringAndTheHypothesesOrAFreshMonteCarlo) {
  BayesStopState s = undecided();
  s.covered_share = 1.0;
  s.scans = kMinScansForClear;
  EXPECT_FALSE(decided_clear(s));
  s.pi0 = 0.96, s.pi1 = 0.035, s.pi2 = 0.005;
  EXPECT_TRUE(decided_clear(s));  // pi1 + pi2 <= 0.05
  s.scans = kMinScansForClear - 1;  // too few scans to rule out a uniform cataract
  EXPECT_FALSE(decided_clear(s));
  s.scans = kMinScansForClear;
  s.covered_share = kMinCoveredShare - 0.001;  // not looked everywhere: no verdict
  EXPECT_FALSE(decided_clear(s));
  // H1 still likely, but no opacity of the protected size in its fields: the
  // Monte Carlo at this answer decides.
  s = undecided();
  s.covered_share = kMinCoveredShare;
  s.scans = kMinScansForClear;
  s.pi0 = 0.0, s.pi1 = 0.99, s.pi2 = 0.0;
  s.p_large = 0.04;
  EXPECT_FALSE(decided_clear(s));  // the Monte Carlo is from an earlier answer
  s.p_large_fresh = true;
  EXPECT_TRUE(decided_clear(s));
  s.p_large = 0.2;
  EXPECT_FALSE(decided_clear(s));
  // A single node believed opaque (p_max) is under the protected area: it
  // does not hold the verdict back.
  s.p_large = 0.04;
  s.p_max = 0.6;
  EXPECT_TRUE(decided_clear(s));
  s.pi2 = 0.02, s.pi1 = 0.97;  // 0.02 + 0.97 * 0.04 > 0.05
  EXPECT_FALSE(decided_clear(s));
}

TEST(BayesStopping, PresentOnlyWhenScreeningAt95PercentOnAFreshMonteCarlo) {
  BayesStopState s = present();
  s.p_large = 0.99;
  s.p_large_fresh = true;
  EXPECT_FALSE(decided_present(s));  // not screening
  s.screen = true;
  EXPECT_TRUE(decided_present(s));
  EXPECT_NEAR(s.p_cataract(), 0.02 + 0.98 * 0.99, 1e-12);
  s.p_large_fresh = false;
  EXPECT_FALSE(decided_present(s));
  s.p_large_fresh = true;
  s.p_large = 0.9;  // 0.02 + 0.98 * 0.9 < 0.95
  EXPECT_FALSE(decided_present(s));
  // Before any Monte Carlo, P reads the single node's P and decides nothing.
  s.p_large.reset();
  s.p_large_fresh = false;
  EXPECT_NEAR(s.p_cataract(), 0.02 + 0.98 * 0.99, 1e-12);
  EXPECT_FALSE(decided_present(s));
}

TEST(BayesStopping, DoneNeedsNothingLeftUnfound) {
  BayesStopState s = present();
  s.targets_met = true;
  EXPECT_TRUE(targets_met(s));
  s.p_missed = 0.06;
  EXPECT_FALSE(targets_met(s));
  EXPECT_FALSE(nothing_worth_asking(s));
  s.p_missed = 0.01;
  s.miss_checked = false;
  EXPECT_FALSE(targets_met(s));
  s.miss_checked = true;
  s.targets_met = false;
  s.best_score = 0.01;
  EXPECT_TRUE(nothing_worth_asking(s));
  s.best_score = 0.03;
  EXPECT_FALSE(nothing_worth_asking(s));
}

TEST(BayesStopping, AStalledMissRuleEndsTheSessionOnlyWithNothingElseLeft) {
  BayesStopState s = present();
  s.p_missed = 0.2;
  s.answers_since_p_missed_fell = 249;
  s.targets_met = true;
  EXPECT_FALSE(miss_risk_stalled(s));
  s.answers_since_p_missed_fell = 250;
  EXPECT_TRUE(miss_risk_stalled(s));
  s.targets_met = false;
  s.best_score = 0.5;  // still worth asking
  EXPECT_FALSE(miss_risk_stalled(s));
  s.best_score = 0.0;
  EXPECT_TRUE(miss_risk_stalled(s));
  s.p_missed = 0.01;  // nothing left unfound: not a stall
  EXPECT_FALSE(miss_risk_stalled(s));
}

TEST(BayesStopping, TheFirstRuleThatHoldsNamesTheReason) {
  BayesStopState s = undecided();
  EXPECT_FALSE(first_stop(rules_before_scoring(), s));
  s.field_answers = kMaxFieldResponses;
  EXPECT_EQ(first_stop(rules_before_scoring(), s), "response cap");
  // Clear comes before the cap, and says so in screening's words there.
  s.pi0 = 0.99, s.pi1 = 0.01, s.pi2 = 0.0;
  s.covered_share = 1.0;
  s.scans = kMinScansForClear;
  EXPECT_EQ(first_stop(rules_before_scoring(), s), "no opacity at 95%");
  s.screen = true;
  EXPECT_EQ(first_stop(rules_before_scoring(), s), "cataract_present decided: clear");
  s = present();
  s.screen = true;
  s.p_large = 0.99, s.p_large_fresh = true;
  EXPECT_EQ(first_stop(rules_before_scoring(), s), "cataract_present decided: present");
  s = present();
  s.p_large = 0.99;
  s.targets_met = true;
  s.best_score = 0.0;
  EXPECT_EQ(first_stop(rules_after_scoring(), s), "targets met");
  s.targets_met = false;
  EXPECT_EQ(first_stop(rules_after_scoring(), s), "nothing left worth asking");
  s.p_missed = 0.3;
  s.answers_since_p_missed_fell = 300;
  EXPECT_EQ(first_stop(rules_after_scoring(), s), "unfound-opacity risk no longer falls");
  // Every rule has a name.
  for (auto rules : {rules_before_scoring(), rules_after_scoring()}) {
    for (const BayesStopRule& r : rules) EXPECT_GT(std::string(r.name).size(), 0u);
  }
}

}  // namespace
}  // namespace catra
