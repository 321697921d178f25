// What the frames of one stimulus really show on a prototype, in words for a
// person checking a build of the hardware (`catra display`): the pixels lit,
// the levels shown against those asked, and what the layers can resolve there
// (luminance steps of whole codes, achievable ring radii, the near layer's
// pixel in visual degrees). Nothing finer than the hardware shows is claimed.
#pragma once

#include <string>
#include <vector>

#include "display/layout/stimulus_layout.h"

namespace catra {

// The stimulus of each kind `catra display` draws unless told otherwise (and
// the reference-image tests use): a test cell about 1 mm off the axis, a
// reference cell on the other side, a 2 mm pupil ring, a C of contrast 0.3
// opening up, a PSF model of beta 0.5 and sigma 2 degrees.
Stimulus example_stimulus(const Prototype& prototype, Task task);

std::vector<std::string> describe_stimulus(const StimulusLayout& layout, const Stimulus& asked);

}  // namespace catra
