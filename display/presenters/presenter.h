// Presenters put a FrameSet on screens. Two kinds share one OpenGL renderer
// (display/presenters/gl_renderer.h): the window presenter (GLFW, full-screen windows on
// chosen monitors, one per layer, vsync, slices timed to display frames,
// keyboard input) and the offscreen presenter (no visible window: EGL's
// surfaceless platform, frame-buffer objects, read back as images).
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "display/layout/frames.h"
#include "engine/base/error.h"
#include "engine/optics/prototype.h"

namespace catra {

// The keys a session listens to (display/presenters/key_map.h documents which key means
// what for each task).
enum class Key {
  kNone,
  kDigit0, kDigit1, kDigit2, kDigit3, kDigit4, kDigit5, kDigit6, kDigit7, kDigit8, kDigit9,  // row or keypad
  kLeft, kRight, kUp, kDown,
  kEnter,   // Enter or keypad Enter
  kSpace,
  kPlus,    // + or keypad +
  kMinus,   // - or keypad -
  kPause,   // P or keypad .
  kQuit,    // Escape or Q
  kYes,     // Y
  kNo,      // N
};

struct KeyEvent {
  Key key = Key::kNone;
  double time_s = 0.0;  // since the frames went up (the first slice's first frame)
};

// Renders FrameSets into images without a window.
class OffscreenPresenter {
 public:
  // Fails with a message when no EGL display can be made (no Mesa/GL driver).
  static Result<std::unique_ptr<OffscreenPresenter>> create(const Prototype& prototype);
  virtual ~OffscreenPresenter() = default;
  // Draws every slice of every layer through the GL pipeline and reads it back.
  virtual Result<std::vector<FrameSlice>> render(const FrameSet& frames) = 0;
};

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
