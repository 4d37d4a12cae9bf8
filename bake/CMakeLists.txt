# kiln::bake: the Embree scene, the texel rasterizer, the lightmapper, the post passes and probe capture.
kiln_add_module(bake
  SOURCES
    src/bake.cpp
    src/cache_stage.cpp
    src/directional.cpp
    src/exr.cpp
    src/gather.cpp
    src/integrator.cpp
    src/lightmap_cache.cpp
    src/lights.cpp
    src/path_stage.cpp
    src/post.cpp
    src/probe_capture.cpp
    src/raster.cpp
    src/scene_atlas.cpp
    src/shadowmask.cpp
    src/surface.cpp
    src/tracer.cpp
  PUBLIC kiln::core kiln::scene kiln::atlas kiln::probes glm::glm
  PRIVATE embree TBB::tbb)
