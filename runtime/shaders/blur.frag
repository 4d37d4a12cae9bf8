// Bloom, step 2: a separable Gaussian (9 taps, σ ≈ 2 texels) along u_direction.
in vec2 v_uv;
layout(location = 0) out vec4 o_color;
layout(binding = 0) uniform sampler2D u_source;
uniform vec2 u_direction;  // one texel along the axis
void main() {
  const float w[5] = float[](0.2270270, 0.1945946, 0.1216216, 0.0540541, 0.0162162);
  vec3 c = texture(u_source, v_uv).rgb * w[0];
  for (int i = 1; i < 5; ++i) {
    c += texture(u_source, v_uv + u_direction * float(i)).rgb * w[i];
    c += texture(u_source, v_uv - u_direction * float(i)).rgb * w[i];
  }
  o_color = vec4(c, 1.0);
}
