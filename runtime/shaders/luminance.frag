// Log-luminance of the HDR frame into a small RG target (r = log L × coverage, g = coverage), whose mip
// chain the renderer then generates: the top 1×1 level is the log-average over the scene's pixels.
in vec2 v_uv;
layout(location = 0) out vec2 o_log;
layout(binding = 0) uniform sampler2D u_hdr;
layout(binding = 1) uniform sampler2D u_depth;
void main() {
  float covered = texture(u_depth, v_uv).r < 1.0 ? 1.0 : 0.0;
  float L = luminance(max(texture(u_hdr, v_uv).rgb, vec3(0.0)));
  o_log = vec2(log(L + 1e-4) * covered, covered);
}
