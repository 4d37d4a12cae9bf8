# bake/ holds two modules: kiln::scene (the scene model and its I/O, small enough for the runtime to link)
# kiln::bake (Embree scene, texel rasterizer, lightmapper, post passes); and the `kiln` command line.

# --- kiln::scene ------------------------------------------------------------------------------------
kiln_add_module(scene
  SOURCES
    src/scene/accessor.cpp
    src/scene/gltf_load.cpp
    src/scene/gltf_save.cpp
    src/scene/image_decode.cpp
    src/scene/load.cpp
    src/scene/obj_load.cpp
    src/scene/scene.cpp
    src/scene/stats.cpp
  PUBLIC kiln::core glm::glm
  PRIVATE TinyGLTF::TinyGLTF tinyobjloader::tinyobjloader)

# --- kiln::bake -------------------------------------------------------------------------------------
kiln_add_module(bake
  SOURCES
    src/bake/bake.cpp
    src/bake/exr.cpp
    src/bake/integrator.cpp
    src/bake/lights.cpp
    src/bake/post.cpp
    src/bake/probe_capture.cpp
    src/bake/raster.cpp
    src/bake/scene_atlas.cpp
    src/bake/surface.cpp
    src/bake/tracer.cpp
  PUBLIC kiln::core kiln::scene kiln::atlas kiln::probes glm::glm
  PRIVATE embree TBB::tbb OpenEXR::OpenEXR)

# --- the kiln command line --------------------------------------------------------------------------
add_executable(kiln
  src/cli/main.cpp
  src/cli/atlas_command.cpp
  src/cli/bake_command.cpp
  src/cli/info_command.cpp
  src/cli/output.cpp
  src/cli/probe_files.cpp
  src/cli/probes_command.cpp
  src/cli/view_command.cpp)
target_link_libraries(kiln PRIVATE kiln::scene kiln::atlas kiln::bake kiln::probes kiln::runtime CLI11::CLI11 nlohmann_json::nlohmann_json
                              TBB::tbb)
target_compile_definitions(kiln PRIVATE KILN_VERSION="${PROJECT_VERSION}")
kiln_target_defaults(kiln)

if(KILN_INSTALL)
  install(TARGETS kiln EXPORT KilnTargets RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()
