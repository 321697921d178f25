// Strategy bayes's stopping rules, each a named predicate over the state the
// planner computes once per question (bayes_model.cpp), in the spirit of
// Ceres's named termination tests: the first rule that holds ends the
// session, and its reason goes to maps.json (`stop_reason`), the summary and
// the study CSVs.
//
// Two groups, in the order they are checked: the rules that need no question
// scored (decided clear, decided present, the response cap) and those that
// read the best question's score and the map targets (the miss rule's stall,
// targets met, nothing left worth asking). A session may end "done" (targets
// met, nothing left worth asking) only once the miss check (bayes_miss_check.h)
// says P(a cohort-sized opacity lies where the maps say clear) <= 5%.
#pragma once

#include <optional>
#include <span>
#include <string>

namespace catra {

// A session ends "done" only when P(an opacity lies where the maps say
// clear) is below this.
inline constexpr double kMaxMissProbability = 0.05;
// "Clear" needs this share of the reachable disc covered by probed beams
// whose answers say clear (bayes_covering.h).
inline constexpr double kMinCoveredShare = 0.95;
// ... and this many scans: a uniform cataract looks like a clear lens to
// every brightness match, and only the scans tell H2 from H0 (measured on
// the tuning cohort seed 7: a uniform cataract of 0.36 seen by a person of
// fading threshold 0.43 and fading SD 0.15 was cleared after 351 answers of
// which one was a scan, answered "not faded").
inline constexpr int kMinScansForClear = 8;
// Once an opacity is believed present, nothing is worth asking below one
// cell's worth of uncertainty every 50 s of the person's time.
inline constexpr double kMinScorePerSDecided = 0.02;
// Answers without progress after which the miss rule gives up.
inline constexpr int kMissStallAnswers = 250;
// The most scan and brightness answers of a session.
inline constexpr int kMaxFieldResponses = 4000;

struct BayesStopState {
  bool screen = false;  // --screen: stop once cataract_present is decided
  int field_answers = 0;
  // P(H0), P(H1), P(H2).
  double pi0 = 0.0, pi1 = 0.0, pi2 = 0.0;
  // The largest single node's P(opaque | H1) inside the pupil (the length
  // scales averaged by evidence), and the expected number of opaque cells
  // (the trace and the map targets read them).
  double p_max = 0.0;
  double e_opaque = 0.0;
  // The Monte Carlo P(an opacity of at least min_opacity_mm2 within reach |
  // H1) at the last miss check, and whether that check ran at this very
  // answer: the verdicts are taken only on a fresh one.
  std::optional<double> p_large;
  bool p_large_fresh = false;
  // The share of the reachable disc covered by probed beams whose answers
  // say clear (bayes_covering.h).
  double covered_share = 0.0;
  int scans = 0;  // one-pixel scans told
  // The miss check: whether it has run, its last P(missed), and how many
  // answers ago P(missed) last fell by a fifth.
  bool miss_checked = false;
  double p_missed = 1.0;
  int answers_since_p_missed_fell = 0;
  // Read by the second group only.
  bool targets_met = false;
  double best_score = 0.0;

  // P(cataract_present) = pi2 + pi1 P(an opacity of min_opacity_mm2 within
  // reach | H1), from the last miss check (before any: the single-node
  // P, an upper bound's stand-in that decides nothing).
  double p_cataract() const;
  // The miss rule holds the session open.
  bool miss_blocks() const { return !miss_checked || p_missed > kMaxMissProbability; }
};

struct BayesStopRule {
  const char* name;
  bool (*holds)(const BayesStopState&);
  const char* reason;
  const char* reason_when_screening;  // nullptr: the same
};

// No opacity of min_opacity_mm2 within reach at 95%, on a fresh miss
// check, with the reachable disc covered (a healthy eye; in screening
// "clear").
bool decided_clear(const BayesStopState& s);
// Screening: cataract_present at 95%, on a fresh miss check.
bool decided_present(const BayesStopState& s);
bool response_cap(const BayesStopState& s);
// P(missed) has not fallen by a fifth in kMissStallAnswers answers and
// nothing else is left to do.
bool miss_risk_stalled(const BayesStopState& s);
// Every requested map at its target, cataract_present at 95%, nothing
// left unfound.
bool targets_met(const BayesStopState& s);
// cataract_present at 95%, no question worth kMinScorePerSDecided, nothing
// left unfound.
bool nothing_worth_asking(const BayesStopState& s);

std::span<const BayesStopRule> rules_before_scoring();
std::span<const BayesStopRule> rules_after_scoring();

// The reason of the first rule of `rules` that holds.
std::optional<std::string> first_stop(std::span<const BayesStopRule> rules, const BayesStopState& s);

}  // namespace catra
