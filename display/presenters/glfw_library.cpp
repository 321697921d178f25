#include "display/presenters/glfw_library.h"

#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>

#include <cstdlib>
#include <string>

namespace catra {
namespace {

// GLFW reports errors through a callback, not return values; the last one
// is kept for the next Error built here. Main thread only, as GLFW is.
std::string last_error;
std::weak_ptr<GlfwLibrary> running;

void remember_error(int code, const char* description) {
  last_error = std::string(description != nullptr ? description : "no description") + " (GLFW error " +
               std::to_string(code) + ")";
}

}  // namespace

Error GlfwLibrary::error(const std::string& what) {
  std::string reason = last_error.empty() ? "GLFW gave no reason" : last_error;
  last_error.clear();
  return Error{what + ": " + reason};
}

Result<std::shared_ptr<GlfwLibrary>> GlfwLibrary::acquire() {
  if (auto library = running.lock()) return library;
  glfwSetErrorCallback(remember_error);
  last_error.clear();
  if (glfwInit() != GLFW_TRUE) {
    const char* display = std::getenv("DISPLAY");
    const std::string hint = display == nullptr || *display == '\0'
                                 ? " -- DISPLAY is not set: run under an X server (e.g. xvfb-run -a), "
                                   "or use the offscreen presenter"
                                 : std::string(" -- the X display is ") + display;
    Error failed = error("cannot open windows, GLFW does not start");
    failed.message += hint;
    return failed;
  }
  std::shared_ptr<GlfwLibrary> library(new GlfwLibrary());
  running = library;
  return library;
}

GlfwLibrary::~GlfwLibrary() { glfwTerminate(); }

}  // namespace catra
