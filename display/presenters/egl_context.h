// A headless OpenGL 3.3 core context: EGL on Mesa's surfaceless platform
// (EGL_MESA_platform_surfaceless), which needs no X server, no window and no
// DISPLAY. There is no default frame buffer; everything is drawn into
// frame-buffer objects (display/presenters/gl_renderer.h).
#pragma once

#include <memory>

#include "engine/base/error.h"

namespace catra {

class EglContext {
 public:
  // Fails with a message saying which step failed (no EGL library, no
  // surfaceless platform, no OpenGL 3.3 core support in the driver).
  static Result<std::unique_ptr<EglContext>> create();
  EglContext(const EglContext&) = delete;
  EglContext& operator=(const EglContext&) = delete;
  ~EglContext();

  // Makes the context current on the calling thread (a context is current
  // on one thread at a time; call it before any GL work).
  Status make_current();

 private:
  EglContext() = default;

  void* display_ = nullptr;  // EGLDisplay
  void* context_ = nullptr;  // EGLContext
};

}  // namespace catra
