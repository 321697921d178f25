#include "display/presenters/offscreen_display.h"

namespace catra {

OffscreenDisplay::OffscreenDisplay(StimulusLayout layout, std::unique_ptr<OffscreenPresenter> presenter)
    : layout_(std::move(layout)), presenter_(std::move(presenter)) {
  CATRA_CHECK(presenter_ != nullptr, "an offscreen display needs its presenter");
}

Presented OffscreenDisplay::present(const Stimulus& stimulus) {
  Presented shown;
  FrameSet frames = layout_.frames(stimulus, &shown);
  auto drawn = presenter_->render(frames);
  CATRA_CHECK(drawn.ok(), drawn.ok() ? "" : "the offscreen presenter failed: " + drawn.error().message);
  frames.slices = std::move(drawn).value();
  captured_ = std::move(frames);
  return shown;
}

}  // namespace catra
