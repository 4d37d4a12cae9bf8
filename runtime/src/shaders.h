// The runtime's GLSL sources (runtime/shaders/), embedded at build time (runtime/cmake/embed_shaders.cmake).
#pragma once

namespace kiln::runtime::shaders {

extern const char* const common_glsl;
extern const char* const exposure_glsl;
extern const char* const gbuffer_vert;
extern const char* const gbuffer_frag;
extern const char* const lighting_comp;
extern const char* const fullscreen_vert;
extern const char* const luminance_frag;
extern const char* const bright_frag;
extern const char* const blur_frag;
extern const char* const tonemap_frag;

}  // namespace kiln::runtime::shaders
