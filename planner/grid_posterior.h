// A posterior over a grid of psychometric-function parameters, and the QUEST+
// choice of the next stimulus (Watson 2017, J. Vision 17(3):10): the
// candidate whose answer leaves the least expected entropy of the posterior.
// With `marginalise` set it is the psi-marginal method (Prins 2013): the
// entropy is that of the posterior marginal over the parameters kept, so no
// trials are spent on nuisance parameters such as the lapse rate.
//
// The likelihood P(outcome | parameter point, stimulus) is tabulated once, at
// create(), for every grid point and candidate; an update is then a
// multiplication by one table row and the search a pass over the table.
//
// Not thread-safe: the const queries next() and expected_entropies() fill
// mutable caches. Copying a GridPosterior copies its tables.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "engine/base/error.h"
#include "planner/psychometric.h"

namespace catra::planner {

// One axis of a grid. A single value fixes the quantity.
struct GridDimension {
  std::string name;
  std::vector<double> values;
};

struct GridSpec {
  // Order as declared (it sets the posterior's row-major order); must name
  // exactly the function's parameters, in any order, each with >= 1 value.
  std::vector<GridDimension> parameters;
  // Must name exactly the function's stimuli, in any order.
  std::vector<GridDimension> stimuli;
  // K names; K must equal the function's outcome_count(). Outcome k is the
  // function's k-th probability.
  std::vector<std::string> outcomes;
  // Empty = uniform. Else one weight vector per parameter dimension (same
  // order and length as `parameters`, weights >= 0 with a positive sum); the
  // prior is their product, normalised.
  std::vector<std::vector<double>> prior;
  // Psi-marginal (Prins 2013): parameters left out of the entropy that
  // chooses stimuli. Must name known parameters and leave at least one.
  std::vector<std::string> marginalise;
  // Candidates whose expected entropy is within this relative distance of the
  // least count as ties, and the first in row-major order wins. 1e-9 makes
  // the choice robust to rounding; 0 is the exact minimum, which Watson's own
  // implementation (and the questplus package) take: his example 2 has two
  // trials whose best candidates differ by 1e-10 .. 1e-15 only.
  double tie_tolerance = 1e-9;
};

struct StimulusChoice {
  std::size_t index;             // row-major index in the stimulus grid (declared order, last fastest)
  std::vector<double> stimulus;  // one value per stimulus dimension, declared order
  double expected_entropy;       // nats
};

class GridPosterior {
 public:
  // Validates the spec against the function and builds the likelihood table.
  // Errors name the dimension, parameter or value and the rule broken.
  static Result<GridPosterior> create(const PsychometricFunction& f, GridSpec spec);
  // As above, keeping the function: update() then also takes stimuli off the
  // grid (a display can only show what its pixels and codes allow, and the
  // posterior must learn from what was shown, not from what was asked),
  // evaluating the function at that stimulus for every parameter point.
  static Result<GridPosterior> create(std::shared_ptr<const PsychometricFunction> f, GridSpec spec);

  const GridSpec& spec() const { return spec_; }
  std::size_t parameter_points() const { return n_params_; }
  std::size_t stimulus_points() const { return n_stimuli_; }
  int outcome_count() const { return k_outcomes_; }

  // Tells the answer to the stimulus actually shown. Each value must equal a
  // grid value of its dimension within 1e-9 (relative, or absolute near 0),
  // else an Error naming the dimension and value — unless the posterior keeps
  // its function (the shared_ptr create), which then gives the likelihood off
  // the grid (such a stimulus is never a candidate of next()); an outcome of probability 0
  // at every point of the posterior's support is an Error too. On error the
  // posterior is unchanged.
  Status update(const std::vector<double>& stimulus, int outcome);
  Status update(const std::vector<double>& stimulus, const std::string& outcome);
  // As update() for a grid index. Preconditions (a bug if broken, abort):
  // stimulus_index < stimulus_points(), 0 <= outcome < outcome_count(). An
  // outcome impossible everywhere leaves the posterior as it was.
  void update_index(std::size_t stimulus_index, int outcome);

  // Expected posterior entropy after one more answer at each candidate, in
  // nats (natural log, 0 log 0 = 0), over the non-marginalised parameters:
  // sum_k p_k H(posterior | k). Recomputed lazily after each update;
  // allocation-free once built.
  const std::vector<double>& expected_entropies() const;
  // The candidate of least expected entropy; ties (within relative
  // spec().tie_tolerance of the least) go to the first in row-major order.
  StimulusChoice next() const;
  // Stimulus values (declared order) of a grid index.
  std::vector<double> stimulus_at(std::size_t stimulus_index) const;

  // Estimates. `parameter` indexes spec().parameters (declared order); an
  // index out of range is a bug (abort).
  std::vector<double> mode() const;  // joint mode, first maximum in row-major parameter order
  double mean(std::size_t parameter) const;  // of the marginal
  double sd(std::size_t parameter) const;    // of the marginal (population SD)
  // Of the marginal: the smallest value whose CDF >= q (within 1e-12).
  double quantile(std::size_t parameter, double q) const;
  // Equal-tailed: quantiles (1 - mass) / 2 and (1 + mass) / 2.
  std::pair<double, double> credible_interval(std::size_t parameter, double mass) const;
  double entropy() const;  // of the joint posterior, nats
  // Entropy of the marginal over the non-marginalised parameters (equals
  // entropy() when marginalise is empty): what expected_entropies() is the
  // expectation of.
  double criterion_entropy() const;
  // The marginal posterior of one parameter, in its declared value order.
  std::vector<double> marginal(std::size_t parameter) const;
  std::optional<std::size_t> parameter_index(const std::string& name) const;
  std::optional<std::size_t> outcome_index(const std::string& name) const;
  // Normalised, row-major over parameters (declared order, last fastest).
  const std::vector<double>& posterior() const { return posterior_; }
  std::vector<int> outcome_counts() const { return counts_; }
  int responses() const { return responses_; }

 private:
  GridPosterior() = default;
  // Row-major index of a stimulus, or an Error naming the off-grid value.
  Result<std::size_t> stimulus_index_of(const std::vector<double>& stimulus) const;
  void compute_expected_entropies() const;
  // Multiplies the posterior by one likelihood row (P(outcome | point) for
  // every parameter point) and renormalises.
  void apply_row(const double* likelihood, int outcome);
  const double* likelihood_row(std::size_t s, int k) const {
    return likelihood_.data() + (s * static_cast<std::size_t>(k_outcomes_) + static_cast<std::size_t>(k)) * n_params_;
  }
  const double* log_likelihood_row(std::size_t s, int k) const {
    return log_likelihood_.data() + (s * static_cast<std::size_t>(k_outcomes_) + static_cast<std::size_t>(k)) * n_params_;
  }

  GridSpec spec_;
  int k_outcomes_ = 0;
  std::size_t n_params_ = 0;
  std::size_t n_stimuli_ = 0;
  std::vector<std::size_t> param_strides_;     // declared order
  std::vector<std::size_t> stimulus_strides_;  // declared order
  // Declared dimension i is the function's argument porder_[i] (sorder_[i]).
  std::vector<std::size_t> porder_;
  std::vector<std::size_t> sorder_;
  std::shared_ptr<const PsychometricFunction> function_;  // set by the shared_ptr create only
  // P(k | n, s) at [(s K + k) N + n]: stimulus-major, parameters contiguous,
  // so each candidate's K rows are one contiguous, vectorisable block.
  std::vector<double> likelihood_;
  // log P, 0 where P = 0 (its term u log u is 0 there). Only without
  // marginalise: then sum u log u = sum u (log prior + log L) needs no log in
  // the search.
  std::vector<double> log_likelihood_;
  std::vector<double> posterior_;
  std::vector<int> counts_;
  int responses_ = 0;
  // Psi-marginal: kept-marginal index of each parameter point, and its size.
  std::vector<std::uint32_t> kept_index_;
  std::size_t n_kept_ = 0;

  // Caches and scratch (the search allocates nothing once these are sized).
  mutable bool expected_dirty_ = true;
  mutable std::vector<double> expected_;
  mutable std::vector<double> log_posterior_;
  mutable std::vector<double> kept_scratch_;
};

// A stopping rule: should the procedure stop, and if so why (a sentence for
// people, e.g. "response budget of 40 reached").
class StoppingRule {
 public:
  virtual ~StoppingRule() = default;
  virtual std::optional<std::string> should_stop(const GridPosterior& p) const = 0;
  // Whether the rule fits this posterior (e.g. names known parameters).
  // Check it at the edge; should_stop on a posterior that fails it aborts.
  virtual Status check(const GridPosterior& /*p*/) const { return {}; }
};

// Stops once responses() >= n: "response budget of N reached".
std::unique_ptr<StoppingRule> stop_after_responses(int n);
// Stops once every named parameter's marginal SD <= its target:
// "SD of threshold 0.93 <= 1". No targets: never stops.
std::unique_ptr<StoppingRule> stop_at_target_sd(std::vector<std::pair<std::string, double>> targets);
// Stops once every outcome was seen at least n_each times (usually combined).
std::unique_ptr<StoppingRule> stop_after_min_outcomes(int n_each);
// Stops when any rule stops, with the first stopping rule's reason. None: never.
std::unique_ptr<StoppingRule> stop_when_any(std::vector<std::unique_ptr<StoppingRule>> rules);
// Stops when all rules stop, with their reasons joined by "; ". None: never.
std::unique_ptr<StoppingRule> stop_when_all(std::vector<std::unique_ptr<StoppingRule>> rules);

}  // namespace catra::planner
