// GLFW as the window presenter uses it: started once for the process while
// any user holds a GlfwLibrary, ended (glfwTerminate) when the last one goes,
// and its errors caught by one callback so that a failing call can say why.
// GLFW may be used from the main thread only; so may this.
#pragma once

#include <memory>
#include <string>

#include "engine/base/error.h"

namespace catra {

class GlfwLibrary {
 public:
  // Starts GLFW (or joins the running one). Fails with GLFW's own reason
  // and, where there is no X display, the hint to run under one.
  static Result<std::shared_ptr<GlfwLibrary>> acquire();
  GlfwLibrary(const GlfwLibrary&) = delete;
  GlfwLibrary& operator=(const GlfwLibrary&) = delete;
  ~GlfwLibrary();

  // An Error "<what>: <GLFW's last error>" (the last error is then cleared).
  static Error error(const std::string& what);

 private:
  GlfwLibrary() = default;
};

}  // namespace catra
