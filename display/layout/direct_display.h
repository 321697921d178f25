// The display in direct mode: no window, but the same decisions a real
// presenter makes about what can be shown (StimulusLayout::shown): the
// far-layer pixel nearest to the asked lens position (inverse Eq. 1), the
// footprint of the dot, the luminance levels the layer's transfer curve and
// bit depth allow, the pupil ring's achievable radius, the Landolt C's code
// and the PSF model pattern's moments. The Presented it returns is what the
// observer and the planner see.
#pragma once

#include "display/layout/stimulus_layout.h"
#include "engine/core/session_parts.h"
#include "engine/optics/prototype.h"

namespace catra {

class DirectDisplay final : public Display {
 public:
  explicit DirectDisplay(Prototype prototype, LayoutOptions options = {});
  Presented present(const Stimulus& stimulus) override { return layout_.shown(stimulus); }
  const StimulusLayout& layout() const { return layout_; }

 private:
  StimulusLayout layout_;
};

}  // namespace catra
