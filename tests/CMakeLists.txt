# ctest: unit, analytic and bad-input tests, mirroring the modules (tests/<module>/).
# Tests that read ../shared/scenes skip with a message where that folder is absent.
find_package(GTest CONFIG REQUIRED)
include(GoogleTest)

get_filename_component(KILN_SHARED_SCENES "${PROJECT_SOURCE_DIR}/../shared/scenes" ABSOLUTE)

# kiln_add_test(NAME SOURCES... [LIBS ...] [PROPERTIES ...]): one GoogleTest executable, its tests
# discovered one by one (with the given ctest properties).
function(kiln_add_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS;PROPERTIES" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE
    KILN_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    KILN_SHARED_SCENES="${KILN_SHARED_SCENES}"
    KILN_EXE="$<TARGET_FILE:kiln>"
    KILN_BINARY_DIR="${PROJECT_BINARY_DIR}"
    KILN_RUNTIME_BAKES="${PROJECT_BINARY_DIR}/runtime-bakes")
  kiln_target_defaults(${name})
  gtest_discover_tests(${name} WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} PROPERTIES TIMEOUT 120 ${ARG_PROPERTIES}
                       DISCOVERY_TIMEOUT 60)
endfunction()

kiln_add_test(core_test SOURCES core/result_test.cpp core/progress_test.cpp core/sampling_test.cpp core/image_io_test.cpp
  core/exr_test.cpp
  LIBS kiln::core)
kiln_add_test(scene_test
  SOURCES scene/accessor_suite_test.cpp scene/features_test.cpp scene/corpus_test.cpp
          scene/save_test.cpp scene/shared_scenes_test.cpp scene/obj_test.cpp
  LIBS kiln::scene TinyGLTF::TinyGLTF nlohmann_json::nlohmann_json)
kiln_add_test(atlas_test SOURCES atlas/atlas_test.cpp atlas/shared_atlas_test.cpp atlas/footprint_test.cpp
  atlas/page_check_test.cpp atlas/horizon_packer_test.cpp
  LIBS kiln::atlas kiln::scene TBB::tbb)
target_include_directories(atlas_test PRIVATE ${PROJECT_SOURCE_DIR}/atlas/src)  # footprint, page_check, horizon packer: white-box
kiln_add_test(probes_test SOURCES probes/sh_test.cpp probes/dfg_test.cpp probes/cubemap_test.cpp probes/irradiance_test.cpp probes/specular_test.cpp probes/volume_test.cpp LIBS kiln::probes)
kiln_add_test(bake_test SOURCES bake/analytic_test.cpp bake/cache_test.cpp bake/leak_seam_test.cpp bake/lights_test.cpp bake/post_test.cpp bake/probe_test.cpp bake/directional_test.cpp bake/shadowmask_test.cpp bake/probe_volume_test.cpp LIBS kiln::bake)
kiln_add_test(encode_test SOURCES encode/encode_test.cpp LIBS kiln::encode)
kiln_add_test(cli_test SOURCES cli/cli_test.cpp cli/bake_cli_test.cpp cli/encodings_cli_test.cpp cli/probes_cli_test.cpp cli/options_test.cpp
  LIBS kiln::core kiln::encode kiln::output nlohmann_json::nlohmann_json)
add_dependencies(cli_test kiln)

# examples/threejs in headless Chromium against kiln view's pixels (a Python script: it serves the page and
# drives the browser). It skips (exit code 77) without Chromium or three.js, which scripts/install-deps.sh
# installs.
find_package(Python3 COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND)
  add_test(NAME threejs_example
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/cli/threejs_test.py
            --kiln $<TARGET_FILE:kiln> --source ${PROJECT_SOURCE_DIR})
  set_tests_properties(threejs_example PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 120)
endif()

# The runtime renders bakes made once per ctest run by the runtime_bakes fixture.
add_test(NAME runtime_bakes
  COMMAND ${CMAKE_COMMAND} -DKILN=$<TARGET_FILE:kiln> -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
          -DOUT=${PROJECT_BINARY_DIR}/runtime-bakes -DSHARED=${KILN_SHARED_SCENES}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/runtime_bakes.cmake)
set_tests_properties(runtime_bakes PROPERTIES FIXTURES_SETUP runtime_bakes TIMEOUT 300)
kiln_add_test(runtime_test SOURCES runtime/view_test.cpp
  LIBS kiln::runtime kiln::scene kiln::probes
  PROPERTIES FIXTURES_REQUIRED runtime_bakes)
add_dependencies(runtime_test kiln)

# The installed package works for a consumer: install into the build tree, then configure, build and run
# examples/consumer against it (incremental: a second run only rebuilds what changed).
add_test(NAME package_consumer
  COMMAND ${CMAKE_COMMAND}
    -DBUILD_DIR=${PROJECT_BINARY_DIR}
    -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
    -DSANITIZE=${KILN_SANITIZE}
    -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/package_consumer.cmake)
set_tests_properties(package_consumer PROPERTIES TIMEOUT 300 RUN_SERIAL TRUE)
