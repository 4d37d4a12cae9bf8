// Mixed lights and their shadowmask (shadowmask.h).
#include "shadowmask.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "light_stage.h"
#include "lights.h"
#include "texel_loop.h"

namespace kiln::bake::detail {

namespace {

constexpr int kChannels = 4;
constexpr int kConeSamples = 64;  // per texel, for a light with a cone of directions

std::vector<const scene::Light*> punctual_lights(const scene::Scene& scene, const BakeOptions& options) {
  std::vector<const scene::Light*> out;
  for (const auto& l : scene.lights) out.push_back(&l);
  for (const auto& l : options.punctual_lights) out.push_back(&l);
  return out;
}

// overlap[a][b]: mixed lights a and b (indices into `mixed`) both reach some texel point.
std::vector<std::vector<char>> overlaps(const std::vector<const scene::Light*>& mixed, float sun_sin_max,
                                        const std::vector<PageTexels>& texels) {
  const std::size_t n = mixed.size();
  std::vector<std::vector<char>> overlap(n, std::vector<char>(n, 0));
  std::vector<std::size_t> reached;
  for (const PageTexels& page : texels)
    for (const SurfacePoint& sp : page.points) {
      reached.clear();
      for (std::size_t a = 0; a < n; ++a)
        if (light_reaches(*mixed[a], sun_sin_max, sp.position, sp.geometric_normal)) reached.push_back(a);
      for (std::size_t a : reached)
        for (std::size_t b : reached) overlap[a][b] = 1;
    }
  return overlap;
}

}  // namespace

Result<std::vector<int>> mixed_channels(const scene::Scene& scene, const BakeOptions& options,
                                        const std::vector<PageTexels>& texels, std::vector<std::string>& warnings) {
  const std::vector<const scene::Light*> lights = punctual_lights(scene, options);
  for (const std::string& name : options.mixed_lights)
    if (std::none_of(lights.begin(), lights.end(), [&](const scene::Light* l) { return l->name == name; }))
      return Error{ErrorCode::usage, "mixed light '" + name + "' names no light of the scene (its KHR_lights_punctual lights, or the --sun light)"};
  std::vector<std::size_t> index;  // of each mixed light in `lights`
  std::vector<const scene::Light*> mixed;
  for (std::size_t k = 0; k < lights.size(); ++k) {
    const auto& names = options.mixed_lights;
    if (lights[k]->mixed || std::find(names.begin(), names.end(), lights[k]->name) != names.end()) {
      index.push_back(k);
      mixed.push_back(lights[k]);
    }
  }
  if (mixed.empty()) return std::vector<int>{};
  if (options.indirect != Indirect::cache)
    return Error{ErrorCode::usage, "mixed lights need indirect cache (the path tracer bakes every light into E)"};
  const float sun_sin_max = std::sin(0.5f * options.sun_angle_degrees * std::numbers::pi_v<float> / 180.0f);
  const auto overlap = overlaps(mixed, sun_sin_max, texels);
  std::vector<int> channel(lights.size(), -1), of_mixed(mixed.size(), -1);
  for (std::size_t a = 0; a < mixed.size(); ++a) {
    bool taken[kChannels] = {};
    for (std::size_t b = 0; b < a; ++b)
      if (overlap[a][b] && of_mixed[b] >= 0) taken[of_mixed[b]] = true;
    const auto free = std::find(std::begin(taken), std::end(taken), false);
    if (free == std::end(taken)) {
      warnings.push_back("mixed light '" + mixed[a]->name +
                         "' shares texels with four other mixed lights: baked into the lightmap instead");
      continue;
    }
    of_mixed[a] = int(free - std::begin(taken));
    channel[index[a]] = of_mixed[a];
  }
  return channel;
}

std::vector<MixedLight> mixed_lights(const LightSet& lights) {
  std::vector<MixedLight> out;
  for (std::size_t k = 0; k < lights.punctual_count(); ++k)
    if (lights.mixed_channel(k) >= 0) out.push_back({lights.punctual(k), lights.mixed_channel(k)});
  return out;
}

bool bake_shadowmask(LightStage& stage, const LightSet& lights, std::vector<std::vector<glm::vec3>>& mixed_direct) {
  mixed_direct.assign(stage.texels.size(), {});
  for (std::size_t p = 0; p < stage.texels.size(); ++p) {
    mixed_direct[p].assign(stage.texels[p].texel.size(), glm::vec3(0.0f));
    stage.pages[p].shadowmask.assign(stage.pages[p].irradiance.size(), glm::vec4(0.0f));
  }
  const bool cone = !lights.punctual_is_deterministic();
  return for_each_texel(
      stage.texels, stage.options.progress, "bake: shadowmask", stage.closest_rays, stage.shadow_rays,
      [&](std::uint32_t p, std::uint32_t k, RayCount& rays, const std::function<bool()>&) {
        const PageTexels& pt = stage.texels[p];
        Page& page = stage.pages[p];
        if (page.state[pt.texel[k]] != TexelState::valid) return;
        const std::uint32_t b = pt.first[k], e = pt.first[k + 1];
        int points = 0;
        for (std::uint32_t j = b; j < e; ++j) points += stage.point_valid[p][j] == 1;
        const int per_point = cone ? std::max(1, (kConeSamples + points - 1) / std::max(1, points)) : 1;
        thread_local std::vector<ShadowRay> batch;
        for (std::size_t l = 0; l < lights.punctual_count(); ++l) {
          const int c = lights.mixed_channel(l);
          if (c < 0) continue;
          batch.clear();
          for (std::uint32_t j = b; j < e; ++j) {
            if (stage.point_valid[p][j] != 1) continue;
            const auto stream = sampling::hash_combine(point_stream(p, pt.texel[k], j - b), std::uint32_t(l));
            const sampling::Sampler2D sampler(stage.options.seed, stream, 0);
            for (int s = 0; s < per_point; ++s) {
              const auto u = sampler(std::uint32_t(s));
              lights.sample_one(l, pt.points[j], u.x, u.y, batch);
            }
          }
          glm::vec3 unshadowed(0.0f), visible(0.0f);
          for (const ShadowRay& r : batch) unshadowed += r.value;
          trace_shadow_rays(stage.tracer, batch, &visible, rays);
          if (!(luminance(unshadowed) > 0.0f)) continue;  // the light does not reach the texel
          page.shadowmask[pt.texel[k]][c] = std::clamp(luminance(visible) / luminance(unshadowed), 0.0f, 1.0f);
          mixed_direct[p][k] += visible / float(per_point * std::max(1, points));
        }
      });
}

}  // namespace kiln::bake::detail
