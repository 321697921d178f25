// The statistics of study analyses against values worked by hand (in the
// comments) and against Shrout & Fleiss's (1979) published example.
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "studies/statistics.h"

namespace catra {
namespace {

constexpr double kTight = 1e-12;

TEST(Statistics, SummaryOfOneToTenMatchesR) {
  // R: quantile(1:10) = 1, 3.25, 5.5, 7.75, 10; sd(1:10) = sqrt(82.5 / 9).
  // Type 7: h = 9 p, so q25 = x[2.25] = 3 + 0.25 (4 - 3), q75 = x[6.75] = 7.75.
  const Summary s = summarise({10, 9, 8, 7, 6, 5, 4, 3, 2, 1});
  EXPECT_EQ(s.n, 10);
  EXPECT_NEAR(s.mean, 5.5, kTight);
  EXPECT_NEAR(s.sd, std::sqrt(82.5 / 9.0), kTight);
  EXPECT_NEAR(s.median, 5.5, kTight);
  EXPECT_NEAR(s.q25, 3.25, kTight);
  EXPECT_NEAR(s.q75, 7.75, kTight);
  EXPECT_EQ(s.min, 1.0);
  EXPECT_EQ(s.max, 10.0);
}

TEST(Statistics, SummaryOfFourUnsortedValues) {
  // Sorted 1 3 7 10; mean 21 / 4 = 5.25; deviations -4.25 -2.25 1.75 4.75,
  // squares 18.0625 + 5.0625 + 3.0625 + 22.5625 = 48.75, / 3 = 16.25.
  // h = 3 p: q25 = x[0.75] = 1 + 0.75 * 2 = 2.5; median x[1.5] = 3 + 0.5 * 4
  // = 5; q75 = x[2.25] = 7 + 0.25 * 3 = 7.75.
  const Summary s = summarise({7, 1, 3, 10});
  EXPECT_NEAR(s.mean, 5.25, kTight);
  EXPECT_NEAR(s.sd, std::sqrt(16.25), kTight);
  EXPECT_NEAR(s.q25, 2.5, kTight);
  EXPECT_NEAR(s.median, 5.0, kTight);
  EXPECT_NEAR(s.q75, 7.75, kTight);
}

TEST(Statistics, SummaryEdgeCases) {
  const Summary one = summarise({4.0});
  EXPECT_EQ(one.n, 1);
  EXPECT_EQ(one.mean, 4.0);
  EXPECT_EQ(one.sd, 0.0);
  EXPECT_EQ(one.median, 4.0);
  EXPECT_EQ(one.q25, 4.0);
  EXPECT_EQ(one.q75, 4.0);

  const Summary none = summarise({});
  EXPECT_EQ(none.n, 0);
  EXPECT_TRUE(std::isnan(none.mean));
  EXPECT_TRUE(std::isnan(none.sd));
  EXPECT_TRUE(std::isnan(none.median));
  EXPECT_TRUE(std::isnan(none.min));

  // An exact order statistic next to an infinity stays finite.
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_EQ(quantile_type7({1.0, 2.0, inf}, 0.5), 2.0);
  EXPECT_EQ(quantile_type7({1.0, 2.0, 3.0}, 1.0), 3.0);
  EXPECT_EQ(quantile_type7({1.0, 2.0, 3.0}, 0.0), 1.0);
}

TEST(Statistics, BlandAltmanOnFivePairs) {
  // a - b = 1, -1, 2, 1, 2: mean 5 / 5 = 1; deviations 0 -2 1 0 1, squares
  // sum 6, / 4 = 1.5, SD sqrt(1.5) = 1.2247449; limits 1 -+ 1.96 sqrt(1.5)
  // = 1 -+ 2.4004999 = -1.4004999, 3.4004999.
  const BlandAltman r = bland_altman({10, 12, 14, 16, 18}, {9, 13, 12, 15, 16});
  EXPECT_EQ(r.n, 5);
  EXPECT_NEAR(r.mean_difference, 1.0, kTight);
  EXPECT_NEAR(r.sd_difference, std::sqrt(1.5), kTight);
  EXPECT_NEAR(r.lower_limit, -1.4004999479275, 1e-12);
  EXPECT_NEAR(r.upper_limit, 3.4004999479275, 1e-12);
}

TEST(Statistics, BlandAltmanEdgeCases) {
  const BlandAltman one = bland_altman({3.0}, {1.0});
  EXPECT_EQ(one.n, 1);
  EXPECT_EQ(one.mean_difference, 2.0);
  EXPECT_TRUE(std::isnan(one.sd_difference));
  EXPECT_TRUE(std::isnan(one.lower_limit));
  EXPECT_TRUE(std::isnan(one.upper_limit));

  const BlandAltman none = bland_altman({}, {});
  EXPECT_EQ(none.n, 0);
  EXPECT_TRUE(std::isnan(none.mean_difference));

  // Identical methods agree exactly: limits collapse onto zero.
  const BlandAltman same = bland_altman({1, 2, 3}, {1, 2, 3});
  EXPECT_EQ(same.mean_difference, 0.0);
  EXPECT_EQ(same.sd_difference, 0.0);
  EXPECT_EQ(same.lower_limit, 0.0);
  EXPECT_EQ(same.upper_limit, 0.0);
}

TEST(Statistics, BlandAltmanKeepsDigitsWithALargeOffset) {
  // Same differences as the five-pair example, shifted by 1e9: a one-pass
  // sum of squares would lose them, Welford's update does not.
  const BlandAltman r = bland_altman({1e9 + 10, 1e9 + 12, 1e9 + 14, 1e9 + 16, 1e9 + 18},
                                     {1e9 + 9, 1e9 + 13, 1e9 + 12, 1e9 + 15, 1e9 + 16});
  EXPECT_NEAR(r.sd_difference, std::sqrt(1.5), 1e-9);
}

TEST(Statistics, RepeatabilityThreeSubjectsTwoRepeats) {
  // Subjects {1, 3}, {5, 7}, {9, 11}: means 2, 6, 10, grand mean 6.
  // SSB = k sum (m - G)^2 = 2 (16 + 0 + 16) = 64, df 2, MSB = 32.
  // SSW = 3 * (1 + 1) = 6, df n (k - 1) = 3, MSW = 2.
  // Sw = sqrt 2; CR = 1.96 sqrt 2 sqrt 2 = 3.92; ICC = (32 - 2) / (32 + 2) = 15 / 17.
  const Repeatability r = repeatability({{1, 3}, {5, 7}, {9, 11}});
  EXPECT_EQ(r.subjects, 3);
  EXPECT_DOUBLE_EQ(r.repeats_k0, 2.0);
  EXPECT_EQ(r.sessions, 6);
  EXPECT_NEAR(r.within_subject_sd, std::sqrt(2.0), kTight);
  EXPECT_NEAR(r.coefficient_of_repeatability, 3.92, kTight);
  EXPECT_NEAR(r.icc, 15.0 / 17.0, kTight);
}

TEST(Statistics, RepeatabilityFourSubjectsThreeRepeats) {
  // Subjects {1,2,3}, {2,3,4}, {5,5,5}, {0,2,4}: means 2, 3, 5, 2, G = 3.
  // SSB = 3 (1 + 0 + 4 + 1) = 18, df 3, MSB = 6.
  // SSW = 2 + 2 + 0 + 8 = 12, df 4 * 2 = 8, MSW = 1.5.
  // ICC = (6 - 1.5) / (6 + 2 * 1.5) = 0.5; CR = 1.96 sqrt(2 * 1.5) = 1.96 sqrt 3.
  const Repeatability r = repeatability({{1, 2, 3}, {2, 3, 4}, {5, 5, 5}, {0, 2, 4}});
  EXPECT_DOUBLE_EQ(r.repeats_k0, 3.0);
  EXPECT_NEAR(r.within_subject_sd, std::sqrt(1.5), kTight);
  EXPECT_NEAR(r.coefficient_of_repeatability, 1.96 * std::sqrt(3.0), kTight);
  EXPECT_NEAR(r.icc, 0.5, kTight);
}

TEST(Statistics, RepeatabilityReplaysShroutFleissExample) {
  // Shrout & Fleiss (1979), Psychol Bull 86:420, their worked example: six
  // targets rated by four judges, published with BMS = 11.24, WMS = 6.26 and
  // ICC(1,1) = .17. Exactly: target means 6, 3, 6.5, 4, 7.5, 4.75;
  // MSB = 1349 / 120, MSW = 451 / 72 (SSW 112.75 on 18 df), so
  // ICC = (4047 - 2255) / (4047 + 6765) = 1792 / 10812 = 448 / 2703 = 0.16574.
  const Repeatability r = repeatability({{9, 2, 5, 8}, {6, 1, 3, 2}, {8, 4, 6, 8},
                                         {7, 1, 2, 6}, {10, 5, 6, 9}, {6, 2, 4, 7}});
  EXPECT_EQ(r.subjects, 6);
  EXPECT_DOUBLE_EQ(r.repeats_k0, 4.0);
  EXPECT_NEAR(r.within_subject_sd * r.within_subject_sd, 451.0 / 72.0, kTight);
  EXPECT_NEAR(r.within_subject_sd * r.within_subject_sd, 6.26, 0.005);  // as published
  EXPECT_NEAR(r.icc, 448.0 / 2703.0, kTight);
  EXPECT_NEAR(r.icc, 0.17, 0.005);  // as published
}

TEST(Statistics, RepeatabilityEdgeCases) {
  // Every value the same: MSB = MSW = 0, ICC undefined.
  const Repeatability constant = repeatability({{2, 2}, {2, 2}, {2, 2}});
  EXPECT_EQ(constant.within_subject_sd, 0.0);
  EXPECT_EQ(constant.coefficient_of_repeatability, 0.0);
  EXPECT_TRUE(std::isnan(constant.icc));

  // Exact repeats of different subjects: MSW = 0, ICC = 1.
  EXPECT_EQ(repeatability({{1, 1}, {4, 4}}).icc, 1.0);

  // Equal subject means: MSB = 0, MSW = (1 + 1 + 1 + 1) / 2 = 2,
  // ICC = -2 / (0 + 2) = -1 = -1 / (k - 1): not clipped.
  EXPECT_NEAR(repeatability({{1, 3}, {3, 1}}).icc, -1.0, kTight);

  // One subject: Sw from its own repeats (MSW = 2 / 2 = 1), no ICC.
  const Repeatability one = repeatability({{1, 2, 3}});
  EXPECT_EQ(one.subjects, 1);
  EXPECT_NEAR(one.within_subject_sd, 1.0, kTight);
  EXPECT_TRUE(std::isnan(one.icc));

  const Repeatability none = repeatability({});
  EXPECT_EQ(none.subjects, 0);
  EXPECT_EQ(none.sessions, 0);
  EXPECT_TRUE(std::isnan(none.within_subject_sd));
  EXPECT_TRUE(std::isnan(none.icc));
}

TEST(Statistics, RepeatabilityOfUnequalGroupsUsesEverySession) {
  // Issue 12. Subjects {1, 2, 3}, {4, 6}, {5}: N = 6, n = 3, by hand:
  // means 2, 5, 5; grand mean (of all six) 21 / 6 = 3.5.
  // SSW = 2 + 2 + 0 = 4 on N - n = 3 df: MSW = 4 / 3.
  // SSB = 3 (1.5)^2 + 2 (1.5)^2 + 1 (1.5)^2 = 13.5 on 2 df: MSB = 6.75.
  // k0 = (6 - (9 + 4 + 1) / 6) / 2 = 11 / 6.
  // ICC = (6.75 - 4/3) / (6.75 + (5/6)(4/3)) = (65/12) / (283/36) = 195 / 283.
  // (k0 as in Lessells & Boag 1987, Auk 104:116, and R's ICC::ICCest.)
  const Repeatability r = repeatability({{1, 2, 3}, {4, 6}, {5}});
  EXPECT_EQ(r.subjects, 3);
  EXPECT_EQ(r.sessions, 6);
  EXPECT_EQ(r.single_session_subjects, 1);
  EXPECT_NEAR(r.repeats_k0, 11.0 / 6.0, kTight);
  EXPECT_NEAR(r.within_subject_sd, std::sqrt(4.0 / 3.0), kTight);
  EXPECT_NEAR(r.coefficient_of_repeatability, 1.96 * std::sqrt(2.0 * 4.0 / 3.0), kTight);
  EXPECT_NEAR(r.icc, 195.0 / 283.0, kTight);

  // Nobody measured twice: no within-subject variance, nothing defined.
  const Repeatability singles = repeatability({{1}, {2}, {4}});
  EXPECT_EQ(singles.single_session_subjects, 3);
  EXPECT_TRUE(std::isnan(singles.within_subject_sd));
  EXPECT_TRUE(std::isnan(singles.icc));
}

TEST(Statistics, RepeatabilityOfUnequalGroupsAgreesWithAMixedModelFreeReference) {
  // An independent route to the same numbers: the ICC as the between-subject
  // share of variance from the ANOVA's expected mean squares,
  // E[MSB] = s_w^2 + k0 s_b^2, E[MSW] = s_w^2, i.e. s_b^2 = (MSB - MSW) / k0,
  // ICC = s_b^2 / (s_b^2 + s_w^2), computed here from sums alone.
  const std::vector<std::vector<double>> v = {{0.31, 0.35, 0.29}, {0.12, 0.18}, {0.55}, {0.41, 0.40, 0.47, 0.44}};
  double n_total = 0, sum = 0, sum_k2 = 0;
  for (const auto& g : v) {
    n_total += static_cast<double>(g.size());
    sum_k2 += static_cast<double>(g.size() * g.size());
    for (double x : g) sum += x;
  }
  const double grand = sum / n_total;
  double ssw = 0, ssb = 0;
  for (const auto& g : v) {
    double m = 0;
    for (double x : g) m += x / static_cast<double>(g.size());
    for (double x : g) ssw += (x - m) * (x - m);
    ssb += static_cast<double>(g.size()) * (m - grand) * (m - grand);
  }
  const double msw = ssw / (n_total - 4.0), msb = ssb / 3.0;
  const double k0 = (n_total - sum_k2 / n_total) / 3.0;
  const double sb2 = (msb - msw) / k0;
  const Repeatability r = repeatability(v);
  EXPECT_NEAR(r.icc, sb2 / (sb2 + msw), kTight);
  EXPECT_NEAR(r.within_subject_sd, std::sqrt(msw), kTight);
  EXPECT_EQ(r.sessions, 10);
}

TEST(Statistics, RocOfSevenScoresWithoutTies) {
  // Positives 0.9 0.8 0.6 0.4, negatives 0.7 0.5 0.3. Mann-Whitney: each
  // positive beats 3, 3, 2, 1 negatives, U = 9, AUC = 9 / (4 * 3) = 0.75.
  const std::vector<double> scores = {0.9, 0.7, 0.8, 0.5, 0.6, 0.3, 0.4};
  const std::vector<bool> positive = {true, false, true, false, true, false, true};
  const std::vector<RocPoint> curve = roc_curve(scores, positive);
  // Thresholds +inf, then every score descending: (sens, spec) =
  // (0, 1) (1/4, 1) (2/4, 1) (2/4, 2/3) (3/4, 2/3) (3/4, 1/3) (1, 1/3) (1, 0).
  const std::vector<RocPoint> expected = {
      {std::numeric_limits<double>::infinity(), 0.0, 1.0},
      {0.9, 0.25, 1.0}, {0.8, 0.5, 1.0}, {0.7, 0.5, 2.0 / 3.0}, {0.6, 0.75, 2.0 / 3.0},
      {0.5, 0.75, 1.0 / 3.0}, {0.4, 1.0, 1.0 / 3.0}, {0.3, 1.0, 0.0}};
  ASSERT_EQ(curve.size(), expected.size());
  for (std::size_t i = 0; i < curve.size(); ++i) {
    EXPECT_EQ(curve[i].threshold, expected[i].threshold) << i;
    EXPECT_NEAR(curve[i].sensitivity, expected[i].sensitivity, kTight) << i;
    EXPECT_NEAR(curve[i].specificity, expected[i].specificity, kTight) << i;
  }
  EXPECT_NEAR(roc_auc(curve), 0.75, kTight);
}

TEST(Statistics, RocTiesCountHalf) {
  // Positives 2 2 1, negatives 2 1 0. U: each 2 ties one negative (1/2) and
  // beats two (2.5 each); the 1 ties one, beats one (1.5): U = 6.5, AUC = 13/18.
  // Curve: (0, 1) at +inf, (2/3, 2/3) at 2, (1, 1/3) at 1, (1, 0) at 0; the
  // trapezoids 1/9 + 5/18 + 1/3 = 13/18.
  const std::vector<RocPoint> curve = roc_curve({2, 2, 1, 2, 1, 0}, {true, true, true, false, false, false});
  ASSERT_EQ(curve.size(), 4u);
  EXPECT_NEAR(curve[1].sensitivity, 2.0 / 3.0, kTight);
  EXPECT_NEAR(curve[1].specificity, 2.0 / 3.0, kTight);
  EXPECT_NEAR(roc_auc(curve), 13.0 / 18.0, kTight);
}

TEST(Statistics, RocAreaEqualsMannWhitneyOnRandomScores) {
  std::mt19937 gen(20261214);
  std::uniform_int_distribution<int> tenth(0, 20);  // coarse scores, so many ties
  std::bernoulli_distribution label(0.4);
  for (int trial = 0; trial < 20; ++trial) {
    std::vector<double> scores;
    std::vector<bool> positive;
    for (int i = 0; i < 40; ++i) {
      const bool p = label(gen);
      positive.push_back(p);
      scores.push_back(0.1 * tenth(gen) + (p ? 0.3 : 0.0));
    }
    double u = 0.0, pairs = 0.0;
    for (std::size_t i = 0; i < scores.size(); ++i) {
      for (std::size_t j = 0; j < scores.size(); ++j) {
        if (!positive[i] || positive[j]) continue;
        pairs += 1.0;
        u += scores[i] > scores[j] ? 1.0 : scores[i] == scores[j] ? 0.5 : 0.0;
      }
    }
    if (pairs == 0.0) continue;
    const std::vector<RocPoint> curve = roc_curve(scores, positive);
    EXPECT_NEAR(roc_auc(curve), u / pairs, 1e-12) << "trial " << trial;
    EXPECT_EQ(curve.back().sensitivity, 1.0);
    EXPECT_EQ(curve.back().specificity, 0.0);
  }
}

TEST(Statistics, RocEdgeCases) {
  EXPECT_TRUE(roc_curve({}, {}).empty());
  EXPECT_TRUE(std::isnan(roc_auc({})));

  // No positives: specificity defined, sensitivity not, area NaN.
  const std::vector<RocPoint> no_positives = roc_curve({0.2, 0.1}, {false, false});
  ASSERT_EQ(no_positives.size(), 3u);
  EXPECT_TRUE(std::isnan(no_positives[1].sensitivity));
  EXPECT_EQ(no_positives[1].specificity, 0.5);
  EXPECT_TRUE(std::isnan(roc_auc(no_positives)));

  const std::vector<RocPoint> no_negatives = roc_curve({0.2, 0.1}, {true, true});
  EXPECT_EQ(no_negatives[1].sensitivity, 0.5);
  EXPECT_TRUE(std::isnan(no_negatives[1].specificity));

  // Perfect separation and its reverse.
  EXPECT_EQ(roc_auc(roc_curve({0.9, 0.1}, {true, false})), 1.0);
  EXPECT_EQ(roc_auc(roc_curve({0.1, 0.9}, {true, false})), 0.0);
  // All scores equal: one diagonal step, chance.
  EXPECT_EQ(roc_auc(roc_curve({0.5, 0.5, 0.5, 0.5}, {true, false, true, false})), 0.5);
}

}  // namespace
}  // namespace catra
