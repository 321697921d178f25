#include "engine/procedures/bayes_strategy.h"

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
  planned_ = model_->plan(trials_told_);
  if (!planned_) done_ = true;
  return planned_;
}

void BayesStrategy::tell(const Trial& trial) {
  ++trials_told_;
  planned_.reset();
  if (!model_) {
    pupil_->tell(trial.presented.stimulus.ring_radius_mm, trial.response.yes);
    ++pupil_trials_;
    // Enough when the radius is known to 0.07 mm (a beam's width on the
    // phone): the field's likelihoods carry phi, and its test cells keep two
    // SDs from the edge.
    if (pupil_->done() || (pupil_trials_ >= 6 && pupil_->radius_mm().sd <= 0.07)) model_ = std::make_unique<BayesModel>(prototype_, options_, pupil_->radius_mm(), *quest_);
    return;
  }
  model_->tell(trial);
}

MapSet BayesStrategy::maps() const {
  MapSet m;
  m.prototype = prototype_.name;
  m.strategy = "bayes";
  m.seed = options_.seed;
  m.opacity_criterion = options_.opacity_criterion;
  m.pupil_radius_mm = pupil_->radius_mm();
  m.pitch_mm = scan_pitch_mm(prototype_);
  m.beam_radius_mm = beam_radius_mm(prototype_, 0);
  if (model_) {
    model_->fill(m);
    m.stop_reason = model_->stop_reason();
  } else {
    m.summary.warnings.push_back("the session ended while measuring the pupil: no map yet");
  }
  return m;
}

}  // namespace catra
