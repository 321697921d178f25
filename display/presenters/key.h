// The keys a session listens to, and a key press with its time. The window
// presenter (window_presenter.h) reports them; key_map.h says which key means
// what for each task; glfw_keys.h maps GLFW's key codes onto them.
#pragma once

namespace catra {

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

}  // namespace catra
