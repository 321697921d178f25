#include "display/presenters/egl_context.h"

#include <EGL/egl.h>
#include <EGL/eglext.h>

#include <cstdio>
#include <cstring>
#include <mutex>
#include <string>

namespace catra {
namespace {

std::string egl_error_name() {
  char text[32];
  std::snprintf(text, sizeof text, "EGL error 0x%04x", static_cast<unsigned>(eglGetError()));
  return text;
}

bool has_extension(const char* list, const char* name) {
  if (list == nullptr) return false;
  const std::size_t length = std::strlen(name);
  for (const char* p = std::strstr(list, name); p != nullptr; p = std::strstr(p + length, name)) {
    const bool starts = p == list || p[-1] == ' ';
    const bool ends = p[length] == '\0' || p[length] == ' ';
    if (starts && ends) return true;
  }
  return false;
}

// EGL hands out one display per platform and device, shared by the whole
// process, and eglTerminate ends it for every user at once: count the users
// so that only the last one terminates it.
std::mutex display_users_mutex;
int display_users = 0;

Error unavailable(const std::string& step) {
  return Error{"headless OpenGL is unavailable: " + step +
               " (the offscreen presenter needs Mesa's EGL with the surfaceless platform: "
               "Debian packages libegl1, libegl-mesa0, libgl1-mesa-dri)"};
}

}  // namespace

Result<std::unique_ptr<EglContext>> EglContext::create() {
  const char* client_extensions = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
  if (!has_extension(client_extensions, "EGL_MESA_platform_surfaceless")) {
    return unavailable("EGL does not offer EGL_MESA_platform_surfaceless");
  }
  const auto get_platform_display = reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(
      eglGetProcAddress("eglGetPlatformDisplayEXT"));
  if (get_platform_display == nullptr) return unavailable("EGL has no eglGetPlatformDisplayEXT");
  EGLDisplay display = get_platform_display(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
  if (display == EGL_NO_DISPLAY) return unavailable("no surfaceless EGL display (" + egl_error_name() + ")");

  std::unique_ptr<EglContext> made(new EglContext());
  {
    std::lock_guard<std::mutex> lock(display_users_mutex);
    EGLint major = 0;
    EGLint minor = 0;
    if (eglInitialize(display, &major, &minor) != EGL_TRUE) {
      return unavailable("eglInitialize failed (" + egl_error_name() + ")");
    }
    ++display_users;
    made->display_ = display;
  }
  if (eglBindAPI(EGL_OPENGL_API) != EGL_TRUE) {
    return unavailable("EGL cannot bind desktop OpenGL (" + egl_error_name() + ")");
  }
  // Surfaceless displays offer pbuffer configs only; the config's surface
  // type is never used, since the context draws without a surface.
  const EGLint config_attributes[] = {EGL_SURFACE_TYPE, EGL_PBUFFER_BIT, EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT,
                                      EGL_NONE};
  EGLConfig config = nullptr;
  EGLint config_count = 0;
  if (eglChooseConfig(display, config_attributes, &config, 1, &config_count) != EGL_TRUE || config_count < 1) {
    return unavailable("no EGL config renders desktop OpenGL (" + egl_error_name() + ")");
  }
  const EGLint context_attributes[] = {EGL_CONTEXT_MAJOR_VERSION, 3, EGL_CONTEXT_MINOR_VERSION, 3,
                                       EGL_CONTEXT_OPENGL_PROFILE_MASK, EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT,
                                       EGL_NONE};
  made->context_ = eglCreateContext(display, config, EGL_NO_CONTEXT, context_attributes);
  if (made->context_ == EGL_NO_CONTEXT) {
    made->context_ = nullptr;
    return unavailable("no OpenGL 3.3 core context (" + egl_error_name() + ")");
  }
  CATRA_TRY(made->make_current());
  return made;
}

Status EglContext::make_current() {
  // The bound API is per thread; the calling thread may not be the creator.
  eglBindAPI(EGL_OPENGL_API);
  if (eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, context_) != EGL_TRUE) {
    return Error{"cannot make the headless OpenGL context current (" + egl_error_name() + ")"};
  }
  return {};
}

EglContext::~EglContext() {
  if (display_ == nullptr) return;
  if (context_ != nullptr) {
    if (eglGetCurrentContext() == context_) eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
    eglDestroyContext(display_, context_);
  }
  std::lock_guard<std::mutex> lock(display_users_mutex);
  if (--display_users == 0) eglTerminate(display_);
}

}  // namespace catra
