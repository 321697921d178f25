#include "engine/procedures/bayes_stopping.h"

#include <array>

namespace catra {

double BayesStopState::p_cataract() const { return pi2 + pi1 * (p_large ? *p_large : p_max); }

bool decided_clear(const BayesStopState& s) {
  // No verdict about an unprobed place (issue 26): before the covering, not
  // even H0's evidence clears the eye, since it rests on the beams probed.
  if (s.covered_share < kMinCoveredShare || s.scans < kMinScansForClear) return false;
  if (s.pi1 + s.pi2 <= 0.05) return true;
  return s.p_large_fresh && s.p_cataract() <= 0.05;
}

bool decided_present(const BayesStopState& s) { return s.screen && s.p_large_fresh && s.p_cataract() >= 0.95; }

bool response_cap(const BayesStopState& s) { return s.field_answers >= kMaxFieldResponses; }

bool miss_risk_stalled(const BayesStopState& s) {
  // Measured: a central haze of 0.14 +- 0.05 whose level rested on the
  // person's Stiles-Crawford rho (drawn 2.6 prior SDs out) held P(missed) at
  // 0.15-0.3 for 2,000 answers; on the tuning study
  // tune-small-opacities-bright 12 of 30 sessions end by this rule. The
  // outcome is still read from P, and the maps carry a warning stating it.
  const bool stalled = s.miss_blocks() && s.miss_checked && s.answers_since_p_missed_fell >= kMissStallAnswers;
  return stalled && (s.targets_met || s.best_score < kMinScorePerSDecided);
}

bool targets_met(const BayesStopState& s) { return s.targets_met && s.p_cataract() >= 0.95 && !s.miss_blocks(); }

bool nothing_worth_asking(const BayesStopState& s) {
  // While cataract_present is undecided only a verdict or the budget ends the
  // session (measured: stopping on a low score ended screening sessions
  // "undecided, probably clear" after 30 answers on 10 of 14 cataracts).
  return s.p_cataract() >= 0.95 && s.best_score < kMinScorePerSDecided && !s.miss_blocks();
}

namespace {

constexpr std::array kBefore{
    BayesStopRule{"decided_clear", decided_clear, "no opacity at 95%", "cataract_present decided: clear"},
    BayesStopRule{"decided_present", decided_present, "cataract_present decided: present", nullptr},
    BayesStopRule{"response_cap", response_cap, "response cap", nullptr},
};
constexpr std::array kAfter{
    BayesStopRule{"miss_risk_stalled", miss_risk_stalled, "unfound-opacity risk no longer falls", nullptr},
    BayesStopRule{"targets_met", targets_met, "targets met", nullptr},
    BayesStopRule{"nothing_worth_asking", nothing_worth_asking, "nothing left worth asking", nullptr},
};

}  // namespace

std::span<const BayesStopRule> rules_before_scoring() { return kBefore; }
std::span<const BayesStopRule> rules_after_scoring() { return kAfter; }

std::optional<std::string> first_stop(std::span<const BayesStopRule> rules, const BayesStopState& s) {
  for (const BayesStopRule& r : rules) {
    if (r.holds(s)) return std::string(s.screen && r.reason_when_screening ? r.reason_when_screening : r.reason);
  }
  return std::nullopt;
}

}  // namespace catra
