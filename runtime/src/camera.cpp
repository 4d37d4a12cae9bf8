// The default camera and the mode names (view.h).
#include <cmath>

#include "kiln/runtime/view.h"

namespace kiln::runtime {

namespace {

constexpr const char* kModeNames[] = {"lit", "lightmap", "albedo", "normals", "charts", "probes", "invalid"};

}  // namespace

std::optional<ViewMode> parse_mode(const std::string& name) {
  for (int i = 0; i < int(std::size(kModeNames)); ++i)
    if (name == kModeNames[i]) return ViewMode(i);
  return std::nullopt;
}

const char* to_string(ViewMode mode) { return kModeNames[int(mode)]; }

std::vector<std::string> mode_names() { return {std::begin(kModeNames), std::end(kModeNames)}; }

ViewCamera default_camera(const scene::Scene& scene, float aspect) {
  ViewCamera cam;
  if (!scene.cameras.empty()) {
    const auto& c = scene.cameras.front();
    cam.eye = c.position;
    cam.target = c.position + c.forward;
    cam.fov_degrees = c.yfov * 180.0f / 3.14159265f;
    return cam;
  }
  const scene::Bounds b = scene.bounds();
  if (b.empty()) return cam;
  const glm::vec3 centre = glm::vec3(0.5 * (b.min + b.max));
  const float radius = std::max(0.5f * float(glm::length(b.size())), 1e-3f);
  // Look at the centre from the +Z side, a little above, far enough that the bounding sphere fits both
  // the vertical and the horizontal field of view.
  const float fov = glm::radians(cam.fov_degrees);
  const float half = std::min(fov, 2.0f * std::atan(std::tan(0.5f * fov) * std::max(aspect, 1e-3f))) * 0.5f;
  const float distance = radius / std::sin(half);
  const glm::vec3 dir = glm::normalize(glm::vec3(0.35f, 0.3f, 1.0f));
  cam.eye = centre + dir * distance;
  cam.target = centre;
  return cam;
}

}  // namespace kiln::runtime
