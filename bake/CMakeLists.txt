# bake/ holds two modules: kiln::scene (the scene model and its I/O, small enough for the runtime to link)
# and, as the bake lands, kiln::bake; and the `kiln` command line.

# --- kiln::scene ------------------------------------------------------------------------------------
add_library(kiln_scene STATIC
  src/scene/accessor.cpp
  src/scene/gltf_load.cpp
  src/scene/gltf_save.cpp
  src/scene/image_decode.cpp
  src/scene/load.cpp
  src/scene/obj_load.cpp
  src/scene/scene.cpp
  src/scene/stats.cpp)
add_library(kiln::scene ALIAS kiln_scene)
set_target_properties(kiln_scene PROPERTIES EXPORT_NAME scene OUTPUT_NAME kiln_scene)
target_include_directories(kiln_scene PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(kiln_scene
  PUBLIC kiln::core glm::glm
  PRIVATE TinyGLTF::TinyGLTF tinyobjloader::tinyobjloader OpenImageIO::OpenImageIO)
kiln_target_defaults(kiln_scene)

# --- the kiln command line --------------------------------------------------------------------------
add_executable(kiln
  src/cli/main.cpp
  src/cli/atlas_command.cpp
  src/cli/info_command.cpp)
target_link_libraries(kiln PRIVATE kiln::scene kiln::atlas CLI11::CLI11 nlohmann_json::nlohmann_json
                                   OpenImageIO::OpenImageIO)
target_compile_definitions(kiln PRIVATE KILN_VERSION="${PROJECT_VERSION}")
kiln_target_defaults(kiln)

if(KILN_INSTALL)
  install(TARGETS kiln_scene kiln EXPORT KilnTargets
          RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
          ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
          LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
  install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
endif()
