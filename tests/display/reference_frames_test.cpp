// One stimulus of each kind on each prototype, shown in a real GLFW window
// (under Xvfb in CI, scripts/test.sh), read back and compared with the
// reference images under tests/golden/frames: exact for the far layer (dot
// positions and codes), thresholded for the near layer's patterns (the Landolt
// C, the PSF model, the reference ring), as a display that rounded pattern
// values differently would still show the same pattern. The same images are
// compared with the frames laid out now, so a change of the layout shows up
// here even where the GL would draw it faithfully.
#include <cstdlib>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "display/layout/frame_images.h"
#include "display/presenters/window_presenter.h"
#include "display/layout/stimulus_layout.h"
#include "display/layout/stimulus_report.h"

namespace catra {
namespace {

std::string golden(const std::string& name) { return std::string(CATRA_TEST_DATA) + "/frames/" + name; }

// Share of pixels whose codes differ by more than `tolerance`.
double share_differing(const LayerImage& a, const LayerImage& b, int tolerance) {
  if (a.width_px != b.width_px || a.height_px != b.height_px) return 1.0;
  std::size_t bad = 0;
  for (std::size_t i = 0; i < a.codes.size(); ++i) bad += std::abs(int(a.codes[i]) - int(b.codes[i])) > tolerance;
  return static_cast<double>(bad) / static_cast<double>(a.codes.size());
}

struct Case {
  const char* prototype;
  Task task;
};

class ReferenceFrames : public ::testing::TestWithParam<Case> {};

TEST_P(ReferenceFrames, WindowShowsTheReferenceImages) {
  const char* name = GetParam().prototype;
  const Task task = GetParam().task;
  const Prototype p = *builtin_prototype(name);
  const StimulusLayout layout(p);
  WindowOptions options;
  options.windowed = true;
  auto opened = WindowPresenter::open(p, options);
  ASSERT_TRUE(opened.ok()) << opened.error().message;
  WindowPresenter& window = *opened.value();
  const FrameSet frames = layout.frames(example_stimulus(p, task));
  for (std::size_t k = 0; k < frames.slices.size(); ++k) {
    const std::string stem = std::string(name) + "-" + task_name(task) + "-slice" + std::to_string(k + 1);
    SCOPED_TRACE(stem);
    auto far = read_layer_png(golden(stem + "-far.png"));
    ASSERT_TRUE(far.ok()) << far.error().message;
    EXPECT_EQ(frames.slices[k].far, far.value()) << "the far layer's layout changed";

    // Put this slice alone on the screens for a moment and read it back.
    FrameSet one = frames;
    one.slices = {frames.slices[k]};
    one.hold_s = 0.0;
    auto shown = window.show(one, 0.02);
    ASSERT_TRUE(shown.ok()) << shown.error().message;
    auto back = window.read_back();
    ASSERT_TRUE(back.ok()) << back.error().message;
    EXPECT_EQ(back->far, far.value()) << "dot positions and codes on screen";

    if (layout.has_near_layer()) {
      auto near = read_layer_png(golden(stem + "-near.png"));
      ASSERT_TRUE(near.ok()) << near.error().message;
      ASSERT_TRUE(back->near.has_value());
      EXPECT_LE(share_differing(*back->near, near.value(), 2), 1e-4) << "the near layer's pattern on screen";
      EXPECT_LE(share_differing(*frames.slices[k].near, near.value(), 2), 1e-4) << "the near layer's layout changed";
    } else {
      EXPECT_FALSE(back->near.has_value());
    }
  }
}

// One case per stimulus kind per prototype (what each prototype runs).
std::vector<Case> cases() {
  std::vector<Case> out;
  for (const char* name : {"phone", "dlp_mask", "dual_lcd"}) {
    const Prototype p = *builtin_prototype(name);
    for (Task t : p.tests) out.push_back({name, t});
  }
  return out;
}

INSTANTIATE_TEST_SUITE_P(EachKindOnEachPrototype, ReferenceFrames, ::testing::ValuesIn(cases()),
                         [](const ::testing::TestParamInfo<Case>& info) {
                           return std::string(info.param.prototype) + "_" + task_name(info.param.task);
                         });

}  // namespace
}  // namespace catra
