// A simulated person who sees only the captured frames (the check that
// the display draws what the planner asked for): each trial's frames are
// decoded (frame_decoder.h: lit pixels mapped back to the lens through the
// geometry, luminance from the codes) and the decoded Presented, not the
// display's report, goes to the wrapped observer. A session in this mode
// gives the same maps as the direct one exactly when the two agree.
#pragma once

#include "display/presenters/offscreen_display.h"
#include "engine/core/session_parts.h"

namespace catra {

class ThroughDisplayObserver final : public Observer {
 public:
  ThroughDisplayObserver(Observer& person, const OffscreenDisplay& display) : person_(person), display_(display) {}
  Response respond(const Presented& reported, int trial_index) override;
  double session_time_s() const override { return person_.session_time_s(); }
  int realignments() const override { return person_.realignments(); }
  Status replay(const Trial& logged) override { return person_.replay(logged); }
  // Trials whose decoded frames differed from the display's report.
  int mismatches() const { return mismatches_; }

 private:
  Observer& person_;
  const OffscreenDisplay& display_;
  int mismatches_ = 0;
};

}  // namespace catra
