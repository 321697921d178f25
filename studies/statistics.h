// Statistics of study analyses, as pure functions of numbers: summaries,
// Bland-Altman limits of agreement, repeatability (coefficient of
// repeatability, ICC), and ROC curves.
//
// Where a statistic is undefined for the input (no values, one value where a
// spread needs two, a class with no members) it is NaN, never 0, so that an
// undefined figure cannot pass for a measured one. NaN inputs, and vectors of
// different lengths where pairs are meant, are the caller's bug (CATRA_CHECK):
// drop failed sessions before calling.
#pragma once

#include <vector>

namespace catra {

// n = 0: every statistic NaN (sd too). n = 1: sd 0, the rest the value.
struct Summary {
  int n = 0;
  double mean = 0.0;
  double sd = 0.0;      // sample SD (n - 1); 0 for n = 1
  double median = 0.0;
  double q25 = 0.0;     // quartiles by linear interpolation (R type 7)
  double q75 = 0.0;
  double min = 0.0;
  double max = 0.0;
};
Summary summarise(std::vector<double> values);

// The p-quantile (0 <= p <= 1) of values sorted ascending, by linear
// interpolation between order statistics (Hyndman & Fan 1996, definition 7;
// R's default). NaN for no values.
double quantile_type7(const std::vector<double>& sorted, double p);

// Bland & Altman (1986): differences a - b of paired measurements; limits of
// agreement mean +- 1.96 SD. n = 0: all NaN. n = 1: the mean difference is
// that one difference, the SD and the limits NaN (one pair says nothing about
// the spread, and a zero would read as perfect agreement).
struct BlandAltman {
  int n = 0;
  double mean_difference = 0.0;
  double sd_difference = 0.0;
  double lower_limit = 0.0;
  double upper_limit = 0.0;
};
BlandAltman bland_altman(const std::vector<double>& a, const std::vector<double>& b);

// Repeated measurements: values[subject][repeat], each subject with k_i >= 1
// repeats (unbalanced data allowed; issue 12). One-way random-effects ANOVA
// (Shrout & Fleiss 1979, Case 1; unequal groups as in Searle, Casella &
// McCulloch 1992, section 3.6): N = sum k_i observations of n subjects,
//   MSW = sum_i sum_j (x_ij - mean_i)^2 / (N - n),
//   MSB = sum_i k_i (mean_i - grand mean)^2 / (n - 1),
//   k0  = (N - sum_i k_i^2 / N) / (n - 1)   (k when every k_i = k),
//   ICC(1) = (MSB - MSW) / (MSB + (k0 - 1) MSW).
// Within-subject SD sqrt(MSW); coefficient of repeatability 1.96 sqrt(2) Sw
// (Bland & Altman 1999). A subject seen once adds to MSB (and N, k0) but not
// to MSW; it is counted in single_session_subjects, never dropped.
// No subjects: all NaN. No subject with two repeats (N = n): Sw, the
// coefficient and the ICC are NaN. One subject: Sw and the coefficient are
// defined, the ICC (which needs a between-subject mean square) is NaN.
// The ICC is not clipped: it is 1 when repeats agree exactly, about
// -1/(k0 - 1) when the subjects' means are equal, and NaN when every value is
// the same (MSB = MSW = 0: no variance to apportion, so neither 0 nor 1 is true).
struct Repeatability {
  int subjects = 0;
  int sessions = 0;                 // N
  int single_session_subjects = 0;  // subjects with k_i = 1
  double repeats_k0 = 0.0;          // k0 (the mean group size, adjusted for unequal sizes)
  double within_subject_sd = 0.0;
  double coefficient_of_repeatability = 0.0;
  double icc = 0.0;
};
Repeatability repeatability(const std::vector<std::vector<double>>& values);

// ROC of a score against true labels: one point per distinct threshold
// (score >= threshold is positive), from (0, 0) to (1, 1) in order of
// decreasing threshold; the area by the trapezoid rule.
// In (1 - specificity, sensitivity): the first point has threshold +inf
// (nothing called positive: sensitivity 0, specificity 1), the last the
// lowest score (everything positive: 1, 0). Tied scores of both classes make
// one diagonal step, so the area counts a tie as half a win and equals the
// Mann-Whitney U / (n_positive n_negative). Scores must be finite.
// No scores: an empty curve. No positives (negatives): sensitivity
// (specificity) NaN at every point, the other rate as defined.
struct RocPoint {
  double threshold = 0.0;
  double sensitivity = 0.0;
  double specificity = 0.0;
};
std::vector<RocPoint> roc_curve(const std::vector<double>& scores, const std::vector<bool>& positive);
// NaN for a curve of fewer than two points or with a NaN rate.
double roc_auc(const std::vector<RocPoint>& curve);

}  // namespace catra
