// Strategy bayes's candidate generator: the scan and brightness questions the
// planner scores at each step (bayes_strategy.h). At every test cell (a beam
// wholly inside the pupil): a single-pixel scan, and a brightness match
// against a clear, trusted reference cell at two levels, the test's
// predictive median and the opacity criterion.
//
// Wide dots (eye-model.md 4) are not offered: their answers are told (a human
// session may use them) through the statistically linearised footprint mean,
// but measured on the example eyes that likelihood is too weak to localise
// what a faded wide dot found, and planning with them ended e2-nuclear
// "clear" after 36 answers.
#pragma once

#include <optional>
#include <utility>
#include <vector>

#include "engine/core/stimulus.h"
#include "engine/procedures/bayes_covering.h"
#include "engine/procedures/bayes_lens_model.h"

namespace catra {

// Clear, trusted reference cells: the (at most six) test cells of lowest
// upper bound of attenuation, E[a] + 2 SD, with that bound, lowest first,
// among the cells probed themselves and believed clear (Covering::
// probed_clear; issue 26: a cell never probed is no reference). Empty before
// any such cell: then only scans are asked.
std::vector<std::pair<double, Cell>> reference_cells(const BayesLensModel& model, const NodeStats& averaged,
                                                     const Covering& covering);

// A one-pixel scan of cell c.
Stimulus scan_question(Cell c, double dwell_s);

// The test cell of lowest upper bound of attenuation, probed or not (the
// false-positive catch trial's cell before any reference exists: a catch's
// likelihood is exact and needs no reference).
Cell most_trusted_test_cell(const BayesLensModel& model, const NodeStats& averaged);

// The reference for test cell t: the lowest upper bound plus the
// Stiles-Crawford uncertainty their radius difference brings.
Cell reference_for(const BayesLensModel& model, const std::vector<std::pair<double, Cell>>& refs, Cell t);

// The covering's partner for target t (bayes_model.cpp): a test cell not yet
// asked kMaxCoveringMatches times whose beam would cover new cells, more than
// two criterion radii from t, with |r_t^2 - r_p^2| within what the
// Stiles-Crawford prior leaves at a tenth of the Weber fraction; the most new
// cover, then the nearest radius. None when no cell qualifies.
std::optional<Cell> covering_partner(const Covering& covering, const BayesLensModel& model,
                                     const std::vector<bool>& covered, Cell t);
// The covering's match of target t and its partner: at equal luminance, the
// test at its predictive median.
Stimulus partner_question(const BayesLensModel& model, const planner::GaussianField& g, Cell t, Cell partner);
// The match that covers test cell t when it has no partner
// (bayes_covering.h): at the opacity criterion's level against its reference.
Stimulus covering_question(const BayesLensModel& model, const planner::GaussianField& g,
                           const std::vector<std::pair<double, Cell>>& refs, Cell t);

// A brightness match of test cell t (dot radius k px) against `ref` at
// ln(L_test / L_ref) = log_ratio, the brighter dot at full white, clamped to
// the display's contrast ratio.
Stimulus brightness_question(const Prototype& prototype, Cell t, int k, Cell ref, double log_ratio);

// The questions to score under field g, in a fixed order (per test cell: the
// scan, then the brightness matches).
std::vector<Stimulus> field_questions(const BayesLensModel& model, const planner::GaussianField& g,
                                      const std::vector<std::pair<double, Cell>>& refs, double scan_dwell_s);

}  // namespace catra
