// Strategy `bayes` (issue 5): one posterior over the whole lens, and each next
// question the one expected to shrink the uncertainty of the requested maps
// the most per second of the person's time.
//
// The model (what the code below implements; numbers are population values of
// eye-model.md section 6 and studies/cohort-sources.md):
//
//  - Three hypotheses (prior 0.5 / 0.4 / 0.1). H0: no opacity; the lens is
//    clear up to a uniform haze a_h < the opacity criterion. H2: a uniform
//    cataract, a >= the criterion everywhere. Both are exact grids over a,
//    the Stiles-Crawford rho and the person's fading threshold
//    (uniform_lens_hypothesis.h). H1: opacities; a latent Gaussian field f over a lattice of nodes
//    (every cell on the phone and dual LCD, every third on the DLP, cells
//    between nodes bilinear), attenuation a = Phi(f) (the "sparse" prior: f
//    has a low mean, so the lens is clear nearly everywhere and a Matern-3/2
//    excursion of f makes a blob or a spoke; 5% of the lens opaque a priori,
//    the cohort's median opacity over a typical pupil), plus a common offset
//    (a uniform cataract) and rho as one more latent dimension. The "density"
//    prior is the same on the log optical density (a = 1 - exp(-exp(f)),
//    bayes_link.h: better calibrated over dense opacities, opt-in); the
//    "stationary" prior (a = f, Gaussian around a mild mean) is the
//    comparison issue 5 asked for; `BayesOptions::prior` selects them.
//  - Hyperparameters: three H1 fields with Matern length scales 0.5, 1 and
//    2 mm run side by side; each carries its model evidence (the product of
//    its answers' predictive probabilities) and the maps and stopping rules
//    average them by it (Bayesian model averaging over the length scale),
//    H1's evidence being their average. P(H0, H1, H2 | answers) follow from
//    the evidences.
//  - Likelihoods: the task models of eye-model.md 6 with the person's lapse
//    (0.04: the population's 0.02 and its fatigue) and Weber fraction (0.08,
//    its person-to-person CV folded in) at population values; the fading
//    threshold (prior N(0.3, 0.05^2)) and rho are inferred (latent
//    dimensions of every field); the
//    pupil radius comes first from its own QUEST+ posterior and enters as phi.
//  - Eye drift (bayes_eye_offset.h): from the realignments the session
//    records, the spread of the eye's offset at each answer; a one-pixel
//    answer is then about the lens around its cell: its pupil share is the
//    average over where the beam may have landed, and the spread of the
//    likelihood's argument over those places (an edge the eye may have
//    crossed) is added to its noise. With no realignment, answers are taken
//    at their cells.
//  - The person's reliability (map_set.h, Reliability): answers predicted
//    at 95% that went the other way, and with BayesOptions::catch_every the
//    explicit catch trials (a scan at the most trusted clear cell, one
//    beyond the pupil's edge) planned in bayes_model.cpp.
//  - Inference: assumed density filtering with exact projected quadrature
//    (planner/gaussian_field.h); `BayesInference::kLinearised` is the
//    extended-Kalman alternative it was compared with (docs/evaluation.md).
//
// The planner scores every question it could ask now: a single-pixel scan and
// a brightness match (two levels: the predictive median and the opacity
// criterion) at every cell whose beam lies inside the pupil, and on
// the dual LCD the next PSF match or contrast trial of the cells that need
// one. Uncertainty of the map set, U, is a sum over the cells inside the pupil
// of one term per requested map, each in units where 1 is "this cell is as
// uncertain as the target allows":
//     opacity:      4 Var(opaque_c)              (1 for a coin-flip cell)
//     attenuation:  Var(a_c) / target_sd^2
//     psf:          Var(beta_c)/t_b^2 + Var(ln sigma_c)/t_s^2   (opaque cells)
//     contrast:     Var(C_c) / t_c^2
// with the variances those of the mixture over H0 and H1. The score of a
// question is its expected reduction of U (global look-ahead: every cell's
// change, through the posterior covariance, in the spirit of GlobalMI / EAVC,
// Letham et al. 2022) divided by its expected response time (a passed scan
// costs the dwell, anything else a response time of 1.2 s).
//
// Stops at the response or time budget, when no question is worth 0.02 units
// per second once an opacity is believed present (and nothing is left
// unfound: P(an opacity of 3 cells where the maps say clear) <= 5%, Monte
// Carlo every 25th answer; until then, with the targets met, the planner only
// searches; when that probability has not fallen by a fifth in 250 answers
// the session ends with a warning stating it), when no opacity is believed
// at 95% (a healthy eye), in screening mode once cataract_present is decided
// either way at 95%, and otherwise once every requested map meets its target.
//
// Where each part lives: the model in bayes_lens_model.h (link in
// bayes_link.h), the candidates in bayes_candidates.h, the acquisition
// functions in planner/acquisition/look_ahead.h, the miss check in
// bayes_miss_check.h, the stopping rules in bayes_stopping.h, and the planner
// that puts them together (and the dual LCD's PSF and contrast
// measurements) in bayes_model.h.
//
// CATRA_BAYES_TRACE=1 in the environment prints one line per question on
// stderr (P(H1), the evidences, the targets' state, the question chosen);
// CATRA_BAYES_TRACE=2 also the nodes of highest miss risk at each check.
#pragma once

#include <map>
#include <memory>
#include <optional>
#include <set>
#include <vector>

#include "engine/core/map_set.h"
#include "engine/optics/prototype.h"
#include "engine/procedures/bayes_eye_offset.h"
#include "engine/procedures/measurement_method.h"
#include "engine/procedures/strategy.h"

namespace catra {

class BayesModel;  // the posterior (bayes_model.h)

class BayesStrategy final : public Strategy {
 public:
  BayesStrategy(Prototype prototype, SessionOptions options);
  ~BayesStrategy() override;

  std::optional<Stimulus> next() override;
  void tell(const Trial& trial) override;
  MapSet maps() const override;

 private:
  Prototype prototype_;
  SessionOptions options_;
  std::unique_ptr<MeasurementMethod> quest_;
  std::unique_ptr<PupilMeasure> pupil_;
  std::unique_ptr<BayesModel> model_;  // built when the pupil is known
  std::optional<Stimulus> planned_;    // next() is cached until told
  bool done_ = false;
  int trials_told_ = 0;
  int pupil_trials_ = 0;
  EyeOffsetModel offset_;     // the eye's drift, from the realignments
  double last_time_s_ = 0.0;  // session time after the last answer told
};

}  // namespace catra
