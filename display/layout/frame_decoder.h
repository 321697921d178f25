// Reads back what a set of captured frames shows, as a Presented: the lit
// far-layer pixels mapped to the lens through the geometry (Eq. 1), the
// luminance from the pixel codes through the transfer curve, the near layer's
// pattern (pinhole, Landolt C and its orientation, the PSF model's moments).
// Only the task and the number of answers (what the person was told) and the
// hold time come from the FrameSet's metadata; everything else from pixels.
//
// The simulated-through-display observer answers what this decodes; a session
// in that mode equals the direct one exactly when the display draws what the
// planner asked for (StimulusLayout::shown).
#pragma once

#include "display/layout/frames.h"
#include "display/layout/stimulus_layout.h"
#include "engine/base/error.h"
#include "engine/core/stimulus.h"

namespace catra {

// An Error names what the frames do not show as expected (no dot, two dots,
// a ragged ring, a slice missing, ...).
Result<Presented> decode_frames(const StimulusLayout& layout, const FrameSet& captured);

}  // namespace catra
