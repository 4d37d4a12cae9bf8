# kiln_add_bake(NAME SCENE OUTPUT_DIR [ARGS] [kiln bake options...])
#
# A target NAME (built by default) that runs `kiln bake SCENE -o OUTPUT_DIR <options>` and re-runs it only
# when the scene, a file the scene references (external buffers, images, material libraries), the bake
# config or environment map given in the options, or the kiln executable changes: kiln writes a depfile
# naming what it read. OUTPUT_DIR is relative to the current binary directory unless absolute. The
# manifest OUTPUT_DIR/bake.json is the command's output; `${NAME}_BAKE_DIR` is set in the caller's scope.
#
#   find_package(Kiln REQUIRED)
#   kiln_add_bake(room_lightmaps ${CMAKE_CURRENT_SOURCE_DIR}/room.gltf baked --samples 128 --bounces 2)
#
# Needs CMake >= 3.20 (DEPFILE with the Ninja and Makefile generators).
function(kiln_add_bake name scene output_dir)
  set(options ${ARGN})
  list(LENGTH options n)
  if(n GREATER 0)
    list(GET options 0 first)
    if(first STREQUAL "ARGS")
      list(REMOVE_AT options 0)
    endif()
  endif()
  get_filename_component(scene "${scene}" ABSOLUTE BASE_DIR "${CMAKE_CURRENT_SOURCE_DIR}")
  if(NOT IS_ABSOLUTE "${output_dir}")
    set(output_dir "${CMAKE_CURRENT_BINARY_DIR}/${output_dir}")
  endif()
  if(TARGET kiln)  # inside kiln's own build
    set(exe "$<TARGET_FILE:kiln>")
    set(exe_dependency kiln)
  elseif(KILN_EXECUTABLE)  # from the installed package (KilnConfig.cmake)
    set(exe "${KILN_EXECUTABLE}")
    set(exe_dependency "${KILN_EXECUTABLE}")
  else()
    message(FATAL_ERROR "kiln_add_bake: no kiln executable (find_package(Kiln) first)")
  endif()
  set(depfile "${CMAKE_CURRENT_BINARY_DIR}/${name}.bake.d")
  add_custom_command(
    OUTPUT "${output_dir}/bake.json"
    COMMAND "${exe}" bake "${scene}" -o "${output_dir}" --depfile "${depfile}" ${options}
    DEPENDS "${scene}" ${exe_dependency}
    DEPFILE "${depfile}"
    COMMENT "kiln: baking ${scene} into ${output_dir}"
    VERBATIM)
  add_custom_target(${name} ALL DEPENDS "${output_dir}/bake.json")
  set(${name}_BAKE_DIR "${output_dir}" PARENT_SCOPE)
endfunction()
