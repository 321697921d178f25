// The display in offscreen mode: every stimulus is laid out into frames
// (StimulusLayout::frames), drawn through the OpenGL pipeline without a window
// (OffscreenPresenter) and read back. The captured frames are kept for an
// observer that sees only them (ThroughDisplayObserver) and, when asked, for
// writing to images.
#pragma once

#include <functional>
#include <memory>

#include "display/presenters/offscreen_presenter.h"
#include "display/layout/stimulus_layout.h"
#include "engine/core/session_parts.h"

namespace catra {

class OffscreenDisplay final : public Display {
 public:
  OffscreenDisplay(StimulusLayout layout, std::unique_ptr<OffscreenPresenter> presenter);
  // Fails (a GL failure mid-session is not bad input: a CATRA_CHECK with the
  // GL's message; the log holds every answer so far).
  Presented present(const Stimulus& stimulus) override;
  // The frames of the last stimulus as the GL drew them, with the FrameSet's
  // timing and instructions.
  const FrameSet& last_captured() const { return captured_; }
  const StimulusLayout& layout() const { return layout_; }

 private:
  StimulusLayout layout_;
  std::unique_ptr<OffscreenPresenter> presenter_;
  FrameSet captured_;
};

}  // namespace catra
