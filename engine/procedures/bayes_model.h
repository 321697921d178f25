// The posterior of strategy `bayes` over the whole lens and its planner (the
// model is described in bayes_strategy.h). Built once the pupil is known.
#pragma once

#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "engine/core/map_set.h"
#include "engine/core/stimulus.h"
#include "engine/optics/prototype.h"
#include "engine/procedures/measurement_method.h"
#include "engine/procedures/strategy.h"

namespace catra {

class BayesModel {
 public:
  BayesModel(const Prototype& prototype, const SessionOptions& options, Estimate pupil_radius_mm,
             const MeasurementMethod& quest);
  ~BayesModel();

  // The best question now, or nothing when a stopping rule holds.
  std::optional<Stimulus> plan(int trial_index);
  void tell(const Trial& trial);
  // The eye at the next stimulus (BayesLensModel::advance_eye).
  void advance_eye(bool recentred, double offset_variance_mm2, double bound_mm);
  // Fills cells, summary and warnings.
  void fill(MapSet& maps) const;
  // Why plan() stopped ("" while it has not).
  const std::string& stop_reason() const { return stop_reason_; }

  // P(cataract_present) as reported.
  double p_cataract() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::string stop_reason_;
};

}  // namespace catra
