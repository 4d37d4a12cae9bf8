// The deferred renderer (renderer.h): G-buffer pass, tiled lighting compute pass, log-luminance
// reduction, bloom and tone mapping.
#include "renderer.h"

#include <algorithm>
#include <cmath>

#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/type_ptr.hpp>

#include "shaders.h"

namespace kiln::runtime {

namespace {

constexpr int kLuminanceSize = 256;
constexpr int kTile = 16;

struct Vertex {
  glm::vec3 position;
  glm::vec3 normal;
  glm::vec2 uv0;
  glm::vec2 uv1;
};

std::string with_header(const char* body, bool exposure = false) {
  std::string s = "#version 450 core\n";
  s += shaders::common_glsl;
  if (exposure) s += shaders::exposure_glsl;
  s += "#line 1\n";
  s += body;
  return s;
}

GLint loc(GLuint program, const char* name) { return glGetUniformLocation(program, name); }
void set(GLuint p, const char* n, int v) { glProgramUniform1i(p, loc(p, n), v); }
void set(GLuint p, const char* n, bool v) { glProgramUniform1i(p, loc(p, n), v ? 1 : 0); }
void set(GLuint p, const char* n, float v) { glProgramUniform1f(p, loc(p, n), v); }
void set(GLuint p, const char* n, const glm::vec2& v) { glProgramUniform2fv(p, loc(p, n), 1, glm::value_ptr(v)); }
void set(GLuint p, const char* n, const glm::ivec2& v) { glProgramUniform2iv(p, loc(p, n), 1, glm::value_ptr(v)); }
void set(GLuint p, const char* n, const glm::ivec3& v) { glProgramUniform3iv(p, loc(p, n), 1, glm::value_ptr(v)); }
void set(GLuint p, const char* n, const glm::vec3& v) { glProgramUniform3fv(p, loc(p, n), 1, glm::value_ptr(v)); }
void set(GLuint p, const char* n, const glm::vec4& v) { glProgramUniform4fv(p, loc(p, n), 1, glm::value_ptr(v)); }
void set(GLuint p, const char* n, const glm::mat4& v) {
  glProgramUniformMatrix4fv(p, loc(p, n), 1, GL_FALSE, glm::value_ptr(v));
}

GLint gl_wrap(scene::WrapMode w) {
  switch (w) {
    case scene::WrapMode::clamp_to_edge: return GL_CLAMP_TO_EDGE;
    case scene::WrapMode::mirrored_repeat: return GL_MIRRORED_REPEAT;
    default: return GL_REPEAT;
  }
}

gl::Texture make_target(GLenum format, int w, int h, GLenum filter = GL_NEAREST, int levels = 1) {
  gl::Texture t = gl::make_texture(GL_TEXTURE_2D);
  glTextureStorage2D(t, levels, format, w, h);
  glTextureParameteri(t, GL_TEXTURE_MIN_FILTER, levels > 1 ? GL_LINEAR_MIPMAP_LINEAR : filter);
  glTextureParameteri(t, GL_TEXTURE_MAG_FILTER, filter);
  glTextureParameteri(t, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
  glTextureParameteri(t, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
  return t;
}

// A page's directional layers as a 3-layer array (the moment of R, G, B; xyz), bilinear like the page;
// none (0) when the page has none.
gl::Texture direction_array(const LightmapPage& page) {
  if (page.direction.empty()) return gl::Texture{};
  gl::Texture t = gl::make_texture(GL_TEXTURE_2D_ARRAY);
  glTextureStorage3D(t, 1, GL_RGBA16F, page.width, page.height, 3);
  std::vector<glm::vec4> layer(page.direction.size());
  for (int c = 0; c < 3; ++c) {
    for (std::size_t i = 0; i < layer.size(); ++i) layer[i] = glm::vec4(page.direction[i][c], 0.0f);
    glTextureSubImage3D(t, 0, 0, 0, c, page.width, page.height, 1, GL_RGBA, GL_FLOAT, layer.data());
  }
  glTextureParameteri(t, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
  glTextureParameteri(t, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
  glTextureParameteri(t, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
  glTextureParameteri(t, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
  return t;
}

// A page's shadowmask, bilinear like the page; none (0) when the page has none.
gl::Texture shadowmask_texture(const LightmapPage& page) {
  if (page.shadowmask.empty()) return gl::Texture{};
  gl::Texture t = make_target(GL_RGBA16F, page.width, page.height, GL_LINEAR);
  glTextureSubImage2D(t, 0, 0, 0, page.width, page.height, GL_RGBA, GL_FLOAT, page.shadowmask.data());
  return t;
}

// The mixed lights as gbuffer.frag reads them: (colour × intensity, type), (position, range),
// (direction, channel), (cos outer cone, 1 / (cos inner − cos outer), 0, 0).
std::vector<glm::vec4> mixed_light_records(const std::vector<MixedLight>& lights) {
  std::vector<glm::vec4> out;
  for (const MixedLight& m : lights) {
    const scene::Light& l = m.light;
    const float type = l.type == scene::LightType::directional ? 0.0f : l.type == scene::LightType::point ? 1.0f : 2.0f;
    const float cos_outer = std::cos(l.outer_cone_angle), cos_inner = std::cos(l.inner_cone_angle);
    const glm::vec3 dir = glm::length(l.direction) > 0.0f ? glm::normalize(l.direction) : glm::vec3(0, 0, -1);
    out.push_back(glm::vec4(l.color * l.intensity, type));
    out.push_back(glm::vec4(l.position, l.range));
    out.push_back(glm::vec4(dir, float(m.channel)));
    out.push_back(glm::vec4(cos_outer, 1.0f / std::max(0.001f, cos_inner - cos_outer), 0.0f, 0.0f));
  }
  return out;
}

gl::Framebuffer make_fbo(std::initializer_list<GLuint> colours, GLuint depth = 0) {
  GLuint id = 0;
  glCreateFramebuffers(1, &id);
  std::vector<GLenum> buffers;
  for (GLuint c : colours) {
    const GLenum attachment = GLenum(GL_COLOR_ATTACHMENT0 + buffers.size());
    glNamedFramebufferTexture(id, attachment, c, 0);
    buffers.push_back(attachment);
  }
  if (depth) glNamedFramebufferTexture(id, GL_DEPTH_ATTACHMENT, depth, 0);
  glNamedFramebufferDrawBuffers(id, GLsizei(buffers.size()), buffers.data());
  return gl::Framebuffer(id);
}

// A mesh in the G-buffer's vertex layout.
void upload_mesh(const std::vector<Vertex>& vertices, const std::vector<std::uint32_t>& indices, gl::VertexArray& vao,
                 gl::Buffer& vbo, gl::Buffer& ibo) {
  vbo = gl::make_buffer(vertices.data(), vertices.size() * sizeof(Vertex));
  ibo = gl::make_buffer(indices.data(), indices.size() * sizeof(std::uint32_t));
  GLuint id = 0;
  glCreateVertexArrays(1, &id);
  vao = gl::VertexArray(id);
  glVertexArrayVertexBuffer(id, 0, vbo, 0, sizeof(Vertex));
  glVertexArrayElementBuffer(id, ibo);
  const GLuint sizes[4] = {3, 3, 2, 2};
  const GLuint offsets[4] = {offsetof(Vertex, position), offsetof(Vertex, normal), offsetof(Vertex, uv0),
                             offsetof(Vertex, uv1)};
  for (GLuint a = 0; a < 4; ++a) {
    glEnableVertexArrayAttrib(id, a);
    glVertexArrayAttribFormat(id, a, GLint(sizes[a]), GL_FLOAT, GL_FALSE, offsets[a]);
    glVertexArrayAttribBinding(id, a, 0);
  }
}

}  // namespace

Result<std::unique_ptr<Renderer>> Renderer::create(const BakeData& bake) {
  std::unique_ptr<Renderer> r(new Renderer());
  const GLubyte* name = glGetString(GL_RENDERER);
  r->renderer_name_ = name ? reinterpret_cast<const char*>(name) : "unknown";
  if (auto ok = r->build_programs(); !ok) return ok.error();
  glEnable(GL_TEXTURE_CUBE_MAP_SEAMLESS);
  GLuint vao = 0;
  glCreateVertexArrays(1, &vao);
  r->empty_vao_ = gl::VertexArray(vao);
  r->black_ = gl::make_texture(GL_TEXTURE_2D);
  glTextureStorage2D(r->black_, 1, GL_RGBA16F, 1, 1);
  const float zero[4] = {0.0f, 0.0f, 0.0f, 0.0f};
  glTextureSubImage2D(r->black_, 0, 0, 0, 1, 1, GL_RGBA, GL_FLOAT, zero);
  r->upload_scene(bake);
  r->upload_probes(bake);
  r->upload_volume(bake);
  r->light_buffer_ = gl::make_buffer(nullptr, 32, GL_DYNAMIC_STORAGE_BIT);
  r->light_capacity_ = 1;
  return r;
}

Result<void> Renderer::build_programs() {
  const std::string common_vs = with_header(shaders::fullscreen_vert);
  struct Build {
    gl::Program* out;
    std::vector<std::pair<GLenum, std::string>> stages;
    const char* name;
  };
  const std::vector<Build> builds = {
      {&gbuffer_,
       {{GL_VERTEX_SHADER, with_header(shaders::gbuffer_vert)},
        {GL_FRAGMENT_SHADER, with_header(shaders::gbuffer_frag)}},
       "gbuffer"},
      {&lighting_, {{GL_COMPUTE_SHADER, with_header(shaders::lighting_comp)}}, "lighting"},
      {&luminance_,
       {{GL_VERTEX_SHADER, common_vs}, {GL_FRAGMENT_SHADER, with_header(shaders::luminance_frag)}},
       "luminance"},
      {&bright_,
       {{GL_VERTEX_SHADER, common_vs}, {GL_FRAGMENT_SHADER, with_header(shaders::bright_frag, true)}},
       "bright"},
      {&blur_, {{GL_VERTEX_SHADER, common_vs}, {GL_FRAGMENT_SHADER, with_header(shaders::blur_frag)}}, "blur"},
      {&tonemap_,
       {{GL_VERTEX_SHADER, common_vs}, {GL_FRAGMENT_SHADER, with_header(shaders::tonemap_frag, true)}},
       "tonemap"},
  };
  for (const auto& b : builds) {
    Result<gl::Program> p = Error{};
    if (b.stages.size() == 1) {
      p = gl::link_program({{b.stages[0].first, b.name, b.stages[0].second.c_str()}});
    } else {
      p = gl::link_program({{b.stages[0].first, b.name, b.stages[0].second.c_str()},
                            {b.stages[1].first, b.name, b.stages[1].second.c_str()}});
    }
    if (!p) return p.error();
    *b.out = std::move(*p);
  }
  return {};
}

void Renderer::upload_scene(const BakeData& bake) {
  const scene::Scene& s = bake.scene;
  const scene::Bounds b = s.bounds();
  lo_ = b.empty() ? glm::vec3(-1.0f) : glm::vec3(b.min);
  hi_ = b.empty() ? glm::vec3(1.0f) : glm::vec3(b.max);
  background_ = bake.sky;

  // Images, uploaded once each as RGBA16F with mips (they are linear already).
  images_.resize(s.images.size());
  auto image_texture = [&](const scene::TextureRef& ref) -> int {
    if (!ref.valid() || std::size_t(ref.image) >= s.images.size()) return -1;
    const scene::Image& img = s.images[std::size_t(ref.image)];
    if (img.texels.empty() || img.width <= 0 || img.height <= 0) return -1;
    if (!images_[std::size_t(ref.image)]) {
      const int levels = 1 + int(std::floor(std::log2(double(std::max(img.width, img.height)))));
      gl::Texture t = gl::make_texture(GL_TEXTURE_2D);
      glTextureStorage2D(t, levels, GL_RGBA16F, img.width, img.height);
      glTextureSubImage2D(t, 0, 0, 0, img.width, img.height, GL_RGBA, GL_FLOAT, img.texels.data());
      glGenerateTextureMipmap(t);
      glTextureParameteri(t, GL_TEXTURE_MIN_FILTER, GL_LINEAR_MIPMAP_LINEAR);
      glTextureParameteri(t, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
      glTextureParameteri(t, GL_TEXTURE_WRAP_S, gl_wrap(ref.wrap_s));
      glTextureParameteri(t, GL_TEXTURE_WRAP_T, gl_wrap(ref.wrap_t));
      images_[std::size_t(ref.image)] = std::move(t);
    }
    return ref.image;
  };
  for (const auto& m : s.materials) {
    MaterialGpu g;
    g.base_color = m.base_color;
    g.base_texture = image_texture(m.base_color_texture);
    g.base_texcoord = m.base_color_texture.texcoord;
    g.emissive = m.emissive;
    g.emissive_texture = image_texture(m.emissive_texture);
    g.emissive_texcoord = m.emissive_texture.texcoord;
    g.normal_texture = image_texture(m.normal_texture);
    g.normal_texcoord = m.normal_texture.texcoord;
    g.normal_scale = m.normal_scale;
    g.metallic = m.metallic;
    g.roughness = m.roughness;
    g.mask = m.alpha_mode == scene::AlphaMode::mask;
    g.cutoff = m.alpha_cutoff;
    materials_.push_back(g);
  }

  for (const auto& page : bake.pages) {
    gl::Texture t = make_target(GL_RGBA16F, page.width, page.height, GL_LINEAR);
    glTextureSubImage2D(t, 0, 0, 0, page.width, page.height, GL_RGBA, GL_FLOAT, page.texels.data());
    lightmaps_.push_back(std::move(t));
    directions_.push_back(direction_array(page));
    shadowmasks_.push_back(shadowmask_texture(page));
  }
  const std::vector<glm::vec4> mixed = mixed_light_records(bake.mixed_lights);
  mixed_count_ = int(bake.mixed_lights.size());
  mixed_buffer_ = gl::make_buffer(mixed.empty() ? nullptr : mixed.data(),
                                  std::max<std::size_t>(1, mixed.size()) * sizeof(glm::vec4));
  no_direction_ = gl::make_texture(GL_TEXTURE_2D_ARRAY);
  glTextureStorage3D(no_direction_, 1, GL_RGBA16F, 1, 1, 3);

  // Without a probe grid, the probes that light the instances the lightmaps leave out: the nearest four
  // valid ones, blended by inverse squared distance from the instance's centre (SH is linear, so blending
  // coefficients is exact).
  std::vector<const Probe*> valid;
  for (const auto& p : bake.probes)
    if (p.valid) valid.push_back(&p);
  int instance = 0;
  for (const auto& inst : s.instances) {
    Mesh mesh;
    mesh.material = inst.material;
    mesh.page = inst.lightmap_page;
    mesh.has_normals = inst.normals.size() == inst.positions.size();
    mesh.instance = instance++;
    std::vector<Vertex> vertices(inst.positions.size());
    for (std::size_t i = 0; i < vertices.size(); ++i) {
      vertices[i].position = inst.positions[i];
      vertices[i].normal = mesh.has_normals ? inst.normals[i] : glm::vec3(0.0f);
      vertices[i].uv0 = i < inst.uv0.size() ? inst.uv0[i] : glm::vec2(0.0f);
      vertices[i].uv1 = i < inst.uv1.size() ? inst.uv1[i] : glm::vec2(0.0f);
    }
    if (mesh.page < 0 && !valid.empty()) {
      glm::vec3 lo(std::numeric_limits<float>::max()), hi(-std::numeric_limits<float>::max());
      for (const auto& p : inst.positions) lo = glm::min(lo, p), hi = glm::max(hi, p);
      const glm::vec3 centre = 0.5f * (lo + hi);
      std::vector<std::pair<float, const Probe*>> by_distance;
      for (const Probe* p : valid) by_distance.push_back({glm::length(p->position - centre), p});
      std::sort(by_distance.begin(), by_distance.end(), [](const auto& x, const auto& y) { return x.first < y.first; });
      by_distance.resize(std::min<std::size_t>(4, by_distance.size()));
      float total = 0.0f;
      for (const auto& [d, p] : by_distance) {
        const float w = 1.0f / std::max(d * d, 1e-6f);
        for (int k = 0; k < 9; ++k) mesh.sh[k] += w * p->sh[k];
        total += w;
      }
      for (auto& c : mesh.sh) c /= total;
      mesh.has_sh = true;
    }
    mesh.count = GLsizei(inst.indices.size());
    if (mesh.count == 0) continue;
    upload_mesh(vertices, inst.indices, mesh.vao, mesh.vertices, mesh.indices);
    meshes_.push_back(std::move(mesh));
  }

  // The sphere drawn at each probe in the probes view (unit radius, scaled per probe).
  constexpr int kRings = 16, kSegments = 32;
  std::vector<Vertex> sv;
  std::vector<std::uint32_t> si;
  for (int r = 0; r <= kRings; ++r) {
    const float theta = float(M_PI) * float(r) / kRings;
    for (int c = 0; c <= kSegments; ++c) {
      const float phi = 2.0f * float(M_PI) * float(c) / kSegments;
      const glm::vec3 n(std::sin(theta) * std::cos(phi), std::cos(theta), std::sin(theta) * std::sin(phi));
      sv.push_back({n, n, glm::vec2(0.0f), glm::vec2(0.0f)});
    }
  }
  for (int r = 0; r < kRings; ++r)
    for (int c = 0; c < kSegments; ++c) {
      const std::uint32_t a = std::uint32_t(r * (kSegments + 1) + c), b2 = a + kSegments + 1;
      si.insert(si.end(), {a, a + 1, b2, a + 1, b2 + 1, b2});
    }
  upload_mesh(sv, si, sphere_.vao, sphere_.vertices, sphere_.indices);
  sphere_.count = GLsizei(si.size());
}

void Renderer::upload_volume(const BakeData& bake) {
  const ProbeGrid& g = bake.grid;
  if (g.visibility_size < 1) return;
  const int n = g.counts.x * g.counts.y * g.counts.z, size = g.visibility_size;
  std::vector<glm::vec4> records;
  std::vector<glm::vec2> moments(std::size_t(size) * size * std::size_t(n), glm::vec2(0.0f));
  for (int i = 0; i < n; ++i) {
    const Probe& p = bake.probes[std::size_t(i)];
    for (int k = 0; k < 9; ++k) records.push_back(glm::vec4(p.sh[std::size_t(k)], 0.0f));
    records.push_back(glm::vec4(p.position, p.valid ? 1.0f : 0.0f));
    if (p.valid) std::copy(p.moments.begin(), p.moments.end(), moments.begin() + std::ptrdiff_t(i) * size * size);
  }
  volume_buffer_ = gl::make_buffer(records.data(), records.size() * sizeof(glm::vec4));
  moments_ = gl::make_texture(GL_TEXTURE_2D_ARRAY);
  glTextureStorage3D(moments_, 1, GL_RG32F, size, size, n);
  glTextureSubImage3D(moments_, 0, 0, 0, 0, size, size, n, GL_RG, GL_FLOAT, moments.data());
  grid_ = g;
}

void Renderer::upload_probes(const BakeData& bake) {
  // Specular cubes of every probe that has them, as one cube-map array whose mips are the roughness
  // levels; the lighting pass takes the nearest (reflection probes only, when there are any).
  bool any_reflection = false;
  for (const auto& p : bake.probes) any_reflection |= p.valid && p.reflection && !p.specular.empty();
  std::vector<const Probe*> cubes;
  for (const auto& p : bake.probes)
    if (p.valid && !p.specular.empty() && (p.reflection || !any_reflection)) cubes.push_back(&p);
  std::vector<glm::vec4> positions;
  if (!cubes.empty()) {
    const int size = cubes[0]->specular[0].size;
    specular_levels_ = int(cubes[0]->specular.size());
    specular_ = gl::make_texture(GL_TEXTURE_CUBE_MAP_ARRAY);
    glTextureStorage3D(specular_, specular_levels_, GL_RGBA16F, size, size, GLsizei(6 * cubes.size()));
    for (std::size_t layer = 0; layer < cubes.size(); ++layer) {
      for (int k = 0; k < specular_levels_; ++k) {
        const CubeLevel& level = cubes[layer]->specular[std::size_t(k)];
        const std::size_t face = std::size_t(level.size) * level.size;
        for (int f = 0; f < 6; ++f)
          glTextureSubImage3D(specular_, k, 0, 0, GLint(6 * layer + std::size_t(f)), level.size, level.size, 1, GL_RGB,
                              GL_FLOAT, level.texels.data() + face * std::size_t(f));
      }
      positions.push_back(glm::vec4(cubes[layer]->position, float(layer)));
    }
    glTextureParameteri(specular_, GL_TEXTURE_MIN_FILTER, GL_LINEAR_MIPMAP_LINEAR);
    glTextureParameteri(specular_, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    glTextureParameteri(specular_, GL_TEXTURE_MAX_LEVEL, specular_levels_ - 1);
    has_specular_ = true;
  } else {
    specular_ = gl::make_texture(GL_TEXTURE_CUBE_MAP_ARRAY);
    glTextureStorage3D(specular_, 1, GL_RGBA16F, 1, 1, 6);
    const float zero[4] = {0.0f, 0.0f, 0.0f, 0.0f};
    for (int f = 0; f < 6; ++f) glTextureSubImage3D(specular_, 0, 0, 0, f, 1, 1, 1, GL_RGBA, GL_FLOAT, zero);
    specular_levels_ = 1;
  }
  probe_count_ = int(positions.size());
  probe_buffer_ = gl::make_buffer(positions.data(), positions.size() * sizeof(glm::vec4));

  if (!bake.dfg.texels.empty()) {
    dfg_ = make_target(GL_RG32F, bake.dfg.width, bake.dfg.height, GL_LINEAR);
    glTextureSubImage2D(dfg_, 0, 0, 0, bake.dfg.width, bake.dfg.height, GL_RG, GL_FLOAT, bake.dfg.texels.data());
    has_dfg_ = true;
  } else {
    dfg_ = make_target(GL_RG32F, 1, 1, GL_LINEAR);
    const float zero[2] = {0.0f, 0.0f};
    glTextureSubImage2D(dfg_, 0, 0, 0, 1, 1, GL_RG, GL_FLOAT, zero);
  }

  // Spheres for the probes view, sized to a third of the spacing between neighbours.
  float spacing = std::numeric_limits<float>::max();
  for (std::size_t i = 0; i < bake.probes.size(); ++i) {
    const auto& p = bake.probes[i];
    if (!p.valid || p.moved)
      sphere_probes_.push_back({p.requested_position, {}, false, p.valid ? Marker::moved : Marker::dropped});
    if (!p.valid) continue;
    sphere_probes_.push_back({p.position, p.sh, p.reflection && !p.specular.empty()});
    for (std::size_t j = 0; j < i; ++j)
      if (bake.probes[j].valid) spacing = std::min(spacing, glm::length(bake.probes[j].position - p.position));
  }
  const float diag = glm::length(hi_ - lo_);
  sphere_radius_ = std::min(0.03f * diag, spacing < std::numeric_limits<float>::max() ? 0.3f * spacing : 1e30f);
}

void Renderer::resize(int w, int h) {
  if (w == width_ && h == height_) return;
  width_ = w;
  height_ = h;
  g_albedo_ = make_target(GL_SRGB8_ALPHA8, w, h);
  g_normal_ = make_target(GL_RG16F, w, h);
  g_material_ = make_target(GL_RGBA8, w, h);
  g_irradiance_ = make_target(GL_RGBA16F, w, h);
  g_emission_ = make_target(GL_RGBA16F, w, h);
  g_depth_ = make_target(GL_DEPTH_COMPONENT32F, w, h);
  gbuffer_fbo_ = make_fbo({g_albedo_, g_normal_, g_material_, g_irradiance_, g_emission_}, g_depth_);
  hdr_ = make_target(GL_RGBA16F, w, h, GL_LINEAR);
  ldr_ = make_target(GL_RGBA8, w, h);
  ldr_fbo_ = make_fbo({ldr_});
  log_levels_ = 1 + int(std::log2(double(kLuminanceSize)));
  log_luminance_ = make_target(GL_RG32F, kLuminanceSize, kLuminanceSize, GL_LINEAR, log_levels_);
  luminance_fbo_ = make_fbo({log_luminance_});
  bloom_w_ = std::max(1, w / 4);
  bloom_h_ = std::max(1, h / 4);
  for (int i = 0; i < 2; ++i) {
    bloom_[i] = make_target(GL_RGBA16F, bloom_w_, bloom_h_, GL_LINEAR);
    bloom_fbo_[i] = make_fbo({bloom_[i]});
  }
}

void Renderer::draw_probe_spheres() {
  const GLuint p = gbuffer_;
  set(p, "u_has_base_texture", false);
  set(p, "u_has_emissive_texture", false);
  set(p, "u_has_normal_texture", false);
  set(p, "u_directional", false);
  set(p, "u_emissive", glm::vec3(0.0f));
  set(p, "u_mask", false);
  set(p, "u_has_normals", true);
  glBindVertexArray(sphere_.vao);
  // The markers last and through everything: where a probe was moved from or dropped is inside geometry.
  std::vector<const SphereProbe*> order;
  for (const auto& sp : sphere_probes_)
    if (sp.marker == Marker::none) order.push_back(&sp);
  const std::size_t probes = order.size();
  for (const auto& sp : sphere_probes_)
    if (sp.marker != Marker::none) order.push_back(&sp);
  for (std::size_t i = 0; i < order.size(); ++i) {
    if (i == probes) glDisable(GL_DEPTH_TEST);
    const SphereProbe& sp = *order[i];
    glm::mat4 model =
        glm::translate(glm::mat4(1.0f), sp.position) * glm::scale(glm::mat4(1.0f), glm::vec3(sphere_radius_));
    set(p, "u_model", model);
    set(p, "u_base_color", glm::vec4(1.0f));
    // A reflection probe is a mirror ball (it shows its own level 0); an irradiance probe a white
    // diffuse ball lit by its own SH.
    set(p, "u_metallic", sp.reflection ? 1.0f : 0.0f);
    set(p, "u_roughness", sp.reflection ? 0.0f : 1.0f);
    set(p, "u_irradiance_source", sp.reflection ? 2 : 1);
    glProgramUniform3fv(p, loc(p, "u_sh"), 9, glm::value_ptr(sp.sh[0]));
    set(p, "u_instance", -1);
    set(p, "u_marker", int(sp.marker));
    glDrawElements(GL_TRIANGLES, sphere_.count, GL_UNSIGNED_INT, nullptr);
  }
  glEnable(GL_DEPTH_TEST);
  set(p, "u_marker", 0);
}

// One instance into the G-buffer: its material's uniforms and textures, its lightmap page's layers.
void Renderer::draw_gbuffer(const Mesh& m) {
  const GLuint g = gbuffer_;
  const MaterialGpu& mat = materials_[std::size_t(m.material)];
  set(g, "u_base_color", mat.base_color);
  set(g, "u_has_base_texture", mat.base_texture >= 0);
  set(g, "u_base_texcoord", mat.base_texcoord);
  glBindTextureUnit(0, mat.base_texture >= 0 ? GLuint(images_[std::size_t(mat.base_texture)]) : GLuint(black_));
  set(g, "u_emissive", mat.emissive);
  set(g, "u_has_emissive_texture", mat.emissive_texture >= 0);
  set(g, "u_emissive_texcoord", mat.emissive_texcoord);
  glBindTextureUnit(1,
                    mat.emissive_texture >= 0 ? GLuint(images_[std::size_t(mat.emissive_texture)]) : GLuint(black_));
  set(g, "u_metallic", mat.metallic);
  set(g, "u_roughness", mat.roughness);
  set(g, "u_mask", mat.mask);
  set(g, "u_cutoff", mat.cutoff);
  set(g, "u_has_normals", m.has_normals);
  set(g, "u_instance", m.instance);
  const int source = m.page >= 0 ? 0 : grid_.visibility_size > 0 ? 3 : (m.has_sh ? 1 : 2);
  set(g, "u_irradiance_source", source);
  glBindTextureUnit(2, m.page >= 0 ? GLuint(lightmaps_[std::size_t(m.page)]) : GLuint(black_));
  const bool directional = m.page >= 0 && directions_[std::size_t(m.page)];
  set(g, "u_directional", directional);
  glBindTextureUnit(3, directional ? GLuint(directions_[std::size_t(m.page)]) : GLuint(no_direction_));
  set(g, "u_has_normal_texture", mat.normal_texture >= 0);
  set(g, "u_normal_texcoord", mat.normal_texcoord);
  set(g, "u_normal_scale", mat.normal_scale);
  glBindTextureUnit(4, mat.normal_texture >= 0 ? GLuint(images_[std::size_t(mat.normal_texture)]) : GLuint(black_));
  const bool masked = m.page >= 0 && shadowmasks_[std::size_t(m.page)];
  set(g, "u_mixed_count", masked ? mixed_count_ : 0);
  glBindTextureUnit(5, masked ? GLuint(shadowmasks_[std::size_t(m.page)]) : GLuint(black_));
  if (m.has_sh) glProgramUniform3fv(g, loc(g, "u_sh"), 9, glm::value_ptr(m.sh[0]));
  glBindVertexArray(m.vao);
  glDrawElements(GL_TRIANGLES, m.count, GL_UNSIGNED_INT, nullptr);
}

void Renderer::render(const ViewOptions& o, const ViewCamera& cam) {
  resize(std::max(1, o.width), std::max(1, o.height));
  const int mode = int(o.mode);

  // Camera.
  const float diag = std::max(glm::length(hi_ - lo_), 1e-3f);
  const glm::vec3 centre = 0.5f * (lo_ + hi_);
  glm::vec3 forward = cam.target - cam.eye;
  if (glm::length(forward) < 1e-9f) forward = glm::vec3(0.0f, 0.0f, -1.0f);
  forward = glm::normalize(forward);
  const glm::vec3 up = std::abs(forward.y) > 0.999f ? glm::vec3(0.0f, 0.0f, -1.0f) : glm::vec3(0.0f, 1.0f, 0.0f);
  const glm::mat4 view = glm::lookAt(cam.eye, cam.eye + forward, up);
  const float far_plane = glm::length(cam.eye - centre) + 2.0f * diag;
  const float near_plane = std::max(1e-4f, 1e-3f * diag);
  const glm::mat4 proj = glm::perspective(glm::radians(std::clamp(cam.fov_degrees, 1.0f, 170.0f)),
                                          float(width_) / float(height_), near_plane, far_plane);
  const glm::mat4 view_proj = proj * view;

  // 1. Geometry pass.
  glBindFramebuffer(GL_FRAMEBUFFER, gbuffer_fbo_);
  glViewport(0, 0, width_, height_);
  glEnable(GL_FRAMEBUFFER_SRGB);  // albedo is stored sRGB-encoded
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LESS);
  glDisable(GL_CULL_FACE);
  glDisable(GL_BLEND);
  const float zero[4] = {0.0f, 0.0f, 0.0f, 0.0f};
  for (int i = 0; i < 5; ++i) glClearNamedFramebufferfv(gbuffer_fbo_, GL_COLOR, i, zero);
  const float one = 1.0f;
  glClearNamedFramebufferfv(gbuffer_fbo_, GL_DEPTH, 0, &one);
  glUseProgram(gbuffer_);
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 2, mixed_buffer_);
  const GLuint g = gbuffer_;
  if (grid_.visibility_size > 0) {
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 3, volume_buffer_);
    glBindTextureUnit(6, moments_);
    set(g, "u_grid_counts", grid_.counts);
    set(g, "u_grid_origin", grid_.origin);
    set(g, "u_grid_spacing", grid_.spacing);
  }
  set(g, "u_view_proj", view_proj);
  set(g, "u_model", glm::mat4(1.0f));
  set(g, "u_mode", mode);
  for (const Mesh& m : meshes_) draw_gbuffer(m);
  if (o.mode == ViewMode::probes && !sphere_probes_.empty()) draw_probe_spheres();
  glDisable(GL_FRAMEBUFFER_SRGB);
  glDisable(GL_DEPTH_TEST);

  // 2. Lighting: tiled light culling and shading in one compute pass.
  if (o.lights.size() > light_capacity_) {
    light_capacity_ = o.lights.size();
    light_buffer_ = gl::make_buffer(nullptr, light_capacity_ * 2 * sizeof(glm::vec4), GL_DYNAMIC_STORAGE_BIT);
  }
  std::vector<glm::vec4> packed;
  for (const auto& l : o.lights) {
    packed.push_back(glm::vec4(l.position, std::max(l.range, 1e-4f)));
    packed.push_back(glm::vec4(l.intensity, 0.0f));
  }
  if (!packed.empty())
    glNamedBufferSubData(light_buffer_, 0, GLsizeiptr(packed.size() * sizeof(glm::vec4)), packed.data());
  const GLuint l = lighting_;
  glUseProgram(l);
  set(l, "u_light_count", int(o.lights.size()));
  set(l, "u_cull", o.cull_lights);
  set(l, "u_probe_count", probe_count_);
  set(l, "u_has_specular", has_specular_);
  set(l, "u_has_dfg", has_dfg_);
  set(l, "u_specular_on", o.specular);
  set(l, "u_specular_lods", float(std::max(0, specular_levels_ - 1)));
  set(l, "u_inv_view_proj", glm::inverse(view_proj));
  set(l, "u_camera", cam.eye);
  set(l, "u_size", glm::ivec2(width_, height_));
  set(l, "u_mode", mode);
  set(l, "u_background", background_);
  const GLuint inputs[6] = {g_albedo_, g_normal_, g_material_, g_irradiance_, g_emission_, g_depth_};
  for (GLuint i = 0; i < 6; ++i) glBindTextureUnit(i, inputs[i]);
  glBindTextureUnit(6, specular_);
  glBindTextureUnit(7, dfg_);
  glBindImageTexture(0, hdr_, 0, GL_FALSE, 0, GL_WRITE_ONLY, GL_RGBA16F);
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 0, light_buffer_);
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 1, probe_buffer_);
  glDispatchCompute(GLuint((width_ + kTile - 1) / kTile), GLuint((height_ + kTile - 1) / kTile), 1);
  glMemoryBarrier(GL_TEXTURE_FETCH_BARRIER_BIT | GL_SHADER_IMAGE_ACCESS_BARRIER_BIT);

  // 3. Log-average luminance: a small log-luminance image, reduced by its mip chain.
  glBindVertexArray(empty_vao_);
  glBindFramebuffer(GL_FRAMEBUFFER, luminance_fbo_);
  glViewport(0, 0, kLuminanceSize, kLuminanceSize);
  glUseProgram(luminance_);
  glBindTextureUnit(0, hdr_);
  glBindTextureUnit(1, g_depth_);
  glDrawArrays(GL_TRIANGLES, 0, 3);
  glGenerateTextureMipmap(log_luminance_);

  auto exposure_uniforms = [&](GLuint p) {
    set(p, "u_log_level", float(log_levels_ - 1));
    set(p, "u_fixed_exposure", o.exposure.has_value());
    set(p, "u_exposure", o.exposure.value_or(1.0f));
    set(p, "u_key", o.key);
  };

  // 4. Bloom at a quarter of the resolution: bright pass, then two separable blurs.
  const bool bloom = o.bloom && o.mode != ViewMode::albedo && o.mode != ViewMode::normals && o.mode != ViewMode::charts;
  if (bloom) {
    glBindFramebuffer(GL_FRAMEBUFFER, bloom_fbo_[0]);
    glViewport(0, 0, bloom_w_, bloom_h_);
    glUseProgram(bright_);
    exposure_uniforms(bright_);
    set(bright_.get(), "u_threshold", o.bloom_threshold);
    glBindTextureUnit(0, hdr_);
    glBindTextureUnit(1, log_luminance_);
    glDrawArrays(GL_TRIANGLES, 0, 3);
    glUseProgram(blur_);
    for (int pass = 0; pass < 4; ++pass) {
      const int src = pass % 2, dst = 1 - src;
      glBindFramebuffer(GL_FRAMEBUFFER, bloom_fbo_[dst]);
      set(blur_.get(), "u_direction",
          pass % 2 == 0 ? glm::vec2(1.0f / bloom_w_, 0.0f) : glm::vec2(0.0f, 1.0f / bloom_h_));
      glBindTextureUnit(0, bloom_[src]);
      glDrawArrays(GL_TRIANGLES, 0, 3);
    }
  }

  // 5. Tone mapping into the sRGB 8-bit output.
  glBindFramebuffer(GL_FRAMEBUFFER, ldr_fbo_);
  glViewport(0, 0, width_, height_);
  glUseProgram(tonemap_);
  const GLuint t = tonemap_;
  exposure_uniforms(t);
  set(t, "u_mode", mode);
  set(t, "u_tonemap", o.tonemap);
  set(t, "u_white", o.white);
  set(t, "u_bloom_on", bloom);
  set(t, "u_bloom_strength", o.bloom_strength);
  glBindTextureUnit(0, hdr_);
  glBindTextureUnit(1, log_luminance_);
  glBindTextureUnit(2, bloom_[0]);
  glDrawArrays(GL_TRIANGLES, 0, 3);
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
}

Frame Renderer::read_frame() const {
  Frame f;
  f.width = width_;
  f.height = height_;
  f.renderer = renderer_name_;
  const std::size_t n = std::size_t(width_) * height_;
  std::vector<unsigned char> rgba(4 * n);
  glGetTextureImage(ldr_, 0, GL_RGBA, GL_UNSIGNED_BYTE, GLsizei(rgba.size()), rgba.data());
  std::vector<glm::vec4> hdr(n);
  glGetTextureImage(hdr_, 0, GL_RGBA, GL_FLOAT, GLsizei(hdr.size() * sizeof(glm::vec4)), hdr.data());
  f.srgb.resize(4 * n);
  f.hdr.resize(n);
  for (int y = 0; y < height_; ++y) {  // GL's row 0 is the bottom one
    const std::size_t src = std::size_t(height_ - 1 - y) * width_, dst = std::size_t(y) * width_;
    std::copy_n(rgba.data() + 4 * src, 4 * std::size_t(width_), f.srgb.data() + 4 * dst);
    for (int x = 0; x < width_; ++x) f.hdr[dst + std::size_t(x)] = glm::vec3(hdr[src + std::size_t(x)]);
  }
  float top[2] = {0.0f, 0.0f};
  glGetTextureImage(log_luminance_, log_levels_ - 1, GL_RG, GL_FLOAT, sizeof(top), top);
  f.log_average_luminance = top[1] > 0.0f ? std::exp(top[0] / top[1]) : 0.0f;
  int errors = 0;
  while (glGetError() != GL_NO_ERROR) ++errors;
  f.gl_errors = gl::debug_error_count() + errors;
  return f;
}

}  // namespace kiln::runtime
