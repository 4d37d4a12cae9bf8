// OpenGL helpers of the runtime (private): shader programs, owned GL objects, KHR_debug reporting.
#pragma once

#include <string>
#include <utility>

#include <epoxy/gl.h>

#include "kiln/core/result.h"

namespace kiln::runtime::gl {

// An owned GL name, deleted with `del` when the wrapper dies.
template <void (*Del)(GLuint)>
class Name {
 public:
  Name() = default;
  explicit Name(GLuint id) : id_(id) {}
  Name(Name&& o) noexcept : id_(std::exchange(o.id_, 0)) {}
  Name& operator=(Name&& o) noexcept {
    if (this != &o) {
      reset();
      id_ = std::exchange(o.id_, 0);
    }
    return *this;
  }
  Name(const Name&) = delete;
  Name& operator=(const Name&) = delete;
  ~Name() { reset(); }
  void reset() {
    if (id_) Del(id_);
    id_ = 0;
  }
  GLuint get() const { return id_; }
  operator GLuint() const { return id_; }

 private:
  GLuint id_ = 0;
};

void delete_texture(GLuint id);
void delete_buffer(GLuint id);
void delete_framebuffer(GLuint id);
void delete_vertex_array(GLuint id);
void delete_program(GLuint id);
void delete_sampler(GLuint id);

using Texture = Name<delete_texture>;
using Buffer = Name<delete_buffer>;
using Framebuffer = Name<delete_framebuffer>;
using VertexArray = Name<delete_vertex_array>;
using Program = Name<delete_program>;
using Sampler = Name<delete_sampler>;

Texture make_texture(GLenum target);
Buffer make_buffer(const void* data, std::size_t bytes, GLbitfield flags = 0);

// Compiles and links a program from shader sources (kind: GL_VERTEX_SHADER, ...). The error names the
// shader and carries the driver's log.
struct Stage {
  GLenum kind;
  const char* name;
  const char* source;
};
Result<Program> link_program(std::initializer_list<Stage> stages);

// KHR_debug: messages of type ERROR are counted and the first few logged on stderr; others are ignored
// unless KILN_GL_DEBUG is set in the environment.
void install_debug_callback();
int debug_error_count();

}  // namespace kiln::runtime::gl
