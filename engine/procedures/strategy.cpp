#include "engine/procedures/strategy.h"

#include <algorithm>
#include <sstream>

#include "engine/core/config_table.h"
#include "engine/core/digest.h"
#include "engine/procedures/bayes_strategy.h"
#include "engine/procedures/paper_strategy.h"
#include "engine/procedures/quest_method.h"

namespace catra {

const char* map_kind_name(MapKind kind) {
  switch (kind) {
    case MapKind::kOpacity: return "opacity";
    case MapKind::kAttenuation: return "attenuation";
    case MapKind::kPsf: return "psf";
    case MapKind::kContrast: return "contrast";
  }
  return "?";
}

Result<std::set<MapKind>> parse_map_kinds(const std::string& list) {
  std::set<MapKind> out;
  std::stringstream in(list);
  std::string item;
  while (std::getline(in, item, ',')) {
    if (item == "opacity") out.insert(MapKind::kOpacity);
    else if (item == "attenuation") out.insert(MapKind::kAttenuation);
    else if (item == "psf") out.insert(MapKind::kPsf);
    else if (item == "contrast") out.insert(MapKind::kContrast);
    else return Error{"unknown map \"" + item + "\" (known: opacity, attenuation, psf, contrast)"};
  }
  if (out.empty()) return Error{"give at least one of opacity, attenuation, psf, contrast"};
  return out;
}

std::set<MapKind> measurable_maps(const Prototype& p) {
  std::set<MapKind> out = {MapKind::kOpacity, MapKind::kAttenuation};
  if (p.supports(Task::kPsf)) out.insert(MapKind::kPsf);
  if (p.supports(Task::kContrast)) out.insert(MapKind::kContrast);
  return out;
}

std::string command_line_flag(const std::string& field) {
  // The flags whose names are not the field's with dashes.
  if (field == "scan_dwell_s") return "--scan-dwell";
  if (field == "opacity_criterion") return "--opacity-criterion";
  std::string flag = "--" + field;
  std::replace(flag.begin(), flag.end(), '_', '-');
  return flag;
}

Status SessionOptions::validate(const Prototype& p, const OptionNamer& name) const {
  // The prototype draws the test each asked map needs.
  auto needs = [&](Task t) -> Status {
    if (Status s = require_task(p, t); !s.ok()) return Error{name("maps") + ": " + s.error().message};
    return {};
  };
  for (MapKind m : maps) {
    if (m == MapKind::kPsf) CATRA_TRY(needs(Task::kPsf));
    if (m == MapKind::kContrast) CATRA_TRY(needs(Task::kContrast));
  }
  if (!(opacity_criterion > 0.0 && opacity_criterion < 1.0)) {
    return Error{name("opacity_criterion") + ": must be in (0, 1) (got " + format_number(opacity_criterion) + ")"};
  }
  if (max_responses && *max_responses < 1) return Error{name("max_responses") + ": must be >= 1"};
  if (scan_points < 0) return Error{name("scan_points") + ": must be >= 0 (0 scans every cell)"};
  if (scan_points > 0 && scan_points < 4) return Error{name("scan_points") + ": must be 0 (every cell) or at least 4"};
  if (!(scan_dwell_s > 0.0)) return Error{name("scan_dwell_s") + ": must be > 0 seconds"};
  if (contrast_orientations < 2) return Error{name("contrast_orientations") + ": must be >= 2"};
  if (max_minutes && !(*max_minutes > 0.0)) return Error{name("max_minutes") + ": must be > 0"};
  CATRA_TRY(bayes.validate(name));
  return {};
}

const char* bayes_prior_name(BayesPrior prior) {
  switch (prior) {
    case BayesPrior::kSparse: return "sparse";
    case BayesPrior::kStationary: return "stationary";
    case BayesPrior::kDensity: return "density";
  }
  return "?";
}

const char* bayes_inference_name(BayesInference inference) {
  return inference == BayesInference::kQuadrature ? "quadrature" : "linearised";
}

namespace {

// The value of `name` among `values` (by their names), or an Error listing them.
template <class E, std::size_t N>
Result<E> parse_by_name(const char* what, const E (&values)[N], const char* (*name_of)(E), const std::string& name) {
  std::string known;
  for (E v : values) {
    if (name == name_of(v)) return v;
    known += (known.empty() ? "" : ", ") + std::string(name_of(v));
  }
  return Error{std::string(what) + ": must be one of " + known + " (got \"" + name + "\")"};
}

}  // namespace

Result<BayesPrior> parse_bayes_prior(const std::string& name) {
  return parse_by_name("bayes prior", kBayesPriors, bayes_prior_name, name);
}

Result<BayesInference> parse_bayes_inference(const std::string& name) {
  return parse_by_name("bayes inference", kBayesInferences, bayes_inference_name, name);
}

Status BayesOptions::validate(const OptionNamer& field_name) const {
  for (const auto& [name, v] : {std::pair<const char*, double>{"opacity", target_misclassified_share},
                                {"attenuation", target_attenuation_sd}, {"psf_beta", target_beta_sd},
                                {"psf_log_sigma", target_log_sigma_sd}, {"contrast", target_contrast_sd}}) {
    if (!(v > 0.0 && v < 1.0)) {
      return Error{field_name("targets") + ": " + name + ": must be in (0, 1) (got " + format_number(v) + ")"};
    }
  }
  if (catch_every < 0 || catch_every == 1) {
    return Error{field_name("catch_every") + ": must be 0 (no catch trials) or at least 2 (got " + std::to_string(catch_every) +
                 ")"};
  }
  if (!(min_opacity_mm2 > 0.0 && min_opacity_mm2 <= 10.0)) {
    return Error{field_name("min_opacity_mm2") + ": must be in (0, 10] mm^2 (got " + format_number(min_opacity_mm2) + ")"};
  }
  return {};
}

Status parse_targets(const std::string& list, BayesOptions& o) {
  std::stringstream in(list);
  std::string item;
  while (std::getline(in, item, ',')) {
    const auto eq = item.find('=');
    if (eq == std::string::npos) return Error{"\"" + item + "\" is not NAME=VALUE"};
    const std::string name = item.substr(0, eq);
    double v = 0.0;
    try {
      std::size_t used = 0;
      v = std::stod(item.substr(eq + 1), &used);
      if (used != item.size() - eq - 1) throw std::invalid_argument("trailing");
    } catch (const std::exception&) {
      return Error{name + ": \"" + item.substr(eq + 1) + "\" is not a number"};
    }
    if (name == "opacity") o.target_misclassified_share = v;
    else if (name == "attenuation") o.target_attenuation_sd = v;
    else if (name == "psf_beta") o.target_beta_sd = v;
    else if (name == "psf_log_sigma") o.target_log_sigma_sd = v;
    else if (name == "contrast") o.target_contrast_sd = v;
    else return Error{"unknown map \"" + name + "\" (known: opacity, attenuation, psf_beta, psf_log_sigma, contrast)"};
  }
  return {};
}

std::vector<std::string> strategy_names() { return {"bayes", "paper", "quest"}; }

Result<std::unique_ptr<Strategy>> make_strategy(const Prototype& prototype, const SessionOptions& options) {
  CATRA_TRY(options.validate(prototype));
  SessionOptions o = options;
  if (o.maps.empty()) o.maps = measurable_maps(prototype);
  // The session's seed also drives the simulated observer; a strategy gets a
  // seed derived one way from it, so no strategy can rebuild the observer's
  // draws (issue 12). The maps report the session's seed (SessionRunner).
  o.seed = one_way_seed(options.seed, "catra strategy");
  if (o.strategy == "paper") return std::unique_ptr<Strategy>(new PaperStrategy(prototype, o));
  if (o.strategy == "quest") {
    return std::unique_ptr<Strategy>(new PaperStrategy(prototype, o, std::make_unique<QuestMethod>(prototype), "quest"));
  }
  if (o.strategy == "bayes") return std::unique_ptr<Strategy>(new BayesStrategy(prototype, o));
  return Error{"--strategy: unknown strategy `" + o.strategy + "` (available: bayes, paper, quest)"};
}

}  // namespace catra
