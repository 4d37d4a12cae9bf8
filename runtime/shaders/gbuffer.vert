// Geometry pass: scene instances are already in world space (u_model = identity); probe spheres are not.
layout(location = 0) in vec3 a_position;
layout(location = 1) in vec3 a_normal;
layout(location = 2) in vec2 a_uv0;
layout(location = 3) in vec2 a_uv1;

uniform mat4 u_view_proj;
uniform mat4 u_model;

out vec3 v_position;
out vec3 v_normal;
out vec2 v_uv0;
out vec2 v_uv1;

void main() {
  vec4 w = u_model * vec4(a_position, 1.0);
  v_position = w.xyz;
  v_normal = mat3(u_model) * a_normal;
  v_uv0 = a_uv0;
  v_uv1 = a_uv1;
  gl_Position = u_view_proj * w;
}
