// Private to kiln::bake: mixed lights (MixedLight) — which lights are mixed, their shadowmask channels, and
// the shadowmask itself (Page::shadowmask).
//
// Channels: two mixed lights that can both light one texel point (light_reaches: shadows aside) overlap
// and need different channels. Lights take the lowest channel no overlapping light before them holds, in
// light order; a light that finds all four taken is baked into E instead.
//
// The shadowmask of a texel and channel is Σ visible / Σ unshadowed over samples of the channel's light at
// the texel's valid points (luminance): one ray per point for a delta light, kConeSamples over the texel
// for a sun with a cone, so its penumbra is as soft as the bake's. The same samples give the light's
// direct light at the texel, which E leaves out but the bounce passes must see (the light's bounces stay
// in E).
#pragma once

#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "kiln/bake/bake.h"
#include "kiln/core/result.h"
#include "raster.h"

namespace kiln::bake::detail {

struct LightStage;
class LightSet;

// Per punctual light (the scene's, then options.punctual_lights): its shadowmask channel, or -1 when it is
// baked into E. Fails with ErrorCode::usage when options.mixed_lights names no punctual light, or when
// mixed lights are asked of the path tracer. Adds a warning per mixed light baked into E.
Result<std::vector<int>> mixed_channels(const scene::Scene& scene, const BakeOptions& options,
                                        const std::vector<PageTexels>& texels, std::vector<std::string>& warnings);

// The mixed lights and their channels, as Lightmaps::mixed lists them.
std::vector<MixedLight> mixed_lights(const LightSet& lights);

// Fills Page::shadowmask of every valid texel, and per page and covered texel the mixed lights' direct
// light there (`mixed_direct`). False when cancelled.
bool bake_shadowmask(LightStage& stage, const LightSet& lights, std::vector<std::vector<glm::vec3>>& mixed_direct);

}  // namespace kiln::bake::detail
