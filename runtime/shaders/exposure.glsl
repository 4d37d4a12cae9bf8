// The exposure scale: fixed, or key / log-average luminance read from the top mip of the reduction.
layout(binding = 1) uniform sampler2D u_log_luminance;
uniform float u_log_level;
uniform bool u_fixed_exposure;
uniform float u_exposure;
uniform float u_key;

float exposure_scale() {
  if (u_fixed_exposure) return u_exposure;
  vec2 r = textureLod(u_log_luminance, vec2(0.5), u_log_level).rg;
  if (r.g <= 0.0) return 1.0;
  return u_key / exp(r.r / r.g);
}
