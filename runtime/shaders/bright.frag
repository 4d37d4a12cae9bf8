// Bloom, step 1: the light above the threshold (in exposed units), at low resolution.
in vec2 v_uv;
layout(location = 0) out vec4 o_color;
layout(binding = 0) uniform sampler2D u_hdr;
uniform float u_threshold;
void main() {
  vec3 c = max(texture(u_hdr, v_uv).rgb, vec3(0.0)) * exposure_scale();
  float L = luminance(c);
  o_color = vec4(L > u_threshold ? c * ((L - u_threshold) / L) : vec3(0.0), 1.0);
}
