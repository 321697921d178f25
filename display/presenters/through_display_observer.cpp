#include "display/presenters/through_display_observer.h"

#include "display/layout/frame_decoder.h"

namespace catra {

Response ThroughDisplayObserver::respond(const Presented& reported, int trial_index) {
  auto seen = decode_frames(display_.layout(), display_.last_captured());
  // Frames that cannot be read are a display bug, not bad input.
  CATRA_CHECK(seen.ok(), seen.ok() ? "" : "the captured frames of trial " + std::to_string(trial_index) +
                                              " cannot be read: " + seen.error().message);
  const Presented& p = seen.value();
  const Stimulus& a = p.stimulus;
  const Stimulus& b = reported.stimulus;
  if (a.cell != b.cell || a.reference_cell != b.reference_cell || a.luminance_rel != b.luminance_rel ||
      a.reference_luminance_rel != b.reference_luminance_rel || a.ring_radius_mm != b.ring_radius_mm ||
      a.contrast != b.contrast || a.orientation != b.orientation || a.model_beta != b.model_beta ||
      a.model_sigma_deg != b.model_sigma_deg || a.dot_radius_px != b.dot_radius_px || p.lens_xy_mm != reported.lens_xy_mm) {
    ++mismatches_;
  }
  return person_.respond(p, trial_index);
}

}  // namespace catra
