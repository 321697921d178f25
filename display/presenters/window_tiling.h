// Where plain windows (--windowed) go on one screen: a try-out of a
// prototype without its device, where the layers' windows must all be seen
// whole. A dual LCD's two 1280 x 1024 layers do not fit side by side on a
// 1920 x 1200 screen, and the near window used to open beside the far one,
// partly off screen, cutting its instructions (issue 15). Pure arithmetic,
// so that it is tested without a display; the windows are never scaled (the
// read-back compares their pixels with the frames 1:1).
#pragma once

#include <vector>

namespace catra {

struct WindowRect {
  int x_px = 0;  // client area's top-left corner, screen coordinates
  int y_px = 0;
  int width_px = 0;
  int height_px = 0;
};

// Title bar allowance above each window's client area.
constexpr int kTitleBar_px = 30;

// Places windows of the given client sizes (their x/y ignored) inside
// `work_area` (the screen less panels, glfwGetMonitorWorkarea): side by side
// when they fit in its width, else one above the other when they fit in its
// height, else cascaded from the top-left to the bottom-right corner so that
// each window is whole on screen, the later over the earlier (partly
// covering it: the dual LCD's near window, which carries the instructions,
// covers about 640 x 880 px of the far one on a 1920 x 1200 screen; what a
// covered window's read-back holds there is up to the window system). A
// window larger than the work area starts at its top-left corner.
std::vector<WindowRect> tile_windows(const WindowRect& work_area, const std::vector<WindowRect>& windows);

}  // namespace catra
