// Geometry pass: one draw per instance writes the G-buffer (whatever the number of lights).
in vec3 v_position;
in vec3 v_normal;
in vec2 v_uv0;
in vec2 v_uv1;

layout(location = 0) out vec4 o_albedo;      // SRGB8_A8: base colour, metallic
layout(location = 1) out vec2 o_normal;      // RG16F: octahedral world normal
layout(location = 2) out vec4 o_material;    // RGBA8: roughness, invalid texel, lightmapped, 0
layout(location = 3) out vec4 o_irradiance;  // RGBA16F: baked irradiance E
layout(location = 4) out vec4 o_emission;    // RGBA16F: emitted radiance

layout(binding = 0) uniform sampler2D u_base_texture;
layout(binding = 1) uniform sampler2D u_emissive_texture;
layout(binding = 2) uniform sampler2D u_lightmap;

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
uniform int u_irradiance_source;  // 0: lightmap through TEXCOORD_1, 1: u_sh, 2: none
uniform vec3 u_sh[9];
uniform int u_mode;
uniform int u_instance;

vec3 chart_tint(int i) {
  // A hue per instance (golden-ratio steps), for the chart checkerboard.
  float h = fract(float(i) * 0.618034);
  vec3 k = clamp(abs(fract(h + vec3(0.0, 2.0 / 3.0, 1.0 / 3.0)) * 6.0 - 3.0) - 1.0, 0.0, 1.0);
  return mix(vec3(1.0), k, 0.6);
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

  vec3 E = vec3(0.0);
  float invalid = 0.0;
  ivec2 size = textureSize(u_lightmap, 0);
  if (u_irradiance_source == 0) {
    E = texture(u_lightmap, v_uv1).rgb;
    ivec2 t = clamp(ivec2(floor(v_uv1 * vec2(size))), ivec2(0), size - 1);
    invalid = abs(texelFetch(u_lightmap, t, 0).a - 2.0) < 0.5 ? 1.0 : 0.0;
  } else if (u_irradiance_source == 1) {
    E = max(sh_irradiance(u_sh, n), vec3(0.0));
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
  o_material = vec4(u_roughness, invalid, u_irradiance_source == 0 ? 1.0 : 0.0, 0.0);
  o_irradiance = vec4(E, 1.0);
  o_emission = vec4(emission, 1.0);
}
