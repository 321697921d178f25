// The window presenter (window_presenter.h): one GLFW window per programmable layer,
// each with its own OpenGL 3.3 core context and renderer (display/presenters/gl_renderer.h),
// slices timed in display frames under vsync, keys from GLFW's callbacks.
#include <algorithm>
#include <cmath>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>

#include "display/presenters/gl_renderer.h"
#include "display/presenters/glfw_keys.h"
#include "display/presenters/window_tiling.h"
#include "display/presenters/glfw_library.h"
#include "display/presenters/window_presenter.h"
#include "display/presenters/presenter_checks.h"

namespace catra {
namespace {

// When GLFW cannot tell (a plain window, a monitor reporting no rate).
constexpr double kFallbackRefreshHz = 60.0;

// One layer's window and the GL objects that live in its context.
struct LayerWindow {
  GLFWwindow* window = nullptr;
  GlRenderer renderer;
  std::vector<GlCodeTexture> slices;  // the current FrameSet's images of this layer
  GlCodeTarget shown;                 // the codes of the slice on screen
  GlViewport screen;                  // the whole frame buffer
  GlViewport layer;                   // where the layer's grid sits in it
  int drawn_slice = -1;               // which slice `shown` holds

  // Puts slice `index` on the back buffer; the integer copy into `shown`
  // happens only when the slice changes.
  void draw(int index, int bit_depth) {
    if (index != drawn_slice) {
      renderer.draw_codes(slices[static_cast<std::size_t>(index)], shown);
      drawn_slice = index;
    }
    renderer.draw_screen(shown, bit_depth, screen, layer);
  }

  // GL objects first, while their context is current; then the window.
  ~LayerWindow() {
    if (window == nullptr) return;
    glfwMakeContextCurrent(window);
    slices.clear();
    shown = GlCodeTarget{};
    renderer = GlRenderer{};
    glfwMakeContextCurrent(nullptr);
    glfwDestroyWindow(window);
  }
};

// The first key press since show() began; repeats and releases are not answers.
struct PendingKey {
  std::optional<Key> key;
  double time_s = 0.0;  // glfwGetTime() at the callback
};

void on_key(GLFWwindow* window, int glfw_key, int /*scancode*/, int action, int /*mods*/) {
  if (action != GLFW_PRESS) return;
  auto* pending = static_cast<PendingKey*>(glfwGetWindowUserPointer(window));
  const Key key = key_from_glfw(glfw_key);
  if (pending == nullptr || key == Key::kNone || pending->key) return;
  pending->key = key;
  pending->time_s = glfwGetTime();
}

std::string monitor_list(int count) {
  return count == 1 ? "1 monitor is connected (index 0)"
                    : std::to_string(count) + " monitors are connected (indices 0.." + std::to_string(count - 1) + ")";
}

struct LayerSpec {
  std::string name;  // "far" or "near"
  int width_px = 0;
  int height_px = 0;
  GLFWmonitor* monitor = nullptr;  // full screen on it; nullptr: a plain window
  int monitor_index = 0;
  int window_x_px = 0;             // a plain window's position (window_tiling.h)
  int window_y_px = 0;
};

Result<std::unique_ptr<LayerWindow>> open_layer(const Prototype& prototype, const LayerSpec& spec,
                                                 PendingKey* pending) {
  glfwDefaultWindowHints();
  glfwWindowHint(GLFW_CLIENT_API, GLFW_OPENGL_API);
  glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
  glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 3);
  glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
  glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
  glfwWindowHint(GLFW_DOUBLEBUFFER, GLFW_TRUE);
  glfwWindowHint(GLFW_RESIZABLE, GLFW_FALSE);
  // Multisampling or sRGB encoding would change the codes on the way out.
  glfwWindowHint(GLFW_SAMPLES, 0);
  glfwWindowHint(GLFW_SRGB_CAPABLE, GLFW_FALSE);
  // Two full-screen windows: focusing one must not minimise the other.
  glfwWindowHint(GLFW_AUTO_ICONIFY, GLFW_FALSE);

  int window_w_px = spec.width_px;
  int window_h_px = spec.height_px;
  if (spec.monitor != nullptr) {
    const GLFWvidmode* mode = glfwGetVideoMode(spec.monitor);
    if (mode == nullptr) {
      return GlfwLibrary::error("monitor " + std::to_string(spec.monitor_index) + " reports no video mode");
    }
    if (mode->width < spec.width_px || mode->height < spec.height_px) {
      return Error{"monitor " + std::to_string(spec.monitor_index) + " runs at " + std::to_string(mode->width) +
                   " x " + std::to_string(mode->height) + " px, smaller than the " + spec.name +
                   " layer's grid of " + std::to_string(spec.width_px) + " x " + std::to_string(spec.height_px) +
                   " px of prototype '" + prototype.name + "'"};
    }
    // The monitor keeps its current mode (no mode switch): asking for the
    // mode it already runs makes GLFW use a full-screen window at it.
    glfwWindowHint(GLFW_RED_BITS, mode->redBits);
    glfwWindowHint(GLFW_GREEN_BITS, mode->greenBits);
    glfwWindowHint(GLFW_BLUE_BITS, mode->blueBits);
    glfwWindowHint(GLFW_REFRESH_RATE, mode->refreshRate);
    window_w_px = mode->width;
    window_h_px = mode->height;
  }
  const std::string title = "catra " + prototype.name + " - " + spec.name + " layer";
  auto layer = std::make_unique<LayerWindow>();
  layer->window = glfwCreateWindow(window_w_px, window_h_px, title.c_str(), spec.monitor, nullptr);
  if (layer->window == nullptr) {
    return GlfwLibrary::error("cannot open the " + spec.name + " layer's window with an OpenGL 3.3 core context");
  }
  if (spec.monitor == nullptr) glfwSetWindowPos(layer->window, spec.window_x_px, spec.window_y_px);
  glfwSetWindowUserPointer(layer->window, pending);
  glfwSetKeyCallback(layer->window, on_key);
  glfwMakeContextCurrent(layer->window);
  // Buffer swaps wait for the display's vertical blank, so that a frame is
  // one refresh and slices are timed by counting frames.
  glfwSwapInterval(1);

  auto renderer = GlRenderer::create();
  if (!renderer.ok()) return Error{"the " + spec.name + " layer's window: " + renderer.error().message};
  layer->renderer = std::move(renderer.value());
  int fb_w_px = 0;
  int fb_h_px = 0;
  glfwGetFramebufferSize(layer->window, &fb_w_px, &fb_h_px);
  if (fb_w_px < spec.width_px || fb_h_px < spec.height_px) {
    return Error{"the " + spec.name + " layer's window has a frame buffer of " + std::to_string(fb_w_px) + " x " +
                 std::to_string(fb_h_px) + " px, smaller than the layer's grid of " + std::to_string(spec.width_px) +
                 " x " + std::to_string(spec.height_px) + " px"};
  }
  // Where the monitor's mode is larger than the layer's grid, the layer is
  // shown 1:1 in the middle of a black screen, never scaled: a scaled
  // image would no longer light exactly the pixels the optics assume.
  layer->screen = GlViewport{0, 0, fb_w_px, fb_h_px};
  layer->layer = GlViewport{(fb_w_px - spec.width_px) / 2, (fb_h_px - spec.height_px) / 2, spec.width_px,
                            spec.height_px};
  auto shown = GlCodeTarget::create(spec.width_px, spec.height_px);
  if (!shown.ok()) return Error{"the " + spec.name + " layer's window: " + shown.error().message};
  layer->shown = std::move(shown.value());
  return layer;
}

class GlfwWindowPresenter final : public WindowPresenter {
 public:
  GlfwWindowPresenter(std::shared_ptr<GlfwLibrary> glfw, Prototype prototype, double refresh_hz)
      : glfw_(std::move(glfw)), prototype_(std::move(prototype)), refresh_hz_(refresh_hz) {}

  ~GlfwWindowPresenter() override { windows_.clear(); }

  // Opened layer windows, far first; `pending_` is their key callbacks' target.
  std::vector<std::unique_ptr<LayerWindow>>& windows() { return windows_; }
  PendingKey* pending() { return &pending_; }

  Result<KeyEvent> show(const FrameSet& frames, double timeout_s) override {
    CATRA_TRY(check_frames(prototype_, frames));
    // Until this FrameSet's first frame is up, there is nothing to read back.
    frames_shown_ = 0;
    for (std::size_t w = 0; w < windows_.size(); ++w) {
      LayerWindow& layer = *windows_[w];
      glfwMakeContextCurrent(layer.window);
      layer.slices.resize(frames.slices.size());
      for (std::size_t i = 0; i < frames.slices.size(); ++i) {
        const LayerImage& image = w == 0 ? frames.slices[i].far : *frames.slices[i].near;
        CATRA_TRY(layer.slices[i].upload(image, frames.bit_depth));
      }
      layer.drawn_slice = -1;
    }
    bit_depth_ = frames.bit_depth;
    // A key pressed before the stimulus went up is no answer to it.
    glfwPollEvents();
    pending_ = PendingKey{};

    const long frames_per_slice = std::max(1L, std::lround(frames.slice_s * refresh_hz_));
    const long slice_count = static_cast<long>(frames.slices.size());
    double start_s = 0.0;
    for (long frame = 0;; ++frame) {
      last_slice_ = static_cast<int>((frame / frames_per_slice) % slice_count);
      // Both layers draw the same slice before either swaps, so that they
      // change together at the same vertical blank.
      for (auto& layer : windows_) {
        glfwMakeContextCurrent(layer->window);
        layer->draw(last_slice_, bit_depth_);
      }
      for (auto& layer : windows_) glfwSwapBuffers(layer->window);
      if (frame == 0) start_s = glfwGetTime();
      frames_shown_ = frame + 1;

      glfwPollEvents();
      const double now_s = glfwGetTime();
      if (pending_.key) return KeyEvent{*pending_.key, std::max(0.0, pending_.time_s - start_s)};
      for (auto& layer : windows_) {
        if (glfwWindowShouldClose(layer->window)) {
          glfwSetWindowShouldClose(layer->window, GLFW_FALSE);
          return KeyEvent{Key::kQuit, now_s - start_s};
        }
      }
      const double elapsed_s = now_s - start_s;
      if (frames.hold_s > 0.0 && elapsed_s >= frames.hold_s) return KeyEvent{Key::kNone, elapsed_s};
      if (timeout_s > 0.0 && elapsed_s >= timeout_s) return KeyEvent{Key::kNone, elapsed_s};
    }
  }

  Result<FrameSlice> read_back() override {
    if (frames_shown_ == 0) return Error{"read_back() before any show(): the windows have shown nothing yet"};
    std::vector<LayerImage> layers;
    for (auto& layer : windows_) {
      glfwMakeContextCurrent(layer->window);
      if (bit_depth_ <= 8) {
        // A back buffer's content after a swap is undefined, so the last
        // frame is drawn again, exactly as the frame loop drew it, and read
        // before any swap.
        layer->draw(last_slice_, bit_depth_);
        auto image = layer->renderer.read_screen(layer->layer, bit_depth_);
        if (!image.ok()) return image.error();
        layers.push_back(std::move(image.value()));
      } else {
        // An 8-bit screen cannot hold more bits: the 16-bit codes it was
        // drawn from are read instead.
        auto image = layer->renderer.read_codes(layer->shown);
        if (!image.ok()) return image.error();
        layers.push_back(std::move(image.value()));
      }
    }
    FrameSlice slice;
    slice.far = std::move(layers[0]);
    if (layers.size() > 1) slice.near = std::move(layers[1]);
    return slice;
  }

  double refresh_hz() const override { return refresh_hz_; }
  long frames_shown() const override { return frames_shown_; }

 private:
  // GLFW outlives the windows: it is declared first, so destroyed last.
  std::shared_ptr<GlfwLibrary> glfw_;
  Prototype prototype_;
  double refresh_hz_;
  std::vector<std::unique_ptr<LayerWindow>> windows_;
  PendingKey pending_;
  int bit_depth_ = 8;
  int last_slice_ = 0;
  long frames_shown_ = 0;
};

double mode_refresh_hz(GLFWmonitor* monitor) {
  const GLFWvidmode* mode = monitor != nullptr ? glfwGetVideoMode(monitor) : nullptr;
  return mode != nullptr && mode->refreshRate > 0 ? mode->refreshRate : kFallbackRefreshHz;
}

}  // namespace

Result<std::unique_ptr<WindowPresenter>> WindowPresenter::open(const Prototype& prototype,
                                                               const WindowOptions& options) {
  auto glfw = GlfwLibrary::acquire();
  if (!glfw.ok()) return glfw.error();

  std::vector<LayerSpec> specs;
  specs.push_back(LayerSpec{"far", prototype.far_width_px, prototype.far_height_px, nullptr, options.far_monitor, 0, 0});
  if (has_near_screen(prototype)) {
    specs.push_back(LayerSpec{"near", prototype.near_width_px, prototype.near_height_px, nullptr,
                              options.near_monitor, 0, 0});
  }
  if (options.windowed) {
    // Plain windows are all seen whole on the primary screen: side by side,
    // stacked, or cascaded where neither fits (window_tiling.h).
    WindowRect work{0, 0, 1920, 1080};
    if (GLFWmonitor* primary = glfwGetPrimaryMonitor(); primary != nullptr)
      glfwGetMonitorWorkarea(primary, &work.x_px, &work.y_px, &work.width_px, &work.height_px);
    std::vector<WindowRect> sizes;
    for (const LayerSpec& spec : specs) sizes.push_back(WindowRect{0, 0, spec.width_px, spec.height_px});
    const std::vector<WindowRect> placed = tile_windows(work, sizes);
    for (std::size_t k = 0; k < specs.size(); ++k) {
      specs[k].window_x_px = placed[k].x_px;
      specs[k].window_y_px = placed[k].y_px;
    }
  }
  if (!options.windowed) {
    int count = 0;
    GLFWmonitor** monitors = glfwGetMonitors(&count);
    for (LayerSpec& spec : specs) {
      if (spec.monitor_index < 0 || spec.monitor_index >= count) {
        return Error{"the " + spec.name + " layer of prototype '" + prototype.name + "' asks for monitor " +
                     std::to_string(spec.monitor_index) + ", but " + monitor_list(count) +
                     "; use windowed mode (WindowOptions::windowed) to check a build in plain windows"};
      }
      spec.monitor = monitors[spec.monitor_index];
    }
    if (specs.size() > 1 && specs[0].monitor_index == specs[1].monitor_index) {
      return Error{"the far and near layers both ask for monitor " + std::to_string(specs[0].monitor_index) +
                   "; each layer needs its own monitor, or use windowed mode (WindowOptions::windowed)"};
    }
  }
  // The far layer's monitor sets the frame clock; a plain window follows
  // the primary monitor's refresh.
  const double refresh_hz = mode_refresh_hz(options.windowed ? glfwGetPrimaryMonitor() : specs[0].monitor);

  auto presenter = std::make_unique<GlfwWindowPresenter>(std::move(glfw.value()), prototype, refresh_hz);
  for (const LayerSpec& spec : specs) {
    auto layer = open_layer(prototype, spec, presenter->pending());
    if (!layer.ok()) return layer.error();
    presenter->windows().push_back(std::move(layer.value()));
  }
  return std::unique_ptr<WindowPresenter>(std::move(presenter));
}

}  // namespace catra
