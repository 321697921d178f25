// The offscreen presenter puts a FrameSet through the same OpenGL renderer
// as the windows (gl_renderer.h) with no visible window: EGL's surfaceless
// platform, frame-buffer objects, read back as images. Tests, the reference
// frames and `--display offscreen` sessions use it.
#pragma once

#include <memory>
#include <vector>

#include "display/layout/frames.h"
#include "engine/base/error.h"
#include "engine/optics/prototype.h"

namespace catra {

// Renders FrameSets into images without a window.
class OffscreenPresenter {
 public:
  // Fails with a message when no EGL display can be made (no Mesa/GL driver).
  static Result<std::unique_ptr<OffscreenPresenter>> create(const Prototype& prototype);
  virtual ~OffscreenPresenter() = default;
  // Draws every slice of every layer through the GL pipeline and reads it back.
  virtual Result<std::vector<FrameSlice>> render(const FrameSet& frames) = 0;
};

}  // namespace catra
