#include "display/presenters/glfw_keys.h"

#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>

namespace catra {

Key key_from_glfw(int glfw_key) {
  // The digit keys and the keypad digits are contiguous runs in GLFW.
  if (glfw_key >= GLFW_KEY_0 && glfw_key <= GLFW_KEY_9) {
    return static_cast<Key>(static_cast<int>(Key::kDigit0) + (glfw_key - GLFW_KEY_0));
  }
  if (glfw_key >= GLFW_KEY_KP_0 && glfw_key <= GLFW_KEY_KP_9) {
    return static_cast<Key>(static_cast<int>(Key::kDigit0) + (glfw_key - GLFW_KEY_KP_0));
  }
  switch (glfw_key) {
    case GLFW_KEY_LEFT: return Key::kLeft;
    case GLFW_KEY_RIGHT: return Key::kRight;
    case GLFW_KEY_UP: return Key::kUp;
    case GLFW_KEY_DOWN: return Key::kDown;
    case GLFW_KEY_ENTER:
    case GLFW_KEY_KP_ENTER: return Key::kEnter;
    case GLFW_KEY_SPACE: return Key::kSpace;
    case GLFW_KEY_EQUAL:
    case GLFW_KEY_KP_ADD: return Key::kPlus;
    case GLFW_KEY_MINUS:
    case GLFW_KEY_KP_SUBTRACT: return Key::kMinus;
    case GLFW_KEY_P:
    case GLFW_KEY_KP_DECIMAL: return Key::kPause;
    case GLFW_KEY_ESCAPE:
    case GLFW_KEY_Q: return Key::kQuit;
    case GLFW_KEY_Y: return Key::kYes;
    case GLFW_KEY_N: return Key::kNo;
    default: return Key::kNone;
  }
}

}  // namespace catra
