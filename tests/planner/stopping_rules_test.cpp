// Stopping rules: each stops when its condition holds and says why.
#include <gtest/gtest.h>

#include "planner/stopping_rules.h"

namespace catra::planner {
namespace {

GridPosterior posterior() {
  auto f = std::move(make_psychometric("weibull_db")).value();
  GridSpec s;
  std::vector<double> v;
  for (int t = -40; t <= 0; ++t) v.push_back(t);
  s.parameters = {{"threshold", v}, {"slope", {3.5}}, {"lower_asymptote", {0.5}}, {"lapse_rate", {0.02}}};
  s.stimuli = {{"intensity", v}};
  s.outcomes = {"correct", "incorrect"};
  return std::move(GridPosterior::create(*f, s)).value();
}

void answer(GridPosterior& q, int n, int outcome) {
  for (int i = 0; i < n; ++i) q.update_index(q.next().index, outcome);
}

TEST(StoppingRules, ResponseBudget) {
  GridPosterior q = posterior();
  auto rule = stop_after_responses(3);
  answer(q, 2, 0);
  EXPECT_FALSE(rule->should_stop(q));
  answer(q, 1, 1);
  ASSERT_TRUE(rule->should_stop(q));
  EXPECT_EQ(*rule->should_stop(q), "response budget of 3 reached");
}

TEST(StoppingRules, TargetSd) {
  GridPosterior q = posterior();
  auto rule = stop_at_target_sd({{"threshold", 2.0}});
  EXPECT_TRUE(rule->check(q).ok());
  EXPECT_FALSE(rule->should_stop(q));  // uniform over 41 dB: SD about 11.8
  int n = 0;
  while (!rule->should_stop(q) && n < 200) {
    const StimulusChoice c = q.next();
    q.update_index(c.index, c.stimulus[0] >= -20 ? 0 : 1);  // a sharp observer at -20 dB
    ++n;
  }
  ASSERT_TRUE(rule->should_stop(q));
  EXPECT_LE(q.sd(0), 2.0);
  const std::string why = *rule->should_stop(q);
  EXPECT_EQ(why.rfind("SD of threshold ", 0), 0u) << why;
  EXPECT_NE(why.find("<= 2"), std::string::npos) << why;
  auto unknown = stop_at_target_sd({{"bias", 1.0}});
  ASSERT_FALSE(unknown->check(q).ok());
  EXPECT_NE(unknown->check(q).error().message.find("'bias'"), std::string::npos);
  EXPECT_FALSE(stop_at_target_sd({})->should_stop(q));
}

TEST(StoppingRules, MinOutcomes) {
  GridPosterior q = posterior();
  auto rule = stop_after_min_outcomes(2);
  answer(q, 3, 0);
  EXPECT_FALSE(rule->should_stop(q));
  answer(q, 2, 1);
  ASSERT_TRUE(rule->should_stop(q));
  EXPECT_EQ(*rule->should_stop(q), "every outcome seen at least 2 times (correct 3, incorrect 2)");
}

TEST(StoppingRules, AnyAndAll) {
  GridPosterior q = posterior();
  std::vector<std::unique_ptr<StoppingRule>> a, b;
  a.push_back(stop_after_responses(4));
  a.push_back(stop_after_min_outcomes(1));
  b.push_back(stop_after_responses(4));
  b.push_back(stop_after_min_outcomes(1));
  auto any = stop_when_any(std::move(a));
  auto all = stop_when_all(std::move(b));
  answer(q, 4, 0);
  ASSERT_TRUE(any->should_stop(q));
  EXPECT_EQ(*any->should_stop(q), "response budget of 4 reached");
  EXPECT_FALSE(all->should_stop(q));
  answer(q, 1, 1);
  ASSERT_TRUE(all->should_stop(q));
  EXPECT_EQ(*all->should_stop(q), "response budget of 4 reached; every outcome seen at least 1 times (correct 4, incorrect 1)");
  EXPECT_FALSE(stop_when_any({})->should_stop(q));
  EXPECT_FALSE(stop_when_all({})->should_stop(q));
}

}  // namespace
}  // namespace catra::planner
