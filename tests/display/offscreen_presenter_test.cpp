// The offscreen presenter: what goes through the GL comes back code for code.
#include <cstdlib>
#include <optional>
#include <string>

#include <gtest/gtest.h>

#include "display/presenters/offscreen_presenter.h"
#include "tests/display/presenter_test_frames.h"

namespace catra {
namespace {

std::unique_ptr<OffscreenPresenter> make_presenter(const Prototype& prototype) {
  auto made = OffscreenPresenter::create(prototype);
  EXPECT_TRUE(made.ok()) << made.error().message;
  return made.ok() ? std::move(made.value()) : nullptr;
}

TEST(OffscreenPresenter, SingleDotsComeBackAtTheirPixels) {
  const Prototype phone = *builtin_prototype("phone");  // 240 x 400, pinhole mask
  auto presenter = make_presenter(phone);
  ASSERT_NE(presenter, nullptr);
  FrameSlice slice = test::black_slice(phone);
  slice.far.at(0, 0) = 255;  // top left
  slice.far.at(239, 399) = 1;  // bottom right
  slice.far.at(120, 200) = 128;  // the optical axis
  slice.far.at(5, 7) = 77;
  auto shown = presenter->render(test::one_slice(slice, 8));
  ASSERT_TRUE(shown.ok()) << shown.error().message;
  ASSERT_EQ(shown->size(), 1u);
  const FrameSlice& back = (*shown)[0];
  EXPECT_FALSE(back.near.has_value());
  // Row 0 stays the top row: GL's bottom-left origin is undone.
  EXPECT_EQ(back.far.at(0, 0), 255);
  EXPECT_EQ(back.far.at(239, 399), 1);
  EXPECT_EQ(back.far.at(120, 200), 128);
  EXPECT_EQ(back.far.at(5, 7), 77);
  EXPECT_EQ(back.far.at(0, 399), 0);
  EXPECT_EQ(back, slice);
}

TEST(OffscreenPresenter, EveryEightBitCodeComesBackExactly) {
  const Prototype dlp = *builtin_prototype("dlp_mask");
  auto presenter = make_presenter(dlp);
  ASSERT_NE(presenter, nullptr);
  FrameSlice slice;
  slice.far = test::pattern(dlp.far_width_px, dlp.far_height_px, 8, 0);
  auto shown = presenter->render(test::one_slice(slice, 8));
  ASSERT_TRUE(shown.ok()) << shown.error().message;
  EXPECT_EQ((*shown)[0], slice);
}

TEST(OffscreenPresenter, TwoSlicesComeBackInOrder) {
  const Prototype dlp = *builtin_prototype("dlp_mask");  // 800 x 600
  auto presenter = make_presenter(dlp);
  ASSERT_NE(presenter, nullptr);
  FrameSet frames;
  frames.slices = {test::black_slice(dlp), test::black_slice(dlp)};
  frames.slices[0].far.at(390, 290) = 200;
  frames.slices[1].far.at(410, 310) = 60;
  auto shown = presenter->render(frames);
  ASSERT_TRUE(shown.ok()) << shown.error().message;
  ASSERT_EQ(shown->size(), 2u);
  EXPECT_EQ((*shown)[0], frames.slices[0]);
  EXPECT_EQ((*shown)[1], frames.slices[1]);
  EXPECT_EQ((*shown)[0].far.at(410, 310), 0);
  // A second FrameSet through the same presenter reuses its GL objects.
  std::swap(frames.slices[0], frames.slices[1]);
  auto again = presenter->render(frames);
  ASSERT_TRUE(again.ok()) << again.error().message;
  EXPECT_EQ((*again)[0], frames.slices[0]);
  EXPECT_EQ((*again)[1], frames.slices[1]);
}

TEST(OffscreenPresenter, SixteenBitCodesComeBackExactly) {
  Prototype deep = *builtin_prototype("dual_lcd");
  deep.name = "dual_lcd_16bit";
  deep.bit_depth = 16;
  auto presenter = make_presenter(deep);
  ASSERT_NE(presenter, nullptr);
  FrameSlice slice;
  slice.far = test::pattern(deep.far_width_px, deep.far_height_px, 16, 1);
  slice.far.at(0, 0) = 65535;
  slice.far.at(1, 0) = 1;
  slice.far.at(2, 0) = 257;  // two equal bytes: a byte swap would not show, its neighbours would
  slice.near = test::pattern(deep.near_width_px, deep.near_height_px, 16, 2);
  auto shown = presenter->render(test::one_slice(slice, 16));
  ASSERT_TRUE(shown.ok()) << shown.error().message;
  EXPECT_EQ((*shown)[0], slice);
}

TEST(OffscreenPresenter, DualLcdDrawsBothLayers) {
  const Prototype dual = *builtin_prototype("dual_lcd");
  auto presenter = make_presenter(dual);
  ASSERT_NE(presenter, nullptr);
  FrameSet frames;
  frames.slices = {test::black_slice(dual), test::black_slice(dual)};
  frames.slices[0].far.at(dual.far_width_px / 2, dual.far_height_px / 2) = 255;
  frames.slices[0].near->at(dual.near_width_px / 2 + 3, dual.near_height_px / 2 - 2) = 255;
  frames.slices[1].far = test::pattern(dual.far_width_px, dual.far_height_px, 8, 3);
  frames.slices[1].near = test::pattern(dual.near_width_px, dual.near_height_px, 8, 4);
  auto shown = presenter->render(frames);
  ASSERT_TRUE(shown.ok()) << shown.error().message;
  ASSERT_EQ(shown->size(), 2u);
  for (int i = 0; i < 2; ++i) {
    ASSERT_TRUE((*shown)[i].near.has_value());
    EXPECT_EQ((*shown)[i].far.width_px, dual.far_width_px);
    EXPECT_EQ((*shown)[i].near->width_px, dual.near_width_px);
    EXPECT_EQ((*shown)[i], frames.slices[i]) << "slice " << i;
  }
}

TEST(OffscreenPresenter, RefusesFramesThatDoNotFitThePrototype) {
  const Prototype dual = *builtin_prototype("dual_lcd");
  auto presenter = make_presenter(dual);
  ASSERT_NE(presenter, nullptr);

  FrameSet no_near = test::one_slice(test::black_slice(dual), 8);
  no_near.slices[0].near.reset();
  auto missing = presenter->render(no_near);
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.error().message.find("no near-layer image"), std::string::npos) << missing.error().message;

  FrameSet small = test::one_slice(test::black_slice(dual), 8);
  small.slices[0].far = LayerImage(640, 480);
  auto wrong_size = presenter->render(small);
  ASSERT_FALSE(wrong_size.ok());
  EXPECT_NE(wrong_size.error().message.find("far layer is 640 x 480 px"), std::string::npos)
      << wrong_size.error().message;

  FrameSet too_bright = test::one_slice(test::black_slice(dual), 8);
  too_bright.slices[0].far.at(3, 4) = 256;
  auto above = presenter->render(too_bright);
  ASSERT_FALSE(above.ok());
  EXPECT_NE(above.error().message.find("code 256 at pixel (3, 4)"), std::string::npos) << above.error().message;

  auto empty = presenter->render(FrameSet{});
  EXPECT_FALSE(empty.ok());
}

TEST(OffscreenPresenter, NeedsNoXDisplay) {
  const char* display = std::getenv("DISPLAY");
  const std::optional<std::string> saved = display != nullptr ? std::optional<std::string>(display) : std::nullopt;
  unsetenv("DISPLAY");
  // The presenter lives and dies inside, before DISPLAY comes back.
  const std::optional<std::string> failure = []() -> std::optional<std::string> {
    const Prototype phone = *builtin_prototype("phone");
    auto made = OffscreenPresenter::create(phone);
    if (!made.ok()) return made.error().message;
    FrameSlice slice = test::black_slice(phone);
    slice.far.at(10, 20) = 99;
    auto shown = (*made)->render(test::one_slice(slice, 8));
    if (!shown.ok()) return shown.error().message;
    if ((*shown)[0] != slice) return "the read-back differs from the frame";
    return std::nullopt;
  }();
  if (saved) setenv("DISPLAY", saved->c_str(), 1);
  EXPECT_FALSE(failure.has_value()) << *failure;
}

}  // namespace
}  // namespace catra
