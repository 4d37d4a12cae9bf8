# Installs kiln from BUILD_DIR into BUILD_DIR/test-install, builds examples/consumer against that tree
# with find_package(Kiln), and runs it on the example Cornell box.
set(prefix "${BUILD_DIR}/test-install")
set(consumer_build "${BUILD_DIR}/test-consumer")

function(run)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "command failed (${rc}): ${ARGN}\n${out}\n${err}")
  endif()
  set(last_output "${out}" PARENT_SCOPE)
endfunction()

run(${CMAKE_COMMAND} --install "${BUILD_DIR}" --prefix "${prefix}")
foreach(f bin/kiln include/kiln/scene/scene.h include/kiln/core/result.h lib/cmake/Kiln/KilnConfig.cmake)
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
run("${consumer_build}/kiln_consumer" "${SOURCE_DIR}/examples/cornell-box/cornell-box.gltf")
if(NOT last_output MATCHES "triangles: 32")
  message(FATAL_ERROR "unexpected consumer output: ${last_output}")
endif()
message(STATUS "consumer output: ${last_output}")
