// Which GLFW key is which session Key (key.h): the digit row and the
// keypad give the same digits, Enter, + and - come from either, P or keypad
// "." pause, Escape or Q quit. GLFW names keys by their place on a US
// keyboard; "+" is the key that carries it there (GLFW_KEY_EQUAL).
#pragma once

#include "display/presenters/key.h"

namespace catra {

// Key::kNone for a key a session does not listen to.
Key key_from_glfw(int glfw_key);

}  // namespace catra
