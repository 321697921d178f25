// The window presenter puts a FrameSet on screens: GLFW full-screen windows
// on chosen monitors, one per programmable layer, drawn by the OpenGL
// renderer (gl_renderer.h), vsync, slices timed to display frames, keyboard
// input (key.h).
#pragma once

#include <memory>

#include "display/layout/frames.h"
#include "display/presenters/key.h"
#include "engine/base/error.h"
#include "engine/optics/prototype.h"

namespace catra {

struct WindowOptions {
  int far_monitor = 0;   // GLFW monitor index of the far layer
  int near_monitor = 1;  // of the near layer (dual LCD)
  bool windowed = false; // plain windows instead of full screen (checking a build on one monitor)
};

// Full-screen windows, one per programmable layer.
class WindowPresenter {
 public:
  // Fails with a message when there is no X display, too few monitors (with
  // the hint to use `windowed`), or no OpenGL 3.3 context.
  static Result<std::unique_ptr<WindowPresenter>> open(const Prototype& prototype, const WindowOptions& options);
  virtual ~WindowPresenter() = default;

  // Shows the frames, slices alternating in time with the display's frames
  // (vsync), until a key is pressed, `frames.hold_s` passes (returns Key::kNone
  // then), or `timeout_s` (> 0) passes. A closed window returns Key::kQuit.
  virtual Result<KeyEvent> show(const FrameSet& frames, double timeout_s = 0.0) = 0;
  // The layers as the GL last drew them, read back from the windows' back
  // buffers (tests compare them with reference images).
  virtual Result<FrameSlice> read_back() = 0;
  virtual double refresh_hz() const = 0;
  // The display frames the last show() put up; frame n showed slice
  // (n / frames_per_slice) % slices, frames_per_slice = max(1, round(slice_s *
  // refresh_hz())), so the last one showed that slice for n = frames_shown() - 1.
  virtual long frames_shown() const = 0;
};

}  // namespace catra
