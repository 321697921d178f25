#include "engine/procedures/bayes_candidates.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <glm/geometric.hpp>

namespace catra {

namespace {

// E[a] + 2 SD at node n: how far a cell may be trusted as clear.
double attenuation_upper_bound(const NodeStats& st, int n) { return st.ea[n] + 2.0 * std::sqrt(st.va[n]); }

// The SD (log luminance) the Stiles-Crawford prior leaves on a match between
// beams whose squared radii differ by dr2_mm2: rho ln10 (r_i^2 - r_j^2).
double stiles_crawford_sd(double dr2_mm2) { return std::log(10.0) * BayesPopulation::kRhoSd * dr2_mm2; }

// The log luminance ratios of a one-pixel match of test t against ref under
// field g that put the test at its predictive median, and at the opacity
// criterion (a test beam of attenuation crit would look as bright as the
// reference).
struct MatchLevels {
  double median = 0.0, criterion = 0.0;
};
MatchLevels match_levels(const BayesLensModel& model, const planner::GaussianField& g, Cell t, Cell ref) {
  const double weber = BayesPopulation::weber();
  const planner::BinaryObservation o = model.observation(g, brightness_question(model.prototype(), t, 0, ref, 0.0), true);
  const double mu_u = g.moments(o.u).first;
  const double eta_at_zero = o.F(mu_u) + g.moments(o.zeta).first;
  const double eta_crit = std::log(1.0 - model.opacity_criterion()) / weber + (eta_at_zero - o.F(mu_u));
  return {-eta_at_zero * weber, -eta_crit * weber};
}

}  // namespace

Stimulus scan_question(Cell c, double dwell_s) {
  Stimulus s;
  s.task = Task::kScan;
  s.cell = c;
  s.dwell_s = dwell_s;
  return s;
}

Cell most_trusted_test_cell(const BayesLensModel& model, const NodeStats& st) {
  const NodeLattice& L = model.lattice();
  Cell out = L.tests.front();
  double best = std::numeric_limits<double>::infinity();
  for (const Cell& t : L.tests) {
    const double upper = attenuation_upper_bound(st, L.index.at(t));
    if (upper < best) best = upper, out = t;
  }
  return out;
}

std::vector<std::pair<double, Cell>> reference_cells(const BayesLensModel& model, const NodeStats& st,
                                                     const Covering& covering) {
  std::vector<std::pair<double, Cell>> refs;
  for (const Cell& c : model.lattice().tests) {
    if (!covering.probed_clear(c, st, kReferenceBelief)) continue;
    refs.emplace_back(attenuation_upper_bound(st, model.lattice().index.at(c)), c);
  }
  std::sort(refs.begin(), refs.end());
  if (refs.size() > 6) refs.resize(6);
  return refs;
}

Cell reference_for(const BayesLensModel& model, const std::vector<std::pair<double, Cell>>& refs, Cell t) {
  const double rt2 = glm::dot(model.xy(t), model.xy(t));
  Cell out = refs.front().second;
  double best = std::numeric_limits<double>::infinity();
  for (const auto& [upper, c] : refs) {
    if (c == t) continue;
    const double v = upper + stiles_crawford_sd(std::abs(rt2 - glm::dot(model.xy(c), model.xy(c))));
    if (v < best) best = v, out = c;
  }
  return out;
}

Stimulus brightness_question(const Prototype& prototype, Cell t, int k, Cell ref, double log_ratio) {
  const double lo = std::log(1.0 / prototype.contrast_ratio);
  log_ratio = std::clamp(log_ratio, lo, -lo);
  Stimulus s;
  s.task = Task::kBrightness;
  s.cell = t;
  s.dot_radius_px = k;
  s.reference_cell = ref;
  s.luminance_rel = log_ratio >= 0.0 ? 1.0 : std::exp(log_ratio);
  s.reference_luminance_rel = log_ratio >= 0.0 ? std::exp(-log_ratio) : 1.0;
  return s;
}

std::optional<Cell> covering_partner(const Covering& covering, const BayesLensModel& model,
                                     const std::vector<bool>& covered, Cell t) {
  const double max_dr2 = 0.1 * BayesPopulation::weber() / stiles_crawford_sd(1.0);
  const glm::dvec2 xt = model.xy(t);
  const double rt2 = glm::dot(xt, xt);
  std::optional<Cell> out;
  int best_new = 0;
  double best_dr2 = std::numeric_limits<double>::infinity();
  for (const Cell& p : model.lattice().tests) {
    if (p == t || covering.matches(p) >= kMaxCoveringMatches) continue;
    const glm::dvec2 xp = model.xy(p);
    if (glm::length(xp - xt) <= 2.0 * covering.radius_mm()) continue;
    const double dr2 = std::abs(glm::dot(xp, xp) - rt2);
    if (dr2 > max_dr2) continue;
    const int k = covering.new_cover(p, covered);
    if (k > best_new || (k == best_new && k > 0 && dr2 < best_dr2)) best_new = k, best_dr2 = dr2, out = p;
  }
  return out;
}

Stimulus covering_question(const BayesLensModel& model, const planner::GaussianField& g,
                           const std::vector<std::pair<double, Cell>>& refs, Cell t) {
  const Cell ref = reference_for(model, refs, t);
  return brightness_question(model.prototype(), t, 0, ref, match_levels(model, g, t, ref).criterion);
}

Stimulus partner_question(const BayesLensModel& model, const planner::GaussianField& g, Cell t, Cell partner) {
  return brightness_question(model.prototype(), t, 0, partner, match_levels(model, g, t, partner).median);
}

std::vector<Stimulus> field_questions(const BayesLensModel& model, const planner::GaussianField& g,
                                      const std::vector<std::pair<double, Cell>>& refs, double scan_dwell_s) {
  std::vector<Stimulus> out;
  for (const Cell& t : model.lattice().tests) {
    out.push_back(scan_question(t, scan_dwell_s));
    if (refs.empty() || (refs.size() < 2 && refs.front().second == t)) continue;
    const Cell ref = reference_for(model, refs, t);
    if (ref == t) continue;
    const MatchLevels levels = match_levels(model, g, t, ref);
    out.push_back(brightness_question(model.prototype(), t, 0, ref, levels.median));
    out.push_back(brightness_question(model.prototype(), t, 0, ref, levels.criterion));
  }
  return out;
}

}  // namespace catra
