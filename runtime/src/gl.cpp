// OpenGL helpers (gl.h).
#include "gl.h"

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <vector>

namespace kiln::runtime::gl {

void delete_texture(GLuint id) { glDeleteTextures(1, &id); }
void delete_buffer(GLuint id) { glDeleteBuffers(1, &id); }
void delete_framebuffer(GLuint id) { glDeleteFramebuffers(1, &id); }
void delete_vertex_array(GLuint id) { glDeleteVertexArrays(1, &id); }
void delete_program(GLuint id) { glDeleteProgram(id); }
void delete_sampler(GLuint id) { glDeleteSamplers(1, &id); }

Texture make_texture(GLenum target) {
  GLuint id = 0;
  glCreateTextures(target, 1, &id);
  return Texture(id);
}

Buffer make_buffer(const void* data, std::size_t bytes, GLbitfield flags) {
  GLuint id = 0;
  glCreateBuffers(1, &id);
  glNamedBufferStorage(id, GLsizeiptr(std::max<std::size_t>(bytes, 16)), data, flags);
  return Buffer(id);
}

namespace {

// A shader's or program's info log as one line.
template <class GetIv, class GetLog>
std::string info_log(GLuint id, GetIv get_iv, GetLog get_log) {
  GLint len = 0;
  get_iv(id, GL_INFO_LOG_LENGTH, &len);
  std::string log(std::size_t(std::max(len, 1)), '\0');
  get_log(id, len, nullptr, log.data());
  while (!log.empty() && (log.back() == '\n' || log.back() == '\0')) log.pop_back();
  for (char& c : log)
    if (c == '\n') c = ' ';
  return log;
}

}  // namespace

Result<Program> link_program(std::initializer_list<Stage> stages) {
  Program program(glCreateProgram());
  std::vector<GLuint> shaders;
  std::string names;
  for (const Stage& s : stages) {
    GLuint sh = glCreateShader(s.kind);
    glShaderSource(sh, 1, &s.source, nullptr);
    glCompileShader(sh);
    GLint ok = 0;
    glGetShaderiv(sh, GL_COMPILE_STATUS, &ok);
    if (!ok) {
      const std::string log = info_log(sh, glGetShaderiv, glGetShaderInfoLog);
      glDeleteShader(sh);
      for (GLuint o : shaders) glDeleteShader(o);
      return Error{ErrorCode::internal, std::string("shader ") + s.name + " does not compile: " + log};
    }
    glAttachShader(program, sh);
    shaders.push_back(sh);
    if (!names.empty()) names += '+';
    names += s.name;
  }
  glLinkProgram(program);
  for (GLuint sh : shaders) glDeleteShader(sh);
  GLint ok = 0;
  glGetProgramiv(program, GL_LINK_STATUS, &ok);
  if (!ok) {
    std::string message = "shaders ";  // built up in steps: GCC 12 warns (-Wrestrict) on "literal" + string&&
    message += names;
    message += " do not link: ";
    message += info_log(program, glGetProgramiv, glGetProgramInfoLog);
    return Error{ErrorCode::internal, message};
  }
  return program;
}

namespace {

std::atomic<int> g_errors{0};

void GLAPIENTRY on_debug(GLenum source, GLenum type, GLuint id, GLenum severity, GLsizei length, const GLchar* message,
                         const void*) {
  (void)source;
  (void)id;
  (void)length;
  static const bool verbose = std::getenv("KILN_GL_DEBUG") != nullptr;
  if (type == GL_DEBUG_TYPE_ERROR) {
    if (g_errors.fetch_add(1) < 8) std::fprintf(stderr, "kiln view: OpenGL error: %s\n", message);
  } else if (verbose && severity != GL_DEBUG_SEVERITY_NOTIFICATION) {
    std::fprintf(stderr, "kiln view: OpenGL: %s\n", message);
  }
}

}  // namespace

void install_debug_callback() {
  glEnable(GL_DEBUG_OUTPUT);
  glEnable(GL_DEBUG_OUTPUT_SYNCHRONOUS);
  glDebugMessageCallback(on_debug, nullptr);
  glDebugMessageControl(GL_DONT_CARE, GL_DONT_CARE, GL_DONT_CARE, 0, nullptr, GL_TRUE);
}

int debug_error_count() { return g_errors.load(); }

}  // namespace kiln::runtime::gl
