// The offscreen presenter (offscreen_presenter.h): a headless EGL context
// (display/presenters/egl_context.h), one code frame buffer per programmable layer at
// that layer's grid, and every slice drawn through the GL and read back.
#include <memory>
#include <optional>
#include <utility>
#include <vector>

#include "display/presenters/egl_context.h"
#include "display/presenters/gl_renderer.h"
#include "display/presenters/offscreen_presenter.h"
#include "display/presenters/presenter_checks.h"

namespace catra {
namespace {

// One layer's GL objects: the image goes up into `source` and is drawn into
// `target`, from which it is read back.
struct OffscreenLayer {
  GlCodeTexture source;
  GlCodeTarget target;
};

class EglOffscreenPresenter final : public OffscreenPresenter {
 public:
  EglOffscreenPresenter(Prototype prototype, std::unique_ptr<EglContext> context, GlRenderer renderer,
                        OffscreenLayer far, std::optional<OffscreenLayer> near)
      : prototype_(std::move(prototype)),
        context_(std::move(context)),
        renderer_(std::move(renderer)),
        far_(std::move(far)),
        near_(std::move(near)) {}

  ~EglOffscreenPresenter() override {
    // The GL objects belong to the context: free them while it is current,
    // before the context itself goes.
    if (context_->make_current().ok()) {
      near_.reset();
      far_ = OffscreenLayer{};
      renderer_ = GlRenderer{};
    }
  }

  Result<std::vector<FrameSlice>> render(const FrameSet& frames) override {
    CATRA_TRY(check_frames(prototype_, frames));
    CATRA_TRY(context_->make_current());
    std::vector<FrameSlice> shown;
    shown.reserve(frames.slices.size());
    for (const FrameSlice& slice : frames.slices) {
      FrameSlice back;
      auto far = draw(far_, slice.far, frames.bit_depth);
      if (!far.ok()) return far.error();
      back.far = std::move(far.value());
      if (near_) {
        auto near = draw(*near_, *slice.near, frames.bit_depth);
        if (!near.ok()) return near.error();
        back.near = std::move(near.value());
      }
      shown.push_back(std::move(back));
    }
    return shown;
  }

 private:
  Result<LayerImage> draw(OffscreenLayer& layer, const LayerImage& image, int bit_depth) {
    CATRA_TRY(layer.source.upload(image, bit_depth));
    renderer_.draw_codes(layer.source, layer.target);
    return renderer_.read_codes(layer.target);
  }

  Prototype prototype_;
  std::unique_ptr<EglContext> context_;
  GlRenderer renderer_;
  OffscreenLayer far_;
  std::optional<OffscreenLayer> near_;
};

Result<OffscreenLayer> make_layer(int width_px, int height_px) {
  auto target = GlCodeTarget::create(width_px, height_px);
  if (!target.ok()) return target.error();
  OffscreenLayer layer;
  layer.target = std::move(target.value());
  return layer;
}

}  // namespace

Result<std::unique_ptr<OffscreenPresenter>> OffscreenPresenter::create(const Prototype& prototype) {
  auto context = EglContext::create();
  if (!context.ok()) return context.error();
  auto renderer = GlRenderer::create();
  if (!renderer.ok()) return renderer.error();
  auto far = make_layer(prototype.far_width_px, prototype.far_height_px);
  if (!far.ok()) return Error{"the far layer of prototype '" + prototype.name + "': " + far.error().message};
  std::optional<OffscreenLayer> near;
  if (has_near_screen(prototype)) {
    auto made = make_layer(prototype.near_width_px, prototype.near_height_px);
    if (!made.ok()) return Error{"the near layer of prototype '" + prototype.name + "': " + made.error().message};
    near = std::move(made.value());
  }
  return std::unique_ptr<OffscreenPresenter>(new EglOffscreenPresenter(
      prototype, std::move(context.value()), std::move(renderer.value()), std::move(far.value()), std::move(near)));
}

}  // namespace catra
