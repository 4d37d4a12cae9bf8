// OpenGL contexts (context.h). Headless: EGL's surfaceless platform (docs/building.md "Headless OpenGL").
#include "context.h"

#include <epoxy/egl.h>
#include <epoxy/gl.h>
#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>

#include "gl.h"

#if defined(__SANITIZE_ADDRESS__)
#include <sanitizer/lsan_interface.h>
#endif

namespace kiln::runtime {

namespace {

// Mesa keeps small allocations for the life of the process in the driver it loads, and unloads that
// driver before LeakSanitizer looks, so the reports cannot even name it. Under the sanitizers, the
// allocations this thread makes while a context lives are therefore not leak-checked; kiln's own
// objects are RAII and the rest of kiln stays checked.
void leak_check_off() {
#if defined(__SANITIZE_ADDRESS__)
  __lsan_disable();
#endif
}
void leak_check_on() {
#if defined(__SANITIZE_ADDRESS__)
  __lsan_enable();
#endif
}

Error gl_error(const std::string& what) {
  return Error{ErrorCode::internal, "cannot create an OpenGL 4.5 core context: " + what};
}

std::string egl_error_name(EGLint e) {
  switch (e) {
    case EGL_NOT_INITIALIZED: return "EGL_NOT_INITIALIZED";
    case EGL_BAD_ACCESS: return "EGL_BAD_ACCESS";
    case EGL_BAD_ALLOC: return "EGL_BAD_ALLOC";
    case EGL_BAD_ATTRIBUTE: return "EGL_BAD_ATTRIBUTE";
    case EGL_BAD_CONFIG: return "EGL_BAD_CONFIG";
    case EGL_BAD_CONTEXT: return "EGL_BAD_CONTEXT";
    case EGL_BAD_DISPLAY: return "EGL_BAD_DISPLAY";
    case EGL_BAD_MATCH: return "EGL_BAD_MATCH";
    case EGL_BAD_PARAMETER: return "EGL_BAD_PARAMETER";
    default: return "EGL error " + std::to_string(e);
  }
}

}  // namespace

Result<std::unique_ptr<HeadlessContext>> HeadlessContext::create() {
  leak_check_off();  // on again when the context goes (the destructor runs even when creation fails)
  std::unique_ptr<HeadlessContext> ctx(new HeadlessContext());
  EGLDisplay dpy = EGL_NO_DISPLAY;
  if (epoxy_has_egl_extension(EGL_NO_DISPLAY, "EGL_MESA_platform_surfaceless"))
    dpy = eglGetPlatformDisplayEXT(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
  if (dpy == EGL_NO_DISPLAY) dpy = eglGetDisplay(EGL_DEFAULT_DISPLAY);
  if (dpy == EGL_NO_DISPLAY) return gl_error("no EGL display (is Mesa's libegl1-mesa installed?)");
  EGLint major = 0, minor = 0;
  if (!eglInitialize(dpy, &major, &minor)) return gl_error("eglInitialize failed: " + egl_error_name(eglGetError()));
  ctx->display_ = dpy;
  if (!eglBindAPI(EGL_OPENGL_API)) return gl_error("eglBindAPI(OpenGL) failed: " + egl_error_name(eglGetError()));
  const EGLint config_attribs[] = {EGL_SURFACE_TYPE,
                                   EGL_PBUFFER_BIT,
                                   EGL_RENDERABLE_TYPE,
                                   EGL_OPENGL_BIT,
                                   EGL_RED_SIZE,
                                   8,
                                   EGL_GREEN_SIZE,
                                   8,
                                   EGL_BLUE_SIZE,
                                   8,
                                   EGL_ALPHA_SIZE,
                                   8,
                                   EGL_DEPTH_SIZE,
                                   24,
                                   EGL_NONE};
  EGLConfig config = nullptr;
  EGLint count = 0;
  if (!eglChooseConfig(dpy, config_attribs, &config, 1, &count) || count < 1)
    return gl_error("no EGL config with RGBA8 and depth 24: " + egl_error_name(eglGetError()));
  const EGLint context_attribs[] = {EGL_CONTEXT_MAJOR_VERSION,
                                    4,
                                    EGL_CONTEXT_MINOR_VERSION,
                                    5,
                                    EGL_CONTEXT_OPENGL_PROFILE_MASK,
                                    EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT,
                                    EGL_CONTEXT_OPENGL_DEBUG,
                                    EGL_TRUE,
                                    EGL_NONE};
  EGLContext c = eglCreateContext(dpy, config, EGL_NO_CONTEXT, context_attribs);
  if (c == EGL_NO_CONTEXT) return gl_error("eglCreateContext(4.5 core) failed: " + egl_error_name(eglGetError()));
  ctx->context_ = c;
  if (!eglMakeCurrent(dpy, EGL_NO_SURFACE, EGL_NO_SURFACE, c))
    return gl_error("eglMakeCurrent without a surface failed: " + egl_error_name(eglGetError()));
  gl::install_debug_callback();
  return ctx;
}

HeadlessContext::~HeadlessContext() {
  if (display_) {
    eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
    if (context_) eglDestroyContext(display_, context_);
    eglTerminate(display_);
    eglReleaseThread();
  }
  leak_check_on();
}

Result<std::unique_ptr<WindowContext>> WindowContext::create(int width, int height, const std::string& title) {
  leak_check_off();
  if (!glfwInit()) {
    leak_check_on();
    return gl_error("GLFW cannot initialise (no display? try xvfb-run, or --headless)");
  }
  std::unique_ptr<WindowContext> ctx(new WindowContext());
  glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 4);
  glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 5);
  glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
  glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
  glfwWindowHint(GLFW_OPENGL_DEBUG_CONTEXT, GLFW_TRUE);
  ctx->window_ = glfwCreateWindow(width, height, title.c_str(), nullptr, nullptr);
  if (!ctx->window_) return gl_error("GLFW cannot open a window with a 4.5 core context");
  glfwMakeContextCurrent(ctx->window_);
  glfwSwapInterval(0);
  gl::install_debug_callback();
  return ctx;
}

WindowContext::~WindowContext() {
  if (window_) glfwDestroyWindow(window_);
  glfwTerminate();
  leak_check_on();
}

}  // namespace kiln::runtime
