#include "display/presenters/window_tiling.h"

#include <algorithm>
#include <cstddef>

namespace catra {

std::vector<WindowRect> tile_windows(const WindowRect& work_area, const std::vector<WindowRect>& windows) {
  std::vector<WindowRect> placed = windows;
  if (windows.empty()) return placed;
  int total_w_px = 0, max_w_px = 0, total_h_px = 0, max_h_px = 0;
  for (const WindowRect& w : windows) {
    total_w_px += w.width_px;
    max_w_px = std::max(max_w_px, w.width_px);
    total_h_px += w.height_px + kTitleBar_px;
    max_h_px = std::max(max_h_px, w.height_px + kTitleBar_px);
  }
  const int top_px = work_area.y_px + kTitleBar_px;
  if (total_w_px <= work_area.width_px && max_h_px <= work_area.height_px) {
    int x_px = work_area.x_px;
    for (WindowRect& w : placed) {
      w.x_px = x_px;
      w.y_px = top_px;
      x_px += w.width_px;
    }
    return placed;
  }
  if (total_h_px <= work_area.height_px && max_w_px <= work_area.width_px) {
    int y_px = top_px;
    for (WindowRect& w : placed) {
      w.x_px = work_area.x_px;
      w.y_px = y_px;
      y_px += w.height_px + kTitleBar_px;
    }
    return placed;
  }
  // Cascade: window k of n at the fraction k / (n - 1) of the free room
  // between the top-left and bottom-right corners.
  const std::size_t n = placed.size();
  for (std::size_t k = 0; k < n; ++k) {
    WindowRect& w = placed[k];
    const double f = n == 1 ? 0.0 : static_cast<double>(k) / static_cast<double>(n - 1);
    const int free_x_px = std::max(0, work_area.width_px - w.width_px);
    const int free_y_px = std::max(0, work_area.height_px - kTitleBar_px - w.height_px);
    w.x_px = work_area.x_px + static_cast<int>(f * free_x_px);
    w.y_px = top_px + static_cast<int>(f * free_y_px);
  }
  return placed;
}

}  // namespace catra
