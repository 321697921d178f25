// Must not compile: the studies use the display's layout only and link no
// OpenGL, so the presenters' headers are not on their include path.
#include "display/presenters/offscreen_presenter.h"
