# kiln::runtime — the OpenGL 4.5 core deferred preview of a bake (`kiln view`): headless through EGL
# (Mesa llvmpipe needs no GPU and no display) and windowed through GLFW. It reads baked files and links
# kiln::scene, nothing else of ours. Not part of the installed package: the kiln executable carries it.
set(OpenGL_GL_PREFERENCE GLVND)
find_package(OpenGL REQUIRED COMPONENTS OpenGL EGL)
find_package(glfw3 3.3 CONFIG REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(EPOXY REQUIRED IMPORTED_TARGET epoxy)

set(KILN_SHADERS
  ${CMAKE_CURRENT_SOURCE_DIR}/shaders/common.glsl
  ${CMAKE_CURRENT_SOURCE_DIR}/shaders/exposure.glsl
  ${CMAKE_CURRENT_SOURCE_DIR}/shaders/gbuffer.vert
  ${CMAKE_CURRENT_SOURCE_DIR}/shaders/gbuffer.frag
  ${CMAKE_CURRENT_SOURCE_DIR}/shaders/lighting.comp
  ${CMAKE_CURRENT_SOURCE_DIR}/shaders/fullscreen.vert
  ${CMAKE_CURRENT_SOURCE_DIR}/shaders/luminance.frag
  ${CMAKE_CURRENT_SOURCE_DIR}/shaders/bright.frag
  ${CMAKE_CURRENT_SOURCE_DIR}/shaders/blur.frag
  ${CMAKE_CURRENT_SOURCE_DIR}/shaders/tonemap.frag)
set(embedded ${CMAKE_CURRENT_BINARY_DIR}/shaders.cpp)
string(REPLACE ";" "|" shader_list "${KILN_SHADERS}")
add_custom_command(OUTPUT ${embedded}
  COMMAND ${CMAKE_COMMAND} "-DOUTPUT=${embedded}" "-DSHADERS=${shader_list}"
          -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/embed_shaders.cmake
  DEPENDS ${KILN_SHADERS} ${CMAKE_CURRENT_SOURCE_DIR}/cmake/embed_shaders.cmake
  COMMENT "kiln: embedding the runtime's shaders"
  VERBATIM)

add_library(kiln_runtime STATIC
  src/bake_data.cpp
  src/camera.cpp
  src/context.cpp
  src/gl.cpp
  src/renderer.cpp
  src/view.cpp
  ${embedded})
add_library(kiln::runtime ALIAS kiln_runtime)
target_include_directories(kiln_runtime PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                        PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(kiln_runtime
  PUBLIC kiln::core kiln::scene glm::glm
  PRIVATE PkgConfig::EPOXY OpenGL::EGL glfw nlohmann_json::nlohmann_json)
kiln_target_defaults(kiln_runtime)
