// Final pass: exposure, bloom added back, Reinhard with a white point (or none), sRGB encoding. The
// albedo, normals and charts views are not light and skip exposure and tone mapping.
in vec2 v_uv;
layout(location = 0) out vec4 o_color;
layout(binding = 0) uniform sampler2D u_hdr;
layout(binding = 2) uniform sampler2D u_bloom;
uniform int u_mode;
uniform bool u_tonemap;
uniform float u_white;
uniform bool u_bloom_on;
uniform float u_bloom_strength;
void main() {
  vec4 h = texelFetch(u_hdr, ivec2(gl_FragCoord.xy), 0);
  vec3 c = h.rgb;
  bool light = !(u_mode == MODE_ALBEDO || u_mode == MODE_NORMALS || u_mode == MODE_CHARTS);
  if (light) {
    c = max(c, vec3(0.0)) * exposure_scale();
    if (u_bloom_on) c += texture(u_bloom, v_uv).rgb * u_bloom_strength;
    if (u_tonemap) {
      float L = luminance(c);
      if (L > 0.0) c *= (1.0 + L / (u_white * u_white)) / (1.0 + L);
    }
    if (u_mode == MODE_INVALID && h.a > 0.5 && h.a < 1.5) c = vec3(1.0, 0.0, 0.0);
    if (u_mode == MODE_PROBES && h.a > 1.5) c = h.a > 2.5 ? vec3(1.0, 0.0, 0.0) : vec3(1.0, 0.85, 0.0);
  }
  o_color = vec4(srgb_encode(c), 1.0);
}
