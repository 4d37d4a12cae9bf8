// kiln/runtime/view.h — the deferred preview of a bake (`kiln view`), headless or in a window.
//
// Per frame: a geometry pass draws every instance once into a G-buffer (albedo + metallic, octahedral
// normal, roughness and flags, baked irradiance from the lightmap through TEXCOORD_1 or, per pixel, from
// the probe grid weighted by the probes' visibility (or the nearest probes' SH), emission, depth); one compute pass over 16×16 screen tiles culls the dynamic point lights
// against each tile's bounds and shades: albedo/π × E, the split-sum specular from the nearest probe's
// pre-convolved cube at the mip of the roughness × the DFG LUT, and the tile's lights (tiled deferred);
// the HDR result (RGBA16F) is tone mapped from its log-average luminance (a mip-chain reduction), a key
// value, Reinhard with a white point or a fixed exposure, optional bloom, and sRGB output.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "kiln/core/result.h"
#include "kiln/runtime/bake_data.h"

namespace kiln::runtime {

enum class ViewMode { lit, lightmap, albedo, normals, charts, probes, invalid };
std::optional<ViewMode> parse_mode(const std::string& name);
const char* to_string(ViewMode mode);
std::vector<std::string> mode_names();

struct ViewCamera {
  glm::vec3 eye{0.0f, 0.0f, 3.0f};
  glm::vec3 target{0.0f};
  float fov_degrees = 50.0f;  // vertical
};

// The camera of the scene's first glTF camera, else one framing the bounds.
ViewCamera default_camera(const scene::Scene& scene, float aspect);

// A dynamic point light (not baked): intensity I (candela-like), falling off as I/d² windowed to 0 at range.
struct PointLight {
  glm::vec3 position{0.0f};
  glm::vec3 intensity{1.0f};
  float range = 5.0f;
};

struct ViewOptions {
  ViewMode mode = ViewMode::lit;
  int width = 960, height = 540;
  std::optional<ViewCamera> camera;  // empty: default_camera()
  bool tonemap = true;               // false: linear HDR × exposure, clamped, sRGB-encoded
  std::optional<float> exposure;     // a fixed scale on the HDR colour instead of key / log-average
  float key = 0.18f;                 // middle grey the log-average luminance maps to
  float white = 4.0f;                // Reinhard's white point, in units of the scaled luminance
  bool bloom = false;
  float bloom_threshold = 1.0f;  // scaled luminance above which light blooms
  float bloom_strength = 0.15f;
  std::vector<PointLight> lights;
  bool specular = true;     // false: diffuse only (albedo/π × E, the lightmap's own answer)
  bool cull_lights = true;  // false: every tile shades every light (for comparison: bench/runtime)
};

// A rendered frame read back: sRGB 8-bit RGBA rows from the top, and the linear HDR colour (RGB floats,
// rows from the top, before exposure and tone mapping).
struct Frame {
  int width = 0, height = 0;
  std::vector<unsigned char> srgb;  // 4 × width × height
  std::vector<glm::vec3> hdr;       // width × height
  float log_average_luminance = 0.0f;
  int gl_errors = 0;     // KHR_debug errors and glGetError() codes seen while rendering
  std::string renderer;  // GL_RENDERER
};

// One frame with no display (EGL surfaceless; Mesa's llvmpipe when there is no GPU).
Result<Frame> render_headless(const BakeData& bake, const ViewOptions& options);

// Renders `frames` frames headless in one context and returns the seconds each took on the GPU side
// (glFinish after each), the first one included (it pays for shader compilation): bench/runtime.
Result<std::vector<double>> time_frames(const BakeData& bake, const ViewOptions& options, int frames);

// A window (GLFW): orbit (left drag) and fly (right drag + WASD/QE) cameras, keys 1–7 for the modes,
// B bloom, T tone mapping, L drops a light at the camera, G makes the last light follow the camera (and
// drops it again), F returns to the first camera, Esc quits; the frame time
// is in the title. With frames > 0 it closes itself after that many frames. Returns the last frame.
Result<Frame> run_window(const BakeData& bake, const ViewOptions& options, int frames = 0);

}  // namespace kiln::runtime
