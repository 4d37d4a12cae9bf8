// Shared by every kiln runtime shader (prepended after the #version line).
const float PI = 3.14159265358979;

// The debug modes, in ViewMode's order.
const int MODE_LIT = 0;
const int MODE_LIGHTMAP = 1;
const int MODE_ALBEDO = 2;
const int MODE_NORMALS = 3;
const int MODE_CHARTS = 4;
const int MODE_PROBES = 5;
const int MODE_INVALID = 6;

// Octahedral unit-vector encoding (Cigolle et al. 2014): two numbers in [-1, 1].
vec2 oct_encode(vec3 n) {
  n /= abs(n.x) + abs(n.y) + abs(n.z);
  vec2 p = n.xy;
  if (n.z < 0.0) p = (1.0 - abs(n.yx)) * vec2(n.x >= 0.0 ? 1.0 : -1.0, n.y >= 0.0 ? 1.0 : -1.0);
  return p;
}

vec3 oct_decode(vec2 p) {
  vec3 n = vec3(p, 1.0 - abs(p.x) - abs(p.y));
  float t = max(-n.z, 0.0);
  n.x += n.x >= 0.0 ? -t : t;
  n.y += n.y >= 0.0 ? -t : t;
  return normalize(n);
}

float luminance(vec3 c) { return dot(c, vec3(0.2126, 0.7152, 0.0722)); }

vec3 srgb_encode(vec3 c) {
  c = clamp(c, 0.0, 1.0);
  return mix(12.92 * c, 1.055 * pow(c, vec3(1.0 / 2.4)) - 0.055, step(vec3(0.0031308), c));
}

// Irradiance of SH9 radiance (docs/formats.md's order and constants; Ramamoorthi & Hanrahan 2001).
vec3 sh_irradiance(vec3 c[9], vec3 n) {
  const float a0 = PI, a1 = 2.0 * PI / 3.0, a2 = PI / 4.0;
  return a0 * 0.282095 * c[0] + a1 * 0.488603 * (n.y * c[1] + n.z * c[2] + n.x * c[3]) +
         a2 * (1.092548 * (n.x * n.y * c[4] + n.y * n.z * c[5] + n.x * n.z * c[7]) +
               0.315392 * (3.0 * n.z * n.z - 1.0) * c[6] + 0.546274 * (n.x * n.x - n.y * n.y) * c[8]);
}
