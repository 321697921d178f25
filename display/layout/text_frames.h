// Instruction and pause screens: lines of text drawn (OpenImageIO's
// render_text, the DejaVu Sans font of Debian's fonts-dejavu-core) into the
// layer a person can read. On a dual-LCD prototype that is the near layer, at
// the lens's focal plane and so in focus, with the far layer white behind
// it; on a pinhole-mask prototype the far layer, read before the eye goes to
// the device (the operator's terminal shows the same lines).
#pragma once

#include <string>
#include <vector>

#include "display/layout/frames.h"
#include "engine/base/error.h"
#include "engine/optics/prototype.h"

namespace catra {

// The font of every text catra draws (instructions, contact sheets).
inline constexpr const char* kTextFontPath = "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf";

Result<FrameSet> text_frames(const Prototype& prototype, const std::vector<std::string>& lines);

}  // namespace catra
