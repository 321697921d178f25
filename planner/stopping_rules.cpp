#include "planner/stopping_rules.h"

#include <cstdio>
#include <cstdlib>

namespace catra::planner {
namespace {

std::string fmt(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.3g", v);
  return buf;
}

class AfterResponses final : public StoppingRule {
 public:
  explicit AfterResponses(int n) : n_(n) {}
  std::optional<std::string> should_stop(const GridPosterior& p) const override {
    if (p.responses() >= n_) return "response budget of " + std::to_string(n_) + " reached";
    return std::nullopt;
  }

 private:
  int n_;
};

class TargetSd final : public StoppingRule {
 public:
  explicit TargetSd(std::vector<std::pair<std::string, double>> targets) : targets_(std::move(targets)) {}
  Status check(const GridPosterior& p) const override {
    for (const auto& [name, target] : targets_)
      if (!p.parameter_index(name))
        return Error{"target SD names unknown parameter '" + name + "'"};
    return {};
  }
  std::optional<std::string> should_stop(const GridPosterior& p) const override {
    if (targets_.empty()) return std::nullopt;
    std::string reason;
    for (const auto& [name, target] : targets_) {
      const auto i = p.parameter_index(name);
      CATRA_CHECK(i.has_value(), "target SD names unknown parameter '" + name + "' (call check() first)");
      const double sd = p.sd(*i);
      if (!(sd <= target)) return std::nullopt;
      reason += (reason.empty() ? "" : ", ") + ("SD of " + name + " " + fmt(sd) + " <= " + fmt(target));
    }
    return reason;
  }

 private:
  std::vector<std::pair<std::string, double>> targets_;
};

class MinOutcomes final : public StoppingRule {
 public:
  explicit MinOutcomes(int n) : n_(n) {}
  std::optional<std::string> should_stop(const GridPosterior& p) const override {
    const std::vector<int> counts = p.outcome_counts();
    std::string seen;
    for (std::size_t k = 0; k < counts.size(); ++k) {
      if (counts[k] < n_) return std::nullopt;
      seen += (seen.empty() ? "" : ", ") + p.spec().outcomes[k] + " " + std::to_string(counts[k]);
    }
    return "every outcome seen at least " + std::to_string(n_) + " times (" + seen + ")";
  }

 private:
  int n_;
};

class Combined final : public StoppingRule {
 public:
  Combined(std::vector<std::unique_ptr<StoppingRule>> rules, bool all) : rules_(std::move(rules)), all_(all) {}
  Status check(const GridPosterior& p) const override {
    for (const auto& r : rules_) {
      Status s = r->check(p);
      if (!s.ok()) return s;
    }
    return {};
  }
  std::optional<std::string> should_stop(const GridPosterior& p) const override {
    if (rules_.empty()) return std::nullopt;
    std::string reasons;
    for (const auto& r : rules_) {
      std::optional<std::string> why = r->should_stop(p);
      if (!all_ && why) return why;
      if (all_ && !why) return std::nullopt;
      if (why) reasons += (reasons.empty() ? "" : "; ") + *why;
    }
    if (all_) return reasons;
    return std::nullopt;
  }

 private:
  std::vector<std::unique_ptr<StoppingRule>> rules_;
  bool all_;
};

}  // namespace

std::unique_ptr<StoppingRule> stop_after_responses(int n) { return std::make_unique<AfterResponses>(n); }
std::unique_ptr<StoppingRule> stop_at_target_sd(std::vector<std::pair<std::string, double>> targets) {
  return std::make_unique<TargetSd>(std::move(targets));
}
std::unique_ptr<StoppingRule> stop_after_min_outcomes(int n_each) { return std::make_unique<MinOutcomes>(n_each); }
std::unique_ptr<StoppingRule> stop_when_any(std::vector<std::unique_ptr<StoppingRule>> rules) {
  return std::make_unique<Combined>(std::move(rules), false);
}
std::unique_ptr<StoppingRule> stop_when_all(std::vector<std::unique_ptr<StoppingRule>> rules) {
  return std::make_unique<Combined>(std::move(rules), true);
}

}  // namespace catra::planner
