#include "engine/procedures/bayes_candidates.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <glm/geometric.hpp>

namespace catra {

std::vector<std::pair<double, Cell>> reference_cells(const BayesLensModel& model, const NodeStats& st,
                                                     const Covering& covering) {
  std::vector<std::pair<double, Cell>> refs;
  for (const Cell& c : model.lattice().tests) {
    if (!covering.probed_clear(c, st, kReferenceBelief)) continue;
    const int n = model.lattice().index.at(c);
    refs.emplace_back(st.ea[n] + 2.0 * std::sqrt(st.va[n]), c);
  }
  std::sort(refs.begin(), refs.end());
  if (refs.size() > 6) refs.resize(6);
  return refs;
}

Cell reference_for(const BayesLensModel& model, const std::vector<std::pair<double, Cell>>& refs, Cell t) {
  const double kLn10 = std::log(10.0);
  const double rt2 = glm::dot(model.xy(t), model.xy(t));
  Cell out = refs.front().second;
  double best = std::numeric_limits<double>::infinity();
  for (const auto& [upper, c] : refs) {
    if (c == t) continue;
    const double v = upper + kLn10 * BayesPopulation::kRhoSd * std::abs(rt2 - glm::dot(model.xy(c), model.xy(c)));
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

Stimulus covering_question(const BayesLensModel& model, const planner::GaussianField& g,
                           const std::vector<std::pair<double, Cell>>& refs, Cell t) {
  const double weber = BayesPopulation::weber();
  const Cell ref = reference_for(model, refs, t);
  const planner::BinaryObservation o = model.observation(g, brightness_question(model.prototype(), t, 0, ref, 0.0), true);
  const double mu_u = g.moments(o.u).first;
  const double eta_at_zero = o.F(mu_u) + g.moments(o.zeta).first;
  const double eta_crit = std::log(1.0 - model.opacity_criterion()) / weber + (eta_at_zero - o.F(mu_u));
  return brightness_question(model.prototype(), t, 0, ref, -eta_crit * weber);
}

std::vector<Stimulus> field_questions(const BayesLensModel& model, const planner::GaussianField& g,
                                      const std::vector<std::pair<double, Cell>>& refs, double scan_dwell_s) {
  const double weber = BayesPopulation::weber();
  std::vector<Stimulus> out;
  for (const Cell& t : model.lattice().tests) {
    Stimulus scan;
    scan.task = Task::kScan;
    scan.cell = t;
    scan.dwell_s = scan_dwell_s;
    out.push_back(scan);
    if (refs.empty() || (refs.size() < 2 && refs.front().second == t)) continue;
    const Cell ref = reference_for(model, refs, t);
    if (ref == t) continue;
    // The level that puts the test at its predictive median, and the one at
    // the opacity criterion.
    const int k = 0;
    const planner::BinaryObservation o = model.observation(g, brightness_question(model.prototype(), t, k, ref, 0.0), true);
    const double mu_u = g.moments(o.u).first;
    const double eta_at_zero = o.F(mu_u) + g.moments(o.zeta).first;
    out.push_back(brightness_question(model.prototype(), t, k, ref, -eta_at_zero * weber));
    const double eta_crit = std::log(1.0 - model.opacity_criterion()) / weber + (eta_at_zero - o.F(mu_u));
    out.push_back(brightness_question(model.prototype(), t, k, ref, -eta_crit * weber));
  }
  return out;
}

}  // namespace catra
