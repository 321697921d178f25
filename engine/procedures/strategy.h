// The ask/tell interface every strategy implements (architecture.md, "Adding a
// part"), and the options a session gives it.
//
// A strategy is a pure function of its options and the trials it was told:
// `next()` depends on nothing else, so replaying a session's logged trials
// rebuilds its state exactly (resume).
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "engine/base/error.h"
#include "engine/core/map_set.h"
#include "engine/core/stimulus.h"
#include "engine/optics/prototype.h"

namespace catra {

enum class MapKind { kOpacity, kAttenuation, kPsf, kContrast };
const char* map_kind_name(MapKind kind);
// Parses "opacity,attenuation,psf,contrast"; an Error names the bad entry.
// Errors name no option: the caller says where the list came from.
Result<std::set<MapKind>> parse_map_kinds(const std::string& list);

// How a message names a session option (issue 12: engine errors name the
// field the way its user wrote it). The default names the command line's
// flag ("scan_dwell_s" -> "--scan-dwell"); a study file names its key
// ("`session.scan_dwell_s`"). `field` is the option's key in a study file's
// [session] table and in the session log's options.
using OptionNamer = std::function<std::string(const std::string& field)>;
std::string command_line_flag(const std::string& field);
// The maps a prototype can measure.
std::set<MapKind> measurable_maps(const Prototype& prototype);

// Strategy bayes's own options (bayes_strategy.h), typed: their names are
// parsed at the edges (the command line, the session log, a study file).
enum class BayesPrior { kSparse, kStationary, kDensity };
enum class BayesInference { kQuadrature, kLinearised };
// Every value, in the order their names are listed in help and errors.
inline constexpr BayesPrior kBayesPriors[] = {BayesPrior::kSparse, BayesPrior::kDensity, BayesPrior::kStationary};
inline constexpr BayesInference kBayesInferences[] = {BayesInference::kQuadrature, BayesInference::kLinearised};
const char* bayes_prior_name(BayesPrior prior);
const char* bayes_inference_name(BayesInference inference);
// An Error names the field and the known values.
Result<BayesPrior> parse_bayes_prior(const std::string& name);
Result<BayesInference> parse_bayes_inference(const std::string& name);

struct BayesOptions {
  // The H1 prior: "sparse" (a = Phi(f), clear lens with occasional
  // excursions), "density" (the same on the log optical density,
  // a = 1 - exp(-exp(f))) or "stationary" (a = f, Gaussian around a mild mean).
  BayesPrior prior = BayesPrior::kSparse;
  // The update: exact projected quadrature or the linearised (EKF) one.
  BayesInference inference = BayesInference::kQuadrature;
  // The target uncertainty of each map, at which the session stops.
  double target_misclassified_share = 0.15;  // expected misclassified cells / expected opaque cells
  double target_attenuation_sd = 0.05;       // RMS posterior SD over the opacity
  double target_beta_sd = 0.05;
  double target_log_sigma_sd = 0.15;
  double target_contrast_sd = 0.02;
  // A catch trial every this many scan and brightness answers (0: none):
  // alternately a scan at the most trusted clear cell (false-positive
  // catch) and one beyond the pupil's edge (false-negative catch), as
  // automated perimetry checks a person. They are answers like any other
  // (their likelihoods are exact), and their failures are the person's
  // reliability indices in maps.json.
  int catch_every = 0;
  // The smallest opacity a verdict protects, in mm^2 (issue 26): "clear"
  // means no opacity of this area at the criterion within the reachable lens
  // at 95%, and the miss rule looks for unfound opacities from this size.
  double min_opacity_mm2 = 0.1;

  // Targets in (0, 1), catch_every >= 0 (or 1 would ask nothing else: >= 2),
  // min_opacity_mm2 in (0, 10];
  // the message names the field as `name` does.
  Status validate(const OptionNamer& name = command_line_flag) const;
};

struct SessionOptions {
  std::string strategy = "bayes";
  std::uint64_t seed = 1;
  std::set<MapKind> maps;                 // empty: all the prototype can measure
  double opacity_criterion = 0.2;
  std::optional<int> max_responses;
  bool screen = false;                    // stop once cataract_present is decided
  int scan_points = 0;                    // paper: 0 scans every cell, N an even subset
  double scan_dwell_s = 0.5;              // automatic scan: time a position stays up
  double slow_scan_dwell_s = 1.0;         // the slowed, confirming scan (the paper's Fig. 4c)
  int contrast_orientations = 4;
  std::optional<double> max_minutes;      // simulated session-time budget

  BayesOptions bayes;  // strategy bayes only

  // Checks ranges and that the prototype can measure the maps; messages
  // name the option as `name` does.
  Status validate(const Prototype& prototype, const OptionNamer& name = command_line_flag) const;
};

class Strategy {
 public:
  virtual ~Strategy() = default;
  // The next question, or nothing when the strategy has finished.
  virtual std::optional<Stimulus> next() = 0;
  // The trial as it happened: what was presented and what was answered.
  virtual void tell(const Trial& trial) = 0;
  // The maps as estimated so far (valid at any point, complete at the end).
  // Response counts, duration and timing are filled by the session.
  virtual MapSet maps() const = 0;
};

// Parses "opacity=0.05,attenuation=0.05,psf_beta=..,psf_log_sigma=..,contrast=.." into the
// bayes targets of `options`; an Error names the bad entry.
// "NAME=VALUE,..."; errors name no option (the caller says where the list came from).
Status parse_targets(const std::string& list, BayesOptions& options);

// The registry: one entry per strategy.
std::vector<std::string> strategy_names();
Result<std::unique_ptr<Strategy>> make_strategy(const Prototype& prototype, const SessionOptions& options);

}  // namespace catra
