// render_headless() and run_window() (view.h).
#include "kiln/runtime/view.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>

#include <epoxy/gl.h>
#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>
#include <glm/gtc/constants.hpp>

#include "context.h"
#include "renderer.h"

namespace kiln::runtime {

namespace {

// A headless context with the bake uploaded, and the camera of the options. Members die in reverse
// order: the renderer's GL objects go while their context is still current.
struct Headless {
  std::unique_ptr<HeadlessContext> context;
  std::unique_ptr<Renderer> renderer;
  ViewCamera camera;
};

Result<Headless> start_headless(const BakeData& bake, const ViewOptions& options) {
  Headless h;
  auto ctx = HeadlessContext::create();
  if (!ctx) return ctx.error();
  h.context = std::move(*ctx);
  auto renderer = Renderer::create(bake);
  if (!renderer) return renderer.error();
  h.renderer = std::move(*renderer);
  h.camera =
      options.camera ? *options.camera : default_camera(bake.scene, float(options.width) / float(options.height));
  return h;
}

}  // namespace

Result<Frame> render_headless(const BakeData& bake, const ViewOptions& options) {
  auto h = start_headless(bake, options);
  if (!h) return h.error();
  h->renderer->render(options, h->camera);
  return h->renderer->read_frame();
}

Result<std::vector<double>> time_frames(const BakeData& bake, const ViewOptions& options, int frames) {
  auto h = start_headless(bake, options);
  if (!h) return h.error();
  std::vector<double> seconds;
  for (int i = 0; i < frames; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    h->renderer->render(options, h->camera);
    glFinish();
    seconds.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  return seconds;
}

namespace {

// Orbit (around a target) and fly (from the eye) cameras sharing one state: yaw/pitch of the view
// direction, the eye, and the orbit distance.
struct CameraControl {
  glm::vec3 eye{0.0f}, target{0.0f};
  float fov = 50.0f;
  float yaw = 0.0f, pitch = 0.0f;
  float distance = 1.0f;

  void from(const ViewCamera& c) {
    eye = c.eye;
    target = c.target;
    fov = c.fov_degrees;
    const glm::vec3 d = target - eye;
    distance = std::max(glm::length(d), 1e-3f);
    const glm::vec3 f = d / distance;
    yaw = std::atan2(f.x, -f.z);
    pitch = std::asin(std::clamp(f.y, -1.0f, 1.0f));
  }
  glm::vec3 forward() const {
    return {std::cos(pitch) * std::sin(yaw), std::sin(pitch), -std::cos(pitch) * std::cos(yaw)};
  }
  ViewCamera camera() const { return {eye, eye + forward(), fov}; }
};

struct WindowState {
  ViewOptions options;
  CameraControl cam;
  ViewCamera initial;
  double last_x = 0.0, last_y = 0.0;
  float scene_size = 1.0f;
  bool carry = false;  // the last light dropped follows the camera
};

void on_key(GLFWwindow* w, int key, int, int action, int) {
  if (action != GLFW_PRESS) return;
  auto* s = static_cast<WindowState*>(glfwGetWindowUserPointer(w));
  if (key >= GLFW_KEY_1 && key <= GLFW_KEY_7) s->options.mode = ViewMode(key - GLFW_KEY_1);
  if (key == GLFW_KEY_B) s->options.bloom = !s->options.bloom;
  if (key == GLFW_KEY_T) s->options.tonemap = !s->options.tonemap;
  if (key == GLFW_KEY_F) s->cam.from(s->initial);
  if (key == GLFW_KEY_L) {
    PointLight l;
    l.position = s->cam.eye;
    l.range = 0.5f * s->scene_size;
    l.intensity = glm::vec3(0.05f * s->scene_size * s->scene_size);
    s->options.lights.push_back(l);
    s->carry = false;
  }
  if (key == GLFW_KEY_G && !s->options.lights.empty()) s->carry = !s->carry;
  if (key == GLFW_KEY_ESCAPE) glfwSetWindowShouldClose(w, GLFW_TRUE);
}

}  // namespace

Result<Frame> run_window(const BakeData& bake, const ViewOptions& options, int frames) {
  auto ctx = WindowContext::create(options.width, options.height, "kiln view");
  if (!ctx) return ctx.error();
  GLFWwindow* win = (*ctx)->window();
  auto renderer = Renderer::create(bake);
  if (!renderer) return renderer.error();
  Renderer& r = **renderer;

  WindowState state;
  state.options = options;
  state.initial =
      options.camera ? *options.camera : default_camera(bake.scene, float(options.width) / float(options.height));
  state.cam.from(state.initial);
  state.scene_size = std::max(glm::length(r.bounds_max() - r.bounds_min()), 1e-3f);
  glfwSetWindowUserPointer(win, &state);
  glfwSetKeyCallback(win, on_key);
  glfwGetCursorPos(win, &state.last_x, &state.last_y);

  using Clock = std::chrono::steady_clock;
  auto last = Clock::now();
  double smoothed_ms = 0.0;
  int frame = 0;
  Frame out;
  while (!glfwWindowShouldClose(win)) {
    glfwPollEvents();
    const auto now = Clock::now();
    const float dt = std::chrono::duration<float>(now - last).count();
    last = now;

    // Mouse: left drag orbits around the target, right drag turns the fly camera.
    double x = 0.0, y = 0.0;
    glfwGetCursorPos(win, &x, &y);
    const float dx = float(x - state.last_x), dy = float(y - state.last_y);
    state.last_x = x;
    state.last_y = y;
    CameraControl& c = state.cam;
    if (glfwGetMouseButton(win, GLFW_MOUSE_BUTTON_LEFT) == GLFW_PRESS) {
      c.target = c.eye + c.forward() * c.distance;
      c.yaw += 0.005f * dx;
      c.pitch = std::clamp(c.pitch - 0.005f * dy, -1.55f, 1.55f);
      c.eye = c.target - c.forward() * c.distance;
    } else if (glfwGetMouseButton(win, GLFW_MOUSE_BUTTON_RIGHT) == GLFW_PRESS) {
      c.yaw += 0.003f * dx;
      c.pitch = std::clamp(c.pitch - 0.003f * dy, -1.55f, 1.55f);
    }
    // Keys: WASD moves the fly camera, Q/E down and up, shift faster.
    const float speed =
        state.scene_size * 0.25f * dt * (glfwGetKey(win, GLFW_KEY_LEFT_SHIFT) == GLFW_PRESS ? 4.0f : 1.0f);
    const glm::vec3 f = c.forward(), side = glm::normalize(glm::cross(f, glm::vec3(0.0f, 1.0f, 0.0f)));
    if (glfwGetKey(win, GLFW_KEY_W) == GLFW_PRESS) c.eye += f * speed;
    if (glfwGetKey(win, GLFW_KEY_S) == GLFW_PRESS) c.eye -= f * speed;
    if (glfwGetKey(win, GLFW_KEY_D) == GLFW_PRESS) c.eye += side * speed;
    if (glfwGetKey(win, GLFW_KEY_A) == GLFW_PRESS) c.eye -= side * speed;
    if (glfwGetKey(win, GLFW_KEY_E) == GLFW_PRESS) c.eye.y += speed;
    if (glfwGetKey(win, GLFW_KEY_Q) == GLFW_PRESS) c.eye.y -= speed;

    if (state.carry && !state.options.lights.empty())
      state.options.lights.back().position = c.eye + c.forward() * (0.1f * state.scene_size);

    int w = 0, h = 0;
    glfwGetFramebufferSize(win, &w, &h);
    state.options.width = std::max(w, 1);
    state.options.height = std::max(h, 1);
    r.render(state.options, c.camera());
    glBlitNamedFramebuffer(r.output_framebuffer(), 0, 0, 0, r.width(), r.height(), 0, 0, w, h, GL_COLOR_BUFFER_BIT,
                           GL_NEAREST);
    ++frame;
    const bool last_frame = frames > 0 && frame >= frames;
    if (last_frame) {
      glFinish();
      out = r.read_frame();
    }
    glfwSwapBuffers(win);

    smoothed_ms = frame == 1 ? dt * 1e3 : 0.9 * smoothed_ms + 0.1 * dt * 1e3;
    char title[160];
    std::snprintf(title, sizeof title,
                  "kiln view — %s — %.1f ms (%.0f fps) — keys 1-7 modes, B bloom, T tone map, L light, G carry it",
                  to_string(state.options.mode), smoothed_ms, smoothed_ms > 0.0 ? 1e3 / smoothed_ms : 0.0);
    glfwSetWindowTitle(win, title);
    if (last_frame) break;
  }
  if (frames <= 0) out = r.read_frame();
  return out;
}

}  // namespace kiln::runtime
