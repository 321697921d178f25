// What both presenters require of a FrameSet before any of it reaches the GL:
// every slice carries each programmable layer of the prototype at that
// layer's pixel grid, and the timing makes sense. A mismatch is bad input
// (a FrameSet built for another prototype), reported as a value.
#pragma once

#include "display/layout/frames.h"
#include "engine/base/error.h"
#include "engine/optics/prototype.h"

namespace catra {

// True when the prototype's near layer is a screen the presenters draw
// (a dual-LCD prototype); a pinhole mask is not drawn.
bool has_near_screen(const Prototype& prototype);

// An Error naming the slice, the layer and the rule broken: no slices, a
// bit depth outside 1..16, a layer image of the wrong size, a near image on
// a pinhole-mask prototype or none on a dual-LCD one, slice_s <= 0 with more
// than one slice, or hold_s < 0. Code values are checked on upload.
Status check_frames(const Prototype& prototype, const FrameSet& frames);

}  // namespace catra
