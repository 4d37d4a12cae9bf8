// Lighting pass, tiled deferred (Andersson 2011): each 16×16 workgroup finds the world-space bounds of
// its pixels, culls the dynamic point lights against them into shared memory, then shades its pixels:
// diffuse albedo/π × E (baked), split-sum specular from the nearest probes' pre-convolved cubes × DFG,
// emission, and the tile's lights. Writes linear HDR; alpha = 1 marks an invalid lightmap texel, 2 and 3
// the probes view's markers of moved and dropped probes.
layout(local_size_x = 16, local_size_y = 16) in;

layout(binding = 0) uniform sampler2D g_albedo;
layout(binding = 1) uniform sampler2D g_normal;
layout(binding = 2) uniform sampler2D g_material;
layout(binding = 3) uniform sampler2D g_irradiance;
layout(binding = 4) uniform sampler2D g_emission;
layout(binding = 5) uniform sampler2D g_depth;
layout(binding = 6) uniform samplerCubeArray u_specular;
layout(binding = 7) uniform sampler2D u_dfg;
layout(rgba16f, binding = 0) uniform writeonly image2D o_hdr;

struct Light {
  vec4 position_range;
  vec4 intensity;
};
layout(std430, binding = 0) readonly buffer Lights { Light lights[]; };
layout(std430, binding = 1) readonly buffer Probes { vec4 probes[]; };  // xyz, w = cube array layer

uniform int u_light_count;
uniform bool u_cull;  // false: every light shades every pixel (the comparison of bench/runtime)
uniform int u_probe_count;
uniform bool u_has_specular;
uniform bool u_has_dfg;
uniform bool u_specular_on;
uniform float u_specular_lods;
uniform mat4 u_inv_view_proj;
uniform vec3 u_camera;
uniform ivec2 u_size;
uniform int u_mode;
uniform vec3 u_background;

const uint MAX_TILE_LIGHTS = 1024u;
shared uint s_min[3];
shared uint s_max[3];
shared uint s_count;
shared uint s_lights[MAX_TILE_LIGHTS];

// Floats as unsigned integers that sort in the same order, for atomicMin/atomicMax.
uint ordered(float f) {
  uint u = floatBitsToUint(f);
  return (u & 0x80000000u) != 0u ? ~u : (u | 0x80000000u);
}
float unordered(uint u) { return uintBitsToFloat((u & 0x80000000u) != 0u ? (u & 0x7fffffffu) : ~u); }

// Lazarov's analytic fit of the split-sum DFG, used when the bake has no dfg.exr.
vec2 env_brdf_approx(float NdotV, float roughness) {
  const vec4 c0 = vec4(-1.0, -0.0275, -0.572, 0.022);
  const vec4 c1 = vec4(1.0, 0.0425, 1.04, -0.04);
  vec4 r = roughness * c0 + c1;
  float a004 = min(r.x * r.x, exp2(-9.28 * NdotV)) * r.x + r.y;
  return vec2(-1.04, 1.04) * a004 + r.zw;
}

// GGX with the height-correlated Smith visibility, times Schlick's Fresnel.
vec3 ggx(vec3 N, vec3 V, vec3 L, float roughness, vec3 F0) {
  vec3 H = normalize(V + L);
  float NdotL = max(dot(N, L), 0.0), NdotV = max(dot(N, V), 1e-4), NdotH = max(dot(N, H), 0.0);
  float a = max(roughness * roughness, 2e-3), a2 = a * a;
  float d = NdotH * NdotH * (a2 - 1.0) + 1.0;
  float D = a2 / (PI * d * d);
  float gv = NdotL * sqrt(NdotV * NdotV * (1.0 - a2) + a2);
  float gl = NdotV * sqrt(NdotL * NdotL * (1.0 - a2) + a2);
  float Vis = 0.5 / max(gv + gl, 1e-6);
  vec3 F = F0 + (1.0 - F0) * pow(1.0 - max(dot(V, H), 0.0), 5.0);
  return D * Vis * F;
}

void main() {
  ivec2 px = ivec2(gl_GlobalInvocationID.xy);
  uint lid = gl_LocalInvocationIndex;
  bool inside = px.x < u_size.x && px.y < u_size.y;
  if (lid == 0u) {
    for (int i = 0; i < 3; ++i) {
      s_min[i] = 0xffffffffu;
      s_max[i] = 0u;
    }
    s_count = 0u;
  }
  barrier();

  float depth = inside ? texelFetch(g_depth, px, 0).r : 1.0;
  bool geometry = inside && depth < 1.0;
  vec3 P = vec3(0.0);
  if (geometry) {
    vec2 ndc = (vec2(px) + 0.5) / vec2(u_size) * 2.0 - 1.0;
    vec4 w = u_inv_view_proj * vec4(ndc, depth * 2.0 - 1.0, 1.0);
    P = w.xyz / w.w;
    for (int i = 0; i < 3; ++i) {
      atomicMin(s_min[i], ordered(P[i]));
      atomicMax(s_max[i], ordered(P[i]));
    }
  }
  barrier();

  // Cull: a light reaches the tile when its sphere of influence meets the tile's world-space box.
  if (u_cull && s_min[0] <= s_max[0]) {
    vec3 lo = vec3(unordered(s_min[0]), unordered(s_min[1]), unordered(s_min[2]));
    vec3 hi = vec3(unordered(s_max[0]), unordered(s_max[1]), unordered(s_max[2]));
    for (uint i = lid; i < uint(u_light_count); i += 256u) {
      vec3 c = lights[i].position_range.xyz;
      float r = lights[i].position_range.w;
      vec3 q = clamp(c, lo, hi);
      if (dot(q - c, q - c) <= r * r) {
        uint slot = atomicAdd(s_count, 1u);
        if (slot < MAX_TILE_LIGHTS) s_lights[slot] = i;
      }
    }
  }
  barrier();
  if (!inside) return;

  if (!geometry) {
    bool lit = u_mode == MODE_LIT || u_mode == MODE_PROBES;
    imageStore(o_hdr, px, vec4(lit ? u_background : vec3(0.0), 0.0));
    return;
  }

  vec4 albedo_metal = texelFetch(g_albedo, px, 0);
  vec3 base = albedo_metal.rgb;
  float metallic = albedo_metal.a;
  vec3 N = oct_decode(texelFetch(g_normal, px, 0).xy);
  vec4 material = texelFetch(g_material, px, 0);
  float roughness = material.r;
  float invalid = material.g;
  vec3 E = texelFetch(g_irradiance, px, 0).rgb;
  vec3 emission = texelFetch(g_emission, px, 0).rgb;
  vec3 V = normalize(u_camera - P);

  vec3 color;
  if (u_mode == MODE_ALBEDO || u_mode == MODE_CHARTS) {
    color = base;
  } else if (u_mode == MODE_NORMALS) {
    color = N * 0.5 + 0.5;
  } else if (u_mode == MODE_LIGHTMAP || u_mode == MODE_INVALID) {
    color = E / PI;  // a white Lambertian surface under the baked light
  } else {
    vec3 diffuse_albedo = base * (1.0 - metallic);
    color = diffuse_albedo / PI * E + emission;
    vec3 F0 = mix(vec3(0.04), base, metallic);
    if (u_specular_on && u_has_specular && u_probe_count > 0) {
      // The three nearest probes, weighted by 1/d − 1/d₄ (d₄: the fourth nearest), so a weight reaches 0
      // exactly where its probe stops being among the three and the blend has no seams.
      float d[4] = float[](1e30, 1e30, 1e30, 1e30);
      int layer[4] = int[](-1, -1, -1, -1);
      for (int i = 0; i < u_probe_count; ++i) {
        float di = length(probes[i].xyz - P);
        int li = int(probes[i].w);
        for (int k = 0; k < 4; ++k) {
          if (di < d[k]) {
            float td = d[k];
            int tl = layer[k];
            d[k] = di;
            layer[k] = li;
            di = td;
            li = tl;
          }
        }
      }
      float far_weight = layer[3] >= 0 ? 1.0 / max(d[3], 1e-6) : 0.0;
      float NdotV = max(dot(N, V), 1e-4);
      vec2 dfg = u_has_dfg ? texture(u_dfg, vec2(NdotV, roughness)).rg : env_brdf_approx(NdotV, roughness);
      vec3 R = reflect(-V, N);
      vec3 prefiltered = vec3(0.0);
      float total = 0.0;
      for (int k = 0; k < 3; ++k) {
        if (layer[k] < 0) break;
        float w = max(1.0 / max(d[k], 1e-6) - far_weight, 0.0);
        if (w <= 0.0) continue;
        prefiltered += w * textureLod(u_specular, vec4(R, float(layer[k])), roughness * u_specular_lods).rgb;
        total += w;
      }
      if (total <= 0.0) {  // the four nearest are equally far: take the nearest
        prefiltered = textureLod(u_specular, vec4(R, float(layer[0])), roughness * u_specular_lods).rgb;
        total = 1.0;
      }
      color += prefiltered / total * (F0 * dfg.x + dfg.y);
    }
    uint count = u_cull ? min(s_count, MAX_TILE_LIGHTS) : uint(u_light_count);
    for (uint k = 0u; k < count; ++k) {
      Light light = lights[u_cull ? s_lights[k] : k];
      vec3 L = light.position_range.xyz - P;
      float d2 = max(dot(L, L), 1e-8);
      float d = sqrt(d2);
      L /= d;
      float NdotL = dot(N, L);
      if (NdotL <= 0.0) continue;
      float x = d / light.position_range.w;
      float window = clamp(1.0 - x * x * x * x, 0.0, 1.0);
      vec3 Ei = light.intensity.rgb * (window * window / d2) * NdotL;
      vec3 brdf = diffuse_albedo / PI + (u_specular_on ? ggx(N, V, L, roughness, F0) : vec3(0.0));
      color += Ei * brdf;
    }
  }
  // Alpha: 1 for an invalid lightmap texel, 2 + marker - 1 for the probes view's markers (2 moved, 3 dropped).
  float marker = floor(material.a * 2.0 + 0.5);
  imageStore(o_hdr, px, vec4(color, marker > 0.0 ? 1.0 + marker : invalid));
}
