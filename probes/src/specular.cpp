// Pre-convolved specular cube maps with GGX and filtered importance sampling (specular.h).
#include "kiln/probes/specular.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <tbb/parallel_for.h>

#include "kiln/core/sampling.h"

namespace kiln::probes {

namespace {

constexpr double kPi = std::numbers::pi;

// GGX normal distribution D(h) with α = roughness².
double ggx_d(double n_dot_h, double alpha) {
  const double a2 = alpha * alpha;
  const double d = n_dot_h * n_dot_h * (a2 - 1.0) + 1.0;
  return a2 / (kPi * d * d);
}

void basis(const glm::dvec3& n, glm::dvec3& t, glm::dvec3& b) {
  const double sign = std::copysign(1.0, n.z);
  const double a = -1.0 / (sign + n.z);
  const double c = n.x * n.y * a;
  t = {1.0 + sign * n.x * n.x * a, sign * c, -sign * n.x};
  b = {c, sign + n.y * n.y * a, -n.y};
}

glm::vec3 bilinear_face(const CubeMap& cube, int face, glm::vec2 st) {
  const float x = st.x * cube.size - 0.5f, y = st.y * cube.size - 0.5f;
  const int x0 = int(std::floor(x)), y0 = int(std::floor(y));
  const float fx = x - x0, fy = y - y0;
  auto at = [&](int xi, int yi) {
    return cube.at(face, std::clamp(xi, 0, cube.size - 1), std::clamp(yi, 0, cube.size - 1));
  };
  return (1 - fy) * ((1 - fx) * at(x0, y0) + fx * at(x0 + 1, y0)) +
         fy * ((1 - fx) * at(x0, y0 + 1) + fx * at(x0 + 1, y0 + 1));
}

// A texel brighter than the threshold: what it holds above it, times its solid angle.
struct BrightTexel {
  glm::dvec3 direction;
  glm::dvec3 excess;  // (L − L clamped to the threshold) × Ω
};

// Splits the cube into what the lobe's samples handle well (every texel clamped to a threshold, in
// luminance) and the few bright texels above it (a small sun), which each level sums exactly. The
// threshold is kBrightFactor × the map's mean luminance, raised so that at most kMaxBright texels pass it.
constexpr double kBrightFactor = 16.0;
constexpr std::size_t kMaxBright = 256;

double luminance(const glm::vec3& c) { return 0.2126 * c.r + 0.7152 * c.g + 0.0722 * c.b; }

std::vector<BrightTexel> split_bright(CubeMap& cube) {
  double mean = 0.0, omega = 0.0;
  std::vector<double> lum;
  for (int f = 0; f < 6; ++f)
    for (int y = 0; y < cube.size; ++y)
      for (int x = 0; x < cube.size; ++x) {
        const double w = texel_solid_angle(cube, x, y);
        lum.push_back(luminance(cube.at(f, x, y)));
        mean += lum.back() * w;
        omega += w;
      }
  double threshold = kBrightFactor * mean / omega;
  if (lum.size() > kMaxBright) {
    std::nth_element(lum.begin(), lum.end() - kMaxBright - 1, lum.end());
    threshold = std::max(threshold, *(lum.end() - kMaxBright - 1));
  }
  std::vector<BrightTexel> bright;
  for (int f = 0; f < 6; ++f)
    for (int y = 0; y < cube.size; ++y)
      for (int x = 0; x < cube.size; ++x) {
        glm::vec3& texel = cube.at(f, x, y);
        const double l = luminance(texel);
        if (!(l > threshold)) continue;
        const glm::dvec3 kept = glm::dvec3(texel) * (threshold / l);
        bright.push_back({glm::dvec3(texel_direction(cube, f, x, y)),
                          (glm::dvec3(texel) - kept) * texel_solid_angle(cube, x, y)});
        texel = glm::vec3(kept);
      }
  return bright;
}

}  // namespace

int default_specular_levels(int base_size) {
  int levels = 1;
  while ((base_size >> levels) >= 8 && levels < 8) ++levels;
  return std::max(2, levels);
}

std::vector<CubeMap> cube_mips(const CubeMap& cube) {
  std::vector<CubeMap> mips{cube};
  while (mips.back().size > 1) {
    const CubeMap& src = mips.back();
    const int n = std::max(1, src.size / 2);
    CubeMap dst = make_cube(n);
    for (int f = 0; f < 6; ++f)
      for (int y = 0; y < n; ++y)
        for (int x = 0; x < n; ++x) {
          const int sx = std::min(2 * x, src.size - 1), sy = std::min(2 * y, src.size - 1);
          const int sx1 = std::min(sx + 1, src.size - 1), sy1 = std::min(sy + 1, src.size - 1);
          dst.at(f, x, y) = 0.25f * (src.at(f, sx, sy) + src.at(f, sx1, sy) + src.at(f, sx, sy1) + src.at(f, sx1, sy1));
        }
    mips.push_back(std::move(dst));
  }
  return mips;
}

glm::vec3 sample_mips(const std::vector<CubeMap>& mips, const glm::vec3& d, float lod) {
  glm::vec2 st;
  const int face = cube_face(d, st);
  lod = std::clamp(lod, 0.0f, float(mips.size() - 1));
  const int l0 = int(std::floor(lod));
  const int l1 = std::min(l0 + 1, int(mips.size()) - 1);
  const float f = lod - float(l0);
  const glm::vec3 a = bilinear_face(mips[l0], face, st);
  return f > 0.0f ? glm::mix(a, bilinear_face(mips[l1], face, st), f) : a;
}

std::vector<CubeMap> prefilter_specular(const CubeMap& radiance, const SpecularOptions& options) {
  const int levels = options.levels >= 2 ? options.levels : default_specular_levels(radiance.size);
  const int samples = std::max(1, options.samples);
  CubeMap soft = radiance;
  const std::vector<BrightTexel> bright = split_bright(soft);
  const std::vector<CubeMap> mips = cube_mips(soft);
  // Solid angle of one base texel (mean over the cube).
  const double texel_omega = 4.0 * kPi / (6.0 * double(radiance.size) * double(radiance.size));

  std::vector<CubeMap> out;
  out.push_back(radiance);  // level 0: the mirror image
  for (int k = 1; k < levels; ++k) {
    const double roughness = double(k) / double(levels - 1);
    const double alpha = std::max(roughness * roughness, 1e-4);
    const int size = std::max(1, radiance.size >> k);
    CubeMap level = make_cube(size);
    // The Hammersley set of half vectors, in the tangent frame, with each one's lod: the same for every texel.
    struct Tap {
      glm::dvec3 h;  // tangent space, z along n
      float lod;
    };
    std::vector<Tap> taps;
    taps.reserve(samples);
    for (int i = 0; i < samples; ++i) {
      const double u1 = (i + 0.5) / samples, u2 = sampling::radical_inverse(std::uint32_t(i));
      // GGX: cos²θ_h = (1 − u) / (1 + (α² − 1) u).
      const double cos_h = std::sqrt((1.0 - u1) / (1.0 + (alpha * alpha - 1.0) * u1));
      const double sin_h = std::sqrt(std::max(0.0, 1.0 - cos_h * cos_h)), phi = 2.0 * kPi * u2;
      const glm::dvec3 h(sin_h * std::cos(phi), sin_h * std::sin(phi), cos_h);
      // At n = v: pdf(l) = D(h) (n·h) / (4 v·h) = D(h) / 4.
      const double pdf = ggx_d(cos_h, alpha) / 4.0;
      const double omega_s = 1.0 / (double(samples) * pdf);
      const float lod = options.filtered ? float(std::max(0.0, 0.5 * std::log2(omega_s / texel_omega) + 1.0)) : 0.0f;
      taps.push_back({h, lod});
    }
    // ∫ D(h) (n·l)⁺ dl = 4 E[(n·l)⁺] under the taps' pdf D/4: the normalization of the bright texels'
    // exact sum, the same the taps' own weights give the rest.
    double lobe = 0.0;
    for (const Tap& tap : taps) lobe += std::max(0.0, 2.0 * tap.h.z * tap.h.z - 1.0);
    lobe *= 4.0 / double(samples);
    tbb::parallel_for(0, 6 * size, [&](int row) {
      const int f = row / size, y = row % size;
      for (int x = 0; x < size; ++x) {
        const glm::dvec3 n = glm::dvec3(texel_direction(level, f, x, y));
        glm::dvec3 t, b;
        basis(n, t, b);
        glm::dvec3 sum(0.0);
        double weight = 0.0;
        for (const Tap& tap : taps) {
          const glm::dvec3 h = tap.h.x * t + tap.h.y * b + tap.h.z * n;
          const glm::dvec3 l = 2.0 * glm::dot(n, h) * h - n;  // reflect v = n about h
          const double n_dot_l = glm::dot(n, l);
          if (n_dot_l <= 0.0) continue;
          sum += glm::dvec3(sample_mips(mips, glm::vec3(l), tap.lod)) * n_dot_l;
          weight += n_dot_l;
        }
        glm::dvec3 exact(0.0);
        for (const BrightTexel& bt : bright) {
          const double n_dot_l = glm::dot(n, bt.direction);
          if (n_dot_l <= 0.0) continue;
          exact += bt.excess * (ggx_d(glm::dot(n, glm::normalize(n + bt.direction)), alpha) * n_dot_l);
        }
        const glm::dvec3 value = (weight > 0 ? sum / weight : glm::dvec3(0.0)) + (lobe > 0 ? exact / lobe : exact);
        level.at(f, x, y) = glm::vec3(value);
      }
    });
    out.push_back(std::move(level));
  }
  return out;
}

glm::dvec3 specular_brute_force(const CubeMap& radiance, const glm::dvec3& n, double roughness) {
  const double alpha = std::max(roughness * roughness, 1e-4);
  glm::dvec3 sum(0.0);
  double weight = 0.0;
  for (int f = 0; f < 6; ++f)
    for (int y = 0; y < radiance.size; ++y)
      for (int x = 0; x < radiance.size; ++x) {
        const glm::dvec3 l = glm::dvec3(texel_direction(radiance, f, x, y));
        const double n_dot_l = glm::dot(n, l);
        if (n_dot_l <= 0.0) continue;
        const glm::dvec3 h = glm::normalize(n + l);
        const double w = ggx_d(glm::dot(n, h), alpha) * n_dot_l * texel_solid_angle(radiance, x, y);
        sum += glm::dvec3(radiance.at(f, x, y)) * w;
        weight += w;
      }
  return weight > 0 ? sum / weight : glm::dvec3(0.0);
}

}  // namespace kiln::probes
