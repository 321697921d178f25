#include "engine/procedures/bayes_strategy.h"

#include <cmath>
#include <cstdio>

#include "engine/optics/geometry.h"
#include "engine/procedures/bayes_model.h"
#include "engine/procedures/quest_method.h"

namespace catra {

BayesStrategy::BayesStrategy(Prototype prototype, SessionOptions options)
    : prototype_(std::move(prototype)),
      options_(std::move(options)),
      quest_(std::make_unique<QuestMethod>(prototype_)),
      pupil_(quest_->pupil()) {}

BayesStrategy::~BayesStrategy() = default;

std::optional<Stimulus> BayesStrategy::next() {
  if (done_) return std::nullopt;
  if (planned_) return planned_;
  if (!model_) {
    // The pupil first, by its own QUEST+ posterior: every other likelihood
    // needs phi, the share of a beam inside it.
    Stimulus s;
    s.task = Task::kPupil;
    s.ring_radius_mm = pupil_->ring_radius_mm();
    planned_ = s;
    return planned_;
  }
  const double sd_mm = offset_.offset_sd_mm(last_time_s_);
  model_->advance_eye(false, sd_mm * sd_mm, offset_.offset_bound_mm());
  planned_ = model_->plan(trials_told_);
  if (!planned_) done_ = true;
  return planned_;
}

void BayesStrategy::tell(const Trial& trial) {
  ++trials_told_;
  planned_.reset();
  offset_.tell(trial);
  last_time_s_ = trial.session_time_s;
  if (!model_) {
    pupil_->tell(trial.presented.stimulus.ring_radius_mm, trial.response.yes);
    ++pupil_trials_;
    // Enough when the radius is known to 0.07 mm (a beam's width on the
    // phone): the field's likelihoods carry phi, and its test cells keep two
    // SDs from the edge.
    if (pupil_->done() || (pupil_trials_ >= 6 && pupil_->radius_mm().sd <= 0.07)) model_ = std::make_unique<BayesModel>(prototype_, options_, pupil_->radius_mm(), *quest_);
    return;
  }
  // The answer was given where the eye was when the stimulus was shown.
  const double sd_mm = offset_.offset_sd_mm(trial.session_time_s - trial.response.response_time_s);
  model_->advance_eye(trial.response.realigned, sd_mm * sd_mm, offset_.offset_bound_mm());
  model_->tell(trial);
}

MapSet BayesStrategy::maps() const {
  MapSet m;
  m.prototype = prototype_.name;
  m.strategy = "bayes";
  m.opacity_criterion = options_.opacity_criterion;
  m.pupil_radius_mm = pupil_->radius_mm();
  m.pitch_mm = scan_pitch_mm(prototype_);
  m.beam_radius_mm = beam_radius_mm(prototype_, 0);
  if (model_) {
    model_->fill(m);
    m.stop_reason = model_->stop_reason();
    if (offset_.realignments() > 0) {
      char line[400];
      std::snprintf(line, sizeof line,
                    "the eye drifted (%d realignments; about %.2f mm per sqrt(minute) from their rate): answers count "
                    "for less where the eye may have carried the beam across an edge or into the iris (offset SD up to "
                    "%.2f mm); edges are placed no better than that",
                    offset_.realignments(), offset_.drift_mm_per_sqrt_min(),
                    std::sqrt(EyeOffsetModel::kQuasiStationaryVariance) * offset_.offset_bound_mm());
      m.summary.warnings.push_back(line);
    }
  } else {
    m.summary.warnings.push_back("the session ended while measuring the pupil: no map yet");
  }
  return m;
}

}  // namespace catra
