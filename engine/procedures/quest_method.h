// The QUEST+ measurement method (strategy `quest`, issue 4): the paper's
// hierarchy with every per-cell measurement an adaptive grid posterior.
#pragma once

#include <map>
#include <memory>

#include "engine/optics/transfer_curve.h"
#include "engine/procedures/measurement_method.h"

namespace catra {

namespace planner {
class GridPosterior;
}

class QuestMethod final : public MeasurementMethod {
 public:
  explicit QuestMethod(const Prototype& prototype);
  ~QuestMethod() override;
  std::unique_ptr<PupilMeasure> pupil() const override;
  std::unique_ptr<MatchMeasure> brightness(double min_log_ratio, double max_log_ratio) const override;
  std::unique_ptr<PsfMeasure> psf(double start_beta) const override;
  std::unique_ptr<ContrastMeasure> contrast(int orientations) const override;

 private:
  struct Grids;
  const Grids& grids() const;
  const planner::GridPosterior& contrast_grid(int orientations) const;
  TransferCurve curve_;
  // Built on first use and copied for each measurement (the likelihood
  // tables do not depend on the cell).
  mutable std::unique_ptr<Grids> grids_;
};

}  // namespace catra
