// The window presenter under an X server (scripts/test.sh runs the tests
// under Xvfb when there is no DISPLAY). Without a display these tests fail:
// CI always provides one, and a skipped window test would hide a broken
// presenter.
#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <optional>
#include <set>
#include <string>

#include <gtest/gtest.h>

#include "display/presenters/glfw_keys.h"
#include "display/presenters/window_presenter.h"
#include "tests/display/presenter_test_frames.h"

namespace catra {
namespace {

WindowOptions windowed() {
  WindowOptions options;
  options.windowed = true;
  return options;
}

std::unique_ptr<WindowPresenter> open_windows(const Prototype& prototype, const WindowOptions& options) {
  auto opened = WindowPresenter::open(prototype, options);
  EXPECT_TRUE(opened.ok()) << opened.error().message;
  return opened.ok() ? std::move(opened.value()) : nullptr;
}

long frames_per_slice(const FrameSet& frames, double refresh_hz) {
  return std::max(1L, std::lround(frames.slice_s * refresh_hz));
}

TEST(WindowPresenter, WindowedShowEndsAtTheTimeoutAndReadsBackTheFrames) {
  const Prototype dual = *builtin_prototype("dual_lcd");
  auto presenter = open_windows(dual, windowed());
  ASSERT_NE(presenter, nullptr);
  EXPECT_GT(presenter->refresh_hz(), 0.0);
  FrameSlice slice;
  slice.far = test::pattern(dual.far_width_px, dual.far_height_px, 8, 5);
  slice.near = test::pattern(dual.near_width_px, dual.near_height_px, 8, 6);
  auto shown = presenter->show(test::one_slice(slice, 8), 0.1);
  ASSERT_TRUE(shown.ok()) << shown.error().message;
  EXPECT_EQ(shown->key, Key::kNone);
  EXPECT_GE(shown->time_s, 0.1);
  EXPECT_GE(presenter->frames_shown(), 1);
  auto back = presenter->read_back();
  ASSERT_TRUE(back.ok()) << back.error().message;
  ASSERT_TRUE(back->near.has_value());
  EXPECT_EQ(back->far, slice.far);
  EXPECT_EQ(*back->near, *slice.near);
}

TEST(WindowPresenter, BothSlicesAppearAndTheLayersShowTheSameOne) {
  const Prototype dual = *builtin_prototype("dual_lcd");
  auto presenter = open_windows(dual, windowed());
  ASSERT_NE(presenter, nullptr);
  FrameSet frames;
  frames.slices = {test::black_slice(dual), test::black_slice(dual)};
  frames.slices[0].far.at(100, 100) = 255;
  frames.slices[0].near->at(200, 200) = 255;
  frames.slices[1].far.at(101, 100) = 128;
  frames.slices[1].near->at(201, 200) = 128;
  frames.slice_s = 1.0 / presenter->refresh_hz();  // one display frame a slice
  const long per_slice = frames_per_slice(frames, presenter->refresh_hz());
  ASSERT_EQ(per_slice, 1);
  std::set<long> seen;
  // Each show ends after some number of frames; the last one's slice is
  // known from the count. Longer and longer timeouts make the count grow,
  // so both slices come up as the last one within a few shows, however
  // long a frame takes here (Xvfb's software GL is far from vsync-bound).
  for (int attempt = 0; attempt < 12 && seen.size() < 2; ++attempt) {
    auto shown = presenter->show(frames, 0.02 * (attempt + 1));
    ASSERT_TRUE(shown.ok()) << shown.error().message;
    const long last_slice = ((presenter->frames_shown() - 1) / per_slice) % 2;
    auto back = presenter->read_back();
    ASSERT_TRUE(back.ok()) << back.error().message;
    EXPECT_EQ(*back, frames.slices[static_cast<std::size_t>(last_slice)])
        << "after " << presenter->frames_shown() << " frames";
    seen.insert(last_slice);
  }
  EXPECT_EQ(seen.size(), 2u) << "the last frame always showed the same slice";
}

TEST(WindowPresenter, LongSlicesKeepTheFirstSliceUp) {
  const Prototype phone = *builtin_prototype("phone");
  auto presenter = open_windows(phone, windowed());
  ASSERT_NE(presenter, nullptr);
  FrameSet frames;
  frames.slices = {test::black_slice(phone), test::black_slice(phone)};
  frames.slices[0].far.at(3, 3) = 10;
  frames.slices[1].far.at(4, 4) = 20;
  frames.slice_s = 30.0;
  auto shown = presenter->show(frames, 0.05);
  ASSERT_TRUE(shown.ok()) << shown.error().message;
  ASSERT_LT(presenter->frames_shown(), frames_per_slice(frames, presenter->refresh_hz()));
  auto back = presenter->read_back();
  ASSERT_TRUE(back.ok()) << back.error().message;
  EXPECT_EQ(*back, frames.slices[0]);
}

TEST(WindowPresenter, HoldEndsTheShowWithoutAKey) {
  const Prototype phone = *builtin_prototype("phone");
  auto presenter = open_windows(phone, windowed());
  ASSERT_NE(presenter, nullptr);
  FrameSet frames = test::one_slice(test::black_slice(phone), 8);
  frames.hold_s = 0.05;
  auto shown = presenter->show(frames, 1.5);
  ASSERT_TRUE(shown.ok()) << shown.error().message;
  EXPECT_EQ(shown->key, Key::kNone);
  EXPECT_GE(shown->time_s, 0.05);
  EXPECT_LT(shown->time_s, 1.5) << "the show ran to the timeout, not the hold";
}

TEST(WindowPresenter, SixteenBitFramesReadBackExactly) {
  Prototype deep = *builtin_prototype("dlp_mask");
  deep.bit_depth = 16;
  auto presenter = open_windows(deep, windowed());
  ASSERT_NE(presenter, nullptr);
  FrameSlice slice;
  slice.far = test::pattern(deep.far_width_px, deep.far_height_px, 16, 7);
  ASSERT_TRUE(presenter->show(test::one_slice(slice, 16), 0.02).ok());
  auto back = presenter->read_back();
  ASSERT_TRUE(back.ok()) << back.error().message;
  EXPECT_EQ(*back, slice);
}

TEST(WindowPresenter, FullScreenCentresTheLayerOneToOne) {
  // Xvfb's screen (1920 x 1200 in scripts/test.sh) is larger than the
  // phone's 240 x 400 grid: the layer sits in the middle, unscaled.
  const Prototype phone = *builtin_prototype("phone");
  WindowOptions options;
  options.far_monitor = 0;
  auto presenter = open_windows(phone, options);
  ASSERT_NE(presenter, nullptr);
  FrameSlice slice;
  slice.far = test::pattern(phone.far_width_px, phone.far_height_px, 8, 8);
  ASSERT_TRUE(presenter->show(test::one_slice(slice, 8), 0.02).ok());
  auto back = presenter->read_back();
  ASSERT_TRUE(back.ok()) << back.error().message;
  EXPECT_EQ(*back, slice);
}

TEST(WindowPresenter, AMissingMonitorFailsWithTheHintToUseWindowedMode) {
  WindowOptions options;
  options.far_monitor = 5;
  options.near_monitor = 6;
  auto opened = WindowPresenter::open(*builtin_prototype("dual_lcd"), options);
  ASSERT_FALSE(opened.ok());
  const std::string& message = opened.error().message;
  EXPECT_NE(message.find("asks for monitor 5"), std::string::npos) << message;
  EXPECT_NE(message.find("windowed"), std::string::npos) << message;
}

TEST(WindowPresenter, ReadBackBeforeAnyShowIsAnError) {
  auto presenter = open_windows(*builtin_prototype("phone"), windowed());
  ASSERT_NE(presenter, nullptr);
  EXPECT_FALSE(presenter->read_back().ok());
}

TEST(WindowPresenter, FailsWithAMessageWithoutAnXDisplay) {
  const char* display = std::getenv("DISPLAY");
  const std::optional<std::string> saved = display != nullptr ? std::optional<std::string>(display) : std::nullopt;
  unsetenv("DISPLAY");
  auto opened = WindowPresenter::open(*builtin_prototype("phone"), windowed());
  if (saved) setenv("DISPLAY", saved->c_str(), 1);
  ASSERT_FALSE(opened.ok());
  EXPECT_NE(opened.error().message.find("DISPLAY is not set"), std::string::npos) << opened.error().message;
}

TEST(WindowPresenterKeys, RowAndKeypadGiveTheSameKeys) {
  for (int digit = 0; digit <= 9; ++digit) {
    const Key expected = static_cast<Key>(static_cast<int>(Key::kDigit0) + digit);
    EXPECT_EQ(key_from_glfw(GLFW_KEY_0 + digit), expected) << digit;
    EXPECT_EQ(key_from_glfw(GLFW_KEY_KP_0 + digit), expected) << digit;
  }
  EXPECT_EQ(key_from_glfw(GLFW_KEY_ENTER), Key::kEnter);
  EXPECT_EQ(key_from_glfw(GLFW_KEY_KP_ENTER), Key::kEnter);
  EXPECT_EQ(key_from_glfw(GLFW_KEY_EQUAL), Key::kPlus);
  EXPECT_EQ(key_from_glfw(GLFW_KEY_KP_ADD), Key::kPlus);
  EXPECT_EQ(key_from_glfw(GLFW_KEY_MINUS), Key::kMinus);
  EXPECT_EQ(key_from_glfw(GLFW_KEY_KP_SUBTRACT), Key::kMinus);
  EXPECT_EQ(key_from_glfw(GLFW_KEY_P), Key::kPause);
  EXPECT_EQ(key_from_glfw(GLFW_KEY_KP_DECIMAL), Key::kPause);
  EXPECT_EQ(key_from_glfw(GLFW_KEY_ESCAPE), Key::kQuit);
  EXPECT_EQ(key_from_glfw(GLFW_KEY_Q), Key::kQuit);
  EXPECT_EQ(key_from_glfw(GLFW_KEY_Y), Key::kYes);
  EXPECT_EQ(key_from_glfw(GLFW_KEY_N), Key::kNo);
  EXPECT_EQ(key_from_glfw(GLFW_KEY_SPACE), Key::kSpace);
  EXPECT_EQ(key_from_glfw(GLFW_KEY_LEFT), Key::kLeft);
  EXPECT_EQ(key_from_glfw(GLFW_KEY_RIGHT), Key::kRight);
  EXPECT_EQ(key_from_glfw(GLFW_KEY_UP), Key::kUp);
  EXPECT_EQ(key_from_glfw(GLFW_KEY_DOWN), Key::kDown);
  EXPECT_EQ(key_from_glfw(GLFW_KEY_A), Key::kNone);
  EXPECT_EQ(key_from_glfw(GLFW_KEY_F1), Key::kNone);
}

}  // namespace
}  // namespace catra
