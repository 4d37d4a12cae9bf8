// OpenGL 4.5 core contexts (private): headless through EGL (Mesa's surfaceless platform, no display and
// no GPU needed) and windowed through GLFW.
#pragma once

#include <memory>
#include <string>

#include "kiln/core/result.h"

struct GLFWwindow;

namespace kiln::runtime {

class HeadlessContext {
 public:
  static Result<std::unique_ptr<HeadlessContext>> create();
  ~HeadlessContext();

 private:
  HeadlessContext() = default;
  void* display_ = nullptr;
  void* context_ = nullptr;
};

class WindowContext {
 public:
  static Result<std::unique_ptr<WindowContext>> create(int width, int height, const std::string& title);
  ~WindowContext();
  GLFWwindow* window() const { return window_; }

 private:
  WindowContext() = default;
  GLFWwindow* window_ = nullptr;
};

}  // namespace kiln::runtime
