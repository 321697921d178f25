// Plain windows on one screen (display/presenters/window_tiling.h): every
// window whole inside the work area, never overlapping where they fit.
#include <gtest/gtest.h>

#include "display/presenters/window_tiling.h"

namespace catra {
namespace {

bool inside(const WindowRect& w, const WindowRect& area) {
  return w.x_px >= area.x_px && w.y_px - kTitleBar_px >= area.y_px &&
         w.x_px + w.width_px <= area.x_px + area.width_px && w.y_px + w.height_px <= area.y_px + area.height_px;
}

bool overlap(const WindowRect& a, const WindowRect& b) {
  return a.x_px < b.x_px + b.width_px && b.x_px < a.x_px + a.width_px && a.y_px < b.y_px + b.height_px &&
         b.y_px < a.y_px + a.height_px;
}

// The case of issue 15: the dual LCD's two 1280 x 1024 layers on a 1920 x
// 1200 screen fit neither side by side nor stacked; both must be whole.
TEST(WindowTiling, TheDualLcdsTwoLayersAreBothWholeOnA1920By1200Screen) {
  const WindowRect screen{0, 0, 1920, 1200};
  const auto placed = tile_windows(screen, {{0, 0, 1280, 1024}, {0, 0, 1280, 1024}});
  ASSERT_EQ(placed.size(), 2u);
  for (const WindowRect& w : placed) {
    EXPECT_TRUE(inside(w, screen)) << w.x_px << "," << w.y_px;
    EXPECT_EQ(w.width_px, 1280);  // never scaled
    EXPECT_EQ(w.height_px, 1024);
  }
  // Cascaded: the near window in the bottom-right corner, over the far one.
  EXPECT_EQ(placed[0].x_px, 0);
  EXPECT_EQ(placed[0].y_px, kTitleBar_px);
  EXPECT_EQ(placed[1].x_px + 1280, 1920);
  EXPECT_EQ(placed[1].y_px + 1024, 1200);
}

TEST(WindowTiling, SideBySideWhenTheyFitAndStackedWhenOnlyThatFits) {
  const WindowRect screen{100, 20, 1920, 1200};  // a panel on the left and on top
  const auto beside = tile_windows(screen, {{0, 0, 800, 600}, {0, 0, 800, 600}});
  EXPECT_TRUE(inside(beside[0], screen));
  EXPECT_TRUE(inside(beside[1], screen));
  EXPECT_FALSE(overlap(beside[0], beside[1]));
  EXPECT_EQ(beside[0].y_px, beside[1].y_px);
  EXPECT_EQ(beside[0].x_px, 100);

  const auto stacked = tile_windows(screen, {{0, 0, 1280, 500}, {0, 0, 1280, 500}});
  EXPECT_TRUE(inside(stacked[0], screen));
  EXPECT_TRUE(inside(stacked[1], screen));
  EXPECT_FALSE(overlap(stacked[0], stacked[1]));
  EXPECT_EQ(stacked[0].x_px, stacked[1].x_px);

  // One window: at the top-left corner, under its title bar.
  const auto one = tile_windows(screen, {{0, 0, 240, 400}});
  EXPECT_EQ(one[0].x_px, 100);
  EXPECT_EQ(one[0].y_px, 20 + kTitleBar_px);
  EXPECT_TRUE(tile_windows(screen, {}).empty());
}

TEST(WindowTiling, AWindowLargerThanTheScreenStartsAtItsCorner) {
  const WindowRect screen{0, 0, 1024, 768};
  const auto placed = tile_windows(screen, {{0, 0, 1280, 1024}, {0, 0, 800, 600}});
  EXPECT_EQ(placed[0].x_px, 0);
  EXPECT_EQ(placed[0].y_px, kTitleBar_px);
  EXPECT_TRUE(inside(placed[1], screen));
}

}  // namespace
}  // namespace catra
