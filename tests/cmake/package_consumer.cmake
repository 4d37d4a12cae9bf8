# Installs kiln from BUILD_DIR into BUILD_DIR/test-install, builds examples/consumer against that tree
# with find_package(Kiln), and runs it on the example Cornell box: it bakes through the library alone.
set(prefix "${BUILD_DIR}/test-install")
set(consumer_build "${BUILD_DIR}/test-consumer")

include("${CMAKE_CURRENT_LIST_DIR}/run_command.cmake")

run(${CMAKE_COMMAND} --install "${BUILD_DIR}" --prefix "${prefix}")
foreach(f bin/kiln include/kiln/scene/scene.h include/kiln/core/result.h include/kiln/output/bake_directory.h include/kiln/core/exr.h
        lib/cmake/Kiln/KilnConfig.cmake)
  if(NOT EXISTS "${prefix}/${f}")
    message(FATAL_ERROR "the install tree lacks ${f}")
  endif()
endforeach()

set(extra "")
if(SANITIZE)
  set(extra "-DCMAKE_CXX_FLAGS=-fsanitize=address,undefined" "-DCMAKE_EXE_LINKER_FLAGS=-fsanitize=address,undefined")
endif()
if(NOT EXISTS "${consumer_build}/build.ninja")
  run(${CMAKE_COMMAND} -S "${SOURCE_DIR}/examples/consumer" -B "${consumer_build}" -G Ninja
      "-DCMAKE_PREFIX_PATH=${prefix}" -DCMAKE_BUILD_TYPE=Release ${extra})
endif()
run(${CMAKE_COMMAND} --build "${consumer_build}")
file(REMOVE_RECURSE "${consumer_build}/baked")
run("${consumer_build}/kiln_consumer" "${SOURCE_DIR}/examples/cornell-box/cornell-box.gltf" "${consumer_build}/baked")
if(NOT last_output MATCHES "triangles: 32" OR NOT last_output MATCHES "pages: 1"
   OR NOT last_output MATCHES "files: lightmap-0.exr scene.glb bake.json")
  message(FATAL_ERROR "unexpected consumer output: ${last_output}")
endif()
foreach(f bake.json lightmap-0.exr scene.glb)
  if(NOT EXISTS "${consumer_build}/baked/${f}")
    message(FATAL_ERROR "the consumer's bake lacks ${f}")
  endif()
endforeach()
message(STATUS "consumer output: ${last_output}")

# The installed kiln writes images.
set(debug_png "${consumer_build}/cornell-atlas.png")
file(REMOVE "${debug_png}")
execute_process(COMMAND "${prefix}/bin/kiln" atlas -q "${SOURCE_DIR}/examples/cornell-box/cornell-box.gltf"
                  -o "${consumer_build}/cornell-atlas.glb" --debug-image "${debug_png}"
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0 OR NOT EXISTS "${debug_png}")
  message(FATAL_ERROR "the installed kiln could not write a debug image (${rc}): ${err}")
endif()

# kiln_add_bake from the installed package: the first build bakes, a second does nothing, and touching a
# file the scene references (its external .bin) bakes again.
set(pipeline_src "${BUILD_DIR}/test-pipeline-scene")
set(pipeline_build "${BUILD_DIR}/test-pipeline")
file(REMOVE_RECURSE "${pipeline_src}" "${pipeline_build}")
file(COPY "${SOURCE_DIR}/examples/pipeline/lit-room.gltf" "${SOURCE_DIR}/examples/pipeline/lit-room.bin"
     DESTINATION "${pipeline_src}")
run(${CMAKE_COMMAND} -S "${SOURCE_DIR}/examples/pipeline" -B "${pipeline_build}" -G Ninja
    "-DCMAKE_PREFIX_PATH=${prefix}" "-DKILN_PIPELINE_SCENE=${pipeline_src}/lit-room.gltf")
run(${CMAKE_COMMAND} --build "${pipeline_build}")
if(NOT last_output MATCHES "kiln: baking" OR NOT EXISTS "${pipeline_build}/baked/bake.json"
   OR NOT EXISTS "${pipeline_build}/baked/lightmap-0.exr")
  message(FATAL_ERROR "the first build did not bake: ${last_output}")
endif()
run(${CMAKE_COMMAND} --build "${pipeline_build}")
if(last_output MATCHES "kiln: baking" OR NOT last_output MATCHES "no work to do")
  message(FATAL_ERROR "a second build with nothing changed baked again: ${last_output}")
endif()
file(TOUCH "${pipeline_src}/lit-room.bin")
run(${CMAKE_COMMAND} --build "${pipeline_build}")
if(NOT last_output MATCHES "kiln: baking")
  message(FATAL_ERROR "touching the scene's buffer did not re-bake: ${last_output}")
endif()
file(TOUCH "${pipeline_src}/lit-room.gltf")
run(${CMAKE_COMMAND} --build "${pipeline_build}")
if(NOT last_output MATCHES "kiln: baking")
  message(FATAL_ERROR "touching the scene did not re-bake: ${last_output}")
endif()
run(${CMAKE_COMMAND} --build "${pipeline_build}")
if(NOT last_output MATCHES "no work to do")
  message(FATAL_ERROR "the build after the re-bake was not clean: ${last_output}")
endif()
message(STATUS "kiln_add_bake re-bakes on change and only then")
