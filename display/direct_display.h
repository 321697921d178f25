// The display in direct mode: no window, but the same decisions a real
// presenter makes about what can be shown (prototypes.md): the far-layer pixel
// nearest to the asked lens position (inverse Eq. 1), the footprint of the dot,
// and the luminance levels the layer's transfer curve and bit depth allow.
// The Presented it returns is what the observer and the planner see.
#pragma once

#include "engine/core/session_parts.h"
#include "engine/optics/prototype.h"
#include "engine/optics/transfer_curve.h"

namespace catra {

class DirectDisplay final : public Display {
 public:
  explicit DirectDisplay(Prototype prototype);
  Presented present(const Stimulus& stimulus) override;

 private:
  Prototype prototype_;
  TransferCurve curve_;
};

}  // namespace catra
