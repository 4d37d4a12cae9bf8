// The deferred renderer (private): GPU copies of a bake and the passes of one frame (view.h describes
// them). Needs a current OpenGL 4.5 core context for its whole life.
#pragma once

#include <array>
#include <memory>
#include <vector>

#include "gl.h"
#include "kiln/runtime/view.h"

namespace kiln::runtime {

class Renderer {
 public:
  static Result<std::unique_ptr<Renderer>> create(const BakeData& bake);

  // Renders one frame into the offscreen targets (resized to the options' size when needed).
  void render(const ViewOptions& options, const ViewCamera& camera);
  // The last frame read back (rows from the top), with the GL errors seen so far.
  Frame read_frame() const;
  // The sRGB 8-bit result, for blitting to a window.
  GLuint output_framebuffer() const { return ldr_fbo_; }
  int width() const { return width_; }
  int height() const { return height_; }
  // Scene bounds, for cameras.
  glm::vec3 bounds_min() const { return lo_; }
  glm::vec3 bounds_max() const { return hi_; }

 private:
  Renderer() = default;
  Result<void> build_programs();
  void upload_scene(const BakeData& bake);
  void upload_probes(const BakeData& bake);
  // The probe grid with visibility, for the instances without a lightmap: their pixels read it.
  void upload_volume(const BakeData& bake);
  void resize(int width, int height);
  void draw_probe_spheres();

  struct Mesh {
    gl::VertexArray vao;
    gl::Buffer vertices, indices;
    GLsizei count = 0;
    int material = 0;
    int page = -1;  // lightmap page; -1: lit by probes' SH
    bool has_normals = false;
    std::array<glm::vec3, 9> sh{};  // blended from the nearest probes (page == -1)
    bool has_sh = false;
    int instance = 0;
  };
  struct MaterialGpu {
    glm::vec4 base_color{1.0f};
    int base_texture = -1, base_texcoord = 0;
    glm::vec3 emissive{0.0f};
    int emissive_texture = -1, emissive_texcoord = 0;
    int normal_texture = -1, normal_texcoord = 0;
    float normal_scale = 1.0f;
    float metallic = 0.0f, roughness = 1.0f;
    bool mask = false;
    float cutoff = 0.5f;
  };
  // A sphere of the probes view: a probe lit by its SH (or a mirror ball), or a marker where a probe was
  // moved from (yellow) or dropped (red).
  enum class Marker { none = 0, moved = 1, dropped = 2 };
  struct SphereProbe {
    glm::vec3 position;
    std::array<glm::vec3, 9> sh;
    bool reflection;
    Marker marker = Marker::none;
  };
  void draw_gbuffer(const Mesh& m);

  gl::Program gbuffer_, lighting_, luminance_, bright_, blur_, tonemap_;
  std::vector<Mesh> meshes_;
  std::vector<MaterialGpu> materials_;
  std::vector<gl::Texture> images_;  // by scene image index (0 when unused)
  std::vector<gl::Texture> lightmaps_;
  std::vector<gl::Texture> directions_;  // per page with directional layers: 3 layers (R, G, B), else empty
  gl::Texture no_direction_;             // a 1×1×3 array bound where a page has none
  std::vector<gl::Texture> shadowmasks_;  // per page with a shadowmask (RGBA: channels 0–3), else empty
  gl::Buffer mixed_buffer_;               // the mixed lights, 4 vec4 each (upload_scene)
  int mixed_count_ = 0;
  gl::Texture black_;  // 1×1 stand-in for a missing texture
  gl::Texture specular_, dfg_;
  int specular_levels_ = 0;
  bool has_specular_ = false, has_dfg_ = false;
  gl::Buffer probe_buffer_;
  ProbeGrid grid_;            // visibility_size 0: no volume (the nearest probes' SH per instance instead)
  gl::Buffer volume_buffer_;  // per grid probe: nine SH coefficients (rgb), then (position, valid)
  gl::Texture moments_;       // per grid probe a layer: (mean, mean²) distance, octahedral
  int probe_count_ = 0;
  std::vector<SphereProbe> sphere_probes_;
  Mesh sphere_;
  float sphere_radius_ = 0.1f;
  gl::Buffer light_buffer_;
  std::size_t light_capacity_ = 0;
  glm::vec3 background_{0.0f};
  glm::vec3 lo_{0.0f}, hi_{0.0f};
  gl::VertexArray empty_vao_;

  int width_ = 0, height_ = 0;
  gl::Texture g_albedo_, g_normal_, g_material_, g_irradiance_, g_emission_, g_depth_;
  gl::Framebuffer gbuffer_fbo_;
  gl::Texture hdr_, ldr_;
  gl::Framebuffer ldr_fbo_;
  gl::Texture log_luminance_;
  gl::Framebuffer luminance_fbo_;
  int log_levels_ = 1;
  gl::Texture bloom_[2];
  gl::Framebuffer bloom_fbo_[2];
  int bloom_w_ = 1, bloom_h_ = 1;
  std::string renderer_name_;
};

}  // namespace kiln::runtime
