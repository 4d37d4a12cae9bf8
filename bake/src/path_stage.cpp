// Stages 3 and 4 by path tracing (light_stage.h): validity rays for every point, then `samples` paths per
// texel, each traced to its end.
#include <algorithm>
#include <functional>

#include "integrator.h"
#include "light_stage.h"
#include "post.h"
#include "texel_loop.h"

namespace kiln::bake::detail {

LightStage::LightStage(const Tracer& tr, const std::vector<PageTexels>& t, std::vector<Page>& p, const BakeOptions& o,
                       BakeStats& s)
    : tracer(tr), texels(t), pages(p), options(o), stats(s), point_valid(t.size()) {
  for (std::size_t i = 0; i < t.size(); ++i) point_valid[i].assign(t[i].points.size(), 1);
}

bool LightStage::settle_texel(std::uint32_t p, std::uint32_t k) {
  const PageTexels& pt = texels[p];
  Page& page = pages[p];
  glm::vec3 position(0.0f), normal(0.0f);
  int n = 0;
  for (std::uint32_t j = pt.first[k]; j < pt.first[k + 1]; ++j) {
    if (point_valid[p][j] != 1) continue;
    position += pt.points[j].position;
    normal += pt.points[j].shading_normal;
    ++n;
  }
  const std::uint32_t i = pt.texel[k];
  if (n == 0) {
    // Where an invalid texel lies, for filling it from its neighbours in 3-D.
    for (std::uint32_t j = pt.first[k]; j < pt.first[k + 1]; ++j) position += pt.points[j].position;
    page.position[i] = position / float(std::max<std::uint32_t>(1, pt.first[k + 1] - pt.first[k]));
    page.normal[i] = pt.points[pt.first[k]].shading_normal;
    page.state[i] = TexelState::invalid;
    return false;
  }
  page.state[i] = TexelState::valid;
  page.position[i] = position / float(n);
  page.normal[i] = glm::length(normal) > 0.0f ? glm::normalize(normal) : pt.points[pt.first[k]].shading_normal;
  return true;
}

void LightStage::timed(const char* name, std::chrono::steady_clock::time_point start, bool traces) {
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  stats.stages.push_back({name, seconds});
  const std::uint64_t rays = closest_rays.load() + shadow_rays.load();
  if (traces) {
    stats.trace_seconds += seconds;
    stats.trace_rays += rays - rays_at_last_stage;
  }
  rays_at_last_stage = rays;
}

void LightStage::keep_one_side(std::uint32_t p, std::uint32_t k, RayCount& rays) {
  const PageTexels& pt = texels[p];
  auto& ok = point_valid[p];
  const std::uint32_t b = pt.first[k], e = pt.first[k + 1];
  std::uint32_t ref = b;
  while (ref < e && !ok[ref]) ++ref;
  float extent = 0.0f;
  for (std::uint32_t j = b; j < e; ++j)
    extent = std::max(extent, glm::length(pt.points[j].position - pt.points[b].position));
  for (std::uint32_t j = ref + 1; j < e; ++j)
    if (ok[j] && !same_side(tracer, pt.points[ref], pt.points[j], 0.5f * extent, rays)) ok[j] = 2;
}

void LightStage::find_regions() {
  for (std::size_t p = 0; p < pages.size(); ++p) {
    const PageTexels& pt = texels[p];
    std::vector<char> split(pages[p].state.size(), 0);
    for (std::size_t k = 0; k < pt.texel.size(); ++k)
      for (std::uint32_t j = pt.first[k]; j < pt.first[k + 1]; ++j) split[pt.texel[k]] |= point_valid[p][j] != 1;
    detail::find_regions(pages[p], split);
  }
}

namespace {

// Stage 3: each point's validity rays, then the points cut off from the texel's first valid point.
bool validity(LightStage& stage, const Integrator& integrator) {
  return for_each_texel(stage.texels, stage.options.progress, "bake: validity", stage.closest_rays, stage.shadow_rays,
                        [&](std::uint32_t p, std::uint32_t k, RayCount& r, const std::function<bool()>&) {
                          const PageTexels& pt = stage.texels[p];
                          auto& ok = stage.point_valid[p];
                          const std::uint32_t b = pt.first[k], e = pt.first[k + 1];
                          for (std::uint32_t j = b; j < e; ++j)
                            ok[j] =
                                integrator.valid(pt.points[j], point_stream(p, pt.texel[k], j - b) ^ 0x5bd1e995u, r);
                          stage.keep_one_side(p, k, r);
                        });
}

}  // namespace

Result<void> light_by_paths(LightStage& stage, const Integrator& integrator) {
  auto start = std::chrono::steady_clock::now();
  if (!validity(stage, integrator)) return Error{ErrorCode::cancelled, "bake: cancelled"};
  stage.timed("validity", start);
  start = std::chrono::steady_clock::now();
  const int points_per_texel = std::max(1, stage.options.texel_samples);
  const int paths = std::max(1, stage.options.samples / points_per_texel);
  const bool go_on =
      for_each_texel(stage.texels, stage.options.progress, "bake: light", stage.closest_rays, stage.shadow_rays,
                     [&](std::uint32_t p, std::uint32_t k, RayCount& r, const std::function<bool()>& keep_going) {
                       const PageTexels& pt = stage.texels[p];
                       Page& page = stage.pages[p];
                       if (!stage.settle_texel(p, k)) return;
                       PointEstimate sum;
                       int n = 0;
                       for (std::uint32_t j = pt.first[k]; j < pt.first[k + 1]; ++j) {
                         if (stage.point_valid[p][j] != 1) continue;
                         const auto e = integrator.estimate(pt.points[j], point_stream(p, pt.texel[k], j - pt.first[k]),
                                                            paths, r, keep_going);
                         sum.direct += e.direct;
                         sum.indirect += e.indirect;
                         sum.ao += e.ao;
                         ++n;
                       }
                       const std::uint32_t i = pt.texel[k];
                       page.direct[i] = sum.direct / float(n);
                       page.indirect[i] = sum.indirect / float(n);
                       page.irradiance[i] = page.direct[i] + page.indirect[i];
                       if (!page.ao.empty()) page.ao[i] = sum.ao / float(n);
                       page.samples[i] = float(paths * n);
                     });
  if (!go_on) return Error{ErrorCode::cancelled, "bake: cancelled"};
  stage.timed("light", start);
  stage.find_regions();
  stage.stats.samples = std::uint64_t(paths) * std::uint64_t(points_per_texel) * stage.stats.texels;
  return {};
}

}  // namespace kiln::bake::detail
