#include "planner/grid_posterior.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <numeric>
#include <set>

namespace catra::planner {
namespace {

std::string fmt(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.10g", v);
  return buf;
}

std::string join(const std::vector<std::string>& names) {
  std::string s;
  for (const std::string& n : names) s += (s.empty() ? "" : ", ") + n;
  return s;
}

// Probabilities and posterior masses below this are taken as 0. It keeps the
// products in the search out of subnormal numbers (about 100x slower on
// common CPUs) after long sessions; a mass this small changes no entropy by
// more than 1e-145 nats, and two such factors still multiply to a normal number.
constexpr double kNegligible = 1e-150;

bool near_grid_value(double v, double g) {
  return std::abs(v - g) <= 1e-9 * std::max(1.0, std::abs(g));
}

std::string describe_values(const std::vector<double>& values) {
  if (values.size() <= 6) {
    std::string s;
    for (double v : values) s += (s.empty() ? "" : ", ") + fmt(v);
    return s;
  }
  const auto [lo, hi] = std::minmax_element(values.begin(), values.end());
  return std::to_string(values.size()) + " values in [" + fmt(*lo) + ", " + fmt(*hi) + "]";
}

// Matches the declared dimensions to the function's names: order[i] is the
// function's index of declared dimension i. `what` is "parameter" or
// "stimulus".
Result<std::vector<std::size_t>> match_dimensions(const std::vector<GridDimension>& dims,
                                                           const std::vector<std::string>& names,
                                                           const std::string& what) {
  std::vector<std::size_t> order;
  std::vector<bool> seen(names.size(), false);
  for (const GridDimension& d : dims) {
    const auto it = std::find(names.begin(), names.end(), d.name);
    if (it == names.end())
      return Error{"unknown " + what + " '" + d.name + "' (the function's " + what +
                            " names are: " + join(names) + ")"};
    const auto j = static_cast<std::size_t>(it - names.begin());
    if (seen[j]) return Error{what + " '" + d.name + "' is given twice"};
    seen[j] = true;
    if (d.values.empty()) return Error{what + " '" + d.name + "' has an empty value list"};
    for (double v : d.values)
      if (!std::isfinite(v)) return Error{what + " '" + d.name + "' has a non-finite value " + fmt(v)};
    order.push_back(j);
  }
  for (std::size_t j = 0; j < names.size(); ++j)
    if (!seen[j]) return Error{"missing " + what + " '" + names[j] + "': the grid must give it values (one value fixes it)"};
  return order;
}

std::vector<std::size_t> row_major_strides(const std::vector<GridDimension>& dims) {
  std::vector<std::size_t> strides(dims.size(), 1);
  for (std::size_t i = dims.size(); i-- > 1;) strides[i - 1] = strides[i] * dims[i].values.size();
  return strides;
}

std::size_t grid_size(const std::vector<GridDimension>& dims) {
  std::size_t n = 1;
  for (const GridDimension& d : dims) n *= d.values.size();
  return n;
}

}  // namespace

Result<GridPosterior> GridPosterior::create(const PsychometricFunction& f, GridSpec spec) {
  GridPosterior g;
  const int k = f.outcome_count();
  if (k < 1) return Error{"the psychometric function has no outcomes"};
  if (spec.outcomes.size() != static_cast<std::size_t>(k))
    return Error{"outcomes: " + std::to_string(spec.outcomes.size()) + " names given (" + join(spec.outcomes) +
                          ") but the psychometric function has " + std::to_string(k) + " outcomes"};
  {
    std::set<std::string> names;
    for (const std::string& o : spec.outcomes)
      if (!names.insert(o).second) return Error{"outcome '" + o + "' is named twice"};
  }
  auto porder = match_dimensions(spec.parameters, f.parameter_names(), "parameter");
  if (!porder.ok()) return porder.error();
  auto sorder = match_dimensions(spec.stimuli, f.stimulus_names(), "stimulus");
  if (!sorder.ok()) return sorder.error();

  const std::size_t np = spec.parameters.size(), ns = spec.stimuli.size();
  g.k_outcomes_ = k;
  g.n_params_ = grid_size(spec.parameters);
  g.n_stimuli_ = grid_size(spec.stimuli);
  g.param_strides_ = row_major_strides(spec.parameters);
  g.stimulus_strides_ = row_major_strides(spec.stimuli);
  if (g.n_params_ * g.n_stimuli_ * static_cast<std::size_t>(k) > (std::size_t{1} << 31))
    return Error{"grid too large: " + std::to_string(g.n_params_) + " parameter points x " +
                          std::to_string(g.n_stimuli_) + " stimuli x " + std::to_string(k) + " outcomes"};

  // Prior: product of per-dimension weights, normalised.
  g.posterior_.assign(g.n_params_, 1.0);
  if (!spec.prior.empty()) {
    if (spec.prior.size() != np)
      return Error{"prior: " + std::to_string(spec.prior.size()) + " weight vectors given but there are " +
                            std::to_string(np) + " parameter dimensions (one per parameter, declared order)"};
    for (std::size_t i = 0; i < np; ++i) {
      const GridDimension& d = spec.parameters[i];
      const std::vector<double>& w = spec.prior[i];
      if (w.size() != d.values.size())
        return Error{"prior for parameter '" + d.name + "': " + std::to_string(w.size()) +
                              " weights but the parameter has " + std::to_string(d.values.size()) + " values"};
      double sum = 0.0;
      for (double x : w) {
        if (!std::isfinite(x) || x < 0.0)
          return Error{"prior for parameter '" + d.name + "': weight " + fmt(x) + " is not a finite value >= 0"};
        sum += x;
      }
      if (!(sum > 0.0)) return Error{"prior for parameter '" + d.name + "': weights must have a positive sum"};
    }
    for (std::size_t n = 0; n < g.n_params_; ++n)
      for (std::size_t i = 0; i < np; ++i)
        g.posterior_[n] *= spec.prior[i][(n / g.param_strides_[i]) % spec.parameters[i].values.size()];
  }
  {
    const double sum = std::accumulate(g.posterior_.begin(), g.posterior_.end(), 0.0);
    if (!(sum > 0.0) || !std::isfinite(sum)) return Error{"prior: the product of the weights has no mass"};
    for (double& p : g.posterior_) p /= sum;
    for (double& p : g.posterior_)
      if (p < kNegligible) p = 0.0;
  }

  // Psi-marginal: map each parameter point to its index in the marginal over
  // the kept dimensions (row-major over them, declared order).
  std::vector<bool> marginalised(np, false);
  for (const std::string& m : spec.marginalise) {
    std::size_t i = 0;
    while (i < np && spec.parameters[i].name != m) ++i;
    if (i == np)
      return Error{"marginalise: unknown parameter '" + m + "' (parameters: " + join(f.parameter_names()) + ")"};
    if (marginalised[i]) return Error{"marginalise: parameter '" + m + "' is named twice"};
    marginalised[i] = true;
  }
  if (!spec.marginalise.empty()) {
    if (std::all_of(marginalised.begin(), marginalised.end(), [](bool b) { return b; }))
      return Error{"marginalise: every parameter is marginalised, so no entropy is left to reduce"};
    g.kept_index_.resize(g.n_params_);
    g.n_kept_ = 1;
    for (std::size_t i = 0; i < np; ++i)
      if (!marginalised[i]) g.n_kept_ *= spec.parameters[i].values.size();
    for (std::size_t n = 0; n < g.n_params_; ++n) {
      std::size_t j = 0;
      for (std::size_t i = 0; i < np; ++i) {
        if (marginalised[i]) continue;
        const std::size_t len = spec.parameters[i].values.size();
        j = j * len + (n / g.param_strides_[i]) % len;
      }
      g.kept_index_[n] = static_cast<std::uint32_t>(j);
    }
    g.kept_scratch_.resize(g.n_kept_);
  }

  // The likelihood table.
  const std::size_t nk = static_cast<std::size_t>(k);
  g.likelihood_.resize(g.n_stimuli_ * nk * g.n_params_);
  if (spec.marginalise.empty()) g.log_likelihood_.resize(g.likelihood_.size());
  std::vector<double> theta(np), x(ns), p(nk);
  for (std::size_t s = 0; s < g.n_stimuli_; ++s) {
    for (std::size_t i = 0; i < ns; ++i)
      x[sorder.value()[i]] = spec.stimuli[i].values[(s / g.stimulus_strides_[i]) % spec.stimuli[i].values.size()];
    for (std::size_t n = 0; n < g.n_params_; ++n) {
      for (std::size_t i = 0; i < np; ++i)
        theta[porder.value()[i]] = spec.parameters[i].values[(n / g.param_strides_[i]) % spec.parameters[i].values.size()];
      f.probabilities(theta.data(), x.data(), p.data());
      double sum = 0.0;
      for (std::size_t o = 0; o < nk; ++o) {
        if (!std::isfinite(p[o]) || p[o] < 0.0 || p[o] > 1.0) {
          std::string where;
          for (std::size_t i = 0; i < np; ++i) where += (where.empty() ? "" : ", ") + f.parameter_names()[i] + " = " + fmt(theta[i]);
          for (std::size_t i = 0; i < ns; ++i) where += ", " + f.stimulus_names()[i] + " = " + fmt(x[i]);
          return Error{"the psychometric function gives probability " + fmt(p[o]) + " for outcome '" +
                                spec.outcomes[o] + "' at " + where + " (must be in [0, 1])"};
        }
        sum += p[o];
      }
      if (std::abs(sum - 1.0) > 1e-6)
        return Error{"the psychometric function's outcome probabilities sum to " + fmt(sum) + ", not 1"};
      for (std::size_t o = 0; o < nk; ++o) {
        const std::size_t at = (s * nk + o) * g.n_params_ + n;
        if (p[o] < kNegligible) p[o] = 0.0;
        g.likelihood_[at] = p[o];
        if (!g.log_likelihood_.empty()) g.log_likelihood_[at] = p[o] > 0.0 ? std::log(p[o]) : 0.0;
      }
    }
  }

  g.counts_.assign(nk, 0);
  g.expected_.assign(g.n_stimuli_, 0.0);
  g.log_posterior_.assign(g.n_params_, 0.0);
  g.porder_ = porder.value();
  g.sorder_ = sorder.value();
  g.spec_ = std::move(spec);
  return g;
}

Result<GridPosterior> GridPosterior::create(std::shared_ptr<const PsychometricFunction> f, GridSpec spec) {
  if (!f) return Error{"no psychometric function"};
  auto g = create(*f, std::move(spec));
  if (!g.ok()) return g.error();
  GridPosterior out = std::move(g).value();
  out.function_ = std::move(f);
  return out;
}

Result<std::size_t> GridPosterior::stimulus_index_of(const std::vector<double>& stimulus) const {
  if (stimulus.size() != spec_.stimuli.size()) {
    std::vector<std::string> names;
    for (const GridDimension& d : spec_.stimuli) names.push_back(d.name);
    return Error{"stimulus has " + std::to_string(stimulus.size()) + " values but the grid has " +
                          std::to_string(spec_.stimuli.size()) + " stimulus dimensions (" + join(names) + ")"};
  }
  std::size_t index = 0;
  for (std::size_t i = 0; i < stimulus.size(); ++i) {
    const std::vector<double>& vals = spec_.stimuli[i].values;
    std::size_t j = 0;
    while (j < vals.size() && !near_grid_value(stimulus[i], vals[j])) ++j;
    if (j == vals.size())
      return Error{"stimulus " + spec_.stimuli[i].name + " = " + fmt(stimulus[i]) +
                            " is not on the grid (" + describe_values(vals) + ")"};
    index += j * stimulus_strides_[i];
  }
  return index;
}

Status GridPosterior::update(const std::vector<double>& stimulus, int outcome) {
  if (outcome < 0 || outcome >= k_outcomes_)
    return Error{"outcome " + std::to_string(outcome) + " is out of range (0.." + std::to_string(k_outcomes_ - 1) +
                          ": " + join(spec_.outcomes) + ")"};
  const auto s = stimulus_index_of(stimulus);
  std::vector<double> row;
  const double* l = nullptr;
  if (s.ok()) {
    l = likelihood_row(s.value(), outcome);
  } else {
    if (!function_) return s.error();
    // Off the grid: evaluate the function at this stimulus for every point.
    const std::size_t np = spec_.parameters.size(), ns = spec_.stimuli.size();
    std::vector<double> theta(np), x(ns), p(static_cast<std::size_t>(k_outcomes_));
    for (std::size_t i = 0; i < ns; ++i) x[sorder_[i]] = stimulus[i];
    row.resize(n_params_);
    for (std::size_t n = 0; n < n_params_; ++n) {
      for (std::size_t i = 0; i < np; ++i)
        theta[porder_[i]] = spec_.parameters[i].values[(n / param_strides_[i]) % spec_.parameters[i].values.size()];
      function_->probabilities(theta.data(), x.data(), p.data());
      const double v = p[static_cast<std::size_t>(outcome)];
      if (!std::isfinite(v) || v < 0.0 || v > 1.0)
        return Error{"the psychometric function gives probability " + fmt(v) + " off the grid"};
      row[n] = v < kNegligible ? 0.0 : v;
    }
    l = row.data();
  }
  double mass = 0.0;
  for (std::size_t n = 0; n < n_params_; ++n) mass += posterior_[n] * l[n];
  if (!(mass > 0.0))
    return Error{"outcome '" + spec_.outcomes[static_cast<std::size_t>(outcome)] +
                          "' has probability 0 at every parameter point the posterior allows, at this stimulus"};
  apply_row(l, outcome);
  return {};
}

Status GridPosterior::update(const std::vector<double>& stimulus, const std::string& outcome) {
  const auto k = outcome_index(outcome);
  if (!k) return Error{"unknown outcome '" + outcome + "' (outcomes: " + join(spec_.outcomes) + ")"};
  return update(stimulus, static_cast<int>(*k));
}

void GridPosterior::update_index(std::size_t stimulus_index, int outcome) {
  CATRA_CHECK(stimulus_index < n_stimuli_, "update_index: stimulus index out of range");
  CATRA_CHECK(outcome >= 0 && outcome < k_outcomes_, "update_index: outcome out of range");
  apply_row(likelihood_row(stimulus_index, outcome), outcome);
}

void GridPosterior::apply_row(const double* l, int outcome) {
  ++responses_;
  ++counts_[static_cast<std::size_t>(outcome)];
  double mass = 0.0;
  for (std::size_t n = 0; n < n_params_; ++n) mass += posterior_[n] * l[n];
  if (!(mass > 0.0)) return;
  const double inv = 1.0 / mass;
  double kept = 0.0;
  for (std::size_t n = 0; n < n_params_; ++n) {
    const double v = posterior_[n] * l[n] * inv;
    posterior_[n] = v < kNegligible ? 0.0 : v;
    kept += posterior_[n];
  }
  // Renormalise what dropping negligible masses took away (at most N x 1e-150).
  if (kept != 1.0) for (double& v : posterior_) v /= kept;
  expected_dirty_ = true;
}

void GridPosterior::compute_expected_entropies() const {
  const std::size_t n_params = n_params_;
  const double* post = posterior_.data();
  if (kept_index_.empty()) {
    // H_k = log p_k - (1/p_k) sum u log u with u = post .* L_k, and
    // log u = log post + log L_k, so p_k H_k = p_k log p_k - a_k where
    // a_k = sum u (log post + log L_k): the search needs no logarithm.
    for (std::size_t n = 0; n < n_params; ++n) log_posterior_[n] = post[n] > 0.0 ? std::log(post[n]) : 0.0;
    const double* lp = log_posterior_.data();
    for (std::size_t s = 0; s < n_stimuli_; ++s) {
      double e = 0.0;
      for (int k = 0; k < k_outcomes_; ++k) {
        const double* l = likelihood_row(s, k);
        const double* ll = log_likelihood_row(s, k);
        // Four partial sums: independent chains the compiler can vectorise.
        double p0 = 0, p1 = 0, p2 = 0, p3 = 0, a0 = 0, a1 = 0, a2 = 0, a3 = 0;
        std::size_t n = 0;
        for (; n + 4 <= n_params; n += 4) {
          const double u0 = post[n] * l[n], u1 = post[n + 1] * l[n + 1];
          const double u2 = post[n + 2] * l[n + 2], u3 = post[n + 3] * l[n + 3];
          p0 += u0; p1 += u1; p2 += u2; p3 += u3;
          a0 += u0 * (lp[n] + ll[n]); a1 += u1 * (lp[n + 1] + ll[n + 1]);
          a2 += u2 * (lp[n + 2] + ll[n + 2]); a3 += u3 * (lp[n + 3] + ll[n + 3]);
        }
        for (; n < n_params; ++n) {
          const double u = post[n] * l[n];
          p0 += u;
          a0 += u * (lp[n] + ll[n]);
        }
        const double p = (p0 + p1) + (p2 + p3), a = (a0 + a1) + (a2 + a3);
        if (p > 0.0) e += p * std::log(p) - a;
      }
      expected_[s] = std::max(0.0, e);
    }
  } else {
    // Psi-marginal: the entropy is of m = the marginal of u over the
    // marginalised dimensions; p_k H_k = p_k log p_k - sum m log m.
    double* m = kept_scratch_.data();
    const std::uint32_t* idx = kept_index_.data();
    for (std::size_t s = 0; s < n_stimuli_; ++s) {
      double e = 0.0;
      for (int k = 0; k < k_outcomes_; ++k) {
        const double* l = likelihood_row(s, k);
        std::fill(kept_scratch_.begin(), kept_scratch_.end(), 0.0);
        for (std::size_t n = 0; n < n_params; ++n) m[idx[n]] += post[n] * l[n];
        double p = 0.0, a = 0.0;
        for (std::size_t j = 0; j < n_kept_; ++j) {
          p += m[j];
          if (m[j] > 0.0) a += m[j] * std::log(m[j]);
        }
        if (p > 0.0) e += p * std::log(p) - a;
      }
      expected_[s] = std::max(0.0, e);
    }
  }
  expected_dirty_ = false;
}

const std::vector<double>& GridPosterior::expected_entropies() const {
  if (expected_dirty_) compute_expected_entropies();
  return expected_;
}

StimulusChoice GridPosterior::next() const {
  const std::vector<double>& e = expected_entropies();
  const double least = *std::min_element(e.begin(), e.end());
  const double tol = spec_.tie_tolerance * std::abs(least);
  std::size_t s = 0;
  while (e[s] > least + tol) ++s;
  return StimulusChoice{s, stimulus_at(s), e[s]};
}

std::vector<double> GridPosterior::stimulus_at(std::size_t s) const {
  CATRA_CHECK(s < n_stimuli_, "stimulus_at: stimulus index out of range");
  std::vector<double> x(spec_.stimuli.size());
  for (std::size_t i = 0; i < x.size(); ++i)
    x[i] = spec_.stimuli[i].values[(s / stimulus_strides_[i]) % spec_.stimuli[i].values.size()];
  return x;
}

std::vector<double> GridPosterior::mode() const {
  const auto n = static_cast<std::size_t>(std::max_element(posterior_.begin(), posterior_.end()) - posterior_.begin());
  std::vector<double> theta(spec_.parameters.size());
  for (std::size_t i = 0; i < theta.size(); ++i)
    theta[i] = spec_.parameters[i].values[(n / param_strides_[i]) % spec_.parameters[i].values.size()];
  return theta;
}

std::vector<double> GridPosterior::marginal(std::size_t i) const {
  CATRA_CHECK(i < spec_.parameters.size(), "parameter index out of range");
  const std::size_t len = spec_.parameters[i].values.size();
  std::vector<double> m(len, 0.0);
  for (std::size_t n = 0; n < n_params_; ++n) m[(n / param_strides_[i]) % len] += posterior_[n];
  return m;
}

double GridPosterior::mean(std::size_t i) const {
  const std::vector<double>& v = spec_.parameters[i].values;
  if (v.size() == 1) return v[0];  // a fixed parameter: exactly its value
  const std::vector<double> m = marginal(i);
  double mu = 0.0, mass = 0.0;
  for (std::size_t j = 0; j < m.size(); ++j) {
    mu += m[j] * v[j];
    mass += m[j];
  }
  return mu / mass;  // divided by the mass, which rounding leaves a few ulps from 1
}

double GridPosterior::sd(std::size_t i) const {
  const std::vector<double>& v = spec_.parameters[i].values;
  if (v.size() == 1) return 0.0;
  const std::vector<double> m = marginal(i);
  const double mu = mean(i);
  double var = 0.0, mass = 0.0;
  for (std::size_t j = 0; j < m.size(); ++j) {
    var += m[j] * (v[j] - mu) * (v[j] - mu);
    mass += m[j];
  }
  return std::sqrt(var / mass);
}

double GridPosterior::quantile(std::size_t i, double q) const {
  const std::vector<double> m = marginal(i);
  const std::vector<double>& v = spec_.parameters[i].values;
  // Values need not be declared in order: the CDF runs over sorted values.
  std::vector<std::size_t> order(v.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return v[a] < v[b]; });
  double cdf = 0.0;
  for (std::size_t j : order) {
    cdf += m[j];
    if (cdf >= q - 1e-12) return v[j];
  }
  return v[order.back()];
}

std::pair<double, double> GridPosterior::credible_interval(std::size_t i, double mass) const {
  const double tail = 0.5 * (1.0 - mass);
  return {quantile(i, tail), quantile(i, 1.0 - tail)};
}

double GridPosterior::entropy() const {
  double h = 0.0;
  for (double p : posterior_)
    if (p > 0.0) h -= p * std::log(p);
  return h;
}

double GridPosterior::criterion_entropy() const {
  if (kept_index_.empty()) return entropy();
  std::vector<double> m(n_kept_, 0.0);
  for (std::size_t n = 0; n < n_params_; ++n) m[kept_index_[n]] += posterior_[n];
  double h = 0.0;
  for (double p : m)
    if (p > 0.0) h -= p * std::log(p);
  return h;
}

std::optional<std::size_t> GridPosterior::parameter_index(const std::string& name) const {
  for (std::size_t i = 0; i < spec_.parameters.size(); ++i)
    if (spec_.parameters[i].name == name) return i;
  return std::nullopt;
}

std::optional<std::size_t> GridPosterior::outcome_index(const std::string& name) const {
  for (std::size_t i = 0; i < spec_.outcomes.size(); ++i)
    if (spec_.outcomes[i] == name) return i;
  return std::nullopt;
}

}  // namespace catra::planner
