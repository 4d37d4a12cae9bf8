// Geometry pass: one draw per instance writes the G-buffer (whatever the number of lights).
in vec3 v_position;
in vec3 v_normal;
in vec2 v_uv0;
in vec2 v_uv1;

layout(location = 0) out vec4 o_albedo;      // SRGB8_A8: base colour, metallic
layout(location = 1) out vec2 o_normal;      // RG16F: octahedral world normal
layout(location = 2) out vec4 o_material;    // RGBA8: roughness, invalid texel, lightmapped, marker / 2
layout(location = 3) out vec4 o_irradiance;  // RGBA16F: baked irradiance E
layout(location = 4) out vec4 o_emission;    // RGBA16F: emitted radiance

layout(binding = 0) uniform sampler2D u_base_texture;
layout(binding = 1) uniform sampler2D u_emissive_texture;
layout(binding = 2) uniform sampler2D u_lightmap;
layout(binding = 3) uniform sampler2DArray u_direction;  // per channel the moment m = M / E (xyz)
layout(binding = 4) uniform sampler2D u_normal_texture;
layout(binding = 5) uniform sampler2D u_shadowmask;  // channel c: visibility of the mixed light of channel c
// The bake's mixed lights, four vec4 each (renderer.cpp's mixed_light_records).
layout(std430, binding = 2) readonly buffer MixedLights { vec4 mixed[]; };
uniform int u_mixed_count;  // 0 where the instance has no shadowmask
// The probe grid with visibility (kiln/probes/volume.h), for instances without a lightmap.
layout(std430, binding = 3) readonly buffer VolumeProbes { vec4 volume[]; };  // per probe: 9 SH, (position, valid)
layout(binding = 6) uniform sampler2DArray u_moments;  // per probe a layer: (mean, mean²) distance, octahedral
uniform ivec3 u_grid_counts;
uniform vec3 u_grid_origin;
uniform vec3 u_grid_spacing;

uniform vec4 u_base_color;
uniform bool u_has_base_texture;
uniform int u_base_texcoord;
uniform vec3 u_emissive;
uniform bool u_has_emissive_texture;
uniform int u_emissive_texcoord;
uniform float u_metallic;
uniform float u_roughness;
uniform bool u_mask;
uniform float u_cutoff;
uniform bool u_has_normals;
uniform bool u_has_normal_texture;
uniform int u_normal_texcoord;
uniform float u_normal_scale;
uniform bool u_directional;
uniform int u_irradiance_source;  // 0: lightmap through TEXCOORD_1, 1: u_sh, 2: none, 3: the probe grid
uniform vec3 u_sh[9];
uniform int u_mode;
uniform int u_instance;
uniform int u_marker;  // probes view: 1 where a probe was moved from, 2 a dropped probe (0 otherwise)

vec3 chart_tint(int i) {
  // A hue per instance (golden-ratio steps), for the chart checkerboard.
  float h = fract(float(i) * 0.618034);
  vec3 k = clamp(abs(fract(h + vec3(0.0, 2.0 / 3.0, 1.0 / 3.0)) * 6.0 - 3.0) - 1.0, 0.0, 1.0);
  return mix(vec3(1.0), k, 0.6);
}

// The glTF normal map's normal in world space, with the tangent frame from the derivatives of position and
// texture coordinates (no TANGENT attribute needed); glTF's +Y is up in the image, against v.
vec3 mapped_normal(vec3 n, vec2 uv) {
  vec3 t = texture(u_normal_texture, uv).xyz * 2.0 - 1.0;
  t.xy *= u_normal_scale;
  vec3 dp1 = dFdx(v_position), dp2 = dFdy(v_position);
  vec2 duv1 = dFdx(uv), duv2 = dFdy(uv);
  vec3 dp2perp = cross(dp2, n), dp1perp = cross(n, dp1);
  vec3 T = dp2perp * duv1.x + dp1perp * duv2.x;
  vec3 B = -(dp2perp * duv1.y + dp1perp * duv2.y);
  float scale = inversesqrt(max(max(dot(T, T), dot(B, B)), 1e-30));
  vec3 m = T * scale * t.x + B * scale * t.y + n * t.z;
  return dot(m, m) > 0.0 ? normalize(m) : n;
}

// E for the shading normal ns from E at the surface normal n and each channel's moment m
// (kiln/bake/directional.h): one direction plus a uniform sky whose moments add up to m.
float directional_irradiance(float e, vec3 m, vec3 n, vec3 ns) {
  const float a = 2.0 / 3.0;
  float p = dot(m, n), q = min(1.0, dot(m, m));
  float qa = 1.0 - a * a, qb = 2.0 - 2.0 * a * p, qc = 1.0 - q;
  float beta = clamp((qb - sqrt(max(0.0, qb * qb - 4.0 * qa * qc))) / (2.0 * qa), 0.0, 1.0);
  float alpha = 1.0 - beta;
  vec3 s = m - a * beta * n;
  s = alpha > 1e-4 && dot(s, s) > 1e-12 ? normalize(s) : n;
  if (alpha <= 1e-4) alpha = 0.0;
  float floor_cos = max(0.25, dot(n, s));
  float at_n = (1.0 - alpha) + alpha * max(0.0, dot(n, s)) / floor_cos;
  float at_ns = (1.0 - alpha) * 0.5 * (1.0 + dot(n, ns)) + alpha * max(0.0, dot(ns, s)) / floor_cos;
  return at_n > 0.0 ? e * at_ns / at_n : e;
}

// The direct light of the bake's mixed lights at the pixel: each as kiln bakes a punctual light (I/d²,
// glTF's range window and spot falloff, × cos) unshadowed, times the shadowmask's channel there.
vec3 mixed_irradiance(vec3 p, vec3 n, vec4 mask) {
  vec3 e = vec3(0.0);
  for (int k = 0; k < u_mixed_count; ++k) {
    vec4 a = mixed[4 * k], b = mixed[4 * k + 1], c = mixed[4 * k + 2], d = mixed[4 * k + 3];
    vec3 wi = -c.xyz;
    float scale = 1.0;
    if (a.w > 0.5) {  // point or spot
      vec3 to = b.xyz - p;
      float d2 = max(dot(to, to), 1e-12);
      wi = to * inversesqrt(d2);
      scale = 1.0 / d2;
      if (b.w > 0.0) {
        float r = sqrt(d2) / b.w;
        scale *= clamp(1.0 - r * r * r * r, 0.0, 1.0);
      }
      if (a.w > 1.5) {
        float s = clamp((dot(c.xyz, -wi) - d.x) * d.y, 0.0, 1.0);
        scale *= s * s;
      }
    }
    e += a.rgb * scale * max(0.0, dot(n, wi)) * mask[int(c.w)];
  }
  return e;
}

// A probe's moments towards d, bilinear with clamped texels (as kiln::probes::visibility_moments).
vec2 probe_moments(int probe, vec3 d) {
  int n = textureSize(u_moments, 0).x;
  vec2 uv = (oct_encode(d) * 0.5 + 0.5) * float(n) - 0.5;
  ivec2 i0 = ivec2(floor(uv));
  vec2 f = uv - vec2(i0);
  vec2 m[4];
  for (int k = 0; k < 4; ++k)
    m[k] = texelFetch(u_moments, ivec3(clamp(i0 + ivec2(k & 1, k >> 1), ivec2(0), ivec2(n - 1)), probe), 0).xy;
  return mix(mix(m[0], m[1], f.x), mix(m[2], m[3], f.x), f.y);
}

// Irradiance from the probe grid at x for the normal n, as kiln::probes::volume_irradiance: the cell's
// eight probes by trilinear weight × the side they are on × Chebyshev's bound from their moments.
vec3 volume_irradiance(vec3 x, vec3 n) {
  vec3 g = clamp((x - u_grid_origin) / u_grid_spacing, vec3(0.0), vec3(u_grid_counts - 1));
  ivec3 base = min(ivec3(floor(g)), max(u_grid_counts - 2, ivec3(0)));
  vec3 f = g - vec3(base);
  vec3 seen = x + n * 0.1 * min(u_grid_spacing.x, min(u_grid_spacing.y, u_grid_spacing.z));
  vec3 sum = vec3(0.0), fallback = vec3(0.0);
  float total = 0.0, fallback_total = 0.0;
  for (int k = 0; k < 8; ++k) {
    ivec3 o = ivec3(k & 1, (k >> 1) & 1, (k >> 2) & 1);
    ivec3 at = min(base + o, u_grid_counts - 1);
    int i = at.x + u_grid_counts.x * (at.y + u_grid_counts.y * at.z);
    vec4 probe = volume[10 * i + 9];
    vec3 t = mix(vec3(1.0) - f, f, vec3(o));
    float trilinear = max(1e-4, t.x * t.y * t.z);
    if (probe.w < 0.5) continue;
    vec3 c[9];
    for (int j = 0; j < 9; ++j) c[j] = volume[10 * i + j].xyz;
    vec3 e = sh_irradiance(c, n);
    fallback += trilinear * e;
    fallback_total += trilinear;
    vec3 to_probe = probe.xyz - x;
    float facing = length(to_probe) > 0.0 ? 0.5 * (1.0 + dot(n, normalize(to_probe))) : 1.0;
    float w = trilinear * (facing * facing + 0.2);
    vec3 from_probe = seen - probe.xyz;
    float r = length(from_probe);
    if (r > 0.0) {
      vec2 m = probe_moments(i, from_probe / r);
      if (r > m.x) {
        float variance = max(1e-6, m.y - m.x * m.x), d = r - m.x;
        float p = variance / (variance + d * d);
        w *= p * p * p;
      }
    }
    sum += w * e;
    total += w;
  }
  if (total > 1e-12) return sum / total;
  return fallback_total > 0.0 ? fallback / fallback_total : vec3(0.0);
}

void main() {
  vec4 base = u_base_color;
  if (u_has_base_texture) base *= texture(u_base_texture, u_base_texcoord == 1 ? v_uv1 : v_uv0);
  if (u_mask && base.a < u_cutoff) discard;
  vec3 face = normalize(cross(dFdx(v_position), dFdy(v_position)));  // faces the camera
  vec3 n = face;
  if (u_has_normals && dot(v_normal, v_normal) > 0.0) {
    n = normalize(v_normal);
    if (!gl_FrontFacing) n = -n;
  }

  vec3 surface_n = n;
  if (u_has_normal_texture) n = mapped_normal(n, u_normal_texcoord == 1 ? v_uv1 : v_uv0);

  vec3 E = vec3(0.0);
  float invalid = 0.0;
  ivec2 size = textureSize(u_lightmap, 0);
  if (u_irradiance_source == 0) {
    E = texture(u_lightmap, v_uv1).rgb;
    if (u_directional)
      for (int c = 0; c < 3; ++c) E[c] = directional_irradiance(E[c], texture(u_direction, vec3(v_uv1, c)).xyz, surface_n, n);
    if (u_mixed_count > 0) E += mixed_irradiance(v_position, n, texture(u_shadowmask, v_uv1));
    ivec2 t = clamp(ivec2(floor(v_uv1 * vec2(size))), ivec2(0), size - 1);
    invalid = abs(texelFetch(u_lightmap, t, 0).a - 2.0) < 0.5 ? 1.0 : 0.0;
  } else if (u_irradiance_source == 1) {
    E = max(sh_irradiance(u_sh, n), vec3(0.0));
  } else if (u_irradiance_source == 3) {
    E = max(volume_irradiance(v_position, n), vec3(0.0));
  }

  vec3 emission = u_emissive;
  if (u_has_emissive_texture) emission *= texture(u_emissive_texture, u_emissive_texcoord == 1 ? v_uv1 : v_uv0).rgb;

  if (u_mode == MODE_CHARTS) {
    // A checkerboard of lightmap texels: its squares show TEXCOORD_1's texel density.
    if (u_irradiance_source == 0) {
      ivec2 t = ivec2(floor(v_uv1 * vec2(size)));
      base.rgb = chart_tint(u_instance) * (((t.x + t.y) & 1) == 0 ? 0.9 : 0.45);
    } else {
      base.rgb = vec3(0.25);
    }
  }

  o_albedo = vec4(base.rgb, u_metallic);
  o_normal = oct_encode(n);
  o_material = vec4(u_roughness, invalid, u_irradiance_source == 0 ? 1.0 : 0.0, 0.5 * float(u_marker));
  o_irradiance = vec4(E, 1.0);
  o_emission = vec4(emission, 1.0);
}
